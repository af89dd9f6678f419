"""The engines compared, written out: engines.md and its declared tables and figures (`outputs`)."""

from __future__ import annotations

from pathlib import Path

from pipeline.atomic import atomic_write
from pipeline.execution.versions import versions_line
from pipeline.outputs.declared import in_section, write_outputs
from pipeline.outputs.markdown import markdown_table
from pipeline.studies.compare.outputs import DISAGREE, MEANS, PAIRS, outputs
from pipeline.studies.compare.study import CompareResults


def write_compare(out: Path, r: CompareResults, log=print) -> Path:
    """Every file of the comparison in `out`; returns engines.md's path."""
    cfg = r.cfg
    out.mkdir(parents=True, exist_ok=True)
    written = write_outputs(out, outputs(r), r)

    def cited(section: str) -> str:
        return ", ".join(o.cited() for o in in_section(written, section))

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

Table: {cited(PAIRS)}.

## The paper's Table 2 cluster means in every engine

{markdown_table(r.paper_means, ".1f")}

Table: {cited(MEANS)}.

## Which conclusions hold in every engine

| conclusion | in every engine (pair) and dt | in at least one |
|---|---|---|
{verdicts}

Where the outcomes disagree (reference engine {cfg.compare.engines[0]}):
""" + "\n".join(f"\n{o.image()}" for o in in_section(written, DISAGREE)) + "\n"
    path = atomic_write(out / "engines.md", lambda tmp: tmp.write_text(text))
    log(f"[compare] {out / 'engines.md'}")
    return path
