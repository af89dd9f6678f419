"""Open a Rerun recording in the viewer: `python -m pipeline.view [path]`.

Without an argument: the newest `outputs/**/overview.rrd` (by modification time). With a directory:
the newest `overview.rrd` below it. With a file: that file (any .rrd, e.g. one jump's replay).
No recording or no display: one line `error: ...` on stderr and exit status 2.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

OVERVIEW = "overview.rrd"


def newest_overview(root: Path) -> Path | None:
    found = [p for p in Path(root).rglob(OVERVIEW) if p.is_file()]
    return max(found, key=lambda p: p.stat().st_mtime) if found else None


def find_recording(arg: str | None) -> Path:
    """The recording to open, or a ValueError naming what is missing."""
    target = Path(arg) if arg else Path("outputs")
    if target.is_file():
        return target
    if target.is_dir():
        found = newest_overview(target)
        if found is not None:
            return found
        raise ValueError(f"no {OVERVIEW} under {target}/ (run `make demo` or `make reproduce` first)")
    raise ValueError(f"{target}: no such file or directory" + ("" if arg else " (run `make demo` first)"))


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
        print(f"error: no display (DISPLAY/WAYLAND_DISPLAY unset); copy {path} to a machine with one and run "
              f"`rerun {path.name}`", file=sys.stderr)
        return 2
    print(f"opening {path}")
    return subprocess.call([exe, str(path)])


if __name__ == "__main__":
    sys.exit(main())
