"""One jump: a design's pulleys, the wire torques, the engine, and the rules that decide the outcome.

Sequence (Section 3.1): the robot starts at rest in the crouch with the foot flat on the ground.
While the foot touches the ground the wire pulls with constant tension T (and the PD of Section 3.1
acts); from the first step with the foot off the ground (lift-off) only the PD acts, for good.

Two ways to step (both record into a `StepLog`; pipeline/rules.py then decides the outcome):
- in Python, every engine and torque model: each step reads the state, computes the wire torque of
  `tendon.model` and the PD, and applies them as joint torques;
- natively, for `tendon=wire` on an engine that models the wire itself (`NativeWire`: MuJoCo's
  spatial tendon with a constant-tension motor and position actuators for the PD): whole blocks of
  steps run inside the engine, and the tension is switched off at lift-off by re-running the block.

Outcome rules, all in `conf/outcome` (pipeline/rules.py has them in full). A fall (trunk, actuator,
thigh or shank touching the ground) is terminal. The early-stop rules end a run only when the outcome
can no longer change: fall; no lift-off by `liftoff_timeout`; touch-down with the jump height not above
the threshold (the robot can only fall from then on, which does not change `too_low`); landed and
settled (only the foot on the ground and the kinetic energy below that of the whole robot moving at
`settle_speed`, for `settle_time`); blow-up. With `sim.early_stop=false` the same rules classify a run
that always lasts `max_time`; tests/test_jump.py checks that both agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pipeline.config import DesignConfig, JumpConfig, TendonModel
from pipeline.model.robot import MM, Robot, build_robot
from pipeline.model.tendon import DegenerateGeometry, Wire, check_geometry, torques
from pipeline.sim.engine import Engine, NativeWire, make_engine
from pipeline.sim.native import NativeBatch
from pipeline.sim.outcome import DEGENERATE, Outcome
from pipeline.sim.rules import Rules, StepLog, Stop

# Steps per block between looks at the rules: the Python loop ends a block itself at every state where
# a rule may fire, so its blocks can be long.
PYTHON_BLOCK = 250
NATIVE_SLOTS = 32  # designs side by side in an engine that runs the wire natively (pipeline/batch.py)


@dataclass
class Trajectory:
    """Per-step state of one jump, for replay and plots. Row k: t [s], q, qd (n x 6), tension [N] and
    wire length [m] at the start of step k; foot/body contact flags found by step k, i.e. of the state
    at t + dt. `q_end`, `qd_end` are the state after the last step, at `t_end`."""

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


def design_points(design: DesignConfig) -> tuple[tuple[float, float], tuple[float, float]]:
    return (design.x_h * MM, design.y_h * MM), (design.x_k * MM, design.y_k * MM)


class Jumper:
    """Simulates designs of one configuration; holds the robot model and one engine for reuse."""

    def __init__(self, cfg: JumpConfig, engine: Engine | None = None):
        self.cfg = cfg
        self.robot: Robot = build_robot(cfg.robot)
        self.model = TendonModel(cfg.tendon.model)
        self.engine = engine if engine is not None else make_engine(self.robot, cfg.sim, self.model, NATIVE_SLOTS)
        self.rules = Rules(self.robot, cfg)
        self.log = StepLog(self.rules.max_steps)
        # an engine may fuse step, read and contacts into one call (pybullet: saves Python per step)
        self._advance_step = getattr(self.engine, "advance", self._advance_step)

    def close(self) -> None:
        self.engine.close()

    def run(self, design: DesignConfig, record: bool = False) -> tuple[Outcome, Trajectory | None]:
        return self.run_many([design], record)[0]

    def run_many(self, designs: list[DesignConfig], record: bool = False) -> list[tuple[Outcome, Trajectory | None]]:
        """Outcome (and with `record` the trajectory) of each design, in order. An engine that runs the
        wire natively simulates them side by side (pipeline/batch.py); results never depend on that."""
        results: list[tuple[Outcome, Trajectory | None] | None] = [None] * len(designs)
        wires, where = [], []
        for i, design in enumerate(designs):
            p1a, p2a = design_points(design)
            reason = check_geometry(self.robot, p1a, p2a)
            if reason is not None:
                results[i] = (Outcome.not_simulated(DEGENERATE, reason), None)
            else:
                wires.append(Wire(self.robot, p1a, p2a))
                where.append(i)

        def finish(j: int, wire: Wire, log: StepLog, stop: Stop) -> None:
            outcome = self.rules.outcome(log, stop, wire.length, self._stroke(), self.cfg.actuator.tension)
            results[where[j]] = (outcome, self._trajectory(log, wire, stop.k) if record else None)

        if isinstance(self.engine, NativeWire):
            NativeBatch(self).simulate(wires, finish)
        else:
            for j, wire in enumerate(wires):
                finish(j, wire, self.log, self._simulate(wire))
        return results  # type: ignore[return-value]

    def _stroke(self) -> float:
        return self.cfg.actuator.stroke * MM if self.cfg.actuator.stroke_limit else math.inf

    def _simulate(self, wire: Wire) -> Stop:
        """Run one design in the Python loop, block by block, until a rule ends it."""
        eng, rules, log = self.engine, self.rules, self.log
        stroke = self._stroke()
        length0 = wire.length(self.robot.crouch)
        eng.reset(self.robot.crouch_pose())
        log.start(*eng.read())
        while True:
            since = log.n
            end = min(since + PYTHON_BLOCK, rules.max_steps)
            if log.stance() and rules.early_stop and since < rules.timeout_steps:
                end = min(end, rules.timeout_steps)  # the timeout rule looks at a block's last state
            self._advance(wire, length0, stroke, end)
            if rules.may_stop(log, since):
                stop = rules.stop(log)
                if stop is not None:
                    return stop

    def _advance(self, wire: Wire, length0: float, stroke: float, end: int) -> None:
        """Steps up to state `end` with the wire torque of `self.model` computed here every step. Stops
        early at a state where a rule may fire (a body contact, the foot touching down, a non-finite
        state) or where the wire degenerates, so the rules never wait for a block's end."""
        log, robot, model = self.log, self.robot, self.model
        advance = self._advance_step
        tension_max, tol = self.cfg.actuator.tension, self.rules.tolerance
        kp, kd, (c1, c2, c3) = robot.kp, robot.kd, robot.crouch
        k0 = k = log.n
        q, qd = tuple(log.q[k]), tuple(log.qd[k])
        work = float(log.work[k])
        qs, qds, contacts, works, tensions = [], [], [], [], []
        if log.stance():
            pose = robot.pose((q[3], q[4], q[5]))
            while k < end:  # push-off: the wire pulls while the foot is down and the stroke lasts
                theta = (q[3], q[4], q[5])
                try:
                    length, m1, m2, m3 = wire.state(theta, pose)
                except DegenerateGeometry:
                    log.broken = True
                    break
                tension = tension_max if length0 - length < stroke else 0.0
                t1, t2, t3 = torques(model, tension, m1, m2, m3)
                q, qd, foot, body, depth = advance((t1 - kp * (theta[0] - c1) - kd * qd[3],
                                                    t2 - kp * (theta[1] - c2) - kd * qd[4],
                                                    t3 - kp * (theta[2] - c3) - kd * qd[5]), tol)
                k += 1
                work += t1 * (q[3] - theta[0]) + t2 * (q[4] - theta[1]) + t3 * (q[5] - theta[2])
                qs.append(q)
                qds.append(qd)
                contacts.append((foot, body, depth))
                works.append(work)
                tensions.append(tension)
                if body or not foot or not math.isfinite(q[1] + qd[1]):
                    if not foot and not body:
                        log.liftoff = k
                    break
                pose = robot.pose((q[3], q[4], q[5]))
        if not log.stance() and not log.broken:
            landed = bool(log.foot[k0]) if k == k0 else False
            while k < end:  # flight and landing: only the PD acts
                q, qd, foot, body, depth = advance((-kp * (q[3] - c1) - kd * qd[3], -kp * (q[4] - c2) - kd * qd[4],
                                                    -kp * (q[5] - c3) - kd * qd[5]), tol)
                k += 1
                qs.append(q)
                qds.append(qd)
                contacts.append((foot, body, depth))
                if (foot and not landed) or body or not math.isfinite(q[1] + qd[1]):
                    break  # a touch-down, a fall, a blow-up: let the rules look
                landed = foot
        if qs:
            n = len(qs)
            works += [work] * (n - len(works))
            tensions += [0.0] * (n - len(tensions))
            q_rows, qd_rows = np.array(qs), np.array(qds)
            foot_rows, body_rows, depth = (np.array(column) for column in zip(*contacts, strict=True))
            log.write(q_rows, qd_rows, foot_rows, body_rows, depth, works, tensions,
                      self.rules.derive(q_rows, qd_rows, depth))

    def _advance_step(self, torques: tuple[float, float, float], tolerance: float) -> tuple:
        """One step and what follows it: (q, qd, foot contact, body contact, depth)."""
        eng = self.engine
        eng.step(torques)
        q, qd = eng.read()
        contact = eng.contacts(tolerance)
        return q, qd, contact.foot, contact.body, contact.depth

    def _trajectory(self, log: StepLog, wire: Wire, k: int) -> Trajectory:
        """The recorded rows 0..k-1 and the final state k, in the layout replays expect."""
        dt = self.cfg.sim.dt
        q = [tuple(row) for row in log.q[:k + 1].tolist()]
        qd = [tuple(row) for row in log.qd[:k + 1].tolist()]
        return Trajectory(
            t=[s * dt for s in range(k)],
            q=q[:k],
            qd=qd[:k],
            tension=log.tension[:k].tolist(),
            wire_length=[wire.length(row[3:]) for row in q[:k]],
            foot_contact=log.foot[1:k + 1].tolist(),
            body_contact=log.body[1:k + 1].tolist(),
            t_end=k * dt,
            q_end=q[k],
            qd_end=qd[k],
        )


def simulate(cfg: JumpConfig, design: DesignConfig | None = None, record: bool = False
             ) -> tuple[Outcome, Trajectory | None]:
    """Simulate one design (default: `cfg.design`) with a fresh engine."""
    jumper = Jumper(cfg)
    try:
        return jumper.run(design if design is not None else cfg.design, record)
    finally:
        jumper.close()


def settings_line(cfg: JumpConfig) -> str:
    s = cfg.sim
    return (f"engine {s.engine}, dt {s.dt * 1e3:g} ms, tendon {TendonModel(cfg.tendon.model).value}, "
            f"T {cfg.actuator.tension:g} N, mu {s.friction:g}, restitution {s.restitution:g}, "
            f"solver iterations {s.solver_iterations}, contact distance {cfg.outcome.contact_distance:g} mm")
