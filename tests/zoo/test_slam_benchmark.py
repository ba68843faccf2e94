"""``navzoo slam-benchmark`` (``navzoo.zoo.slam_benchmark``) and its table builder (``navzoo.zoo.tables.slam``).

The job list against the design of issue 56 item 10, resumability, a tiny end-to-end run (2 seeds,
20 steps, 5 particles) through the worker pool, and the tables on synthetic job files whose
paired differences are known. The benchmark's seeds (1000-1019) never appear in the filter tests
(9001-9003), and these tests run no full lap.
"""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest
from scipy import stats

from navzoo.zoo import cli
from navzoo.zoo import slam_benchmark as sb
from navzoo.zoo.tables import slam as table


# -- the job list --------------------------------------------------------------------------------
def test_full_plan_counts_per_block():
    jobs = sb.plan_jobs()
    assert len(jobs) == len(set(jobs)) == 480
    assert len(sb.plan_jobs("grid")) == 8 * 2 * 20
    assert len(sb.plan_jobs("particles")) == 2 * 2 * 20
    ablation = sb.plan_jobs("ablation")
    assert len(ablation) == 4 * 20
    # two of the four ablation variants are the grid's jobs of that cell: run once
    assert len(set(ablation) & set(sb.plan_jobs("grid"))) == 2 * 20
    assert len(sb.plan_jobs(["grid", "ablation"])) == 320 + 40
    assert {(j.clutter_rate, j.p_d, j.num_particles) for j in ablation} == {sb.DEFAULT_CELL}
    assert Counter(j.variant for j in ablation) == {v: 20 for v in sb.ABLATION_VARIANTS}
    weighting = sb.plan_jobs("weighting")
    assert len(weighting) == 2 * 20 and not set(weighting) & set(sb.plan_jobs(["grid", "particles", "ablation"]))
    assert {(j.clutter_rate, j.p_d, j.num_particles) for j in weighting} == {sb.DEFAULT_CELL}
    assert Counter(j.variant for j in weighting) == {"rb_scan": 20, "srckf_scan": 20}
    assert Counter(j.weighting for j in jobs) == {"single_feature": 440, "scan": 40}
    assert {j.steps for j in jobs} == {None}  # one full lap
    # the default cell's four headline variants come first, seed by seed
    head = jobs[:80]
    assert {(j.clutter_rate, j.p_d, j.num_particles) for j in head} == {sb.DEFAULT_CELL}
    assert [j.variant for j in head[:4]] == list(sb.HEAD_VARIANTS) and {j.seed for j in head[:4]} == {1000}
    assert Counter(j.variant for j in head) == {v: 20 for v in sb.HEAD_VARIANTS}


def test_plan_is_paired_and_seeds_disjoint_from_the_tests():
    jobs = sb.plan_jobs()
    seeds = {j.seed for j in jobs}
    assert seeds == set(range(1000, 1020)) == set(sb.BENCHMARK_SEEDS)
    assert not seeds & {9001, 9002, 9003} and not seeds & set(sb.TEST_SEEDS)
    by_cell: dict = {}
    for j in jobs:
        by_cell.setdefault((j.clutter_rate, j.p_d, j.num_particles, j.variant), set()).add(j.seed)
    assert all(s == seeds for s in by_cell.values())  # every variant of every cell has all 20 seeds
    cells = {k[:3] for k in by_cell}
    assert all((c, pd, n, "rb") in by_cell and (c, pd, n, "srckf") in by_cell for c, pd, n in cells)
    assert len(cells) == 8 + 2  # the grid and the two particle counts (the ablation's cell is a grid cell)


def test_quick_plan():
    jobs = sb.plan_jobs(quick=True)
    assert len(jobs) == 20 and {j.steps for j in jobs} == {sb.QUICK_STEPS}
    assert {j.seed for j in jobs} == {1000, 1001}


@pytest.mark.parametrize("kwargs, name", [
    ({"only": "grid,bogus"}, "only"), ({"only": []}, "only"), ({"seeds": 0}, "seeds"), ({"seeds": [3, 3]}, "seeds"),
    ({"seeds": [-1]}, "seeds"), ({"seeds": []}, "seeds"), ({"steps": 0}, "steps"),
    ({"num_particles": 0}, "num_particles"), ({"seeds": True}, "seeds"),
])
def test_bad_plan_arguments_raise_naming_them(kwargs, name):
    with pytest.raises(ValueError, match=name):
        sb.plan_jobs(**kwargs)


def test_bad_workers_and_cli_arguments(tmp_path):
    with pytest.raises(ValueError, match="workers"):
        sb.run_benchmark([], tmp_path, workers=-1, progress=False)
    with pytest.raises(SystemExit, match="only"):
        sb.main(["--only", "nope", "--out-dir", str(tmp_path)])
    with pytest.raises(SystemExit, match="seeds"):
        sb.main(["--seeds", "0", "--out-dir", str(tmp_path)])
    assert "slam-benchmark" in cli.COMMANDS


# -- a tiny run end to end, and resuming ----------------------------------------------------------
def test_tiny_run_end_to_end_and_resume(tmp_path, capsys):
    jobs = sb.plan_jobs("ablation", seeds=2, steps=20, num_particles=5)
    assert len(jobs) == 8
    report = sb.run_benchmark(jobs, tmp_path, workers=2, progress=False)
    assert report["done"] == 8 and report["skipped"] == 0 and not report["failed"]
    files = sorted(tmp_path.glob("*.npz"))
    assert [p.name for p in files] == sorted(f"{j.name}.npz" for j in jobs)
    data = sb.read_job(files[0])
    meta = data["meta"]
    assert meta["summary"]["steps"] == 20 and meta["settings"]["num_particles"] == 5
    assert meta["provenance"]["navzoo_version"] and meta["metrics"]["ospa_c"] == sb.OSPA_C
    assert list(data["step_index"]) == list(range(1, 20, 2))
    assert data["position_error"].shape == data["ospa"].shape == (10,) and data["pose"].shape == (10, 3)
    assert np.isfinite(data["ospa"]).all() and (data["true_count"] >= 0).all()
    assert max(p.stat().st_size for p in files) < 20_000

    # the same folder again: nothing to do, no file touched
    stamps = {p: p.stat().st_mtime_ns for p in files}
    again = sb.run_benchmark(jobs, tmp_path, workers=2, progress=False)
    assert again["done"] == 0 and again["skipped"] == 8
    assert {p: p.stat().st_mtime_ns for p in files} == stamps
    # a damaged file and a file of other settings are run again, the rest is kept
    files[0].write_bytes(b"not a zip")
    other = sb.Job(10.0, 0.95, 5, "rb", 1000, steps=10)  # same name as a planned job of 20 steps
    sb.run_job(other, tmp_path)
    third = sb.run_benchmark(jobs, tmp_path, workers=0, progress=False)
    assert third["done"] == 2 and third["skipped"] == 6

    # the tables of the tiny run (their own plan), figures included
    path = table.write(tmp_path / "results", runs_dir=tmp_path, plan=jobs)
    text = path.read_text()
    assert "All 8 planned jobs present." in text and "cubature alone" in text
    assert {p.name for p in (tmp_path / "results" / "figures").glob("*.png")} == set(table.FIGURES)


def test_scan_variants_pass_their_weighting_to_the_filter(tmp_path, monkeypatch):
    import navzoo.estimators.slam as slam

    calls = []

    class Recording(slam.PHDSLAM):
        def __init__(self, *args, **kwargs):
            calls.append(kwargs)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(slam, "PHDSLAM", Recording)
    expected = {"rb": ("ekf", "none", "single_feature"), "srckf": ("srckf", "predictive", "single_feature"),
                "rb_scan": ("ekf", "none", "scan"), "srckf_scan": ("srckf", "predictive", "scan")}
    for variant, (transform, spread, weighting) in expected.items():
        job = sb.Job(10.0, 0.95, 3, variant, 9001, steps=3)
        assert (job.transform, job.pose_spread, job.weighting) == (transform, spread, weighting)
        sb.run_job(job, tmp_path)
        assert {k: calls[-1][k] for k in ("transform", "pose_spread", "weighting")} == {
            "transform": transform, "pose_spread": spread, "weighting": weighting}
        settings = sb.read_job(sb.job_path(tmp_path, job))["meta"]["settings"]
        assert settings == job.settings()
        # the single-feature variants' settings keep their old keys (older files stay valid)
        assert settings.get("weighting") == (None if weighting == "single_feature" else weighting)
    assert sb.LABELS["rb_scan"] == "RB-PHD-SLAM, scan weight"


def test_weighting_table(tmp_path):
    plan = sb.plan_jobs(["grid", "weighting"], seeds=3, steps=6)
    shift = {"rb": 0.0, "srckf": -0.1, "rb_scan": -1.0, "srckf_scan": -1.3}
    _synthetic(tmp_path, plan, lambda job: {"position_rmse": 3.0 + shift[job.variant] + 0.01 * job.seed % 5})
    data = table.load(tmp_path, plan)
    text = table.weighting_table(data)
    assert "| scan | RB-PHD-SLAM, scan weight | 3 |" in text and "| single-feature | RB-PHD-SLAM | 3 |" in text
    assert "| SRCKF minus RB (scan weight) | 3 pairs | **-0.300 [-0.300, -0.300]** |" in text
    assert "| RB: scan minus single-feature | 3 pairs | **-1.000 [-1.000, -1.000]** |" in text
    assert "| SRCKF: scan minus single-feature | 3 pairs | **-1.200 [-1.200, -1.200]** |" in text
    coverage = table.coverage(table.load(tmp_path, sb.plan_jobs(seeds=3, steps=6)))  # all blocks: partial
    assert "(grid 48/48, particles 0/12, ablation 6/12, weighting 6/6)" in coverage
    page = table.write(tmp_path / "res", runs_dir=tmp_path, plan=plan, plots=False).read_text()
    assert "## Particle weight: single-feature vs scan" in page and "SRCKF minus RB (scan weight)" in page


def test_cli_list(tmp_path, capsys):
    assert sb.main(["--quick", "--list", "--out-dir", str(tmp_path)]) == 0
    out = capsys.readouterr()
    assert len(out.out.split()) == 20 and "20 of 20 jobs to run" in out.err


# -- the tables on synthetic job files --------------------------------------------------------------
def _synthetic(folder, jobs, value):
    """Job files whose summary metrics are ``value(job)`` (a dict) and short flat series."""
    T = 6
    for job in jobs:
        summary = {"steps": T, "position_rmse": 1.0, "heading_rmse_deg": 1.0, "mean_ospa": 1.0, "mean_gospa": 10.0,
                   "final_count_error": 0.0, "median_ms": 5.0, **value(job)}
        series = {k: np.full(T, summary.get("position_rmse")) for k in sb._SERIES}
        counts = {k: np.arange(T) for k in sb._COUNTS}
        sb.write_job_file(folder, job, summary, series, counts, np.zeros((T, 3)), np.zeros((0, 2)),
                          {"dt": 0.5, "clutter_rate": job.clutter_rate, "p_d": job.p_d})
    return jobs


def test_paired_interval_known_values():
    mean, low, high, n = table.paired_interval([3.0, 5.0, 7.0], [2.0, 3.0, 4.0])  # differences 1, 2, 3
    half = stats.t.ppf(0.975, 2) * 1.0 / math.sqrt(3)
    assert (mean, n) == (2.0, 3)
    assert low == pytest.approx(2.0 - half) and high == pytest.approx(2.0 + half)
    assert math.isnan(table.paired_interval([1.0], [0.0])[1])
    assert table.paired_interval([], [])[3] == 0


def test_table_gives_the_known_paired_difference(tmp_path):
    plan = sb.plan_jobs("grid", seeds=5, steps=6)
    offsets = dict(zip(range(1000, 1005), [0.10, 0.30, 0.20, 0.25, 0.15]))

    def value(job):  # SRCKF's position RMSE is RB's minus a known offset per seed
        base = 2.0 + 0.1 * job.seed % 7
        return {"position_rmse": base - (offsets[job.seed] if job.variant == "srckf" else 0.0)}

    _synthetic(tmp_path, plan, value)
    data = table.load(tmp_path, plan)
    assert data.complete and len(data.jobs) == 80
    d = -np.array(list(offsets.values()))
    half = stats.t.ppf(0.975, 4) * d.std(ddof=1) / math.sqrt(5)
    expected = f"**{d.mean():+.3f} [{d.mean() - half:+.3f}, {d.mean() + half:+.3f}]**"
    grid = table.grid_table(data)
    assert grid.count(expected) == 8  # every cell, bold: the interval excludes 0
    assert "| 5 pairs |" in grid and "+0.000 [+0.000, +0.000]" in grid  # OSPA identical in the pair
    assert table.coverage(data).startswith("All 80 planned jobs present.")
    head = table.headline(data=data)
    assert expected in head
    # the generated outcome: SRCKF lower in every cell on position; heading and OSPA identical
    words = table.outcome(data)
    assert "position RMSE: SRCKF-PHD-SLAM lower in 8, higher in 0, not distinguishable in 0" in words
    assert "OSPA: SRCKF-PHD-SLAM lower in 0, higher in 0, not distinguishable in 8" in words


def test_partial_set_says_so(tmp_path):
    plan = sb.plan_jobs(seeds=2, steps=6)  # 48 jobs
    present = [j for j in plan if not (j.variant == "srckf" and j.seed == 1001)]
    _synthetic(tmp_path, present, lambda job: {})
    _synthetic(tmp_path, [sb.Job(0.0, 0.95, 50, "rb", 1005, steps=6)], lambda job: {})  # not in the plan
    (tmp_path / "broken.npz").write_bytes(b"\0" * 10)
    with pytest.raises(ValueError, match="broken.npz"):
        table.load(tmp_path, plan)
    skipped = []
    data = table.load(tmp_path, plan, on_error=lambda path, message: skipped.append(path.name))
    assert skipped == ["broken.npz"] and data.skipped == 1 and data.off_plan == 1
    text = table.coverage(data)
    assert f"**Partial: {len(present)} of {len(plan)} planned jobs present**" in text
    assert "grid 24/32" in text and "1 job file not in the plan left out" in text and "1 unreadable" in text
    assert "| 1 pairs |" in table.grid_table(data)
    assert table.headline(data=data).startswith("**Partial")
    out = table.write(tmp_path / "res", runs_dir=tmp_path, plan=plan, on_error=lambda *a: None, plots=False)
    assert f"**Partial: {len(present)} of 48" in out.read_text()


def test_write_without_files(tmp_path):
    with pytest.raises(ValueError, match="no job file"):
        table.write(tmp_path, runs_dir=tmp_path / "none")
    assert table.write(tmp_path, runs_dir=tmp_path / "none", on_error=lambda *a: None) is None


def test_leaderboard_includes_the_slam_table(tmp_path):
    import shutil
    from pathlib import Path

    from navzoo.zoo.leaderboard import write_leaderboard

    results = tmp_path / "results"
    (results / "nav_paper").mkdir(parents=True)
    shutil.copy(Path(__file__).resolve().parents[2] / "results" / "nav_paper" / "dwa__seed0.json",
                results / "nav_paper")
    plan = sb.plan_jobs(seeds=2, steps=6)
    _synthetic(results / "slam" / "jobs", plan[:10], lambda job: {})  # a partial set of the *full* plan's files
    paths, headlines = write_leaderboard(results, reps=20, progress=False, workers=1)
    assert results / "tables" / "slam.md" in paths
    assert "**Partial: 0 of 480" in (results / "tables" / "slam.md").read_text()  # 6-step files: not the plan
    board = (results / "LEADERBOARD.md").read_text()
    assert "- [slam](tables/slam.md): SRCKF minus RB-PHD-SLAM" in board
    assert headlines["slam"].startswith("**Partial")
