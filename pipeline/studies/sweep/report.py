"""report.md: our numbers beside the paper's, with the settings and the numerical checks behind them."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.atomic import atomic_write
from pipeline.config import PipelineConfig
from pipeline.execution.versions import versions_line
from pipeline.model import paper
from pipeline.model.design import PARAMETERS
from pipeline.outputs.declared import Output, in_section
from pipeline.outputs.markdown import markdown_table
from pipeline.sim.jumper import settings_line
from pipeline.sim.outcome import SUCCESS
from pipeline.studies.sweep.outputs import ENGINES, FILES, HONESTY, OUTCOMES, REPLAYS, ROBUST, SECTION4
from pipeline.studies.sweep.results import SweepResults
from pipeline.studies.sweep.robust.report import robust_answer, robust_section


def not_table1(cfg: PipelineConfig) -> str:
    """Empty for Table 1's robot; else the words that say the paper's numbers belong to another robot."""
    differ = paper.differences(cfg.robot, cfg.actuator.tension)
    if not differ:
        return ""
    return (f"The paper's numbers are Table 1's robot's; robot {cfg.robot.name} differs from it in {len(differ)} "
            "key(s) (the settings line lists them), so they are quoted for orientation, not as its target, and the "
            "paper's cluster means are placed at the same place on this robot's links (from the hip and the knee)")


def _paper_vs_ours(stats: pd.DataFrame, solutions: pd.DataFrame, means: dict) -> pd.DataFrame:
    rows = []
    ours = stats[[f"{p}_mean" for p in PARAMETERS]].to_numpy() if len(stats) else np.empty((0, 4))
    pts = solutions[list(PARAMETERS)].to_numpy() if len(solutions) else np.empty((0, 4))
    for k, mean in means.items():
        m = np.array(mean)
        row = {"paper cluster": k, "paper size": paper.CLUSTER_SIZES[k],
               "paper mean (x_h, y_h, x_k, y_k)": ", ".join(f"{v:g}" for v in mean),
               "paper SD": ", ".join(f"{v:g}" for v in paper.CLUSTER_SDS[k])}
        if len(ours):
            d = np.linalg.norm(ours - m, axis=1)
            j = int(d.argmin())
            row["nearest our cluster"] = int(stats["cluster"].iloc[j])
            row["its distance [mm]"] = float(d[j])
        else:
            row["nearest our cluster"], row["its distance [mm]"] = "-", math.nan
        row["nearest our success [mm]"] = float(np.linalg.norm(pts - m, axis=1).min()) if len(pts) else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def _ours_table2(stats: pd.DataFrame) -> pd.DataFrame:
    if stats.empty:
        return stats
    out = pd.DataFrame({"cluster": stats["cluster"], "size": stats["size"]})
    for p in PARAMETERS:
        out[f"{p} M(SD)"] = [f"{m:.2f}({s:.2f})" for m, s in zip(stats[f"{p}_mean"], stats[f"{p}_sd"], strict=True)]
    return out


def _our_choices(cfg: PipelineConfig) -> pd.DataFrame:
    s, o, r = cfg.sim, cfg.outcome, cfg.robot
    rows = [
        ("foot geometry", "60 mm axis, 15 mm thickness behind it; heel/toe = ground-side corners (README)"),
        ("actuator placement", f"centre {list(r.actuator_center)} mm, rigid on the trunk, P0a at its lower face"),
        ("joint stops (deg)", f"lower {list(r.stop_lower_deg)}, upper {list(r.stop_upper_deg)}"),
        ("engine", s.engine), ("timestep", f"{s.dt * 1e3:g} ms"), ("max time", f"{s.max_time:g} s"),
        ("gravity", f"{s.gravity:g} m/s^2"), ("friction mu", f"{s.friction:g}"),
        ("restitution", f"{s.restitution:g}"), ("solver iterations", str(s.solver_iterations)),
        ("joint velocity limit", f"{s.max_joint_velocity:g} rad/s"), ("planar slider mass", f"{s.slider_mass:g} kg"),
        ("contact distance", f"{o.contact_distance:g} mm"), ("lift-off timeout", f"{o.liftoff_timeout:g} s"),
        ("settled", f"RMS speed < {o.settle_speed:g} m/s for {o.settle_time:g} s"),
        ("blow-up", f"> {o.unstable_speed:g} m/s or > {o.unstable_penetration:g} mm penetration"),
        ("stroke limit", f"{'on' if cfg.actuator.stroke_limit else 'off'} ({cfg.actuator.stroke:g} mm)"),
        ("clusters", f"Ward, cut at {cfg.cluster.distance_threshold or cfg.cluster.n_clusters} "
                     f"({'distance' if cfg.cluster.distance_threshold else 'clusters'})"),
    ]
    return pd.DataFrame(rows, columns=["parameter the paper does not give", "our value"])


def _stability_text(stability: pd.DataFrame, successes: int) -> str:
    if stability.empty:
        return "No design was re-simulated (the sample is empty)."
    worst = stability["jaccard_success"].min()
    lines = [markdown_table(stability, ".3f"), ""]
    if successes == 0:
        lines.append("There are no successes at the base timestep; the height columns are what moves.")
    elif worst < 0.5:
        lines.append(f"**The success set is not stable under a smaller timestep: its Jaccard index falls to "
                     f"{worst:.2f} (successes lost and gained above). Which individual designs succeed at the default "
                     f"dt is to a large part numerical noise; jump heights (the height columns) are robust.**")
    else:
        lines.append(f"The success set keeps a Jaccard index of at least {worst:.2f} when dt shrinks.")
    lines.append("\nThe sample holds every success, as many random failures, and the successes' grid neighbours "
                 "(`stability.neighbourhood` steps): new successes at a smaller dt appear next to the old ones, and a "
                 "random sample of failures would almost never contain them. Designs further away that become "
                 "successes are not seen; `make engines` compares whole grids.")
    return "\n".join(lines)


def _loci_text(cluster_loci: dict, cfg: PipelineConfig) -> str:
    """Say whether the Eq. (4) loci reach the swept box at all (a plot that shows nothing needs words)."""
    if not cluster_loci:
        return "No cluster, no loci."
    box = {p: getattr(cfg.grid, p) for p in PARAMETERS}
    lines = []
    for label, locus in cluster_loci.items():
        inside_p2a = any(
            box["x_k"][0] <= x <= box["x_k"][1] and box["y_k"][0] <= y <= box["y_k"][1]
            for seg in locus["p2a"] for x, y in (seg[0] + f * (seg[1] - seg[0]) for f in np.linspace(0, 1, 200)))
        inside_p1a = any(box["x_h"][0] <= x <= box["x_h"][1] and box["y_h"][0] <= y <= box["y_h"][1]
                         for x, y in locus["p1a"])
        lines.append(f"| {label} | {len(locus['p2a'])} | {'yes' if inside_p2a else 'no'} | {len(locus['p1a'])} | "
                     f"{'yes' if inside_p1a else 'no'} |")
    return ("Loci for each cluster's mean K under the configured torque model (rays of P2a, points of P1a):\n\n"
            "| cluster | P2a rays | a ray crosses the (x_k, y_k) box | P1a points | one lies in the (x_h, y_h) box |\n"
            "|---|---|---|---|---|\n" + "\n".join(lines))


def _locus_text(test: dict[str, float]) -> str:
    """The locus measurement in one answer: are successes closer to their own K's locus than the failures
    that jumped as high?"""
    if not test["successes"] or not test["as_high"]:
        return "Not measurable here: it needs successes and failures that jumped as high."
    closer = test["p_value"] < 0.05 and test["auc"] > 0.5
    answer = "Yes, in part" if closer else "No"
    return (f"{answer}: the successes lie a median {test['median_successes_mm']:.1f} mm from the designs whose "
            f"toe force is vertical at their own K, the failures that jumped as high {test['median_as_high_mm']:.1f}"
            f" mm (n {test['successes']:.0f} and {test['as_high']:.0f}; a success lies closer in "
            f"{test['auc']:.0%} of pairs, one-sided Mann-Whitney p = {test['p_value']:.2g}). "
            + ("Closer, but more than 10 mm off: the loci narrow where to look, they do not pick the successes "
               "out." if closer and test["median_successes_mm"] > 10 else
               "Closer and near it." if closer else "The loci do not tell successes from jumps as high."))


def _engines_text(across: pd.DataFrame, engine: str) -> str:
    """Which conclusions hold in every engine: the paper's cluster means are cheap to run everywhere; the
    grid-wide comparison is `python -m pipeline.compare` (`make engines`)."""
    if across.empty:
        return ("The paper's cluster means were not run in other engines (`compare.engines` is empty); "
                "`make engines` compares whole grids across engines.")
    ran = across[~across["category"].str.startswith("unavailable")]
    fails = ran.groupby("engine")["category"].apply(lambda c: (c != "success").all())
    verdict = ("in every engine" if fails.all() else
               f"only in {', '.join(fails[fails].index)}" if fails.any() else "in no engine")
    return (f"The paper's four Table 2 cluster means at this dt in each engine:\n\n{markdown_table(across, '.1f')}\n\n"
            f"\"None of the paper's cluster means is a success\" holds {verdict}. This report's grid results come "
            f"from one engine ({engine}); `make engines` "
            f"(`python -m pipeline.compare grid=coarse`) runs a whole grid in every engine and states which grid-wide "
            f"conclusions (success set, heights) hold in all of them.")


def _replay_text(replays: pd.DataFrame) -> str:
    if replays.empty:
        return "No recordings were written (`replay.enabled=false`)."
    films = "\n\n".join(f"![{r.reason}]({r.filmstrip})" for r in replays.itertuples() if r.filmstrip)
    failed = int((~replays["reproduced"]).sum())
    return (f"{len(replays)} Rerun recordings in `replay/` (open with `rerun replay/<file>.rrd`; the design space: "
            f"`rerun overview.rrd`); {failed} of them did not reproduce the sweep's outcome row.\n\n"
            f"{markdown_table(replays[['design_id', 'reason', 'recording']])}\n\n"
            "Cluster representatives (the success nearest "
            f"each cluster mean):\n\n{films or '_(no clusters)_'}")


def _paper_means_verdict(across: pd.DataFrame, r: SweepResults) -> str:
    """Whether the paper's Table 2 means succeed: in each engine run (its own settings at this dt) and, with
    the robust stage, under its ensemble."""
    ran = across[~across["category"].str.startswith("unavailable")] if len(across) else across
    if ran.empty:
        return "The paper's Table 2 cluster means were not run (`compare.engines` is empty or unavailable)."
    parts = []
    for engine, rows in ran.groupby("engine", sort=False):
        counts = rows["category"].value_counts()
        parts.append(f"{engine} {int(counts.get(SUCCESS, 0))} of {len(rows)} ("
                     + ", ".join(f"{n} {c}" for c, n in counts.items()) + ")")
    ok = int((ran["category"] == SUCCESS).sum())
    head = ("**None of the paper's four Table 2 cluster means succeeds**" if ok == 0 else
            f"**{ok} of the {len(ran)} runs of the paper's Table 2 cluster means succeed**")
    text = (f"{head} in the engines run here (each with its own settings at dt {ran['dt_ms'].iloc[0]:g} ms): "
            + "; ".join(parts) + ".")
    if r.robust is not None and len(r.robust.paper):
        runs = ", ".join(f"P{int(row.paper_cluster)} {int(row.successes)}/{int(row.runs)}"
                         for row in r.robust.paper.sort_values("paper_cluster").itertuples(index=False))
        text += f" Under the robust ensemble their runs succeed: {runs}."
    return text


def verdict(r: SweepResults) -> str:
    """The report's opening: what this run found, in its own numbers, before any setting."""
    cfg, found = r.cfg, len(r.solutions)
    robust = ("Robustness was not assessed (`robust=off`)." if r.robust is None else
              robust_answer(r.robust, cfg.outcome.height_threshold, "the tolerances of the Robust section"))
    whose = not_table1(cfg)
    return "\n".join([f"- **{found:,} of {len(r.designs):,} designs succeed** on this grid (step "
                      f"{cfg.grid.step:g} mm); the paper reports {paper.SOLUTIONS} on its 1.5 mm grid"
                      + (f" for Table 1's robot. {whose}." if whose else "."),
                      f"- {_paper_means_verdict(r.engines, r)}", f"- {robust}"])


def write_report(out: Path, r: SweepResults, written: list[Output]) -> None:
    """Write report.md from a finished study's results and the declared files written for it (`written`)."""
    cfg, solutions, stats, analysed, outcomes = r.cfg, r.solutions, r.table2, r.analysed, r.outcomes

    def images(section: str) -> str:
        return "\n\n".join(o.image() for o in in_section(written, section) if o.name.endswith(".png"))

    def cited(section: str) -> str:
        return ", ".join(o.cited() for o in in_section(written, section))

    sim = outcomes[outcomes["category"] != "degenerate_geometry"]
    excess = sim["energy_excess"] * 1e3
    cats = outcomes["category"].value_counts().rename_axis("category").reset_index(name="designs")
    ok = analysed[analysed["success"]]
    bad = analysed[~analysed["success"]]

    def q(s: pd.Series) -> str:
        s = s.dropna()
        return f"median {s.median():.3f}, 5-95 % [{s.quantile(.05):.3f}, {s.quantile(.95):.3f}]" if len(s) else "-"

    our_sizes = ", ".join(map(str, stats["size"].tolist())) or "-"
    com_ahead = r.com_ahead_of_toe_mm
    text = f"""# jumpwire report

{verdict(r)}

Settings: {settings_line(r.spec)}.
Software: {versions_line(r.versions)}.
Grid: {len(r.designs):,} designs (step {cfg.grid.step:g} mm). Wall time of this run's stages: {r.elapsed_s:.1f} s
({", ".join(f"{k} {v:.1f} s" for k, v in r.timings.items())}).

## Paper vs. ours
{f"{chr(10)}{not_table1(cfg)}.{chr(10)}" if not_table1(cfg) else ""}
| | paper | ours |
|---|---|---|
| successful designs | {paper.SOLUTIONS} | {len(solutions)} |
| four largest clusters | {", ".join(map(str, paper.CLUSTER_SIZES.values()))} | {our_sizes} |

Our Table 2 (mean and sample SD [mm] of the {cfg.cluster.n_report} largest clusters):

{markdown_table(_ours_table2(stats))}

Each of the paper's cluster means against ours:

{markdown_table(_paper_vs_ours(stats, solutions, r.spec.robot.paper_means()))}

**Cut of the tree.** The paper does not say where it cut Ward's tree. Its four largest clusters hold
273 + 165 + 126 + 93 = 657 of its 658 solutions, so it cut into at least five clusters with one nearly
empty; we cut into `cluster.n_clusters` = {cfg.cluster.n_clusters} by default for the same reason
(`cluster.distance_threshold` cuts by distance instead).

## Outcomes over the grid

{markdown_table(cats)}

{images(OUTCOMES)}

## Section 4: the static model at the crouch

For {len(ok)} successes and {len(bad)} sampled failures: the toe force (Fx, Fy) that best explains the
wire torques through Eq. (2), K = -Fy/T, and how far that explanation is off.

| | successes | failures |
|---|---|---|
| K | {q(ok["K"])} | {q(bad["K"])} |
| abs(Fx)/abs(Fy) | {q(ok["fx_over_fy"])} | {q(bad["fx_over_fy"])} |
| residual of tau = J^T R F [Nm] | {q(ok["force_residual"])} | {q(bad["force_residual"])} |
| Eq. (4) relative residual | {q(ok["eq4_rel_residual"])} | {q(bad["eq4_rel_residual"])} |

The crouch posture is the same for every design; its centre of mass lies
{com_ahead:.1f} mm ahead of the paper's toe (negative: behind it), so the condition
of Section 4 that the CoM projects onto the toe is {"met" if abs(com_ahead) < 5 else "NOT met"}
by the crouch angles and masses of robot {cfg.robot.name}{" (Table 1's)" if not r.spec.robot.differs else ""}.

**Does Section 4 predict where the successes are?** {_locus_text(r.locus)}

{images(SECTION4)}

{_loci_text(r.loci, cfg)}

## Numerical honesty

Energy audit (gain + PD springs - T x shortening, at lift-off; > 0 means energy from nowhere):
median {excess.median():.1f} mJ, max {excess.max():.1f} mJ, {(excess > 10).sum():,} of {len(excess):,} designs
above +10 mJ. A negative excess is dissipation (inelastic stops, impacts, friction).

{images(HONESTY)}

Stability of the outcome under a smaller timestep (re-simulated at dt / factor):

{_stability_text(r.stability, len(solutions))}

## Across engines

{_engines_text(r.engines, str(cfg.sim.engine))} Table: {cited(ENGINES)}.

## Replays

{_replay_text(r.replays)}

Files: {cited(REPLAYS)}.

## Parameters the paper does not give

{markdown_table(_our_choices(cfg))}

Files: {cited(FILES)} (every table also as .parquet beside its .csv; `outcomes.parquet`: every design;
`successes`: with cluster labels), `summary.json`.
"""
    if r.robust is not None:
        text = text.rstrip() + "\n\n" + robust_section(r.robust, r.outcomes, cfg, r.timings,
                                                         in_section(written, ROBUST))
    atomic_write(out / "report.md", lambda tmp: tmp.write_text(text))
