"""`python -m pipeline.build [overrides]`: a robot's build kit into its run directory: the build sheet (PDF,
SVG), a DXF per link plate, the robot as URDF and MJCF. The expected p_success comes from conf/measured.yaml,
for the robot its record composes; any other robot's sheet says "not measured"."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path

import yaml
from hydra import compose
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from pipeline import cli
from pipeline.config import CONF_DIR, BuildConfig, ConfigError, Measured, MeasuredFile
from pipeline.config.rules import check_tree
from pipeline.ensembles.ensemble import wilson
from pipeline.kit import Reliability, Specs, kit_problem, write_kit
from pipeline.sim.checks import check_jump_inputs
from pipeline.sim.engine_specs import engine_sim
from pipeline.sim.libraries import library_problem
from pipeline.sim.spec import run_spec

MEASURED = Path(CONF_DIR) / "measured.yaml"
SAME = ("robot", "design", "actuator", "tendon", "outcome", "robust")  # a record's robot equals the config's in these
MODEL_ENGINES = ("mujoco", "pybullet")  # the MJCF's and the URDF's


def about(cfg: BuildConfig) -> str:
    return """python -m pipeline.build [key=value ...]: a robot's build kit, any robot and design (+optimized=<name>
included). Writes into outputs/build/<date>/<time>_<overrides>/: sheet.pdf (page 1 the numbers to build and
set: stops, wire length and travel, tension and supply pressure, tolerances, expected p_success, differences
from Table 1; then each link plate at 1:1 with its holes dimensioned from its joint; a 50 mm check ruler on
every page), sheet_<page>.svg, parts/<link>.dxf (plates for a laser cutter, mm), jumpwire.urdf and
jumpwire.xml (MJCF). p_success is quoted from conf/measured.yaml for the robot a record there composes.

Cost: one nominal jump and the drawings, a few seconds (plus the start-up).

Examples:
  python -m pipeline.build +optimized=best              the shipped winner (make build)
  python -m pipeline.build design=cluster3              Table 1's robot at Table 2's cluster 3
  python -m pipeline.build robot=scaled actuator=strong your own robot"""


def load_measured(path: Path = MEASURED) -> dict[str, Measured]:
    """The records of conf/measured.yaml on their schema, checked (ConfigError naming the file)."""
    try:
        records = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(MeasuredFile),
                                                      {"records": OmegaConf.load(path)}))
        check_tree(records, "records.")
    except (OmegaConfBaseException, ValueError, OSError, yaml.YAMLError) as err:
        raise ConfigError(f"{path.name}: {cli.one_line(err)}") from err
    return records.records


def measured_for(cfg: BuildConfig, records: dict[str, Measured], composer: Callable[[list[str]], DictConfig],
                 group: str) -> Reliability | None:
    """The record whose overrides compose this robot (its sections `SAME` and the timestep equal), as the
    sheet quotes it; None if no record does."""
    for record in records.values():
        other: BuildConfig = OmegaConf.to_object(composer(list(record.overrides)))
        if all(getattr(other, s) == getattr(cfg, s) for s in SAME) and other.sim.dt == cfg.sim.dt:
            engines = {}
            for engine, count in record.engines.items():
                low, high = wilson(count.successes, count.runs, cfg.robust.confidence)
                engines[engine] = (count.successes, count.runs, float(low), float(high))
            return Reliability(record.source, engines, group)
    return None


def check_inputs(cfg: BuildConfig) -> None:
    """One jump's checks, the model files' engines, a kit that can be drawn, and conf/measured.yaml."""
    check_jump_inputs(cfg)
    for engine in MODEL_ENGINES:
        problem = library_problem(engine, "the kit's model files")
        if problem is not None:
            raise ConfigError(problem)
    problem = kit_problem(cfg, run_spec(cfg))
    if problem is not None:  # worded for the design and for each kit key, so the one typed is named
        d = cfg.design
        keys = [("design", f"({d.x_h:g}, {d.y_h:g}, {d.x_k:g}, {d.y_k:g})"),
                *((f"kit.{f.name}", getattr(cfg.kit, f.name)) for f in dataclasses.fields(cfg.kit))]
        raise ConfigError(f"{keys[0][0]}={keys[0][1]}: {problem}", [(k, str(v), problem) for k, v in keys])
    for name, record in load_measured().items():
        try:
            cli.compose_config("build", list(record.overrides))
        except (OmegaConfBaseException, ValueError) as err:
            raise ConfigError(f"{MEASURED.name}: {name}.overrides={list(record.overrides)}: {cli.one_line(err)}"
                              ) from err


def specs_of(cfg: BuildConfig) -> Specs:
    """The nominal jump's run and the model files' (each engine with its own settings at cfg's timestep)."""
    engine = {e: run_spec(dataclasses.replace(cfg, sim=engine_sim(e, cfg.sim.dt))) for e in MODEL_ENGINES}
    return Specs(run_spec(cfg), engine["mujoco"], engine["pybullet"])


def _task(dcfg: DictConfig) -> None:
    cfg: BuildConfig = OmegaConf.to_object(dcfg)
    out = Path(HydraConfig.get().runtime.output_dir)
    group = HydraConfig.get().runtime.choices.get("robust", "?")
    measured = measured_for(cfg, load_measured(), lambda o: compose("build", overrides=o), group)
    written = write_kit(out, cfg, specs_of(cfg), measured)
    shown = out.relative_to(Path.cwd()) if out.is_relative_to(Path.cwd()) else out
    print(f"[build] p_success {'from conf/measured.yaml' if measured else 'not measured'}; {len(written)} files in "
          f"{shown}/: {', '.join(str(p.relative_to(out)) for p in written)}")


def main() -> None:
    cli.run("build", _task, check_inputs, about=about)


if __name__ == "__main__":
    main()
