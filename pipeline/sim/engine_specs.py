"""Run specifications of one config in other engines, each with that engine's own settings
(`conf/sim/<engine>.yaml`): what the cross-engine studies run."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from pathlib import Path

from omegaconf import OmegaConf

from pipeline.config import CONF_DIR, JumpConfig, SimConfig
from pipeline.sim.spec import RunSpec, run_spec


def engine_sim(engine: str, dt: float | None = None) -> SimConfig:
    """`conf/sim/<engine>.yaml` on the typed schema: an engine's own settings, for runs in other engines; at `dt`
    if given (a command's sim.dt: every engine of one command steps alike)."""
    merged = OmegaConf.merge(OmegaConf.structured(SimConfig), OmegaConf.load(Path(CONF_DIR) / "sim" / f"{engine}.yaml"))
    sim = OmegaConf.to_object(merged)
    return sim if dt is None else dataclasses.replace(sim, dt=dt)


def engine_specs(cfg: JumpConfig, engines: Iterable[object]) -> dict[str, RunSpec]:
    """Each engine's run of `cfg` with that engine's own settings, at cfg's timestep (no design)."""
    return {str(e): run_spec(dataclasses.replace(cfg, sim=engine_sim(str(e), cfg.sim.dt)))
            .sweep_key() for e in engines}
