"""Tolerance radius of one design of a finished sweep: `python -m pipeline.robust RUN_DIR DESIGN_ID`.

Reads the sweep's configuration back from RUN_DIR/.hydra/config.yaml (`pipeline.cli.rundir`), finds the
design in RUN_DIR/outcomes.parquet and runs the robust ensemble at each pulley tolerance rho of
`robust.tolerance_rhos` (common random numbers): prints p_success with its 95 % Wilson interval per rho
and the largest rho at which p_success stays above `robust.p_min` (certified: the interval's lower bound;
estimated: the point estimate), and writes the curve to RUN_DIR/robust_tolerance_design_<id>.csv (or
`--out`). `--rho 0.5,1,2` overrides the tolerances tried, `--p-min 0.3` the p to stay above. A sweep
saved before the timestep became an ensemble factor (no `robust.dt_factors` in its config) ran at sim.dt
only, and so does its curve. Exit 2 with one line `error: ...` on bad input: no such run directory, no
robust results in it (robust.parquet: a sweep with `robust=off`), an unknown design id, a bad --rho.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

from omegaconf import OmegaConf

from pipeline.analyses.robust.ensemble import tolerance_curve, tolerance_radius
from pipeline.cli.rundir import CONFIG, ReplayInputError, load_config, load_row
from pipeline.model.design import design_of
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import run_spec

ROBUST_TABLE = "robust.parquet"


def _rhos(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError as err:
        raise ReplayInputError(f"--rho {text}: not a comma-separated list of numbers [mm]") from err
    if any(v < 0 for v in values):
        raise ReplayInputError(f"--rho {text}: tolerances must be >= 0 mm")
    return values


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pipeline.robust",
                                     description="Tolerance radius of one design of a sweep.")
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("design_id", type=int)
    parser.add_argument("--rho", default=None, help="comma-separated pulley tolerances [mm]")
    parser.add_argument("--p-min", type=float, default=None, help="the p to stay above (default robust.p_min)")
    parser.add_argument("--out", type=Path, default=None, help="CSV of the curve "
                        "(default RUN_DIR/robust_tolerance_design_<id>.csv)")
    args = parser.parse_args(argv)
    try:
        cfg = load_config(args.run_dir)
        if not (args.run_dir / ROBUST_TABLE).is_file():
            raise ReplayInputError(f"{args.run_dir}: no robust results ({ROBUST_TABLE}; was the sweep run with "
                                   "robust=off?)")
        row = load_row(args.run_dir, args.design_id)
        rc = cfg.robust if args.rho is None else replace(cfg.robust, tolerance_rhos=_rhos(args.rho))
    except ReplayInputError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    saved = OmegaConf.load(args.run_dir / CONFIG)
    if "dt_factors" not in saved.get("robust", {}):
        rc = replace(rc, dt_factors=[1])  # saved before the timestep was a factor: its runs were all at sim.dt
    design = design_of(row)
    jumper = Jumper(run_spec(cfg))
    try:
        curve = tolerance_curve(jumper, design, rc)
    finally:
        jumper.close()
    print(f"design {args.design_id}: x_h {design.x_h:g}, y_h {design.y_h:g}, x_k {design.x_k:g}, "
          f"y_k {design.y_k:g} mm; engine {cfg.sim.engine}, dt {cfg.sim.dt:g} s / {list(rc.dt_factors)}, "
          f"seed {rc.seed}")
    print(curve.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    p_min = rc.p_min if args.p_min is None else args.p_min
    certified, estimated = tolerance_radius(curve, p_min)
    print(f"tolerance radius (p above {p_min:g}): certified {certified:g} mm, estimated {estimated:g} mm "
          "(nan: not even at the smallest rho tried)")
    out = args.out or args.run_dir / f"robust_tolerance_design_{args.design_id}.csv"
    curve.assign(design_id=args.design_id).to_csv(out, index=False)
    print(f"curve written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
