"""The engines compared, written out: engines.md, engines.csv, engines_paper_means.csv and the disagreement
figures."""

from __future__ import annotations

from pathlib import Path

from pipeline.atomic import atomic_write
from pipeline.execution.versions import versions_line
from pipeline.outputs.markdown import markdown_table
from pipeline.studies.compare.figures import disagreement_plot
from pipeline.studies.compare.study import CompareResults


def write_compare(out: Path, r: CompareResults, log=print) -> Path:
    """Every file of the comparison in `out`; returns engines.md's path."""
    cfg = r.cfg
    out.mkdir(parents=True, exist_ok=True)
    atomic_write(out / "engines.csv", lambda tmp: r.pairs_all.to_csv(tmp, index=False))
    atomic_write(out / "engines_paper_means.csv", lambda tmp: r.paper_means.to_csv(tmp, index=False))
    reference = str(cfg.compare.engines[0])
    for dt in cfg.compare.dts:
        disagreement_plot(out / f"disagreement_dt{dt * 1e3:g}ms.png", r.tables, reference, dt)
    verdicts = "\n".join(f"| {c} | {'yes' if every else 'no'} | {'yes' if some else 'no'} |"
                         for c, every, some in r.conclusions)
    text = f"""# Engines compared

Grid: {r.designs:,} designs (step {cfg.grid.step:g} mm); engines {", ".join(map(str, cfg.compare.engines))};
timesteps {", ".join(f"{d * 1e3:g} ms" for d in cfg.compare.dts)}. Wall time {r.elapsed_s:.0f} s.
Software: {versions_line(r.versions)}.

## Outcome counts

{markdown_table(r.counts, ".0f")}

## Pairs of engines (same dt) and of timesteps (same engine)

{markdown_table(r.pairs_all, ".3f")}

## The paper's Table 2 cluster means in every engine

{markdown_table(r.paper_means, ".1f")}

## Which conclusions hold in every engine

| conclusion | in every engine (pair) and dt | in at least one |
|---|---|---|
{verdicts}

Where the outcomes disagree (reference engine {reference}):
""" + "\n".join(f"\n![dt {d * 1e3:g} ms](disagreement_dt{d * 1e3:g}ms.png)" for d in cfg.compare.dts) + "\n"
    path = atomic_write(out / "engines.md", lambda tmp: tmp.write_text(text))
    log(f"[compare] {out / 'engines.md'}")
    return path
