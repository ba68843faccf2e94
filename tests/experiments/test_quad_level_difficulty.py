"""experiments/quad/quad_level_difficulty.py: per-level measures from quad_levels episode records."""

from __future__ import annotations

import json

import pytest

from ..zoo_helpers import load_script


def record(outcome, min_depth, path_length=0.0, time=1.0):
    return {"outcome": outcome, "min_depth": min_depth, "path_length": path_length, "time": time}


def write_result(root, experiment, seed, cells):
    folder = root / "quad_levels"
    folder.mkdir(parents=True, exist_ok=True)
    body = {"suite": "quad_levels", "experiment": experiment, "seed": seed,
            "cells": {c: {"success_rate": sum(r["outcome"] == "success" for r in raw) / len(raw), "raw": raw}
                      for c, raw in cells.items()}}
    (folder / f"{experiment}__seed{seed}.json").write_text(json.dumps(body))


def test_measures_by_hand():
    qd = load_script("experiments/quad/quad_level_difficulty.py")
    m = qd.level_measures([record("success", 1.5, 12.0, 10.0), record("success", 0.8, 6.0, 4.0),
                           record("collision", 0.2, 1.0, 1.0), record("timeout", None)])
    assert m["episodes"] == 4 and m["success"] == pytest.approx(0.5)
    assert m["min_depth"][0] == pytest.approx((1.5 + 0.8 + 0.2) / 3)  # episodes without a depth are skipped
    assert 0.2 <= m["min_depth"][1] <= m["min_depth"][0] <= m["min_depth"][2] <= 1.5
    assert m["near"][0] == pytest.approx(2 / 3)  # 0.8 and 0.2 m are closer than 1 m
    assert m["speed"] == pytest.approx((1.2 + 1.5) / 2)  # successful flights only
    none = qd.level_measures([record("collision", None)])
    assert none["success"] == 0.0 and none["min_depth"] is None and none["speed"] is None
    with pytest.raises(ValueError, match="without episodes"):
        qd.level_measures([])
    mean, low, high = qd.bootstrap_mean([1.0, 1.0, 1.0])
    assert mean == low == high == 1.0


def test_table_pools_seeds_and_ranks_levels(tmp_path):
    qd = load_script("experiments/quad/quad_level_difficulty.py")
    write_result(tmp_path, "ctrl", 0, {"level_1": [record("success", 2.0, 8.0, 4.0)],
                                       "level_2": [record("success", 0.9, 8.0, 8.0)]})
    write_result(tmp_path, "ctrl", 1, {"level_1": [record("success", 1.0, 8.0, 8.0)],
                                       "level_2": [record("collision", 0.3)]})
    out = tmp_path / "d.md"
    assert qd.main(["--results", str(tmp_path), "--out", str(out)]) == 0
    text = out.read_text()
    assert text.startswith("## quad_levels: difficulty measures")
    rows = {cols[1]: cols[2:] for cols in ([c.strip() for c in line.strip("|").split("|")]
                                           for line in text.splitlines() if line.startswith("| ctrl |"))}
    assert rows["success rate"] == ["1.00", "0.50"]  # both seeds pooled
    assert rows["smallest central-window depth (m)"] == ["1.50 [1.00, 2.00]", "0.60 [0.30, 0.90]"]
    assert rows["episodes with that depth below 1 m"] == ["0.00 [0.00, 0.00]", "1.00 [1.00, 1.00]"]
    assert rows["ground speed of the successes (m/s)"] == ["1.50", "1.00"]
    with pytest.raises(ValueError, match="no result files"):
        qd.main(["--results", str(tmp_path / "empty")])
