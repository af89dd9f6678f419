"""Replay one design of a finished sweep on demand: `python -m pipeline.replay_design RUN_DIR DESIGN_ID`.

RUN_DIR is the Hydra run directory of `python -m pipeline` (one job's directory for a multirun). The
sweep's own configuration is read back from `RUN_DIR/.hydra/config.yaml` and merged onto the typed
`PipelineConfig`, the design's row is looked up in `RUN_DIR/outcomes.parquet`, and the design is
simulated again with trajectory recording, exactly as the sweep simulated it (`jump_slice`). Simulations
are deterministic, so the fresh outcome must equal the table's row in every `Outcome` field (NaN equals
NaN); the recording is written to `RUN_DIR/replay/design_<id>.rrd` (or `--out FILE.rrd`) either way.

Exit status: 0 when the outcome matches, 1 when it does not (the differing fields are printed), 2 for
bad input (no such run directory, no saved config, no outcome table, an unknown design id, a design that
was not simulated): one line `error: ...` on stderr.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pipeline.study.rundir import ReplayInputError, replay


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse prints usage plus a line; we print one line
        self.exit(2, f"error: {message} (usage: python -m pipeline.replay_design RUN_DIR DESIGN_ID "
                     "[--out FILE.rrd])\n")


def main(argv: list[str] | None = None) -> int:
    parser = _Parser(prog="python -m pipeline.replay_design",
                     description="Re-simulate one design of a sweep, check it against the sweep's outcome table "
                                 "and write its Rerun recording.")
    parser.add_argument("run_dir", type=Path, help="the sweep's Hydra run directory (holds outcomes.parquet)")
    parser.add_argument("design_id", type=int, help="the design's design_id in outcomes.parquet")
    parser.add_argument("--out", type=Path, default=None,
                        help="where to write the recording (default RUN_DIR/replay/design_<id>.rrd)")
    args = parser.parse_args(argv)
    try:
        path, diff, outcome, d = replay(args.run_dir, args.design_id, args.out)
    except ReplayInputError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"design {args.design_id}: x_h {d.x_h:g}, y_h {d.y_h:g}, x_k {d.x_k:g}, y_k {d.y_k:g} mm: "
          f"{outcome.category} (height {outcome.height:.1f} mm)")
    print(f"recording {path}   (open: rerun {path})")
    if diff:
        print(f"outcome differs from the sweep's table in {len(diff)} field(s):")
        for name, (table, fresh) in diff.items():
            print(f"  {name}: table {table!r}, replay {fresh!r}")
        return 1
    print("outcome matches the sweep's table")
    return 0


if __name__ == "__main__":
    sys.exit(main())
