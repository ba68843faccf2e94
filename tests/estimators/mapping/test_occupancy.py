"""``OccupancyGrid`` against independent oracles: an exact integer segment-square intersection
test for the supercover traversal (both backends), numba against numpy on random scans, the
closed-form clamped log-odds sums, and hand-made grids for the views."""

from __future__ import annotations

import math

import numpy as np
import pytest

from navzoo.core.raycast import HAVE_NUMBA
from navzoo.estimators.mapping import OccupancyGrid, ScanUpdate, logit

BACKENDS = ["numpy", pytest.param("numba", marks=pytest.mark.skipif(not HAVE_NUMBA, reason="needs numba"))]

# exact geometry: a power-of-two resolution, a dyadic origin and coordinates k / 2^10 in grid units
# make every world <-> grid conversion exact, so the oracle and the grid see the same segment
RES, ORIGIN, ROWS, COLS, SCALE = 0.25, (-1.0, -0.5), 12, 16, 1024


def _exact_grid(**kw):
    return OccupancyGrid(resolution=RES, origin=ORIGIN, shape=(ROWS, COLS), **kw)


def _world(k, scale=SCALE):
    """Grid units k / scale (integers k) to world coordinates, exactly."""
    k = np.asarray(k, dtype=np.float64)
    return np.stack([ORIGIN[0] + RES * k[..., 0] / scale, ORIGIN[1] + RES * k[..., 1] / scale], axis=-1)


def _oracle(a, b, scale=SCALE):
    """On-grid cells (row, col) whose closed squares meet the closed segment a -> b, given in integer
    units of 1 / scale cells: separating axes (the two box axes and the segment's normal), in
    Python integers (exact)."""
    ax, ay = (int(v) for v in a)
    bx, by = (int(v) for v in b)
    r, c = np.meshgrid(np.arange(ROWS), np.arange(COLS), indexing="ij")
    r, c = r.astype(object), c.astype(object)
    x0, x1, y0, y1 = c * scale, (c + 1) * scale, r * scale, (r + 1) * scale
    overlap = (min(ax, bx) <= x1) & (max(ax, bx) >= x0) & (min(ay, by) <= y1) & (max(ay, by) >= y0)
    dx, dy = bx - ax, by - ay
    sides = [dx * (cy - ay) - dy * (cx - ax) for cx, cy in ((x0, y0), (x1, y0), (x0, y1), (x1, y1))]
    separated = np.all([s > 0 for s in sides], axis=0) | np.all([s < 0 for s in sides], axis=0)
    hit = (overlap & ~separated).astype(bool)
    return {(int(i), int(j)) for i, j in zip(*np.nonzero(hit))}


def _cells(grid, a, b, backend, scale=SCALE):
    beam, row, col = grid.ray_cells(_world(a, scale), _world(np.array([b]), scale), backend=backend)
    assert np.all(beam == 0)
    return set(zip(row.tolist(), col.tolist()))


def _special_segments(rng):
    """Segments in units of 1 / SCALE: grid-line runs, corner diagonals, zero length, border ends."""
    S, segs = SCALE, []
    rand = lambda lo, hi: int(rng.integers(lo * S, hi * S + 1))
    for _ in range(30):
        k = int(rng.integers(0, COLS + 1)) * S  # along a vertical grid line (edges of the grid included)
        segs.append(((k, rand(0, ROWS)), (k, rand(0, ROWS))))
        k = int(rng.integers(0, ROWS + 1)) * S  # along a horizontal one
        segs.append(((rand(0, COLS), k), (rand(0, COLS), k)))
        end_on_border = (rand(0, COLS), int(rng.integers(0, ROWS)) * S)
        segs.append(((rand(0, COLS), rand(0, ROWS)), end_on_border))
        segs.append(((int(rng.integers(0, COLS)) * S, rand(0, ROWS)), (rand(0, COLS), rand(0, ROWS))))  # start on one
        p = (rand(0, COLS), rand(0, ROWS))
        segs.append((p, p))  # zero length inside a cell
        q = (int(rng.integers(0, COLS + 1)) * S, rand(0, ROWS))
        segs.append((q, q))  # zero length on an edge
        q = (int(rng.integers(0, COLS + 1)) * S, int(rng.integers(0, ROWS + 1)) * S)
        segs.append((q, q))  # zero length on a corner
    for p, q in ((1, 1), (1, -1), (2, 1), (1, 2), (-3, 1), (1, -3), (-2, -1)):
        for _ in range(8):  # through lattice points: L + s (p, q), s in [-1.5, 2.5] halves and random
            L = np.array([rng.integers(4, COLS - 4), rng.integers(4, ROWS - 4)]) * S
            s0, s1 = sorted(rng.integers(-S, S, size=2) // 2)
            segs.append((tuple(L + s0 * np.array([p, q])), tuple(L + s1 * np.array([p, q]))))
            segs.append((tuple(L - S // 2 * np.array([p, q])), tuple(L + S * np.array([p, q]))))
            segs.append((tuple(L), tuple(L + np.array([p, q]) * S)))  # corner to corner
    segs.append(((0, 0), (COLS * S, ROWS * S)))  # the grid's diagonal
    segs.append(((COLS * S, 0), (0, ROWS * S)))
    return segs


def _random_segments(rng, n, scale, margin):
    """Random segments of up to 8 cells with ends within ``margin`` cells of the grid."""
    lo = np.array([-margin, -margin]) * scale
    hi = np.array([COLS + margin, ROWS + margin]) * scale
    a = rng.integers(lo, hi, size=(n, 2))
    b = np.clip(a + rng.integers(-8 * scale, 8 * scale, size=(n, 2)), lo, hi)
    return [(tuple(p), tuple(q)) for p, q in zip(a.tolist(), b.tolist())]


@pytest.mark.parametrize("backend", BACKENDS)
def test_supercover_equals_the_exact_segment_square_test(backend):
    rng = np.random.default_rng(0)
    grid = _exact_grid()
    for a, b in _special_segments(rng) + _random_segments(rng, 200, SCALE, 0):
        assert _cells(grid, a, b, backend) == _oracle(a, b), (a, b)
    # leaving or missing the grid: the clipped entry / exit points are rounded, so these use fine
    # coordinates (2^-40 cells), where passing exactly through a lattice point has no chance
    fine = 2**40
    for a, b in _random_segments(rng, 150, fine, 4):
        assert _cells(grid, a, b, backend, fine) == _oracle(a, b, fine), (a, b)


@pytest.mark.parametrize("backend", BACKENDS)
def test_hand_checked_supercovers(backend):
    grid, S = _exact_grid(), SCALE
    # through the corner (3, 3): the two cells beside it as well as the diagonal ones
    assert _cells(grid, (2 * S + S // 2, 2 * S + S // 2), (3 * S + S // 2, 3 * S + S // 2), backend) == {
        (2, 2), (2, 3), (3, 2), (3, 3)}
    # along the grid line v = 2 from u = 1.5 to 3.5: rows 1 and 2
    assert _cells(grid, (S + S // 2, 2 * S), (3 * S + S // 2, 2 * S), backend) == {
        (r, c) for r in (1, 2) for c in (1, 2, 3)}
    # a point on a corner: four cells; on an edge: two; inside: one
    assert _cells(grid, (5 * S, 4 * S), (5 * S, 4 * S), backend) == {(3, 4), (3, 5), (4, 4), (4, 5)}
    assert _cells(grid, (5 * S, 4 * S + 7), (5 * S, 4 * S + 7), backend) == {(4, 4), (4, 5)}
    assert _cells(grid, (5 * S + 3, 4 * S + 7), (5 * S + 3, 4 * S + 7), backend) == {(4, 5)}
    # leaving the grid: clipped at its edge; wholly outside: nothing
    assert _cells(grid, (14 * S + S // 2, S // 2), (30 * S, S // 2), backend) == {(0, 14), (0, 15)}
    assert _cells(grid, (-5 * S, -S), (-S, -3 * S), backend) == set()


@pytest.mark.parametrize("backend", BACKENDS)
def test_interior_and_border_walks_equal_the_exact_test(backend):
    """The kernel walks a segment a cell clear of the border without bounds checks, others with them:
    lattice segments (corners, grid-line runs) of both kinds against the exact oracle."""
    rng, grid, S = np.random.default_rng(7), _exact_grid(), SCALE
    lo, hi = np.array([S, S]), np.array([(COLS - 1) * S - 1, (ROWS - 1) * S - 1])
    for i in range(400):
        step = S // 2 if i % 2 else 1  # half-cell lattice (corners, runs) or anywhere
        a = rng.integers(lo // step, hi // step + 1) * step
        b = np.clip(a + rng.integers(-6 * S // step, 6 * S // step + 1, size=2) * step, lo, hi)
        assert _cells(grid, a, b, backend) == _oracle(a, b), (a, b)  # interior
        a[i % 2] = rng.integers(0, S // step) * step  # within a cell of the left / bottom border
        assert _cells(grid, a, b, backend) == _oracle(a, b), (a, b)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.skipif(not HAVE_NUMBA, reason="needs numba")
def test_numba_equals_numpy_on_random_scans(seed):
    rng = np.random.default_rng(seed)
    kw = dict(resolution=0.05, origin=(-3.1, -2.7), shape=(90, 120))
    if seed == 3:  # lattice-aligned scans: corners and grid-line runs everywhere
        kw = dict(resolution=0.5, origin=(0.0, 0.0), shape=(16, 20))
    grids = {b: OccupancyGrid(**kw, backend=b) for b in ("numpy", "numba")}
    x0, x1, y0, y1 = grids["numpy"].extent
    for _ in range(6):
        if seed == 3:
            origin = rng.integers(-2, 24, size=2) * 0.5
            ends = origin + rng.integers(-12, 13, size=(200, 2)) * 0.5
        else:
            origin = rng.uniform([x0 - 1, y0 - 1], [x1 + 1, y1 + 1])
            ang = rng.uniform(-np.pi, np.pi, 400)
            rng_ = rng.uniform(0.0, 4.0, 400)
            ends = origin + rng_[:, None] * np.stack([np.cos(ang), np.sin(ang)], 1)
            ends[rng.random(400) < 0.05] = np.nan
            ends[rng.random(400) < 0.02, 0] = np.inf
            ends[rng.random(400) < 0.02] = origin
        hits = rng.random(len(ends)) < 0.6
        upd = {b: g.integrate_scan(origin, ends, hits) for b, g in grids.items()}
        assert upd["numpy"] == upd["numba"]
        np.testing.assert_array_equal(grids["numpy"].log_odds, grids["numba"].log_odds)
        cells = [grids["numpy"].ray_cells(origin, ends, backend=b) for b in ("numpy", "numba")]
        for x, y in zip(*cells):
            np.testing.assert_array_equal(x, y)
    assert np.count_nonzero(grids["numba"].log_odds) > 0


@pytest.mark.parametrize("backend", BACKENDS)
def test_log_odds_are_the_closed_form_clamped_sums(backend):
    g = OccupancyGrid(resolution=1.0, origin=(0.0, 0.0), shape=(3, 10), backend=backend)
    origin, target, beyond = (0.5, 1.5), (5.5, 1.5), (9.5, 1.5)
    lh, lm, lo, hi = g.l_hit, g.l_miss, g.l_min, g.l_max
    assert (lh, lm, lo, hi) == pytest.approx((math.log(0.7 / 0.3), math.log(0.4 / 0.6), math.log(0.12 / 0.88),
                                              math.log(0.97 / 0.03)), rel=1e-14)
    expected, total, total_j = 0.0, 0, 0
    for k, j in ((1, 0), (2, 1), (3, 5), (6, 2), (1, 9), (8, 0)):  # k hits on cell (1, 5), then j beams through it
        for _ in range(k):
            g.integrate_scan(origin, [target], [True])
        for _ in range(j):
            g.integrate_scan(origin, [beyond], [True])
        expected = max(min(expected + k * lh, hi) + j * lm, lo)  # each run is monotone: one clamp per run
        total += k + j
        assert g.log_odds[1, 5] == pytest.approx(expected, rel=1e-12, abs=1e-12)
        # the origin's cell is crossed by every beam: a miss per scan, clamped
        assert g.log_odds[1, 0] == pytest.approx(max(total * lm, lo), rel=1e-12, abs=1e-12)
        total_j += j  # the far beams' end cell: a hit per scan
        assert g.log_odds[1, 9] == pytest.approx(min(total_j * lh, hi), rel=1e-12)
    fresh = OccupancyGrid(resolution=1.0, origin=(0.0, 0.0), shape=(3, 10), backend=backend)
    for k in range(1, 8):
        fresh.integrate_scan(origin, [target], [True])
        assert fresh.log_odds[1, 5] == pytest.approx(min(k * lh, hi), rel=1e-12)
    assert fresh.log_odds[1, 5] == hi  # clamped exactly
    for _ in range(20):
        fresh.integrate_scan(origin, [beyond], [True])
    assert fresh.log_odds[1, 5] == lo


@pytest.mark.parametrize("backend", BACKENDS)
def test_one_update_per_cell_per_scan_and_hit_wins(backend):
    g = OccupancyGrid(resolution=1.0, origin=(0.0, 0.0), shape=(10, 10), backend=backend)
    origin = np.array([0.5, 0.5])
    ang = np.linspace(0.3, 1.5, 200)
    fan = origin + 8.0 * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    ends = np.concatenate([fan, [[3.5, 0.5], [3.2, 0.7], [3.9, 0.1]], [[6.5, 0.5]]])
    hits = np.r_[np.zeros(len(fan), bool), True, True, True, False]
    upd = g.integrate_scan(origin, ends, hits)
    assert g.log_odds[0, 0] == g.l_miss  # 204 beams start in it: one miss
    assert g.log_odds[0, 3] == g.l_hit  # three hits in one cell, and a miss of the max-range beam: one hit
    assert g.log_odds[0, 6] == 0.0  # a max-range beam leaves its own end cell alone
    assert g.log_odds[0, 5] == g.l_miss
    assert upd.hit_cells == 1
    assert upd.miss_cells == int(np.count_nonzero(g.log_odds == g.l_miss))
    assert set(np.unique(g.log_odds)) <= {0.0, g.l_hit, g.l_miss}


@pytest.mark.parametrize("backend", BACKENDS)
def test_end_on_a_border_is_the_floor_cell(backend):
    g = OccupancyGrid(resolution=1.0, origin=(0.0, 0.0), shape=(4, 6), backend=backend)
    g.integrate_scan((0.5, 1.5), [(3.0, 1.5)], [True])  # ends on the line x = 3
    assert g.log_odds[1, 3] == g.l_hit
    assert g.log_odds[1, :3].tolist() == [g.l_miss] * 3
    g2 = OccupancyGrid(resolution=1.0, origin=(0.0, 0.0), shape=(4, 6), backend=backend)
    g2.integrate_scan((5.5, 1.5), [(3.0, 1.5)], [True])  # from the right: the cell it came through is col 3
    assert g2.log_odds[1, 3] == g2.l_hit
    assert g2.log_odds[1, 2] == g2.l_miss  # touched at the end point only: part of the supercover
    assert g2.log_odds[1, 4:].tolist() == [g2.l_miss] * 2


@pytest.mark.parametrize("backend", BACKENDS)
def test_off_grid_and_non_finite_beams_are_counted(backend):
    g = OccupancyGrid(resolution=1.0, origin=(0.0, 0.0), shape=(10, 10), backend=backend)
    ends = [(7.5, 5.5), (15.5, 5.5), (np.nan, 1.0), (np.inf, 2.0), (5.5, 5.5), (5.3, 30.0), (5.6, 1e308)]
    hits = [True, True, True, False, True, True, False]
    upd = g.integrate_scan((5.5, 5.5), ends, hits)
    assert upd == ScanUpdate(beams=7, integrated=5, invalid=2, off_grid=0, clipped=3, hits_off_grid=2,
                             hit_cells=2, miss_cells=int(np.count_nonzero(g.log_odds == g.l_miss)))
    assert g.log_odds[5, 7] == g.log_odds[5, 5] == g.l_hit
    assert g.log_odds[5, [6, 8, 9]].tolist() == [g.l_miss] * 3  # the clipped ray is free to the grid's edge
    assert np.all(g.log_odds[6:, 5] == g.l_miss)  # two beams up column 5, one of them 1e308 m long
    assert np.count_nonzero(g.log_odds == g.l_hit) == 2
    # an origin off the grid: the ray is clipped where it enters; rays missing the grid are dropped
    upd = g.integrate_scan((-5.0, -5.0), [(-6.0, 3.0), (0.5, 0.5), (-1.0, 20.0), (20.0, 20.0)], [True] * 4)
    assert (upd.integrated, upd.off_grid, upd.clipped, upd.hits_off_grid, upd.hit_cells) == (2, 2, 2, 3, 1)
    assert g.log_odds[0, 0] == g.l_hit
    assert g.log_odds[9, 9] == g.l_miss and g.log_odds[4, 4] == g.l_miss  # the grid's diagonal
    # empty scans and all-invalid scans change nothing
    before = g.log_odds.copy()
    assert g.integrate_scan((1.0, 1.0), np.empty((0, 2)), np.empty(0, bool)) == ScanUpdate(0, 0, 0, 0, 0, 0, 0, 0)
    assert g.integrate_scan((1.0, 1.0), np.full((3, 2), np.nan), [True] * 3).invalid == 3
    np.testing.assert_array_equal(g.log_odds, before)


@pytest.mark.parametrize("origin", [(np.nan, 1.0), (1.0, np.inf), (-np.inf, 0.0)])
def test_non_finite_origin_raises(origin):
    g = OccupancyGrid(shape=(10, 10))
    with pytest.raises(ValueError, match="origin_xy"):
        g.integrate_scan(origin, [(0.1, 0.1)], [True])


def test_bad_scan_arguments_raise():
    g = OccupancyGrid(shape=(10, 10))
    with pytest.raises(ValueError, match="endpoints"):
        g.integrate_scan((0.1, 0.1), [0.2, 0.3], [True])
    with pytest.raises(ValueError, match="hits"):
        g.integrate_scan((0.1, 0.1), [(0.2, 0.3)], [True, False])
    with pytest.raises(ValueError, match="hits"):
        g.integrate_scan((0.1, 0.1), [(0.2, 0.3)], [0.5])
    with pytest.raises(ValueError, match="origin_xy"):
        g.integrate_scan((0.1, 0.1, 0.0), [(0.2, 0.3)], [True])
    with pytest.raises(ValueError, match="backend='cuda'"):
        g.integrate_scan((0.1, 0.1), [(0.2, 0.3)], [True], backend="cuda")
    assert g.integrate_scan((0.1, 0.1), [(0.2, 0.3)], np.array([1])).hit_cells == 1  # 0 / 1 integers are fine


@pytest.mark.parametrize(
    ("kw", "text"),
    [
        ({"resolution": 0.0}, "resolution=0.0"),
        ({"resolution": np.nan}, "resolution=nan"),
        ({"origin": (0.0, np.inf)}, "origin="),
        ({"origin": (0.0, 1.0, 2.0)}, "origin="),
        ({"shape": (0, 5)}, r"shape=\(0, 5\)"),
        ({"shape": (2.5, 5)}, r"shape=\(2.5, 5\)"),
        ({"shape": 5}, "shape=5"),
        ({"p_hit": 0.5}, "p_hit=0.5"),
        ({"p_hit": 1.0}, "p_hit=1.0"),
        ({"p_miss": 0.5}, "p_miss=0.5"),
        ({"p_miss": 0.0}, "p_miss=0.0"),
        ({"p_min": 0.6}, "p_min=0.6"),
        ({"p_max": 0.3}, "p_max=0.3"),
        ({"p_max": 1.0}, "p_max=1.0"),
        ({"backend": "cuda"}, "backend='cuda'"),
    ],
)
def test_bad_constructor_values_raise_naming_the_value(kw, text):
    with pytest.raises(ValueError, match=text):
        OccupancyGrid(**kw)


def test_coordinates():
    g = OccupancyGrid(resolution=0.5, origin=(-1.0, 2.0), shape=(4, 6))
    assert g.world_to_cell([-1.0, 2.0]).tolist() == [0, 0]
    assert g.world_to_cell([[-0.5, 2.49], [1.99, 3.99], [-1.01, 1.0]]).tolist() == [[0, 1], [3, 5], [-2, -1]]
    cells = np.array([[r, c] for r in range(4) for c in range(6)])
    np.testing.assert_array_equal(g.world_to_cell(g.cell_to_world(cells)), cells)
    np.testing.assert_allclose(g.cell_to_world([1, 2]), [0.25, 2.75])
    assert g.in_grid([[0, 0], [3, 5], [4, 0], [0, -1]]).tolist() == [True, True, False, False]
    assert g.extent == (-1.0, 2.0, 2.0, 4.0)
    with pytest.raises(ValueError, match="finite"):
        g.world_to_cell([np.nan, 0.0])


def test_probability_entropy_coverage_and_tri_state_on_a_hand_made_grid():
    g = OccupancyGrid(resolution=0.1, origin=(0.0, 0.0), shape=(2, 3))
    L = np.array([[0.0, 1.0, -1.0], [0.1, -0.1, float(logit(0.97))]])
    g.log_odds = L
    p = 1.0 / (1.0 + np.exp(-L))
    np.testing.assert_allclose(g.probability(), p, rtol=1e-15)
    H = -p * np.log(p) - (1 - p) * np.log(1 - p)
    np.testing.assert_allclose(g.entropy(), H, rtol=1e-13)
    assert g.entropy()[0, 0] == pytest.approx(math.log(2.0), rel=1e-15)
    assert g.total_entropy() == pytest.approx(H.sum(), rel=1e-13)
    assert g.tri_state().tolist() == [[-1, 1, 0], [1, 0, 1]]
    assert g.tri_state(0.4, 0.6).tolist() == [[-1, 1, 0], [-1, -1, 1]]  # |L| <= logit(0.6) = 0.405: unknown
    assert g.tri_state().dtype == np.int8
    np.testing.assert_array_equal(g.known_mask(0.4, 0.6), g.tri_state(0.4, 0.6) != -1)
    assert g.coverage() == pytest.approx(5 / 6)
    assert g.coverage(0.4, 0.6) == pytest.approx(3 / 6)
    mask = np.array([[True, True, False], [False, False, False]])
    assert g.coverage(mask=mask) == pytest.approx(0.5)
    assert g.coverage(mask=np.zeros((2, 3), bool)) == 0.0
    with pytest.raises(ValueError, match="free_threshold=0.7"):
        g.tri_state(0.7, 0.6)
    with pytest.raises(ValueError, match="occ_threshold=1.0"):
        g.coverage(0.5, 1.0)
    with pytest.raises(ValueError, match="mask"):
        g.coverage(mask=np.ones((3, 2), bool))
    with pytest.raises(ValueError, match="log_odds"):
        g.log_odds = np.zeros((3, 2))
    fresh = OccupancyGrid(shape=(4, 5))
    assert fresh.coverage() == 0.0 and np.all(fresh.tri_state() == -1)
    assert fresh.total_entropy() == pytest.approx(20 * math.log(2.0))


@pytest.mark.parametrize("backend", BACKENDS)
def test_copy_is_independent(backend):
    g = OccupancyGrid(resolution=1.0, origin=(0.0, 0.0), shape=(5, 5), backend=backend)
    g.integrate_scan((0.5, 0.5), [(3.5, 0.5)], [True])
    c = g.copy()
    np.testing.assert_array_equal(c.log_odds, g.log_odds)
    before = g.log_odds.copy()
    c.integrate_scan((0.5, 0.5), [(0.5, 3.5)], [True])
    c.log_odds[4, 4] = 2.0
    np.testing.assert_array_equal(g.log_odds, before)
    g.integrate_scan((0.5, 0.5), [(3.5, 0.5)], [True])  # the original keeps working on its own stamps
    assert g.log_odds[0, 3] == pytest.approx(2 * g.l_hit)
    assert c.log_odds[0, 3] == pytest.approx(g.l_hit)
