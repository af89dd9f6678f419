"""The cylinder's stroke: the share of a step the wire is pulled for.

The cylinder pulls its wire with the tension T while its rod is off its end stop, i.e. while the wire's
shortening s since the crouch is below the stroke; beyond it the wire is slack. Deciding a step's tension by
the state it starts from alone gives a whole step of pull to a step that starts inside the stroke and leaves
it, and none to one that starts outside and comes back in: every crossing of the stroke's end then gains
energy, up to T times a step's travel (several mm per step at push-off speed). A step instead gets T times
the share of its travel [s, s + ds/dt * dt], predicted from the state it starts from, that lies within the
stroke, so the wire's work over a crossing is T times the travel within the stroke, to first order in dt.
"""

from __future__ import annotations

import numpy as np


def stroke_share(shortening: np.ndarray | float, rate: np.ndarray | float, stroke: float | np.ndarray,
                 dt: float) -> np.ndarray:
    """The share (0..1) of the step from `shortening` [m] at `rate` [m/s] that lies below `stroke` [m]."""
    s, travel = np.asarray(shortening, dtype=float), np.asarray(rate, dtype=float) * dt
    lo, span = np.minimum(s, s + travel), np.abs(travel)
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.clip((stroke - lo) / span, 0.0, 1.0)
    return np.where(np.isinf(stroke), 1.0, np.where(span > 0, share, (s < stroke).astype(float)))
