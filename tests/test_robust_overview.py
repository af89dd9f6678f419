"""The robust stage's overview recording names the paper's means P1..P4, as the other views do."""

from __future__ import annotations

import pandas as pd
from rerun.chunk import RrdReader

from pipeline.studies.sweep.robust.p_success import write_robust_overview
from tests.test_replay import statics


def test_paper_means_have_short_labels_and_their_y_k_in_the_text(tmp_path):
    table = pd.DataFrame({"design_id": [1, 2], "x_h": [24.0, 27.0], "y_h": [-95.0, -95.0], "x_k": [1.5, 0.0],
                          "y_k": [-213.25, -211.75], "p_success": [0.4, 0.0], "p_low": [0.2, 0.0]})
    means = {1: (25.7, -102.5, -5.6, -217.85), 2: (13.4, -97.2, -5.5, -220.85)}
    path = write_robust_overview(tmp_path / "robust_overview.rrd", table, means)
    data = statics(path)
    assert [data[f"/paper/cluster_{k}"]["Points3D:labels"] for k in means] == [["P1"], ["P2"]]
    texts = [text for c in RrdReader(path).stream().to_chunks() if c.entity_path == "/info/y_k"
             for text in c.to_record_batch().column("TextDocument:text").to_pylist()]
    assert len(texts) == 2 and all("their y_k [mm]: P1 -217.85; P2 -220.85" in t[0] for t in texts)
