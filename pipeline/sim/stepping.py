"""The stepping contract: what a loop is given and what it hands back, whichever loop it is.

A loop (pipeline/sim/python_loop.py: torques computed in Python every step; pipeline/sim/native.py:
an engine that runs the wire itself) takes an engine and a sequence of `Run`s and calls
`finish(i, log, stop)` as soon as run i has ended; the log is the run's recorded states, valid only
during the call. The outcome rules (pipeline/sim/rules.py) decide where a run stops; the loops only
step and record.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

from pipeline.model.tendon import Wire
from pipeline.sim.rules import Rules, StepLog, Stop
from pipeline.sim.spec import RunSpec


@dataclass(frozen=True)
class Run:
    """A run specification made ready to step: its wire path and the rules that end it."""

    spec: RunSpec
    wire: Wire
    rules: Rules


Finish = Callable[[int, StepLog, Stop], None]


class Stepper(Protocol):
    def __call__(self, engine: object, runs: Sequence[Run], finish: Finish) -> None:
        """Simulate every run on `engine`, calling `finish(i, log, stop)` when run i has ended."""
