"""navzoo leaderboard: rliable aggregation, canonical row names, every generated file, and the committed copies."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from navzoo.zoo.leaderboard import EXIT_SKIPPED, is_research_variant, main, update_readme, write_leaderboard
from navzoo.zoo.tables.stats import iqm
from navzoo.zoo.tables.suites import aggregate, load_results

from ..zoo_helpers import ROOT, navzoo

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
    assert not update_readme(readme, {"quad": "| new |"}, leave=("slam",))  # a skipped headline: kept as it is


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


def test_iqm_is_rliables_bit_for_bit():
    from rliable import metrics

    rng = np.random.default_rng(0)
    for shape in [(1, 1), (2, 1), (3, 1), (3, 8), (10, 5), (7, 5), (1, 9), (13, 7)]:
        for _ in range(50):
            x = rng.integers(0, 11, size=shape) / 10 if rng.random() < 0.5 else rng.random(shape)
            assert iqm(x) == metrics.aggregate_iqm(x)
    assert np.isnan(iqm(np.array([[0.5, np.nan]])))


def _good(tmp_path):
    return write(tmp_path, [fake_result("a", s, {c: 0.5 + 0.1 * s for c in CELLS}) for s in range(2)])


def _truncated(text):
    return text[: len(text) // 2].encode()


def _zeroed(text):
    return b"\0" * len(text)


def _bit_flipped(text):
    data = bytearray(text.encode())
    data[0] ^= 0x01  # '{' -> 'z'
    return bytes(data)


def _not_utf8(text):
    data = bytearray(text.encode())
    data[len(data) // 2] ^= 0x80
    return bytes(data)


def _no_cells(text):
    data = json.loads(text)
    del data["cells"]
    return json.dumps(data).encode()


def _bad_rate(text):
    data = json.loads(text)
    data["cells"]["low_n4"]["success_rate"] = "high"
    return json.dumps(data).encode()


def _no_episodes(text):
    data = json.loads(text)
    del data["cells"]["high_n14"]["raw"]
    return json.dumps(data).encode()


@pytest.mark.parametrize("corrupt", [_truncated, _zeroed, _bit_flipped, _not_utf8, _no_cells, _bad_rate, _no_episodes])
def test_an_unusable_result_file_is_skipped_with_a_warning_and_exit_3(tmp_path, capsys, corrupt):
    results = _good(tmp_path)
    bad = results / "toy" / "b__seed0.json"
    bad.write_bytes(corrupt(json.dumps(fake_result("b", 0, {c: 0.9 for c in CELLS}))))
    assert main(["--results", str(results), "--reps", "100", "--workers", "1", "--no-progress"]) == EXIT_SKIPPED == 3
    err = capsys.readouterr().err
    warnings = [line for line in err.splitlines() if "skipped:" in line]
    assert len(warnings) == 1 and str(bad) in warnings[0], err
    assert "skipped 1 result file" in err
    text = (results / "LEADERBOARD.md").read_text()
    assert "| a | 2 |" in text and "| b |" not in text  # the rebuild went on without it
    with pytest.raises(ValueError, match="b__seed0.json"):  # the library, without on_error, names it and stops
        write_leaderboard(results, reps=100, progress=False, workers=1)


def test_a_clean_rebuild_exits_0_and_the_command_gives_3_when_it_skips(tmp_path):
    results = _good(tmp_path)
    assert main(["--results", str(results), "--reps", "100", "--workers", "1", "--no-progress"]) == 0
    (results / "toy" / "c__seed0.json").write_bytes(b"")  # a write killed before any byte
    out = navzoo("leaderboard", "--results", str(results), "--reps", "100", "--workers", "1", check=False)
    assert out.returncode == EXIT_SKIPPED == 3 and "c__seed0.json" in out.stderr
    assert "leaderboard: bootstrap intervals" in out.stderr and "leaderboard: reading result files" in out.stderr


def test_progress_bar_follows_every_phase(tmp_path, capsys):
    results = _good(tmp_path)
    shutil.copy(ROOT / "results" / "attitude_flight.json", results)
    assert main(["--results", str(results), "--reps", "100", "--workers", "1"]) == 0
    err = capsys.readouterr().err
    for phase in ("reading result files", "bootstrap intervals", "plots and suite tables", "attitude table",
                  "LEADERBOARD.md"):
        assert f"leaderboard: {phase}" in err, phase


def test_a_skipped_attitude_file_leaves_its_readme_block_as_it_was(tmp_path, capsys):
    results = _good(tmp_path)
    (results / "attitude_static.json").write_text('{"rows": {"MLE": {"roll": [1.0], "pitch"')  # truncated
    readme = tmp_path / "README.md"
    readme.write_text("<!-- navzoo:table attitude -->\nold\n<!-- /navzoo:table -->\n")
    rc = main(["--results", str(results), "--readme", str(readme), "--reps", "100", "--workers", "1", "--no-progress"])
    assert rc == EXIT_SKIPPED == 3 and "attitude_static.json" in capsys.readouterr().err
    assert "\nold\n" in readme.read_text() and not (results / "tables" / "attitude.md").exists()
    (results / "attitude_static.json").write_text(json.dumps({"rows": {"MLE": {"roll": [1.0]}}}))  # no pitch
    rc = main(["--results", str(results), "--readme", str(readme), "--reps", "100", "--workers", "1", "--no-progress"])
    assert rc == EXIT_SKIPPED == 3 and "attitude_static.json lacks" in capsys.readouterr().err
    with pytest.raises(ValueError, match="attitude"):  # leave= only covers what was skipped
        update_readme(readme, {})


def with_provenance(result, env_id=None, dirty=False, commit="c0ffee1234abcd"):
    return {**result, "provenance": {"navzoo_version": "0", "git_commit": commit, "git_dirty": dirty,
                                     "env_id": env_id, "env_version": None, "python": "3", "packages": {}}}


def test_seeds_of_different_env_versions_are_not_pooled(tmp_path, capsys):
    rates = dict(zip(CELLS, [0.9, 0.7, 0.8, 0.6]))
    results = [with_provenance(fake_result("nav_risk/td3", s, rates), "DynamicObstacleNav-v0") for s in range(2)]
    results += [with_provenance(fake_result("nav_risk/td3", 2, rates), "DynamicObstacleNav-v1")]
    legacy = fake_result("dwa", 0, rates)  # a landed file without provenance: its own env_id counts
    results += [{**legacy, "env_id": "DynamicObstacleNav-v0"}, with_provenance(fake_result("dwa", 1, rates),
                                                                               "navzoo:DynamicObstacleNav-v0")]
    root = write(tmp_path, results)
    rows = load_results(root)["toy"]
    assert sorted(rows) == ["dwa", "nav_risk/td3 [DynamicObstacleNav-v0]", "nav_risk/td3 [DynamicObstacleNav-v1]"]
    assert [r["seed"] for r in rows["nav_risk/td3 [DynamicObstacleNav-v1]"]] == [2] and len(rows["dwa"]) == 2
    err = capsys.readouterr().err
    assert "row nav_risk/td3 not pooled" in err
    assert "DynamicObstacleNav-v0: seeds 0, 1; DynamicObstacleNav-v1: seed 2" in err
    write_leaderboard(root, reps=100, progress=False, workers=1)
    text = (root / "LEADERBOARD.md").read_text()
    assert "| nav_risk/td3 [DynamicObstacleNav-v0] | 2 |" in text
    assert "| nav_risk/td3 [DynamicObstacleNav-v1] | 1 |" in text
    assert "| dwa | 2 |" in text and "Not pooled: `nav_risk/td3 [DynamicObstacleNav-v0]`" in text
    # a file naming no env at all is not pooled with one that names one either
    (root / "toy" / "dwa__seed1.json").write_text(json.dumps(fake_result("dwa", 1, rates)))
    assert sorted(load_results(root)["toy"])[:2] == ["dwa [DynamicObstacleNav-v0]", "dwa [env unknown]"]


def test_rows_from_a_dirty_tree_are_marked(tmp_path):
    rates = dict(zip(CELLS, [0.9, 0.7, 0.8, 0.6]))
    results = [with_provenance(fake_result("nav_risk/td3", s, rates), dirty=(s == 1)) for s in range(3)]
    results += [with_provenance(fake_result("dwa", 0, rates))]  # clean
    results += [fake_result("nav_risk/td3_cp", 0, rates)]  # legacy: unknown, not marked
    for r in results:
        r["suite"] = "nav_paper"
    root = write(tmp_path, results)
    _, headlines = write_leaderboard(root, reps=100, progress=False, workers=1)
    text = (root / "LEADERBOARD.md").read_text()
    assert "| nav_risk/td3 \u2020 | 3 |" in text and "| dwa | 1 |" in text and "| nav_risk/td3_cp | 1 |" in text
    assert "\u2020 built from a git tree with uncommitted changes" in text
    assert "`nav_risk/td3` seed 1 (commit c0ffee1234)" in text
    assert text.count("| nav_risk/td3 \u2020 |") == 2  # the success and the failure-rate tables
    assert "| nav_risk/td3 \u2020 |" in headlines["nav_risk"] and "\u2020 built from" in headlines["nav_risk"]
    assert "\u2020" in (root / "tables" / "nav_risk.md").read_text()
    (root / "nav_paper" / "nav_risk.td3__seed1.json").write_text(json.dumps(with_provenance(results[1])))
    _, headlines = write_leaderboard(root, reps=100, progress=False, workers=1)
    assert "\u2020" not in (root / "LEADERBOARD.md").read_text() and "\u2020" not in headlines["nav_risk"]


def test_result_files_and_tables_are_written_atomically(tmp_path, monkeypatch):
    """A failure while writing a table leaves the previous one whole (and no temporary file)."""
    import navzoo.core.atomic as atomic

    results = _good(tmp_path)
    write_leaderboard(results, reps=100, progress=False, workers=1)
    before = (results / "LEADERBOARD.md").read_text()
    real = atomic.os.replace

    def failing(src, dst):
        if str(dst).endswith("LEADERBOARD.md"):
            raise OSError(28, "No space left on device")
        return real(src, dst)

    monkeypatch.setattr(atomic.os, "replace", failing)
    (results / "toy" / "a__seed0.json").unlink()
    with pytest.raises(OSError, match="LEADERBOARD.md"):
        write_leaderboard(results, reps=100, progress=False, workers=1)
    assert (results / "LEADERBOARD.md").read_text() == before
    assert not list(results.rglob("*.tmp"))
