"""Robot-frame relative states at a general heading, and the ahrs reference filters' edge cases."""

from __future__ import annotations

import builtins
import math
import re

import numpy as np
import pytest

from navzoo.core.rotations import euler_to_matrix
from navzoo.estimators.attitude import reference
from navzoo.estimators.tracking import relative_states


def test_relative_states_rotate_by_minus_the_heading():
    # R(-theta) (p - pose_xy) and R(-theta) (v - v_robot), written out for theta = 0.3
    theta = 0.3
    c, s = math.cos(theta), math.sin(theta)
    pos, vel = np.array([[2.0, 1.5], [-1.0, 0.5]]), np.array([[0.4, -0.2], [1.0, 2.0]])
    pose, v_robot = np.array([0.5, -0.5, theta]), np.array([0.3, 0.1])
    rel_p, rel_v = relative_states(pos, vel, pose, v_robot)
    for i in range(2):
        dx, dy = pos[i] - pose[:2]
        np.testing.assert_allclose(rel_p[i], [c * dx + s * dy, -s * dx + c * dy], atol=1e-15)
        ux, uy = vel[i] - v_robot
        np.testing.assert_allclose(rel_v[i], [c * ux + s * uy, -s * ux + c * uy], atol=1e-15)
    # distances are kept, and the world-frame angle of an obstacle is its bearing plus the heading
    np.testing.assert_allclose(np.linalg.norm(rel_p, axis=1), np.linalg.norm(pos - pose[:2], axis=1), rtol=1e-14)
    bearing = np.arctan2(rel_p[:, 1], rel_p[:, 0]) + theta
    np.testing.assert_allclose(bearing, np.arctan2(*(pos - pose[:2]).T[::-1]), atol=1e-14)


def test_relative_states_of_float32_inputs_are_computed_in_float64():
    rng = np.random.default_rng(0)
    pos, vel = rng.normal(size=(3, 4, 2)).astype(np.float32), rng.normal(size=(3, 4, 2)).astype(np.float32)
    pose, v_robot = rng.normal(size=(3, 3)).astype(np.float32), rng.normal(size=(3, 2)).astype(np.float32)
    a = relative_states(pos, vel, pose, v_robot)
    b = relative_states(*(x.astype(np.float64) for x in (pos, vel, pose, v_robot)))
    for x, y in zip(a, b):
        assert x.dtype == np.float64
        np.testing.assert_array_equal(x, y)


pytest.importorskip("ahrs")

LEVEL = np.array([[0.0, 0.0, 9.81]])


@pytest.mark.parametrize("run", [reference.madgwick_roll_pitch, reference.mahony_roll_pitch])
def test_one_sample_stream_and_default_level_start(run):
    roll, pitch = run(np.zeros((1, 3)), LEVEL, 0.01)  # one sample, starting level (the default)
    assert roll.shape == pitch.shape == (1,)
    assert abs(roll[0]) < 1e-12 and abs(pitch[0]) < 1e-12
    tilted = euler_to_matrix(0.2, -0.1, 0.0).T @ LEVEL[0]
    roll, pitch = run(np.zeros((1, 3)), tilted[None], 0.01, roll0=0.2, pitch0=-0.1)
    assert abs(roll[0] - 0.2) < 0.01 and abs(pitch[0] + 0.1) < 0.01  # one small correction step from the start


def test_missing_ahrs_names_the_package(monkeypatch):
    real_import = builtins.__import__

    def no_ahrs(name, *args, **kwargs):
        if name.startswith("ahrs"):
            raise ImportError("No module named 'ahrs'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ahrs)
    message = ("navzoo.estimators.attitude.reference needs the 'ahrs' package (a dev dependency): "
               "pip install -c constraints.txt ahrs")
    with pytest.raises(ImportError, match="^" + re.escape(message) + "$"):
        reference.madgwick_roll_pitch(np.zeros((2, 3)), np.tile(LEVEL, (2, 1)), 0.01)
