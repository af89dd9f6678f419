"""An outcome in words: the block `python -m pipeline.jump` prints and a jump recording shows, its category
in the words of pipeline.sim.outcome, why the run ended in those of the rule that ended it (pipeline.sim.rules)."""

from __future__ import annotations

import math

from pipeline.sim.outcome import MEANINGS, TOO_LOW, Outcome
from pipeline.sim.rules import Rule, rule_of


def describe(outcome: Outcome, threshold: float, energy_consistent: bool) -> str:
    """The readable block `python -m pipeline.jump` prints; `energy_consistent`: the run's torque model is
    the wire's (tendon=wire), so energy beyond the wire's work can only be numerical error."""
    o = outcome
    rule = rule_of(o.stop_reason)

    def t(value: float) -> str:
        return "-" if math.isnan(value) else f"{value * 1e3:.1f} ms"

    excess = ("> 0 is numerical error" if energy_consistent else
              "the torque model is Eq. (1), not energy-consistent: an excess is the model's, not numerical error")
    lines = [
        f"outcome         {o.category}: {MEANINGS.get(o.category, o.category)}",
        f"run ended       at {t(o.t_end)} after {o.steps} steps: {o.stop_reason if rule is None else rule.words} "
        f"({o.stop_reason})",
        f"lift-off        {'yes at ' + t(o.t_liftoff) if o.lifted_off else 'no'}",
        f"max heel / toe  {o.max_heel:.1f} mm / {o.max_toe:.1f} mm   (max CoM {o.max_com:.1f} mm)",
        f"jump height     {o.height:.1f} mm = min(max heel, max toe); threshold {threshold:.0f} mm: "
        f"{'above' if o.height > threshold else 'not above'}",
        f"landing         {'touched down at ' + t(o.t_touchdown) if o.touched_down else 'no touch-down'}; "
        f"landed upright: {_landing(o, rule)}; {_fell(o)}",
        f"wire travel     {o.wire_travel:.2f} mm shortening up to lift-off",
        f"energy budget   wire work T x shortening {o.wire_work * 1e3:.1f} mJ; gained by lift-off: "
        f"mechanical {o.energy_gain * 1e3:.1f} mJ + PD springs {o.spring_energy * 1e3:.1f} mJ",
        f"                excess over the wire's work {o.energy_excess * 1e3:+.2f} mJ "
        f"({_percent(o.energy_excess, o.wire_work)} of it; {excess}); "
        f"work of the applied torques {o.tendon_work * 1e3:.1f} mJ",
    ]
    return "\n".join(lines)


def _landing(o: Outcome, rule: Rule | None) -> str:
    if rule is not None and rule.landing_unseen:
        return f"not observed ({rule.landing_unseen})"
    return "yes" if o.landed_upright else "no"


def _fell(o: Outcome) -> str:
    """The fall as the category counts it: a jump too low that tips over afterwards is too_low, not a fall."""
    if o.fell and o.category == TOO_LOW:
        return "a link touched the ground after a jump too low (too_low: a fall counts only above the threshold)"
    return f"fell: {'yes' if o.fell else 'no'}"


def _percent(part: float, whole: float) -> str:
    return f"{100 * part / whole:+.1f} %" if whole and not math.isnan(whole) else "n/a"
