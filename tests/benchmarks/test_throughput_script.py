"""Smoke test of benchmarks/throughput.py: a --quick run writes complete JSON files and tables per section."""

from __future__ import annotations

import json
import math

import pytest

from ..zoo_helpers import load_script

SECTIONS = ("env", "estimators", "training", "slam", "explore")
# each headline figure and the key of the row that must carry a peer (measured, or skipped with a reason)
HEADLINES = {"env": ("nav_single", "nav_vector_8", "quad_single"), "training": ("td3_1",),
             "explore": ("cloud_voxel_normals",)}
ROW_KEYS = {
    "env": {"nav_single", "nav_vector_8", "quad_single", "quad_rss", "gravity_static", "gravity_static_rss",
            "gravity_flight", "gravity_flight_rss"},
    "estimators": {"tracker", "risk_laser", "risk_oracle", "risk_bare", "risk_vector64_oracle", "ekf", "ekf_gyro_acc",
                   "ekf_integrator", "cnn_forward", "cnn_predict", "cnn_weights", "dgsphere"},
    "training": {"td3_1", "a3c_1"},
    "slam": {f"{v}_{n}" for v in ("rb_phd_slam", "srckf_phd_slam") for n in (10, 50, 100)},
    "explore": {"grid_update", "cloud_pipeline", "cloud_pipeline_dec4", "cloud_voxel_normals", "frontier_plan",
                "pomdp_plan", "explore_env", "explore_env_map"},
}


def _script():
    return load_script("benchmarks/throughput.py")


def is_positive_float(x) -> bool:
    return isinstance(x, float) and math.isfinite(x) and x > 0


def check_figure(entry: dict) -> None:
    assert is_positive_float(entry["median"]), entry
    assert entry["runs"] == len(entry["values"]) >= 1
    assert all(is_positive_float(v) for v in entry["values"])
    assert entry["min"] <= entry["median"] <= entry["max"]


def check_section_files(tmp_path, name: str, result: dict) -> dict:
    """The checks every section's --quick output must pass; returns its rows by key."""
    data = json.loads((tmp_path / f"{name}.json").read_text(encoding="utf-8"))
    md = (tmp_path / f"{name}.md").read_text(encoding="utf-8")
    assert data == json.loads(json.dumps(result))
    assert data["section"] == name and data["timestamp"] and data["settings"]["quick"] is True
    assert data["command"].startswith("python benchmarks/throughput.py ") and "--quick" in data["command"].split()
    assert data["load_average_start"] is None or len(data["load_average_start"]) == 3
    for key in ("system", "python", "cpu_count", "versions"):
        assert key in data["machine"]
    # no machine paths in what the real run commits
    for text in (md, json.dumps(data)):
        assert str(tmp_path) not in text and "/work/" not in text and "executable" not in text

    rows = {r["key"]: r for r in data["rows"]}
    assert set(rows) == ROW_KEYS[name]
    for r in rows.values():
        check_figure(r)
        assert r["figure"] in md and r["figure"] in data["table"]
        if r["target"] is not None:
            assert isinstance(r["target"]["passed"], bool)
            assert ("PASS" if r["target"]["passed"] else "FAIL") in md
    for key in HEADLINES.get(name, ()):
        peer = rows[key]["peer"]
        assert peer is not None and peer["figure"] in md, key
        if "skipped" in peer:  # a peer that cannot be had says why, and has no number
            assert peer["skipped"] and peer["skipped"] in md and rows[key]["ratio"] is None
        else:
            check_figure(peer)
            assert is_positive_float(rows[key]["ratio"])
            assert rows[key]["ratio"] == pytest.approx(rows[key]["median"] / peer["median"])
    assert md.startswith(f"## {data['title']}") and "| figure |" in md and "load average" in md
    assert set(data["failed_targets"]) == {k for k, r in rows.items() if r["target"] and not r["target"]["passed"]}
    return rows


def test_quick_run_writes_every_section(tmp_path):
    bench = _script()
    argv = ["--quick", "--no-install", "--out-dir", str(tmp_path)]
    results = bench.main(argv)
    assert list(results) == list(SECTIONS)
    for name in SECTIONS:
        check_section_files(tmp_path, name, results[name])

    env_rows = {r["key"]: r for r in results["env"]["rows"]}
    assert 0 < env_rows["quad_rss"]["median"] < 2000
    assert env_rows["nav_vector_8"]["num_envs"] == 8
    train = {r["key"]: r for r in results["training"]["rows"]}
    assert "Pendulum-v1" in train["td3_1"]["peer"]["figure"]


def test_only_and_settings(tmp_path):
    bench = _script()
    args, only, settings = bench.resolve_settings(["--only", "training,env", "--quick", "--set", "drones_steps=7",
                                                   "--sizes", "4,16"])
    assert only == ["env", "training"]  # canonical order
    assert settings["drones_steps"] == 7 and settings["sizes"] == [4, 16] and settings["runs"] == 2
    for bad in (["--only", "nope"], ["--set", "nope=1"], ["--sizes", "0"]):
        with pytest.raises(SystemExit):
            bench.resolve_settings(bad)
    from importlib import import_module

    c = import_module("sections.common")  # benchmarks/ is on sys.path once the script is loaded
    assert c.display_argv(["--out-dir", str(tmp_path / "x"), f"--out-dir={tmp_path}"]) == [
        "--out-dir", "DIR/x", f"--out-dir=DIR/{tmp_path.name}"]
    r = c.row("t", "t", "ms/image", [2.0, 4.0], higher_is_better=False, target=("<=", 5.0),
              peer=c.peer_figure("p", [6.0]))
    assert r["ratio"] == 2.0 and r["target"]["passed"] is True


def test_quick_slam_section(tmp_path):
    """``--only slam --quick``: both variants at 10 / 50 / 100 particles, Stone Soup beside the 50-particle rows."""
    bench = _script()
    results = bench.main(["--only", "slam", "--quick", "--no-install", "--out-dir", str(tmp_path)])
    assert list(results) == ["slam"] and not (tmp_path / "env.json").exists()
    rows = check_section_files(tmp_path, "slam", results["slam"])
    data = results["slam"]
    assert 15 <= data["measurements_per_scan"]["mean"] <= 25  # about 20 measurements per scan
    assert data["settings"]["slam_particles"] == [10, 50, 100] and data["scenario"]["clutter_rate"] == 15.0
    for key, r in rows.items():
        assert r["unit"] == "ms/scan" and r["higher_is_better"] is False
        assert (r["target"] is not None) == (key == "srckf_phd_slam_50")
        assert (r["peer"] is not None) == key.endswith("_50")
    assert rows["srckf_phd_slam_50"]["target"]["op"] == "<=" and rows["srckf_phd_slam_50"]["target"]["value"] == 20.0
    for key, updater in (("rb_phd_slam_50", "ExtendedKalmanUpdater"), ("srckf_phd_slam_50", "CubatureKalmanUpdater")):
        r = rows[key]
        assert "Stone Soup" in r["peer"]["figure"] and updater in r["peer"]["figure"]
        if "skipped" in r["peer"]:  # Stone Soup is a dev dependency; without it the table says why
            assert r["ratio"] is None
        else:
            check_figure(r["peer"])
            assert r["ratio"] == pytest.approx(r["peer"]["median"] / r["median"])  # > 1: navzoo faster
        comps = data["map_components_at_50_particles"][key.removesuffix("_50")]
        assert 0 < comps["in_view_components_per_map"] <= comps["components_per_map"]
