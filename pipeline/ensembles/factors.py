"""The ensemble's factors: what varies between the runs of one design, one row each.

Run j of every design takes row j of each factor's quasi-random columns (common random numbers: designs
and seeds compare member by member). A factor's columns belong to a block, drawn as one scrambled Sobol
sequence: the block `workshop` holds the factors the robust stage started with and is seeded by
`robust.seed` alone (the results stored with it stay valid); every other factor is its own block, seeded
by `robust.seed` and its name, so adding a factor never changes the members of the others.
"""

from __future__ import annotations

import functools
import math
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.stats import qmc

from pipeline.config import RobustConfig
from pipeline.model.robot import MM
from pipeline.sim.spec import RunSpec

WORKSHOP = "workshop"


@dataclass(frozen=True)
class Factor:
    """One source of variation: how many random columns it takes, how they change a run, what the
    report says of its range and what a member recording shows of it."""

    name: str
    columns: Callable[[RobustConfig], int]  # random columns in [0, 1) it takes (0: not varied)
    vary: Callable[[RunSpec, np.ndarray, RobustConfig], RunSpec]  # the member's run from its columns
    describe: Callable[[RobustConfig], str]  # its range, in words ("": nothing to say)
    shown: Callable[[RunSpec, RunSpec], dict[str, Any]]  # a member's value against the nominal run
    block: str = ""  # its Sobol block ("": its own, named after it)

    @property
    def sequence(self) -> str:
        return self.block or self.name


def dt_factors(rc: RobustConfig) -> list[int]:
    """The timestep divisors of the ensemble (sim.dt / factor)."""
    return [int(f) for f in rc.dt_factors]


def dt_level(u: np.ndarray, rc: RobustConfig) -> int:
    """Index into `dt_factors` of a member whose timestep column is u (0 with one level)."""
    factors = dt_factors(rc)
    return 0 if len(factors) == 1 else min(int(u[0] * len(factors)), len(factors) - 1)


def _offsets(u: np.ndarray) -> np.ndarray:
    return 2.0 * u - 1.0  # uniform in [-1, 1)


def _pulleys(spec: RunSpec, u: np.ndarray, rc: RobustConfig) -> RunSpec:
    d, tol = _offsets(u), rc.pulley_tol * MM
    return spec.with_pulleys((spec.p1a[0] + d[0] * tol, spec.p1a[1] + d[1] * tol),
                             (spec.p2a[0] + d[2] * tol, spec.p2a[1] + d[3] * tol))


def _pulleys_shown(member: RunSpec, nominal: RunSpec) -> dict[str, Any]:
    ours, base = member.design(), nominal.design()
    return {f"d{p}": round(getattr(ours, p) - getattr(base, p), 3) for p in ("x_h", "y_h", "x_k", "y_k")}


def _tension(spec: RunSpec, u: np.ndarray, rc: RobustConfig) -> RunSpec:
    return spec.with_tension(spec.tension * (1.0 + _offsets(u)[0] * rc.tension_rel))


def _friction(spec: RunSpec, u: np.ndarray, rc: RobustConfig) -> RunSpec:
    lo, hi = rc.friction
    return spec.with_friction(lo + u[0] * (hi - lo))


def _wire_ends(spec: RunSpec, u: np.ndarray, rc: RobustConfig) -> RunSpec:
    d, tol = _offsets(u), rc.wire_end_tol * MM
    return spec.with_wire_ends((spec.p0a[0] + d[0] * tol, spec.p0a[1] + d[1] * tol),
                               (spec.p3a[0] + d[2] * tol, spec.p3a[1] + d[3] * tol))


def _wire_ends_shown(member: RunSpec, nominal: RunSpec) -> dict[str, Any]:
    def offset(a: tuple[float, float], b: tuple[float, float]) -> str:
        return f"({(a[0] - b[0]) / MM:+.2f}, {(a[1] - b[1]) / MM:+.2f})"

    return {"dp0a": offset(member.p0a, nominal.p0a), "dp3a": offset(member.p3a, nominal.p3a)}


def _timestep(spec: RunSpec, u: np.ndarray, rc: RobustConfig) -> RunSpec:
    factor = dt_factors(rc)[dt_level(u, rc)]
    return spec if factor == 1 else spec.with_dt(spec.dt / factor)


def _timestep_text(rc: RobustConfig) -> str:
    factors = dt_factors(rc)
    if len(factors) == 1:
        return f"the timestep fixed at sim.dt / {factors[0]}"
    return "the timestep sim.dt / " + " or / ".join(map(str, factors)) + ", balanced over the members"


def _masses(spec: RunSpec, u: np.ndarray, rc: RobustConfig) -> RunSpec:
    return spec.with_robot(spec.robot.with_link_masses(1.0 + _offsets(u) * rc.mass_rel))


def _masses_shown(member: RunSpec, nominal: RunSpec) -> dict[str, Any]:
    if member.robot.links == nominal.robot.links:
        return {}
    return {f"mass_{a.name}_g": round(a.mass * 1e3, 2) for a in member.robot.links}


def _crouch(spec: RunSpec, u: np.ndarray, rc: RobustConfig) -> RunSpec:
    return spec.with_robot(spec.robot.with_crouch(np.radians(_offsets(u) * rc.crouch_tol)))


def _crouch_shown(member: RunSpec, nominal: RunSpec) -> dict[str, Any]:
    if member.robot.crouch == nominal.robot.crouch:
        return {}
    return {f"dcrouch{i + 1}_deg": round(math.degrees(a - b), 3)
            for i, (a, b) in enumerate(zip(member.robot.crouch, nominal.robot.crouch, strict=True))}


FACTORS: tuple[Factor, ...] = (
    Factor("pulleys", lambda rc: 4, _pulleys, lambda rc: f"pulleys +-{rc.pulley_tol:g} mm per coordinate",
           _pulleys_shown, WORKSHOP),
    Factor("tension", lambda rc: 1, _tension, lambda rc: f"tension +-{100 * rc.tension_rel:g} %",
           lambda m, n: {"tension_N": round(m.tension, 2)}, WORKSHOP),
    Factor("friction", lambda rc: 1, _friction, lambda rc: f"ground friction {rc.friction[0]:g}-{rc.friction[1]:g}",
           lambda m, n: {"friction": round(m.physics.friction, 3)}, WORKSHOP),
    Factor("wire_ends", lambda rc: 4, _wire_ends,
           lambda rc: f"wire ends P0a/P3a +-{rc.wire_end_tol:g} mm per coordinate", _wire_ends_shown, WORKSHOP),
    Factor("timestep", lambda rc: int(len(dt_factors(rc)) > 1), _timestep, _timestep_text,
           lambda m, n: {"dt_ms": m.dt * 1e3}, WORKSHOP),
    Factor("masses", lambda rc: 4 * int(rc.mass_rel > 0), _masses,
           lambda rc: f"each link's mass +-{100 * rc.mass_rel:g} % on its own" if rc.mass_rel else "",
           _masses_shown),
    Factor("crouch", lambda rc: 3 * int(rc.crouch_tol > 0), _crouch,
           lambda rc: f"each crouch angle with its folding stop +-{rc.crouch_tol:g} deg" if rc.crouch_tol else "",
           _crouch_shown),
)


@functools.lru_cache(maxsize=32)
def _sobol_points(d: int, seed: int | tuple[int, int], m: int) -> np.ndarray:
    """2^m scrambled Sobol points in d dimensions, read-only (every design's members need them again)."""
    rng = seed if isinstance(seed, int) else np.random.default_rng(list(seed))
    points = qmc.Sobol(d=d, scramble=True, seed=rng).random_base2(m)
    points.flags.writeable = False
    return points


def draws(rc: RobustConfig, n: int, factors: Sequence[Factor] = FACTORS) -> dict[str, np.ndarray]:
    """The first n members' columns of every factor ((n x columns) each; (n x 0) when not varied), of the
    blocks that vary anything (a factor of its own block not varied draws nothing: as if it did not exist)."""
    m = max(0, math.ceil(math.log2(max(n, 1))))
    out: dict[str, np.ndarray] = {}
    for block in dict.fromkeys(f.sequence for f in factors):
        members = [f for f in factors if f.sequence == block]
        widths = [f.columns(rc) for f in members]
        if not sum(widths):
            continue
        seed = int(rc.seed) if block == WORKSHOP else (int(rc.seed), zlib.crc32(block.encode()))
        points = _sobol_points(sum(widths), seed, m)[:n]
        start = 0
        for f, width in zip(members, widths, strict=True):
            out[f.name] = points[:, start:start + width]
            start += width
    return out


def member(nominal: RunSpec, columns: dict[str, np.ndarray], j: int, rc: RobustConfig,
           factors: Sequence[Factor] = FACTORS) -> RunSpec:
    """Member j's run of a design (`nominal`: its run without variation)."""
    spec = nominal
    for f in factors:
        if f.columns(rc):
            spec = f.vary(spec, columns[f.name][j], rc)
    return spec


def describe(rc: RobustConfig, factors: Sequence[Factor] = FACTORS) -> str:
    return ", ".join(text for f in factors if (text := f.describe(rc)))  # a factor not varied may say nothing


def shown(spec: RunSpec, nominal: RunSpec, factors: Sequence[Factor] = FACTORS) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for f in factors:
        out.update(f.shown(spec, nominal))
    return out
