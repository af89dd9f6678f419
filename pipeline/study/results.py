"""What a finished study computed: one object for the report, the plots and the tables."""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from pipeline.config import PipelineConfig, RobustConfig


@dataclass(frozen=True)
class RobustResults:
    """What the robust stages computed (`pipeline.study.robust`)."""

    rc: RobustConfig
    entered: int  # designs that entered the ensemble
    table: pd.DataFrame  # one row per design that entered (ensemble columns, nominal category and height)
    labels: pd.DataFrame  # cluster labels of the robust set
    table2: pd.DataFrame  # the robust set's Table 2
    paper: pd.DataFrame  # the paper's cluster means under the same ensemble
    tolerance: pd.DataFrame  # p_success per pulley tolerance rho of the picked designs
    radii: pd.DataFrame  # their tolerance radii
    distances: pd.DataFrame  # each paper mean to the nearest robust cluster mean and best design, in paper SDs
    recordings: pd.DataFrame  # the recorded ensemble members
    recording_files: dict[str, bytes]
    dt_levels: pd.DataFrame  # p per dt level from the same runs (empty with one level)


@dataclass(frozen=True)
class StudyResults:
    """Everything the study computed, as the report, plots and tables read it."""

    cfg: PipelineConfig
    designs: pd.DataFrame
    outcomes: pd.DataFrame
    solutions: pd.DataFrame
    labels: pd.DataFrame
    table2: pd.DataFrame
    analysed: pd.DataFrame
    loci: dict
    stability: pd.DataFrame
    replays: pd.DataFrame
    replay_files: dict[str, bytes]
    engines: pd.DataFrame
    com_ahead_of_toe_mm: float
    timings: dict[str, float]  # [s] per stage
    elapsed_s: float  # [s] from the start of the run to the end of its stages
    versions: dict[str, str]  # the software these numbers came from (`pipeline.study.versions`)
    robust: RobustResults | None = None  # the robust stages (None with `robust=off`)
