"""Typed configuration: the schema every YAML in `conf/` is merged onto, one module per group, each field
with its rules (`pipeline.config.rules`). The YAML speaks the paper's units (mm, g, degrees); the run
specification (`pipeline.sim.spec.run_spec`) converts them to SI once."""

from pathlib import Path

from pipeline.config.actuator import ActuatorConfig, TendonConfig, TendonModel
from pipeline.config.build import Count, KitConfig, Measured, MeasuredFile
from pipeline.config.design import PARAMETERS, DesignConfig, GridConfig, axis_length
from pipeline.config.engines import ENGINES, Engine, EngineName, MujocoSettings, OdeSettings
from pipeline.config.outcome import FALL_PARTS, OutcomeConfig
from pipeline.config.procedure import ProcedureConfig
from pipeline.config.robot import BoxConfig, RobotConfig
from pipeline.config.root import (
    BuildConfig,
    JumpConfig,
    JumpOptions,
    OneJumpConfig,
    OptimizeStudyConfig,
    PipelineConfig,
    ProcedureStudyConfig,
    StudyConfig,
    register_schemas,
    validate,
)
from pipeline.config.rules import ConfigError
from pipeline.config.search import OptimizeConfig, SearchParameter, search_values, with_search
from pipeline.config.sim import SimConfig
from pipeline.config.study import (
    AnalyticConfig,
    ClusterConfig,
    CompareConfig,
    ExecutorConfig,
    ExecutorKind,
    MarginConfig,
    ReplayConfig,
    RobustConfig,
    StabilityConfig,
)
from pipeline.config.unknowns import CalibrateConfig, FrameConfig, SensitivityConfig, UnknownConfig

CONF_DIR = str(Path(__file__).resolve().parents[2] / "conf")  # the YAML files (a checkout's conf/)

__all__ = [
    "CONF_DIR", "ENGINES", "FALL_PARTS", "PARAMETERS", "ActuatorConfig", "AnalyticConfig", "BoxConfig", "BuildConfig",
    "Count", "KitConfig", "Measured", "MeasuredFile",
    "CalibrateConfig", "ClusterConfig", "CompareConfig", "ConfigError", "DesignConfig", "Engine", "EngineName",
    "ExecutorConfig", "ExecutorKind", "FrameConfig", "GridConfig", "JumpConfig", "JumpOptions", "MarginConfig",
    "MujocoSettings", "OdeSettings", "OneJumpConfig", "OptimizeConfig", "OptimizeStudyConfig", "OutcomeConfig",
    "PipelineConfig", "ProcedureConfig", "ProcedureStudyConfig", "ReplayConfig", "RobotConfig", "RobustConfig",
    "SearchParameter", "SensitivityConfig", "SimConfig", "StabilityConfig", "StudyConfig", "TendonConfig",
    "TendonModel", "UnknownConfig", "axis_length", "register_schemas", "search_values", "with_search", "validate",
]
