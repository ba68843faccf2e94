"""The nav-on-SLAM-pose table (``navzoo.zoo.tables.nav_slam``) on hand-made result files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from navzoo.zoo.tables import nav_slam


def _result(outcomes: dict[str, list[str]], rmse: float) -> dict:
    cells = {}
    for cell, outs in outcomes.items():
        raw = [{"seed": 100 + i, "outcome": o, "slam_pose_rmse": rmse, "slam_final_position_error": 2 * rmse}
               for i, o in enumerate(outs)]
        cells[cell] = {"raw": raw, "success_rate": float(np.mean([o == "success" for o in outs]))}
    return {"suite": "nav_slam", "experiment": "nav_td3+slam", "agent": {"path": "ckpt.zip"},
            "extra_wrappers": [{"_target_": "navzoo.wrappers.SlamPose", "pose_source": "slam"}], "cells": cells}


def _write(tmp_path, mode, data):
    path = tmp_path / "nav_slam" / f"nav_td3+slam.pose_source={mode}__seed0.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data))
    return path


S, C = "success", "collision"


@pytest.fixture
def three(tmp_path):
    _write(tmp_path, "true", _result({"a": [S, S, S, S], "b": [S, C, S, C]}, 0.0))
    _write(tmp_path, "slam", _result({"a": [S, S, C, S], "b": [S, C, C, C]}, 0.1))
    _write(tmp_path, "odometry", _result({"a": [C, C, C, S], "b": [C, C, C, C]}, 0.5))
    return tmp_path


def test_paired_drop_and_table_rows(three):
    runs = nav_slam.load(three)
    p = nav_slam.pairs(runs)
    assert [len(v) for v in p.values()] == [8, 8, 8]
    line = nav_slam.headline_line(runs)
    assert line.startswith("success drop from true to SLAM pose +0.250")  # 6/8 -> 4/8
    assert "does not meet" in line and "odometry-only drop +0.625" in line
    text = nav_slam.table(runs)
    row_a = next(r for r in text.splitlines() if r.startswith("| a |"))
    assert "| 4 | 1.000 | 0.750 | 0.250 | -0.250" in row_a
    assert "0.100 | 0.200 | 0.500 | 1.000" in row_a  # SLAM and odometry RMSE, final errors
    out = nav_slam.write(three, runs)
    assert out.name == "nav_slam.md" and "**all cells**" in out.read_text()
    assert (three / "figures" / nav_slam.FIGURE).stat().st_size > 1000
    block = nav_slam.headline(runs).splitlines()
    assert block[0] == line + "." and block[-1].startswith("| **all cells** | 8 | 0.750 | 0.500 | 0.125")


def test_episodes_pair_by_seed_only_where_every_mode_has_them(three):
    data = _result({"a": [S, S, S], "b": [S, C, S, C]}, 0.0)  # seed 103 of cell a is missing
    _write(three, "true", data)
    p = nav_slam.pairs(nav_slam.load(three), "a")
    assert [r["seed"] for r in p["slam"]] == [100, 101, 102]


def test_missing_file_gives_none_and_a_bad_one_names_itself(three):
    (three / "nav_slam" / "nav_td3+slam.pose_source=odometry__seed0.json").unlink()
    assert nav_slam.load(three) is None and nav_slam.write(three) is None
    bad = _write(three, "odometry", {"cells": {"a": {"raw": [{"seed": 1}]}}})
    with pytest.raises(ValueError, match="pose_source=odometry.*raw"):
        nav_slam.load(three)
    seen = []
    assert nav_slam.load(three, on_error=lambda path, msg: seen.append(path)) is None
    assert seen == [bad]
