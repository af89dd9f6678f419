"""Stepping with torques computed in Python, for every engine and torque model.

Each step reads the state, computes the wire torque of the run's tendon model and the PD of
Section 3.1, and applies them as joint torques. While the foot touches the ground the wire pulls
with the run's tension for the share of each step within its stroke (`pipeline.sim.stroke`); from the
first state with the foot off the ground (lift-off) only the PD acts, for good. A block ends itself at
every state where a rule may fire (a touch-down, a body contact, a blow-up) so the rules never wait for
the block's end.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pipeline.model.robot import joint_torque
from pipeline.model.tendon import DegenerateGeometry, torques
from pipeline.sim.engine import TorqueEngine
from pipeline.sim.rules import StepLog, Stop
from pipeline.sim.stepping import Finish, Run
from pipeline.sim.stroke import stroke_share

BLOCK = 250  # steps between looks at the rules (a block also ends at every state where a rule may fire)


def step_torques(engine: TorqueEngine, runs: Sequence[Run], finish: Finish) -> None:
    """The stepping contract (pipeline.sim.stepping) for an engine driven by torques."""
    log: StepLog | None = None
    for i, run in enumerate(runs):
        if log is None or log.capacity != run.rules.max_steps:
            log = StepLog(run.rules.max_steps)
        finish(i, log, _simulate(engine, run, log))


def _simulate(engine: TorqueEngine, run: Run, log: StepLog) -> Stop:
    """Run one design block by block until a rule ends it."""
    rules, robot = run.rules, run.spec.robot
    length0 = run.wire.length(robot.crouch)
    engine.set_friction(run.spec.physics.friction)
    engine.reset(robot.crouch_pose())
    log.start(*engine.read())
    while True:
        since = log.n
        end = min(since + BLOCK, rules.max_steps)
        if log.stance() and rules.early_stop and since < rules.timeout_steps:
            end = min(end, rules.timeout_steps)  # the timeout rule looks at a block's last state
        _advance(engine, run, log, length0, end)
        if rules.may_stop(log, since):
            stop = rules.stop(log)
            if stop is not None:
                return stop


def _advance(engine: TorqueEngine, run: Run, log: StepLog, length0: float, end: int) -> None:
    """Steps up to state `end`; stops early at a state where a rule may fire or the wire degenerates."""
    spec, wire, rules = run.spec, run.wire, run.rules
    robot, model, stroke = spec.robot, spec.tendon, spec.stroke
    advance = engine.advance
    tension_max, tol, dt, limited = spec.tension, rules.tolerance, spec.dt, math.isfinite(stroke)
    kp, kd, (c1, c2, c3) = robot.kp, robot.kd, robot.crouch
    kp_f, kd_f = robot.kp_flight, robot.kd_flight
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
            if limited:  # the shortening's rate: c_i = -dL/dtheta_i
                rate = m1 * qd[3] + m2 * qd[4] + m3 * qd[5]
                tension = tension_max * float(stroke_share(length0 - length, rate, stroke, dt))
            else:
                tension = tension_max
            t1, t2, t3 = torques(model, tension, m1, m2, m3)
            q, qd, foot, body, depth = advance((joint_torque(t1, kp, kd, c1, theta[0], qd[3]),
                                                joint_torque(t2, kp, kd, c2, theta[1], qd[4]),
                                                joint_torque(t3, kp, kd, c3, theta[2], qd[5])), tol)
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
            q, qd, foot, body, depth = advance((joint_torque(0.0, kp_f, kd_f, c1, q[3], qd[3]),
                                                joint_torque(0.0, kp_f, kd_f, c2, q[4], qd[4]),
                                                joint_torque(0.0, kp_f, kd_f, c3, q[5], qd[5])), tol)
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
        log.write(q_rows, qd_rows, foot_rows, body_rows, depth, works, tensions, rules.derive(q_rows, qd_rows, depth))
