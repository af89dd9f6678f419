"""Shared fixtures: configurations composed exactly as the command line composes them."""

from __future__ import annotations

import pytest
from omegaconf import OmegaConf

from pipeline.cli import compose_config
from pipeline.config import JumpConfig, PipelineConfig
from pipeline.model.robot import Robot, build_robot
from pipeline.sim.spec import RunSpec, run_spec


def jump_config(*overrides: str) -> JumpConfig:
    return OmegaConf.to_object(compose_config("jump", list(overrides)))


def jump_spec(*overrides: str) -> RunSpec:
    """The run specification of `python -m pipeline.jump` with these overrides."""
    return run_spec(jump_config(*overrides))


def study(cfg: PipelineConfig, out, log=print) -> dict:
    """What `python -m pipeline` does with a composed config: run the study, write it into `out`."""
    from pipeline.studies import sweep

    return sweep.write(out, sweep.run(cfg, log=log), log)


@pytest.fixture(scope="session")
def cfg() -> JumpConfig:
    return jump_config()


@pytest.fixture(scope="session")
def robot(cfg: JumpConfig) -> Robot:
    return build_robot(cfg.robot)


# The study best.yaml came from: MuJoCo alone, Table 1's robot as its start (conf/optimize.yaml's header). Tests of
# the search run it small; the default study's start and other engines are tested on their own.
ONE_ENGINE_STUDY = ["optimize.engines=[]", "optimize.paired=false", "optimize.study_name=optimize", "~optimized"]
