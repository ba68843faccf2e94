"""Single-precision inputs (the envs' float32 observations) are computed in double precision.

The rotation, geometry and ray-casting helpers convert their inputs to float64 first, so a float32
angle, vector or pose gives the float64 answer for the same value (to ~1e-15), not a float32 one
(~1e-7 off); and the pinhole projection depends only on a direction, not on its length.
"""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.core import rotations as rot
from navzoo.core.geometry import point_box_distance
from navzoo.core.pinhole import pixel_rays, project
from navzoo.core.raycast import HAVE_NUMBA, box_segments, cast_rays

ANGLES = np.random.default_rng(3).uniform(-1.2, 1.2, 50)


def same_as_double(fn, *args):
    """fn on float32 args equals fn on the same values as float64, and is float64."""
    single = fn(*(np.asarray(a, np.float32) for a in args))
    double = fn(*(np.asarray(a, np.float32).astype(np.float64) for a in args))
    for s, d in zip(np.atleast_1d(single) if not isinstance(single, tuple) else single,
                    np.atleast_1d(double) if not isinstance(double, tuple) else double):
        assert np.asarray(s).dtype == np.float64
        np.testing.assert_allclose(s, d, rtol=0, atol=1e-15)


@pytest.mark.parametrize("fn", [rot.rot_x, rot.rot_y, rot.rot_z])
def test_elementary_rotations_of_float32_angles(fn):
    same_as_double(fn, ANGLES)


def test_gravity_and_euler_rates_of_float32_attitudes():
    roll, pitch = ANGLES, ANGLES[::-1] * 0.9
    same_as_double(rot.gravity_from_attitude, roll, pitch)
    same_as_double(rot.gravity_from_attitude, roll, np.asarray(pitch, np.float32).astype(np.float64))
    same_as_double(rot.gravity_from_attitude, np.asarray(roll, np.float32).astype(np.float64), pitch)
    same_as_double(rot.euler_rate_matrix, roll, pitch)
    same_as_double(rot.euler_rate_matrix, roll, np.asarray(pitch, np.float32).astype(np.float64))
    same_as_double(rot.euler_rate_matrix, np.asarray(roll, np.float32).astype(np.float64), pitch)


def test_attitude_from_float32_gravity_and_quaternions():
    g = rot.gravity_from_attitude(ANGLES, ANGLES[::-1] * 0.9)
    same_as_double(rot.attitude_from_gravity, g)
    q = np.stack([rot.quaternion_from_roll_pitch(r, p) for r, p in zip(ANGLES, ANGLES[::-1] * 0.9)])
    same_as_double(rot.roll_pitch_from_quaternion, q)


def test_a_zero_vector_in_a_batch_of_gravity_vectors_is_refused():
    message = "^gravity vector is zero or not finite; it has no attitude$"
    with pytest.raises(ValueError, match=message):
        rot.attitude_from_gravity([[0.0, 0.0, -1.0], [0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match=message):
        rot.attitude_from_gravity([[0.0, 0.0, -1.0], [np.nan, 0.0, -1.0]])


def test_point_box_distance_of_float32_points_and_boxes():
    points = np.random.default_rng(4).uniform(-3, 3, (20, 2))
    boxes = np.array([[0.1, 0.2, 1.3, 1.7], [-2.3, -1.1, -0.7, 0.9]])
    single = point_box_distance(points.astype(np.float32), boxes.astype(np.float32))
    double = point_box_distance(points.astype(np.float32).astype(float), boxes.astype(np.float32).astype(float))
    for s, d in zip(single, double):
        assert s.dtype == np.float64
        np.testing.assert_allclose(s, d, rtol=0, atol=1e-15)


@pytest.mark.parametrize("backend", ["numpy"] + (["numba"] if HAVE_NUMBA else []))
def test_ray_casting_of_float32_poses_and_worlds(backend):
    rng = np.random.default_rng(5)
    origins = rng.uniform(2, 4, (3, 2))
    headings = rng.uniform(-np.pi, np.pi, 3)
    offsets = np.linspace(-np.pi, np.pi, 24, endpoint=False) + 0.01
    discs = np.concatenate([rng.uniform(0, 6, (3, 4, 2)), rng.uniform(0.2, 0.6, (3, 4, 1))], -1)
    # an outline with no exact coordinate differences, and a slanted wall (axis-aligned ones cancel the rounding)
    walls = np.concatenate([box_segments(np.array([[0.1, 0.3, 5.7, 5.9]])), [[0.3, 5.1, 5.3, 0.7]]])
    segs = np.broadcast_to(walls, (3, 5, 4))

    def run(*args):
        return cast_rays(*args, 5.0, backend)

    f32 = [np.asarray(a, np.float32) for a in (origins, headings, offsets, discs, segs)]
    single = run(*f32)
    double = run(*(a.astype(np.float64) for a in f32))
    assert single.dtype == np.float64 and (double < 5.0).any()
    np.testing.assert_allclose(single, double, rtol=0, atol=1e-12)
    assert box_segments(np.float32([[0.5, 0.5, 1.5, 2.5]])).dtype == np.float64


def test_projection_depends_only_on_the_direction():
    d = np.array([[1.0, 0.3, -0.2], [0.8, -0.1, 0.25], [2.0, 0.5, 0.5]])
    uv = project(d, 64, 48, 90.0)
    for k in (0.5, 3.0, 7.25):
        np.testing.assert_allclose(project(k * d, 64, 48, 90.0), uv, atol=1e-12)
    # hand computed: f = 32, centre (31.5, 23.5); u = cx - f y / x, v = cy - f z / x
    np.testing.assert_allclose(uv[1], [31.5 + 32 * 0.1 / 0.8, 23.5 - 32 * 0.25 / 0.8])
    rays = pixel_rays(48, 64, 90.0)
    np.testing.assert_allclose(project(2.5 * rays, 64, 48, 90.0)[10, 20], [20.0, 10.0], atol=1e-12)
