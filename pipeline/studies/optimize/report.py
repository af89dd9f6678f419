"""optimize.md and its files: the search's answer (the winner's p in every engine, or the best found),
the winner as a config file, its parameters beside the start's, failure modes, tolerance, importances."""

from __future__ import annotations

from dataclasses import fields, is_dataclass
from pathlib import Path

import pandas as pd
from omegaconf import OmegaConf

from pipeline.atomic import atomic_write
from pipeline.config import CONF_DIR, ActuatorConfig, OptimizeStudyConfig, RobotConfig, search_values
from pipeline.config.search import OptimizeConfig, get_key
from pipeline.ensembles.ensemble import COUNTED
from pipeline.ensembles.factors import describe
from pipeline.outputs.declared import in_section, write_outputs
from pipeline.outputs.markdown import markdown_table
from pipeline.sim.jumper import settings_line
from pipeline.sim.spec import run_spec
from pipeline.studies.optimize import outputs
from pipeline.studies.optimize.search import INVALID
from pipeline.studies.optimize.search import finished as opt_finished
from pipeline.studies.optimize.study import OptimizeResults

GOAL, FLOOR = 0.9, 0.8  # the answer: p >= 0.9 with its interval above 0.8, in every engine


def _table1(group: str, name: str, schema: type) -> object:
    """A group's shipped default (Table 1's robot, the paper's actuator) as its typed config."""
    return OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(schema),
                                               OmegaConf.load(Path(CONF_DIR) / group / f"{name}.yaml")))


def _differing(ours: object, theirs: object) -> dict:
    """The fields of a config dataclass that differ from another's, nested blocks as their differing fields."""
    out: dict = {}
    for f in fields(ours):  # type: ignore[arg-type]
        a, b = getattr(ours, f.name), getattr(theirs, f.name)
        if is_dataclass(a):
            if inner := _differing(a, b):
                out[f.name] = inner
        elif a != b:
            out[f.name] = [float(v) for v in a] if isinstance(a, list) else a
    return out


def _on_joint(y: float, joint: float, resolver: str) -> float | str:
    """A pulley's height as `${jw.hip:offset}` (the same place on any robot's links), if that gives the same
    float back; else the Sigma0 value itself."""
    offset = y - joint
    return f"${{{resolver}:{offset!r}}}" if joint + offset == y else y


def setting_yaml(cfg: OptimizeStudyConfig, header: str, name: str) -> str:
    """The winner as a Hydra config file for `+optimized=<name>`: every robot and actuator key that differs
    from Table 1's (the links included) with the robot's `name`, the design on its links, and every other
    searched key (a list element writes its whole list): complete on top of the default config alone."""
    robot = _differing(cfg.robot, _table1("robot", "paper", RobotConfig))
    tree: dict = {"robot": {**robot, "name": name},
                  "actuator": _differing(cfg.actuator, _table1("actuator", "cdu_j6", ActuatorConfig))}
    for p in cfg.search.values():
        for key in (p.key, *p.moves, *p.scales):
            parts = key.split(".")
            if parts[-1].isdigit():
                parts = parts[:-1]
            if parts[0] in ("robot", "actuator", "design"):
                continue  # written whole above and below
            node = tree
            for part in parts[:-1]:
                node = node.setdefault(part, {})
            value = get_key(cfg, ".".join(parts))
            node[parts[-1]] = [float(v) for v in value] if isinstance(value, list) else float(value)
    (_, hip), (_, knee), _ = cfg.robot.joints_mm()
    d = cfg.design
    tree["design"] = {"x_h": float(d.x_h), "y_h": _on_joint(float(d.y_h), hip, "jw.hip"),
                      "x_k": float(d.x_k), "y_k": _on_joint(float(d.y_k), knee, "jw.knee")}
    tree = {k: v for k, v in tree.items() if v}
    lines = "".join(f"# {line}\n" for line in header.splitlines())
    return "# @package _global_\n" + lines + OmegaConf.to_yaml(OmegaConf.create(tree))


def _interval(row: pd.Series) -> str:
    return (f"{int(row['successes'])}/{int(row['runs'])} = {row['p_success']:.2f} "
            f"[{row['p_low']:.2f}, {row['p_high']:.2f}]")


def _mm(radius: float) -> str:
    return "none (below p_min even with exact pulleys)" if radius != radius else f"{radius:g} mm"


def answer(engines: pd.DataFrame, searched: list[str]) -> str:
    """The search's verdict: the goal in every engine, or in the engines the search ran in (`searched`) with the
    held-out engines' numbers beside it, or neither."""
    reached = (engines["p_success"] >= GOAL) & (engines["p_low"] > FLOOR)
    inside = engines["engine"].astype(str).isin(searched)

    def each(rows: pd.DataFrame) -> str:
        return "; ".join(f"{r.engine} {_interval(r)}" for _, r in rows.iterrows())

    if reached.all():
        return (f"**A robot that lands**: p_success >= {GOAL} with its interval above {FLOOR} in every engine "
                f"({each(engines)}).")
    if reached[inside].all() and inside.any():
        return (f"**A robot that lands in the engines it was searched in**: p_success >= {GOAL} with its interval "
                f"above {FLOOR} in {each(engines[inside])}. Not in the engines no trial saw: "
                f"{each(engines[~inside])}.")
    return (f"**No robot found that lands reliably** (the goal: p_success >= {GOAL}, interval above {FLOOR}, "
            f"in every engine). The best found: {each(engines)}.")


def _parameters(cfg: OptimizeStudyConfig, winner: OptimizeStudyConfig) -> pd.DataFrame:
    start, found = search_values(cfg, cfg.search), search_values(winner, cfg.search)
    rows = []
    for name, p in cfg.search.items():
        span = p.high - p.low
        edge = "low" if found[name] - p.low < 0.02 * span else "high" if p.high - found[name] < 0.02 * span else ""
        rows.append({"parameter": name, "key": p.key, "from": p.origin or "", "start": round(start[name], 4),
                     "winner": round(found[name], 4), "range": f"[{p.low:g}, {p.high:g}]", "at edge": edge,
                     "reason": p.reason})
    return pd.DataFrame(rows)


def _limits(r: OptimizeResults) -> str:
    """What limited the search: its budget against the default study's, whether its best was still
    improving at the end, whether the rungs separated the trials, and how much signal its importances had."""
    o, trials = r.cfg.optimize, r.trials
    default = OptimizeConfig().trials
    complete = trials[(trials["state"] == "complete") & trials["value"].notna()].sort_values("trial")
    if INVALID in complete:
        complete = complete[complete[INVALID].isna()]
    parts = [f"budget {len(trials):,} trials, {len(trials) / default:.0%} of the default study's {default:,}"]
    if len(complete):
        running = complete["value"].cummax()
        found = int(complete.loc[running.idxmax(), "trial"]) if running.max() > 0 else None
        last_quarter = complete["trial"] >= 0.75 * len(trials)
        before = running[~last_quarter].max() if (~last_quarter).any() else 0.0
        rose = bool(last_quarter.any() and running[last_quarter].max() > before)
        parts.append("no trial has a success" if found is None else
                     f"the best search p_low {running.max():.2f} first reached at trial {found}: " +
                     ("still improving in the last quarter of the trials, so the budget limited it (a larger "
                      "optimize.trials resumes this study)" if rose else
                      "no better trial in the last quarter of the trials"))
    if not (trials["state"] == "pruned").any():
        parts.append("no trial was pruned: every trial ran every rung, too few to rank by successive halving")
    first = int(o.rungs[0])
    values = [t.intermediate_values[first] for t in opt_finished(r.study) if first in t.intermediate_values]
    nonzero = sum(v > 1e-9 for v in values)  # a Wilson bound of 0 successes is 0 up to round-off
    if values and nonzero < max(10, 0.1 * len(values)):
        parts.append(f"only {nonzero} of {len(values)} trials have p_low > 0 at {first} runs: the importances "
                     "below rest on little signal, read them as a guess")
    return "- What limited it: " + "; ".join(parts) + "."


def _failures(engines: pd.DataFrame) -> pd.DataFrame:
    cols = ["engine", "runs", "successes", *(f"n_{c}" for c in COUNTED), "n_other", "height_median", "margin_p05"]
    return engines[[c for c in cols if c in engines]]


def write_optimization(out: Path, r: OptimizeResults) -> None:
    cfg, o = r.cfg, r.cfg.optimize
    trials = r.trials
    out.mkdir(parents=True, exist_ok=True)
    written = write_outputs(out, outputs.OUTPUTS, r)
    for name, data in r.recordings.items():
        atomic_write(out / name, lambda tmp, data=data: tmp.write_bytes(data))
    winner_trial = int(r.finalists.iloc[0]["trial"])
    header = (f"The winner of study '{o.study_name}' (seed {o.seed}): trial {winner_trial}, "
              f"{_interval(r.engines.iloc[0])} in {r.engines.iloc[0]['engine']} on {o.final_runs} fresh members.\n"
              "Written by python -m pipeline.optimize; use: copy to conf/optimized/<name>.yaml, then "
              "python -m pipeline.jump +optimized=<name>")
    named = f"{o.study_name}-seed{o.seed}"
    best = setting_yaml(r.winner, header, named if cfg.robot.name == "paper" else f"{cfg.robot.name}-{named}")
    atomic_write(out / "best.yaml", lambda tmp: tmp.write_text(best))

    invalid = int(trials[INVALID].notna().sum()) if INVALID in trials else 0
    states = trials["state"].value_counts()
    runs = int(trials["runs"].fillna(0).sum()) if "runs" in trials else 0
    this_run = (f"this run finished {r.trials_run} in {r.search_seconds:.0f} s, "
                f"{r.search_seconds / r.trials_run:.2f} s per trial" if r.trials_run
                else "this run resumed it with no trial left to run")
    certified, estimated = r.radius
    lines = [
        "# A robot that lands: the search",
        "",
        answer(r.engines, [str(r.cfg.sim.engine), *map(str, r.cfg.optimize.engines)]),
        "",
        f"- Search: {len(trials)} trials of study '{o.study_name}' (seed {o.seed}; {this_run}), "
        f"{int(states.get('complete', 0))} "
        f"ran every rung ({', '.join(map(str, o.rungs))} runs), {int(states.get('pruned', 0))} pruned, {invalid} "
        f"invalid (no robot); {runs:,} runs in all.",
        f"- Each trial: {describe(cfg.robust)}; its value the {cfg.robust.confidence:.0%} Wilson lower bound.",
        _limits(r),
        f"- The best {len(r.finalists)} trials again on {o.final_runs} members of seed {o.final_seed} (no trial saw "
        "them): the search's p_low is biased upwards (it picked the lucky draws), the re-run is not.",
        f"- Tolerance radius of the winner ({cfg.sim.engine}): certified {_mm(certified)}, estimated "
        f"{_mm(estimated)} (the largest pulley tolerance keeping p_low, or p, above {cfg.robust.p_min:g}).",
        f"- Winner's run: {settings_line(run_spec(r.winner))}",
        "",
        "## The winner in each engine",
        "",
        markdown_table(r.engines[["engine", "runs", "successes", "p_success", "p_low", "p_high", "height_median"]]),
        "",
        "## Its parameters beside the start's",
        "",
        "The start is the configured robot and design (by default Table 1's robot with the paper grid's most "
        "reliable design). `at edge`: within 2 % of a range's end, where a wider range might do better.",
        "",
        markdown_table(_parameters(cfg, r.winner), ".4g"),
        "",
        "## How it fails",
        "",
        markdown_table(_failures(r.engines)),
        "",
        "## The finalists",
        "",
        markdown_table(r.finalists[["trial", "search_p_low", "search_runs", "runs", "successes", "p_success",
                                    "p_low", "p_high"]]),
        "",
        f"## {outputs.WHAT_MATTERS}",
        "",
        f"fANOVA importance of each parameter for p_low at {o.rungs[0]} runs, over every valid trial "
        f"({', '.join(f.cited() for f in in_section(written, outputs.WHAT_MATTERS))}):",
        "",
        markdown_table(outputs.importances_table(r), ".3f")
        if len(r.importances) else "_None: fewer than two valid trials, or every trial has the same p_low._",
        "",
        "## Tolerance",
        "",
        markdown_table(r.tolerance),
        "",
        f"## {outputs.FILES}",
        "",
        "`best.yaml` (the winner: copy it to `conf/optimized/<name>.yaml`, then `python -m pipeline.jump "
        "+optimized=<name>` or `python -m pipeline +optimized=<name>`), "
        + ", ".join(f.cited() for f in written)
        + "".join(f", `{name}`" for name in r.recordings) + f", the study `{o.storage}`.",
    ]
    atomic_write(out / "optimize.md", lambda tmp: tmp.write_text("\n".join(lines) + "\n"))
