"""What a finished sweep computed: one object for the report, the plots and the tables."""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from pipeline.config import PipelineConfig
from pipeline.sim.spec import RunSpec
from pipeline.studies.sweep.robust.results import RobustResults


@dataclass(frozen=True)
class SweepResults:
    """Everything the study computed, as the report, plots and tables read it."""

    cfg: PipelineConfig
    spec: RunSpec  # the sweep's run specification (`RunSpec.sweep_key`: no design)
    designs: pd.DataFrame
    outcomes: pd.DataFrame
    solutions: pd.DataFrame
    labels: pd.DataFrame
    table2: pd.DataFrame
    analysed: pd.DataFrame
    locus: dict[str, float]  # `analytic.locus_test`: does Section 4's locus separate successes from failures
    loci: dict
    stability: pd.DataFrame
    replays: pd.DataFrame
    replay_files: dict[str, bytes]
    engines: pd.DataFrame
    com_ahead_of_toe_mm: float
    timings: dict[str, float]  # [s] per stage
    elapsed_s: float  # [s] from the start of the run to the end of its stages
    versions: dict[str, str]  # the software these numbers came from (`pipeline.execution.versions`)
    robust: RobustResults | None = None  # the robust stages (None with `robust=off`)
