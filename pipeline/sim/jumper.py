"""Jumps: run specifications in, outcome rows (and, on request, trajectories) out.

The robot starts at rest in the crouch; while the foot touches the ground the wire pulls with tension T
(and the PD of Section 3.1 acts), from lift-off only the PD acts. Two stepping loops keep one contract
(`pipeline.sim.stepping`): Python torques every step (any engine and torque model) or the engine's own
wire (`tendon=wire` in MuJoCo); `pipeline.sim.rules` decides the outcome. A `Jumper` keeps one engine per
loop and `Physics.engine_key()`, up to `ENGINES_KEPT`, so an ensemble mixing timesteps rebuilds nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from pipeline.config import DesignConfig
from pipeline.model.robot import MM
from pipeline.model.tendon import check_geometry
from pipeline.sim.engine import NativeWireEngine, TorqueEngine, native_engine, torque_engine
from pipeline.sim.native import step_native
from pipeline.sim.outcome import DEGENERATE, Outcome
from pipeline.sim.python_loop import step_torques
from pipeline.sim.rules import Rules, StepLog, Stop
from pipeline.sim.spec import Physics, RunSpec
from pipeline.sim.stepping import Run

NATIVE_SLOTS = 32  # designs side by side in an engine that runs the wire natively
ENGINES_KEPT = 4  # engines a Jumper keeps open (least recently used closed first)


@dataclass
class Trajectory:
    """Per-step state of one jump, for replay and plots. Row k: t [s], q, qd (n x 6), tension [N] and
    wire length [m] at the start of step k; foot/body contact flags found by step k, i.e. of the state
    at t + dt. `q_end`, `qd_end` are the state after the last step, at `t_end`."""

    dt: float = 0.0  # [s] the run's timestep
    t: list[float] = field(default_factory=list)
    q: list[tuple] = field(default_factory=list)
    qd: list[tuple] = field(default_factory=list)
    tension: list[float] = field(default_factory=list)
    wire_length: list[float] = field(default_factory=list)
    foot_contact: list[bool] = field(default_factory=list)
    body_contact: list[bool] = field(default_factory=list)
    t_end: float = 0.0
    q_end: tuple = ()
    qd_end: tuple = ()

    def arrays(self) -> dict[str, np.ndarray]:
        return {name: np.asarray(getattr(self, name)) for name in self.__dataclass_fields__}

    def states(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(times (m,) [s], q (m, 6), taut (m,)) of every state: the n rows (state k, before step k) and the
        state after the last step (`q_end` at `t_end`), m = n + 1; m = n when that state is missing or not
        finite (a blow-up). `taut`: a step pulls from this state (for the final state: the last step pulled
        and left the foot on the ground)."""
        t = np.asarray(self.t, dtype=float)
        q = np.asarray(self.q, dtype=float).reshape(len(t), -1)
        taut = np.asarray(self.tension, dtype=float) > 0
        end = np.asarray(self.q_end, dtype=float)
        if len(t) and end.shape == (q.shape[1],) and np.isfinite(end).all():
            last = bool(taut[-1] and self.foot_contact[-1]) if len(self.foot_contact) == len(t) else False
            return np.r_[t, float(self.t_end)], np.vstack([q, end]), np.r_[taut, last]
        return t, q, taut


Result = tuple[Outcome, Trajectory | None]


class Jumper:
    """Simulates runs of one specification (`spec`, varied per design or per ensemble member)."""

    def __init__(self, spec: RunSpec, engine: TorqueEngine | None = None):
        self.spec = spec
        self.robot = spec.robot
        # ((native?, engine key), engine), least recently used first (a Physics is not hashable)
        self._engines: list[tuple[tuple[bool, Physics], TorqueEngine | NativeWireEngine]] = (
            [] if engine is None else [((False, self.spec.physics.engine_key(False)), engine)])
        self._python_only = engine is not None  # a given engine: every run steps in Python on it
        self._rules: dict[tuple, Rules] = {}

    @property
    def engine(self) -> TorqueEngine | NativeWireEngine:
        """The engine the configuration's own runs use."""
        return self._engine_for(self.spec)

    def close(self) -> None:
        for _, engine in self._engines:
            engine.close()
        self._engines.clear()

    def run(self, design: DesignConfig, record: bool = False) -> Result:
        return self.run_many([design], record)[0]

    def run_many(self, designs: Sequence[DesignConfig], record: bool = False) -> list[Result]:
        """Outcome (and with `record` the trajectory) of each design, in order."""
        return self.run_specs([self.spec.with_design(d) for d in designs], record)

    def run_specs(self, specs: Sequence[RunSpec], record: bool = False,
                  observe: Callable[[int, Run, StepLog, Stop], None] | None = None) -> list[Result]:
        """Outcome (and with `record` the trajectory) of each run, in order. Runs that share an engine
        and rules step together (runs of several timesteps: one group, and one engine, per timestep);
        results never depend on which runs go together (tests/test_native.py, tests/test_robust.py).
        `observe(i, run, log, stop)`, if given, sees run i's log as it ends (the log is valid only during
        the call): a study reads more of a run than the outcome row (e.g. `rules.landing_margin`)."""
        results: list[Result | None] = [None] * len(specs)
        groups: list[tuple[RunSpec, list[int], list[Run]]] = []
        for i, spec in enumerate(specs):
            reason = check_geometry(spec.robot, spec.p1a, spec.p2a, spec.p0a, spec.p3a)
            if reason is not None:
                results[i] = (Outcome.not_simulated(DEGENERATE, reason), None)
                continue
            run = Run(spec, spec.wire(), self._rules_for(spec))
            group = next((g for g in groups if self._same_group(g[0], spec)), None)
            if group is None:
                groups.append((spec, [i], [run]))
            else:
                group[1].append(i)
                group[2].append(run)
        for first, where, runs in groups:
            def finish(j: int, log: StepLog, stop: Stop, where: list[int] = where, runs: list[Run] = runs) -> None:
                run = runs[j]
                spec = run.spec
                outcome = run.rules.outcome(log, stop, run.wire.length, spec.stroke, spec.tension)
                results[where[j]] = (outcome, _trajectory(log, run, stop.k) if record else None)
                if observe is not None:
                    observe(where[j], run, log, stop)

            engine = self._engine_for(first)
            if self._steps_natively(first):
                step_native(engine, runs, finish)
            else:
                step_torques(engine, runs, finish)
        return results  # type: ignore[return-value]

    def _steps_natively(self, spec: RunSpec) -> bool:
        return spec.native and not self._python_only

    def _same_group(self, a: RunSpec, b: RunSpec) -> bool:
        """Runs step together on one engine: same loop and engine key, and (natively) the same limits
        (the native loop steps runs of one timestep; each slot keeps its own robot's rules)."""
        native = self._steps_natively(a)
        return (native == self._steps_natively(b) and a.physics.engine_key(native) == b.physics.engine_key(native)
                and (not native or a.limits == b.limits))

    def _rules_for(self, spec: RunSpec) -> Rules:
        key = Rules.key(spec)
        if key not in self._rules:
            self._rules[key] = Rules(spec)
        return self._rules[key]

    def _engine_for(self, spec: RunSpec) -> TorqueEngine | NativeWireEngine:
        """The engine for the spec's loop and Physics: a kept one, or a new one (closing the least
        recently used beyond `ENGINES_KEPT`)."""
        native = self._steps_natively(spec)
        key = (native, spec.physics.engine_key(native))
        kept = next((i for i, (k, _) in enumerate(self._engines) if k == key), None)
        if kept is not None:
            engine = self._engines.pop(kept)[1]
        else:
            if self._python_only:
                raise ValueError("a Jumper given an engine runs only its own configuration's Physics")
            engine = native_engine(spec.physics, NATIVE_SLOTS) if native else torque_engine(spec.physics)
            while len(self._engines) >= ENGINES_KEPT:
                self._engines.pop(0)[1].close()
        self._engines.append((key, engine))  # most recently used last
        return engine


def _trajectory(log: StepLog, run: Run, k: int) -> Trajectory:
    """The recorded rows 0..k-1 and the final state k, in the layout replays expect."""
    dt = run.spec.dt
    q = [tuple(row) for row in log.q[:k + 1].tolist()]
    qd = [tuple(row) for row in log.qd[:k + 1].tolist()]
    return Trajectory(
        dt=dt,
        t=[s * dt for s in range(k)],
        q=q[:k],
        qd=qd[:k],
        tension=log.tension[:k].tolist(),
        wire_length=[run.wire.length(row[3:]) for row in q[:k]],
        foot_contact=log.foot[1:k + 1].tolist(),
        body_contact=log.body[1:k + 1].tolist(),
        t_end=k * dt,
        q_end=q[k],
        qd_end=qd[k],
    )


def simulate(spec: RunSpec, record: bool = False) -> Result:
    """Simulate one run with a fresh engine."""
    jumper = Jumper(spec)
    try:
        return jumper.run_specs([spec], record)[0]
    finally:
        jumper.close()


def settings_line(spec: RunSpec) -> str:
    """The settings a run's result depends on most, in one line (reports and recordings quote it)."""
    p, robot = spec.physics, spec.robot
    which = f"robot {robot.name} ({'; '.join(robot.differs) if robot.differs else 'Table 1'})"
    return (f"{which}, engine {p.engine}, dt {p.dt * 1e3:g} ms, tendon {spec.tendon.value}, "
            f"T {spec.tension:g} N, mu {p.friction:g}, restitution {p.restitution:g}, "
            f"solver iterations {p.solver_iterations}, contact distance {spec.limits.contact_distance / MM:g} mm")
