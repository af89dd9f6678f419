"""Section 4 run forwards: for a robot, a crouch and K, the designs whose toe force is vertical
(`pipeline.model.statics.locus`) inside the buildable region, sampled as candidates and simulated, nominal
and as robust ensembles. The crouches offered are the robot's own and those whose centre of mass lies over
the paper's toe (Section 4's condition, which the paper's own crouch misses)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from pipeline.config import PARAMETERS, PipelineConfig, ProcedureConfig, RobustConfig
from pipeline.config.design import pulley_box
from pipeline.ensembles.ensemble import ensemble
from pipeline.model import statics
from pipeline.model.design import design_of
from pipeline.model.robot import MM
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import RunSpec, run_spec

K_RANGE = (0.005, 1.0, 0.005)  # the K scanned: K = -Fy/T > 0, the toe pushing the ground (Section 4)


@dataclass(frozen=True)
class GridStudy:
    """What the procedure sets beside its candidates of the grid's own study at one crouch."""

    designs: int  # designs in the grid
    solutions: pd.DataFrame  # its nominal successes
    robust: pd.DataFrame | None  # its robust stages' ensemble table (None with `robust=off`)


@dataclass(frozen=True)
class Variant:
    """One crouch of the procedure: its label, the config that rests the robot in it, its centre of mass
    ahead of the paper's toe [mm]."""

    label: str
    cfg: PipelineConfig
    com_ahead_mm: float


def variants(cfg: PipelineConfig, which: str) -> list[Variant]:
    """The robot's crouch and/or the nearest crouch over the toe (the folding-side stops moved to it)."""
    spec = run_spec(cfg)
    out = []
    if which in ("paper", "both"):
        out.append(Variant("the robot's crouch", cfg, statics.com_ahead_of_toe(spec.robot) / MM))
    if which in ("over_toe", "both"):
        found = statics.crouches_over_the_toe(spec.robot)
        if found:
            deg = [round(math.degrees(a), 6) for a in found[0]]
            lower, upper = list(cfg.robot.stop_lower_deg), list(cfg.robot.stop_upper_deg)
            upper[0], lower[1], upper[2] = deg
            robot = replace(cfg.robot, crouch_deg=deg, stop_lower_deg=lower, stop_upper_deg=upper)
            moved = replace(cfg, robot=robot)
            out.append(Variant("the nearest crouch over the toe", moved,
                               statics.com_ahead_of_toe(run_spec(moved).robot) / MM))
    return out


def buildable(cfg: PipelineConfig, region: str) -> tuple[statics.Box, statics.Box]:
    """Where P1a and P2a may go [m], Sigma0 at theta = 0: the robot's pulley regions, or every point within
    `robot.lever` of the thigh's and the shank's boxes (their reach)."""
    if region == "pulleys":
        boxes = [tuple(tuple(v * MM for v in pulley_box(p, _root_=cfg)) for p in axes)
                 for axes in (("x_h", "y_h"), ("x_k", "y_k"))]
        return boxes[0], boxes[1]
    link = cfg.robot.link_boxes()
    (_, hip), (_, knee), _ = cfg.robot.joints_mm()
    lever = cfg.robot.lever

    def reach(name: str, joint: float) -> statics.Box:
        x0, x1, y0, y1 = link[name]
        return ((x0 - lever) * MM, (x1 + lever) * MM), ((joint + y0 - lever) * MM, (joint + y1 + lever) * MM)

    return reach("thigh", hip), reach("shank", knee)


def fitting_ks(spec: RunSpec, boxes: tuple[statics.Box, statics.Box], n: int, samples: int) -> tuple[list[float], str]:
    """Up to n values of K (evenly among those that fit) whose vertical-force designs lie in the region, and
    which part fits: "both" (whole designs), "shank" (only P2a: P1a never lands in the region) or "none"."""
    ks = np.arange(K_RANGE[0], K_RANGE[1] + K_RANGE[2] / 2, K_RANGE[2])
    whole, shank = [], []
    (xk, yk) = boxes[1]
    for k in ks:
        points = statics.locus(spec.robot, spec.tendon, float(k), spec.p0a, spec.p3a, samples=samples)
        if statics.inside(points, *boxes).any():
            whole.append(float(k))
        elif ((points[:, 2] >= xk[0]) & (points[:, 2] <= xk[1])
              & (points[:, 3] >= yk[0]) & (points[:, 3] <= yk[1])).any():
            shank.append(float(k))
    chosen, part = (whole, "both") if whole else (shank, "shank") if shank else ([], "none")
    if len(chosen) > n:
        chosen = [chosen[int(i)] for i in np.linspace(0, len(chosen) - 1, n).round()]
    return [round(k, 6) for k in chosen], part


def candidates(spec: RunSpec, ks: list[float], boxes: tuple[statics.Box, statics.Box], n: int,
               samples: int) -> pd.DataFrame:
    """Up to n designs per K, evenly along its vertical-force designs inside the region [mm]."""
    rows = []
    for k in ks:
        points = statics.locus(spec.robot, spec.tendon, k, spec.p0a, spec.p3a, samples=samples)
        inside = points[statics.inside(points, *boxes)]
        if not len(inside):
            continue
        picked = inside[np.unique(np.linspace(0, len(inside) - 1, min(n, len(inside))).round().astype(int))]
        rows += [{"K": k, **dict(zip(PARAMETERS, (p / MM).round(3), strict=True))} for p in picked]
    return pd.DataFrame(rows, columns=["K", *PARAMETERS])


def evaluate(spec: RunSpec, designs: pd.DataFrame, rc: RobustConfig | None) -> pd.DataFrame:
    """Each design's nominal outcome and, with `rc`, its full ensemble (max_runs runs)."""
    if not len(designs):
        return designs.assign(category=pd.Series(dtype=str), height=pd.Series(dtype=float))
    jumper = Jumper(spec)
    try:
        chosen = [design_of(row) for row in designs.itertuples(index=False)]
        nominal = [o for o, _ in jumper.run_many(chosen)]
        table = designs.reset_index(drop=True).assign(category=[o.category for o in nominal],
                                                      height=[o.height for o in nominal])
        if rc is not None:
            rows = ensemble(jumper, chosen, replace(rc, sequential=False))
            table = pd.concat([table, pd.DataFrame(rows)[["runs", "successes", "p_success", "p_low", "p_high"]]],
                              axis=1)
    finally:
        jumper.close()
    return table


@dataclass(frozen=True)
class Crouch:
    """The procedure at one crouch: its K, which part of the designs fits the region, the region, the
    candidates with their outcomes and, set by the study, the grid's own study to compare with."""

    variant: Variant
    ks: list[float]
    fits: str  # "both", "shank", "none" (`fitting_ks`) or "given" (`procedure.k`)
    boxes: tuple[statics.Box, statics.Box]  # where P1a and P2a may go [m]
    candidates: pd.DataFrame
    grid: GridStudy | None = None


def procedure(cfg: PipelineConfig, pc: ProcedureConfig, variant: Variant) -> Crouch:
    """The procedure at one crouch: its K, which part of the designs fits the region, the candidates and
    their outcomes."""
    spec = run_spec(variant.cfg).sweep_key()
    boxes = buildable(variant.cfg, pc.region)
    if pc.k:
        ks, part = list(pc.k), "given"
    else:
        ks, part = fitting_ks(spec, boxes, pc.auto_ks, pc.samples)
    found = candidates(spec, ks, boxes, pc.candidates, pc.samples)
    table = evaluate(spec, found, cfg.robust if cfg.robust.enabled else None)
    return Crouch(variant, ks, part, boxes, table)
