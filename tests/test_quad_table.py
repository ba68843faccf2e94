"""benchmarks/quad_table.py: milestone evaluations -> leaderboard files, the Table-2-shaped table, a plot."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from .zoo_helpers import load_benchmark


def load_script():
    return load_benchmark("quad_table")


def fake_run(root: Path, name: str, seed: int, rates: list[float], milestones: int = 3) -> Path:
    run = root / name / str(seed)
    run.mkdir(parents=True)
    (run / "config.yaml").write_text(f"name: {name}\nseed: {seed}\nenv:\n  id: QuadDepthAvoid-v0\n"
                                     "agent:\n  evaluation:\n    level: 4\n    milestones: "
                                     f"{[1000 * (i + 1) for i in range(milestones)]}\n")
    evals = [{"milestone": 1000 * (i + 1), "at_episode": 1000 * (i + 1), "at_step": 10 * i, "success_rate": r,
              "return": 0.0, "length": 10.0, "successes": [True] * int(r * 10) + [False] * (10 - int(r * 10))}
             for i, r in enumerate(rates)]
    (run / "evaluations.json").write_text(json.dumps(evals))
    return run


def test_table_files_and_leaderboard(tmp_path):
    bench = load_script()
    root = tmp_path / "runs"
    runs = [fake_run(root, "quad_a3c", 0, [0.1, 0.2]), fake_run(root, "quad_a3c", 1, [0.3, 0.4]),
            fake_run(root, "quad_gru_a3c_cl", 0, [0.5, 0.9, 0.7])]
    md = bench.main(["--runs", *map(str, runs), "--results", str(tmp_path / "results")])
    lines = md.splitlines()
    assert lines[0].startswith("| training episodes | quad_a3c (2 seeds) | quad_gru_a3c_cl (1 seed)")
    assert lines[4].startswith("| 3000 | - | 0.70 [")
    assert lines[2].startswith("| 1000 | 0.20 [") and lines[3].startswith("| 2000 | 0.30 [")
    assert "| 0.90 [" in lines[3]
    data = json.loads((tmp_path / "results" / "quad_top_level" / "quad_a3c__seed1.json").read_text())
    assert data["suite"] == "quad_top_level" and data["cells"]["after_2000"]["success_rate"] == 0.4
    assert (tmp_path / "results" / "quad_top_level_curve.png").stat().st_size > 0

    from navzoo.zoo.leaderboard import write_leaderboard

    out = write_leaderboard(tmp_path / "results", tmp_path / "LEADERBOARD.md", reps=200)
    text = out.read_text()
    assert "## quad_top_level" in text and "Failure rates" not in text
    assert "| agent | seeds | after_1000 | after_2000 | after_3000 | overall |" in text
    a3c_row = next(line for line in text.splitlines() if line.startswith("| quad_a3c |"))
    assert a3c_row.count("|") == 7 and "| - |" in a3c_row  # a run stopped before the last milestone


def test_default_tables_only_finished_runs(tmp_path, monkeypatch, capsys):
    bench = load_script()
    root = tmp_path / "runs"
    fake_run(root, "quad_gru_a3c_cl", 0, [0.5, 0.9, 0.7])
    fake_run(root, "quad_gru_a3c_cl", 1, [0.0, 0.1])  # stopped before its last milestone (3000)
    (root / "quad_a2c" / "0").mkdir(parents=True)
    (root / "quad_a2c" / "0" / "config.yaml").write_text("name: quad_a2c\n")  # started, no evaluation yet
    monkeypatch.chdir(tmp_path)
    md = bench.main(["--results", str(tmp_path / "results")])
    assert md.splitlines()[0].startswith("| training episodes | quad_gru_a3c_cl (1 seed) |")
    assert md.splitlines()[2].startswith("| 1000 | 0.50 [")
    out = capsys.readouterr().out
    assert "skipped (not finished): runs/quad_gru_a3c_cl/1" in out and "runs/quad_a2c/0" in out
    assert not (tmp_path / "results" / "quad_top_level" / "quad_gru_a3c_cl__seed1.json").exists()


def test_wilson_interval():
    bench = load_script()
    lo, hi = bench.wilson(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-3) and hi == pytest.approx(0.7634, abs=1e-3)
    assert bench.wilson(0, 10)[0] == 0.0


def test_default_table_keeps_committed_results_and_a_run_replaces_its_own(tmp_path, monkeypatch):
    bench = load_script()
    results = tmp_path / "results"
    first = fake_run(tmp_path / "old", "quad_a3c", 0, [0.1, 0.2, 0.3])
    fake_run(tmp_path / "old", "quad_a3c", 1, [0.3, 0.4, 0.5])
    bench.main(["--runs", str(first), str(first.parent / "1"), "--results", str(results)])
    committed = json.loads((results / "quad_top_level" / "quad_a3c__seed1.json").read_text())
    assert bench.load_result(results / "quad_top_level" / "quad_a3c__seed1.json")["evaluations"][1]["successes"] \
        == [True] * 4 + [False] * 6
    # a later checkout: runs/ holds only a rerun of seed 0 and a new experiment, not seed 1
    fake_run(tmp_path / "runs", "quad_a3c", 0, [0.9, 0.9, 0.9])
    fake_run(tmp_path / "runs", "quad_gru_a3c", 0, [0.0, 0.0, 1.0])
    monkeypatch.chdir(tmp_path)
    lines = bench.main(["--results", str(results)]).splitlines()
    assert lines[0].startswith("| training episodes | quad_a3c (2 seeds) | quad_gru_a3c (1 seed) |")
    assert lines[2].startswith("| 1000 | 0.60 [")  # (0.9 + 0.3) / 2: the rerun replaced seed 0's 0.1
    assert lines[4].startswith("| 3000 | 0.70 [") and lines[4].endswith("| 1.00 [0.72, 1.00] |")
    assert json.loads((results / "quad_top_level" / "quad_a3c__seed1.json").read_text()) == committed
    (results / "quad_top_level" / "other.json").write_text(json.dumps({"suite": "nav_paper"}))
    with pytest.raises(ValueError, match="nav_paper"):
        bench.main(["--results", str(results)])


def test_headline_table_and_one_row_per_experiment(tmp_path):
    bench = load_script()
    root = tmp_path / "runs"
    runs = [fake_run(root, "quad_gru_a3c_cl", 0, [0.5, 0.9, 0.7]),
            fake_run(root, "quad_gru_a3c_cl_n20_f4_mreg_lr3", 0, [0.1, 0.2, 0.3]),  # a variant: not headline
            fake_run(root, "quad_gru_a3c_cl_n20_f4_mreg_lr3", 1, [0.3, 0.4, 0.5])]
    md = bench.main(["--runs", *map(str, runs), "--results", str(tmp_path / "results")])
    assert md.splitlines()[0] == "| training episodes | quad_gru_a3c_cl (1 seed) |"
    text = (tmp_path / "results" / "quad_top_level.md").read_text()
    rows = [line for line in text.splitlines() if line.startswith("| quad_")]
    assert rows[0].startswith("| quad_gru_a3c_cl | 1 | 0.50 [")
    assert rows[1].startswith("| quad_gru_a3c_cl_n20_f4_mreg_lr3 | 2 | 0.20 [")
    assert rows[1].endswith("| 0.40 [0.22, 0.61] |")
    assert "| experiment | seeds | after 1000 | after 2000 | after 3000 |" in text
    # only variants: the Table-2-shaped table falls back to all of them
    md = bench.main(["--runs", *map(str, runs[1:]), "--results", str(tmp_path / "other")])
    assert md.splitlines()[0] == "| training episodes | quad_gru_a3c_cl_n20_f4_mreg_lr3 (2 seeds) |"
    assert set(bench.HEADLINE) <= set(bench.ORDER)


def test_a_weight_averaged_run_is_also_tabled_as_its_averaged_view(tmp_path):
    bench = load_script()
    run = fake_run(tmp_path / "runs", "quad_gru_a3c_cl", 0, [0.5, 0.6])
    evals = json.loads((run / "evaluations.json").read_text())
    for e, rate in zip(evals, [0.2, 0.8]):
        e["averaged"] = {"success_rate": rate, "return": 1.0, "length": 9.0,
                         "successes": [True] * int(rate * 10) + [False] * (10 - int(rate * 10))}
    (run / "evaluations.json").write_text(json.dumps(evals))
    views = bench.load_views(run)
    assert [v["experiment"] for v in views] == ["quad_gru_a3c_cl", "quad_gru_a3c_cl_averaged"]
    assert [e["success_rate"] for e in views[1]["evaluations"]] == [0.2, 0.8]
    assert views[1]["evaluations"][1]["at_episode"] == 2000
    md = bench.main(["--runs", str(run), "--results", str(tmp_path / "results")])
    assert md.splitlines()[3].startswith("| 2000 | 0.60 [")  # the headline keeps the raw view
    rows = (tmp_path / "results" / "quad_top_level.md").read_text().splitlines()
    row = next(line for line in rows if line.startswith("| quad_gru_a3c_cl_averaged |"))
    assert row.startswith("| quad_gru_a3c_cl_averaged | 1 | 0.20 [") and "| 0.80 [" in row
    saved = json.loads((tmp_path / "results" / "quad_top_level" / "quad_gru_a3c_cl_averaged__seed0.json").read_text())
    assert saved["cells"]["after_1000"]["success_rate"] == 0.2
    plain = fake_run(tmp_path / "runs", "quad_a3c", 0, [0.1])
    assert [v["experiment"] for v in bench.load_views(plain)] == ["quad_a3c"]


def test_a_weight_average_is_ordered_right_after_its_experiment():
    bench = load_script()
    names = ["quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_averaged", "quad_a2c", "unlisted_averaged",
             "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_f8", "unlisted", "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred"]
    order = list(bench.by_experiment([{"experiment": n} for n in names]))
    assert order == ["quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred", "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_averaged",
                     "quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred_f8", "quad_a2c", "unlisted", "unlisted_averaged"]


def test_a_run_without_movers_is_recorded_as_such(tmp_path):
    bench = load_script()
    root = tmp_path / "runs"
    static = fake_run(root, "quad_gru_a3c_cl_static", 0, [0.5, 0.9])
    config = static / "config.yaml"
    config.write_text(config.read_text().replace("  id: QuadDepthAvoid-v0\n",
                                                 "  id: QuadDepthAvoid-v0\n  kwargs:\n    movers: false\n"))
    default = fake_run(root, "quad_gru_a3c_cl", 0, [0.5, 0.9])
    bench.main(["--runs", str(static), str(default), "--results", str(tmp_path / "results")])
    folder = tmp_path / "results" / "quad_top_level"
    data = json.loads((folder / "quad_gru_a3c_cl_static__seed0.json").read_text())
    assert data["movers"] is False and "without the movers" in data["note"]
    assert bench.load_result(folder / "quad_gru_a3c_cl_static__seed0.json")["movers"] is False
    data = json.loads((folder / "quad_gru_a3c_cl__seed0.json").read_text())
    assert data["movers"] is True and "without" not in data["note"]
    rows = bench.variants_table([bench.load_result(p) for p in sorted(folder.glob("*.json"))]).splitlines()
    assert any(r.startswith("| quad_gru_a3c_cl_static (no movers) | 1 |") for r in rows)
    assert any(r.startswith("| quad_gru_a3c_cl | 1 |") for r in rows)
