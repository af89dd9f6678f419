"""Shared fixtures: configurations composed exactly as the command line composes them."""

from __future__ import annotations

import pytest
from omegaconf import OmegaConf

from pipeline.cli import compose_config
from pipeline.config import JumpConfig
from pipeline.model.robot import Robot, build_robot


def jump_config(*overrides: str) -> JumpConfig:
    return OmegaConf.to_object(compose_config("jump", list(overrides)))


@pytest.fixture(scope="session")
def cfg() -> JumpConfig:
    return jump_config()


@pytest.fixture(scope="session")
def robot(cfg: JumpConfig) -> Robot:
    return build_robot(cfg.robot)
