"""One jump: a design's pulleys, the wire torques, the engine, and the rules that decide the outcome.

Sequence (Section 3.1): the robot starts at rest in the crouch with the foot flat on the ground.
While the foot touches the ground the wire pulls with constant tension T (and the PD of Section 3.1
acts); from the first step with the foot off the ground (lift-off) only the PD acts, for good.

Outcome rules, all in `conf/outcome`. A fall (trunk, actuator, thigh or shank touching the ground)
is terminal. The early-stop rules end a run only when the outcome can no longer change:
fall; no lift-off by `liftoff_timeout`; touch-down with the jump height not above the threshold
(the robot can only fall from then on, which does not change `too_low`); landed and settled (only
the foot on the ground and the RMS link speed below `settle_speed` for `settle_time`); blow-up.
With `sim.early_stop=false` the same rules classify a run that always lasts `max_time`;
tests/test_jump.py checks that both agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.config import ConfigError, DesignConfig, JumpConfig, TendonModel
from pipeline.engine import Engine, make_engine
from pipeline.outcome import (
    DEGENERATE,
    FELL,
    NO_LIFTOFF,
    SUCCESS,
    TOO_LOW,
    UNFINISHED,
    UNSTABLE,
    Outcome,
    describe,
)
from pipeline.robot import MM, Robot, build_robot
from pipeline.tendon import DegenerateGeometry, Wire, check_fixed_points, check_geometry, torques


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
        self.engine = engine if engine is not None else make_engine(self.robot, cfg.sim)
        self.model = TendonModel(cfg.tendon.model)

    def close(self) -> None:
        self.engine.close()

    def run(self, design: DesignConfig, record: bool = False) -> tuple[Outcome, Trajectory | None]:
        p1a, p2a = design_points(design)
        reason = check_geometry(self.robot, p1a, p2a)
        if reason is not None:
            return Outcome.not_simulated(DEGENERATE, reason), None
        return self._simulate(Wire(self.robot, p1a, p2a), record)

    def _simulate(self, wire: Wire, record: bool) -> tuple[Outcome, Trajectory | None]:
        cfg, robot, eng = self.cfg, self.robot, self.engine
        sim, out = cfg.sim, cfg.outcome
        dt, g = sim.dt, sim.gravity
        tension_max = cfg.actuator.tension
        stroke = cfg.actuator.stroke * MM if cfg.actuator.stroke_limit else math.inf
        kp, kd, crouch = robot.kp, robot.kd, robot.crouch
        tol = out.contact_distance * MM
        threshold = out.height_threshold * MM
        settle_ke = 0.5 * robot.mass * out.settle_speed**2
        max_steps = round(sim.max_time / dt)
        timeout_steps = round(out.liftoff_timeout / dt)
        settle_steps = max(1, round(out.settle_time / dt))

        q0 = robot.crouch_pose()
        eng.reset(q0)
        q, qd = eng.read()
        length0 = wire.length(crouch)
        e0 = sum(robot.mechanical_energy(q, qd, g))
        traj = Trajectory() if record else None

        stance, lifted, touched, fell, settled, unstable = True, False, False, False, False, False
        t_lo = t_td = math.nan
        max_heel = max_toe = max_com = -math.inf
        calm = 0
        work = 0.0
        lo_energy = (math.nan, math.nan, math.nan, math.nan)  # gain, spring, wire travel, work
        reason = "max_time"
        max_speed, max_depth = out.unstable_speed, out.unstable_penetration * MM
        max_rate = max_speed / robot.lengths[3]  # [rad/s] a foot tip faster than unstable_speed
        pose = robot.pose(crouch)
        step = 0
        while step < max_steps:
            theta = (q[3], q[4], q[5])
            tension = 0.0
            tau_w = (0.0, 0.0, 0.0)
            length = math.nan
            if stance:
                try:
                    length, c1, c2, c3 = wire.state(theta, pose)
                except DegenerateGeometry:
                    unstable, reason = True, "degenerate_wire_in_motion"
                    break
                if length0 - length < stroke:
                    tension = tension_max
                    tau_w = torques(self.model, tension, c1, c2, c3)
            tau = (
                tau_w[0] - kp * (theta[0] - crouch[0]) - kd * qd[3],
                tau_w[1] - kp * (theta[1] - crouch[1]) - kd * qd[4],
                tau_w[2] - kp * (theta[2] - crouch[2]) - kd * qd[5],
            )
            if traj is not None:
                traj.t.append(step * dt)
                traj.q.append(q)
                traj.qd.append(qd)
                traj.tension.append(tension)
                traj.wire_length.append(length if stance else wire.length(theta, pose))
            eng.step(tau)
            step += 1
            q, qd = eng.read()
            work += tau_w[0] * (q[3] - theta[0]) + tau_w[1] * (q[4] - theta[1]) + tau_w[2] * (q[5] - theta[2])
            contact = eng.contacts(tol)
            if traj is not None:
                traj.foot_contact.append(contact.foot)
                traj.body_contact.append(contact.body)

            # NaN and inf survive the sums; so one isfinite covers all twelve numbers
            if (not math.isfinite(sum(q) + sum(qd)) or contact.depth > max_depth
                    or abs(qd[0]) > max_speed or abs(qd[1]) > max_speed
                    or max(abs(qd[2]), abs(qd[3]), abs(qd[4]), abs(qd[5])) > max_rate):
                unstable, reason = True, "unstable"
                break
            pose = robot.pose((q[3], q[4], q[5]))
            heel, toe, com = robot.heights(q, pose)
            max_heel, max_toe, max_com = max(max_heel, heel), max(max_toe, toe), max(max_com, com)
            if contact.body:
                fell, reason = True, "fell"
                break
            if stance and not contact.foot:
                stance, lifted, t_lo = False, True, step * dt
                kinetic, potential = robot.mechanical_energy(q, qd, g)
                travel = length0 - wire.length((q[3], q[4], q[5]), pose)
                spring = 0.5 * kp * sum((q[3 + i] - crouch[i]) ** 2 for i in range(3))
                lo_energy = (kinetic + potential - e0, spring, travel, work)
            elif lifted and not touched and contact.foot:
                touched, t_td = True, step * dt
                if sim.early_stop and min(max_heel, max_toe) <= threshold:
                    reason = "touchdown_below_threshold"
                    break
            if touched:
                calm = calm + 1 if (contact.foot and robot.mechanical_energy(q, qd, g)[0] < settle_ke) else 0
                if calm >= settle_steps and not settled:
                    settled = True
                    if sim.early_stop:
                        reason = "landed_settled"
                        break
            if sim.early_stop and not lifted and step >= timeout_steps:
                reason = "no_liftoff_timeout"
                break

        if traj is not None:
            traj.t_end, traj.q_end, traj.qd_end = step * dt, q, qd
        gain, spring, travel, lo_work = lo_energy
        if not lifted:  # the budget up to the end of stance is still informative
            kinetic, potential = robot.mechanical_energy(q, qd, g)
            travel = length0 - wire.length((q[3], q[4], q[5]))
            gain = kinetic + potential - e0
            spring = 0.5 * kp * sum((q[3 + i] - crouch[i]) ** 2 for i in range(3))
            lo_work = work
        wire_work = tension_max * min(travel, stroke)
        height = min(max_heel, max_toe)
        if unstable:
            category = UNSTABLE
        elif not lifted or (t_lo > out.liftoff_timeout):
            category = NO_LIFTOFF
        elif height <= threshold:
            category = TOO_LOW
        elif fell:
            category = FELL
        elif not touched:
            category = UNFINISHED
        else:
            category = SUCCESS
        outcome = Outcome(
            category=category,
            stop_reason=reason,
            lifted_off=lifted,
            t_liftoff=t_lo,
            max_heel=max_heel / MM,
            max_toe=max_toe / MM,
            height=height / MM,
            max_com=max_com / MM,
            touched_down=touched,
            t_touchdown=t_td,
            fell=fell,
            landed_upright=touched and not fell and reason != "touchdown_below_threshold",
            t_end=step * dt,
            steps=step,
            wire_travel=travel / MM,
            wire_work=wire_work,
            tendon_work=lo_work,
            energy_gain=gain,
            spring_energy=spring,
            energy_excess=gain + spring - wire_work,
        )
        return outcome, traj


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
