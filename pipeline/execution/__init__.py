"""Running stages: the cached runner, where chunks run (joblib or Dask), cache keys and software versions."""
