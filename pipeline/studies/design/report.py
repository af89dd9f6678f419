"""procedure.md: Section 4 run forwards, its candidates beside the grid's best, at each crouch tried."""

from __future__ import annotations

from pathlib import Path

from pipeline.atomic import atomic_write
from pipeline.model.design import PARAMETERS
from pipeline.outputs.declared import in_section, write_outputs
from pipeline.outputs.markdown import markdown_table
from pipeline.sim.jumper import settings_line
from pipeline.sim.spec import run_spec
from pipeline.studies.design.outputs import FILES, OUTPUTS
from pipeline.studies.design.procedure import K_RANGE, Crouch
from pipeline.studies.design.study import ProcedureResults, grid_best, shown_best

FITS = {"both": "whole designs fit the region", "shank": "only P2a fits: P1a never lands in the region",
        "none": "no design fits the region for any K", "given": "K as given"}


def _verdict(entry: Crouch) -> str:
    v, table, grid = entry.variant, entry.candidates, entry.grid
    if not len(table):
        found = (f"no design with a vertical toe force fits where pulleys may go ({FITS[entry.fits]}; K "
                 f"scanned {K_RANGE[0]:g} to {K_RANGE[1]:g})")
    elif "p_success" in table:
        top = table.sort_values(["p_low", "p_success"], ascending=False).iloc[0]
        found = (f"{len(table)} candidates for K {', '.join(f'{k:g}' for k in entry.ks)}; the best lands in "
                 f"{top['p_success']:.0%} of its runs ({top['p_low']:.2f}-{top['p_high']:.2f}), nominally "
                 f"{top['category']} at {top['height']:.0f} mm")
    else:
        found = f"{len(table)} candidates, nominally {', '.join(table['category'].value_counts().index)}"
    if grid is not None and grid.robust is not None and len(grid.robust):
        best = grid_best(grid.robust, 1).iloc[0]
        found += (f"; the grid's best ({grid.designs:,} designs) lands in {best['p_success']:.0%} "
                  f"({best['p_low']:.2f}-{best['p_high']:.2f})")
    elif grid is not None:
        found += (f"; the grid ({grid.designs:,} designs) has {len(grid.solutions)} nominal successes and no "
                  "design in its robust ensemble")
    return f"- **{v.label}** (centre of mass {v.com_ahead_mm:+.1f} mm ahead of the toe): {found}."


def write_procedure(out: Path, r: ProcedureResults, log=print) -> Path:
    """procedure.md and its declared files (`outputs`) in `out`."""
    out.mkdir(parents=True, exist_ok=True)
    written = write_outputs(out, OUTPUTS, r)
    cfg = r.cfg
    lines = ["# Section 4 as a design procedure", "", "**Verdict:**", "", *(_verdict(e) for e in r.crouches), "",
             f"Settings: {settings_line(run_spec(cfg))}. The designs whose wire pushes the toe straight down "
             "with K = -Fy/T at the crouch (Eq. 4 for the configured torque model, `tendon`), inside "
             f"{'the links reach' if cfg.procedure.region == 'reach' else 'the pulley regions'} "
             f"(`procedure.region`), {cfg.procedure.candidates} per K evenly along them; each simulated once "
             "and as a robust ensemble (`robust`), beside the best designs of the grid's own study.", ""]
    for e in r.crouches:
        v, table, grid = e.variant, e.candidates, e.grid
        lines += [f"## {v.label}", "", f"theta = {', '.join(f'{a:g}' for a in v.cfg.robot.crouch_deg)} deg, centre of "
                  f"mass {v.com_ahead_mm:+.1f} mm ahead of the paper's toe. K: "
                  f"{', '.join(f'{k:g}' for k in e.ks) or 'none'} ({FITS[e.fits]}).", "",
                  markdown_table(table.round(3)) if len(table) else "_(no candidates)_", ""]
        if grid is not None:
            best = shown_best(grid)
            lines += [f"The grid's best ({grid.designs:,} designs, {len(grid.solutions)} nominal successes):", "",
                      markdown_table(best[["design_id", *PARAMETERS, *(c for c in ("runs", "p_success", "p_low",
                                                                                  "p_high") if c in best)]]), ""]
    files = in_section(written, FILES)
    lines += [*(o.image() for o in files if o.name.endswith(".png")), "",
              f"Files: {', '.join(o.cited() for o in files)}.", ""]
    path = atomic_write(out / "procedure.md", lambda tmp: tmp.write_text("\n".join(lines)))
    log(f"[design] {path}")
    return path
