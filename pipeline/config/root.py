"""The three configs the entry points compose: one jump, the sweep, and the studies of the unknowns."""

from __future__ import annotations

from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf

from pipeline.config.actuator import ActuatorConfig, TendonConfig
from pipeline.config.design import DesignConfig, GridConfig
from pipeline.config.engines import ENGINES
from pipeline.config.outcome import OutcomeConfig
from pipeline.config.procedure import ProcedureConfig
from pipeline.config.robot import RobotConfig, outside
from pipeline.config.rules import MISSING, ConfigError, at_least, check_tree, checked, require, text
from pipeline.config.search import OptimizeConfig, SearchParameter, get_key, with_search
from pipeline.config.sim import SimConfig
from pipeline.config.study import (
    AnalyticConfig,
    ClusterConfig,
    CompareConfig,
    ExecutorConfig,
    ReplayConfig,
    RobustConfig,
    StabilityConfig,
)
from pipeline.config.unknowns import CalibrateConfig, FrameConfig, SensitivityConfig, UnknownConfig


@dataclass
class JumpConfig:
    robot: RobotConfig = field(default_factory=RobotConfig)
    actuator: ActuatorConfig = field(default_factory=ActuatorConfig)
    tendon: TendonConfig = field(default_factory=TendonConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    outcome: OutcomeConfig = field(default_factory=OutcomeConfig)
    design: DesignConfig = field(default_factory=DesignConfig)

    def validate(self, prefix: str) -> None:
        engine = ENGINES[str(self.sim.engine)]
        if engine.check is not None:
            engine.check(self.sim, self)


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
    chunk_size: int = checked(1000, at_least(1))  # designs per cached simulation chunk
    cache_dir: str = checked(MISSING, text())  # shared by all runs

    def validate(self, prefix: str) -> None:
        super().validate(prefix)
        (_, hip), (_, knee), _ = self.robot.joints_mm()
        for axis, joint, name in (("y_h", hip, "hip"), ("y_k", knee, "knee")):
            lo, hi = (float(v) for v in getattr(self.grid, axis))
            require(lo >= joint or hi <= joint, f"grid.{axis}", [lo, hi], f"crosses the {name} at {joint:g} mm: "
                    "a pulley box lies on one side of its joint (the robot's pulley regions: conf/robot)")


@dataclass
class StudyConfig(PipelineConfig):
    """The sweep's config plus the frame, the unknowns and the two studies over them."""

    frame: FrameConfig = field(default_factory=FrameConfig)
    unknowns: dict[str, UnknownConfig] = field(default_factory=dict)
    sensitivity: SensitivityConfig = field(default_factory=SensitivityConfig)
    calibrate: CalibrateConfig = field(default_factory=CalibrateConfig)

    def validate(self, prefix: str) -> None:
        super().validate(prefix)
        schema = OmegaConf.structured(self)
        for name, unknown in self.unknowns.items():
            require(_names_key(schema, unknown.key), f"unknowns.{name}.key", unknown.key, "names no key of the config")
        names = list(self.calibrate.search or [])
        missing = [n for n in names if n not in self.unknowns]
        require(not missing, "calibrate.search", names, f"{', '.join(missing)} not in the unknowns "
                f"({', '.join(self.unknowns) or 'none'})")


@dataclass
class ProcedureStudyConfig(PipelineConfig):
    """The sweep's config plus Section 4's design procedure (`python -m pipeline.design`)."""

    procedure: ProcedureConfig = field(default_factory=ProcedureConfig)


@dataclass
class OptimizeStudyConfig(JumpConfig):
    """One robot and design (the search's start) plus the robust group's factors, the search space and
    the search's settings (`python -m pipeline.optimize`)."""

    robust: RobustConfig = field(default_factory=RobustConfig)
    executor: ExecutorConfig = field(default_factory=ExecutorConfig)
    search: dict[str, SearchParameter] = field(default_factory=dict)
    optimize: OptimizeConfig = field(default_factory=OptimizeConfig)

    def validate(self, prefix: str) -> None:
        super().validate(prefix)
        require(bool(self.search), "search", {}, "names no parameter to search")
        for name, p in self.search.items():
            for what, key in (("key", p.key), *(("moves", k) for k in p.moves), *(("scales", k) for k in p.scales)):
                try:
                    value = get_key(self, key)
                except KeyError:
                    value = KeyError
                require(value is not KeyError, f"search.{name}.{what}", key, "names no key of the config")
                require(isinstance(value, int | float), f"search.{name}.{what}", key,
                        f"holds {value}, not a number to start from")
        for name, p in self.search.items():  # each end of each range, the others as configured: a valid robot
            for end in ("low", "high"):
                try:
                    self.trial_checks(with_search(self, self.search, {name: getattr(p, end)}))
                except ConfigError as err:
                    raise ConfigError(f"search.{name}.{end}={getattr(p, end):g}: gives {err}") from None

    @staticmethod
    def trial_checks(cfg: JumpConfig) -> None:
        """What a trial's robot and design must pass: every rule of the robot, and pulleys its links reach."""
        check_tree(cfg.robot, "robot.")
        check_tree(cfg.actuator, "actuator.")
        robot, d = cfg.robot, cfg.design
        (_, hip), (_, knee), _ = robot.joints_mm()
        boxes = robot.link_boxes()
        for name, link, point in (("P1a", "thigh", (d.x_h, d.y_h - hip)), ("P2a", "shank", (d.x_k, d.y_k - knee))):
            off = outside(point, boxes[link])
            require(off <= robot.lever, "design", [d.x_h, d.y_h, d.x_k, d.y_k], f"puts {name} {off:g} mm off the "
                    f"{link}, beyond robot.lever={robot.lever:g} mm")


def _names_key(schema: object, key: str) -> bool:
    try:
        return OmegaConf.select(schema, key, throw_on_missing=False, default=KeyError) is not KeyError
    except Exception:  # an index into a non-list, a malformed key
        return False


def register_schemas() -> None:
    store = ConfigStore.instance()
    store.store(name="jump_schema", node=JumpConfig)
    store.store(name="pipeline_schema", node=PipelineConfig)
    store.store(name="study_schema", node=StudyConfig)
    store.store(name="procedure_schema", node=ProcedureStudyConfig)
    store.store(name="optimize_schema", node=OptimizeStudyConfig)


def validate(cfg: JumpConfig) -> None:
    """Every rule of every group of `cfg` (ConfigError, one line, at the first broken one)."""
    check_tree(cfg)
