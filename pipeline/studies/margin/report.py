"""The tolerance margin's report: margin.md with its tables, the tables as CSV, and the figure."""

from __future__ import annotations

from pathlib import Path

from pipeline.atomic import atomic_write
from pipeline.ensembles.factors import describe
from pipeline.outputs.declared import in_section, write_outputs
from pipeline.outputs.markdown import markdown_table
from pipeline.studies.margin import outputs
from pipeline.studies.margin.study import MarginResults


def write_margin(out: Path, r: MarginResults) -> None:
    cfg, table, scales, factors = r.cfg, r.table, r.scales, r.factors
    rc, m = cfg.robust, cfg.margin
    out.mkdir(parents=True, exist_ok=True)
    written = write_outputs(out, outputs.OUTPUTS, r)
    wide = table.assign(p=[f"{p:.3f} [{lo:.3f}, {hi:.3f}] ({k}/{n})" for p, lo, hi, k, n in
                           zip(table["p_success"], table["p_low"], table["p_high"], table["successes"], table["runs"],
                               strict=True)]).pivot(index="scale", columns="engine", values="p").reset_index()
    best = factors.sort_values(["engine", "gain_if_halved"], ascending=[True, False])
    text = "\n".join([
        f"# Tolerance margin of `{cfg.robot.name}`", "",
        f"`{r.command}`", "",
        f"Every range of the robust group ({describe(rc)}) scaled by s (the timestep levels stay), "
        f"{m.runs} members of seed {m.seed} per engine and scale, the same members at every s and in every engine.",
        "", "## p_success [95 % Wilson interval] (successes/runs)", "", markdown_table(wide), "",
        f"## The scale at which p_low falls to p_min = {rc.p_min:g} or below", "",
        "`holds_up_to`: the largest scale tried up to which p_low stays above p_min (NaN: not even the smallest); "
        "`falls_at`: the first scale tried at which it does not (NaN: none).", "",
        markdown_table(scales, ".2f"), "",
        "## Which factor the failures come from (the runs at s = 1)", "",
        "`p_within_half`: p of the members that lie within half the factor's range (as if that range were "
        "halved, the others as drawn); `gain_if_halved` its gain over all members; `eta2`: the share of the "
        "success flag's variance explained by the member's distance from nominal in that factor (quartile bins). "
        "`name[i]`: one column of a factor (pulleys x_h, y_h, x_k, y_k; wire ends P0a x, y, P3a x, y; masses "
        "trunk, thigh, shank, foot; crouch hip, knee, ankle).",
        "", markdown_table(best, ".3f"), "",
        f"{outputs.FILES}: {', '.join(o.cited() for o in in_section(written, outputs.FILES))}.", ""])
    atomic_write(out / "margin.md", lambda tmp: Path(tmp).write_text(text))
