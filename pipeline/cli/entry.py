"""The wrapper every entry point runs in: bad input is one line and exit status 2 before `hydra.main` starts,
`--help` says what the entry point does and costs, Ctrl-C says what is kept."""

from __future__ import annotations

import functools
import signal
import sys
from collections.abc import Callable

import hydra
from hydra.core.global_hydra import GlobalHydra
from omegaconf import DictConfig, OmegaConf

from pipeline.cli.checks import check, compose_config
from pipeline.cli.messages import UsageError, interrupted_line
from pipeline.cli.overrides import quoted, user_overrides
from pipeline.config import CONF_DIR, register_schemas
from pipeline.execution.executor import session as executor_session
from pipeline.execution.interrupts import cause_of, keep_lost_interrupts

HELP_WIDTH = 110  # characters per line of an entry point's --help


def run(config_name: str, task: Callable[[DictConfig], object],
        extra_check: Callable[[object], None] | None = None, writes_run_dir: bool = True,
        about: Callable[[object], str] | None = None, default_flag: str | None = None) -> None:
    """Validate the command line, then run `task` under `hydra.main` (run dirs, multirun). `--help`
    prints `about(the default config)`; with `default_flag`, a command line without overrides prints it
    too and exits 2 unless the flag asks for the default run (a long study is never started by accident)."""
    typed = sys.argv[1:]
    args = quoted(typed)
    cfg = None
    signal.signal(signal.SIGTERM, _terminated)
    keep_lost_interrupts()
    try:
        if "-h" in args or "--help" in args:
            print(help_text(config_name, about))
            sys.exit(0)
        if default_flag is not None and default_flag in args:
            args.remove(default_flag)
        elif default_flag is not None and not user_overrides(args):
            print(help_text(config_name, about))
            raise UsageError(f"no overrides: give the study's (e.g. grid=smoke) or {default_flag} to run the "
                             "default study above")
        cfg = check(config_name, args, extra_check, writes_run_dir)
        register_schemas(config_name)
        sys.argv[1:] = args
        with executor_session():  # one Dask cluster for the whole command
            hydra.main(config_path=CONF_DIR, config_name=config_name, version_base="1.3")(_interruptible(task))()
    except UsageError as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt as err:
        print(interrupted_line(err, getattr(cfg, "cache_dir", None), typed), file=sys.stderr)
        sys.exit(143 if cause_of(err, Terminated) else 130)  # 128 + the signal's number, as a shell reports it


class Terminated(KeyboardInterrupt):
    """A kill (SIGTERM) to the entry point: it stops as Ctrl-C does, its workers with it and finished work kept."""


def _terminated(signum: int, frame: object) -> None:
    raise Terminated


def _interruptible(task: Callable[[DictConfig], object]) -> Callable[[DictConfig], object]:
    """The task, whose errors raised from a Ctrl-C (a library's own error for one that landed inside it) are
    that Ctrl-C again: Hydra would report them as a crash."""
    @functools.wraps(task)
    def run(cfg: DictConfig) -> object:
        try:
            return task(cfg)
        except Exception as err:
            interrupt = cause_of(err, KeyboardInterrupt)
            if interrupt is None:
                raise
            raise KeyboardInterrupt(str(interrupt)) from err
    return run


def help_text(config_name: str, about: Callable[[object], str] | None) -> str:
    """What `--help` prints: the entry point's own text (computed on its default config), then how to
    see and change the config."""
    cfg = OmegaConf.to_object(compose_config(config_name, []))
    GlobalHydra.instance().clear()
    own = about(cfg) if about is not None else ""
    return (f"{own}\n\nEvery number is an override key=value of conf/{config_name}.yaml and its groups "
            "(docs/sweep.md);\nbad input is one line and exit status 2, before anything runs.\n"
            "  --cfg job      print the composed config (with overrides: what would run)\n"
            "  --hydra-help   Hydra's own options (multirun -m, run directories)")
