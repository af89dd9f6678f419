"""Stage 5: Section 4's static model at the crouch, checked against the simulated designs.

For a design, Eq. (3) gives L_i = (p_i^a - p_i) (x) e_i^b = c_i at the crouch, the torque model
gives tau = T M c (M is the model's matrix, `pipeline.model.tendon.torques`), and Eq. (2) says
tau = J^T R (Fx, Fy) for a force on the paper's toe. Least squares gives the (Fx, Fy) that best
explains tau (3 equations, 2 unknowns; the residual says how far no toe force explains it),
K = -Fy / T and |Fx| / |Fy|. With Fx = 0, tau = Fy J^T R e_y, so a design that pushes straight down
needs c = -K M^-1 J^T R e_y: for `eq1` that is exactly Eq. (4). The loci of P2a and P1a that meet it
for a cluster's K are rays in the design plane (`loci`).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from pipeline.config import AnalyticConfig, DesignConfig, TendonModel
from pipeline.model.design import PARAMETERS, design_of
from pipeline.model.robot import MM, Robot
from pipeline.model.tendon import check_geometry, torques
from pipeline.sim.spec import RunSpec
from pipeline.stages.filter import sample_failures


def model_matrix(model: TendonModel) -> np.ndarray:
    """M with tau = T M c for the torque model (columns: the model's response to unit c_i)."""
    return np.array([torques(model, 1.0, *np.eye(3)[i]) for i in range(3)]).T


def toe_jacobian_force_map(robot: Robot) -> np.ndarray:
    """A = J^T R (3 x 2) at the crouch: tau = A (Fx, Fy), Eq. (2)."""
    _, l2, l3, l4 = robot.lengths
    t1, t2, t3 = robot.crouch
    a1, a2, a3 = t1, t1 + t2, t1 + t2 + t3
    jac = np.array([
        [l2 * math.cos(a1) + l3 * math.cos(a2) + l4 * math.cos(a3), l3 * math.cos(a2) + l4 * math.cos(a3),
         l4 * math.cos(a3)],
        [l2 * math.sin(a1) + l3 * math.sin(a2) + l4 * math.sin(a3), l3 * math.sin(a2) + l4 * math.sin(a3),
         l4 * math.sin(a3)],
    ])
    rot = np.array([[math.sin(a3), math.cos(a3)], [-math.cos(a3), math.sin(a3)]])
    return jac.T @ rot


def com_offset_from_toe(robot: Robot) -> float:
    """Horizontal distance [mm] of the crouch CoM ahead of the paper's toe (0 = projects onto it)."""
    place = robot.place(np.array([robot.crouch_pose()]))
    ankle = robot.joints[2]
    toe = robot.points(place, 3, (ankle[0], ankle[1] - robot.lengths[3]))[0, 0]
    return float((robot.coms(place)[0] - toe).real) / MM


def analyse(spec: RunSpec, designs: pd.DataFrame) -> pd.DataFrame:
    """Per design: L1..L3 [mm], the least-squares toe force [N], its residual [Nm], K, |Fx|/|Fy|,
    and the relative residual of Eq. (4)'s structure c = -K M^-1 A e_y."""
    robot, tension = spec.robot, spec.tension
    force_map = toe_jacobian_force_map(robot)
    m = model_matrix(spec.tendon)
    vertical = np.linalg.solve(m, force_map[:, 1])  # c per unit (-K)
    rows = []
    for row in designs.itertuples(index=False):
        run = spec.with_design(design_of(row))
        if check_geometry(robot, run.p1a, run.p2a, run.p0a, run.p3a) is not None:
            rows.append({"design_id": row.design_id})
            continue
        _, c1, c2, c3 = run.wire().state(robot.crouch)
        c = np.array([c1, c2, c3])
        tau = tension * m @ c
        force, *_ = np.linalg.lstsq(force_map, tau, rcond=None)
        residual = float(np.linalg.norm(force_map @ force - tau))
        k = -force[1] / tension
        k_fit = -float(c @ vertical) / float(vertical @ vertical)
        eq4 = float(np.linalg.norm(c + k_fit * vertical) / np.linalg.norm(c))
        rows.append({
            "design_id": row.design_id, "L1": c1 / MM, "L2": c2 / MM, "L3": c3 / MM,
            "Fx": force[0], "Fy": force[1], "force_residual": residual, "K": k,
            "fx_over_fy": abs(force[0]) / abs(force[1]) if force[1] else math.inf,
            "eq4_K": k_fit, "eq4_rel_residual": eq4,
        })
    return designs[["design_id", *PARAMETERS]].merge(pd.DataFrame(rows), on="design_id", how="left")


def _rays(origin: np.ndarray, reference: np.ndarray, target: float) -> list[np.ndarray]:
    """Unit directions e from `origin` with (origin - reference) (x) e = target (two or none)."""
    r = origin - reference
    norm = float(np.hypot(*r))
    if norm == 0 or abs(target) > norm:
        return []
    beta, delta = math.atan2(r[1], r[0]), math.asin(target / norm)
    return [np.array([math.cos(a), math.sin(a)]) for a in (beta + delta, beta + math.pi - delta)]


def loci(spec: RunSpec, k: float, p2a_design: tuple[float, float], length: float = 0.2
         ) -> dict[str, list[np.ndarray]]:
    """Segments (2 x 2 arrays, design-plane mm) of the P2a locus for this K, and the P1a points that
    meet rows 1-2 given the cluster's P2a [mm]. Computed at the crouch, mapped back to theta = 0."""
    robot = spec.robot
    vertical = np.linalg.solve(model_matrix(spec.tendon), toe_jacobian_force_map(robot)[:, 1])
    c_need = -k * vertical
    place = robot.place_in_sigma0(robot.crouch)  # Sigma0 is the world here
    joints = [np.array([z.real, z.imag]) for z in place.shift[0, 1:]]

    def at_crouch(link: int, p: tuple[float, float]) -> np.ndarray:
        z = robot.points(place, link, p)[0, 0]
        return np.array([z.real, z.imag])

    def to_design(p: np.ndarray, link: int) -> np.ndarray:
        """The design-plane point [mm] (theta = 0) that the crouch carries to Sigma0 point p on `link`."""
        ref0 = complex(*robot.joints[link - 1])
        z = (complex(*p) - place.shift[0, link]) / place.rot[0, link] + ref0
        return np.array([z.real, z.imag]) / MM

    out: dict[str, list[np.ndarray]] = {"p2a": [], "p1a": []}
    p3a = at_crouch(3, spec.p3a)
    # P2a: e3b = unit(P2a - P3a) must satisfy (P3a - P3) (x) e3b = L3 -> rays from P3a
    for e in _rays(p3a, joints[2], c_need[2]):
        out["p2a"].append(np.array([to_design(p3a + s * e, 2) for s in (0.0, length)]))
    p2a = at_crouch(2, spec.with_design(DesignConfig(0.0, 0.0, *p2a_design)).p2a)
    p0a = np.array(spec.p0a)
    # P1a: e2b = unit(P1a - P2a) with (P2a - P2) (x) e2b = L2; e1b = unit(P0a - P1a) with (P0a - P1) (x) e1b = L1
    for e2 in _rays(p2a, joints[1], c_need[1]):
        for e1 in _rays(p0a, joints[0], c_need[0]):
            # P1a = P2a + s e2 = P0a - u e1, s, u > 0
            mat = np.column_stack([e2, e1])
            if abs(np.linalg.det(mat)) < 1e-12:
                continue
            s, u = np.linalg.solve(mat, p0a - p2a)
            if s > 0 and u > 0:
                out["p1a"].append(to_design(p2a + s * e2, 1))
    return out


def analyse_sample(spec: RunSpec, cfg: AnalyticConfig, outcomes: pd.DataFrame, solutions: pd.DataFrame
                   ) -> pd.DataFrame:
    """`analyse` of every success and `cfg.failure_sample` random failures, with a `success` column."""
    contrast = sample_failures(outcomes, cfg.failure_sample, cfg.seed)
    columns = ["design_id", *PARAMETERS]
    analysed = analyse(spec, pd.concat([solutions[columns], contrast[columns]], ignore_index=True))
    analysed["success"] = analysed["design_id"].isin(solutions["design_id"])
    return analysed


def cluster_loci(spec: RunSpec, analysed: pd.DataFrame, labels: pd.DataFrame, stats: pd.DataFrame
                 ) -> dict[int, dict[str, list[np.ndarray]]]:
    """`loci` for each reported cluster's mean K, at its mean P2a."""
    cluster_k = analysed.merge(labels, on="design_id").groupby("cluster")["K"].mean()
    out = {}
    for row in stats.itertuples(index=False):
        k = cluster_k.get(row.cluster, math.nan)
        if np.isfinite(k):
            out[int(row.cluster)] = loci(spec, float(k), (row.x_k_mean, row.y_k_mean))
    return out
