"""Open a Rerun recording in the viewer: `python -m pipeline.view [path]` (`make view`).

Without an argument: the newest `overview.rrd` (by modification time) below `outputs/` and `multirun/`
(Hydra's run and sweep directories) of the working directory, or, if there is none, of the repository.
With a directory: the newest `overview.rrd` below it. With a file: that file (any .rrd, e.g. one jump's
replay). No recording or no display: one line `error: ...` on stderr and exit status 2.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

OVERVIEW = "overview.rrd"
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
        return target
    if target.is_dir():
        found = newest_overview(target)
        if found is not None:
            return found
        raise ValueError(f"no {OVERVIEW} under {target}/ (run `make demo` or `make reproduce` first)")
    raise ValueError(f"{target}: no such file or directory")


def has_display() -> bool:
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def viewer() -> str | None:
    """The `rerun` CLI next to this interpreter (the venv's), else on PATH."""
    local = Path(sys.executable).parent / "rerun"
    return str(local) if local.exists() else shutil.which("rerun")


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) > 1 or (args and args[0].startswith("-")):
        print("usage: python -m pipeline.view [recording.rrd | directory]", file=sys.stderr)
        return 2
    try:
        path = find_recording(args[0] if args else None)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    exe = viewer()
    if exe is None:
        print("error: the `rerun` viewer is not installed (pip install rerun-sdk)", file=sys.stderr)
        return 2
    if not has_display():
        print(f"error: no display (DISPLAY/WAYLAND_DISPLAY unset) to open {path}; run `rerun --web-viewer {path}` "
              "and browse to it, or copy it to a machine with a display", file=sys.stderr)
        return 2
    print(f"opening {path}")
    return subprocess.call([exe, str(path)])


if __name__ == "__main__":
    sys.exit(main())
