"""The study: cached stages, the DAG, and its outputs (tables, report, plots, recordings)."""
