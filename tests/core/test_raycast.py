"""Laser ray casting against analytic answers, and numba against the numpy reference."""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.core.raycast import HAVE_NUMBA, box_segments, cast_rays, cast_rays_numpy

BACKENDS = ["numpy"] + (["numba"] if HAVE_NUMBA else [])
NO_DISCS = np.zeros((1, 0, 3))
NO_SEGS = np.zeros((1, 0, 4))


def one(origin, heading, offsets):
    return np.array([origin], float), np.array([heading], float), np.asarray(offsets, float)


@pytest.mark.parametrize("backend", BACKENDS)
def test_beam_to_disc_head_on_and_offset(backend):
    # disc of radius 0.5 centred 2 m ahead: head-on beam reads 1.5 m
    origins, headings, offsets = one((0.0, 0.0), 0.0, [0.0])
    discs = np.array([[[2.0, 0.0, 0.5]]])
    r = cast_rays(origins, headings, offsets, discs, NO_SEGS, 10.0, backend)
    assert r[0, 0] == pytest.approx(1.5, abs=1e-12)
    # beam at angle a hits at t = 2 cos a - sqrt(0.25 - 4 sin^2 a)
    a = 0.2
    r = cast_rays(origins, np.array([a]), np.array([0.0]), discs, NO_SEGS, 10.0, backend)
    assert r[0, 0] == pytest.approx(2 * np.cos(a) - np.sqrt(0.25 - 4 * np.sin(a) ** 2), abs=1e-12)
    # a beam pointing away or passing beside it reads max range
    r = cast_rays(origins, headings, np.array([np.pi, 0.3]), discs, NO_SEGS, 10.0, backend)
    np.testing.assert_allclose(r[0], [10.0, 10.0])


@pytest.mark.parametrize("backend", BACKENDS)
def test_beam_to_wall_follows_secant(backend):
    # wall x = 3: a beam at angle a reads 3 / cos a, or max range beyond it
    segs = np.array([[[3.0, -10.0, 3.0, 10.0]]])
    angles = np.array([0.0, 0.5, -1.0, 1.4])
    r = cast_rays(*one((0.0, 0.0), 0.0, angles), NO_DISCS, segs, 8.0, backend)
    expected = np.minimum(3.0 / np.cos(angles), 8.0)
    np.testing.assert_allclose(r[0], expected, atol=1e-12)


@pytest.mark.parametrize("backend", BACKENDS)
def test_range_limit_and_inside_disc(backend):
    origins, headings, offsets = one((0.0, 0.0), 0.0, [0.0, np.pi / 2])
    far = np.array([[[5.0, 0.0, 0.5]]])
    assert cast_rays(origins, headings, offsets, far, NO_SEGS, 3.5, backend)[0, 0] == 3.5
    around = np.array([[[0.1, 0.0, 0.5]]])  # origin inside the disc reads 0
    np.testing.assert_array_equal(cast_rays(origins, headings, offsets, around, NO_SEGS, 3.5, backend), 0.0)


@pytest.mark.parametrize("backend", BACKENDS)
def test_box_reads_nearest_face(backend):
    segs = box_segments(np.array([[[2.0, -1.0, 3.0, 1.0]]]))
    assert segs.shape == (1, 4, 4)
    r = cast_rays(*one((0.0, 0.0), 0.0, [0.0, np.pi]), NO_DISCS, segs, 10.0, backend)
    np.testing.assert_allclose(r[0], [2.0, 10.0])


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
def test_numba_matches_numpy_on_random_worlds():
    rng = np.random.default_rng(0)
    b, n, m = 16, 90, 10
    origins = rng.uniform(1, 9, (b, 2))
    headings = rng.uniform(-np.pi, np.pi, b)
    offsets = -np.pi + (np.arange(n) + 0.5) * 2 * np.pi / n
    discs = np.concatenate([rng.uniform(0, 10, (b, m, 2)), rng.uniform(0.1, 0.5, (b, m, 1))], -1)
    walls = np.array([[0, 0, 10, 0], [10, 0, 10, 10], [10, 10, 0, 10], [0, 10, 0, 0]], float)
    boxes = box_segments(rng.uniform(0, 8, (b, 3, 2)).repeat(2, -1) + np.array([0, 0, 1, 1.5]))
    segs = np.concatenate([np.broadcast_to(walls, (b, 4, 4)), boxes], 1)
    ref = cast_rays_numpy(origins, headings, offsets, discs, segs, 3.5)
    fast = cast_rays(origins, headings, offsets, discs, segs, 3.5, "numba")
    np.testing.assert_allclose(fast, ref, atol=1e-9)
    assert (ref < 3.5).any() and (ref == 3.5).any()  # the case exercises hits and misses


def test_bad_shapes_and_backend_raise():
    origins, headings, offsets = one((0.0, 0.0), 0.0, [0.0])
    with pytest.raises(ValueError, match="discs"):
        cast_rays(origins, headings, offsets, np.zeros((1, 2, 2)), NO_SEGS, 1.0, "numpy")
    with pytest.raises(ValueError, match="segments"):
        cast_rays(origins, headings, offsets, NO_DISCS, np.zeros((1, 2)), 1.0, "numpy")
    with pytest.raises(ValueError, match="backend"):
        cast_rays(origins, headings, offsets, NO_DISCS, NO_SEGS, 1.0, "cuda")
