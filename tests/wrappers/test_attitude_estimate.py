"""AttitudeEstimate against its documented construction, on a short flight (1 s at 50 Hz).

The wrapper must equal an ``AttitudeFusion`` built by hand from the module docstring: the sources
and keywords given, the IMU noise of the env's config, ``dt = 1 / imu_rate``, a start from the first
accelerometer reading with a 5 deg standard deviation, fed the gyro and accelerometer every sample,
the camera frame only when ``image_new`` and the LiDAR sweep only when ``lidar_new``. The noise
values differ from AttitudeFusion's defaults so that dropping them shows.
"""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)
from navzoo.core.rotations import attitude_from_gravity
from navzoo.estimators.attitude.fusion import AttitudeFusion
from navzoo.estimators.attitude.gravity_net import GravityNet, load_checkpoint, save_checkpoint
from navzoo.wrappers import AttitudeEstimate

FLIGHT = dict(mode="flight", flight_duration=1.0, image_size=32, imu_rate=50.0, camera_rate=10.0, lidar_rate=10.0,
              blocks=3, route_blocks=1, gyro_noise=0.05, accel_noise=0.3)
LEVEL = np.array([0.0, 0.0, -1.0], np.float32)
STEPS = 30


class Recorder(gym.Wrapper):
    """Keeps every raw observation the wrapper below AttitudeEstimate sees."""

    def __init__(self, env):
        super().__init__(env)
        self.raw = []

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.raw = [obs]
        return obs, info

    def step(self, action):
        out = self.env.step(action)
        self.raw.append(out[0])
        return out


def fly(sources, checkpoint=None, **fusion_kwargs):
    rec = Recorder(gym.make("GravityFromImage-v0", **FLIGHT))
    env = AttitudeEstimate(rec, sources=sources, checkpoint=checkpoint, **fusion_kwargs)
    obs, info = env.reset(seed=0)
    out = [(obs, info)]
    for _ in range(STEPS):
        obs, _, _, truncated, info = env.step(LEVEL)
        out.append((obs, info))
        assert not truncated
    return env, rec.raw, out


def by_hand(raw, sources, cnn=None, cnn_extra=None, **fusion_kwargs):
    """The documented estimate of every sample: (roll, pitch, var_roll, var_pitch)."""
    cfg = FLIGHT
    roll0, pitch0 = attitude_from_gravity(-np.asarray(raw[0]["imu"][3:], dtype=float))
    fusion = AttitudeFusion(sources, cnn=cnn, cnn_extra=cnn_extra or {}, roll0=float(roll0), pitch0=float(pitch0),
                            init_std_deg=5.0, gyro_noise=cfg["gyro_noise"], accel_noise=cfg["accel_noise"],
                            **fusion_kwargs)
    rows = []
    for obs in raw:
        imu = np.asarray(obs["imu"], dtype=float)
        fusion.step(imu[:3], 1.0 / cfg["imu_rate"], accel=imu[3:], image=obs["image"] if obs["image_new"] else None,
                    points=obs["lidar"] if obs["lidar_new"] else None)
        rows.append((fusion.roll, fusion.pitch, *fusion.variance))
    return np.array(rows), fusion


@pytest.fixture(scope="module", autouse=True)
def one_torch_thread():
    """The CNN runs on one thread here: torch's thread pool deadlocks in a forked child (mutmut forks one per
    mutant), and a net this small gains nothing from threads."""
    import torch

    old = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(old)


@pytest.fixture
def imu_flight():  # per test: mutmut maps each mutant to the tests that run the wrapper's code
    return fly(("acc", "dgsphere"), dgsphere_sigma_deg=2.0)


@pytest.fixture(scope="module")
def cnn_checkpoint(tmp_path_factory):
    import torch

    torch.manual_seed(0)
    path = tmp_path_factory.mktemp("cnn") / "tiny.pt"
    # not AttitudeFusion's defaults (cov_scale 1, no rejection), so that dropping them shows
    save_checkpoint(path, GravityNet(image_size=32, width=2, hidden=8).eval(), {"cov_scale": 4.0,
                                                                               "reject_threshold": 1e3})
    return path


def test_the_estimate_is_the_documented_fusion_of_the_sensor_stream(imu_flight):
    env, raw, out = imu_flight
    expected, fusion = by_hand(raw, ("acc", "dgsphere"), dgsphere_sigma_deg=2.0)
    got = np.array([o["attitude"] for o, _ in out])
    np.testing.assert_allclose(got, expected.astype(np.float32), rtol=0, atol=0)
    for (_, info), row in zip(out, expected):
        assert info["attitude_estimate"] == pytest.approx(tuple(row[:2]), abs=0)
    assert fusion.counts["dgsphere"][1] >= 3 and fusion.counts["acc"][1] >= STEPS  # both sources fused
    assert env.fusion.counts == fusion.counts


def test_the_camera_frames_reach_the_cnn_only_when_new(cnn_checkpoint):
    env, raw, out = fly(("cnn",), checkpoint=str(cnn_checkpoint))
    cnn, extra = load_checkpoint(cnn_checkpoint)
    expected, fusion = by_hand(raw, ("cnn",), cnn=cnn, cnn_extra=extra)
    np.testing.assert_allclose(np.array([o["attitude"] for o, _ in out]), expected.astype(np.float32), rtol=0,
                               atol=0)
    new_frames = sum(bool(o["image_new"]) for o in raw)
    assert 3 <= new_frames < len(raw) and fusion.counts["cnn"][0] == new_frames
    assert env.fusion.counts == fusion.counts


def test_the_observation_space_adds_the_attitude_box(imu_flight):
    env, _, out = imu_flight
    base = env.env.observation_space
    space = env.observation_space
    assert set(space.spaces) == {*base.spaces, "attitude"}
    for key in base.spaces:
        assert space[key] == base[key]
    box = space["attitude"]
    assert box.dtype == np.float32 and box.shape == (4,)
    np.testing.assert_array_equal(box.low, np.array([-np.pi, -np.pi / 2, 0, 0], np.float32))
    np.testing.assert_array_equal(box.high, np.array([np.pi, np.pi / 2, np.inf, np.inf], np.float32))
    for obs, _ in out:
        assert space.contains(obs) and obs["attitude"].dtype == np.float32


def test_misconfigurations_raise_their_messages(cnn_checkpoint):
    with pytest.raises(ValueError, match=r"^AttitudeEstimate needs GravityFromImage-v0 with mode='flight' "
                                         r"\(IMU, camera, LiDAR\)$"):
        AttitudeEstimate(gym.make("GravityFromImage-v0", image_size=32))
    with pytest.raises(ValueError, match=r"^AttitudeEstimate needs GravityFromImage-v0 with mode='flight'"):
        AttitudeEstimate(gym.make("Pendulum-v1"))
    flight = gym.make("GravityFromImage-v0", **FLIGHT)
    with pytest.raises(ValueError, match=r"^sources=\('acc', 'sonar'\) must be among \('acc', 'cnn', 'dgsphere'\)$"):
        AttitudeEstimate(flight, sources=["acc", "sonar"])
    with pytest.raises(ValueError, match=r"^sources includes 'cnn': pass checkpoint= a gravity-CNN file$"):
        AttitudeEstimate(flight, sources=("cnn", "acc"))
    # a checkpoint without the cnn source is loaded but not fused; no checkpoint is fine without it
    env = AttitudeEstimate(flight, sources=("acc",), checkpoint=str(cnn_checkpoint))
    assert env.cnn is not None and env.cnn_extra == {"cov_scale": 4.0, "reject_threshold": 1e3}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the attitude box is built in float32: no precision warning
        env = AttitudeEstimate(flight, sources=("acc",))
    assert env.fusion is None  # until the first reset
    assert env.cnn is None and env.cnn_extra == {} and env.sources == ("acc",)
    assert env.dt == pytest.approx(1.0 / 50.0)
