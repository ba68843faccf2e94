"""``--only explore --quick``: the exploration-mapping rows, their targets and the open3d peer (or why not)."""

from __future__ import annotations

import numpy as np
import pytest

from ..zoo_helpers import load_script
from . import test_throughput_script as base

EXPLORE_ROWS = {"grid_update", "cloud_pipeline", "cloud_pipeline_dec4", "cloud_voxel_normals", "frontier_plan",
                "pomdp_plan", "explore_env", "explore_env_map"}
TARGETS = {"grid_update": (">=", 2000.0), "cloud_pipeline": (">=", 10.0), "cloud_pipeline_dec4": (">=", 20.0),
           "frontier_plan": ("<=", 50.0), "pomdp_plan": ("<=", 250.0), "explore_env": (">=", 2000.0),
           "explore_env_map": (">=", 500.0)}


@pytest.fixture
def explore_checks(monkeypatch):
    """The checks every section passes, told the explore section's rows and its peer row."""
    monkeypatch.setitem(base.ROW_KEYS, "explore", EXPLORE_ROWS)
    monkeypatch.setitem(base.HEADLINES, "explore", ("cloud_voxel_normals",))
    return base.check_section_files


@pytest.mark.parametrize("no_peer", [False, True])
def test_quick_explore_section(tmp_path, explore_checks, no_peer):
    bench = load_script("benchmarks/throughput.py")
    argv = ["--only", "explore", "--quick", "--no-install", "--out-dir", str(tmp_path)] + (["--no-peer"] * no_peer)
    results = bench.main(argv)
    assert list(results) == ["explore"] and not (tmp_path / "slam.json").exists()
    rows = explore_checks(tmp_path, "explore", results["explore"])
    for key, r in rows.items():
        assert (r["peer"] is not None) == (key == "cloud_voxel_normals")
        if key in TARGETS:
            assert (r["target"]["op"], r["target"]["value"]) == TARGETS[key]
        else:
            assert r["target"] is None
    assert rows["grid_update"]["unit"] == "scans/s" and rows["grid_update"]["beams_per_scan"] == 1280
    assert rows["frontier_plan"]["unit"] == "ms/decision" and rows["frontier_plan"]["higher_is_better"] is False
    assert rows["cloud_pipeline_dec4"]["points"] < rows["cloud_pipeline"]["points"]
    peer = rows["cloud_voxel_normals"]["peer"]
    assert "open3d" in peer["figure"]
    if no_peer:
        assert peer["skipped"] == "skipped (--no-peer)"
    elif "skipped" not in peer:  # open3d is the [bench] extra; without it the row says "not installed"
        assert peer["voxels"] == rows["cloud_voxel_normals"]["voxels"]  # the grids coincide: the same voxels
    else:
        assert peer["skipped"].startswith(("not installed", "does not import"))


def test_explore_inputs_are_deterministic():
    load_script("benchmarks/throughput.py")  # puts benchmarks/ on sys.path
    from importlib import import_module

    explore = import_module("sections.explore")
    grid, robot = explore.frontier_grid()
    again, _ = explore.frontier_grid()
    assert grid.shape == (400, 400) and np.array_equal(grid, again) and set(np.unique(grid)) == {-1, 0, 1}
    a, b = explore.make_scans(3, 0), explore.make_scans(3, 0)
    for (oa, ea, ha), (ob, eb, hb) in zip(a, b):
        assert np.array_equal(oa, ob) and np.array_equal(ea, eb) and np.array_equal(ha, hb)
        assert ea.shape == (1280, 2) and 0.3 < ha.mean() < 0.7
        assert np.allclose(np.linalg.norm(ea[~ha] - oa, axis=1), 5.0)
    depths = explore.room_depths(0)
    assert [d.shape for d in depths] == [(480, 640)] * 2 and all(np.isfinite(d).all() for d in depths)
    assert [task for task, _ in explore.TASKS] == explore.tasks({})
