"""The paper's unknowns as config keys with plausible ranges (conf/unknowns), and one sweep of a grid
under one setting of them: the measurements the sensitivity screening and the calibration share.

A setting is `{name: value}` over `cfg.unknowns`; `apply` writes it into a copy of the config (through
OmegaConf, so the schema checks types and enums, then `config.validate`). The frame (`cfg.frame`) maps the
paper's design coordinates to ours before simulation and the results are reported back in the paper's frame:
`sweep` simulates (s x + dx, y + dy) but every table it returns holds the paper-frame (x, y).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import ListConfig, OmegaConf
from scipy.optimize import linear_sum_assignment

from pipeline.config import (
    ConfigError,
    FrameConfig,
    GridConfig,
    SimConfig,
    StudyConfig,
    UnknownConfig,
    validate,
)
from pipeline.execution.runner import Runner
from pipeline.model import paper
from pipeline.model.design import PARAMETERS, make_grid
from pipeline.runs.cluster import cluster, table2
from pipeline.runs.filter import successes
from pipeline.runs.simulate import simulate
from pipeline.sim.outcome import DEGENERATE, ENGINE_CRASH, FELL
from pipeline.sim.spec import run_spec

PAPER_GRID_DESIGNS = 21**4  # the paper's 1.5 mm grid over its box
METRICS = ("successes", "centroid_x_h", "centroid_y_h", "centroid_x_k", "centroid_y_k", "mean_height", "fall_share")


def active_unknowns(cfg: StudyConfig) -> dict[str, UnknownConfig]:
    """The unknowns the configured engine reads (an engine-specific key is skipped in the others)."""
    return {name: u for name, u in cfg.unknowns.items() if u.engine is None or u.engine == cfg.sim.engine}


def choice_label(value: Any) -> Any:
    """A categorical value as Optuna stores it (a scalar): a list choice such as `outcome.fall_links`'
    [trunk, actuator] as 'trunk+actuator', an enum as its value, a scalar as it is."""
    if isinstance(value, list | tuple | ListConfig):
        return "+".join(str(v) for v in value)
    return value.value if isinstance(value, Enum) else value


def choice_value(u: UnknownConfig, value: Any) -> Any:
    """The config value of a categorical unknown's choice given as itself or as its `choice_label`."""
    for c in u.choices:
        if choice_label(c) == choice_label(value):
            return list(c) if isinstance(c, list | tuple | ListConfig) else c
    raise ConfigError(f"{u.key}={value}: not one of the choices {list(u.choices)}")


def from_unit(u: UnknownConfig, x: float) -> Any:
    """The value at position x in [0, 1] of an unknown's range (categorical: equal bins)."""
    x = min(max(float(x), 0.0), 1.0)
    if u.choices is not None:
        return u.choices[min(int(x * len(u.choices)), len(u.choices) - 1)]
    lo, hi = float(u.low), float(u.high)
    if u.log:
        return float(math.exp(math.log(lo) + x * (math.log(hi) - math.log(lo))))
    return lo + x * (hi - lo)


def apply(cfg: StudyConfig, setting: dict[str, Any]) -> StudyConfig:
    """A copy of `cfg` with each unknown of `setting` set to its value; validated."""
    if not setting:
        return copy.deepcopy(cfg)
    conf = OmegaConf.structured(cfg)
    for name, value in setting.items():
        u = cfg.unknowns[name]
        OmegaConf.update(conf, u.key, value if u.choices is None else choice_value(u, value), merge=False)
    new: StudyConfig = OmegaConf.to_object(conf)
    validate(new)
    return new


def setting_yaml(cfg: StudyConfig, setting: dict[str, Any], header: str = "") -> str:
    """A Hydra config file (`# @package _global_`) holding the keys of `setting` as they stand in `cfg`
    after `apply` (a list element writes its whole list), for `+calibrated=<name>`."""
    conf = OmegaConf.structured(apply(cfg, setting))
    out = OmegaConf.create()
    for name in setting:
        key = cfg.unknowns[name].key
        parts = key.split(".")
        if parts[-1].isdigit():
            key = ".".join(parts[:-1])
        OmegaConf.update(out, key, OmegaConf.to_container(OmegaConf.select(conf, key)) if
                         OmegaConf.is_config(OmegaConf.select(conf, key)) else OmegaConf.select(conf, key), merge=True)
    lines = [f"# {line}" for line in header.splitlines()]
    return "# @package _global_\n" + "\n".join(lines) + ("\n" if lines else "") + OmegaConf.to_yaml(out)


def to_ours(frame: FrameConfig, designs: pd.DataFrame) -> pd.DataFrame:
    """The designs (paper frame) in our Sigma0: x -> s x + dx, y -> y + dy (rounded like the grid)."""
    s = -1.0 if frame.flip_x else 1.0
    out = designs.copy()
    for p in PARAMETERS:
        if p.startswith("x"):
            out[p] = np.round(s * designs[p].to_numpy() + frame.dx_mm, 9)
        else:
            out[p] = np.round(designs[p].to_numpy() + frame.dy_mm, 9)
    return out


def grid_equivalent(frame: FrameConfig, grid: GridConfig) -> dict[str, list[float]]:
    """The box in OUR frame that `python -m pipeline` must sweep to simulate the same designs as `grid`
    in the paper's frame under `frame` (results then come out in our frame: subtract the offset)."""
    s = -1.0 if frame.flip_x else 1.0
    box = {}
    for p in PARAMETERS:
        lo, hi = (float(b) for b in getattr(grid, p))
        if p.startswith("x"):
            a, b = sorted((s * lo + frame.dx_mm, s * hi + frame.dx_mm))
        else:
            a, b = lo + frame.dy_mm, hi + frame.dy_mm
        box[p] = [round(a, 9), round(b, 9)]
    return box


@dataclass
class Sweep:
    """One grid under one setting: outcomes and successes in the paper's frame, clusters, Table 2."""

    outcomes: pd.DataFrame
    solutions: pd.DataFrame
    labels: pd.DataFrame
    table: pd.DataFrame
    metrics: dict[str, float] = field(default_factory=dict)


def sweep(runner: Runner, cfg: StudyConfig, name: str = "simulate", chunk: int | None = None) -> Sweep:
    """Simulate `cfg.grid` (paper frame) under `cfg` through the runner's cache; measure it."""
    designs = make_grid(cfg.grid)
    simulated = simulate(runner, name, run_spec(cfg).sweep_key(), to_ours(cfg.frame, designs), chunk_size=chunk)
    outcomes = simulated.copy()
    outcomes[list(PARAMETERS)] = designs[list(PARAMETERS)].to_numpy()  # back to the paper's frame
    solutions = successes(outcomes, cfg.outcome.height_threshold)
    labels = cluster(cfg.cluster, solutions)
    table = table2(solutions, labels, cfg.cluster.n_report)
    return Sweep(outcomes, solutions, labels, table, measure(outcomes, solutions))


def measure(outcomes: pd.DataFrame, solutions: pd.DataFrame) -> dict[str, float]:
    """Success count, the success region's centroid [mm], mean jump height [mm] and share of falls
    (both over the simulated designs: neither degenerate nor crashed)."""
    simulated = outcomes[~outcomes["category"].isin((DEGENERATE, ENGINE_CRASH))]
    out = {"successes": float(len(solutions))}
    for p in PARAMETERS:
        out[f"centroid_{p}"] = float(solutions[p].mean()) if len(solutions) else math.nan
    heights = simulated["height"].to_numpy(dtype=float)
    out["mean_height"] = float(np.nanmean(np.where(np.isfinite(heights), heights, 0.0))) if len(simulated) else 0.0
    out["fall_share"] = float((simulated["category"] == FELL).mean()) if len(simulated) else 0.0
    return out


def expected_count(n_designs: int) -> float:
    """The paper's 658 successes scaled to a grid of `n_designs` over the paper's box (same density of
    successes per unit volume)."""
    return paper.SOLUTIONS * n_designs / PAPER_GRID_DESIGNS


@dataclass(frozen=True)
class PaperMatch:
    """One of the paper's Table 2 clusters matched to one of ours."""

    cluster: int  # our cluster's label (-1: none left to match)
    distance_sd: float  # how far apart the means are, in the paper's SDs (capped at `max_distance`)
    within_1p5sd: bool  # the paper's mean within 1.5 of its SDs of ours on every coordinate


@dataclass(frozen=True)
class Terms:
    """How far one sweep is from the paper: the objective and its parts (`objective`)."""

    objective: float
    count_term: float
    means_term: float
    sizes_term: float
    successes: int
    expected: float  # the paper's 658 successes scaled to this grid's design count
    count_ratio: float
    matches: dict[int, PaperMatch]  # the paper's cluster -> ours

    def attrs(self) -> dict[str, float]:
        """Flat, as a trial's user attributes and the JSON files hold them (the keys of stored studies)."""
        out = {"objective": self.objective, "count_term": self.count_term, "means_term": self.means_term,
               "sizes_term": self.sizes_term, "successes": float(self.successes), "expected": self.expected,
               "count_ratio": self.count_ratio}
        for k, m in self.matches.items():
            out |= {f"paper{k}_distance_sd": m.distance_sd, f"paper{k}_cluster": float(m.cluster),
                    f"paper{k}_within_1p5sd": float(m.within_1p5sd)}
        return out

    @classmethod
    def from_attrs(cls, a: Mapping[str, Any]) -> Terms:
        """The terms stored as `attrs` (e.g. a trial's user attributes)."""
        matches = {k: PaperMatch(int(a[f"paper{k}_cluster"]), float(a[f"paper{k}_distance_sd"]),
                                 bool(a[f"paper{k}_within_1p5sd"])) for k in sorted(paper.CLUSTER_MEANS)}
        return cls(float(a["objective"]), float(a["count_term"]), float(a["means_term"]), float(a["sizes_term"]),
                   int(a["successes"]), float(a["expected"]), float(a["count_ratio"]), matches)

    def matched(self) -> int:
        """How many of the paper's cluster means lie within 1.5 SD of a cluster of ours."""
        return sum(m.within_1p5sd for m in self.matches.values())


def objective(result: Sweep, cfg: StudyConfig) -> Terms:
    """How far a sweep is from the paper (0 = identical), as the weighted sum of three terms:

    - count: |log((n + 1) / (n_paper + 1))|, n_paper = 658 scaled to the grid's design count;
    - means: the paper's four Table 2 means matched one to one to our largest clusters (Hungarian, on the
      distance in units of the paper's SDs: sqrt(sum(((ours - paper) / SD)^2)) over the four coordinates),
      averaged; each capped at `max_distance`, a missing cluster costs the cap;
    - sizes: sum over the four of |our cluster's share of our successes - the paper's share of 658|,
      matched as for the means (a missing cluster: its paper share).
    """
    c = cfg.calibrate
    n = len(result.solutions)
    expected = expected_count(len(result.outcomes))
    count = abs(math.log((n + 1.0) / (expected + 1.0)))
    ks = sorted(paper.CLUSTER_MEANS)
    paper_means = np.array([paper.CLUSTER_MEANS[k] for k in ks])
    paper_sds = np.array([paper.CLUSTER_SDS[k] for k in ks])
    paper_share = np.array([paper.CLUSTER_SIZES[k] for k in ks]) / paper.SOLUTIONS
    table = result.table
    ours = table[[f"{p}_mean" for p in PARAMETERS]].to_numpy() if len(table) else np.zeros((0, 4))
    dist = np.full((len(ks), len(ours)), c.max_distance)
    for i in range(len(ks)):
        for j in range(len(ours)):
            dist[i, j] = min(float(np.sqrt((((ours[j] - paper_means[i]) / paper_sds[i]) ** 2).sum())), c.max_distance)
    matched = np.full(len(ks), c.max_distance)
    shares = np.zeros(len(ks))
    match = [-1] * len(ks)
    if len(ours):
        rows, cols = linear_sum_assignment(dist)
        for i, j in zip(rows, cols, strict=True):
            matched[i] = dist[i, j]
            shares[i] = table["size"].iloc[j] / n
            match[i] = int(table["cluster"].iloc[j])
    means = float(matched.mean())
    sizes = float(np.abs(shares - paper_share).sum())
    total = c.w_count * count + c.w_means * means + c.w_sizes * sizes
    matches = {k: PaperMatch(match[i], float(matched[i]), bool(match[i] > 0 and within(
        ours[cols_of(match, i, table)], paper_means[i], paper_sds[i]))) for i, k in enumerate(ks)}
    return Terms(total, count, means, sizes, n, expected, (n / expected) if expected else math.nan, matches)


def cols_of(match: list[int], i: int, table: pd.DataFrame) -> int:
    """Row of `table` holding the cluster matched to paper cluster i."""
    return int(np.flatnonzero(table["cluster"].to_numpy() == match[i])[0])


def within(mean: np.ndarray, paper_mean: np.ndarray, paper_sd: np.ndarray, k: float = 1.5) -> bool:
    """Whether the paper's mean lies within k of ITS SDs of our cluster mean on every coordinate."""
    return bool(np.all(np.abs(mean - paper_mean) <= k * paper_sd))


def engine_config(cfg: StudyConfig, sim: SimConfig) -> StudyConfig:
    """`cfg` in another engine with that engine's own settings `sim`, the timestep and friction kept (the
    unknowns marked for one engine only keep the other engine's own values)."""
    sim = copy.deepcopy(sim)
    sim.dt, sim.friction = cfg.sim.dt, cfg.sim.friction
    new = copy.deepcopy(cfg)
    new.sim = sim
    validate(new)
    return new


def region(solutions: pd.DataFrame, grid: GridConfig) -> pd.DataFrame:
    """Where the success region lies in a (possibly extended) box: per coordinate its centroid, extent, and
    how many successes sit on the box's lower and upper bound (many there: the box cuts the region), with the
    offset of the centroid from the paper's size-weighted Table 2 centroid."""
    ks = sorted(paper.CLUSTER_MEANS)
    w = np.array([paper.CLUSTER_SIZES[k] for k in ks], dtype=float)
    centre = (w[:, None] * np.array([paper.CLUSTER_MEANS[k] for k in ks])).sum(axis=0) / w.sum()
    rows = []
    for i, p in enumerate(PARAMETERS):
        lo, hi = (float(b) for b in getattr(grid, p))
        v = solutions[p].to_numpy(dtype=float)
        rows.append({"coordinate": p, "box": f"[{lo:g}, {hi:g}]", "centroid": v.mean() if len(v) else math.nan,
                     "min": v.min() if len(v) else math.nan, "max": v.max() if len(v) else math.nan,
                     "on lower bound": int(np.isclose(v, lo).sum()), "on upper bound": int(np.isclose(v, hi).sum()),
                     "paper centroid": centre[i], "offset": (v.mean() - centre[i]) if len(v) else math.nan})
    return pd.DataFrame(rows)
