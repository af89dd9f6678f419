"""Ctrl-C (and a kill, which the entry points raise as one) wherever it lands: Python drops one raised inside a
finalizer or a weakref callback (a storage's, during a search) after printing it; kept here, it is raised at the
next chunk or batch instead. And the interruption behind a library's own error for it."""

from __future__ import annotations

import sys
from typing import TypeVar

E = TypeVar("E", bound=BaseException)

_lost: list[KeyboardInterrupt] = []


def cause_of(err: BaseException | None, kind: type[E]) -> E | None:
    """`err` if it is a `kind`, else the `kind` it was raised from or while handling, or None (a library that
    catches a Ctrl-C mid-call, as a storage in its commit does, raises its own error from it)."""
    while err is not None:
        if isinstance(err, kind):
            return err
        err = err.__cause__ or err.__context__
    return None


def keep_lost_interrupts() -> None:
    """From now on an interruption Python would drop (printing "Exception ignored in ...") is kept instead."""
    if getattr(sys.unraisablehook, "keeps_interrupts", False):
        return
    default = sys.unraisablehook

    def hook(unraisable: sys.UnraisableHookArgs) -> None:
        if isinstance(unraisable.exc_value, KeyboardInterrupt):
            _lost.append(unraisable.exc_value)
        else:
            default(unraisable)

    hook.keeps_interrupts = True  # type: ignore[attr-defined]
    sys.unraisablehook = hook


def raise_lost_interrupt() -> None:
    """Raise the interruption Python dropped since the last call, if any."""
    if _lost:
        lost = _lost[0]
        _lost.clear()
        raise lost
