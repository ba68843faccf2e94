"""Ray casting at the boundaries of its formulas: tangent beams, an origin on a disc or a wall, beams
through a segment's end points, degenerate (parallel, collinear) walls without warnings, the input
checks one by one with their messages, the default backend, a missing numba, and box_segments' layout.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

from navzoo.core import raycast
from navzoo.core.raycast import HAVE_NUMBA, box_segments, cast_rays

BACKENDS = ["numpy"] + (["numba"] if HAVE_NUMBA else [])
NO_DISCS = np.zeros((1, 0, 3))
NO_SEGS = np.zeros((1, 0, 4))
ORIGIN, AHEAD = np.zeros((1, 2)), np.zeros(1)


def cast(offsets, discs=NO_DISCS, segs=NO_SEGS, backend="numpy", max_range=10.0, origin=ORIGIN):
    return cast_rays(origin, AHEAD, np.asarray(offsets, float), discs, segs, max_range, backend)[0]


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_tangent_beam_touches_the_disc(backend):
    # the disc (2, 0.5) of radius 0.5 touches the x axis at x = 2
    assert cast([0.0], np.array([[[2.0, 0.5, 0.5]]]), backend=backend)[0] == pytest.approx(2.0, abs=1e-12)


@pytest.mark.parametrize("backend", BACKENDS)
def test_an_origin_on_a_disc_reads_zero_into_it_and_max_range_away(backend):
    disc = np.array([[[0.5, 0.0, 0.5]]])  # the origin lies on its boundary
    np.testing.assert_array_equal(cast([0.0, np.pi], disc, backend=backend), [0.0, 10.0])


@pytest.mark.parametrize("backend", BACKENDS)
def test_beams_through_a_segments_end_points_hit_it(backend):
    # a 1 m wall at x = 2 from y = 0 to y = 1 and another from y = -1 to y = 0: the beam along +x passes
    # exactly through an end point of each
    for seg in ([2.0, 0.0, 2.0, 1.0], [2.0, -1.0, 2.0, 0.0], [2.0, 1.0, 2.0, 0.0]):
        assert cast([0.0], segs=np.array([[seg]]), backend=backend)[0] == 2.0, seg
    # a 1 m wall head on, crossed in its middle
    assert cast([0.0], segs=np.array([[[2.0, -0.5, 2.0, 0.5]]]), backend=backend)[0] == 2.0


@pytest.mark.parametrize("backend", BACKENDS)
def test_an_origin_on_a_wall_reads_zero(backend):
    wall = np.array([[[0.0, -1.0, 0.0, 1.0]]])  # the origin is on it
    assert cast([0.0], segs=wall, backend=backend)[0] == 0.0


@pytest.mark.parametrize("backend", BACKENDS)
def test_parallel_and_collinear_walls_and_missed_discs_raise_no_warning(backend):
    segs = np.array([[[0.0, 1.0, 5.0, 1.0], [1.0, 0.0, 3.0, 0.0], [0.0, -1.0, 0.0, -1.0]]])  # parallel, collinear
    discs = np.array([[[0.0, 3.0, 0.5], [5.0, 5.0, 0.2]]])  # missed by the beam along +x
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = cast([0.0], discs, segs, backend=backend)
    assert np.isfinite(r).all()


def shapes_message(origins, headings, offsets):
    return re.escape(f"origins must be (B, 2), headings (B,) and offsets (n,); got {origins}, {headings}, {offsets}")


@pytest.mark.parametrize("origins, headings, offsets", [
    ((1, 3), (1,), (1,)),  # origins alone wrong
    ((1, 2), (2,), (1,)),  # headings alone wrong
    ((1, 2), (1,), (1, 1)),  # offsets alone wrong
])
def test_each_bad_pose_input_raises_its_message(origins, headings, offsets):
    with pytest.raises(ValueError, match="^" + shapes_message(origins, headings, offsets) + "$"):
        cast_rays(np.zeros(origins), np.zeros(headings), np.zeros(offsets), NO_DISCS, NO_SEGS, 1.0, "numpy")


@pytest.mark.parametrize("discs, segs, message", [
    (np.zeros((2, 1, 3)), NO_SEGS, r"^discs must be \(B, M, 3\) \[x, y, r\]; got \(2, 1, 3\)$"),  # batch only
    (np.zeros((1, 1, 4)), NO_SEGS, r"^discs must be \(B, M, 3\) \[x, y, r\]; got \(1, 1, 4\)$"),
    (NO_DISCS, np.zeros((1, 1, 5)), r"^segments must be \(B, S, 4\) \[x0, y0, x1, y1\]; got \(1, 1, 5\)$"),
    (NO_DISCS, np.zeros((2, 1, 4)), r"^segments must be \(B, S, 4\) \[x0, y0, x1, y1\]; got \(2, 1, 4\)$"),
])
def test_bad_shape_lists_are_refused_one_by_one(discs, segs, message):
    with pytest.raises(ValueError, match=message):
        cast_rays(ORIGIN, AHEAD, np.zeros(1), discs, segs, 1.0, "numpy")


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
def test_the_default_backend_is_numba_when_installed():
    disc = np.array([[[2.0, 0.3, 0.5]]])
    offsets = np.linspace(-0.5, 0.5, 7)
    r = cast_rays(ORIGIN, AHEAD, offsets, disc, NO_SEGS, 10.0)
    np.testing.assert_allclose(r, cast_rays(ORIGIN, AHEAD, offsets, disc, NO_SEGS, 10.0, "numpy"), atol=1e-12)


def test_without_numba_the_numba_backend_says_what_to_do(monkeypatch):
    monkeypatch.setattr(raycast, "HAVE_NUMBA", False)
    message = "^backend='numba' needs the numba package; install it or use 'numpy'$"
    with pytest.raises(RuntimeError, match=message):
        cast_rays(ORIGIN, AHEAD, np.zeros(1), NO_DISCS, NO_SEGS, 1.0, "numba")
    assert cast_rays(ORIGIN, AHEAD, np.zeros(1), NO_DISCS, NO_SEGS, 1.0, "numpy")[0, 0] == 1.0


def test_box_segments_lists_each_boxs_four_edges_together():
    boxes = np.array([[0, 0, 1, 2], [5, 5, 6, 8]])  # integers: the edges are float64 all the same
    for batched in (False, True):
        segs = box_segments(boxes[None] if batched else boxes)
        segs = segs[0] if batched else segs
        assert segs.shape == (8, 4) and segs.dtype == np.float64
        for k, (x0, y0, x1, y1) in enumerate(boxes):
            edges = segs[4 * k: 4 * k + 4]
            np.testing.assert_array_equal(edges, [[x0, y0, x1, y0], [x1, y0, x1, y1], [x1, y1, x0, y1],
                                                  [x0, y1, x0, y0]])
