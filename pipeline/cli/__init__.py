"""What the entry points share: composing and checking a command line's config (bad input is one line and
exit status 2), reading a finished run directory back, and the multirun summary."""

from pipeline.cli.compose import (
    HELP_WIDTH,
    UsageError,
    check,
    compose_config,
    engine_sim,
    engine_specs,
    interrupted_line,
    merge_setting,
    one_line,
    run,
    unknown_keys,
    unusable_dir,
)

__all__ = ["HELP_WIDTH", "UsageError", "check", "compose_config", "engine_sim", "engine_specs", "interrupted_line",
           "merge_setting", "one_line", "run", "unknown_keys", "unusable_dir"]
