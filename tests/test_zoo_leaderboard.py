"""navzoo leaderboard: rliable aggregation, Markdown table and plots from result files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from navzoo.zoo.leaderboard import aggregate, load_results, write_leaderboard

CELLS = ["low_n4", "low_n14", "high_n4", "high_n14"]


def fake_result(experiment, seed, success_by_cell, episodes=10):
    cells = {}
    for c, rate in success_by_cell.items():
        k = int(round(rate * episodes))
        raw = [{"outcome": "success" if i < k else "collision", "seed": i} for i in range(episodes)]
        cells[c] = {"success_rate": k / episodes, "collision_rate": 1 - k / episodes, "timeout_rate": 0.0, "raw": raw}
    return {"suite": "toy", "experiment": experiment, "seed": seed, "cells": cells, "episodes_per_cell": episodes}


def write(tmp_path, results):
    d = tmp_path / "results" / "toy"
    d.mkdir(parents=True, exist_ok=True)
    for r in results:
        (d / f"{r['experiment']}__seed{r['seed']}.json").write_text(json.dumps(r))
    return tmp_path / "results"


def test_iqm_over_seeds_and_single_seed_fallback(tmp_path):
    runs = [fake_result("a", s, {c: v for c in CELLS}) for s, v in enumerate([0.2, 0.5, 0.5, 0.8])]
    agg = aggregate(runs, reps=500)
    point, low, high = agg["success"]["low_n4"]
    assert point == pytest.approx(0.5) and low <= 0.5 <= high and agg["seeds"] == 4  # IQM drops 0.2 and 0.8
    one = aggregate([fake_result("b", 0, {c: 0.3 for c in CELLS})], reps=500)
    point, low, high = one["success"]["high_n14"]
    assert point == pytest.approx(0.3) and low < 0.3 < high and "1 seed" in one["label"]


def test_leaderboard_markdown_and_plot(tmp_path):
    results = [fake_result("td3_risk", s, dict(zip(CELLS, [0.9, 0.7, 0.8, 0.6]))) for s in range(3)]
    results += [fake_result("dwa", 0, dict(zip(CELLS, [0.5, 0.1, 0.2, 0.0])))]
    results[-1]["note"] = "the classical baseline"
    out = write_leaderboard(write(tmp_path, results), tmp_path / "LEADERBOARD.md", reps=300)
    text = out.read_text()
    assert "## toy" in text and "| td3_risk | 3 |" in text and "| dwa | 1 |" in text
    assert "0.90 [" in text and "overall" in text
    png = tmp_path / "results" / "toy_success.png"
    assert png.is_file() and png.stat().st_size > 1000
    assert "toy_success.png" in text and "- `dwa`: the classical baseline" in text


def test_bad_result_files_are_named(tmp_path):
    d = tmp_path / "r" / "toy"
    d.mkdir(parents=True)
    (d / "x.json").write_text("{not json")
    with pytest.raises(ValueError, match="x.json"):
        load_results(tmp_path / "r")
    (d / "x.json").write_text(json.dumps({"suite": "toy"}))
    with pytest.raises(ValueError, match="lacks"):
        load_results(tmp_path / "r")
    (d / "x.json").write_text(json.dumps({"experiment": "e", "seed": 0, "candidates": []}))  # not a suite result
    (d / "y.json").write_text(json.dumps(fake_result("a", 0, {c: 0.5 for c in CELLS})))
    assert list(load_results(tmp_path / "r")) == ["toy"] and len(load_results(tmp_path / "r")["toy"]["a"]) == 1
    with pytest.raises(ValueError, match="no result files"):
        write_leaderboard(tmp_path / "empty", tmp_path / "L.md")


def test_bootstrap_is_reproducible(tmp_path):
    runs = [fake_result("a", s, {c: v for c in CELLS}) for s, v in enumerate([0.1, 0.4, 0.6])]
    a, b = aggregate(runs, reps=300), aggregate(runs, reps=300)
    assert np.allclose(a["success"]["overall"], b["success"]["overall"])
