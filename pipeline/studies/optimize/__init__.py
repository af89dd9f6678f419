"""The search for a robot that lands: the Optuna search, its finalists, the winner in every engine (`run`),
and optimize.md, best.yaml, its tables and figure (`write`)."""

from pipeline.studies.optimize.report import write_optimization as write
from pipeline.studies.optimize.study import OptimizeResults
from pipeline.studies.optimize.study import run_optimization as run

__all__ = ["OptimizeResults", "run", "write"]
