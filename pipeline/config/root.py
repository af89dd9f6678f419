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
from pipeline.config.robot import RobotConfig
from pipeline.config.rules import MISSING, at_least, check_tree, checked, require, text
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
            key = unknown.key
            found = True
            try:
                found = OmegaConf.select(schema, key, throw_on_missing=False, default=KeyError) is not KeyError
            except Exception:  # an index into a non-list, a malformed key
                found = False
            require(found, f"unknowns.{name}.key", key, "names no key of the config")
        names = list(self.calibrate.search or [])
        missing = [n for n in names if n not in self.unknowns]
        require(not missing, "calibrate.search", names, f"{', '.join(missing)} not in the unknowns "
                f"({', '.join(self.unknowns) or 'none'})")


@dataclass
class ProcedureStudyConfig(PipelineConfig):
    """The sweep's config plus Section 4's design procedure (`python -m pipeline.design`)."""

    procedure: ProcedureConfig = field(default_factory=ProcedureConfig)


def register_schemas() -> None:
    store = ConfigStore.instance()
    store.store(name="jump_schema", node=JumpConfig)
    store.store(name="pipeline_schema", node=PipelineConfig)
    store.store(name="study_schema", node=StudyConfig)
    store.store(name="procedure_schema", node=ProcedureStudyConfig)


def validate(cfg: JumpConfig) -> None:
    """Every rule of every group of `cfg` (ConfigError, one line, at the first broken one)."""
    check_tree(cfg)
