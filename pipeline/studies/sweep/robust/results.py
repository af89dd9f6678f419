"""What the robust stages computed, as the report, the tables and the plots read it."""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from pipeline.config import RobustConfig


@dataclass(frozen=True)
class RobustResults:
    """What the robust stages computed (`pipeline.studies.sweep.robust.stages`)."""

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
