"""GravityFromImage-v0: labels, images, flight sensors, dataset tool (spec/attitude.md)."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from scipy.spatial.transform import Rotation

import navzoo  # noqa: F401
from navzoo.core.pinhole import pixel_rays
from navzoo.core.rotations import attitude_from_gravity, euler_to_matrix, gravity_from_attitude
from navzoo.envs.gravity.config import GravityConfig
from navzoo.envs.gravity.dataset import episode_seed, load_dataset, write_dataset
from navzoo.envs.gravity.env import GravityFromImageEnv, angle_between_deg
from navzoo.envs.gravity.render import horizon_line
from navzoo.envs.gravity.route import plan_flight, square_route
from navzoo.envs.gravity.scene import generate_town, street_pose_sampler
from navzoo.zoo.cli import main as cli_main

FLIGHT = dict(mode="flight", flight_duration=3.0)


@pytest.mark.parametrize("kwargs, key", [
    ({"mode": "orbit"}, "mode"),
    ({"image_size": 8}, "image_size"),
    ({"route_blocks": 3, "blocks": 4}, "route_blocks"),
    ({"camera_rate": 30.0}, "camera_rate"),
    ({"altitude_range": (3.0, 2.0)}, "altitude_range"),
    ({"colour": 1}, "colour"),
])
def test_bad_config_names_the_key(kwargs, key):
    with pytest.raises(ValueError, match=key):
        gym.make("GravityFromImage-v0", **kwargs)


def test_static_labels_match_the_pose():
    env = GravityFromImageEnv()
    _, info = env.reset(seed=0)
    for _ in range(20):
        g = info["gravity"]
        np.testing.assert_allclose(g, gravity_from_attitude(info["roll"], info["pitch"]), atol=1e-12)
        assert abs(info["roll"]) <= np.radians(30) and abs(info["pitch"]) <= np.radians(30)
        assert 2.0 <= info["position"][2] <= 3.0
        _, _, _, _, info = env.step(np.zeros(3, np.float32) + [0, 0, -1])


def _sky_elevations(image: np.ndarray, sky: np.ndarray, gravity: np.ndarray, fov: float) -> np.ndarray:
    """Elevation (deg) above the horizon of ``gravity`` of every sky-coloured pixel's ray."""
    rays = pixel_rays(image.shape[0], image.shape[1], fov)
    rays /= np.linalg.norm(rays, axis=-1, keepdims=True)
    is_sky = np.all(image == sky, axis=-1)
    assert is_sky.sum() > 20, "the test pose must see some sky"
    return np.degrees(np.arcsin(-(rays[is_sky] @ gravity)))


def _horizon_fits(elevations: np.ndarray) -> bool:
    """Sky only above the horizon (< 1 % below, by at most a pixel) and reaching down to it."""
    return bool((elevations < -1.0).mean() < 0.01 and elevations.min() < 2.5)


@pytest.mark.parametrize("roll_deg, pitch_deg", [(20, 0), (-20, 0), (0, 15), (0, -15), (15, -10)])
def test_image_rolls_and_pitches_with_the_label(roll_deg, pitch_deg):
    # the sky's lower edge is the horizon implied by the label; a sign error in roll or pitch
    # moves the horizon off it. Pose: on a street at the edge of town, looking out of town.
    env = GravityFromImageEnv(image_size=48)
    pitch = env.config.block_pitch
    r, p = np.radians(roll_deg), np.radians(pitch_deg)
    obs, info = env.reset(seed=1, options={"pose": {"position": (0.5 * pitch, 2 * pitch, 2.5), "roll": r,
                                                    "pitch": p, "yaw": np.pi}})
    np.testing.assert_allclose(info["gravity"], gravity_from_attitude(r, p))
    assert _horizon_fits(_sky_elevations(obs, env.town.sky, info["gravity"], env.config.fov))
    wrong = gravity_from_attitude(-r, -p)  # the label with the signs flipped
    assert not _horizon_fits(_sky_elevations(obs, env.town.sky, wrong, env.config.fov))


def test_reward_is_minus_the_angle_error_of_the_previous_label():
    env = GravityFromImageEnv(max_steps=5)
    _, info = env.reset(seed=2)
    _, reward, _, _, info2 = env.step(info["gravity"].astype(np.float32))
    assert reward == pytest.approx(0.0, abs=1e-3) and info2["is_success"]
    _, reward, _, _, info3 = env.step(np.array([0, 0, 1.0], np.float32))  # pointing up
    assert reward == pytest.approx(-angle_between_deg([0, 0, 1], info2["gravity"]))
    assert reward < -90 and not info3["is_success"]
    for _ in range(2):
        _, _, terminated, truncated, _ = env.step(np.array([0, 0, -1.0], np.float32))
        assert not truncated
    _, _, terminated, truncated, _ = env.step(np.array([0, 0, -1.0], np.float32))
    assert truncated and not terminated  # 5 poses, then the time limit
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.nan, 0, 0], np.float32))


def test_towns_and_poses_vary_by_seed_and_stay_on_streets():
    cfg = GravityConfig()
    a, b = generate_town(np.random.default_rng(0), cfg), generate_town(np.random.default_rng(1), cfg)
    assert not np.array_equal(a.buildings, b.buildings)
    yaws = a.buildings[:, 2]
    assert np.any(yaws != 0) and np.any(yaws == 0)  # walls face several directions
    rng = np.random.default_rng(0)
    for _ in range(200):
        x, y = street_pose_sampler(a, rng)
        offset = np.minimum(np.abs(x - np.round(x / a.pitch) * a.pitch), np.abs(y - np.round(y / a.pitch) * a.pitch))
        assert offset <= a.street_width / 2  # on a street, never inside a block
        # and outside every building footprint (axis-aligned bound of the turned box)
        bx, by, _, hx, hy = a.buildings[:, :5].T
        assert not np.any((np.abs(x - bx) < hx) & (np.abs(y - by) < hy))


def test_horizon_of_a_level_camera_is_the_middle_row():
    (u0, v0), (u1, v1) = horizon_line(gravity_from_attitude(0.0, 0.0), 64, 70.0)
    assert v0 == pytest.approx(31.5) and v1 == pytest.approx(31.5)  # pixel-index centre (size - 1) / 2
    (_, v0), (_, v1) = horizon_line(gravity_from_attitude(0.0, np.radians(10)), 64, 70.0)
    assert v0 < 31.5 and v1 < 31.5  # nose down: the horizon moves up the image


def test_flight_passes_check_env():
    env = gym.make("GravityFromImage-v0", **FLIGHT)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)


def test_flight_route_is_consistent():
    cfg = GravityConfig(mode="flight", flight_duration=60.0)
    fl = plan_flight(cfg, np.random.default_rng(0), cfg.block_pitch)
    assert len(fl) == 6000
    # integrating the body rates reproduces the attitude exactly
    R = Rotation.from_matrix(fl.rotation[0])
    for k in range(len(fl) - 1):
        R = R * Rotation.from_rotvec(fl.omega[k] * fl.dt)
    np.testing.assert_allclose(R.as_matrix(), fl.rotation[-1], atol=1e-9)
    # specific force: about g at the start (taking off), and R^T (a - g) everywhere
    assert np.linalg.norm(fl.specific_force[0]) == pytest.approx(9.81, abs=0.2)
    world = np.einsum("nij,nj->ni", fl.rotation, fl.specific_force)
    np.testing.assert_allclose(world, fl.acceleration + [0, 0, 9.81], atol=1e-9)
    # the vehicle tilts with its manoeuvres, so the accelerometer is not a gravity sensor
    acc_roll, acc_pitch = attitude_from_gravity(-fl.specific_force)
    assert np.degrees(np.abs(acc_roll - fl.roll)).mean() > 1.0
    assert np.degrees(np.abs(fl.roll)).max() > 5 and np.degrees(np.abs(fl.roll)).max() < 45
    # it flies the streets: the route's square is on street centre lines
    speed = np.linalg.norm(fl.velocity, axis=1)
    assert speed.max() == pytest.approx(cfg.cruise_speed, rel=0.05)
    route = square_route(cfg.block_pitch, cfg.route_blocks * cfg.block_pitch, cfg.corner_radius)
    assert route[:, 0].min() == pytest.approx(cfg.block_pitch)
    assert route[:, 0].max() == pytest.approx(cfg.block_pitch * (1 + cfg.route_blocks))


def test_flight_sensors():
    env = GravityFromImageEnv(mode="flight", flight_duration=2.0, camera_rate=10.0, lidar_rate=5.0)
    obs, info = env.reset(seed=3)
    gyro_err, acc_err, image_new, lidar_new = [], [], [], []
    for _ in range(150):
        obs, _, _, truncated, info = env.step(info["gravity"].astype(np.float32))
        gyro_err.append(obs["imu"][:3] - info["omega"])
        acc_err.append(obs["imu"][3:] - info["specific_force"])
        image_new.append(obs["image_new"])
        lidar_new.append(obs["lidar_new"])
        if obs["lidar_new"]:
            pts = obs["lidar"][np.linalg.norm(obs["lidar"], axis=1) > 0].astype(float)
            world = pts @ env._rotation.T + info["position"]
            ground = world[:, 2] < 0.3
            assert ground.mean() > 0.3  # the lower channels see the road, at z = 0
            assert np.abs(world[ground, 2]).mean() < 0.05
            assert (world[:, 2] > 0.5).mean() > 0.05  # and the upper ones see walls
    assert np.std(gyro_err) == pytest.approx(0.1, rel=0.15)
    assert np.std(acc_err) == pytest.approx(0.1, rel=0.15)
    assert np.flatnonzero(image_new).tolist() == list(range(9, 150, 10))
    assert np.flatnonzero(lidar_new).tolist() == list(range(19, 150, 20))


def test_dataset_is_deterministic_and_seeds_are_disjoint(tmp_path):
    a = write_dataset(str(tmp_path / "a"), 30, seed=0, shard_size=16, frames_per_town=10, progress=False,
                      image_size=32)
    assert a["shards"] == ["shard_00000.npz", "shard_00001.npz"]
    write_dataset(str(tmp_path / "b"), 30, seed=0, shard_size=16, frames_per_town=10, progress=False, image_size=32)
    da, db = load_dataset(str(tmp_path / "a")), load_dataset(str(tmp_path / "b"))
    assert da["images"].shape == (30, 32, 32, 3) and da["images"].dtype == np.uint8
    for k in da:
        np.testing.assert_array_equal(da[k], db[k])
    np.testing.assert_allclose(da["gravity"], gravity_from_attitude(da["roll"], da["pitch"]), atol=1e-6)
    assert {episode_seed(0, j) for j in range(1000)}.isdisjoint({episode_seed(2, j) for j in range(1000)})
    with pytest.raises(ValueError, match="n=0"):
        write_dataset(str(tmp_path / "c"), 0, seed=0)


def test_dataset_command(tmp_path, capsys):
    assert cli_main(["dataset", "gravity", "--n", "5", "--seed", "2", "--out", str(tmp_path),
                     "--image-size", "24"]) == 0
    assert "wrote 5 frames" in capsys.readouterr().out
    assert load_dataset(str(tmp_path))["images"].shape == (5, 24, 24, 3)


def test_lidar_pattern_and_a_wall_at_a_known_distance():
    import pybullet as p

    from navzoo.envs.gravity.lidar import lidar_directions, lidar_scan

    cfg = GravityConfig(mode="flight", lidar_channels=16, lidar_azimuth_step=5.0, lidar_noise=0.0)
    d = lidar_directions(cfg)
    assert d.shape == (16 * 72, 3) == (cfg.lidar_rays, 3)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0)
    elevation = np.degrees(np.arcsin(d[:, 2]))
    assert elevation.min() == pytest.approx(-30.0) and elevation.max() == pytest.approx(10.0)
    client = p.connect(p.DIRECT)
    try:  # a wall 5 m ahead (its face at x = 5), nothing else
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.1, 20, 20], physicsClientId=client)
        p.createMultiBody(0, col, -1, [5.1, 0, 0], physicsClientId=client)
        pts, hits = lidar_scan(client, [0, 0, 0], np.eye(3), d, 40.0, 0.0, np.random.default_rng(0))
        ahead = hits & (d[:, 0] > 0.9)
        assert ahead.any() and not hits[d[:, 0] < -0.1].any()  # nothing behind the sensor
        np.testing.assert_allclose(pts[ahead, 0], 5.0, atol=1e-3)
        assert np.all(pts[~hits] == 0)
        # a rolled sensor returns the same wall in its own (body) frame
        R = euler_to_matrix(np.radians(20), 0.0, 0.0)
        pts2, hits2 = lidar_scan(client, [0, 0, 0], R, d, 40.0, 0.0, np.random.default_rng(0))
        world = pts2[hits2] @ R.T
        np.testing.assert_allclose(world[world[:, 0] > 1, 0], 5.0, atol=1e-3)
    finally:
        p.disconnect(client)


def test_the_docstring_has_gymnasium_sections():
    for name in ["Description", "Action Space", "Observation Space", "Rewards", "Starting State", "Episode End",
                 "Arguments", "Version History"]:
        assert f"## {name}" in GravityFromImageEnv.__doc__


@pytest.mark.parametrize("env_id", ["GravityFromImage-v0", "QuadDepthAvoid-v1", "DynamicObstacleNav-v0"])
def test_every_env_rejects_an_unknown_render_mode_by_name(env_id):
    cls = gym.spec(env_id).entry_point
    module, _, name = cls.partition(":")
    import importlib

    env_cls = getattr(importlib.import_module(module), name)
    with pytest.raises(ValueError, match="render_mode='human'"):
        env_cls(render_mode="human")


@pytest.mark.parametrize("env_id, key, value", [
    ("GravityFromImage-v0", "lidar_vertical_fov", (10.0, -30.0)),
    ("QuadDepthAvoid-v1", "speed_range", (0.2, 0.1)),
    ("DynamicObstacleNav-v0", "obstacle_radius", (0.5, 0.2)),
])
def test_reversed_ranges_name_the_key(env_id, key, value):
    with pytest.raises(ValueError, match=rf"{key}=.*low <= high"):
        gym.make(env_id, **{key: value})
