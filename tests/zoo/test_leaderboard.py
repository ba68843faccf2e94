"""navzoo leaderboard: rliable aggregation, canonical row names, every generated file, and the committed copies."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from navzoo.zoo.leaderboard import is_research_variant, update_readme, write_leaderboard
from navzoo.zoo.tables.suites import aggregate, load_results

from ..zoo_helpers import ROOT

CELLS = ["low_n4", "low_n14", "high_n4", "high_n14"]


def fake_result(experiment, seed, success_by_cell, episodes=10, suite="toy"):
    cells = {}
    for c, rate in success_by_cell.items():
        k = int(round(rate * episodes))
        raw = [{"outcome": "success" if i < k else "collision", "seed": i} for i in range(episodes)]
        cells[c] = {"success_rate": k / episodes, "collision_rate": 1 - k / episodes, "timeout_rate": 0.0, "raw": raw}
    return {"suite": suite, "experiment": experiment, "seed": seed, "cells": cells, "episodes_per_cell": episodes}


def write(tmp_path, results):
    for r in results:
        d = tmp_path / "results" / r["suite"]
        d.mkdir(parents=True, exist_ok=True)
        (d / f"{r['experiment'].replace('/', '.')}__seed{r['seed']}.json").write_text(json.dumps(r))
    return tmp_path / "results"


def test_iqm_over_seeds_and_single_seed_fallback():
    runs = [fake_result("a", s, {c: v for c in CELLS}) for s, v in enumerate([0.2, 0.5, 0.5, 0.8])]
    agg = aggregate(runs, reps=500)
    point, low, high = agg["success"]["low_n4"]
    assert point == pytest.approx(0.5) and low <= 0.5 <= high and agg["seeds"] == 4  # IQM drops 0.2 and 0.8
    one = aggregate([fake_result("b", 0, {c: 0.3 for c in CELLS})], reps=500)
    point, low, high = one["success"]["high_n14"]
    assert point == pytest.approx(0.3) and low < 0.3 < high and "1 seed" in one["label"]


def test_leaderboard_markdown_plot_and_legacy_names(tmp_path):
    # nav_td3_risk is the legacy name of nav_risk/td3_risk: both pool under the canonical row
    results = [fake_result("nav_td3_risk", s, dict(zip(CELLS, [0.9, 0.7, 0.8, 0.6]))) for s in range(2)]
    results += [fake_result("nav_risk/td3_risk", 2, dict(zip(CELLS, [0.9, 0.7, 0.8, 0.6])))]
    results += [fake_result("dwa", 0, dict(zip(CELLS, [0.5, 0.1, 0.2, 0.0])))]
    results += [fake_result("quad_gru_a3c_cl_n20_beta", 0, dict(zip(CELLS, [0.5, 0.1, 0.2, 0.0])))]  # a variant
    results[3]["note"] = "the classical baseline"
    paths, _ = write_leaderboard(write(tmp_path, results), reps=300, progress=False)
    text = (tmp_path / "results" / "LEADERBOARD.md").read_text()
    assert "## toy" in text and "| nav_risk/td3_risk | 3 |" in text and "| dwa | 1 |" in text
    assert "0.90 [" in text and "overall" in text and "n20_beta" not in text
    png = tmp_path / "results" / "plots" / "toy_success.png"
    assert png in paths and png.stat().st_size > 1000
    assert "](plots/toy_success.png)" in text and "- `dwa`: the classical baseline" in text


def test_research_variants_are_told_from_rows_and_baselines():
    assert is_research_variant("quad_gru_a3c_cl_n20_beta") and is_research_variant("nav_ppo_averaged")
    assert not is_research_variant("quad/gru_a3c_cl") and not is_research_variant("dwa")
    assert not is_research_variant("course_planner")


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
    (d / "z.json").write_text(json.dumps(fake_result("a", 0, {c: 0.5 for c in CELLS})))  # the same row and seed
    with pytest.raises(ValueError, match="both a seed 0"):
        load_results(tmp_path / "r")
    with pytest.raises(ValueError, match="no result files"):
        write_leaderboard(tmp_path / "empty")


def test_bootstrap_is_reproducible():
    runs = [fake_result("a", s, {c: v for c in CELLS}) for s, v in enumerate([0.1, 0.4, 0.6])]
    a, b = aggregate(runs, reps=300), aggregate(runs, reps=300)
    assert np.allclose(a["success"]["overall"], b["success"]["overall"])


def test_readme_blocks_are_refilled_and_unknown_names_refused(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("a\n<!-- navzoo:table quad -->\nold\n<!-- /navzoo:table -->\nb\n")
    assert update_readme(readme, {"quad": "| new |"})
    assert readme.read_text() == "a\n<!-- navzoo:table quad -->\n| new |\n<!-- /navzoo:table -->\nb\n"
    assert not update_readme(readme, {"quad": "| new |"})
    two = "<!-- navzoo:table a -->\n<!-- /navzoo:table -->\ntext\n<!-- navzoo:table b -->\n<!-- /navzoo:table -->\n"
    readme.write_text(two)  # empty blocks side by side: each is filled, the text between them kept
    assert update_readme(readme, {"a": "| A |", "b": "| B |"})
    assert readme.read_text() == two.replace("a -->\n", "a -->\n| A |\n").replace("b -->\n", "b -->\n| B |\n")
    readme.write_text("<!-- navzoo:table slam -->\nx\n<!-- /navzoo:table -->\n")
    with pytest.raises(ValueError, match="slam"):
        update_readme(readme, {"quad": "| new |"})


def test_committed_tables_match_a_rebuild(tmp_path):
    """Every generated Markdown file under results/ and the README's table blocks are what navzoo leaderboard makes."""
    src = ROOT / "results"
    dst = tmp_path / "results"
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("LEADERBOARD.md", "tables", "plots", "performance.md"))
    paths, headlines = write_leaderboard(dst, progress=False)
    generated = sorted(p.relative_to(dst).as_posix() for p in paths if p.suffix == ".md")
    committed = sorted(p.relative_to(src).as_posix() for p in [src / "LEADERBOARD.md", src / "performance.md",
                                                               *(src / "tables").glob("*.md")])
    assert generated == committed
    for rel in generated:
        assert (dst / rel).read_text() == (src / rel).read_text(), f"results/{rel} differs from a rebuild"
    for rel in (p.relative_to(dst) for p in paths if p.suffix == ".png"):
        assert (src / rel).is_file(), f"results/{rel.as_posix()} is not committed"
    readme = tmp_path / "README.md"
    shutil.copy(ROOT / "README.md", readme)
    assert "<!-- navzoo:table quad -->" in readme.read_text()
    assert not update_readme(readme, headlines), "README.md's table blocks differ from navzoo leaderboard's"
