"""`search` and `optimize`: the space of buildable robots `python -m pipeline.optimize` searches (one row per
parameter: a config key, its range and its reason) and how the search spends its runs."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any, TypeVar

from pipeline.config.engines import EngineName
from pipeline.config.rules import (
    MISSING,
    at_least,
    between,
    checked,
    finite,
    free,
    items,
    one_of,
    optional,
    require,
    text,
)

T = TypeVar("T")

# where a parameter's value is measured from: a joint's coordinate at theta = 0 (Sigma0)
ORIGINS = ("hip.x", "hip.y", "knee.x", "knee.y", "ankle.x", "ankle.y")


@dataclass
class SearchParameter:
    """One searched quantity: `key` takes a value in [low, high] (from `origin` if given); the keys of
    `moves` shift by the same amount, those of `scales` by the same ratio (a stop that is the crouch, the
    actuator with its wire exit, a link's mass with its length)."""

    key: str = checked(MISSING, text())  # dotted config key; a list element as `robot.crouch_deg.0`
    low: float = checked(MISSING, finite())
    high: float = checked(MISSING, finite())
    log: bool = checked(False, free())
    origin: str | None = checked(None, optional(one_of(ORIGINS)))
    moves: list[str] = checked(None, items(text(), distinct=True), factory=list)
    scales: list[str] = checked(None, items(text(), distinct=True), factory=list)
    reason: str = checked(MISSING, text())

    def validate(self, prefix: str) -> None:
        require(self.low < self.high, f"{prefix}low", self.low, f"must be below {prefix}high={self.high:g}")
        require(not self.log or self.low > 0, f"{prefix}low", self.low, "must be > 0 on a log scale")
        require(not (self.scales and self.origin), f"{prefix}scales", self.scales,
                "a ratio needs the value itself: give scales or origin, not both")
        require(not self.scales or self.low > 0, f"{prefix}low", self.low, "must be > 0 for keys that scale with it")


@dataclass
class OptimizeConfig:
    """Optuna TPE over `search`; a trial's value is its ensemble's Wilson lower bound (the robust group's
    factors), the runs growing over `rungs` for the trials successive halving keeps."""

    trials: int = checked(700, at_least(1))  # trials to reach (a resumed study runs only the missing ones)
    seed: int = checked(0, at_least(0))  # the sampler's seed: the same seed, the same study
    batch: int = checked(16, at_least(1))  # trials asked together and run side by side on the workers
    rungs: list[int] = checked(None, items(at_least(1), min_length=1), factory=lambda: [16, 64, 256])
    top: int = checked(5, at_least(1))  # best trials re-run on `final_runs` fresh members
    final_runs: int = checked(256, at_least(1))
    final_seed: int = checked(1, at_least(0))  # robust.seed of the re-runs and checks: members no trial saw
    verify: list[EngineName] = checked(None, items(free(), distinct=True, what="engines", example=EngineName("ode")),
                                       factory=lambda: [EngineName(e) for e in ("pybullet", "ode", "drake")])
    recordings: int = checked(6, at_least(0))  # the winner's ensemble members recorded side by side
    storage: str = checked("optimize.db", text())  # SQLite file in the run directory
    study_name: str = checked("optimize", text())
    # Across engines: a trial that reaches rung `engine_rung` also runs its members (the same ones) in each of
    # `engines`, and from there its value is the worst engine's p_low ([]: the search's engine alone, as the
    # study best.yaml came from). `paired`: a trial is the incumbent only if it beats the one before on the
    # same members in every engine (one-sided exact McNemar test at `paired_alpha`).
    engines: list[EngineName] = checked(None, items(free(), distinct=True, what="engines",
                                                    example=EngineName("pybullet")), factory=list)
    engine_rung: int = checked(0, at_least(0))  # 0: the last rung
    paired: bool = checked(False, free())
    paired_alpha: float = checked(0.05, between(0, 1, lo_open=True, hi_open=True))

    def validate(self, prefix: str) -> None:
        rungs = [int(r) for r in self.rungs]
        require(rungs == sorted(set(rungs)), f"{prefix}rungs", self.rungs, "must increase")
        if len(rungs) > 1:
            factor = rungs[1] // rungs[0]
            geometric = factor >= 2 and all(b == a * factor for a, b in zip(rungs, rungs[1:], strict=False))
            require(geometric, f"{prefix}rungs", self.rungs, "must grow by one integer factor >= 2 (successive "
                    "halving's reduction factor), e.g. [16, 64, 256]")
        require(self.engine_rung == 0 or self.engine_rung in rungs, f"{prefix}engine_rung", self.engine_rung,
                f"must be 0 (the last rung) or one of {prefix}rungs={rungs}")


def origin_mm(robot: object, origin: str | None) -> float:
    """The coordinate [mm] a parameter is measured from: 0, or a joint's x or y at theta = 0."""
    if origin is None:
        return 0.0
    joint, axis = origin.split(".")
    hip, knee, ankle = robot.joints_mm()  # type: ignore[attr-defined]
    return {"hip": hip, "knee": knee, "ankle": ankle}[joint][axis == "y"]


def _parent(cfg: object, key: str) -> tuple[Any, str]:
    *path, last = key.split(".")
    node = cfg
    for part in path:
        node = node[int(part)] if isinstance(node, list) else getattr(node, part)
    return node, last


def get_key(cfg: object, key: str) -> Any:
    """The value of a dotted key (`robot.crouch_deg.0`) in a config object; KeyError if it names none."""
    try:
        node, last = _parent(cfg, key)
        return node[int(last)] if isinstance(node, list) else getattr(node, last)
    except (AttributeError, IndexError, ValueError, TypeError) as err:
        raise KeyError(key) from err


def _set_key(cfg: object, key: str, value: float) -> None:
    node, last = _parent(cfg, key)
    if isinstance(node, list):
        node[int(last)] = value
    else:
        setattr(node, last, value)


def search_values(cfg: object, space: dict[str, SearchParameter]) -> dict[str, float]:
    """Each parameter's value as it stands in `cfg` (measured from its origin)."""
    robot = cfg.robot  # type: ignore[attr-defined]
    return {name: float(get_key(cfg, p.key)) - origin_mm(robot, p.origin) for name, p in space.items()}


def with_search(cfg: T, space: dict[str, SearchParameter], values: dict[str, float]) -> T:
    """A copy of `cfg` with `values` ({parameter: value}) written: each key, its `moves` and its `scales`.
    The origins are those of `cfg` (no searched key moves a joint). Not validated."""
    new = copy.deepcopy(cfg)
    robot = cfg.robot  # type: ignore[attr-defined]
    for name, value in values.items():
        p = space[name]
        old = float(get_key(new, p.key))
        value = float(value) + origin_mm(robot, p.origin)
        _set_key(new, p.key, value)
        for key in p.moves:  # a key equal to the old value takes the new one exactly (a stop stays the crouch)
            moved = float(get_key(new, key))
            _set_key(new, key, value if moved == old else moved + value - old)
        for key in p.scales:
            _set_key(new, key, float(get_key(new, key)) * value / old)
    return new
