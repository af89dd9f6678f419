"""What the entry points share: composing and checking a command line's config (bad input is one line and
exit status 2), reading a finished run directory back, and the multirun summary. One module per concern:
`messages` (errors as one line), `overrides` (the command line's overrides), `checks` (what is checked before
a run), `entry` (the wrapper every entry point runs in)."""

from pipeline.cli.checks import check, compose_config, merge_setting, unusable_dir
from pipeline.cli.entry import HELP_WIDTH, run
from pipeline.cli.messages import UsageError, interrupted_line, one_line
from pipeline.cli.overrides import unknown_keys

__all__ = ["HELP_WIDTH", "UsageError", "check", "compose_config", "interrupted_line", "merge_setting", "one_line",
           "run", "unknown_keys", "unusable_dir"]
