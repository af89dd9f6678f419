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
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.batch import NativeBatch
from pipeline.config import ConfigError, DesignConfig, JumpConfig, TendonModel
from pipeline.engine import Engine, NativeWire, make_engine
from pipeline.outcome import DEGENERATE, Outcome, describe
from pipeline.robot import MM, Robot, build_robot
from pipeline.rules import Rules, StepLog, Stop
from pipeline.tendon import DegenerateGeometry, Wire, check_fixed_points, check_geometry, torques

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
        log, eng, robot, model = self.log, self.engine, self.robot, self.model
        tension_max, tol = self.cfg.actuator.tension, self.rules.tolerance
        kp, kd, crouch = robot.kp, robot.kd, robot.crouch
        k = log.n
        q, qd = tuple(log.q[k]), tuple(log.qd[k])
        work = float(log.work[k])
        stance = log.stance()
        pose = robot.pose((q[3], q[4], q[5])) if stance else None
        landed = bool(log.foot[k]) and not stance
        qs, qds, feet, bodies, depths, works, tensions = [], [], [], [], [], [], []
        while k < end:
            theta = (q[3], q[4], q[5])
            tension = 0.0
            tau_w = (0.0, 0.0, 0.0)
            if stance:
                try:
                    length, c1, c2, c3 = wire.state(theta, pose)
                except DegenerateGeometry:
                    log.broken = True
                    break
                if length0 - length < stroke:
                    tension = tension_max
                    tau_w = torques(model, tension, c1, c2, c3)
            eng.step((
                tau_w[0] - kp * (theta[0] - crouch[0]) - kd * qd[3],
                tau_w[1] - kp * (theta[1] - crouch[1]) - kd * qd[4],
                tau_w[2] - kp * (theta[2] - crouch[2]) - kd * qd[5],
            ))
            k += 1
            q, qd = eng.read()
            contact = eng.contacts(tol)
            work += tau_w[0] * (q[3] - theta[0]) + tau_w[1] * (q[4] - theta[1]) + tau_w[2] * (q[5] - theta[2])
            qs.append(q)
            qds.append(qd)
            feet.append(contact.foot)
            bodies.append(contact.body)
            depths.append(contact.depth)
            works.append(work)
            tensions.append(tension)
            if stance:
                if contact.foot:
                    pose = robot.pose((q[3], q[4], q[5]))
                else:
                    stance = False
                    log.liftoff = k
            elif contact.foot and not landed:
                break  # a touch-down
            landed = contact.foot
            if contact.body or not math.isfinite(sum(q) + sum(qd)):
                break
        if qs:
            q_rows, qd_rows, depth = np.array(qs), np.array(qds), np.array(depths)
            log.write(q_rows, qd_rows, feet, bodies, depth, works, tensions, self.rules.derive(q_rows, qd_rows, depth))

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


def check_inputs(cfg: JumpConfig) -> None:
    """Reject fixed wire points, and a single design, whose wire has no defined torque."""
    robot = build_robot(cfg.robot)
    problem = check_fixed_points(robot)
    if problem is None:
        reason = check_geometry(robot, *design_points(cfg.design))
        if reason is not None:
            d = cfg.design
            problem = f"design=({d.x_h}, {d.y_h}, {d.x_k}, {d.y_k}) mm: {reason}"
    if problem is not None:
        raise ConfigError(problem)


def settings_line(cfg: JumpConfig) -> str:
    s = cfg.sim
    return (f"engine {s.engine}, dt {s.dt * 1e3:g} ms, tendon {TendonModel(cfg.tendon.model).value}, "
            f"T {cfg.actuator.tension:g} N, mu {s.friction:g}, restitution {s.restitution:g}, "
            f"solver iterations {s.solver_iterations}, contact distance {cfg.outcome.contact_distance:g} mm")


def _task(dcfg: DictConfig) -> None:
    cfg: JumpConfig = OmegaConf.to_object(dcfg)
    outcome, _ = simulate(cfg)
    d = cfg.design
    print(f"design          x_h {d.x_h:g}, y_h {d.y_h:g}, x_k {d.x_k:g}, y_k {d.y_k:g} mm")
    print(f"settings        {settings_line(cfg)}")
    print(describe(outcome, cfg.outcome.height_threshold))


def main() -> None:
    cli.run("jump", _task, check_inputs)


if __name__ == "__main__":
    main()
