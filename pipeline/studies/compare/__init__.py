"""One grid in several engines and timesteps, and which conclusions survive a change of engine (`run`),
written out as engines.md, its tables and the disagreement figures (`write`)."""

from pipeline.studies.compare.report import write_compare as write
from pipeline.studies.compare.study import CompareResults
from pipeline.studies.compare.study import run_compare as run

__all__ = ["CompareResults", "run", "write"]
