"""`make smoke`'s promise: its grid (conf/grid/first_look.yaml) shows the study at work in MuJoCo, with
successes, a cluster of them and a design that succeeds under the robust ensemble."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
from omegaconf import OmegaConf

from pipeline.cli import compose_config
from pipeline.config import PipelineConfig
from pipeline.ensembles import ensemble as ens
from pipeline.model.design import PARAMETERS, design_of, make_grid
from pipeline.runs.cluster import cluster
from pipeline.runs.filter import successes
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import run_spec

ROOT = Path(__file__).resolve().parents[1]


def test_make_smoke_runs_the_first_look_grid():
    recipe = re.search(r"^smoke:.*\n((?:\t.*\n)+)", (ROOT / "Makefile").read_text(), re.M)
    assert recipe and "grid=first_look" in recipe.group(1) and "sim=mujoco" in recipe.group(1)


def test_first_look_finds_successes_a_cluster_and_a_reliable_design():
    cfg: PipelineConfig = OmegaConf.to_object(compose_config("pipeline", ["grid=first_look", "sim=mujoco",
                                                                           "robust=quick"]))
    spec = run_spec(cfg).sweep_key()
    designs = make_grid(cfg.grid)
    assert len(designs) == 81
    nominal = pd.DataFrame([o.as_row() for o, _ in Jumper(spec).run_many(
        [design_of(r) for _, r in designs.iterrows()])])
    outcomes = pd.concat([designs, nominal], axis=1)
    ok = successes(outcomes, cfg.outcome.height_threshold)
    assert len(ok) >= 4
    labels = cluster(cfg.cluster, ok)
    assert labels["cluster"].value_counts().max() >= 2  # a cluster, not only singletons
    table = ens.robust_chunk(cfg.robust, spec, ok[["design_id", *PARAMETERS]].reset_index(drop=True))
    assert table["p_success"].max() > 0
