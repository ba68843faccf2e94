"""The SLAM wing in the zoo: ``wrappers=slam`` (+ its metric callback) in ``navzoo train``,
``navzoo evaluate --wrapper``, and the ``nav_slam`` suite."""

from __future__ import annotations

import inspect
import json

import pytest
from hydra import compose, initialize_config_module

from navzoo.callbacks import SlamMetricsCallback
from navzoo.core.seeding import CURRICULUM_SEED_STRIDE, SUITE_SEED_BASE, TRAINING_EVAL_SEED_BASE, TUNING_SEED_BASE
from navzoo.wrappers import SlamPose
from navzoo.zoo.evaluate import main as evaluate_main
from navzoo.zoo.suites import NAV_SLAM_POLES, SUITES, get_suite
from navzoo.zoo.trainers.sb3 import extra_callbacks
from navzoo.zoo.wrapper_specs import parse_wrapper_arg, parse_wrapper_args, wrapper_label, wrapper_options

from ..zoo_helpers import ROOT, navzoo, tiny

CHECKPOINT = ROOT / "checkpoints" / "nav_risk" / "td3"


def compose_cfg(*overrides: str):
    with initialize_config_module(config_module="navzoo.zoo_configs", version_base="1.3"):
        return compose("train", overrides=list(overrides))


# --- navzoo train: the wrappers=slam option -------------------------------------------------------------------------

def test_wrappers_slam_composes_the_wrapper_poles_and_the_metric_callback():
    cfg = compose_cfg("experiment=nav_risk/td3", "wrappers=slam", "wrappers.0.pose_source=odometry")
    (wrapper,) = cfg.wrappers
    assert wrapper._target_ == "navzoo.wrappers.SlamPose" and wrapper.pose_source == "odometry"
    keywords = set(inspect.signature(SlamPose).parameters) - {"env"}
    assert set(wrapper) - {"_target_"} <= keywords  # every key of slam.yaml is a SlamPose keyword
    assert cfg.env.kwargs.num_poles == NAV_SLAM_POLES["num_poles"]  # landmarks on
    assert cfg.env.kwargs.num_obstacles == 8  # the experiment's own env keywords stay
    (callback,) = extra_callbacks(cfg)
    assert isinstance(callback, SlamMetricsCallback) and callback.log_freq == 1000


def test_without_wrappers_slam_there_are_no_extra_callbacks():
    cfg = compose_cfg("experiment=nav_risk/td3_risk")
    assert list(cfg.callbacks.extra) == [] and extra_callbacks(cfg) == []
    assert "num_poles" not in cfg.env.kwargs


def test_a_callbacks_extra_entry_without_target_fails_naming_it():
    cfg = compose_cfg("experiment=nav_risk/td3", "callbacks.extra=[{log_freq: 3}]")
    with pytest.raises(ValueError, match="callbacks.extra entry.*_target_"):
        extra_callbacks(cfg)


def test_navzoo_train_with_wrappers_slam_logs_slam_tags(tmp_path):
    """A seconds-long TD3 run on 2 native vector envs under SlamPoseVector: slam/* in TensorBoard."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    navzoo("train", "experiment=nav_risk/td3", "wrappers=slam", "seed=0", "curriculum=[]",
           *tiny(tmp_path, steps=300, **{"agent.model.learning_starts": 50, "callbacks.eval_freq": 100000,
                                         "callbacks.final_eval_episodes": 1, "callbacks.checkpoint_freq": 100000,
                                         "+env.kwargs.max_steps": 40, "callbacks.extra.0.log_freq": 20,
                                         "wrappers.0.num_particles": 5}))
    run = tmp_path / "nav_risk" / "td3" / "0"
    (events,) = (run / "tb").rglob("events.out.tfevents.*")
    scalars = EventAccumulator(str(events)).Reload().Tags()["scalars"]
    for tag in ("slam/pose_rmse", "slam/heading_rmse", "slam/ospa"):
        assert tag in scalars, scalars
    result = json.loads((run / "eval.json").read_text())
    assert "slam_pose_rmse" in result  # the final evaluation ran under the wrapper too


# --- navzoo evaluate --wrapper ---------------------------------------------------------------------------------------

def test_parse_wrapper_names_options_and_values():
    assert set(wrapper_options()) == {"cp", "iou", "risk", "slam"}
    assert parse_wrapper_arg("slam") == wrapper_options()["slam"]
    (spec,) = parse_wrapper_arg("slam:pose_source=odometry, num_particles=50,seed=null,transform=ekf")
    assert spec["_target_"] == "navzoo.wrappers.SlamPose"
    assert (spec["pose_source"], spec["num_particles"], spec["seed"], spec["transform"]) == ("odometry", 50, None,
                                                                                            "ekf")
    assert spec["detections"] == "oracle"  # the option's other settings stay
    # a string keyword keeps its text: pose_source=true is the string 'true', not YAML's bool
    assert parse_wrapper_arg("navzoo.wrappers.SlamPose:pose_source=true,sigma_v=0.1,seed=3") == [
        {"_target_": "navzoo.wrappers.SlamPose", "pose_source": "true", "sigma_v": 0.1, "seed": 3}]
    # a key goes to every wrapper of the option that takes it
    assert [s["mode"] for s in parse_wrapper_arg("risk:mode=oracle")] == ["oracle", "oracle"]
    assert len(parse_wrapper_args(["risk", "slam"])) == 3
    assert wrapper_label(["slam", "slam:pose_source=odometry,num_particles=5"]) == (
        "+slam+slam.pose_source=odometry.num_particles=5")
    assert wrapper_label([]) == ""


@pytest.mark.parametrize(("arg", "message"), [
    ("bogus", "unknown wrapper 'bogus'.*slam"),
    ("slam:bogus=1", "unknown option 'bogus' for slam; its options are .*pose_source"),
    ("slam:pose_source", "option 'pose_source' is not KEY=VALUE"),
    ("slam:_target_=x.Y", "not as _target_"),
    ("navzoo.wrappers.NoSuchWrapper", "NoSuchWrapper.*cannot be imported"),
])
def test_bad_wrapper_arguments_raise_naming_the_bad_value(arg, message):
    with pytest.raises(ValueError, match=message):
        parse_wrapper_arg(arg)


def test_evaluate_cli_refuses_a_bad_wrapper_name_or_value(tmp_path, capsys):
    base = ["--agent", "go_to_goal", "--suite", "nav_slam_small", "--episodes", "1", "--workers", "0",
            "--out-dir", str(tmp_path)]
    with pytest.raises(SystemExit, match="navzoo evaluate: unknown wrapper 'slma'"):
        evaluate_main([*base, "--wrapper", "slma"])
    with pytest.raises(SystemExit, match="pose_source='sideways'"):  # the wrapper's own check, before any episode
        evaluate_main([*base, "--wrapper", "slam:pose_source=sideways"])
    assert "no poles" not in capsys.readouterr().err
    with pytest.raises(SystemExit, match="pose_source='sideways'"):  # a suite without poles: a note says so
        evaluate_main([*base[:2], "--suite", "nav_paper_small", *base[4:], "--wrapper", "slam:pose_source=sideways"])
    assert "suite nav_paper_small has no poles" in capsys.readouterr().err
    assert not list(tmp_path.rglob("*.json"))


def test_evaluate_help_documents_wrapper():
    out = navzoo("evaluate", "--help")
    assert "--wrapper NAME[:KEY=VALUE,...]" in out.stdout and "pose_source=odometry" in out.stdout


def test_evaluate_shipped_checkpoint_with_the_slam_wrapper(tmp_path, capsys):
    assert evaluate_main(["--run", str(CHECKPOINT), "--suite", "nav_slam_small", "--episodes", "1", "--workers", "0",
                          "--wrapper", "slam:num_particles=5", "--out-dir", str(tmp_path)]) == 0
    path = tmp_path / "nav_slam_small" / "nav_td3+slam.num_particles=5__seed0.json"
    assert str(path) in capsys.readouterr().out
    result = json.loads(path.read_text())
    (extra,) = result["extra_wrappers"]
    assert extra["_target_"] == "navzoo.wrappers.SlamPose" and extra["num_particles"] == 5
    assert result["agent"]["env_wrappers"] == [extra]  # the checkpoint brings none; the whole stack that ran
    assert result["experiment"] == "nav_td3+slam.num_particles=5"
    for cell in result["cells"].values():
        assert cell["episodes"] == 1 and cell["slam_pose_rmse"] >= 0 and cell["slam_heading_rmse"] >= 0
        assert cell["raw"][0]["slam_final_position_error"] >= 0 and cell["slam_ospa"] >= 0
    assert all(kwargs["num_poles"] == 12 for kwargs in result["cell_env_kwargs"].values())


def test_true_pose_source_from_the_command_line_builds_the_wrapper():
    import gymnasium as gym

    import navzoo  # noqa: F401
    from navzoo.wrappers import apply_wrappers

    env = apply_wrappers(gym.make("DynamicObstacleNav-v0", num_poles=12), parse_wrapper_arg("slam:pose_source=true"))
    _, info = env.reset(seed=0)
    assert env.pose_source == "true" and info["slam_position_error"] == 0.0
    env.close()


def test_extra_wrappers_change_the_config_hash():
    from navzoo.zoo.evaluate import config_hash

    suite = get_suite("nav_slam")
    plain = {"kind": "sb3", "algo": "stable_baselines3.TD3", "env_wrappers": []}
    slam = {**plain, "env_wrappers": parse_wrapper_arg("slam")}
    odometry = {**plain, "env_wrappers": parse_wrapper_arg("slam:pose_source=odometry")}
    assert len({config_hash(suite, {}, s) for s in (plain, slam, odometry)}) == 3


# --- the nav_slam suite ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["nav_slam", "nav_slam_small"])
def test_nav_slam_is_the_paper_grid_with_poles(name):
    suite, paper = SUITES[name], SUITES["nav_paper"]
    assert suite.env_id == paper.env_id and suite.episodes == {"nav_slam": 100, "nav_slam_small": 10}[name]
    assert [c.name for c in suite.cells] == [c.name for c in paper.cells]  # low/high x 4, 6, 8, 14 obstacles
    for cell, ref in zip(suite.cells, paper.cells, strict=True):
        assert cell.env_kwargs == {**ref.env_kwargs, "num_poles": 12, "pole_radius": 0.05}


def test_nav_slam_seeds_are_disjoint_from_training_seeds():
    suite = SUITES["nav_slam"]
    seeds = [s for i in range(len(suite.cells)) for s in suite.seeds(i)]
    assert len(set(seeds)) == len(seeds) == 800
    assert SUITE_SEED_BASE <= min(seeds) and max(seeds) < TUNING_SEED_BASE < TRAINING_EVAL_SEED_BASE
    # training: run seeds 0..99, up to 64 envs, up to 10 curriculum stages; evaluation during training: 5e6 on
    training = {seed + i + CURRICULUM_SEED_STRIDE * k for seed in range(100) for i in range(64) for k in range(10)}
    assert not training & set(seeds)
    assert seeds == [s for i in range(8) for s in SUITES["nav_paper"].seeds(i)]  # the nav_paper blocks


def test_a_nav_slam_world_has_its_poles():
    import gymnasium as gym

    import navzoo  # noqa: F401

    env = gym.make("DynamicObstacleNav-v0", **SUITES["nav_slam"].cells[7].env_kwargs, oracle_info=True)
    _, info = env.reset(seed=SUITES["nav_slam"].seeds(7)[0])
    assert info["poles"].shape == (12, 2)
    env.close()
