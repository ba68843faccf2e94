"""navzoo.zoo.tables: quad milestone files and tables (Wilson pooling, worlds, weight averages), attitude tables."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from navzoo.zoo.tables import attitude, quad
from navzoo.zoo.tables.stats import wilson

from ..zoo_helpers import ROOT


def fake_run(root: Path, name: str, seed: int, rates: list[float], milestones: int = 3, movers: bool = True) -> Path:
    run = root / name.replace("/", ".") / str(seed)
    run.mkdir(parents=True)
    kwargs = "" if movers else "  kwargs:\n    movers: false\n"
    (run / "config.yaml").write_text(f"name: {name}\nseed: {seed}\nenv:\n  id: QuadDepthAvoid-v1\n{kwargs}"
                                     "agent:\n  evaluation:\n    level: 4\n    milestones: "
                                     f"{[1000 * (i + 1) for i in range(milestones)]}\n")
    evals = [{"milestone": 1000 * (i + 1), "at_episode": 1000 * (i + 1), "at_step": 10 * i, "success_rate": r,
              "return": 0.0, "length": 10.0, "successes": [True] * int(r * 10) + [False] * (10 - int(r * 10))}
             for i, r in enumerate(rates)]
    (run / "evaluations.json").write_text(json.dumps(evals))
    return run


def test_wilson_interval():
    lo, hi = wilson(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-3) and hi == pytest.approx(0.7634, abs=1e-3)
    assert wilson(0, 10)[0] == 0.0


def test_collect_writes_result_files_and_refuses_unfinished_runs(tmp_path):
    results = tmp_path / "results"
    done = fake_run(tmp_path / "runs", "quad/a3c", 1, [0.3, 0.4, 0.5])
    (path,) = quad.collect([done], results)
    assert path == results / "quad_top_level" / "quad.a3c__seed1.json"
    data = json.loads(path.read_text())
    assert data["suite"] == "quad_top_level" and data["cells"]["after_2000"]["success_rate"] == 0.4
    assert quad.load_result(path)["evaluations"][1]["successes"] == [True] * 4 + [False] * 6
    stopped = fake_run(tmp_path / "runs", "quad/a3c", 2, [0.1], milestones=1)
    (stopped / "config.yaml").write_text((stopped / "config.yaml").read_text().replace("[1000]", "[1000, 2000]"))
    with pytest.raises(ValueError, match="not finished"):
        quad.collect([stopped], results)
    (results / "quad_top_level" / "other.json").write_text(json.dumps({"suite": "nav_paper"}))
    with pytest.raises(ValueError, match="nav_paper"):
        quad.load_runs_of(results)


def test_headline_pools_worlds_and_legacy_names(tmp_path):
    results = tmp_path / "results"
    legacy = "quad_gru_a3c_cl_n20_f4_mreg_n10_ln"  # the name quad/gru_a3c_cl's landed files carry
    runs = [fake_run(tmp_path / "runs", legacy, s, [0.2, 0.5, 0.5, 0.5, r], 5) for s, r in enumerate([0.6, 0.8])]
    runs += [fake_run(tmp_path / "runs", "quad/gru_a3c_cl", 2, [0.2, 0.5, 1.0, 1.0, 1.0])]
    runs += [fake_run(tmp_path / "runs", "quad/gru_a3c_cl_no_movers", 0, [0.5] * 5, 5, movers=False)]
    quad.collect(runs, results)
    groups = quad.load_runs_of(results)
    assert len(groups["quad/gru_a3c_cl"]) == 3 and groups["quad/gru_a3c_cl_no_movers"][0]["movers"] is False
    lines = quad.headline_table(groups).splitlines()
    assert lines[0].startswith("| world (success on level 4 after 5,000 episodes) | GRU-A3C + CL | GRU-A3C | A3C |")
    no_movers = next(line for line in lines if line.startswith("| no movers"))
    assert "| 0.50 [0.24, 0.76], 1 seed | - | - |" in no_movers
    default = next(line for line in lines if line.startswith("| default"))
    assert "| 0.80 [0.63, 0.90], 3 seeds (0.60 / 0.80 / 1.00) |" in default  # 24 of 30 pooled; per-seed finals
    assert not any("mover-prediction" in line for line in lines)  # its row only when it has results
    out = quad.write(results)
    text = out.read_text()
    assert "| quad/gru_a3c_cl | 3 |" in text and "| quad/gru_a3c_cl_no_movers (no movers) | 1 |" in text
    assert (results / "plots" / "quad_top_level_curve.png").stat().st_size > 1000


def test_a_weight_averaged_run_is_also_tabled_as_its_averaged_view(tmp_path):
    run = fake_run(tmp_path / "runs", "quad/gru_a3c_cl", 0, [0.5, 0.6], milestones=2)
    evals = json.loads((run / "evaluations.json").read_text())
    for e, rate in zip(evals, [0.2, 0.8]):
        e["averaged"] = {"success_rate": rate, "return": 1.0, "length": 9.0,
                         "successes": [True] * int(rate * 10) + [False] * (10 - int(rate * 10))}
    (run / "evaluations.json").write_text(json.dumps(evals))
    views = quad.load_run_folder(run)
    assert [v["experiment"] for v in views] == ["quad/gru_a3c_cl", "quad/gru_a3c_cl_averaged"]
    assert [e["success_rate"] for e in views[1]["evaluations"]] == [0.2, 0.8]
    quad.collect([run], tmp_path / "results")
    text = quad.write(tmp_path / "results").read_text()
    row = next(line for line in text.splitlines() if line.startswith("| quad/gru_a3c_cl_averaged |"))
    assert row.startswith("| quad/gru_a3c_cl_averaged | 1 | 0.20 [") and "| 0.80 [" in row


def test_attitude_tables_from_the_committed_data(tmp_path):
    head = attitude.headline(ROOT / "results")
    assert "| **Gyro+MLE+DGSphere** | 0.160 | 0.156 | 0.26 | 0.20 | 2.772 / 2.141 |" in head
    assert "| MLE with rejection | 2 | 2.37 (2.34, 2.40) | 1.16 (1.15, 1.16) |" in head and "[90 epochs]" not in head
    with pytest.raises(ValueError, match="attitude_static.json"):
        attitude.write(tmp_path)


def test_collected_result_files_carry_the_run_folders_provenance(tmp_path):
    from navzoo.zoo.provenance import provenance

    run = fake_run(tmp_path / "runs", "quad/a3c", 0, [0.3, 0.4, 0.5])
    (path,) = quad.collect([run], tmp_path / "results")
    fallback = json.loads(path.read_text())["provenance"]  # a folder from before provenance.json
    assert fallback["env_id"] == "QuadDepthAvoid-v1" and fallback["env_version"] == 1
    assert fallback["git_commit"] is None and fallback["git_dirty"] is None and "no provenance.json" in fallback["note"]
    record = {**provenance("QuadDepthAvoid-v1"), "git_commit": "ab" * 20, "git_dirty": False}
    (run / "provenance.json").write_text(json.dumps(record))  # written by save_run_config when it trained
    (path,) = quad.collect([run], tmp_path / "results")
    assert json.loads(path.read_text())["provenance"] == record
    assert quad.load_result(path)["provenance"] == record


def _collect(tmp_path, name, seed, rates, env_id="QuadDepthAvoid-v1", dirty=False, movers=True):
    run = fake_run(tmp_path / "runs", name, seed, rates, 5, movers=movers)
    (run / "provenance.json").write_text(json.dumps({"env_id": env_id, "git_commit": "12345678901234",
                                                     "git_dirty": dirty}))
    return quad.collect([run], tmp_path / "results")


def test_quad_seeds_of_different_env_versions_are_not_pooled(tmp_path, capsys):
    for seed in (0, 1):
        _collect(tmp_path, "quad/gru_a3c_cl", seed, [0.5] * 5, env_id="QuadDepthAvoid-v0")
    _collect(tmp_path, "quad/gru_a3c_cl", 2, [1.0] * 5, env_id="QuadDepthAvoid-v1")
    _collect(tmp_path, "quad/gru_a3c", 0, [0.5] * 5, env_id="QuadDepthAvoid-v1")
    groups = quad.load_runs_of(tmp_path / "results")
    assert "quad/gru_a3c_cl" not in groups and len(groups["quad/gru_a3c_cl [QuadDepthAvoid-v0]"]) == 2
    assert "row quad/gru_a3c_cl not pooled" in capsys.readouterr().err
    default = next(line for line in quad.headline_table(groups).splitlines() if line.startswith("| default"))
    assert "| not pooled: 0.50 [0.30, 0.70], 2 seeds (0.50 / 0.50) on QuadDepthAvoid-v0; 1.00 [0.72, 1.00], 1 seed " \
           "on QuadDepthAvoid-v1 | 0.50 [" in default
    text = quad.write(tmp_path / "results").read_text()
    assert "| quad/gru_a3c_cl [QuadDepthAvoid-v0] | 2 |" in text
    assert "| quad/gru_a3c_cl [QuadDepthAvoid-v1] | 1 |" in text
    assert "Not pooled: `quad/gru_a3c_cl [QuadDepthAvoid-v0]`" in text


def test_quad_rows_from_a_dirty_tree_are_marked(tmp_path):
    _collect(tmp_path, "quad/gru_a3c_cl", 0, [0.5] * 5, dirty=True)
    _collect(tmp_path, "quad/gru_a3c_cl", 1, [0.5] * 5)
    _collect(tmp_path, "quad/gru_a3c", 0, [0.5] * 5)
    head = quad.headline(tmp_path / "results")
    default = next(line for line in head.splitlines() if line.startswith("| default"))
    assert "2 seeds (0.50 / 0.50) \u2020 |" in default and "| 0.50 [0.24, 0.76], 1 seed |" in default
    assert "\u2020 built from a git tree with uncommitted changes" in head and "seed 0 (commit 1234567890)" in head
    text = quad.write(tmp_path / "results").read_text()
    assert "| quad/gru_a3c_cl \u2020 | 2 |" in text and "| quad/gru_a3c | 1 |" in text


def test_attitude_tables_mark_a_file_from_a_dirty_tree(tmp_path):
    for name in ("attitude_static.json", "attitude_flight.json"):
        data = json.loads((ROOT / "results" / name).read_text())
        (tmp_path / name).write_text(json.dumps({**data, "provenance": {"git_dirty": name == "attitude_flight.json",
                                                                         "git_commit": "feedbeef0123"}}))
    text = attitude.write(tmp_path).read_text()
    assert "\u2020 `attitude_flight.json` was made from a git tree with uncommitted changes (commit feedbeef01)" in text
    assert "attitude_static.json` was made" not in text
    head = attitude.headline(tmp_path)
    assert "over every IMU sample \u2020:" in head and "brackets):" in head


def test_unusable_quad_and_attitude_files_are_named_or_skipped(tmp_path):
    from navzoo.zoo.results import SkippedFiles

    _collect(tmp_path, "quad/gru_a3c", 0, [0.5] * 5)
    bad = tmp_path / "results" / quad.SUITE / "quad.a3c__seed0.json"
    data = json.loads((tmp_path / "results" / quad.SUITE / "quad.gru_a3c__seed0.json").read_text())
    del data["cells"]["after_2000"]["at_step"]
    bad.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="quad.a3c__seed0.json"):
        quad.load_runs_of(tmp_path / "results")
    lines = []
    skipped = SkippedFiles(warn=lines.append)
    assert list(quad.load_runs_of(tmp_path / "results", on_error=skipped)) == ["quad/gru_a3c"]
    assert list(skipped.files) == [bad] and len(lines) == 1 and str(bad) in lines[0]
    (tmp_path / "attitude_flight.json").write_bytes(b"\0" * 100)
    with pytest.raises(ValueError, match="attitude_flight.json"):
        attitude.write(tmp_path)
    assert attitude.write(tmp_path, on_error=skipped) is None and attitude.headline(tmp_path, on_error=skipped) is None
    assert len(lines) == 2 and "attitude_flight.json" in lines[1]  # each file warned about once
