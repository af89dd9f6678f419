"""One design of a finished sweep: its tolerance curve and radius (`run`), written as CSV (`write`)."""

from pipeline.studies.tolerance.study import ToleranceResults
from pipeline.studies.tolerance.study import run_tolerance as run
from pipeline.studies.tolerance.study import write_tolerance as write

__all__ = ["ToleranceResults", "run", "write"]
