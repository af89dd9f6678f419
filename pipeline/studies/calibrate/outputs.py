"""The calibration's files, each declared once (`pipeline.outputs.declared`): the trials, the best setting
for both entry points, Optuna's plots and the summary (an evaluation: its terms and Table 2). The writer draws
them, calibration.md cites them in the section named here."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import optuna
import pandas as pd
from omegaconf import OmegaConf

from pipeline.atomic import atomic_write
from pipeline.config import StudyConfig
from pipeline.outputs.declared import NotDrawn, Output
from pipeline.outputs.figures.canvas import pyplot
from pipeline.studies.calibrate.search import CalibrationResults
from pipeline.unknowns import Terms, apply, grid_equivalent, setting_yaml

SETTING, TRIALS, PLOTS = "The best setting", "Best trials", "Plots"  # calibration.md's sections that cite files


def header(r: CalibrationResults) -> str:
    best, c = r.best[0], r.cfg.calibrate
    return (f"Calibrated setting: trial {best.number} of study '{c.study_name}', objective {best.value:.6f}\non "
            f"grid step {r.cfg.grid.step} mm, engine {r.cfg.sim.engine}. Written by python -m pipeline.calibrate.")


def pipeline_yaml(cfg: StudyConfig, setting: dict[str, Any], header: str) -> str:
    """`best.yaml` for `python -m pipeline` (whose schema has no frame): the frame folded into the grid box.
    The sweep then simulates the same designs; its tables are in our frame (the paper's plus the offset)."""
    frame_keys = {n for n in setting if cfg.unknowns[n].key.startswith("frame.")}
    rest = {n: v for n, v in setting.items() if n not in frame_keys}
    text = setting_yaml(cfg, rest, header + "\nFor python -m pipeline: the frame is folded into the grid box.")
    frame = apply(cfg, setting).frame
    box = grid_equivalent(frame, cfg.grid)
    if frame.flip_x:
        text += "# flip_x: x is mirrored, so the tables' x_h, x_k are the negated paper coordinates\n"
    text += OmegaConf.to_yaml({"grid": box})
    return text


def trial_table(trials: list[optuna.trial.FrozenTrial]) -> pd.DataFrame:
    rows = []
    for t in trials:
        row = {"trial": t.number, "objective": t.value, "default": bool(t.user_attrs.get("default", False))}
        row.update({k: v for k, v in t.user_attrs.items() if k not in ("table2", "default")})
        row.update({f"set_{k}": v for k, v in t.params.items()})
        rows.append(row)
    return pd.DataFrame(rows).sort_values("objective").reset_index(drop=True)


def _text(path: Path, text: str) -> None:
    atomic_write(path, lambda tmp: tmp.write_text(text))


def _csv(path: Path, table: pd.DataFrame) -> None:
    atomic_write(path, lambda tmp: table.to_csv(tmp, index=False))


def optuna_plot(draw: Any) -> Any:
    """One of Optuna's matplotlib plots of the study, as a declared figure's draw."""
    def figure(path: Path, r: CalibrationResults) -> None:
        plt = pyplot()
        try:
            ax = draw(r.study)
        except Exception as err:  # too few trials for importances, ...
            raise NotDrawn(f"{type(err).__name__}: {err}") from err
        fig = (ax if not isinstance(ax, np.ndarray) else ax.ravel()[0]).figure
        fig.set_size_inches(9, 6)
        fig.tight_layout()
        atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=100, format="png"))
        plt.close(fig)

    return figure


def summary(r: CalibrationResults) -> dict:
    """calibration.json: the search's headline numbers."""
    best, default = r.best[0], r.default
    return {"trials": len(r.trials), "best_trial": best.number, "best_value": best.value,
            "best_params": best.params, "best_terms": {k: v for k, v in best.user_attrs.items() if k != "table2"},
            "default_value": default.value if default else None, "wall_time_s": r.wall_time_s,
            "reruns": [rr.row() for rr in r.reruns]}


def _plots() -> tuple[Output, ...]:
    from optuna.visualization import matplotlib as ovm

    return (Output("optuna_history.png", ("study",), optuna_plot(ovm.plot_optimization_history), PLOTS),
            Output("optuna_importances.png", ("study",), optuna_plot(ovm.plot_param_importances), PLOTS))


OUTPUTS: tuple[Output, ...] = (
    Output("best.yaml", ("best",), lambda path, r: _text(path, setting_yaml(r.cfg, r.best[0].params, header(r))),
           SETTING),
    Output("best_pipeline.yaml", ("best",),
           lambda path, r: _text(path, pipeline_yaml(r.cfg, r.best[0].params, header(r))), SETTING),
    Output("calibration_trials.csv", ("trials",), lambda path, r: _csv(path, trial_table(r.trials)), TRIALS),
    Output("calibration.json", ("trials", "reruns"),
           lambda path, r: _text(path, json.dumps(summary(r), indent=2, default=str)), TRIALS),
    *_plots(),
)

EVALUATION: tuple[Output, ...] = (  # `calibrate.evaluate`: a stored setting's objective, for checking it
    Output("evaluate.json", ("terms",), lambda path, r: _text(path, json.dumps(r.terms.attrs(), indent=2)), TRIALS),
    Output("evaluate_table2.csv", ("table2",), lambda path, r: _csv(path, r.table2), TRIALS),
)


def terms_of(trial: optuna.trial.FrozenTrial) -> Terms:
    return Terms.from_attrs(trial.user_attrs)
