"""A 2D log-odds occupancy grid with supercover ray integration (paper 003's map; ``spec/exploration.md``).

The grid: cell (row, col) covers ``x in [ox + col r, ox + (col + 1) r)`` and ``y in [oy + row r,
oy + (row + 1) r)`` for ``origin = (ox, oy)`` (the outer corner of cell (0, 0)), ``resolution = r``
and ``shape = (rows, cols)``, as in ``pointcloud.project_to_grid``. Each cell holds the log-odds
``L = log(p / (1 - p))`` of being occupied, 0 (p = 0.5) until observed.

Update model (OctoMap's, which RTAB-Map's grid uses): a hit adds ``logit(p_hit)``, a miss adds
``logit(p_miss)``, and the sum is clamped to ``[logit(p_min), logit(p_max)]`` after every update.
The defaults hit 0.7 / miss 0.4 / clamp [0.12, 0.97] are OctoMap's ``OccupancyOcTreeBase`` and
RTAB-Map's ``GridGlobal/ProbHit``, ``ProbMiss``, ``ProbClampingMin`` (0.1192) and
``ProbClampingMax`` (0.971), rounded as the issue states them; the paper gives no values.

Scan rules (``integrate_scan``), per scan of B beams from one origin:

* traversal: a beam is the closed segment from the origin to its endpoint, clipped to the
  closed grid rectangle; its cells are its *supercover*: every cell whose closed square the
  segment touches, so a segment through a cell corner takes all four cells around it, one
  running along a grid line takes the cells on both sides, and an end on a border takes the
  cells on both sides of it;
* the *endpoint cell* is ``world_to_cell(endpoint)`` (floor, so a border belongs to the cell
  above / right of it); it gets a hit when ``hits[b]`` is True and the endpoint is on the grid;
  every other cell of the beam's supercover gets a miss. The endpoint cell never gets a miss from
  its own beam, hit or not: a max-range / invalid return (``hits[b]`` False, the endpoint at the
  range limit) frees the ray up to but not including its last cell, as OctoMap's
  ``computeRayKeys`` (which leaves out the end key) and its max-range handling do;
* once per scan: a cell gets at most one update per scan, whatever the number of beams
  through it; a cell that is some beam's hit and another beam's miss gets the hit only (OctoMap's
  ``computeUpdate``: free cells that are also occupied cells are dropped);
* off the grid: the part of a ray outside the grid is ignored (the ray is clipped); an endpoint
  off the grid is no hit (counted in ``hits_off_grid``); a ray that does not touch the grid is
  dropped (``off_grid``);
* bad input: a non-finite origin raises ``ValueError``; a beam with a non-finite endpoint (or
  one so far away that its grid coordinate overflows) is dropped and counted (``invalid``).

The traversal is Amanatides & Woo's grid walk in grid units (``u = (x - ox) / r``): the walk
steps to the next vertical or horizontal grid line, whichever the segment meets first. The
crossings are ordered by exact cross-multiplied keys ``|k - u0| |dv|`` vs ``|k' - v0| |du|``
(no division, so a segment through a lattice point with exactly representable coordinates
ties exactly), and a tie (a corner) adds the two cells beside the corner as well as the diagonal
one. The crossing counts come from ``floor`` / ``ceil`` of the ends, so the walk always ends in
the end's cell; the start and end points add the cells of the borders they lie on.

Two implementations with identical cell sets and results: a numba kernel over all beams of a
scan (per-cell scan stamps, nothing allocated per beam; a beam a cell clear of the border walks
the flat cell index without bounds checks, ~1.4x faster than the checked walk) and a vectorised
numpy reference (``backend="numpy"``), which the tests hold to each other and to a brute-force exact
segment-square intersection. Clipping rounds the entry / exit point of a ray that crosses the
grid's edge, so only there a ray through an exact lattice point may lose a corner cell.

Written here rather than taken from a library: no well-kept Python package integrates 2D scans
into a log-odds grid by a supercover (``skimage.draw.line`` is Bresenham's line, which skips
cells the segment touches; OctoMap's bindings are a 3D C++ build; RTAB-Map's grid is C++).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy.special import expit

from navzoo.core.raycast import HAVE_NUMBA

if HAVE_NUMBA:
    import numba

__all__ = ["OccupancyGrid", "ScanUpdate", "logit"]

_BACKENDS = ("numba", "numpy")
_NO_OUT = np.empty((0, 2), np.int64)  # the kernel's ``out`` when it writes no cells
# indices of the kernel's counts array
_INTEGRATED, _INVALID, _OFF_GRID, _CLIPPED, _HITS_OFF_GRID, _HIT_CELLS, _MISS_CELLS, _EMITTED = range(8)


def logit(p):
    """``log(p / (1 - p))``."""
    p = np.asarray(p, dtype=np.float64)
    return np.log(p) - np.log1p(-p)


class ScanUpdate(NamedTuple):
    """What ``integrate_scan`` did with one scan.

    ``beams = integrated + invalid + off_grid``. ``clipped`` counts the integrated beams with the
    origin or the endpoint off the grid; ``hits_off_grid`` the beams with ``hits`` True and a
    finite endpoint off the grid (no hit was applied); ``hit_cells`` / ``miss_cells`` the cells
    updated by a hit / a miss (each cell at most once per scan).
    """

    beams: int
    integrated: int
    invalid: int
    off_grid: int
    clipped: int
    hits_off_grid: int
    hit_cells: int
    miss_cells: int


# ----------------------------------------------------------------------------------------------
# numpy reference
# ----------------------------------------------------------------------------------------------


def _point_cells(pu, pv):
    """The (col, row) cells whose closed squares contain the points (pu, pv): 1, 2 or 4 each.

    Returns ``(index into the points, col, row)``."""
    fu, fv = np.floor(pu), np.floor(pv)
    on_u, on_v = pu == fu, pv == fv
    idx, cols, rows = [], [], []
    for du, dv, mask in ((0, 0, np.ones_like(on_u)), (-1, 0, on_u), (0, -1, on_v), (-1, -1, on_u & on_v)):
        sel = np.flatnonzero(mask)
        idx.append(sel)
        cols.append(fu[sel] + du)
        rows.append(fv[sel] + dv)
    return np.concatenate(idx), np.concatenate(cols), np.concatenate(rows)


def _prepare_numpy(ou, ov, eu, ev, W, H):
    """Per-beam validity, clipping (Liang-Barsky on the closed rectangle [0, W] x [0, H]) and
    endpoint cells; the same floating-point operations as the kernel."""
    finite = np.isfinite(eu) & np.isfinite(ev)
    eu = np.where(finite, eu, 0.0)
    ev = np.where(finite, ev, 0.0)
    end_on = finite & (eu >= 0.0) & (eu < W) & (ev >= 0.0) & (ev < H)
    t0 = np.zeros_like(eu)
    t1 = np.ones_like(eu)
    ok = finite.copy()
    for o, e, size in ((ou, eu, W), (ov, ev, H)):
        d = e - o
        zero = d == 0.0
        safe = np.where(zero, 1.0, d)
        ta = (0.0 - o) / safe
        tb = (size - o) / safe
        lo, hi = np.minimum(ta, tb), np.maximum(ta, tb)
        t0 = np.where(zero, t0, np.maximum(t0, lo))
        t1 = np.where(zero, t1, np.minimum(t1, hi))
        if o < 0.0 or o > size:
            ok &= ~zero
    ok &= t0 <= t1
    du, dv = eu - ou, ev - ov
    au = np.where(t0 > 0.0, np.clip(ou + t0 * du, 0.0, W), ou)
    av = np.where(t0 > 0.0, np.clip(ov + t0 * dv, 0.0, H), ov)
    bu = np.where(t1 < 1.0, np.clip(ou + t1 * du, 0.0, W), eu)
    bv = np.where(t1 < 1.0, np.clip(ov + t1 * dv, 0.0, H), ev)
    end_idx = np.where(end_on, np.floor(np.where(end_on, ev, 0.0)) * W + np.floor(np.where(end_on, eu, 0.0)),
                       -1.0).astype(np.int64)
    return finite, ok, end_on, end_idx, au, av, bu, bv


def _ragged(counts):
    """``(segment id, position within the segment)`` of ``sum(counts)`` items."""
    seg = np.repeat(np.arange(len(counts)), counts)
    starts = np.cumsum(counts) - counts
    return seg, np.arange(len(seg)) - starts[seg]


def _walk_numpy(au, av, bu, bv):
    """Supercover cells (beam, col, row) of segments a -> b in grid units (not yet on-grid filtered)."""
    m = len(au)
    su, sv = bu - au, bv - av
    asu, asv = np.abs(su), np.abs(sv)
    per_axis = []
    for a, b, s in ((au, bu, su), (av, bv, sv)):
        f, c = np.floor(a), np.ceil(a)
        step = np.sign(s)
        cell0 = np.where(s < 0.0, c - 1.0, f)
        n = np.where(s > 0.0, np.floor(b) - f, np.where(s < 0.0, c - np.ceil(b), 0.0)).astype(np.int64)
        k0 = np.where(s > 0.0, f + 1.0, cell0)
        line = (s == 0.0) & (a == f)
        per_axis.append((step, cell0, n, k0, line))
    (sx, cx0, nx, kx0, xl), (sy, cy0, ny, ky0, yl) = per_axis
    # crossings of vertical (kind 0) and horizontal (kind 1) grid lines with their order keys
    bx, ix = _ragged(nx)
    by, iy = _ragged(ny)
    keyx = (((kx0[bx] + sx[bx] * ix) - au[bx]) * sx[bx]) * asv[bx]
    keyy = (((ky0[by] + sy[by] * iy) - av[by]) * sy[by]) * asu[by]
    beam = np.concatenate([bx, by])
    key = np.concatenate([keyx, keyy])
    kind = np.concatenate([np.zeros(len(bx), np.int64), np.ones(len(by), np.int64)])
    order = np.lexsort((np.concatenate([ix, iy]), kind, key, beam))
    beam, key, kind = beam[order], key[order], kind[order]
    e = len(beam)
    # a group is one crossing, or an x and a y crossing with the same key (a corner); keys of one
    # kind only tie when the other kind has no crossing (dv == 0 or du == 0), in index order
    new_group = np.ones(e, dtype=bool)
    if e:
        new_group[1:] = (beam[1:] != beam[:-1]) | (key[1:] != key[:-1]) | (kind[1:] == kind[:-1])
    group = np.cumsum(new_group) - 1
    first = np.flatnonzero(new_group)
    size = np.diff(np.append(first, e))
    corner = size[group] == 2
    # crossings of each kind strictly before the event's group, within its beam
    isx = (kind == 0).astype(np.int64)
    cumx = np.cumsum(isx) - isx
    cumy = np.cumsum(1 - isx) - (1 - isx)
    beam_start = np.searchsorted(beam, np.arange(m), side="left")
    start_x = np.zeros(m, np.int64)
    start_y = np.zeros(m, np.int64)
    has = beam_start < e
    start_x[has] = cumx[beam_start[has]]
    start_y[has] = cumy[beam_start[has]]
    nxb = (cumx - start_x[beam])[first][group]
    nyb = (cumy - start_y[beam])[first][group]
    cx = cx0[beam] + sx[beam] * nxb
    cy = cy0[beam] + sy[beam] * nyb
    ex, ey = kind == 0, kind == 1
    parts = [
        (beam[ex], cx[ex] + sx[beam[ex]], cy[ex]),  # x crossing: the next column
        (beam[ey], cx[ey], cy[ey] + sy[beam[ey]]),  # y crossing: the next row
    ]
    sel = ex & corner  # a corner: the diagonal cell too (the x event adds it)
    parts.append((beam[sel], cx[sel] + sx[beam[sel]], cy[sel] + sy[beam[sel]]))
    sel = ex & yl[beam]  # along a horizontal grid line: the row below too
    parts.append((beam[sel], cx[sel] + sx[beam[sel]], cy[sel] - 1.0))
    sel = ey & xl[beam]  # along a vertical grid line: the column left too
    parts.append((beam[sel], cx[sel] - 1.0, cy[sel] + sy[beam[sel]]))
    for pu, pv in ((au, av), (bu, bv)):
        i, c, r = _point_cells(pu, pv)
        parts.append((i, c, r))
    return (np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]),
            np.concatenate([p[2] for p in parts]))


def _cells_numpy(ou, ov, eu, ev, rows, cols):
    """Everything the numpy backend needs: supercover cells ``(beam, flat index)`` on the grid (with
    repeats), per-beam ``end_idx`` (-1 off the grid) and the masks, and the beam counts."""
    W, H = float(cols), float(rows)
    finite, ok, end_on, end_idx, au, av, bu, bv = _prepare_numpy(ou, ov, eu, ev, W, H)
    used = np.flatnonzero(ok)
    b, c, r = _walk_numpy(au[used], av[used], bu[used], bv[used])
    on = (c >= 0) & (c < W) & (r >= 0) & (r < H)
    beam = used[b[on]]
    flat = (r[on] * W + c[on]).astype(np.int64)
    return beam, flat, finite, ok, end_on, end_idx


# ----------------------------------------------------------------------------------------------
# numba kernel
# ----------------------------------------------------------------------------------------------

if HAVE_NUMBA:

    def _make_scan_kernel(MODE):
        """The scan kernel with ``MODE`` fixed at compile time (a closure constant, so numba folds
        the other modes' branches away; numba's cache keys closures by their cell values)."""

        @numba.njit(cache=True)
        def _scan_kernel(ou, ov, ends, hits, gx, gy, res, rows, cols, L, stamp, scan_id,
                         l_hit, l_miss, l_min, l_max, out, counts):  # pragma: no cover
            """All beams of one scan. ``ou, ov``: the origin in grid units; ``ends`` (B, 2) world
            endpoints; ``L``, ``stamp`` flat (rows * cols). ``MODE`` 0 applies the updates (hits first,
            then a miss to each supercover cell not stamped this scan and not the beam's own end
            cell), 1 counts the supercover cells, 2 writes them to ``out`` as (beam, flat index);
            ``counts`` as ``_INTEGRATED``...``_EMITTED``. Nothing is allocated per beam: the point
            cells and a step's corner / grid-line cells go through ``buf``, allocated once per call.
            A beam whose clipped segment stays a cell away from the border (every cell it can touch is
            on the grid) with both components non-zero walks an unrolled loop that steps the flat index
            and needs no bounds check; the others take the general walk. Both emit the same cells."""
            nb = ends.shape[0]
            W = float(cols)
            H = float(rows)
            origin_on = 0.0 <= ou < W and 0.0 <= ov < H
            inf = math.inf
            buf = np.empty(8, dtype=np.int64)
            if MODE == 0:  # hits first: a hit cell is stamped, so no miss of this scan reaches it
                for b in range(nb):
                    if not hits[b]:
                        continue
                    u1 = (ends[b, 0] - gx) / res
                    v1 = (ends[b, 1] - gy) / res
                    if 0.0 <= u1 < W and 0.0 <= v1 < H:  # False for NaN
                        idx = int(math.floor(v1)) * cols + int(math.floor(u1))
                        if stamp[idx] != scan_id:
                            stamp[idx] = scan_id
                            L[idx] = min(max(L[idx] + l_hit, l_min), l_max)
                            counts[_HIT_CELLS] += 1
            n = 0
            for b in range(nb):
                u1 = (ends[b, 0] - gx) / res
                v1 = (ends[b, 1] - gy) / res
                if not (math.isfinite(u1) and math.isfinite(v1)):
                    counts[_INVALID] += 1
                    continue
                end_on = 0.0 <= u1 < W and 0.0 <= v1 < H
                if hits[b] and not end_on:
                    counts[_HITS_OFF_GRID] += 1
                end_idx = int(math.floor(v1)) * cols + int(math.floor(u1)) if end_on else -1
                # Liang-Barsky clipping to [0, W] x [0, H]
                du = u1 - ou
                dv = v1 - ov
                t0 = 0.0
                t1 = 1.0
                ok = True
                if du == 0.0:
                    if ou < 0.0 or ou > W:
                        ok = False
                else:
                    ta = (0.0 - ou) / du
                    tb = (W - ou) / du
                    t0 = max(t0, min(ta, tb))
                    t1 = min(t1, max(ta, tb))
                if dv == 0.0:
                    if ov < 0.0 or ov > H:
                        ok = False
                else:
                    ta = (0.0 - ov) / dv
                    tb = (H - ov) / dv
                    t0 = max(t0, min(ta, tb))
                    t1 = min(t1, max(ta, tb))
                if not ok or t0 > t1:
                    counts[_OFF_GRID] += 1
                    continue
                counts[_INTEGRATED] += 1
                if not (origin_on and end_on):
                    counts[_CLIPPED] += 1
                if t0 > 0.0:
                    au = min(max(ou + t0 * du, 0.0), W)
                    av = min(max(ov + t0 * dv, 0.0), H)
                else:
                    au = ou
                    av = ov
                if t1 < 1.0:
                    bu = min(max(ou + t1 * du, 0.0), W)
                    bv = min(max(ov + t1 * dv, 0.0), H)
                else:
                    bu = u1
                    bv = v1
                # the walk (Amanatides-Woo with exact crossing keys)
                # every cell the walk can emit lies in [floor(min) - 1, floor(max)] on each axis
                inside = (min(au, bu) >= 1.0 and max(au, bu) < W - 1.0 and min(av, bv) >= 1.0
                          and max(av, bv) < H - 1.0)
                su = bu - au
                sv = bv - av
                asu = abs(su)
                asv = abs(sv)
                fu = math.floor(au)
                fv = math.floor(av)
                if su > 0.0:
                    sx = 1
                    cx = int(fu)
                    nx = int(math.floor(bu)) - cx
                    kx = fu + 1.0
                elif su < 0.0:
                    sx = -1
                    cu = math.ceil(au)
                    cx = int(cu) - 1
                    nx = int(cu) - int(math.ceil(bu))
                    kx = cu - 1.0
                else:
                    sx = 0
                    cx = int(fu)
                    nx = 0
                    kx = 0.0
                if sv > 0.0:
                    sy = 1
                    cy = int(fv)
                    ny = int(math.floor(bv)) - cy
                    ky = fv + 1.0
                elif sv < 0.0:
                    sy = -1
                    cv = math.ceil(av)
                    cy = int(cv) - 1
                    ny = int(cv) - int(math.ceil(bv))
                    ky = cv - 1.0
                else:
                    sy = 0
                    cy = int(fv)
                    ny = 0
                    ky = 0.0
                fsx = float(sx)
                fsy = float(sy)
                # the keys ((k - a) s) |d| with one product: s |d| only flips a sign, so the bits agree
                gx_ = fsx * asv
                gy_ = fsy * asu
                xl = sx == 0 and au == fu  # along a vertical grid line: the column left too
                yl = sy == 0 and av == fv  # along a horizontal one: the row below too
                ix = 0
                iy = 0
                ex = (kx - au) * gx_ if nx > 0 else inf
                ey = (ky - av) * gy_ if ny > 0 else inf
                # The emission block ("one cell of beam b") is written out at each place below: a helper
                # taking the arrays costs a reference-count round trip per call, ~10x the cell itself.
                # 1. the cells of the start and end points: their own, and those whose borders they lie on
                #    (the order of emission does not matter: a cell is updated at most once per scan)
                for p in range(2):
                    pu = au if p == 0 else bu
                    pv = av if p == 0 else bv
                    pfu = math.floor(pu)
                    pfv = math.floor(pv)
                    c = int(pfu)
                    r = int(pfv)
                    buf[0] = c
                    buf[1] = r
                    k = 1
                    if pu == pfu:
                        buf[2] = c - 1
                        buf[3] = r
                        k = 2
                    if pv == pfv:
                        buf[2 * k] = c
                        buf[2 * k + 1] = r - 1
                        k += 1
                        if pu == pfu:
                            buf[2 * k] = c - 1
                            buf[2 * k + 1] = r - 1
                            k += 1
                    for j in range(k):
                        c = buf[2 * j]
                        r = buf[2 * j + 1]
                        if 0 <= c < cols and 0 <= r < rows:
                            idx = r * cols + c
                            if MODE == 0:
                                if stamp[idx] != scan_id and idx != end_idx:
                                    stamp[idx] = scan_id
                                    L[idx] = min(max(L[idx] + l_miss, l_min), l_max)
                                    n += 1
                            else:
                                if MODE == 2:
                                    out[n, 0] = b
                                    out[n, 1] = idx
                                n += 1
                # 2. the walk: each crossing enters one cell; a corner adds the two cells beside it
                if sx != 0 and sy != 0 and inside:
                    # the common case: every cell on the grid, so the flat index steps by sx or sy * cols
                    idx = cy * cols + cx
                    dy = sy * cols
                    while ix < nx or iy < ny:
                        if ex < ey:
                            idx += sx
                            ix += 1
                            kx += fsx
                            ex = (kx - au) * gx_ if ix < nx else inf
                        elif ey < ex:
                            idx += dy
                            iy += 1
                            ky += fsy
                            ey = (ky - av) * gy_ if iy < ny else inf
                        else:  # through a corner: both neighbours and the diagonal cell
                            corner = idx
                            for j in range(2):
                                idx = corner + sx if j == 0 else corner + dy
                                if MODE == 0:
                                    if stamp[idx] != scan_id and idx != end_idx:
                                        stamp[idx] = scan_id
                                        L[idx] = min(max(L[idx] + l_miss, l_min), l_max)
                                        n += 1
                                else:
                                    if MODE == 2:
                                        out[n, 0] = b
                                        out[n, 1] = idx
                                    n += 1
                            idx = corner + sx + dy
                            ix += 1
                            iy += 1
                            kx += fsx
                            ky += fsy
                            ex = (kx - au) * gx_ if ix < nx else inf
                            ey = (ky - av) * gy_ if iy < ny else inf
                        if MODE == 0:
                            if stamp[idx] != scan_id and idx != end_idx:
                                stamp[idx] = scan_id
                                L[idx] = min(max(L[idx] + l_miss, l_min), l_max)
                                n += 1
                        else:
                            if MODE == 2:
                                out[n, 0] = b
                                out[n, 1] = idx
                            n += 1
                    continue
                # the general walk: each crossing enters one cell (cx, cy); a corner or a run along a grid
                # line adds cells in buf
                while ix < nx or iy < ny:
                    k = 0
                    if ex < ey:
                        cx += sx
                        if yl:
                            buf[0] = cx
                            buf[1] = cy - 1
                            k = 1
                        ix += 1
                        kx += fsx
                        ex = (kx - au) * gx_ if ix < nx else inf
                    elif ey < ex:
                        cy += sy
                        if xl:
                            buf[0] = cx - 1
                            buf[1] = cy
                            k = 1
                        iy += 1
                        ky += fsy
                        ey = (ky - av) * gy_ if iy < ny else inf
                    else:  # through a corner: both neighbours and the diagonal cell
                        buf[0] = cx + sx
                        buf[1] = cy
                        buf[2] = cx
                        buf[3] = cy + sy
                        k = 2
                        cx += sx
                        cy += sy
                        ix += 1
                        iy += 1
                        kx += fsx
                        ky += fsy
                        ex = (kx - au) * gx_ if ix < nx else inf
                        ey = (ky - av) * gy_ if iy < ny else inf
                    if 0 <= cx < cols and 0 <= cy < rows:
                        idx = cy * cols + cx
                        if MODE == 0:
                            if stamp[idx] != scan_id and idx != end_idx:
                                stamp[idx] = scan_id
                                L[idx] = min(max(L[idx] + l_miss, l_min), l_max)
                                n += 1
                        else:
                            if MODE == 2:
                                out[n, 0] = b
                                out[n, 1] = idx
                            n += 1
                    for j in range(k):
                        c = buf[2 * j]
                        r = buf[2 * j + 1]
                        if 0 <= c < cols and 0 <= r < rows:
                            idx = r * cols + c
                            if MODE == 0:
                                if stamp[idx] != scan_id and idx != end_idx:
                                    stamp[idx] = scan_id
                                    L[idx] = min(max(L[idx] + l_miss, l_min), l_max)
                                    n += 1
                            else:
                                if MODE == 2:
                                    out[n, 0] = b
                                    out[n, 1] = idx
                                n += 1
            if MODE == 0:
                counts[_MISS_CELLS] += n
            else:
                counts[_EMITTED] += n

        return _scan_kernel

    _scan_update = _make_scan_kernel(0)
    _scan_count = _make_scan_kernel(1)
    _scan_fill = _make_scan_kernel(2)


# ----------------------------------------------------------------------------------------------
# the grid
# ----------------------------------------------------------------------------------------------


def _check_prob(name, value, lo, hi):
    v = float(value)
    if not lo < v < hi:
        raise ValueError(f"{name}={value!r} must be in ({lo}, {hi})")
    return v


class OccupancyGrid:
    """A log-odds occupancy grid updated by scans of beams (see the module docstring for the rules).

    Args:
        resolution: cell size in metres (RTAB-Map's ``Grid/CellSize`` default 0.05).
        origin: world (x, y) of the outer corner of cell (0, 0).
        shape: (rows, cols); rows run along y, columns along x.
        p_hit, p_miss: the probabilities whose log-odds a hit / a miss adds (OctoMap's and
            RTAB-Map's defaults 0.7 / 0.4); ``0.5 < p_hit < 1``, ``0 < p_miss < 0.5``.
        p_min, p_max: the clamping bounds (OctoMap / RTAB-Map: 0.1192 / 0.971, here 0.12 / 0.97 as
            the issue states them); ``0 < p_min < 0.5 < p_max < 1``.
        backend: ``"numba"`` (the default; falls back to numpy without numba) or ``"numpy"``.

    Attributes: ``log_odds`` (rows, cols) float64, 0 where unobserved; ``l_hit``, ``l_miss``,
    ``l_min``, ``l_max`` the log-odds of the four probabilities.

    Known cells: free where ``p < free_threshold``, occupied where ``p > occ_threshold``, unknown
    otherwise (compared in log-odds, so a cell never updated, exactly p = 0.5, is unknown). The
    defaults 0.5 / 0.5 are RTAB-Map's and OctoMap's occupancy threshold: one observation makes a
    cell known.
    """

    def __init__(self, resolution: float = 0.05, origin=(0.0, 0.0), shape=(200, 200), p_hit: float = 0.7,
                 p_miss: float = 0.4, p_min: float = 0.12, p_max: float = 0.97, backend: str = "numba"):
        res = float(resolution)
        if not (math.isfinite(res) and res > 0.0):
            raise ValueError(f"resolution={resolution!r} must be a finite number > 0")
        o = np.asarray(origin, dtype=np.float64)
        if o.shape != (2,) or not np.all(np.isfinite(o)):
            raise ValueError(f"origin={origin!r} must be two finite numbers (x, y)")
        try:
            rows, cols = (int(s) for s in shape)
            integral = all(float(s) == int(s) for s in shape)
        except (TypeError, ValueError):
            raise ValueError(f"shape={shape!r} must be two positive integers (rows, cols)") from None
        if not integral or rows < 1 or cols < 1:
            raise ValueError(f"shape={shape!r} must be two positive integers (rows, cols)")
        self.p_hit = _check_prob("p_hit", p_hit, 0.5, 1.0)
        self.p_miss = _check_prob("p_miss", p_miss, 0.0, 0.5)
        self.p_min = _check_prob("p_min", p_min, 0.0, 0.5)
        self.p_max = _check_prob("p_max", p_max, 0.5, 1.0)
        if backend not in _BACKENDS:
            raise ValueError(f"backend={backend!r} is not one of {list(_BACKENDS)}")
        self.resolution = res
        self.origin = (float(o[0]), float(o[1]))
        self.shape = (rows, cols)
        self.backend = backend
        self.l_hit = float(logit(self.p_hit))
        self.l_miss = float(logit(self.p_miss))
        self.l_min = float(logit(self.p_min))
        self.l_max = float(logit(self.p_max))
        self._log_odds = np.zeros(self.shape, dtype=np.float64)
        self._stamp = np.zeros(rows * cols, dtype=np.uint8)  # scan ids 1..255, then cleared
        self._scan_id = 0

    # -- state ---------------------------------------------------------------------------------

    @property
    def log_odds(self) -> np.ndarray:
        """The (rows, cols) log-odds, updated in place by ``integrate_scan``."""
        return self._log_odds

    @log_odds.setter
    def log_odds(self, value) -> None:
        a = np.array(value, dtype=np.float64)
        if a.shape != self.shape or not np.all(np.isfinite(a)):
            raise ValueError(f"log_odds must be finite with shape {self.shape}, got shape {a.shape}")
        self._log_odds = np.ascontiguousarray(a)

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) of the grid (``imshow(..., origin="lower", extent=...)``)."""
        rows, cols = self.shape
        x0, y0 = self.origin
        return (x0, x0 + cols * self.resolution, y0, y0 + rows * self.resolution)

    def copy(self) -> OccupancyGrid:
        """An independent grid with the same parameters and log-odds."""
        new = object.__new__(OccupancyGrid)
        new.__dict__.update(self.__dict__)
        new._log_odds = self._log_odds.copy()
        new._stamp = np.zeros_like(self._stamp)
        new._scan_id = 0
        return new

    # -- coordinates ---------------------------------------------------------------------------

    def world_to_cell(self, xy) -> np.ndarray:
        """(..., 2) int64 [row, col] of the cells containing world points (..., 2) [x, y] (floor;
        no bounds check: see ``in_grid``). Non-finite points raise ``ValueError``."""
        p = np.asarray(xy, dtype=np.float64)
        if p.shape[-1:] != (2,):
            raise ValueError(f"points must have shape (..., 2), got {p.shape}")
        if not np.all(np.isfinite(p)):
            raise ValueError("points must be finite")
        u = np.floor((p[..., 0] - self.origin[0]) / self.resolution)
        v = np.floor((p[..., 1] - self.origin[1]) / self.resolution)
        return np.stack([v, u], axis=-1).astype(np.int64)

    def cell_to_world(self, cells) -> np.ndarray:
        """(..., 2) world [x, y] of the centres of cells (..., 2) [row, col]."""
        c = np.asarray(cells)
        if c.shape[-1:] != (2,):
            raise ValueError(f"cells must have shape (..., 2), got {c.shape}")
        c = c.astype(np.float64)
        x = self.origin[0] + (c[..., 1] + 0.5) * self.resolution
        y = self.origin[1] + (c[..., 0] + 0.5) * self.resolution
        return np.stack([x, y], axis=-1)

    def in_grid(self, cells) -> np.ndarray:
        """Bool mask of the cells (..., 2) [row, col] that lie on the grid."""
        c = np.asarray(cells)
        return (c[..., 0] >= 0) & (c[..., 0] < self.shape[0]) & (c[..., 1] >= 0) & (c[..., 1] < self.shape[1])

    # -- scans ---------------------------------------------------------------------------------

    def _inputs(self, origin_xy, endpoints, hits=None):
        o = np.asarray(origin_xy, dtype=np.float64)
        if o.shape != (2,):
            raise ValueError(f"origin_xy must have shape (2,), got {o.shape}")
        ou = (o[0] - self.origin[0]) / self.resolution
        ov = (o[1] - self.origin[1]) / self.resolution
        if not (np.all(np.isfinite(o)) and math.isfinite(ou) and math.isfinite(ov)):
            raise ValueError(f"origin_xy={o.tolist()} must be finite")
        e = np.ascontiguousarray(endpoints, dtype=np.float64)
        if e.ndim != 2 or e.shape[1] != 2:
            raise ValueError(f"endpoints must have shape (B, 2), got {e.shape}")
        if hits is None:
            h = np.zeros(len(e), dtype=np.bool_)
        else:
            h = np.asarray(hits)
            if h.shape != (len(e),):
                raise ValueError(f"hits must have shape ({len(e)},), got {h.shape}")
            if h.dtype != np.bool_:
                if not np.issubdtype(h.dtype, np.integer) or not np.isin(h, (0, 1)).all():
                    raise ValueError(f"hits must be booleans, got dtype {h.dtype}")
                h = h.astype(np.bool_)
        return float(ou), float(ov), e, np.ascontiguousarray(h)

    def _backend(self, backend):
        backend = self.backend if backend is None else backend
        if backend not in _BACKENDS:
            raise ValueError(f"backend={backend!r} is not one of {list(_BACKENDS)}")
        return "numba" if backend == "numba" and HAVE_NUMBA else "numpy"

    def _grid_units(self, e):
        with np.errstate(over="ignore", invalid="ignore"):
            return (e[:, 0] - self.origin[0]) / self.resolution, (e[:, 1] - self.origin[1]) / self.resolution

    def integrate_scan(self, origin_xy, endpoints, hits, backend: str | None = None) -> ScanUpdate:
        """Integrate one scan: beams from ``origin_xy`` (2,) to ``endpoints`` (B, 2), ``hits`` (B,)
        bool (True: the beam returned from its endpoint; False: a max-range or invalid return, the
        ray is free up to its last cell). Updates ``log_odds`` in place; returns the counts."""
        ou, ov, e, h = self._inputs(origin_xy, endpoints, hits)
        rows, cols = self.shape
        if self._scan_id >= 255:
            self._stamp[:] = 0
            self._scan_id = 0
        self._scan_id += 1
        if self._backend(backend) == "numba":
            counts = np.zeros(8, dtype=np.int64)
            _scan_update(ou, ov, e, h, self.origin[0], self.origin[1], self.resolution, rows, cols,
                         self._log_odds.reshape(-1), self._stamp, self._scan_id, self.l_hit, self.l_miss,
                         self.l_min, self.l_max, _NO_OUT, counts)
            return ScanUpdate(len(e), *counts[:_EMITTED].tolist())
        eu, ev = self._grid_units(e)
        beam, flat, finite, ok, end_on, end_idx = _cells_numpy(ou, ov, eu, ev, rows, cols)
        hit_cells = np.unique(end_idx[h & end_on])
        miss = np.unique(flat[flat != end_idx[beam]])
        miss = np.setdiff1d(miss, hit_cells, assume_unique=True)
        L = self._log_odds.reshape(-1)
        L[hit_cells] = np.minimum(np.maximum(L[hit_cells] + self.l_hit, self.l_min), self.l_max)
        L[miss] = np.minimum(np.maximum(L[miss] + self.l_miss, self.l_min), self.l_max)
        origin_on = 0.0 <= ou < cols and 0.0 <= ov < rows
        return ScanUpdate(
            beams=len(e),
            integrated=int(ok.sum()),
            invalid=int((~finite).sum()),
            off_grid=int((finite & ~ok).sum()),
            clipped=int((ok & ~end_on).sum()) if origin_on else int(ok.sum()),
            hits_off_grid=int((h & finite & ~end_on).sum()),
            hit_cells=len(hit_cells),
            miss_cells=len(miss),
        )

    def ray_cells(self, origin_xy, endpoints, backend: str | None = None):
        """The on-grid supercover cells of each beam's (clipped) segment, endpoint cell included.

        Returns ``(beam, row, col)`` int64 arrays, unique per beam, sorted by (beam, row, col);
        beams with non-finite endpoints or off the grid have none. The grid is not changed."""
        ou, ov, e, _ = self._inputs(origin_xy, endpoints)
        rows, cols = self.shape
        if self._backend(backend) == "numba":
            counts = np.zeros(8, dtype=np.int64)
            args = (ou, ov, e, np.zeros(len(e), np.bool_), self.origin[0], self.origin[1], self.resolution, rows,
                    cols, self._log_odds.reshape(-1), self._stamp, -1, self.l_hit, self.l_miss, self.l_min,
                    self.l_max)
            _scan_count(*args, np.empty((0, 2), np.int64), counts)
            out = np.empty((counts[_EMITTED], 2), np.int64)
            counts[:] = 0
            _scan_fill(*args, out, counts)
            beam, flat = out[:, 0], out[:, 1]
        else:
            eu, ev = self._grid_units(e)
            beam, flat = _cells_numpy(ou, ov, eu, ev, rows, cols)[:2]
        key = np.unique(beam * (rows * cols) + flat)
        beam, flat = np.divmod(key, rows * cols)
        return beam, flat // cols, flat % cols

    # -- views ---------------------------------------------------------------------------------

    def probability(self) -> np.ndarray:
        """(rows, cols) occupancy probabilities ``p = 1 / (1 + exp(-L))``."""
        return expit(self._log_odds)

    def entropy(self) -> np.ndarray:
        """(rows, cols) cell entropies ``-p log p - (1 - p) log(1 - p)`` in nats (log 2 unknown)."""
        L = self._log_odds
        return np.logaddexp(0.0, L) - expit(L) * L

    def total_entropy(self) -> float:
        """The sum of the cell entropies (nats)."""
        return float(self.entropy().sum())

    def _thresholds(self, free_threshold, occ_threshold):
        f = _check_prob("free_threshold", free_threshold, 0.0, 1.0)
        o = _check_prob("occ_threshold", occ_threshold, 0.0, 1.0)
        if f > o:
            raise ValueError(f"free_threshold={free_threshold!r} must be <= occ_threshold={occ_threshold!r}")
        return float(logit(f)), float(logit(o))

    def tri_state(self, free_threshold: float = 0.5, occ_threshold: float = 0.5) -> np.ndarray:
        """(rows, cols) int8: 1 occupied (``p > occ_threshold``), 0 free (``p < free_threshold``),
        -1 unknown (otherwise, e.g. never observed)."""
        lf, lo = self._thresholds(free_threshold, occ_threshold)
        L = self._log_odds
        out = np.full(self.shape, -1, dtype=np.int8)
        out[L < lf] = 0
        out[L > lo] = 1
        return out

    def known_mask(self, free_threshold: float = 0.5, occ_threshold: float = 0.5) -> np.ndarray:
        """(rows, cols) bool: free or occupied under the thresholds of ``tri_state``."""
        lf, lo = self._thresholds(free_threshold, occ_threshold)
        return (self._log_odds < lf) | (self._log_odds > lo)

    def coverage(self, free_threshold: float = 0.5, occ_threshold: float = 0.5, mask=None) -> float:
        """The fraction of known cells, over the whole grid or over the cells where ``mask``
        (rows, cols) is True (e.g. the explorable area); 0 for an empty mask. The known area in
        m^2 is ``known_mask().sum() * resolution ** 2``."""
        known = self.known_mask(free_threshold, occ_threshold)
        if mask is None:
            return float(known.mean())
        m = np.asarray(mask, dtype=bool)
        if m.shape != self.shape:
            raise ValueError(f"mask must have shape {self.shape}, got {m.shape}")
        n = int(m.sum())
        return float((known & m).sum() / n) if n else 0.0

    def __repr__(self) -> str:
        return (f"OccupancyGrid(resolution={self.resolution}, origin={self.origin}, shape={self.shape}, "
                f"p_hit={self.p_hit}, p_miss={self.p_miss}, p_min={self.p_min}, p_max={self.p_max})")
