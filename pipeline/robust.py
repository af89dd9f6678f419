"""Tolerance radius of one design of a finished sweep: `python -m pipeline.robust RUN_DIR DESIGN_ID`.

Reads the sweep's configuration back from RUN_DIR/.hydra/config.yaml (`pipeline.cli.rundir`), finds the
design in RUN_DIR/outcomes.parquet and runs the robust ensemble at each pulley tolerance rho (common
random numbers); prints p_success with its Wilson interval per rho and the largest rho at which p_success
stays above p_min, and writes the curve as CSV. A sweep saved before the timestep became an ensemble
factor (no `robust.dt_factors` in its config) ran at sim.dt only, and so does its curve. Bad input is one
line `error: ...` and exit status 2 (`ABOUT` lists the options).
"""

from __future__ import annotations

import sys
from dataclasses import replace

from omegaconf import OmegaConf

from pipeline.cli.args import Parser, config_value, design_id, numbers, out_file, run_dir
from pipeline.cli.checks import unusable_dir
from pipeline.cli.rundir import CONFIG, ReplayInputError, load_config, load_row
from pipeline.config import RobustConfig
from pipeline.model.design import design_of
from pipeline.studies import tolerance

ROBUST_TABLE = "robust.parquet"
ABOUT = """The tolerance radius of one design of a finished sweep: the design's robust ensemble (pulley, tension,
friction, wire-end tolerances and the timesteps of the sweep's robust stage) run at each pulley tolerance rho,
p_success with its Wilson interval per rho, and the largest rho at which p_success stays above p_min
(certified: the interval's lower bound; estimated: the point estimate)."""
MORE = """Cost: (rhos) x robust.tolerance_runs runs of one design; the default 5 x 32 = 160 runs take seconds in MuJoCo
and a minute or two in pybullet.

Example:
  python -m pipeline.robust outputs/<date>/<time>_grid=smoke 40 --rho 0,0.5,1 --p-min 0.5"""


def parser() -> Parser:
    p = Parser("python -m pipeline.robust", ABOUT, MORE)
    p.add_argument("run_dir", metavar="RUN_DIR", type=run_dir, help="a `python -m pipeline` run directory with the "
                   "robust stage on: it holds .hydra/config.yaml, outcomes.parquet and robust.parquet")
    p.add_argument("design_id", metavar="DESIGN_ID", type=design_id, help="a design's design_id: a column of "
                   "RUN_DIR/outcomes.parquet and robust.parquet; report.md's robust section names the best designs "
                   "by it")
    rhos = config_value(RobustConfig, "tolerance_rhos", numbers, "comma-separated numbers")
    p.add_argument("--rho", metavar="R,R,...", type=rhos,
                   help="pulley tolerances to try [mm], comma-separated, increasing (default: the sweep's "
                        "robust.tolerance_rhos)")
    p.add_argument("--p-min", metavar="P", type=config_value(RobustConfig, "p_min", float, "a number"),
                   help="the p_success to stay above (default: the sweep's robust.p_min)")
    p.add_argument("--out", metavar="FILE.csv", type=out_file(".csv"),
                   help="where to write the curve (default RUN_DIR/robust_tolerance_design_<DESIGN_ID>.csv)")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    out = args.out or args.run_dir / f"robust_tolerance_design_{args.design_id}.csv"
    try:
        cfg = load_config(args.run_dir)
        if not (args.run_dir / ROBUST_TABLE).is_file():
            raise ReplayInputError(f"RUN_DIR={args.run_dir}: no robust results ({ROBUST_TABLE}; was the sweep run "
                                   "with robust=off?)")
        row = load_row(args.run_dir, args.design_id)
        problem = None if args.out else unusable_dir(args.run_dir)
        if problem is not None:
            raise ReplayInputError(f"RUN_DIR={args.run_dir}: {problem}; give --out FILE.csv")
    except ReplayInputError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    rc = cfg.robust if args.rho is None else replace(cfg.robust, tolerance_rhos=args.rho)
    saved = OmegaConf.load(args.run_dir / CONFIG)
    if "dt_factors" not in saved.get("robust", {}):
        rc = replace(rc, dt_factors=[1])  # saved before the timestep was a factor: its runs were all at sim.dt
    if args.p_min is not None:
        rc = replace(rc, p_min=args.p_min)
    r = tolerance.run(replace(cfg, robust=rc), args.design_id, design_of(row))
    design = r.design
    print(f"design {args.design_id}: x_h {design.x_h:g}, y_h {design.y_h:g}, x_k {design.x_k:g}, "
          f"y_k {design.y_k:g} mm; engine {cfg.sim.engine}, dt {cfg.sim.dt:g} s / {list(rc.dt_factors)}, "
          f"seed {rc.seed}")
    print(r.curve.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print(f"tolerance radius (p above {rc.p_min:g}): certified {r.certified:g} mm, estimated {r.estimated:g} mm "
          "(nan: not even at the smallest rho tried)")
    tolerance.write(out, r)
    print(f"curve written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
