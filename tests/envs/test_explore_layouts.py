"""The exploration layouts: seeding, reachability, room and door sizes, user maps, bad input.

Door widths are measured from the wall segments themselves (gaps between collinear
axis-aligned pieces), not from the generator's bookkeeping; reachability is checked against
the room boxes and the free raster.
"""

from __future__ import annotations

import dataclasses
import math
import pickle
from collections import defaultdict

import numpy as np
import pytest

from navzoo.core.geometry import min_point_segment_distance
from navzoo.envs.explore.layouts import KINDS, MIN_DOOR, MIN_ROOM, ROBOT_RADIUS, START_MARGIN, Layout, generate_layout

RES = 0.05
CASES = [
    ("rooms", 10.0, 0),
    ("rooms", 10.0, 1),
    ("rooms", (15.0, 9.0), 2),
    ("office", (20.0, 10.0), 0),
    ("office", (9.0, 14.0), 1),  # tall: the corridor runs along y
    ("open", 10.0, 0),
    ("open", (12.0, 7.0), 3),
]


def axis_lines(walls, tol=1e-9):
    """{(vertical, fixed coordinate): merged [lo, hi] intervals} of the axis-aligned walls."""
    lines = defaultdict(list)
    for x0, y0, x1, y1 in walls:
        if abs(x0 - x1) < tol:
            lines[(True, round(x0, 9))].append(sorted((y0, y1)))
        elif abs(y0 - y1) < tol:
            lines[(False, round(y0, 9))].append(sorted((x0, x1)))
    merged = {}
    for key, ivs in lines.items():
        ivs.sort()
        out = [list(ivs[0])]
        for lo, hi in ivs[1:]:
            if lo <= out[-1][1] + tol:
                out[-1][1] = max(out[-1][1], hi)
            else:
                out.append([lo, hi])
        merged[key] = out
    return merged


def door_gaps(walls):
    """[(vertical, fixed, lo, hi)] of the gaps between collinear wall pieces."""
    gaps = []
    for (vertical, fixed), ivs in axis_lines(walls).items():
        gaps += [(vertical, fixed, a[1], b[0]) for a, b in zip(ivs[:-1], ivs[1:])]
    return gaps


def cells_in_box(layout, box, res=RES):
    free = layout.raster(res)
    ny, nx = free.shape
    xc, yc = (np.arange(nx) + 0.5) * res, (np.arange(ny) + 0.5) * res
    inside = ((xc > box[0]) & (xc < box[2]))[None, :] & ((yc > box[1]) & (yc < box[3]))[:, None]
    return inside


@pytest.fixture(scope="module")
def layouts():
    return {(k, str(s), seed): generate_layout(k, s, seed) for k, s, seed in CASES}


def test_same_seed_same_layout_different_seeds_differ():
    for kind in KINDS:
        a = generate_layout(kind, 10.0, 7)
        assert a == generate_layout(kind, 10.0, 7)
        assert a == generate_layout(kind, 10.0, np.random.default_rng(7))
        others = [generate_layout(kind, 10.0, s) for s in range(5)]
        for i in range(5):
            for j in range(i):
                assert others[i] != others[j], (kind, i, j)
                assert not np.array_equal(others[i].walls, others[j].walls) or others[i].start != others[j].start


def test_every_room_is_explorable_and_nothing_else_is_missing(layouts):
    for (kind, size, seed), lay in layouts.items():
        free, expl = lay.raster(RES), lay.explorable(RES)
        assert not (expl & ~free).any(), (kind, size, seed)
        # every free cell of these connected layouts is reachable, room corners included
        np.testing.assert_array_equal(expl, free, err_msg=f"{kind} {size} {seed}")
        assert (kind == "open") == (len(lay.rooms) == 0)
        for box in lay.rooms:
            inside = cells_in_box(lay, box)
            assert (expl[inside & free]).all(), (kind, seed, box)
            assert (inside & free).sum() > 0.8 * (box[2] - box[0]) * (box[3] - box[1]) / RES**2


def test_rooms_at_least_2_m_and_doors_at_least_0_8_m(layouts):
    for (kind, _, seed), lay in layouts.items():
        if kind == "open":
            continue
        rooms = lay.rooms
        assert (rooms[:, 2] - rooms[:, 0] >= MIN_ROOM - 1e-9).all()
        assert (rooms[:, 3] - rooms[:, 1] >= MIN_ROOM - 1e-9).all()
        gaps = door_gaps(lay.walls)
        widths = np.array([hi - lo for _, _, lo, hi in gaps])
        assert len(gaps) and (widths >= MIN_DOOR).all()
        np.testing.assert_allclose(widths, 0.9, atol=1e-9)  # the default door
        lines = axis_lines(lay.walls)
        if kind == "rooms":
            nrooms = len(rooms)
            # a spanning tree has nrooms - 1 doors; the extras are a quarter of the other edges
            xs = sorted({f for v, f in lines if v})
            ys = sorted({f for v, f in lines if not v})
            assert np.diff(xs).min() >= MIN_ROOM - 1e-9 and np.diff(ys).min() >= MIN_ROOM - 1e-9
            nx, ny = len(xs) - 1, len(ys) - 1
            assert nx * ny == nrooms
            edges = (nx - 1) * ny + nx * (ny - 1)
            assert len(gaps) == (nrooms - 1) + round(0.25 * (edges - (nrooms - 1)))
        else:  # office: one door per room, on the corridor side, inside the room's span
            assert len(gaps) == len(rooms)
            for vertical, fixed, lo, hi in gaps:
                # (wall coordinate, span along the wall) of each room: x-sides for vertical walls
                sides = [((r[0], r[2]), (r[1], r[3])) if vertical else ((r[1], r[3]), (r[0], r[2])) for r in rooms]
                owners = [
                    k
                    for k, (fixeds, (a, b)) in enumerate(sides)
                    if fixed in {round(f, 9) for f in fixeds} and a + 0.3 - 1e-9 <= lo and hi <= b - 0.3 + 1e-9
                ]
                assert len(owners) == 1, (seed, fixed, lo, hi)


def test_spanning_tree_doors_alone_connect_every_room_and_door_width_is_a_parameter():
    for seed in range(3):
        lay = generate_layout("rooms", 12.0, seed, extra_doors=0, door_width=0.8)
        gaps = door_gaps(lay.walls)
        assert len(gaps) == len(lay.rooms) - 1
        assert all(hi - lo >= MIN_DOOR - 1e-9 for *_, lo, hi in gaps)
        np.testing.assert_array_equal(lay.explorable(RES), lay.raster(RES))


def test_start_is_free_with_clearance(layouts):
    for lay in layouts.values():
        x, y, theta = lay.start
        w, h = lay.size
        assert 0 < x < w and 0 < y < h and -math.pi <= theta <= math.pi
        assert min_point_segment_distance(np.array([x, y]), lay.walls) >= ROBOT_RADIUS + START_MARGIN
        i, j = lay.cell_of((x, y), RES)
        assert lay.raster(RES)[i, j]
    office = layouts[("office", str((20.0, 10.0)), 0)]
    ys = sorted({round(s[1], 9) for s in office.walls if abs(s[1] - s[3]) < 1e-12} - {0.0, 10.0})
    assert ys[0] < office.start[1] < ys[-1]  # in the corridor


def test_sealed_room_is_excluded_from_the_explorable_area():
    base = generate_layout("rooms", 10.0, 4)
    sx, sy = base.start[:2]
    # a closed 1.2 m box in the room farthest from the start
    room = max(base.rooms, key=lambda r: math.hypot((r[0] + r[2]) / 2 - sx, (r[1] + r[3]) / 2 - sy))
    cx, cy = (room[0] + room[2]) / 2, (room[1] + room[3]) / 2
    box = [cx - 0.6, cy - 0.6, cx + 0.6, cy + 0.6]
    sealed = [
        [box[0], box[1], box[2], box[1]],
        [box[2], box[1], box[2], box[3]],
        [box[2], box[3], box[0], box[3]],
        [box[0], box[3], box[0], box[1]],
    ]
    lay = Layout.from_walls(np.vstack([base.walls, sealed]), base.size, base.start)
    free, expl = lay.raster(RES), lay.explorable(RES)
    inside = cells_in_box(lay, box)
    assert (free & inside).sum() > 300  # the sealed room has floor ...
    assert not (expl & inside).any()  # ... none of it explorable
    np.testing.assert_array_equal(expl, free & ~inside)


def test_walls_are_watertight_for_oblique_and_full_partitions():
    size = (10.0, 6.0)
    outer = [[0, 0, 10, 0], [10, 0, 10, 6], [10, 6, 0, 6], [0, 6, 0, 0]]
    diamond = [[7, 1.5, 8.5, 3], [8.5, 3, 7, 4.5], [7, 4.5, 5.5, 3], [5.5, 3, 7, 1.5]]  # 45 deg walls
    lay = Layout.from_walls(outer + diamond, size, (2.0, 3.0, 0.0))
    expl, free = lay.explorable(RES), lay.raster(RES)
    i, j = lay.cell_of((7.0, 3.0), RES)
    ny, nx = free.shape
    xc, yc = (np.arange(nx) + 0.5) * RES, (np.arange(ny) + 0.5) * RES
    inside = np.abs(xc[None, :] - 7.0) + np.abs(yc[:, None] - 3.0) < 1.5  # the diamond's floor
    assert free[i, j] and (free & inside).sum() > 1500
    assert not (expl & inside).any()
    np.testing.assert_array_equal(expl, free & ~inside)
    # the diamond's inside is sealed: 8-connectivity would leak through its diagonal walls
    from scipy import ndimage

    lab8, _ = ndimage.label(free, structure=np.ones((3, 3)))
    assert lab8[i, j] == lab8[lay.cell_of((2.0, 3.0), RES)]
    # a full wall at x = 6 seals the right part; a door opens it
    wall = Layout.from_walls(outer + [[6, 0, 6, 6]], size, (2.0, 3.0))
    door = Layout.from_walls(outer + [[6, 0, 6, 2.5], [6, 3.4, 6, 6]], size, (2.0, 3.0))
    right = cells_in_box(wall, (6.1, 0.1, 9.9, 5.9))
    assert not (wall.explorable(RES) & right).any()
    assert door.explorable(RES)[right].all()


def test_a_gap_narrower_than_the_robot_is_not_a_door():
    size = (10.0, 6.0)
    outer = [[0, 0, 10, 0], [10, 0, 10, 6], [10, 6, 0, 6], [0, 6, 0, 0]]
    lay = Layout.from_walls(outer + [[6, 0, 6, 2.85], [6, 3.15, 6, 6]], size, (2.0, 3.0))  # 0.3 m < 0.36 m
    expl, free = lay.explorable(RES), lay.raster(RES)
    right = cells_in_box(lay, (6.0, 0.0, 10.0, 6.0))
    from scipy import ndimage

    lab4, _ = ndimage.label(free)
    assert lab4[lay.cell_of((8.0, 3.0), RES)] == lab4[lay.cell_of((2.0, 3.0), RES)]  # the raster connects
    near_gap = cells_in_box(lay, (6.0, 2.3, 6.5, 3.7))
    assert (expl & right & ~near_gap).sum() == 0  # only the mouth of the gap counts
    assert (free & right).sum() > 5000


def test_raster_convention_half_cell_walls_and_rows_along_y():
    lay = Layout.from_walls([[0.52, 0.0, 0.52, 1.0], [0.0, 0.72, 2.0, 0.72]], (2.0, 1.0), (1.5, 0.3))
    free = lay.raster(0.1)
    assert free.shape == (10, 20)  # (rows along y, columns along x)
    assert not free[2, 5] and free[2, 4]  # centre x 0.55 is 0.03 from the wall, 0.45 is 0.07
    assert not free[7, 15] and free[6, 15] and free[8, 15]  # y = 0.72 blocks row 7 only
    # a wall exactly half a cell from two centres blocks both (the threshold is inclusive)
    lay2 = Layout.from_walls([[1.0, 0.0, 1.0, 1.0]], (2.0, 1.0), (0.5, 0.5))
    assert not lay2.raster(0.1)[:, 9:11].any() and lay2.raster(0.1)[:, [8, 11]].all()
    # the raster is a fresh copy each call
    free[:] = False
    assert lay.raster(0.1).any()


def test_layouts_are_frozen_readonly_and_picklable():
    lay = generate_layout("office", (12.0, 8.0), 3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        lay.start = (1.0, 1.0, 0.0)
    with pytest.raises(ValueError):
        lay.walls[0, 0] = 5.0
    lay.explorable(RES)  # fills the raster cache, which pickling leaves out
    blob = pickle.dumps(lay)
    assert len(blob) < 20_000 and pickle.loads(blob) == lay


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: generate_layout("maze", 10, 0), "maze"),
        (lambda: generate_layout("rooms", -3, 0), "size"),
        (lambda: generate_layout("rooms", float("nan"), 0), "size"),
        (lambda: generate_layout("rooms", (10, 200), 0), "size"),
        (lambda: generate_layout("rooms", 10, "seven"), "seven"),
        (lambda: generate_layout("rooms", 10, -1), "-1"),
        (lambda: generate_layout("rooms", 10, True), "True"),
        (lambda: generate_layout("rooms", 10, 0, door_width=0.5), "door_width=0.5"),
        (lambda: generate_layout("rooms", 10, 0, room_size=(1.0, 4.0)), "room_size"),
        (lambda: generate_layout("rooms", 10, 0, doors=3), "doors"),
        (lambda: generate_layout("rooms", 10, 0, extra_doors=1.5), "extra_doors=1.5"),
        (lambda: generate_layout("open", 10, 0, corridor_width=2.0), "corridor_width"),
        (lambda: generate_layout("office", (10, 4), 0), "short side"),
        (lambda: Layout.from_walls([[0, 0, 1, 1], [0, float("nan"), 1, 1]], 5, (3, 3, 0)), r"walls\[1\].*nan"),
        (lambda: Layout.from_walls([[0, 0, 1, 1], [2, 2, 2, 2]], 5, (3, 3, 0)), r"walls\[1\].*degenerate"),
        (lambda: Layout.from_walls([[0, 0, 6, 1]], 5, (3, 3, 0)), r"walls\[0\].*leaves"),
        (lambda: Layout.from_walls([[0, 0, 1]], 5, (3, 3, 0)), r"shape \(1, 3\)"),
        (lambda: Layout.from_walls([[0, 0, 4, 0]], 5, (2, 0.1, 0)), r"start \(2, 0.1\).*inside a wall"),
        (lambda: Layout.from_walls([[0, 0, 4, 0]], 5, (2, float("inf"), 0)), "start.*not finite"),
        (lambda: Layout.from_walls([[0, 0, 4, 0]], 5, (7, 2, 0)), r"start \(7, 2\).*outside"),
        (lambda: Layout.from_walls([[0, 0, 4, 0]], (5, 0), (2, 2, 0)), "size"),
        (lambda: generate_layout("open", 10, 0).raster(0.0), "resolution=0.0"),
        (lambda: generate_layout("open", 10, 0).raster(float("nan")), "resolution=nan"),
        (lambda: generate_layout("open", 10, 0).explorable(RES, start=(0.1, 5.0)), r"start \(0.1, 5\)"),
    ],
)
def test_bad_inputs_raise_naming_the_value(call, match):
    with pytest.raises(ValueError, match=match):
        call()
