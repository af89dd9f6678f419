"""Stage 4: Ward's method, Euclidean distance, no normalisation (Section 3.2), and Table 2."""

from __future__ import annotations

import numpy as np
import pandas as pd
from sklearn.cluster import AgglomerativeClustering

from pipeline.config import ClusterConfig
from pipeline.model.design import PARAMETERS


def cluster(cfg: ClusterConfig, solutions: pd.DataFrame) -> pd.DataFrame:
    """design_id and cluster label per solution; labels 1, 2, ... by decreasing cluster size."""
    n = len(solutions)
    if n == 0:
        return pd.DataFrame({"design_id": pd.Series(dtype="int64"), "cluster": pd.Series(dtype="int64")})
    if n == 1:
        raw = np.zeros(1, dtype=int)
    else:
        model = AgglomerativeClustering(
            n_clusters=None if cfg.distance_threshold is not None else min(cfg.n_clusters, n),
            distance_threshold=cfg.distance_threshold,
            linkage="ward",
            metric="euclidean",
        )
        raw = model.fit_predict(solutions[list(PARAMETERS)].to_numpy())
    sizes = pd.Series(raw).value_counts()
    # largest first; ties broken by the smallest design_id in the cluster, so labels are reproducible
    first = pd.Series(solutions["design_id"].to_numpy()).groupby(raw).min()
    order = sorted(sizes.index, key=lambda c: (-sizes[c], first[c]))
    relabel = {c: i + 1 for i, c in enumerate(order)}
    return pd.DataFrame({"design_id": solutions["design_id"].to_numpy(), "cluster": [relabel[c] for c in raw]})


def table2(solutions: pd.DataFrame, labels: pd.DataFrame, n_report: int) -> pd.DataFrame:
    """Size, mean and SD (sample SD, ddof = 1) of each parameter for the largest clusters."""
    data = solutions.merge(labels, on="design_id")
    rows = []
    for label, group in data.groupby("cluster"):
        if label > n_report:
            continue
        row = {"cluster": int(label), "size": len(group)}
        for p in PARAMETERS:
            row[f"{p}_mean"] = group[p].mean()
            row[f"{p}_sd"] = group[p].std(ddof=1) if len(group) > 1 else 0.0
        rows.append(row)
    columns = ["cluster", "size", *(f"{p}_{s}" for p in PARAMETERS for s in ("mean", "sd"))]
    return pd.DataFrame(rows, columns=columns)


def report_table2(cfg: ClusterConfig, solutions: pd.DataFrame, labels: pd.DataFrame) -> pd.DataFrame:
    """`table2` of the `cfg.n_report` largest clusters."""
    return table2(solutions, labels, cfg.n_report)
