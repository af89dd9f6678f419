"""Typed configuration: the schema every YAML in `conf/` is merged onto.

The YAML files speak the paper's units (mm, g, degrees); `pipeline.model.robot` converts them to SI once.
Registering these dataclasses with Hydra's ConfigStore makes a typo or a wrong type fail at start-up,
before any simulation runs; `validate` adds the physical rules that types cannot express.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from enum import StrEnum
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING


class TendonModel(StrEnum):
    """Which joint torques the wire produces (see `pipeline.model.tendon`)."""

    wire = "wire"  # -T dL/dtheta: energy-consistent
    eq1 = "eq1"  # the paper's Eq. (1), literally, as relative-joint torques
    eq1_flipped = "eq1_flipped"  # Eq. (1) with its sign flipped, as relative-joint torques
    eq1_per_link = "eq1_per_link"  # Eq. (1) read as per-link (absolute-angle) torques


FALL_PARTS = ("trunk", "actuator", "thigh", "shank")  # what `outcome.fall_links` may name


@dataclass
class BoxConfig:
    """A link of Table 1: `width` x `depth` x `height` [mm] and `mass` [g]."""

    width: float = MISSING
    depth: float = MISSING
    height: float = MISSING
    mass: float = MISSING


@dataclass
class RobotConfig:
    trunk: BoxConfig = field(default_factory=BoxConfig)
    thigh: BoxConfig = field(default_factory=BoxConfig)
    shank: BoxConfig = field(default_factory=BoxConfig)
    foot: BoxConfig = field(default_factory=BoxConfig)
    actuator: BoxConfig = field(default_factory=BoxConfig)
    actuator_center: list[float] = MISSING  # [mm] in Sigma0
    p0a: list[float] = MISSING  # [mm] wire origin on the actuator, Sigma0
    p3a: list[float] = MISSING  # [mm] wire end on the foot, Sigma0 at theta = 0
    # the foot box relative to the ankle (conf/robot/paper.yaml says why; `pipeline.model.robot.build_robot`)
    foot_behind_ankle: float = 0.0  # [mm] how far the box reaches behind the ankle along the foot (0: heel at it)
    foot_side: float = -1.0  # where the thickness lies across the ankle line: -1 behind, +1 in front, 0 centred
    crouch_deg: list[float] = MISSING  # theta1..3 before lift-off
    stop_lower_deg: list[float] = MISSING
    stop_upper_deg: list[float] = MISSING
    kp: float = MISSING  # [Nm/rad]
    kd: float = MISSING  # [Nm/(rad/s)]


@dataclass
class ActuatorConfig:
    tension: float = MISSING  # [N]
    stroke_limit: bool = False
    stroke: float = MISSING  # [mm]


@dataclass
class TendonConfig:
    model: TendonModel = TendonModel.wire


class EngineName(StrEnum):
    pybullet = "pybullet"
    mujoco = "mujoco"
    ode = "ode"


@dataclass
class MujocoConfig:
    """MuJoCo-only settings (conf/sim/mujoco.yaml explains each); ignored by the other engines."""

    integrator: str = "Euler"
    solref_timeconst: float | None = None  # [s] None = 2 dt, the stiffest MuJoCo integrates safely
    solref_dampratio: float = 1.0
    solimp: list[float] = field(default_factory=lambda: [0.99, 0.999, 0.001, 0.5, 2.0])
    limit_margin: float = 1e-6  # [rad]
    cone: str = "pyramidal"
    detect_margin: float = 0.001  # [m]
    solver_tolerance: float = 1e-10
    warmstart: bool = False
    # explicit <pair>s ground - robot box instead of MuJoCo's broad phase (same contacts, bit for bit)
    ground_pairs: bool = True
    # MJCF <flag> names switched off: MuJoCo features this model does not use (bit-identical results)
    disable: list[str] = field(default_factory=lambda: ["spring", "damper", "equality", "frictionloss", "island"])
    profiler: bool = False  # MuJoCo's mjData.timer profiler, process-wide (timing only, not physics)


@dataclass
class OdeConfig:
    """ODE-only settings (conf/sim/ode.yaml explains each); ignored by the other engines."""

    erp: float = 0.2  # world ERP: hinges and the Plane2D joint (ODE's default)
    cfm: float = 1e-9  # world CFM (ODE's default 1e-5 is for single precision)
    stop_erp: float = 0.2  # hip, knee, ankle stops
    stop_cfm: float = 1e-9
    stop_margin: float = 1e-6  # [rad] ODE's stops sit this far inside robot.stop_lower/upper
    contact_erp: float = 0.2  # ground contacts
    contact_cfm: float = 1e-9
    contact_surface_layer: float = 0.0  # [m] penetration left uncorrected
    max_contacts: int = 4  # per box and step (a box on a plane gives at most 4)
    bounce_vel: float = 0.01  # [m/s] only with sim.restitution > 0: slower impacts do not bounce


@dataclass
class SimConfig:
    engine: EngineName = EngineName.pybullet
    dt: float = MISSING  # [s]
    max_time: float = MISSING  # [s]
    gravity: float = MISSING  # [m/s^2]
    friction: float = MISSING
    restitution: float = MISSING
    solver_iterations: int = MISSING
    max_joint_velocity: float = MISSING  # [rad/s]
    slider_mass: float = MISSING  # [kg]
    early_stop: bool = True
    mujoco: MujocoConfig = field(default_factory=MujocoConfig)
    ode: OdeConfig = field(default_factory=OdeConfig)


@dataclass
class OutcomeConfig:
    height_threshold: float = MISSING  # [mm]
    contact_distance: float = MISSING  # [mm]
    liftoff_timeout: float = MISSING  # [s]
    settle_speed: float = MISSING  # [m/s]
    settle_time: float = MISSING  # [s]
    unstable_speed: float = MISSING  # [m/s]
    unstable_penetration: float = MISSING  # [mm]
    # the links whose ground contact is a fall (conf/outcome/paper.yaml); the foot's never is
    fall_links: list[str] = field(default_factory=lambda: list(FALL_PARTS))


@dataclass
class DesignConfig:
    """The four swept pulley coordinates [mm], Sigma0 at theta = 0 (Section 3.1)."""

    x_h: float = MISSING
    y_h: float = MISSING
    x_k: float = MISSING
    y_k: float = MISSING


class ExecutorKind(StrEnum):
    local = "local"  # joblib's loky process pool on this machine
    dask = "dask"  # joblib's dask backend inside a dask.distributed Client


@dataclass
class ExecutorConfig:
    """Where the simulate stage's chunks run (see `pipeline.study.executor`)."""

    kind: ExecutorKind = ExecutorKind.local
    n_jobs: int = -1  # local: worker processes (-1 = all cores)
    address: str | None = None  # dask: scheduler to attach to, e.g. tcp://host:8786; None = LocalCluster
    n_workers: int = 2  # dask LocalCluster only
    threads_per_worker: int = 1  # dask LocalCluster only


@dataclass
class JumpConfig:
    robot: RobotConfig = field(default_factory=RobotConfig)
    actuator: ActuatorConfig = field(default_factory=ActuatorConfig)
    tendon: TendonConfig = field(default_factory=TendonConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    outcome: OutcomeConfig = field(default_factory=OutcomeConfig)
    design: DesignConfig = field(default_factory=DesignConfig)


@dataclass
class GridConfig:
    """The swept box [mm] (Section 3.1) and its step; every axis runs lo, lo + step, ... <= hi."""

    x_h: list[float] = MISSING
    y_h: list[float] = MISSING
    x_k: list[float] = MISSING
    y_k: list[float] = MISSING
    step: float = MISSING
    max_designs: int = 5_000_000  # refuse grids larger than this before starting


@dataclass
class ClusterConfig:
    """Ward's method on the successes (Section 3.2); cut by count or, if set, by distance [mm]."""

    n_clusters: int = 5
    distance_threshold: float | None = None
    n_report: int = 4  # how many of the largest clusters the Table 2 comparison shows


@dataclass
class AnalyticConfig:
    failure_sample: int = 200  # failures analysed beside the successes, for contrast
    seed: int = 0


@dataclass
class StabilityConfig:
    """Re-simulate at dt / factor: every success, as many random failures, and the successes' grid
    neighbours (successes are rare, so a random sample of failures almost never shows the designs that
    *become* successes at a smaller dt; the neighbours are where they appear)."""

    factors: list[int] = field(default_factory=lambda: [2, 4])
    max_designs: int = 4000  # cap on successes (and as many failures) re-simulated
    neighbourhood: int = 1  # grid steps around each success re-simulated too (0: none)
    seed: int = 0


@dataclass
class ReplayConfig:
    """Which designs of a sweep get a Rerun recording in the run directory."""

    enabled: bool = True
    max_successes: int = 50  # every success up to this many (then the highest jumps)
    failures_per_kind: int = 2  # fell, no_liftoff, too_low, ...
    seed: int = 0


@dataclass
class CompareConfig:
    """`python -m pipeline.compare`: the same grid in several engines and timesteps."""

    engines: list[EngineName] = field(default_factory=lambda: [EngineName.pybullet, EngineName.mujoco, EngineName.ode])
    dts: list[float] = field(default_factory=lambda: [0.001, 0.0005])  # [s]


@dataclass
class RobustConfig:
    """The robust stage (conf/robust/default.yaml documents each range and why): an ensemble of full
    simulations per design, each with its own physical parameters drawn quasi-randomly around the
    nominal ones; p_success with a Wilson interval; designs sampled only while undecided."""

    enabled: bool = True
    seed: int = 0  # scrambles the Sobol sequence: the same seed gives byte-identical results
    pulley_tol: float = 0.5  # [mm] +- per pulley coordinate (x_h, y_h, x_k, y_k), uniform
    tension_rel: float = 0.05  # +- relative wire tension, uniform
    friction: list[float] = field(default_factory=lambda: [0.6, 1.0])  # ground friction mu, uniform
    wire_end_tol: float = 0.5  # [mm] +- per coordinate of the fixed wire ends P0a, P3a, uniform
    dt_factors: list[int] = field(default_factory=lambda: [1, 2])  # timesteps sim.dt / f, balanced over members
    p_min: float = 0.8  # a design is robust if its 95 % interval lies above this
    confidence: float = 0.95  # of the Wilson interval
    first_runs: int = 2  # runs per design in the first round
    round_runs: int = 4  # runs added per later round to designs whose interval straddles p_min
    max_runs: int = 64  # ensemble size cap per design (the Sobol sequence's length)
    sequential: bool = True  # false: every design entering gets max_runs (the "full" reference)
    screen: bool = True  # skip designs whose nominal run cannot succeed (see `screen_below`, `screen_above`)
    screen_below: float = 35.0  # [mm] skip if the nominal height is below threshold - this ...
    screen_above: float = 60.0  # [mm] ... or above threshold + this (no success there: measured)
    refine: int = 10  # the designs of highest p_low then get refine_runs runs (precise where it matters)
    refine_runs: int = 128  # runs of a refined design (members 0..refine_runs-1 of the same sequence)
    refine_rounds: int = 3  # refine again while the best designs include unrefined ones (winner's curse)
    chunk_size: int = 200  # designs per cached robust chunk (x their runs)
    tolerance_rhos: list[float] = field(default_factory=lambda: [0.0, 0.25, 0.5, 1.0, 2.0])  # [mm]
    tolerance_runs: int = 32  # runs per rho for the tolerance radius (common random numbers)
    recordings: int = 6  # ensemble members recorded side by side for the best robust design


@dataclass
class PipelineConfig(JumpConfig):
    grid: GridConfig = field(default_factory=GridConfig)
    cluster: ClusterConfig = field(default_factory=ClusterConfig)
    analytic: AnalyticConfig = field(default_factory=AnalyticConfig)
    stability: StabilityConfig = field(default_factory=StabilityConfig)
    replay: ReplayConfig = field(default_factory=ReplayConfig)
    executor: ExecutorConfig = field(default_factory=ExecutorConfig)
    compare: CompareConfig = field(default_factory=CompareConfig)
    robust: RobustConfig = field(default_factory=RobustConfig)
    chunk_size: int = 1000  # designs per cached simulation chunk
    cache_dir: str = MISSING  # shared by all runs


def jump_slice(cfg: PipelineConfig, dt: float | None = None) -> JumpConfig:
    """The part of the config a simulation depends on (not the single-jump `design`)."""
    sim = cfg.sim if dt is None else replace(cfg.sim, dt=dt)
    return JumpConfig(robot=cfg.robot, actuator=cfg.actuator, tendon=cfg.tendon, sim=sim, outcome=cfg.outcome,
                      design=DesignConfig(0.0, 0.0, 0.0, 0.0))


def axis_length(bounds: list[float], step: float) -> int:
    """How many grid values lo, lo + step, ... <= hi an axis holds (tolerant of 1.5 mm round-off)."""
    return int(math.floor((float(bounds[1]) - float(bounds[0])) / step + 1e-9)) + 1


# --- The paper's unknowns: sensitivity screening and calibration (issue 14; `pipeline.study.unknowns`). ---


@dataclass
class FrameConfig:
    """Where the paper's Sigma0 sits relative to ours: a design (x, y) of the paper is simulated at
    (s x + dx_mm, y + dy_mm), s = -1 if flip_x. Identity by default. Equivalent to shifting (and mirroring)
    the grid box; `pipeline.study.unknowns.grid_equivalent` writes that box."""

    dx_mm: float = 0.0
    dy_mm: float = 0.0
    flip_x: bool = False


@dataclass
class UnknownConfig:
    """One setting the paper does not state: a config key and its plausible range (conf/unknowns)."""

    key: str = MISSING  # dotted config key; a list element as `robot.stop_lower_deg.0`
    low: float | None = None  # continuous range [low, high] ...
    high: float | None = None
    log: bool = False  # ... sampled on a log scale
    choices: list[Any] | None = None  # or categorical
    engine: EngineName | None = None  # only meaningful in this engine (skipped in the others)
    reason: str = ""


@dataclass
class SensitivityConfig:
    """`python -m pipeline.sensitivity`: Morris elementary effects on a coarse grid (SALib)."""

    trajectories: int = 4  # r: the screening costs r * (k + 1) sweeps for k unknowns
    levels: int = 4
    seed: int = 0


@dataclass
class CalibrateConfig:
    """`python -m pipeline.calibrate`: Optuna TPE over the unknowns' ranges, objective vs the paper."""

    trials: int = 20  # trials to reach in the study (a resumed study runs only the missing ones)
    search: list[str] | None = None  # the unknowns searched (names in conf/unknowns); null = all; others at default
    seed: int = 0
    storage: str = "calibration.db"  # SQLite file in the run directory (resume: same hydra.run.dir)
    study_name: str = "calibrate"
    top: int = 3  # best trials re-run on `rerun_step` and in `second_engine`
    rerun_step: float = 1.5  # [mm] the paper grid
    second_engine: EngineName | None = EngineName.pybullet  # null: no second-engine check
    rerun: bool = True
    evaluate: bool = False  # no search: evaluate the config as composed (e.g. +calibrated=best) and stop
    setting_file: str | None = None  # with evaluate: a best.yaml merged onto the config first (any path)
    start_from: str | None = None  # a new study tries this best.yaml's setting second (after the default)
    w_count: float = 1.0  # weights of the objective's three terms
    w_means: float = 1.0
    w_sizes: float = 1.0
    max_distance: float = 10.0  # [paper SDs] cap per cluster mean (and the cost of a missing cluster)
    sweep_chunk: int = 200  # designs per cached chunk in these sweeps (spread small grids over the cores)


@dataclass
class StudyConfig(PipelineConfig):
    """The sweep's config plus the frame, the unknowns and the two studies over them."""

    frame: FrameConfig = field(default_factory=FrameConfig)
    unknowns: dict[str, UnknownConfig] = field(default_factory=dict)
    sensitivity: SensitivityConfig = field(default_factory=SensitivityConfig)
    calibrate: CalibrateConfig = field(default_factory=CalibrateConfig)


def register_schemas() -> None:
    store = ConfigStore.instance()
    store.store(name="jump_schema", node=JumpConfig)
    store.store(name="pipeline_schema", node=PipelineConfig)
    store.store(name="study_schema", node=StudyConfig)


class ConfigError(ValueError):
    """A configuration value that breaks a physical rule; the message names key, value and rule."""


def _require(ok: bool, key: str, value: object, rule: str) -> None:
    if not ok:
        raise ConfigError(f"{key}={value}: {rule}")


def validate(cfg: JumpConfig) -> None:
    """Reject physically impossible values with one readable line (the ConfigError message)."""
    robot = cfg.robot
    for name in ("trunk", "thigh", "shank", "foot", "actuator"):
        box = getattr(robot, name)
        for attr in ("width", "depth", "height", "mass"):
            value = getattr(box, attr)
            _require(math.isfinite(value) and value > 0, f"robot.{name}.{attr}", value, "must be > 0")
    for key in ("actuator_center", "p0a", "p3a"):
        value = list(getattr(robot, key))
        _require(len(value) == 2, f"robot.{key}", value, "must be [x, y] in mm")
    _require(0 <= robot.foot_behind_ankle < robot.foot.width, "robot.foot_behind_ankle", robot.foot_behind_ankle,
             f"must be in [0, robot.foot.width={robot.foot.width}) mm")
    _require(-1 <= robot.foot_side <= 1, "robot.foot_side", robot.foot_side, "must be in [-1, 1]")
    for key in ("crouch_deg", "stop_lower_deg", "stop_upper_deg"):
        value = list(getattr(robot, key))
        _require(len(value) == 3, f"robot.{key}", value, "must list three joint angles")
    for i in range(3):
        lo, hi, q0 = robot.stop_lower_deg[i], robot.stop_upper_deg[i], robot.crouch_deg[i]
        _require(lo < hi, f"robot.stop_lower_deg[{i}]", lo, f"must be below stop_upper_deg[{i}]={hi}")
        _require(lo <= q0 <= hi, f"robot.crouch_deg[{i}]", q0, f"must lie within the stops [{lo}, {hi}]")
    _require(robot.kp >= 0, "robot.kp", robot.kp, "must be >= 0")
    _require(robot.kd >= 0, "robot.kd", robot.kd, "must be >= 0")
    _require(cfg.actuator.tension >= 0, "actuator.tension", cfg.actuator.tension, "must be >= 0")
    _require(cfg.actuator.stroke > 0, "actuator.stroke", cfg.actuator.stroke, "must be > 0")
    sim = cfg.sim
    _require(0 < sim.dt <= 0.01, "sim.dt", sim.dt, "must be in (0, 0.01] s")
    _require(sim.max_time > 0, "sim.max_time", sim.max_time, "must be > 0")
    _require(sim.max_time / sim.dt <= 1e8, "sim.max_time", sim.max_time, "needs more than 1e8 steps at sim.dt")
    _require(sim.gravity > 0, "sim.gravity", sim.gravity, "must be > 0")
    _require(sim.friction >= 0, "sim.friction", sim.friction, "must be >= 0")
    _require(0 <= sim.restitution <= 1, "sim.restitution", sim.restitution, "must be in [0, 1]")
    _require(sim.solver_iterations >= 1, "sim.solver_iterations", sim.solver_iterations, "must be >= 1")
    _require(sim.max_joint_velocity > 0, "sim.max_joint_velocity", sim.max_joint_velocity, "must be > 0")
    _require(sim.slider_mass > 0, "sim.slider_mass", sim.slider_mass, "must be > 0")
    _require(sim.engine != EngineName.mujoco or sim.restitution == 0, "sim.restitution", sim.restitution,
             "must be 0 with sim.engine=mujoco (MuJoCo has no restitution)")
    _require(sim.engine != EngineName.mujoco or not sim.mujoco.warmstart or cfg.tendon.model != TendonModel.wire,
             "sim.mujoco.warmstart", sim.mujoco.warmstart, "must be false with tendon=wire: MuJoCo then runs designs "
             "side by side, and a warm start would make results depend on the batch")
    out = cfg.outcome
    _require(out.height_threshold >= 0, "outcome.height_threshold", out.height_threshold, "must be >= 0")
    _require(out.contact_distance >= 0, "outcome.contact_distance", out.contact_distance, "must be >= 0")
    _require(out.liftoff_timeout > 0, "outcome.liftoff_timeout", out.liftoff_timeout, "must be > 0")
    _require(out.settle_speed > 0, "outcome.settle_speed", out.settle_speed, "must be > 0")
    _require(out.settle_time > 0, "outcome.settle_time", out.settle_time, "must be > 0")
    _require(out.unstable_speed > 0, "outcome.unstable_speed", out.unstable_speed, "must be > 0")
    _require(out.unstable_penetration > 0, "outcome.unstable_penetration", out.unstable_penetration, "must be > 0")
    links = list(out.fall_links)
    _require(set(links) <= set(FALL_PARTS) and len(set(links)) == len(links), "outcome.fall_links", links,
             f"must name each of {list(FALL_PARTS)} at most once (the foot's contact is never a fall)")
    _require(("trunk" in links) == ("actuator" in links), "outcome.fall_links", links,
             "must hold trunk and actuator both or neither: they are one rigid body in every engine "
             "(pybullet's contact points do not say which of a link's boxes touched)")
    if isinstance(cfg, PipelineConfig):
        validate_pipeline(cfg)


def validate_pipeline(cfg: PipelineConfig) -> None:
    """The sweep's rules: a grid that exists and fits (checked before anything runs), sane stage settings."""
    grid = cfg.grid
    _require(math.isfinite(grid.step) and grid.step > 0, "grid.step", grid.step, "must be > 0 (mm)")
    _require(grid.max_designs >= 1, "grid.max_designs", grid.max_designs, "must be >= 1")
    n = 1
    for axis in ("x_h", "y_h", "x_k", "y_k"):
        bounds = list(getattr(grid, axis))
        _require(len(bounds) == 2, f"grid.{axis}", bounds, "must be [lower, upper] in mm")
        _require(all(math.isfinite(b) for b in bounds), f"grid.{axis}", bounds, "bounds must be finite")
        _require(bounds[0] <= bounds[1], f"grid.{axis}", bounds, "lower bound must not exceed the upper")
        n *= axis_length(bounds, grid.step)
    _require(n <= grid.max_designs, "grid.step", grid.step,
             f"gives {n:,} designs, more than grid.max_designs={grid.max_designs:,}")
    _require(cfg.chunk_size >= 1, "chunk_size", cfg.chunk_size, "must be >= 1")
    _require(bool(str(cfg.cache_dir).strip()), "cache_dir", cfg.cache_dir, "must be a directory path")
    _require(cfg.cluster.n_clusters >= 1, "cluster.n_clusters", cfg.cluster.n_clusters, "must be >= 1")
    _require(cfg.cluster.n_report >= 1, "cluster.n_report", cfg.cluster.n_report, "must be >= 1")
    dist = cfg.cluster.distance_threshold
    _require(dist is None or (math.isfinite(dist) and dist > 0), "cluster.distance_threshold", dist,
             "must be > 0 or null")
    _require(cfg.analytic.failure_sample >= 0, "analytic.failure_sample", cfg.analytic.failure_sample, "must be >= 0")
    _require(all(f >= 2 for f in cfg.stability.factors), "stability.factors", cfg.stability.factors,
             "must be integers >= 2")
    _require(cfg.stability.max_designs >= 0, "stability.max_designs", cfg.stability.max_designs, "must be >= 0")
    _require(cfg.replay.max_successes >= 0, "replay.max_successes", cfg.replay.max_successes, "must be >= 0")
    _require(cfg.replay.failures_per_kind >= 0, "replay.failures_per_kind", cfg.replay.failures_per_kind,
             "must be >= 0")
    rb = cfg.robust
    _require(0 < rb.p_min < 1, "robust.p_min", rb.p_min, "must be in (0, 1)")
    _require(0 < rb.confidence < 1, "robust.confidence", rb.confidence, "must be in (0, 1)")
    _require(rb.pulley_tol >= 0 and rb.wire_end_tol >= 0, "robust.pulley_tol", rb.pulley_tol, "tolerances must be >= 0")
    _require(0 <= rb.tension_rel < 1, "robust.tension_rel", rb.tension_rel, "must be in [0, 1)")
    _require(len(rb.friction) == 2 and 0 <= rb.friction[0] <= rb.friction[1], "robust.friction", rb.friction,
             "must be [lo, hi] with 0 <= lo <= hi")
    _require(1 <= rb.first_runs <= rb.max_runs, "robust.first_runs", rb.first_runs, "must be in [1, max_runs]")
    _require(rb.round_runs >= 1, "robust.round_runs", rb.round_runs, "must be >= 1")
    _require(rb.refine >= 0, "robust.refine", rb.refine, "must be >= 0")
    _require(rb.refine_runs >= rb.max_runs, "robust.refine_runs", rb.refine_runs, "must be >= max_runs")
    _require(rb.refine_rounds >= 1, "robust.refine_rounds", rb.refine_rounds, "must be >= 1")
    _require(rb.chunk_size >= 1, "robust.chunk_size", rb.chunk_size, "must be >= 1")
    ex = cfg.executor
    _require(ex.n_jobs != 0, "executor.n_jobs", ex.n_jobs, "must be >= 1 or negative")
    _require(ex.n_workers >= 1, "executor.n_workers", ex.n_workers, "must be >= 1")
    _require(ex.threads_per_worker >= 1, "executor.threads_per_worker", ex.threads_per_worker, "must be >= 1")
