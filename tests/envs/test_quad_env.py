"""QuadDepthAvoid-v1: controller, depth camera, collisions, levels, reward, config, SB3."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401
from navzoo.core.rotations import quat_to_euler, quat_to_matrix
from navzoo.envs.quad.camera import CAMERA_OFFSET, zbuffer_to_depth
from navzoo.envs.quad.config import QuadConfig
from navzoo.envs.quad.controller import mixer_matrix
from navzoo.envs.quad.env import state_layout
from navzoo.envs.quad.levels import (
    LEVEL_SETS,
    LEVELS,
    Course,
    course_difficulty,
    generate_course,
    level_params,
    mover_closest_approach,
    nearest_obstacle,
)
from navzoo.envs.quad.render import depth_to_rgb
from navzoo.envs.quad.reward import reward_terms
from navzoo.envs.quad.vehicle import Quadrotor
from navzoo.envs.quad.world import build_world


def open_course(**kwargs) -> Course:
    """No obstacles, a far goal, a wide corridor, heading exactly along x."""
    base = dict(level=1, goal=np.array([200.0, 0.0]), width=200.0, start_yaw=0.0)
    return Course(**{**base, **kwargs})


def speed_action(env, speed: float) -> float:
    lo, hi = env.unwrapped.config.speed_limits
    return 2.0 * (speed - lo) / (hi - lo) - 1.0


def test_controller_tracks_a_speed_step_and_holds_altitude():
    env = gym.make("QuadDepthAvoid-v1", max_steps=1000)
    env.reset(seed=0, options={"course": open_course()})
    a = np.array([speed_action(env, 2.0), 0.0])
    speeds, heights = [], []
    for _ in range(60):  # 6 s
        _, _, terminated, truncated, info = env.step(a)
        assert not (terminated or truncated)
        _, _, vel, _ = env.unwrapped._state
        speeds.append(math.hypot(vel[0], vel[1]))
        heights.append(info["position"][2])
    v, t = np.array(speeds), 0.1 * np.arange(1, 61)
    rise = t[np.argmax(v >= 0.9 * 2.0)] - t[np.argmax(v >= 0.1 * 2.0)]
    assert rise <= 0.8, f"10-90 % rise time {rise:.2f} s"
    assert v.max() <= 2.0 * 1.15, f"overshoot {v.max() / 2.0 - 1:.1%}"
    assert abs(v[-10:].mean() - 2.0) <= 0.1, f"steady-state speed {v[-10:].mean():.3f}"
    assert np.all(np.abs(np.array(heights) - 1.5) <= 0.05), f"altitude band {min(heights):.3f}-{max(heights):.3f}"


def test_controller_tracks_yaw_rate_and_climb():
    env = gym.make("QuadDepthAvoid-v1", climb_action=True, max_steps=1000)
    env.reset(seed=0, options={"course": open_course()})
    yaws = []
    for _ in range(40):
        env.step(np.array([speed_action(env, 1.0), 1.0, 0.0]))
        yaws.append(quat_to_euler(env.unwrapped._state[1])[2])
    rate = np.diff(np.unwrap(yaws))[-10:].mean() / 0.1
    assert rate == pytest.approx(math.pi / 4, rel=0.05)
    z0 = env.unwrapped._state[0][2]
    for _ in range(10):  # 1 s at +0.5 m/s
        *_, info = env.step(np.array([speed_action(env, 1.0), 0.0, 1.0]))
    assert info["position"][2] - z0 == pytest.approx(0.5, abs=0.15)


def test_wall_at_known_distance_reads_that_distance():
    wall_x, half = 3.0, 0.15
    course = open_course(boxes=np.array([[wall_x, 0.0, half, 5.0]]))
    expected = wall_x - half - CAMERA_OFFSET
    env = gym.make("QuadDepthAvoid-v1", depth_dtype="float32")
    obs, info = env.reset(seed=0, options={"course": course})
    centre = obs["depth"][0, 30:54, 30:54] * env.unwrapped.config.max_depth
    assert np.all(np.abs(centre - expected) <= 0.02), (centre.min(), centre.max(), expected)
    assert info["min_depth"] == pytest.approx(expected, abs=0.02)
    env8 = gym.make("QuadDepthAvoid-v1")  # uint8 grey levels: one level is 10 m / 255 = 3.9 cm
    obs8, _ = env8.reset(seed=0, options={"course": course})
    assert np.all(np.abs(obs8["depth"][0, 30:54, 30:54] / 255.0 * 10.0 - expected) <= 0.02)


def test_zbuffer_conversion_is_the_near_far_formula():
    near, far = 0.05, 10.0
    assert zbuffer_to_depth(np.array([0.0, 1.0]), near, far) == pytest.approx([near, far])
    d = 2.5  # an OpenGL depth value of a point 2.5 m away
    z = (far + near) / (far - near) / 2 - far * near / ((far - near) * d) + 0.5
    assert zbuffer_to_depth(np.array([z]), near, far)[0] == pytest.approx(d)


def test_flight_into_a_wall_ends_with_collision():
    env = gym.make("QuadDepthAvoid-v1")
    env.reset(seed=0, options={"course": open_course(boxes=np.array([[4.0, 0.0, 0.15, 5.0]]))})
    for _ in range(60):
        _, reward, terminated, truncated, info = env.step(np.array([1.0, 0.0]))
        if terminated or truncated:
            break
    assert terminated and info["collision"] and not info["is_success"]
    assert info["reward_terms"]["clearance"] == -200.0
    assert 3.0 < info["position"][0] < 4.0
    assert info["hit"] == "wall"


@pytest.mark.parametrize("obstacles, kind", [
    ({"trees": np.array([[4.0, 0.0, 0.4]])}, "tree"),
    ({"boxes": np.array([[4.0, 0.0, 0.5, 0.5]])}, "box"),
    ({"movers": np.array([[4.0, 0.0, 0.3, 0.0, 0.0]])}, "mover"),  # a mover standing still on the axis
])
def test_a_collision_names_what_it_hit(obstacles, kind):
    env = gym.make("QuadDepthAvoid-v1")
    _, info = env.reset(seed=0, options={"course": open_course(width=10.0, **obstacles)})
    assert info["hit"] == ""
    for _ in range(60):
        *_, terminated, truncated, info = env.step(np.array([1.0, 0.0]))
        if terminated or truncated:
            break
    assert info["collision"] and info["hit"] == kind


def test_nearest_obstacle_by_hand():
    course = Course(level=4, goal=np.array([20.0, 0.0]), width=12.0,
                    trees=np.array([[5.0, 0.0, 0.5]]),
                    boxes=np.array([[10.0, 3.0, 0.15, 2.0], [10.0, -3.0, 1.0, 1.0]]),
                    movers=np.array([[15.0, 0.0, 0.3, 1.0, 0.0]]))
    assert nearest_obstacle(course, [5.0, 2.0]) == ("tree", pytest.approx(1.5))
    assert nearest_obstacle(course, [10.0, 0.5]) == ("wall", pytest.approx(0.5))  # 3 - 2 - 0.5
    assert nearest_obstacle(course, [12.0, -3.0]) == ("box", pytest.approx(1.0))
    assert nearest_obstacle(course, [11.5, -2.5]) == ("box", pytest.approx(np.hypot(0.5, 0.0)))
    assert nearest_obstacle(course, [10.0, -3.2])[1] == pytest.approx(-0.8)  # inside: minus the depth
    assert nearest_obstacle(course, [15.0, 2.0], t=2.0) == ("mover", pytest.approx(-0.3))  # moved to y = 2
    assert nearest_obstacle(open_course(), [0.0, 0.0]) == ("", np.inf)


def test_reaching_the_goal_succeeds():
    env = gym.make("QuadDepthAvoid-v1")
    env.reset(seed=0, options={"course": open_course(goal=np.array([5.0, 0.0]), width=10.0)})
    for _ in range(100):
        _, reward, terminated, truncated, info = env.step(np.array([0.0, 0.0]))
        if terminated or truncated:
            break
    assert terminated and info["is_success"] and not info["collision"] and info["hit"] == ""
    assert info["reward_terms"]["goal"] == 200.0 and reward > 190.0
    assert info["path_length"] == pytest.approx(5.0 - 1.0, abs=0.3)


def test_leaving_the_corridor_is_out_of_bounds():
    env = gym.make("QuadDepthAvoid-v1")
    env.reset(seed=0, options={"course": open_course(width=4.0, start_yaw=math.pi / 2)})
    for _ in range(60):
        *_, terminated, truncated, info = env.step(np.array([1.0, 0.0]))
        if terminated or truncated:
            break
    assert terminated and info["out_of_bounds"] and not info["collision"]
    assert info["reward_terms"]["clearance"] == -200.0


def test_time_out_truncates_with_penalty():
    env = gym.make("QuadDepthAvoid-v1", max_steps=5)
    env.reset(seed=0, options={"course": open_course()})
    for _ in range(5):
        *_, terminated, truncated, info = env.step(np.array([-1.0, 0.0]))
    assert truncated and not terminated and info["timeout"]
    assert info["reward_terms"]["step"] == -201.0


def test_higher_levels_are_measurably_harder():
    seeds = range(12)
    stats = {k: [course_difficulty(generate_course(np.random.default_rng(s), k)) for s in seeds] for k in LEVELS}
    mean = {k: {m: np.mean([d[m] for d in v]) for m in v[0]} for k, v in stats.items()}
    for lo, hi in zip(list(LEVELS)[:-1], list(LEVELS)[1:]):
        assert mean[hi]["occupancy"] > mean[lo]["occupancy"]
        assert mean[hi]["obstacles"] > mean[lo]["obstacles"]
        assert mean[hi]["blocked_lines"] >= mean[lo]["blocked_lines"]
        assert mean[hi]["goal_distance"] >= mean[lo]["goal_distance"]
    assert mean[4]["blocked_lines"] > 2 * mean[1]["blocked_lines"]


def test_courses_keep_their_gaps_and_clear_start():
    for level in LEVELS:
        lv = LEVELS[level]
        for seed in range(5):
            c = generate_course(np.random.default_rng(seed), level)
            assert c.level == level and c.goal[0] == lv.goal_distance
            centres = c.trees[:, :2]
            gaps = np.linalg.norm(centres[:, None] - centres[None], axis=2) - c.trees[:, 2][:, None] - c.trees[:, 2]
            np.fill_diagonal(gaps, np.inf)
            assert (gaps >= lv.min_gap - 1e-9).all()
            assert (np.linalg.norm(centres, axis=1) - c.trees[:, 2] >= 1.5).all()
            assert len(c.movers) == lv.movers


def test_early_movers_curriculum_adds_movers_below_the_top_level_only():
    early = LEVEL_SETS["early_movers"]
    assert early[4] == LEVELS[4] and early[1] == LEVELS[1]
    for level, n in ((2, 1), (3, 2)):
        assert early[level].movers == n and early[level].mover_speed == LEVELS[4].mover_speed
    for level in LEVELS:
        for seed in range(4):
            std = generate_course(np.random.default_rng(seed), level)
            alt = generate_course(np.random.default_rng(seed), level, "early_movers")
            assert alt.levels == "early_movers" and std.levels == "standard"
            # same static world from the same seed; only the movers differ
            for part in ("goal", "trees", "boxes"):
                np.testing.assert_array_equal(getattr(alt, part), getattr(std, part))
            assert len(alt.movers) == early[level].movers
            if level in (1, 4):
                np.testing.assert_array_equal(alt.movers, std.movers)
            else:
                assert np.all(np.abs(alt.movers[:, 3]) == LEVELS[4].mover_speed)
            assert course_difficulty(alt)["obstacles"] == course_difficulty(std)["obstacles"] + len(alt.movers) - len(
                std.movers)
    env = gym.make("QuadDepthAvoid-v1", levels="early_movers", level=3)
    env.reset(seed=0)
    assert len(env.unwrapped.course.movers) == 2 and env.unwrapped.course.levels == "early_movers"
    env.close()
    with pytest.raises(ValueError, match="levels"):
        gym.make("QuadDepthAvoid-v1", levels="paper")
    with pytest.raises(ValueError, match="levels='paper'"):
        generate_course(np.random.default_rng(0), 2, "paper")
    with pytest.raises(ValueError, match="level=0"):
        level_params(0, "early_movers")


def test_movers_bounce_inside_the_corridor():
    c = Course(level=4, goal=np.array([18.0, 0.0]), width=12.0, movers=np.array([[5.0, 0.0, 0.3, 0.5, 0.0]]))
    ys = np.array([c.mover_positions(t)[0, 1] for t in np.linspace(0, 60, 601)])
    assert ys.max() <= 6.0 - 0.3 + 1e-9 and ys.min() >= -6.0 + 0.3 - 1e-9
    assert np.abs(np.diff(ys)).max() <= 0.5 * 0.1 + 1e-9  # moves at its speed, no jumps
    times = np.linspace(0, 60, 601)
    batched = c.mover_positions(times[:, None])  # (T, K, 2) in one call
    assert batched.shape == (601, 1, 2)
    np.testing.assert_allclose(batched[:, 0, 1], ys)
    np.testing.assert_allclose(batched[:, 0, 0], 5.0)


def test_images_show_the_movers_where_the_next_step_meets_them():
    """After reset and after every step, the mover bodies (what the camera draws) stand at the
    course's positions at info["time"], the start of the next control period."""
    import pybullet as p

    env = gym.make("QuadDepthAvoid-v1", level=4, info_movers=3)
    _, info = env.reset(seed=3)
    base = env.unwrapped
    for _ in range(6):
        drawn = np.array([p.getBasePositionAndOrientation(b, physicsClientId=base._client)[0][:2]
                          for b in base._movers])
        np.testing.assert_allclose(drawn, base.course.mover_positions(info["time"]), atol=1e-9)
        *_, info = env.step(np.array([0.0, 0.0]))
    assert info["time"] == pytest.approx(0.6)


def test_the_camera_sees_an_obstacle_just_ahead_of_the_body():
    """A box face 0.22 m ahead of the body centre (3 cm before contact, 2 cm before the camera)
    reads as near, not as open space behind the near plane."""
    env = gym.make("QuadDepthAvoid-v1", depth_dtype="float32")
    face = CAMERA_OFFSET + 0.02
    obs, info = env.reset(seed=0, options={"course": open_course(boxes=np.array([[face + 0.15, 0.0, 0.15, 2.0]]))})
    center = obs["depth"][0, 38:46, 38:46] * env.unwrapped.config.max_depth
    assert center.max() < 0.05 and info["min_depth"] < 0.05


def test_level_api():
    env = gym.make("QuadDepthAvoid-v1", level=3)
    _, info = env.reset(seed=0)
    assert info["level"] == 3 and env.unwrapped.course.level == 3
    env.unwrapped.set_level(4)
    _, info = env.reset(seed=1)
    assert info["level"] == 4 and len(env.unwrapped.course.movers) == LEVELS[4].movers
    assert env.unwrapped.config.level == 4  # the config shows the effective level
    _, info = env.reset(seed=2, options={"level": 2})
    assert info["level"] == 2 and env.unwrapped.config.level == 2
    *_, info = env.step(env.action_space.sample())
    assert info["level"] == 2
    with pytest.raises(ValueError, match="level"):
        env.unwrapped.set_level(5)
    with pytest.raises(ValueError, match="level=True"):
        env.unwrapped.set_level(True)
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"levle": 2})


def test_movers_are_optional_and_the_rest_of_the_course_stays():
    with_movers = gym.make("QuadDepthAvoid-v1", level=4)
    without = gym.make("QuadDepthAvoid-v1", level=4, movers=False)
    a, b = with_movers.unwrapped, without.unwrapped
    for seed in (0, 1):
        with_movers.reset(seed=seed)
        without.reset(seed=seed)
        assert len(a.course.movers) == LEVELS[4].movers and len(b.course.movers) == 0
        np.testing.assert_array_equal(a.course.trees, b.course.trees)
        np.testing.assert_array_equal(a.course.boxes, b.course.boxes)
        assert a._yaw0 == b._yaw0  # the same start
    for _ in range(30):
        *_, info = without.step(np.array([1.0, 0.0], np.float32))
        assert info["hit"] != "mover"


@pytest.mark.parametrize("kwargs, key", [
    ({"level": 0}, "level"), ({"level": 5}, "level"), ({"image_size": 8}, "image_size"),
    ({"controller_rate": 7.0}, "controller_rate"), ({"control_period": 0.011}, "control_period"),
    ({"depth_dtype": "int16"}, "depth_dtype"), ({"speed_range": (0.3, 0.1)}, "speed_range"),
    ({"clearance_window": 100}, "clearance_window"), ({"fov": float("nan")}, "fov"), ({"levle": 1}, "levle"),
    ({"altitude": 5.0}, "altitude"),  # above the controller's band: out of bounds at the first step
    ({"flip_tilt": 0.2}, "flip_tilt"),  # below max_tilt: every commanded tilt a flip
    ({"goal_radius": 9.0}, "goal_radius"),  # level 1's goal is 8 m away: success at the first step
    ({"near": 20.0}, "near"), ({"movers": "no"}, "movers"),
])
def test_bad_config_names_the_key(kwargs, key):
    with pytest.raises(ValueError, match=key):
        gym.make("QuadDepthAvoid-v1", **kwargs)


def test_every_config_key_rejects_a_wrong_type_by_name():
    import dataclasses

    for f in dataclasses.fields(QuadConfig):
        wrong = 3 if isinstance(f.default, str) else "x"
        with pytest.raises(ValueError, match=f"^{f.name}="):
            QuadConfig(**{f.name: wrong})


def test_bad_actions_raise():
    env = gym.make("QuadDepthAvoid-v1").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0.0]))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))


def test_spaces_layout_and_dtypes():
    env = gym.make("QuadDepthAvoid-v1", depth_dtype="float32", climb_action=True)
    obs, _ = env.reset(seed=0)
    assert env.action_space.shape == (3,)
    assert obs["state"].shape == (len(state_layout(env.unwrapped.config)),) == (18,)
    assert obs["depth"].dtype == np.float32 and obs["depth"].shape == (1, 84, 84)
    assert 0.0 <= obs["depth"].min() and obs["depth"].max() <= 1.0
    assert env.observation_space.contains(obs)
    default = gym.make("QuadDepthAvoid-v1")
    assert default.observation_space["depth"].dtype == np.uint8 and default.observation_space["state"].shape == (17,)


def test_observe_time_appends_the_budget_left():
    env = gym.make("QuadDepthAvoid-v1", observe_time=True, max_steps=4)
    assert env.observation_space["state"].shape == (18,)
    assert env.unwrapped.state_layout[-1] == "time_left"
    obs, _ = env.reset(seed=0, options={"course": open_course(goal=np.array([20.0, 0.0]), width=30.0)})
    left = [obs["state"][-1]]
    truncated = False
    while not truncated:
        obs, _, terminated, truncated, info = env.step(np.zeros(2))
        assert not terminated
        left.append(obs["state"][-1])
    assert left == pytest.approx([1.0, 0.75, 0.5, 0.25, 0.0]) and info["timeout"]
    assert "time_left" not in state_layout(gym.make("QuadDepthAvoid-v1").unwrapped.config)


def test_observe_movers_gives_the_nearest_movers_in_the_yaw_frame():
    env = gym.make("QuadDepthAvoid-v1", observe_movers=2, observe_time=True)
    assert env.observation_space["state"].shape == (17 + 1 + 10,)
    layout = env.unwrapped.state_layout
    assert layout[17] == "time_left" and layout[18:23] == ["mover0_present", "mover0_x", "mover0_y", "mover0_vx",
                                                            "mover0_vy"]
    # a far mover at x 8 m moving +y at 0.5 m/s and a near one at x 3 m, y 1 m, moving -y;
    # corridor 30 m wide, so neither bounces within the check
    course = open_course(width=30.0, start_yaw=math.pi / 2,
                         movers=np.array([[8.0, 0.0, 0.3, 0.5, 0.0], [3.0, 1.0, 0.3, -0.5, 0.0]]))
    obs, _ = env.reset(seed=0, options={"course": course})
    m = obs["state"][18:].reshape(2, 5)
    # heading +y: yaw frame x = world y, yaw frame y = -world x
    np.testing.assert_allclose(m[0], [1.0, 1.0 / 10, -3.0 / 10, -0.5, 0.0], atol=0.02)
    np.testing.assert_allclose(m[1], [1.0, 0.0, -8.0 / 10, 0.5, 0.0], atol=0.02)
    obs, *_ = env.step(np.array([-1.0, 0.0]))  # 0.1 s later the near mover is 5 cm lower in y
    assert obs["state"][18 + 1] == pytest.approx((1.0 - 0.05 - env.unwrapped._state[0][1]) / 10, abs=0.01)
    one = gym.make("QuadDepthAvoid-v1", observe_movers=2)
    obs, _ = one.reset(seed=0, options={"course": open_course(movers=np.array([[3.0, 0.0, 0.3, 0.5, 0.0]]))})
    np.testing.assert_array_equal(obs["state"][-5:], 0.0)  # a second slot with no mover reads all zeros
    assert obs["state"][-10] == 1.0
    obs, _ = one.reset(seed=0, options={"course": open_course()})
    np.testing.assert_array_equal(obs["state"][-10:], 0.0)
    with pytest.raises(ValueError, match="observe_movers"):
        gym.make("QuadDepthAvoid-v1", observe_movers=9)


def test_info_movers_lists_the_movers_along_the_course_in_the_yaw_frame():
    env = gym.make("QuadDepthAvoid-v1", info_movers=3)
    plain = gym.make("QuadDepthAvoid-v1")
    assert env.observation_space == plain.observation_space  # training signal only
    # listed along x, not by distance: the mover at x 14 m (out of the 10 m range) comes
    # after the one at x 3 m although it is given first; heading +x, so the yaw frame is the world's
    course = open_course(width=30.0, start_yaw=0.0,
                         movers=np.array([[14.0, 0.0, 0.3, 0.5, 0.0], [3.0, 1.0, 0.3, -0.5, 0.0]]))
    _, info = env.reset(seed=0, options={"course": course})
    pos = env.unwrapped._state[0]
    assert info["movers"].shape == (3, 5)
    np.testing.assert_allclose(info["movers"][0], [1.0, (3.0 - pos[0]) / 10, (1.0 - pos[1]) / 10, 0.0, -0.5],
                               atol=0.02)
    np.testing.assert_allclose(info["movers"][1], [0.0, 1.0, (0.0 - pos[1]) / 10, 0.0, 0.5], atol=0.02)  # x clipped
    np.testing.assert_array_equal(info["movers"][2], 0.0)  # no third mover
    _, _, _, _, info = env.step(np.array([-1.0, 0.0]))  # 0.1 s later the near mover is 5 cm lower in y
    pos = env.unwrapped._state[0]
    assert info["movers"][0, 2] == pytest.approx((1.0 - 0.05 - pos[1]) / 10, abs=0.01)
    assert "movers" not in plain.reset(seed=0)[1]
    with pytest.raises(ValueError, match="info_movers"):
        gym.make("QuadDepthAvoid-v1", info_movers=-1)


def test_goal_bearing_and_distance_in_state():
    env = gym.make("QuadDepthAvoid-v1")
    course = open_course(goal=np.array([5.0, 5.0]), width=30.0)
    obs, _ = env.reset(seed=0, options={"course": course})
    layout = env.unwrapped.state_layout
    assert obs["state"][layout.index("goal_bearing")] == pytest.approx(0.25, abs=1e-3)  # 45 deg left / pi
    assert obs["state"][layout.index("goal_distance")] == pytest.approx(math.hypot(5, 5) / 25.0, abs=1e-3)
    assert obs["state"][layout.index("qw")] == pytest.approx(1.0, abs=1e-3)


def test_depth_noise_dropout_and_jitter_change_the_image():
    course = open_course(boxes=np.array([[3.0, 0.0, 0.15, 5.0]]))
    clean, _ = gym.make("QuadDepthAvoid-v1", depth_dtype="float32").reset(seed=0, options={"course": course})
    noisy, _ = gym.make("QuadDepthAvoid-v1", depth_dtype="float32", depth_noise=0.05).reset(
        seed=0, options={"course": course})
    diff = (noisy["depth"] - clean["depth"])[0, 30:54, 30:54] * 10.0
    assert 0.03 < diff.std() < 0.07
    dropped, _ = gym.make("QuadDepthAvoid-v1", depth_dtype="float32", depth_dropout=0.5).reset(
        seed=0, options={"course": course})
    assert 0.4 < (dropped["depth"][0, 30:54, 30:54] == 1.0).mean() < 0.6
    jittered, info = gym.make("QuadDepthAvoid-v1", depth_dtype="float32", camera_jitter=5.0).reset(
        seed=0, options={"course": course})
    assert not np.array_equal(jittered["depth"], clean["depth"])


def test_reward_terms_on_constructed_cases():
    cfg = QuadConfig()
    base = dict(d_min=5.0, goal_distance_before=10.0, goal_distance=10.0, heading_error=0.0, success=False,
                crash=False, timeout=False)
    assert reward_terms(cfg, **base) == {"clearance": 0.0, "progress": 0.0, "goal": 0.0, "heading": 0.5,
                                         "step": -1.0, "mover": 0.0}
    assert reward_terms(cfg, **{**base, "d_min": 0.3})["clearance"] == pytest.approx(20.0 * (0.3 - 0.5))
    assert reward_terms(cfg, **{**base, "d_min": 0.5})["clearance"] == 0.0
    assert reward_terms(cfg, **{**base, "crash": True, "d_min": 0.01})["clearance"] == -200.0
    assert reward_terms(cfg, **{**base, "goal_distance": 9.5})["progress"] == pytest.approx(5.0)
    assert reward_terms(cfg, **{**base, "goal_distance": 10.2})["progress"] == pytest.approx(-2.0)
    assert reward_terms(cfg, **{**base, "success": True})["goal"] == 200.0
    assert reward_terms(cfg, **{**base, "heading_error": math.pi})["heading"] == pytest.approx(-0.5)
    assert reward_terms(cfg, **{**base, "timeout": True})["step"] == -201.0
    wide = QuadConfig(clearance_threshold=1.5, clearance_scale=5.0)  # experiment _n20_f4_mreg_clear
    assert reward_terms(wide, **{**base, "d_min": 1.2})["clearance"] == pytest.approx(5.0 * (1.2 - 1.5))
    assert reward_terms(wide, **{**base, "d_min": 1.6})["clearance"] == 0.0
    assert reward_terms(wide, **{**base, "crash": True, "d_min": 1.0})["clearance"] == -200.0
    assert reward_terms(cfg, **{**base, "mover_approach": 0.1})["mover"] == 0.0  # off by default
    movers = QuadConfig(mover_clearance_scale=10.0)  # experiment _n10_ln_mclear
    assert reward_terms(movers, **{**base, "mover_approach": 0.1})["mover"] == pytest.approx(10.0 * (0.1 - 0.5))
    assert reward_terms(movers, **{**base, "mover_approach": 0.5})["mover"] == 0.0
    assert reward_terms(movers, **base)["mover"] == 0.0  # no mover: d_cpa = inf
    assert reward_terms(movers, **{**base, "mover_approach": -0.2, "crash": True})["mover"] == 0.0


def test_mover_closest_approach_on_constructed_cases():
    # one mover of radius 0.3 at x = 5 crossing at vy = +0.5 m/s from y0 = -1 (corridor 12 m wide)
    course = Course(level=4, goal=np.array([10.0, 0.0]), width=12.0,
                    movers=np.array([[5.0, -1.0, 0.3, 0.5, 0.0]]))
    # standing still at (5, 0): the mover's edge is 0.7 m away now and reaches it after 2 s
    assert mover_closest_approach(course, (5.0, 0.0), (0.0, 0.0), 0.0, 0.0) == pytest.approx(0.7)
    assert mover_closest_approach(course, (5.0, 0.0), (0.0, 0.0), 0.0, 1.0) == pytest.approx(0.2)
    assert mover_closest_approach(course, (5.0, 0.0), (0.0, 0.0), 0.0, 2.0) == pytest.approx(-0.3)
    # flying at 2 m/s along y = 0 from x = 3: relative position (2 - 2t, -1 + 0.5t), closest at
    # t = 9 / 8.5 s, sqrt((2 - 2t)^2 + (0.5t - 1)^2) - 0.3 = 0.1851 m (0.05 s samples: within 1 mm)
    t = 9.0 / 8.5
    exact = math.hypot(2.0 - 2.0 * t, 0.5 * t - 1.0) - 0.3
    approach = mover_closest_approach(course, (3.0, 0.0), (2.0, 0.0), 0.0, 1.5, samples=31)
    assert approach == pytest.approx(exact, abs=1e-3)
    assert mover_closest_approach(course, (3.0, 0.0), (2.0, 0.0), 0.0, 0.5) > 0.9  # not yet within half a second
    # behind a receding mover the approach is now
    assert mover_closest_approach(course, (5.0, -2.0), (0.0, 0.0), 0.0, 1.5) == pytest.approx(0.7)
    assert mover_closest_approach(Course(level=1, goal=np.array([8.0, 0.0]), width=10.0), (0, 0), (1, 0), 0.0,
                                  1.0) == np.inf
    with pytest.raises(ValueError, match="horizon"):
        mover_closest_approach(course, (0, 0), (0, 0), 0.0, -1.0)
    with pytest.raises(ValueError, match="samples"):
        mover_closest_approach(course, (0, 0), (0, 0), 0.0, 1.0, samples=0)


def test_mover_clearance_term_in_the_env():
    """On level 4 the term is 0 when off, and costs a flight into a mover's path when on."""
    # a mover of radius 0.3 crossing the vehicle's line 1.2 m ahead, 0.6 m to its right
    ahead = Course(level=4, goal=np.array([18.0, 0.0]), width=12.0, start_yaw=0.0,
                   movers=np.array([[1.2, -0.6, 0.3, 0.5, 0.0]]))
    for scale, expect_cost in ((0.0, False), (10.0, True)):
        env = gym.make("QuadDepthAvoid-v1", level=4, mover_clearance_scale=scale)
        env.reset(seed=0, options={"course": ahead})
        costs = []
        for _ in range(5):
            _, _, term, trunc, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
            costs.append(info["reward_terms"]["mover"])
            if term or trunc:
                break
        env.close()
        assert (min(costs) < 0.0) == expect_cost, (scale, costs)


def test_mixer_and_rotations():
    m = mixer_matrix(0.15, 0.016)
    f = np.linalg.solve(m, [10.0, 0.0, 0.0, 0.0])
    assert np.allclose(f, 2.5)  # pure thrust: equal motors
    f = np.linalg.solve(m, [10.0, 0.1, 0.0, 0.0])  # positive roll torque: left motors (y > 0) push harder
    assert f[0] > f[3] and f[1] > f[2]
    q = (0.0, 0.0, math.sin(0.4), math.cos(0.4))  # yaw 0.8 rad
    R = np.array(quat_to_matrix(q)).reshape(3, 3)
    assert np.allclose(R @ [1, 0, 0], [math.cos(0.8), math.sin(0.8), 0.0])
    assert quat_to_euler(q) == pytest.approx((0.0, 0.0, 0.8))
    assert np.allclose(Quadrotor.body_vector(q, R @ [1.0, 2.0, 3.0]), [1.0, 2.0, 3.0])


def test_world_builds_one_body_per_obstacle():
    import pybullet as p

    client = p.connect(p.DIRECT)
    try:
        course = generate_course(np.random.default_rng(0), 4)
        movers = build_world(client, course)
        assert len(movers) == len(course.movers)
        assert p.getNumBodies(physicsClientId=client) == 1 + len(course.trees) + len(course.boxes) + len(movers)
    finally:
        p.disconnect(client)


def test_render_shows_chase_view_and_depth():
    env = gym.make("QuadDepthAvoid-v1", render_mode="rgb_array", level=2)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 320 + 240, 3) and frame.dtype == np.uint8
    assert frame[:, :320].std() > 0 and frame[:, 320:].std() > 0
    grey = depth_to_rgb(np.array([[0.0, 10.0]]), 10.0, 4)
    assert grey.shape == (4, 4, 3) and grey[0, 0, 0] == 0 and grey[0, -1, 0] == 255


def test_sb3_ppo_multi_input_runs():
    from stable_baselines3 import PPO

    env = gym.make("QuadDepthAvoid-v1")
    model = PPO("MultiInputPolicy", env, n_steps=256, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(3072)  # "a few thousand steps" (issue 5)
    assert model.num_timesteps >= 3072
    action, _ = model.predict(env.reset(seed=1)[0], deterministic=True)
    assert env.action_space.contains(action)


def test_depth_frames_stack_the_last_images_oldest_first():
    import pickle

    from gymnasium.utils.env_checker import check_env

    course = open_course(width=10.0, boxes=np.array([[5.0, 0.0, 0.15, 5.0]]))
    single, stacked = gym.make("QuadDepthAvoid-v1"), gym.make("QuadDepthAvoid-v1", depth_frames=3)
    assert stacked.observation_space["depth"].shape == (3, 84, 84)
    one, _ = single.reset(seed=0, options={"course": course})
    obs, _ = stacked.reset(seed=0, options={"course": course})
    assert obs in stacked.observation_space and all(np.array_equal(obs["depth"][k], one["depth"][0]) for k in range(3))
    frames = [one["depth"][0]]
    for _ in range(4):  # toward the wall: each image reads it closer
        frames.append(single.step(np.array([1.0, 0.0]))[0]["depth"][0])
        obs = stacked.step(np.array([1.0, 0.0]))[0]
    np.testing.assert_array_equal(obs["depth"], np.stack(frames[-3:]))
    upper = obs["depth"][:, 20, 42].astype(int)  # above the horizon: the wall, not the ground
    assert upper[0] > upper[1] > upper[2]
    clone = pickle.loads(pickle.dumps(stacked))
    a = np.array([0.5, 0.2])
    np.testing.assert_array_equal(stacked.step(a)[0]["depth"], clone.step(a)[0]["depth"])
    check_env(gym.make("QuadDepthAvoid-v1", depth_frames=2).unwrapped, skip_render_check=True)
    with pytest.raises(ValueError, match="depth_frames"):
        gym.make("QuadDepthAvoid-v1", depth_frames=0)
