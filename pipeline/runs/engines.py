"""Stage: the paper's four Table 2 cluster means (placed on the robot's links) in every engine, at the study's
timestep."""

from __future__ import annotations

import pandas as pd

from pipeline.config import DesignConfig
from pipeline.sim.engine import EngineUnavailable
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import RunSpec


def paper_means_in_engines(specs: dict[str, RunSpec]) -> pd.DataFrame:
    """The paper's cluster means run with each engine's own settings (`specs`: engine -> its run); an engine
    whose library cannot be loaded here is listed as unavailable."""
    rows = []
    for engine, spec in specs.items():
        dt_ms = spec.dt * 1e3
        jumper = Jumper(spec)
        means = spec.robot.paper_means()
        try:
            outcomes = [jumper.run(DesignConfig(*mean))[0] for mean in means.values()]
        except EngineUnavailable as err:
            rows.append({"engine": engine, "dt_ms": dt_ms, "paper cluster": 0, "category": f"unavailable: {err}"})
            continue
        finally:
            jumper.close()
        rows += [{"engine": engine, "dt_ms": dt_ms, "paper cluster": k, "category": o.category, "height_mm": o.height,
                  "t_liftoff_ms": o.t_liftoff * 1e3, "energy_excess_mJ": o.energy_excess * 1e3}
                 for k, o in zip(means, outcomes, strict=True)]
    return pd.DataFrame(rows)
