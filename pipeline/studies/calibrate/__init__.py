"""The paper's unknowns calibrated: the setting whose sweep comes closest to Table 2 (Optuna TPE, `run`),
written out as calibration.md, the trials and best.yaml (`write`)."""

from pipeline.studies.calibrate.report import write_calibration as write
from pipeline.studies.calibrate.search import CalibrationResults, Evaluation
from pipeline.studies.calibrate.search import run_calibration as run

__all__ = ["CalibrationResults", "Evaluation", "run", "write"]
