"""The configs the entry points compose: one jump, the sweep, the studies of the unknowns, Section 4's
procedure and the search for a robot that lands."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from pipeline.config.actuator import ActuatorConfig, TendonConfig
from pipeline.config.build import KitConfig
from pipeline.config.design import DesignConfig, GridConfig
from pipeline.config.engines import ENGINES
from pipeline.config.outcome import OutcomeConfig
from pipeline.config.procedure import ProcedureConfig
from pipeline.config.robot import RobotConfig
from pipeline.config.rules import (
    MISSING,
    ConfigError,
    at_least,
    check_tree,
    checked,
    field_at,
    free,
    path,
    require,
    rules_of,
    shown,
)
from pipeline.config.search import OptimizeConfig, SearchParameter, get_key, with_search
from pipeline.config.sim import SimConfig
from pipeline.config.study import (
    AnalyticConfig,
    ClusterConfig,
    CompareConfig,
    ExecutorConfig,
    MarginConfig,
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
        check_design(self.robot, self.design, f"{prefix}design.")


PULLEYS = (("P1a", "thigh", "hip", "x_h", "y_h"), ("P2a", "shank", "knee", "x_k", "y_k"))


def _reach(robot: RobotConfig, link: str) -> tuple[float, float, float, float]:
    """Where an attachment on `link` may sit (x_lo, x_hi, y_lo, y_hi) [mm] from its proximal joint: the link's
    box widened by robot.lever."""
    x_lo, x_hi, y_lo, y_hi = robot.link_boxes()[link]
    return x_lo - robot.lever, x_hi + robot.lever, y_lo - robot.lever, y_hi + robot.lever


def _where(value: float, joint: str) -> str:
    return f"{abs(value):g} mm {'above' if value >= 0 else 'below'} the {joint}"


def check_design(robot: RobotConfig, design: DesignConfig, at: str) -> None:
    """Each pulley of a design within its link's reach (one line naming the coordinate that leaves it)."""
    (_, hip), (_, knee), _ = robot.joints_mm()
    for (name, link, joint, x_key, y_key), origin in zip(PULLEYS, (hip, knee), strict=True):
        x_lo, x_hi, y_lo, y_hi = _reach(robot, link)
        x, y = getattr(design, x_key), getattr(design, y_key) - origin
        off_x, off_y = max(x_lo - x, x - x_hi, 0.0), max(y_lo - y, y - y_hi, 0.0)
        if off_x or off_y:
            key, off = (x_key, off_x) if off_x >= off_y else (y_key, off_y)
            where = _where(y, joint) if key == y_key else f"{x:g} mm across the {link} from the {joint}"
            require(False, f"{at}{key}", getattr(design, key), f"puts {name} {where}, {off + robot.lever:g} mm off "
                    f"the {link}, beyond robot.lever={robot.lever:g} mm (design=middle is the middle of the robot's "
                    "pulley regions)")


def check_grid(robot: RobotConfig, grid: GridConfig, at: str) -> None:
    """Every pulley of a grid box on one side of its joint and within its link's reach."""
    (_, hip), (_, knee), _ = robot.joints_mm()
    for (_, link, joint, x_key, y_key), origin in zip(PULLEYS, (hip, knee), strict=True):
        x_lo, x_hi, y_lo, y_hi = _reach(robot, link)
        lo, hi = (float(v) for v in getattr(grid, y_key))
        require(lo >= origin or hi <= origin, f"{at}{y_key}", [lo, hi], f"crosses the {joint} at {origin:g} mm: a "
                "pulley box lies on one side of its joint (the robot's pulley regions: conf/robot)")
        for key, (low, high), shift in ((x_key, (x_lo, x_hi), 0.0), (y_key, (y_lo, y_hi), origin)):
            lo, hi = (float(v) - shift for v in getattr(grid, key))
            off = max(low - lo, hi - high, 0.0)
            end = lo if low - lo >= hi - high else hi
            where = _where(end, joint) if key == y_key else f"{end:g} mm across the {link} from the {joint}"
            require(off == 0, f"{at}{key}", [float(v) for v in getattr(grid, key)], f"reaches {where}, "
                    f"{off + robot.lever:g} mm off the {link}, beyond robot.lever={robot.lever:g} mm (the robot's "
                    f"pulley regions: ${{jw.pulleys:{key}}})")


@dataclass
class JumpOptions:
    """What `python -m pipeline.jump` writes besides its printed outcome."""

    record: bool = checked(False, free())  # the jump's Rerun recording, into a run directory (conf/jump.yaml)


@dataclass
class OneJumpConfig(JumpConfig):
    """One jump's config plus the entry point's own options (`python -m pipeline.jump`)."""

    jump: JumpOptions = field(default_factory=JumpOptions)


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
    cache_dir: str = checked(MISSING, path("dir"))  # shared by all runs

    def validate(self, prefix: str) -> None:
        super().validate(prefix)
        check_grid(self.robot, self.grid, f"{prefix}grid.")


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
            self._check_unknown(schema, f"{prefix}unknowns.{name}.", unknown)
        self._check_search(prefix)
        c = self.calibrate
        if c.rerun and c.top and not c.evaluate and c.rerun_step is not None and c.rerun_step != self.grid.step:
            self.grid.check_step(c.rerun_step, f"{prefix}calibrate.rerun_step", f"{prefix}grid.")

    def rerun_step(self) -> float:
        """The re-runs' grid step: `calibrate.rerun_step`, by default half the search grid's (always on its box)."""
        return self.grid.step / 2 if self.calibrate.rerun_step is None else self.calibrate.rerun_step

    def _check_unknown(self, schema: DictConfig, at: str, u: UnknownConfig) -> None:
        """The key names one value of a sweep's config, the engine mark matches an engine's own block, and
        each end of the range (each choice) is a value that key accepts."""
        key, key_at = u.key, f"{at}key"
        require(key.split(".")[0] not in STUDY_GROUPS, key_at, key, "names a setting of the studies, not of a sweep")
        try:
            node = OmegaConf.select(schema, key, throw_on_missing=False, default=KeyError)
        except OmegaConfBaseException:  # an index into a non-list, a malformed key
            node = KeyError
        require(node is not KeyError, key_at, key, "names no key of the config")
        require(not isinstance(node, DictConfig), key_at, key, "names a group of keys, not one value")
        own = next((e.name for e in ENGINES.values() if e.settings is not None and key.startswith(f"sim.{e.name}.")),
                   None)
        if own is not None:
            require(str(u.engine) == own, f"{at}engine", u.engine, f"must be {own}: {key_at}={key} is read by {own} "
                    "only", also=[(key_at, key, f"is read by {own} only, not by {at}engine={u.engine}")])
        for choice in u.choices or []:
            problem = _refused(self, schema, key, choice)
            require(problem is None, f"{at}choices", u.choices,
                    f"holds {shown(choice)}, not a value of {key}: {problem}")
        for name, end in (() if u.choices is not None else (("low", u.low), ("high", u.high))):
            problem = _refused(self, schema, key, end)
            require(problem is None, f"{at}{name}", end, f"{key}={shown(end)}: {problem}")

    def _check_search(self, prefix: str) -> None:
        search = f"{prefix}calibrate.search"
        names = list(self.calibrate.search or [])
        missing = [n for n in names if n not in self.unknowns]
        require(not missing, search, names, f"{', '.join(missing)} not in the unknowns "
                f"({', '.join(self.unknowns) or 'none'})")
        engine = str(self.sim.engine)
        other = [n for n in names if self.unknowns[n].engine not in (None, self.sim.engine)]
        marks = ", ".join(f"{prefix}unknowns.{n}.engine={self.unknowns[n].engine}" for n in other)
        them = "them" if len(other) > 1 else "it"
        require(not other, search, names, f"{', '.join(other)}: sim.engine={engine} does not read {them} ({marks})",
                also=[(f"{prefix}sim.engine", engine, f"does not read {', '.join(other)} of {search} ({marks})")])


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
    margin: MarginConfig = field(default_factory=MarginConfig)  # `python -m pipeline.margin`

    def validate(self, prefix: str) -> None:
        super().validate(prefix)
        require(not ENGINES[str(self.sim.engine)].held_out, f"{prefix}sim.engine", self.sim.engine,
                "is held out: no search runs in it (optimize.verify checks the winner there)")
        require(bool(self.search), f"{prefix}search", {}, "names no parameter to search")
        require(self.optimize.final_seed != self.robust.seed, f"{prefix}optimize.final_seed", self.optimize.final_seed,
                f"must differ from robust.seed={self.robust.seed}: the re-runs' members would be the search's own")
        for name, p in self.search.items():
            for what, key in (("key", p.key), *(("moves", k) for k in p.moves), *(("scales", k) for k in p.scales)):
                at = f"{prefix}search.{name}.{what}"
                try:
                    value = get_key(self, key)
                except KeyError:
                    require(False, at, key, "names no key of the config")
                require(isinstance(value, int | float), at, key,
                        f"holds {value}, not a number to start from")
        for name, p in self.search.items():  # each end of each range, the others as configured: a valid robot
            for end in ("low", "high"):
                try:
                    self.trial_checks(with_search(self, self.search, {name: getattr(p, end)}))
                except ConfigError as err:
                    raise ConfigError(f"{prefix}search.{name}.{end}={getattr(p, end):g}: gives {err}") from None

    @staticmethod
    def trial_checks(cfg: JumpConfig) -> None:
        """What a trial's robot and design must pass: every rule of the robot, and pulleys its links reach."""
        check_tree(cfg.robot, "robot.")
        check_tree(cfg.actuator, "actuator.")
        check_design(cfg.robot, cfg.design, "design.")


@dataclass
class BuildConfig(JumpConfig):
    """One robot and design, the tolerances it is checked at (the robust group) and what its parts need
    beyond the model (`python -m pipeline.build`)."""

    robust: RobustConfig = field(default_factory=RobustConfig)
    kit: KitConfig = field(default_factory=KitConfig)


STUDY_GROUPS = ("unknowns", "sensitivity", "calibrate")  # the studies' own settings: no unknown sets one


def _refused(cfg: object, schema: DictConfig, key: str, value: object) -> str | None:
    """Why `key` of the config cannot hold `value` (its type or its field's rules), or None. `schema` (the
    config as an OmegaConf node) is changed for the test and restored."""
    owner, f, index = field_at(cfg, key)
    whole = key.rsplit(".", 1)[0] if index is not None else key
    try:
        OmegaConf.update(schema, key, value, merge=False)
        typed = OmegaConf.select(schema, whole)
        typed = OmegaConf.to_container(typed) if OmegaConf.is_config(typed) else typed
    except (OmegaConfBaseException, ValueError) as err:
        return str(err).splitlines()[0]
    finally:
        original = getattr(owner, f.name)
        OmegaConf.update(schema, whole, list(original) if isinstance(original, list) else original, merge=False)
    broken = next((r for r in rules_of(f) if not r.ok(typed)), None)
    return None if broken is None else broken.text


SCHEMAS = {"jump_schema": OneJumpConfig, "pipeline_schema": PipelineConfig, "study_schema": StudyConfig,
           "procedure_schema": ProcedureStudyConfig, "optimize_schema": OptimizeStudyConfig,
           "build_schema": BuildConfig}
SCHEMA_OF = {"jump": "jump_schema", "pipeline": "pipeline_schema", "calibrate": "study_schema",
             "sensitivity": "study_schema", "procedure": "procedure_schema", "optimize": "optimize_schema",
             "margin": "optimize_schema", "build": "build_schema"}  # the schema conf/<entry>.yaml's defaults name


@functools.cache  # once per process: storing converts each schema, and the nodes outlive every composition
def _schema_nodes() -> dict[str, object]:
    if not OmegaConf.has_resolver("jumpwire.if"):  # a value chosen by a flag, e.g. the run directory of a jump
        OmegaConf.register_new_resolver("jumpwire.if", lambda flag, yes, no: yes if flag else no)
    store = ConfigStore.instance()
    for name, schema in SCHEMAS.items():
        store.store(name=name, node=schema)
    return {f"{name}.yaml": store.repo[f"{name}.yaml"] for name in SCHEMAS}


def register_schemas(config_name: str | None = None) -> None:
    """Hydra's ConfigStore holds the schema conf/<config_name>.yaml names, and no other of ours (Hydra
    deep-copies the whole store at every composition: a quarter of its time with all six); for a config not in
    SCHEMA_OF, or none, all of them."""
    repo = ConfigStore.instance().repo
    own = SCHEMA_OF.get(config_name or "")
    for file, node in _schema_nodes().items():
        if own is None or file == f"{own}.yaml":
            repo[file] = node
        else:
            repo.pop(file, None)


def validate(cfg: JumpConfig) -> None:
    """Every rule of every group of `cfg` (ConfigError, one line, at the first broken one)."""
    check_tree(cfg)
