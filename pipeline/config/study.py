"""The sweep's own groups: the stages after simulation, where chunks run, engines compared, robust ensembles."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from pipeline.config.engines import EngineName
from pipeline.config.rules import (
    at_least,
    between,
    checked,
    free,
    greater,
    interval,
    items,
    not_zero,
    optional,
    require,
    text,
)


@dataclass
class ClusterConfig:
    """Ward's method on the successes (Section 3.2); cut by count or, if set, by distance [mm]."""

    n_clusters: int = checked(5, at_least(1))
    distance_threshold: float | None = checked(None, optional(greater(0, " mm")))
    n_report: int = checked(4, at_least(1))  # how many of the largest clusters the Table 2 comparison shows


@dataclass
class AnalyticConfig:
    failure_sample: int = checked(200, at_least(0))  # failures analysed beside the successes, for contrast
    seed: int = checked(0, at_least(0))


@dataclass
class StabilityConfig:
    """Re-simulate at dt / factor every success, as many random failures and the successes' grid
    neighbours (where designs that become successes at a smaller dt appear)."""

    factors: list[int] = checked(None, items(at_least(2), increasing=True, what="divisors of sim.dt"),
                                 factory=lambda: [2, 4])
    max_designs: int = checked(4000, at_least(0))  # cap on successes (and as many failures) re-simulated
    neighbourhood: int = checked(1, at_least(0))  # grid steps around each success re-simulated too
    seed: int = checked(0, at_least(0))


@dataclass
class ReplayConfig:
    """Which designs of a sweep get a Rerun recording in the run directory."""

    enabled: bool = checked(True, free())
    max_successes: int = checked(50, at_least(0))  # every success up to this many (then the highest jumps)
    failures_per_kind: int = checked(2, at_least(0))  # fell, no_liftoff, too_low, ...
    seed: int = checked(0, at_least(0))


class ExecutorKind(StrEnum):
    local = "local"  # joblib's loky process pool on this machine
    dask = "dask"  # joblib's dask backend inside a dask.distributed Client


@dataclass
class ExecutorConfig:
    """Where the chunked stages run (`pipeline.execution.executor`)."""

    kind: ExecutorKind = checked(ExecutorKind.local, free())
    n_jobs: int = checked(-1, not_zero())  # local: worker processes (-1 = all cores)
    address: str | None = checked(None, optional(text()))  # dask: a scheduler, e.g. tcp://host:8786; null: local
    n_workers: int = checked(2, at_least(1))  # dask LocalCluster only
    threads_per_worker: int = checked(1, at_least(1))  # dask LocalCluster only


@dataclass
class CompareConfig:
    """`python -m pipeline.compare`: the same grid in several engines and timesteps."""

    # the sweep's report runs the paper's means in these ([]: none); `pipeline.compare` needs one at least
    engines: list[EngineName] = checked(None, items(free(), distinct=True, what="engines",
                                                    example=EngineName("mujoco")),
                                        factory=lambda: [EngineName(n) for n in ("pybullet", "mujoco", "ode")])
    dts: list[float] = checked(None, items(between(0, 0.01, " s", lo_open=True), min_length=1, distinct=True,
                                           what="timestep"), factory=lambda: [0.001, 0.0005])


@dataclass
class RobustConfig:
    """The robust stage (conf/robust/default.yaml gives each range's reason): an ensemble of full
    simulations per design, each with its own physical parameters drawn quasi-randomly around the
    nominal ones; p_success with a Wilson interval; designs sampled only while undecided."""

    enabled: bool = checked(True, free())
    seed: int = checked(0, at_least(0))  # scrambles the Sobol sequence: the same seed, the same results
    pulley_tol: float = checked(0.5, at_least(0, " mm"))  # +- per pulley coordinate, uniform
    tension_rel: float = checked(0.05, between(0, 1, hi_open=True))  # +- relative wire tension, uniform
    friction: list[float] = checked(None, interval(at_least(0)), factory=lambda: [0.6, 1.0])  # ground mu, uniform
    wire_end_tol: float = checked(0.5, at_least(0, " mm"))  # +- per coordinate of P0a and P3a, uniform
    mass_rel: float = checked(0.0, between(0, 1, hi_open=True))  # +- relative mass of each link on its own (0: none)
    crouch_tol: float = checked(0.0, at_least(0, " deg"))  # +- each crouch angle with its folding stop (0: none)
    dt_factors: list[int] = checked(None, items(at_least(1), min_length=1, increasing=True, what="divisor of sim.dt"),
                                    factory=lambda: [1, 2])  # timesteps sim.dt / f, balanced over members
    p_min: float = checked(0.8, between(0, 1, lo_open=True, hi_open=True))  # robust: interval above this
    confidence: float = checked(0.95, between(0, 1, lo_open=True, hi_open=True))  # of the Wilson interval
    first_runs: int = checked(2, at_least(1))  # runs per design in the first round
    round_runs: int = checked(4, at_least(1))  # runs added per later round while the interval straddles p_min
    max_runs: int = checked(64, at_least(1))  # ensemble size cap per design
    sequential: bool = checked(True, free())  # false: every design entering gets max_runs
    screen: bool = checked(True, free())  # skip designs whose nominal run cannot succeed
    screen_below: float = checked(35.0, at_least(0, " mm"))  # skip below threshold - this ...
    screen_above: float = checked(60.0, at_least(0, " mm"))  # ... or above threshold + this
    refine: int = checked(10, at_least(0))  # the designs of highest p_low then get refine_runs runs
    refine_runs: int = checked(128, at_least(1))  # runs of a refined design
    refine_rounds: int = checked(3, at_least(1))  # refine again while unrefined designs rise to the best
    chunk_size: int = checked(200, at_least(1))  # designs per cached robust chunk
    tolerance_rhos: list[float] = checked(None, items(at_least(0, " mm"), min_length=1, increasing=True,
                                                      what="tolerance"), factory=lambda: [0.0, 0.25, 0.5, 1.0, 2.0])
    tolerance_runs: int = checked(32, at_least(1))  # runs per rho (common random numbers)
    recordings: int = checked(6, at_least(0))  # ensemble members recorded side by side

    def validate(self, prefix: str) -> None:
        first, most, refined = f"{prefix}first_runs", f"{prefix}max_runs", f"{prefix}refine_runs"
        require(self.first_runs <= self.max_runs, first, self.first_runs, f"must be <= {most}={self.max_runs}",
                also=[(most, self.max_runs, f"must be >= {first}={self.first_runs}")])
        require(self.refine_runs >= self.max_runs, refined, self.refine_runs, f"must be >= {most}={self.max_runs}",
                also=[(most, self.max_runs, f"must be <= {refined}={self.refine_runs}")])
        # one level is no factor (no member draws it): it could only be sim.dt itself
        require(len(self.dt_factors) > 1 or self.dt_factors == [1], f"{prefix}dt_factors", self.dt_factors,
                "one timestep level must be [1]: for another fixed step set sim.dt")


@dataclass
class MarginConfig:
    """The tolerance margin of one robot (`python -m pipeline.margin`): its p in each engine as every range
    of the robust group is scaled by each of `scales`, on the same fresh members."""

    scales: list[float] = checked(None, items(between(0, 10, lo_open=True), min_length=1, increasing=True,
                                              what="scale"), factory=lambda: [0.5, 1.0, 1.5, 2.0])
    runs: int = checked(512, at_least(1))  # members per engine and scale (Sobol balance: a power of two)
    seed: int = checked(1, at_least(0))  # robust.seed of the members (1: none the default search saw)
    engines: list[EngineName] = checked(None, items(free(), min_length=1, distinct=True, what="engines",
                                                    example=EngineName("mujoco")),
                                        factory=lambda: [EngineName(n) for n in ("mujoco", "pybullet", "ode")])

    def validate(self, prefix: str) -> None:
        require(1.0 in [float(s) for s in self.scales], f"{prefix}scales", self.scales,
                "must hold 1 (the failures are attributed to the factors at the group's own ranges)")
