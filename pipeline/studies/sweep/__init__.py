"""The sweep, the nominal study of `python -m pipeline`: its stages (the grid simulated, filtered, clustered,
Section 4's model, stability, replays, the paper's means in other engines, the robust ensembles), the DAG
that runs them (`run`) and the report, tables, figures and recordings that write them out (`write`)."""

from pipeline.studies.sweep.dag import run_study as run
from pipeline.studies.sweep.results import SweepResults
from pipeline.studies.sweep.write import write_study as write

__all__ = ["SweepResults", "run", "write"]
