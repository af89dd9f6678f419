"""Tolerance radius of one design of a finished sweep: `python -m pipeline.robust RUN_DIR DESIGN_ID`.

Reads the sweep's configuration back from RUN_DIR/.hydra/config.yaml (`pipeline.study.rundir`), finds the
design in RUN_DIR/outcomes.parquet and runs the robust ensemble at each pulley tolerance rho of
`robust.tolerance_rhos` (common random numbers): prints p_success with its 95 % Wilson interval per rho
and the largest rho at which p_success stays above `robust.p_min` (certified: the interval's lower bound;
estimated: the point estimate). `--rho 0.5,1,2` overrides the tolerances tried, `--p-min 0.3` the p to stay
above. Exit 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

from pipeline.config import DesignConfig, jump_slice
from pipeline.model.design import PARAMETERS
from pipeline.sim.jumper import Jumper
from pipeline.study.rundir import ReplayInputError, load_config, load_row
from pipeline.study.stages.robust import tolerance_curve, tolerance_radius


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pipeline.robust",
                                     description="Tolerance radius of one design of a sweep.")
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("design_id", type=int)
    parser.add_argument("--rho", default=None, help="comma-separated pulley tolerances [mm]")
    parser.add_argument("--p-min", type=float, default=None, help="the p to stay above (default robust.p_min)")
    args = parser.parse_args(argv)
    try:
        cfg = load_config(args.run_dir)
        row = load_row(args.run_dir, args.design_id)
    except ReplayInputError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    rc = cfg.robust
    if args.rho:
        rc = replace(rc, tolerance_rhos=[float(v) for v in args.rho.split(",")])
    design = DesignConfig(*(float(row[p]) for p in PARAMETERS))
    jumper = Jumper(jump_slice(cfg))
    try:
        curve = tolerance_curve(jumper, design, rc)
    finally:
        jumper.close()
    print(f"design {args.design_id}: x_h {design.x_h:g}, y_h {design.y_h:g}, x_k {design.x_k:g}, "
          f"y_k {design.y_k:g} mm; engine {cfg.sim.engine}, dt {cfg.sim.dt:g} s, seed {rc.seed}")
    print(curve.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    p_min = rc.p_min if args.p_min is None else args.p_min
    certified, estimated = tolerance_radius(curve, p_min)
    print(f"tolerance radius (p above {p_min:g}): certified {certified:g} mm, estimated {estimated:g} mm "
          "(nan: not even at the smallest rho tried)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
