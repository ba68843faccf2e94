"""navzoo evaluate: suites, episode metrics, result files and bad input."""

from __future__ import annotations

import json

import pytest

from navzoo.zoo.episodes import cell_metrics
from navzoo.zoo.evaluate import evaluate, spec_from_run
from navzoo.zoo.suites import EVAL_SEED_BASE, NAV_TEST_WORLD, get_suite

from ..zoo_helpers import navzoo, tiny


def test_nav_paper_suite_matches_the_paper():
    suite = get_suite("nav_paper")
    assert suite.episodes == 100 and len(suite.cells) == 8
    grid = {(c.env_kwargs["num_obstacles"], c.env_kwargs["obstacle_speed"]) for c in suite.cells}
    assert grid == {(n, v) for n in (4, 6, 8, 14) for v in (0.3, 1.5)}
    seeds = [s for i in range(8) for s in suite.seeds(i)]
    assert len(set(seeds)) == 800 and min(seeds) >= EVAL_SEED_BASE  # disjoint from training seeds
    with pytest.raises(ValueError, match="available suites: .*nav_paper"):
        get_suite("nav_papr")


def test_cells_pin_the_test_world_over_training_randomisation(tmp_path):
    from navzoo.envs.nav2d.config import NavConfig

    defaults = NavConfig()
    assert {k: getattr(defaults, k) for k in NAV_TEST_WORLD} == NAV_TEST_WORLD  # the env's own defaults
    trained_on = {"num_obstacles": 8, "obstacle_speed": 0.9, "obstacle_speed_jitter": 0.667,
                  "obstacle_motion": "random_waypoint", "num_sectors": 36}
    result, path = evaluate("nav_paper_small", {"kind": "go_to_goal"}, "g", env_kwargs=trained_on, episodes=1,
                            workers=0, out_dir=tmp_path, progress=False)
    cells = json.loads(path.read_text())["cell_env_kwargs"]
    assert cells["high_n4"] == {**trained_on, "num_obstacles": 4, "obstacle_speed": 1.5, **NAV_TEST_WORLD}
    assert all(c["obstacle_speed_jitter"] == 0.0 and c["obstacle_motion"] == "linear" for c in cells.values())
    assert result["env_kwargs"] == trained_on  # the training keywords are kept on record


def test_quad_suites_pin_the_movers(tmp_path):
    from navzoo.envs.quad.config import QuadConfig

    assert QuadConfig().movers is True  # quad_levels flies the env's default world
    with_movers, static = get_suite("quad_levels"), get_suite("quad_levels_static")
    assert [c.name for c in static.cells] == [c.name for c in with_movers.cells]
    assert all(c.env_kwargs["movers"] is True for c in with_movers.cells)
    assert all(c.env_kwargs["movers"] is False for c in static.cells)
    assert static.seeds(3) == with_movers.seeds(3)  # the same level-4 courses, without the movers
    trained_without = {"level": 1, "movers": False, "depth_frames": 4}
    _, path = evaluate("quad_levels_small", {"kind": "random"}, "r", env_kwargs=trained_without, episodes=1,
                       workers=0, out_dir=tmp_path, progress=False)
    cells = json.loads(path.read_text())["cell_env_kwargs"]
    assert cells["level_4"] == {**trained_without, "level": 4, "movers": True}


def test_result_files_carry_provenance_and_are_written_atomically(tmp_path, monkeypatch):
    import navzoo
    from navzoo.core import atomic
    from navzoo.zoo.provenance import git_state

    result, path = evaluate("nav_paper_small", {"kind": "go_to_goal"}, "g", episodes=1, workers=0, out_dir=tmp_path,
                            progress=False)
    record = json.loads(path.read_text())["provenance"]
    assert record == result["provenance"]
    assert set(record) == {"navzoo_version", "git_commit", "git_dirty", "env_id", "env_version", "python", "packages"}
    assert record["navzoo_version"] == navzoo.__version__ and record["env_id"] == "DynamicObstacleNav-v0"
    assert record["env_version"] == 0 and (record["git_commit"], record["git_dirty"]) == git_state()
    assert set(record["packages"]) == {"gymnasium", "stable-baselines3", "torch", "pybullet"}
    before = path.read_bytes()

    def full_disk(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "replace", full_disk)  # a failed write keeps the previous file whole
    with pytest.raises(OSError, match="g__seed0.json"):
        evaluate("nav_paper_small", {"kind": "go_to_goal"}, "g", episodes=1, workers=0, out_dir=tmp_path,
                 progress=False)
    assert path.read_bytes() == before and not list(path.parent.glob("*.tmp"))


def test_cell_metrics_on_hand_made_records():
    recs = [
        {"outcome": "success", "time": 10.0, "path_length": 5.0, "min_obstacle_dist": 0.5, "jerk": 1.0,
         "angular_jerk": 2.0, "return": 100.0},
        {"outcome": "collision", "time": 3.0, "path_length": 1.0, "min_obstacle_dist": 0.0, "jerk": 3.0,
         "angular_jerk": 2.0, "return": -200.0},
        {"outcome": "timeout", "time": 50.0, "path_length": 2.0, "min_obstacle_dist": 1.0, "jerk": 2.0,
         "angular_jerk": 2.0, "return": -300.0},
        {"outcome": "success", "time": 20.0, "path_length": 7.0, "min_obstacle_dist": 0.3, "jerk": 2.0,
         "angular_jerk": 2.0, "return": 50.0},
    ]
    m = cell_metrics(recs)
    assert (m["success_rate"], m["collision_rate"], m["timeout_rate"]) == (0.5, 0.25, 0.25)
    assert m["time_to_goal"] == 15.0 and m["path_length"] == 6.0  # successes only
    assert m["min_obstacle_dist"] == pytest.approx(0.45) and m["jerk"] == 2.0
    assert cell_metrics(recs[1:3])["time_to_goal"] is None
    assert m["collision_hits"] == {}  # no env named a hit
    hits = [{**r, "hit": h} for r, h in zip(recs, (None, "wall", None, None))] + [{**recs[1], "hit": "mover"}]
    assert cell_metrics(hits)["collision_hits"] == {"mover": 0.2, "wall": 0.2}
    with pytest.raises(ValueError):
        cell_metrics([])


def test_dwa_result_file_in_parallel_workers(tmp_path):
    result, path = evaluate("nav_paper_small", {"kind": "dwa"}, "dwa", episodes=2, workers=2, out_dir=tmp_path,
                            progress=False)
    assert path == tmp_path / "nav_paper_small" / "dwa__seed0.json"
    data = json.loads(path.read_text())
    assert data["env_id"] == "DynamicObstacleNav-v0" and len(data["config_hash"]) == 12
    assert len(data["cells"]) == 8
    for cell in data["cells"].values():
        assert cell["success_rate"] + cell["collision_rate"] + cell["timeout_rate"] == pytest.approx(1.0)
        assert [r["seed"] for r in cell["raw"]] == sorted(r["seed"] for r in cell["raw"]) and len(cell["raw"]) == 2
    # deterministic: the same evaluation in this process gives identical episodes
    again, _ = evaluate("nav_paper_small", {"kind": "dwa"}, "dwa", episodes=2, workers=0, out_dir=tmp_path / "b",
                        progress=False)
    assert again["cells"]["high_n14"]["raw"] == data["cells"]["high_n14"]["raw"]


@pytest.fixture(scope="module")
def trained_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    navzoo("train", "experiment=nav_risk/td3", *tiny(root, steps=400))
    return root / "nav_risk" / "td3" / "0"


def test_trained_td3_from_run_folder(trained_run, tmp_path):
    out = navzoo("evaluate", "--run", str(trained_run), "--suite", "nav_paper_small", "--episodes", "1",
                 "--workers", "0", "--out-dir", str(tmp_path))
    path = tmp_path / "nav_paper_small" / "nav_risk.td3__seed0.json"
    assert path.is_file() and "written to" in out.stdout
    record = json.loads(path.read_text())["provenance"]  # the command's file carries the provenance
    assert record["env_id"] == "DynamicObstacleNav-v0" and record["env_version"] == 0 and record["navzoo_version"]
    assert record["packages"]["stable-baselines3"] and "git_dirty" in record
    # the run folder too: provenance.json when it was made, and a provenance field in eval.json
    assert json.loads((trained_run / "provenance.json").read_text())["env_id"] == "DynamicObstacleNav-v0"
    assert json.loads((trained_run / "eval.json").read_text())["provenance"]["env_version"] == 0
    spec, env_kwargs, name, seed = spec_from_run(trained_run)
    assert spec["algo"] == "stable_baselines3.TD3" and name == "nav_risk/td3" and env_kwargs["num_obstacles"] == 8


def test_corrupt_and_missing_checkpoints_give_one_line_errors(tmp_path):
    bad = tmp_path / "broken.zip"
    bad.write_bytes(b"not a zip at all")
    out = navzoo("evaluate", "--agent", "sb3", "--checkpoint", str(bad), "--suite", "nav_paper_small", check=False)
    assert out.returncode != 0 and str(bad) in out.stderr and "corrupt" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
    missing = tmp_path / "nope.zip"
    out = navzoo("evaluate", "--agent", "sb3", "--checkpoint", str(missing), check=False)
    assert out.returncode != 0 and "does not exist" in out.stderr and len(out.stderr.strip().splitlines()) == 1


def test_space_mismatch_names_the_space(trained_run, tmp_path):
    spec, _, _, _ = spec_from_run(trained_run)
    with pytest.raises(Exception, match="observation_space"):
        evaluate("nav_paper_small", spec, "x", env_kwargs={"num_sectors": 18}, episodes=1, workers=0,
                 out_dir=tmp_path, progress=False)


@pytest.mark.parametrize("name", ["td3", "td3_risk"])
def test_shipped_checkpoints_evaluate(name, tmp_path):
    from navzoo.zoo.results import canonical_name

    from ..zoo_helpers import ROOT

    run = ROOT / "checkpoints" / "nav_risk" / name
    assert (run / "final_model.zip").stat().st_size < 5 * 2**20
    spec, env_kwargs, experiment, seed = spec_from_run(run)
    assert canonical_name(experiment) == f"nav_risk/{name}" and (spec["env_wrappers"] != []) == (name == "td3_risk")
    result, _ = evaluate("nav_paper_small", spec, experiment, seed, env_kwargs, episodes=1, workers=0,
                         out_dir=tmp_path, progress=False)
    assert len(result["cells"]) == 8
