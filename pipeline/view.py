"""Open a Rerun recording in the viewer: `python -m pipeline.view [path]` (`make view`).

Without an argument: the newest `overview.rrd` (by modification time) below `outputs/` and `multirun/`
(Hydra's run and sweep directories) of the working directory, or, if there is none, of the repository.
With a directory: the newest `overview.rrd` below it. With a file: that file if it is a Rerun recording (any
.rrd, e.g. one jump's replay). No recording or no display: one line `error: ...` on stderr and exit status 2.
"""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from pipeline.cli.args import Parser

OVERVIEW = "overview.rrd"
RRD_MAGIC = b"RRF"  # how every Rerun recording file begins
RUN_ROOTS = ("outputs", "multirun")  # Hydra's hydra.run.dir and hydra.sweep.dir live below these
REPO = Path(__file__).resolve().parent.parent


def newest_overview(*roots: Path) -> Path | None:
    """The most recently modified `overview.rrd` below any of `roots` (missing roots are skipped)."""
    found = [p for root in roots if Path(root).is_dir() for p in Path(root).rglob(OVERVIEW) if p.is_file()]
    return max(found, key=lambda p: p.stat().st_mtime) if found else None


def default_roots() -> list[list[Path]]:
    """Where to look without an argument, in order: ./outputs and ./multirun, then the repository's."""
    here = [Path(name) for name in RUN_ROOTS]
    repo = [REPO / name for name in RUN_ROOTS]
    same = [p.resolve() for p in here] == [p.resolve() for p in repo]
    return [here] if same else [here, repo]


def find_recording(arg: str | None) -> Path:
    """The recording to open, or a ValueError naming what is missing."""
    if not arg:
        groups = default_roots()
        for roots in groups:
            found = newest_overview(*roots)
            if found is not None:
                return found
        where = " or ".join(f"{root}/" for roots in groups for root in roots)
        raise ValueError(f"no {OVERVIEW} under {where} (run `make demo` or `make smoke` first)")
    target = Path(arg)
    if target.is_file():
        with target.open("rb") as f:
            if f.read(len(RRD_MAGIC)) != RRD_MAGIC:
                raise ValueError(f"RECORDING={target}: not a Rerun recording (an .rrd file, e.g. a run directory's "
                                 f"{OVERVIEW} or replay/*.rrd)")
        return target
    if target.is_dir():
        found = newest_overview(target)
        if found is not None:
            return found
        raise ValueError(f"RECORDING={target}: no {OVERVIEW} below it (run `make demo` or `make reproduce` first)")
    raise ValueError(f"RECORDING={target}: no such file or directory")


def has_display() -> bool:
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def viewer() -> str | None:
    """The `rerun` CLI next to this interpreter (the venv's), else on PATH."""
    local = Path(sys.executable).parent / "rerun"
    return str(local) if local.exists() else shutil.which("rerun")


ABOUT = """Open a Rerun recording in the viewer: a sweep's design-space overview (overview.rrd), one jump's
replay or an ensemble's members."""
MORE = """Cost: none (reads one file). Without a display it prints how to open the recording in a browser.

Examples:
  python -m pipeline.view                       (make view)
  python -m pipeline.view outputs/<date>/<time>_grid=smoke/replay/design_40.rrd"""


def main(argv: list[str] | None = None) -> int:
    parser = Parser("python -m pipeline.view", ABOUT, MORE)
    parser.add_argument("recording", metavar="RECORDING", nargs="?", default=None, help="an .rrd file, or a "
                        "directory: its newest overview.rrd; default: the newest overview.rrd below ./outputs and "
                        "./multirun (Hydra's run directories), else below the repository's")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        path = find_recording(args.recording)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    exe = viewer()
    if exe is None:
        print("error: the `rerun` viewer is not installed (pip install rerun-sdk)", file=sys.stderr)
        return 2
    if not has_display():
        print(f"error: no display (DISPLAY/WAYLAND_DISPLAY unset) to open {path}; run "
              f"`{shlex.join([_shown(exe), '--web-viewer', str(path)])}` and browse to the address it prints, or "
              "copy the file to a machine with a display", file=sys.stderr)
        return 2
    print(f"opening {path}")
    return subprocess.call([exe, str(path)])


def _shown(exe: str) -> str:
    """The viewer's path as a command to type here: relative when below the working directory."""
    relative = os.path.relpath(exe)
    return exe if relative.startswith("..") else relative if os.sep in relative else f".{os.sep}{relative}"


if __name__ == "__main__":
    sys.exit(main())
