"""The scripted depth-reactive quad baseline: decisions on constructed images, flights, zoo use."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401
from navzoo.agents.classical.depth_reactive import DepthReactiveController
from navzoo.envs.quad.config import QuadConfig
from navzoo.envs.quad.env import state_layout
from navzoo.zoo.evaluate import evaluate

LAYOUT = state_layout(QuadConfig())
BEARING = LAYOUT.index("goal_bearing")


def observation(depth_m: np.ndarray, bearing: float = 0.0) -> dict:
    state = np.zeros(len(LAYOUT), dtype=np.float32)
    state[BEARING] = bearing / np.pi
    return {"depth": np.rint(np.clip(depth_m / 10.0, 0, 1) * 255).astype(np.uint8)[None], "state": state}


def image_with_obstacle(columns: slice, depth: float = 1.0) -> np.ndarray:
    img = np.full((84, 84), 10.0)
    img[:, columns] = depth
    return img


def test_turns_away_from_the_nearest_depth():
    ctrl = DepthReactiveController(LAYOUT)
    left, _ = ctrl.predict(observation(image_with_obstacle(slice(20, 34))))
    right, _ = ctrl.predict(observation(image_with_obstacle(slice(50, 64))))
    assert left[1] < 0 < right[1]  # obstacle on the left: turn right (negative yaw rate), and vice versa
    assert left[0] == right[0] == -1.0  # slowest speed in danger


def test_obstacle_dead_ahead_keeps_the_side_taken():
    ctrl = DepthReactiveController(LAYOUT)
    img = image_with_obstacle(slice(38, 46))
    img[:, :38] = 3.0  # left half shallower, so the open side is the right
    action, side = ctrl.predict(observation(img))
    assert action[1] < 0 and side[0] == -1.0
    img2 = image_with_obstacle(slice(38, 46))
    img2[:, 46:] = 3.0  # now the right looks shallower, but the side already taken is kept
    action2, side2 = ctrl.predict(observation(img2), state=side)
    assert action2[1] < 0 and side2[0] == -1.0
    fresh, _ = ctrl.predict(observation(img2), state=side, episode_start=np.array([True]))
    assert fresh[1] > 0


def test_free_view_steers_to_the_goal_and_speeds_up():
    ctrl = DepthReactiveController(LAYOUT)
    action, side = ctrl.predict(observation(np.full((84, 84), 10.0), bearing=0.5))
    assert action[1] > 0 and action[0] == pytest.approx(2 * 0.6 - 1)
    action, _ = ctrl.predict(observation(np.full((84, 84), 10.0), bearing=-2.5))  # behind, out of view
    assert action[1] == -1.0
    assert side[0] == 0.0


def test_batched_predict_matches_single():
    ctrl = DepthReactiveController(LAYOUT)
    obs = [observation(image_with_obstacle(slice(20, 34))), observation(np.full((84, 84), 10.0), 0.3)]
    batch = {k: np.stack([o[k] for o in obs]) for k in obs[0]}
    actions, _ = ctrl.predict(batch)
    assert actions.shape == (2, 2)
    for i, o in enumerate(obs):
        np.testing.assert_array_equal(actions[i], ctrl.predict(o)[0])


def test_a_depth_stack_is_read_by_its_newest_image():
    ctrl = DepthReactiveController(LAYOUT)
    old, new = observation(image_with_obstacle(slice(50, 64))), observation(image_with_obstacle(slice(20, 34)))
    stacked = {"depth": np.concatenate([old["depth"], new["depth"]]), "state": new["state"]}
    np.testing.assert_array_equal(ctrl.predict(stacked)[0], ctrl.predict(new)[0])
    batch = {k: np.stack([stacked[k], stacked[k]]) for k in stacked}
    np.testing.assert_array_equal(ctrl.predict(batch)[0][1], ctrl.predict(new)[0])


@pytest.mark.parametrize("kwargs", [{"stop": 0.5, "danger": 0.3}, {"band": (0.6, 0.3)}, {"width": 0}])
def test_bad_parameters_raise(kwargs):
    with pytest.raises(ValueError):
        DepthReactiveController(LAYOUT, **kwargs)


def test_needs_a_quad_state_layout():
    with pytest.raises(ValueError, match="goal_bearing"):
        DepthReactiveController(["x", "y"])
    with pytest.raises(ValueError, match="state_layout"):
        DepthReactiveController.from_env(gym.make("DynamicObstacleNav-v0"))


def test_flies_level_one_courses():
    env = gym.make("QuadDepthAvoid-v1", level=1)
    ctrl = DepthReactiveController.from_env(env)
    successes = 0
    for seed in range(3):
        obs, _ = env.reset(seed=10 + seed)
        state, done = None, False
        while not done:
            action, state = ctrl.predict(obs, state=state)
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        successes += info["is_success"]
    assert successes >= 2


def test_zoo_evaluates_it_on_the_quad_suite(tmp_path):
    result, path = evaluate("quad_levels_small", {"kind": "depth_reactive"}, "depth_reactive", episodes=1,
                            workers=0, out_dir=tmp_path, progress=False)
    assert list(result["cells"]) == ["level_1", "level_2", "level_3", "level_4"]
    cell = json.loads(path.read_text())["cells"]["level_1"]
    assert {"success_rate", "out_of_bounds_rate", "min_depth", "path_length"} <= cell.keys()
    assert cell["min_obstacle_dist"] is None and cell["min_depth"] > 0
