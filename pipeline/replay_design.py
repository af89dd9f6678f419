"""Replay one design of a finished sweep on demand: `python -m pipeline.replay_design RUN_DIR DESIGN_ID`.

The sweep's own configuration is read back from RUN_DIR/.hydra/config.yaml, the design's row from
RUN_DIR/outcomes.parquet, and the design simulated again with its trajectory: simulations are
deterministic, so the outcome must equal the row in every field. The recording goes to
RUN_DIR/replay/design_<id>.rrd (or --out FILE.rrd). Exit 0 when the outcome matches, 1 when it does not
(the differing fields are printed), 2 for bad input (one line `error: ...`).
"""

from __future__ import annotations

import sys
from pathlib import Path

from pipeline.cli.args import Parser, design_id, out_file, run_dir
from pipeline.cli.checks import unusable_dir
from pipeline.cli.rundir import ReplayInputError, load_config, load_row, recording_line
from pipeline.model.design import design_of
from pipeline.outputs.recordings.jump import record_design
from pipeline.sim.outcome import Outcome
from pipeline.sim.spec import run_spec

ABOUT = """Re-simulate one design of a finished sweep with its trajectory, check the outcome against the sweep's
outcome table (it must be equal in every field: simulations are deterministic) and write its Rerun recording.
Exit 0 when it matches, 1 when it does not (the differing fields are printed), 2 for bad input."""
MORE = """Cost: one design, a second or two.

Example:
  python -m pipeline.replay_design outputs/<date>/<time>_grid=smoke 40 --out fell.rrd
  python -m pipeline.view fell.rrd"""


def replay(run_dir: Path, design_id: int, out: Path | None) -> tuple[Path, dict, Outcome, object]:
    """(recording, {field: (table value, replayed value)} of the fields that differ, outcome, design)."""
    cfg = load_config(run_dir)
    row = load_row(run_dir, design_id)
    path = Path(out) if out is not None else Path(run_dir) / "replay" / f"design_{int(design_id)}.rrd"
    problem = None if out is not None else unusable_dir(path.parent)
    if problem is not None:
        raise ReplayInputError(f"RUN_DIR={run_dir}: {path.parent}: {problem}; give --out FILE.rrd")
    design = design_of(row)
    try:
        written, outcome = record_design(run_spec(cfg), design, path)
    except ValueError as err:
        raise ReplayInputError(f"DESIGN_ID={design_id}: {err}") from err
    return written, outcome.differences(row), outcome, design


def replay_design(run_dir: Path, design_id: int, out: Path | None = None) -> tuple[Path, dict]:
    """Re-simulate design `design_id` of the sweep in `run_dir` and write its recording; returns the
    recording's path and the fields that differ from the sweep's row (empty: reproduced exactly)."""
    path, diff, _, _ = replay(Path(run_dir), design_id, out)
    return path, diff


def main(argv: list[str] | None = None) -> int:
    parser = Parser("python -m pipeline.replay_design", ABOUT, MORE)
    parser.add_argument("run_dir", metavar="RUN_DIR", type=run_dir,
                        help="a `python -m pipeline` run directory: it holds .hydra/config.yaml and outcomes.parquet")
    parser.add_argument("design_id", metavar="DESIGN_ID", type=design_id, help="a design's design_id, a column of "
                        "RUN_DIR/outcomes.parquet (report.md and the run's recordings name designs by it)")
    parser.add_argument("--out", metavar="FILE.rrd", type=out_file(".rrd"),
                        help="where to write the recording (default RUN_DIR/replay/design_<DESIGN_ID>.rrd)")
    args = parser.parse_args(argv)
    try:
        path, diff, outcome, d = replay(args.run_dir, args.design_id, args.out)
    except ReplayInputError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"design {args.design_id}: x_h {d.x_h:g}, y_h {d.y_h:g}, x_k {d.x_k:g}, y_k {d.y_k:g} mm: "
          f"{outcome.category} (height {outcome.height:.1f} mm)")
    print(recording_line(path))
    if diff:
        print(f"outcome differs from the sweep's table in {len(diff)} field(s):")
        for name, (table, fresh) in diff.items():
            print(f"  {name}: table {table!r}, replay {fresh!r}")
        return 1
    print("outcome matches the sweep's table")
    return 0


if __name__ == "__main__":
    sys.exit(main())
