"""The paper's unknowns (conf/unknowns), and the two studies over them: Morris screening and calibration."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pipeline.config.engines import EngineName
from pipeline.config.rules import (
    MISSING,
    at_least,
    checked,
    even,
    file_name,
    finite,
    free,
    greater,
    items,
    optional,
    path,
    require,
    text,
)


@dataclass
class FrameConfig:
    """Where the paper's Sigma0 sits relative to ours: a design (x, y) of the paper is simulated at
    (s x + dx_mm, y + dy_mm), s = -1 if flip_x. Identity by default."""

    dx_mm: float = checked(0.0, finite())
    dy_mm: float = checked(0.0, finite())
    flip_x: bool = checked(False, free())


@dataclass
class UnknownConfig:
    """One setting the paper does not state: a config key and its plausible range."""

    key: str = checked(MISSING, text())  # dotted config key; a list element as `robot.stop_lower_deg.0`
    low: float | None = checked(None, optional(finite()))  # a continuous range [low, high] ...
    high: float | None = checked(None, optional(finite()))
    log: bool = checked(False, free())  # ... sampled on a log scale
    choices: list[Any] | None = checked(None, optional(items(free(), min_length=1)))  # or categorical
    engine: EngineName | None = checked(None, free())  # only meaningful in this engine
    reason: str = checked("", free())

    def validate(self, prefix: str) -> None:
        low, high, choices = f"{prefix}low", f"{prefix}high", f"{prefix}choices"
        ranged = self.low is not None and self.high is not None
        either = "an unknown needs either low and high or choices, not both"
        require(ranged != (self.choices is not None), low, self.low, either,
                also=[(high, self.high, either), (choices, self.choices, either)])
        if ranged:
            require(self.low < self.high, low, self.low, f"must be below {high}={self.high:g}",
                    also=[(high, self.high, f"must be above {low}={self.low:g}")])
            require(not self.log or self.low > 0, low, self.low, f"must be > 0 on a log scale ({prefix}log=true)",
                    also=[(f"{prefix}log", self.log, f"needs {low} > 0, not {self.low:g}")])


@dataclass
class SensitivityConfig:
    """`python -m pipeline.sensitivity`: Morris elementary effects on a coarse grid (SALib)."""

    trajectories: int = checked(4, at_least(1))  # r: the screening costs r * (k + 1) sweeps for k unknowns
    levels: int = checked(4, even(2))  # an odd number of levels biases Morris's sample (SALib warns)
    seed: int = checked(0, at_least(0))


@dataclass
class CalibrateConfig:
    """`python -m pipeline.calibrate`: Optuna TPE over the unknowns' ranges, objective vs the paper."""

    trials: int = checked(20, at_least(1))  # trials to reach (a resumed study runs only the missing ones)
    search: list[str] | None = checked(None, optional(items(text(), min_length=1, distinct=True)))  # null: all
    seed: int = checked(0, at_least(0))
    storage: str = checked("calibration.db", file_name())  # SQLite file in the run directory
    study_name: str = checked("calibrate", text())
    top: int = checked(3, at_least(0))  # best trials re-run on `rerun_step` and in `second_engine`
    # null: half the search grid's step, so a small study's re-runs stay small; 1.5: the paper grid (asked for)
    rerun_step: float | None = checked(None, optional(greater(0, " mm")))
    second_engine: EngineName | None = checked(EngineName("pybullet"), free())  # null: no second-engine check
    rerun: bool = checked(True, free())
    evaluate: bool = checked(False, free())  # no search: evaluate the config as composed and stop
    setting_file: str | None = checked(None, optional(path("file")))  # with evaluate: a best.yaml merged on first
    start_from: str | None = checked(None, optional(path("file")))  # a new study tries this best.yaml second
    w_count: float = checked(1.0, at_least(0))  # weights of the objective's three terms
    w_means: float = checked(1.0, at_least(0))
    w_sizes: float = checked(1.0, at_least(0))
    max_distance: float = checked(10.0, greater(0))  # [paper SDs] cap per cluster mean
    sweep_chunk: int = checked(200, at_least(1))  # designs per cached chunk in these sweeps

    def validate(self, prefix: str) -> None:
        evaluate = f"{prefix}evaluate"
        require(self.setting_file is None or self.evaluate, f"{prefix}setting_file", self.setting_file,
                f"is read only with {evaluate}=true", also=[(evaluate, self.evaluate, f"must be true to read "
                                                            f"{prefix}setting_file={self.setting_file}")])
        require(self.start_from is None or not self.evaluate, f"{prefix}start_from", self.start_from,
                f"starts a search, which {evaluate}=true skips",
                also=[(evaluate, self.evaluate, f"skips the search that {prefix}start_from={self.start_from} starts")])
