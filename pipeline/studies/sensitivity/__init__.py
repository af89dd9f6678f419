"""Morris screening of the paper's unknowns: which of them move the sweep's result (`run`), written out as
sensitivity.md, its tables and the effects figure (`write`)."""

from pipeline.studies.sensitivity.report import write_sensitivity as write
from pipeline.studies.sensitivity.study import SensitivityResults
from pipeline.studies.sensitivity.study import run_sensitivity as run

__all__ = ["SensitivityResults", "run", "write"]
