"""The demo, its go-to-goal controller, GIF export and the navzoo command."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from PIL import Image

from navzoo.agents.classical.go_to_goal import GapFollowingGoToGoal
from navzoo.envs.video import save_gif
from navzoo.zoo import cli
from navzoo.zoo.demo import run_demo, run_training_demo

from ..zoo_helpers import tiny


def test_demo_counts_episodes_and_writes_gif(tmp_path):
    r = run_demo(episodes=3, gif=tmp_path / "demo.gif", progress=False)
    assert r["success"] + r["collision"] + r["timeout"] == 3
    assert r["steps_per_s"] > 0
    gif = Image.open(r["gif"])
    assert gif.n_frames > 5 and gif.size == (400, 400)


def test_controller_reaches_goals_in_an_empty_arena():
    env = gym.make("DynamicObstacleNav-v0", num_obstacles=0)
    ctrl = GapFollowingGoToGoal.from_env(env)
    successes = 0
    for seed in range(100, 110):
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(ctrl.predict(obs)[0])
            done = term or trunc
        successes += info["is_success"]
    assert successes >= 9


def test_controller_steers_away_from_a_blocked_front():
    env = gym.make("DynamicObstacleNav-v0")
    ctrl = GapFollowingGoToGoal.from_env(env)
    layout = env.unwrapped.observation_layout
    obs = np.ones((2, 41), np.float32)
    obs[:, layout["heading"]] = [0.0, 1.0]  # goal straight ahead
    obs[1, 15:21] = 0.05  # wall in front of the second robot
    action, _ = ctrl.predict(obs)
    assert action[0, 1] == pytest.approx(0.0, abs=0.2) and action[0, 0] > 0.9
    assert abs(action[1, 1]) > 0.5


def test_controller_and_gif_errors():
    with pytest.raises(ValueError, match="sectors"):
        GapFollowingGoToGoal({"heading": slice(0, 2)})
    with pytest.raises(ValueError, match="observation_layout"):
        GapFollowingGoToGoal.from_env(gym.make("Pendulum-v1"))
    with pytest.raises(ValueError, match="empty"):
        save_gif([], "x.gif")
    with pytest.raises(ValueError, match="frame 0"):
        save_gif([np.zeros((4, 4), np.uint8)], "x.gif")


def test_cli_dispatch(tmp_path, capsys):
    assert cli.main(["--help"]) == 0
    assert cli.main(["nonsense"]) == 2
    assert cli.main(["demo", "--scripted", "--episodes", "1", "--gif", str(tmp_path / "d.gif")]) == 0
    assert "success" in capsys.readouterr().out


def test_training_demo_prints_leaderboard_rows(tmp_path):
    overrides = [o for o in tiny(tmp_path, steps=300) if not o.startswith("run_root")]
    r = run_training_demo(tmp_path, overrides, episodes=1, workers=0, progress=False)
    assert set(r["rows"]) == {"demo", "dwa"} and r["rows"]["demo"].startswith("| demo | 1 |")
    assert r["header"].count("|") == r["rows"]["dwa"].count("|")
    assert (tmp_path / "demo" / "results" / "nav_paper_small" / "demo__seed0.json").is_file()
    assert Image.open(r["gif"]).n_frames > 1
