kind: dask       # joblib's dask backend inside a dask.distributed Client
address: null    # tcp://HOST:8786 attaches to a running scheduler; null starts a LocalCluster
n_workers: 2     # LocalCluster only
threads_per_worker: 1
