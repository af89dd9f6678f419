"""Run specifications of one config in other engines, each with that engine's own settings
(`conf/sim/<engine>.yaml`): what the cross-engine studies run."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from pathlib import Path

from omegaconf import OmegaConf

from pipeline.config import CONF_DIR, JumpConfig, SimConfig
from pipeline.sim.spec import RunSpec, run_spec


def engine_sim(engine: str) -> SimConfig:
    """`conf/sim/<engine>.yaml` on the typed schema: an engine's own settings, for runs in other engines."""
    merged = OmegaConf.merge(OmegaConf.structured(SimConfig), OmegaConf.load(Path(CONF_DIR) / "sim" / f"{engine}.yaml"))
    return OmegaConf.to_object(merged)


def engine_specs(cfg: JumpConfig, engines: Iterable[object]) -> dict[str, RunSpec]:
    """Each engine's run of `cfg` with that engine's own settings, at cfg's timestep (no design)."""
    return {str(e): run_spec(dataclasses.replace(cfg, sim=dataclasses.replace(engine_sim(str(e)), dt=cfg.sim.dt)))
            .sweep_key() for e in engines}
