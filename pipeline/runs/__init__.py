"""What several studies run: a table of designs simulated as a cached, chunked job, its successes, their Ward
clusters (Table 2) and the paper's cluster means in each engine. Plain functions of (config slice, inputs)
that know nothing of Hydra, caching or parallelism; `pipeline.execution.runner` wires them into a DAG."""
