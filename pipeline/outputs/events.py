"""The moments of a recorded jump worth showing: the crouch, lift-off, the apex (highest CoM in flight),
touch-down and the last state (settled, fallen, or wherever the run stopped). Filmstrips draw these
states; a jump recording opens on lift-off to apex."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.sim.outcome import Outcome
from pipeline.sim.rules import rule_of

CROUCH, LIFTOFF, APEX, TOUCHDOWN, END = "crouch", "lift-off", "apex", "touch-down", "end"


@dataclass(frozen=True)
class Event:
    kind: str  # CROUCH, LIFTOFF, APEX, TOUCHDOWN or END
    row: int  # index into the states (`Trajectory.states`)
    t: float  # [s]
    label: str  # what a picture calls it


def _row(t: np.ndarray, at: float) -> int:
    return int(np.argmin(np.abs(t - at)))


def end_label(outcome: Outcome) -> str:
    """The last state by the rule that ended the run ("fallen", "settled"), else by its stop reason."""
    rule = rule_of(outcome.stop_reason)
    return rule.end if rule is not None and rule.end else f"end ({outcome.stop_reason})"


def jump_events(t: np.ndarray, com_z: np.ndarray, outcome: Outcome) -> list[Event]:
    """The events of a run whose states are at times `t` [s] with CoM heights `com_z`, in time order.
    Without lift-off the apex is the highest CoM of the push ("highest CoM"); without touch-down there is
    none; two events may fall on one state (a run stopped at its touch-down)."""
    t, com_z = np.asarray(t, dtype=float), np.asarray(com_z, dtype=float)
    if not len(t):
        raise ValueError("no states: no events")
    last = len(t) - 1
    events = [Event(CROUCH, 0, float(t[0]), "crouch")]
    flight = slice(0, last + 1)
    if outcome.lifted_off:
        lift = _row(t, outcome.t_liftoff)
        events.append(Event(LIFTOFF, lift, float(t[lift]), "lift-off"))
        land = _row(t, outcome.t_touchdown) if outcome.touched_down else last
        flight = slice(lift, land + 1)
    top = flight.start + int(np.nanargmax(com_z[flight]))
    events.append(Event(APEX, top, float(t[top]), "apex" if outcome.lifted_off else "highest CoM"))
    if outcome.touched_down:
        land = _row(t, outcome.t_touchdown)
        events.append(Event(TOUCHDOWN, land, float(t[land]), "touch-down"))
    events.append(Event(END, last, float(t[last]), end_label(outcome)))
    return events
