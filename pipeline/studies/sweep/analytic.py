"""Stage: Section 4's static model at the crouch (`pipeline.model.statics`), checked against the simulated
designs. Per design: the moment arms L1..L3 (Eq. 3), the toe force that best explains the wire torques
through Eq. (2) (least squares: 3 equations, 2 unknowns), K = -Fy / T, |Fx| / |Fy|, how far the arms are
from Eq. (4)'s structure, and how far the design lies from the designs whose toe force is vertical for
its own K (the paper's claim: K constrains where the pulleys must sit)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.stats import mannwhitneyu

from pipeline.config import AnalyticConfig, DesignConfig
from pipeline.model import statics
from pipeline.model.design import PARAMETERS, design_of
from pipeline.model.robot import MM
from pipeline.model.tendon import check_geometry
from pipeline.runs.filter import sample_failures
from pipeline.sim.outcome import SUCCESS
from pipeline.sim.spec import RunSpec

K_STEP = 0.005  # designs whose K rounds to the same multiple of this share one locus


def analyse(spec: RunSpec, designs: pd.DataFrame) -> pd.DataFrame:
    """Per design: L1..L3 [mm], the least-squares toe force [N], its residual [Nm], K, |Fx|/|Fy|,
    and the relative residual of Eq. (4)'s structure c = -K M^-1 A e_y."""
    robot, tension = spec.robot, spec.tension
    force_map = statics.toe_force_map(robot)
    m = statics.model_matrix(spec.tendon)
    vertical = statics.vertical_arms(robot, spec.tendon)  # c per unit (-K)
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


def locus_distances(spec: RunSpec, analysed: pd.DataFrame) -> np.ndarray:
    """Each analysed design's distance [mm] to the nearest design whose toe force is vertical for the
    design's own K (NaN without a K; inf where no such design exists)."""
    out = np.full(len(analysed), np.nan)
    ks = analysed["K"].to_numpy(dtype=float)
    points = analysed[list(PARAMETERS)].to_numpy(dtype=float) * MM
    bins = np.round(ks / K_STEP)
    for b in np.unique(bins[np.isfinite(bins)]):
        rows = np.flatnonzero(bins == b)
        curve = statics.locus(spec.robot, spec.tendon, float(b * K_STEP), spec.p0a, spec.p3a)
        out[rows] = statics.distance_to(points[rows], curve) / MM
    return out


def analyse_sample(spec: RunSpec, cfg: AnalyticConfig, outcomes: pd.DataFrame, solutions: pd.DataFrame,
                   threshold: float) -> pd.DataFrame:
    """`analyse` of every success, up to `cfg.failure_sample` failures that jumped as high (above the
    threshold) and as many random failures, with `group` (success, as_high, failure) and the distance to
    the vertical-force designs of each one's own K."""
    high = outcomes[(outcomes["category"] != SUCCESS) & (outcomes["height"] > threshold)]
    as_high = high.sample(min(len(high), cfg.failure_sample), random_state=cfg.seed) if len(high) else high
    rest = outcomes[~outcomes["design_id"].isin(as_high["design_id"])]
    contrast = sample_failures(rest, cfg.failure_sample, cfg.seed)
    columns = ["design_id", *PARAMETERS]
    groups = [(solutions, "success"), (as_high, "as_high"), (contrast, "failure")]
    table = pd.concat([g[columns].assign(group=name) for g, name in groups], ignore_index=True)
    table = table.drop_duplicates("design_id")
    analysed = analyse(spec, table[columns]).merge(table[["design_id", "group"]], on="design_id")
    analysed["success"] = analysed["group"] == "success"
    analysed["locus_distance"] = locus_distances(spec, analysed)
    return analysed


def locus_test(analysed: pd.DataFrame) -> dict[str, float]:
    """Do the successes lie closer to the vertical-force designs of their own K than the failures that
    jumped as high? Medians [mm] and a one-sided Mann-Whitney U test (successes closer)."""
    ok = analysed.loc[analysed["group"] == "success", "locus_distance"].dropna()
    high = analysed.loc[analysed["group"] == "as_high", "locus_distance"].dropna()
    ok, high = ok[np.isfinite(ok)], high[np.isfinite(high)]
    result = {"successes": float(len(ok)), "as_high": float(len(high)),
              "median_successes_mm": float(ok.median()) if len(ok) else math.nan,
              "median_as_high_mm": float(high.median()) if len(high) else math.nan, "p_value": math.nan,
              "auc": math.nan}
    if len(ok) and len(high):
        test = mannwhitneyu(ok, high, alternative="less")
        result["p_value"] = float(test.pvalue)
        result["auc"] = 1.0 - float(test.statistic) / (len(ok) * len(high))  # P(a success lies closer)
    return result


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
    vertical = statics.vertical_arms(robot, spec.tendon)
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
