"""The study's stages: plain functions of (config slice, inputs) that know nothing of Hydra, caching
or parallelism. `pipeline.execution.runner` wires them into a cached DAG."""
