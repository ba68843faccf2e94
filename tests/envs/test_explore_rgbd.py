"""The RGB-D rig of ExploreRooms (navzoo.envs.explore.rgbd): furniture placement and rendered depth."""

from __future__ import annotations

import gc
import math
import pickle
import subprocess
import sys

import numpy as np
import pytest

from navzoo.core.geometry import point_box_distance, point_segment_distance
from navzoo.envs.explore.layouts import Layout, generate_layout
from navzoo.envs.explore.rgbd import (
    PIECE_CLEARANCE,
    TABLE_HEIGHT,
    WALL_CLEARANCE,
    WALL_THICKNESS,
    DepthRig,
    Furniture,
    furnish,
    kinect_mounts,
)
from navzoo.estimators.mapping import depth_to_points

pytest.importorskip("pybullet")

FACE = WALL_THICKNESS / 2  # a wall's faces lie this far in front of its segment


def _box_room(w, h, start):
    walls = [[0, 0, w, 0], [w, 0, w, h], [w, h, 0, h], [0, h, 0, 0]]
    return Layout.from_walls(walls, (w, h), start)


def _points(rig, depth, mount, pose):
    pts, counts = depth_to_points(depth, rig.fov_deg, mount, pose, min_range=rig.near, max_range=rig.far,
                                  backend="numpy")
    return pts, counts


def _boundary(rect, n=25):
    t = np.linspace(0.0, 1.0, n)
    x0, y0, x1, y1 = rect
    xs, ys = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
    return np.concatenate([np.stack([xs, np.full(n, y0)], 1), np.stack([xs, np.full(n, y1)], 1),
                           np.stack([np.full(n, x0), ys], 1), np.stack([np.full(n, x1), ys], 1)])


def _rect_segments(rect):
    x0, y0, x1, y1 = rect
    return np.array([[x0, y0, x1, y0], [x1, y0, x1, y1], [x1, y1, x0, y1], [x0, y1, x0, y0]])


# depth ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("theta, distance", [(0.0, 5.0 - FACE), (math.pi / 2, 2.0 - FACE), (math.pi, 1.0 - FACE)])
def test_centre_pixels_read_the_analytic_wall_distance(theta, distance):
    rig = DepthRig(_box_room(6.0, 4.0, (1.0, 2.0, 0.0)), None, [(0.0, 0.0, 0.4, 0.0, 0.0)])
    depth = rig.render((1.0, 2.0, theta))
    assert depth.shape == (1, 120, 160) and depth.dtype == np.float32
    centre = depth[0, 59:61, 79:81]  # the principal point (79.5, 59.5) lies between these four
    np.testing.assert_allclose(centre, distance, atol=0.01)
    rig.close()


def test_centre_pixel_at_640_by_480():
    rig = DepthRig(_box_room(6.0, 4.0, (1.0, 2.0, 0.0)), None, [(0.1, 0.0, 0.45, 0.0, 0.0)], width=640, height=480)
    depth = rig.render((1.0, 2.0, 0.0))
    assert depth.shape == (1, 480, 640)
    np.testing.assert_allclose(depth[0, 239:241, 319:321], 4.9 - FACE, atol=0.01)
    rig.close()


def test_depth_to_points_puts_walls_on_their_planes_and_the_floor_at_zero():
    w, h = 6.0, 8.0
    pose = (3.0, 4.0, 0.0)
    mounts = [(0.1, 0.0, 0.45, 0.0, 0.0), (0.0, -0.1, 0.3, -math.pi / 2, 0.2)]
    rig = DepthRig(_box_room(w, h, pose), None, mounts)
    depths = rig.render(pose)
    # front camera: the wall x = w - FACE and the floor; side camera: the wall y = FACE and the floor
    for depth, mount, axis, plane in zip(depths, mounts, (0, 1), (w - FACE, FACE)):
        pts, counts = _points(rig, depth, mount, pose)
        assert counts.valid == depth.size  # every pixel sees the wall or the floor
        on_wall = np.abs(pts[:, axis] - plane) < 0.1
        wall, floor = pts[on_wall & (pts[:, 2] > 0.05)], pts[~on_wall]
        assert len(wall) > 0.2 * len(pts) and len(floor) > 0.2 * len(pts)
        assert np.median(np.abs(wall[:, axis] - plane)) < 0.02
        assert np.abs(floor[:, 2]).max() < 0.02
        assert np.median(np.abs(floor[:, 2])) < 0.005


def test_oblique_pose_every_point_lies_on_a_surface():
    w, h = 6.0, 5.0
    pose = (2.2, 1.7, 0.7)
    mounts = kinect_mounts()
    rig = DepthRig(_box_room(w, h, pose), None, mounts)
    for depth, mount in zip(rig.render(pose), mounts):
        pts, _ = _points(rig, depth, mount, pose)
        x, y, z = pts.T
        err = np.min(np.abs(np.stack([x - FACE, x - (w - FACE), y - FACE, y - (h - FACE), z])), axis=0)
        assert np.median(err) < 0.005 and np.quantile(err, 0.99) < 0.02


def test_table_top_reads_its_height():
    table = (2.0, 1.5, 3.2, 2.3)
    furniture = Furniture(tables=[table])
    layout = _box_room(5.0, 4.0, (0.8, 0.8, 0.0))
    down = (0.0, 0.0, 2.0, 0.0, math.pi / 2)  # a camera 2 m up looking straight down
    rig = DepthRig(layout, furniture, [down])
    pose = (2.6, 1.9, 0.0)  # above the table's centre
    depth = rig.render(pose)[0]
    np.testing.assert_allclose(depth[59:61, 79:81], 2.0 - TABLE_HEIGHT, atol=0.01)
    pts, _ = _points(rig, depth, down, pose)
    inner = point_box_distance(pts[:, :2], np.array([table]) + (0.1, 0.1, -0.1, -0.1))[0][:, 0] == 0
    assert inner.sum() > 100
    np.testing.assert_allclose(pts[inner, 2], TABLE_HEIGHT, atol=0.01)
    outside = point_box_distance(pts[:, :2], np.array([table]) + (-0.1, -0.1, 0.1, 0.1))[0][:, 0] > 0
    np.testing.assert_allclose(pts[outside, 2], 0.0, atol=0.01)  # the floor around it


def test_a_level_camera_sees_under_the_table_and_the_box_lid_at_its_height():
    furniture = Furniture(tables=[(3.0, 1.0, 4.0, 3.0)], boxes=[(2.0, 1.8, 2.4, 2.2)], box_heights=[0.3])
    rig = DepthRig(_box_room(6.0, 4.0, (0.8, 2.0, 0.0)), furniture, [(0.0, 0.0, 0.6, 0.0, 0.45)])
    pts, _ = _points(rig, rig.render((0.8, 2.0, 0.0))[0], rig.mounts[0], (0.8, 2.0, 0.0))
    lid = point_box_distance(pts[:, :2], np.array([[2.05, 1.85, 2.35, 2.15]]))[0][:, 0] == 0
    assert lid.sum() > 20
    np.testing.assert_allclose(pts[lid, 2], 0.3, atol=0.01)
    under = point_box_distance(pts[:, :2], np.array([[3.2, 1.2, 3.8, 2.8]]))[0][:, 0] == 0
    assert under.sum() > 20 and np.abs(pts[under, 2]).max() < 0.01  # floor under the top, between the legs


def test_no_surface_within_far_reads_zero():
    layout = Layout.from_walls(np.zeros((0, 4)), (10.0, 10.0), (5.0, 5.0, 0.0))
    rig = DepthRig(layout, None, [(0.0, 0.0, 0.5, 0.0, 0.0)], far=6.0)
    depth = rig.render((5.0, 5.0, 0.0))[0]
    assert (depth[:60] == 0).all()  # sky above the horizon
    assert (depth[-1] > 0).all() and depth.max() < 6.0  # floor close below; the floor beyond far is 0
    assert (depth == 0).mean() > 0.5


# furniture -----------------------------------------------------------------------------------------
LAYOUTS = [generate_layout("rooms", (10.0, 10.0), 3), generate_layout("office", (14.0, 8.0), 5),
           generate_layout("open", (10.0, 8.0), 7), _box_room(8.0, 6.0, (1.0, 1.0, 0.0))]


def test_furnish_is_seeded():
    layout = LAYOUTS[0]
    a, b = furnish(layout, 11), furnish(layout, np.random.default_rng(11))
    assert a == b and a != furnish(layout, 12)
    assert len(a.tables) >= 1 and len(a.boxes) >= 1


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda lay: lay.kind)
@pytest.mark.parametrize("seed", [0, 1])
def test_furnish_keeps_the_clearances(layout, seed):
    f = furnish(layout, seed)
    pieces = np.concatenate([f.tables, f.boxes])
    assert len(pieces) >= 1
    if len(layout.rooms):
        assert len(f.tables) <= len(layout.rooms) and len(f.boxes) <= len(layout.rooms)
    walls = np.asarray(layout.walls)
    for k, rect in enumerate(pieces):
        edge = _boundary(rect)
        assert point_segment_distance(edge, walls).min() >= WALL_CLEARANCE - 1e-9
        ends = walls.reshape(-1, 2)
        assert point_box_distance(ends, rect[None])[0].min() > 0  # no wall starts inside a piece
        assert point_box_distance(np.array(layout.start[:2]), rect[None])[0][0] >= PIECE_CLEARANCE - 1e-9
        for other in pieces[k + 1:]:
            assert point_segment_distance(edge, _rect_segments(other)).min() >= PIECE_CLEARANCE - 1e-9
    assert ((f.box_heights >= 0.15) & (f.box_heights <= 0.4)).all()
    assert f.table_height == TABLE_HEIGHT


def test_explicit_counts_and_a_piece_that_cannot_fit():
    layout = _box_room(8.0, 6.0, (1.0, 1.0, 0.0))
    f = furnish(layout, 0, n_tables=2, n_boxes=3)
    assert (len(f.tables), len(f.boxes)) == (2, 3)
    tiny = _box_room(2.0, 2.0, (1.0, 1.0, 0.0))
    with pytest.raises(ValueError, match="n_tables"):
        furnish(tiny, 0, n_tables=1)
    assert furnish(tiny, 0) == Furniture()  # defaults leave out what does not fit
    with pytest.raises(ValueError, match="n_boxes"):
        furnish(layout, 0, n_boxes=-1)


def test_collision_segments_cover_boxes_and_legs_not_table_tops():
    f = Furniture(tables=[(1.0, 1.0, 2.0, 1.6)], boxes=[(3.0, 3.0, 3.4, 3.5)], box_heights=[0.3])
    seg = f.collision_segments()
    assert seg.shape == (4 + 16, 4)
    for leg in f.legs():
        assert point_segment_distance(_boundary(leg, 5), seg).min(axis=1).max() < 1e-12
    assert point_segment_distance(_boundary(f.boxes[0], 5), seg).min(axis=1).max() < 1e-12
    assert point_segment_distance(np.array([1.5, 1.0]), seg).min() > 0.4  # mid edge of the top: passable
    tall = f.collision_segments(robot_height=0.8)  # a robot reaching the top's underside hits its edges
    assert tall.shape == (4 + 16 + 4, 4) and point_segment_distance(np.array([1.5, 1.0]), tall).min() < 1e-12
    np.testing.assert_allclose(f.legs()[0], [1.0, 1.0, 1.05, 1.05])


# arguments, lifetime ---------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, name", [({"width": 0}, "width"), ({"height": 0}, "height"),
                                          ({"fov_deg": 0.0}, "fov_deg"), ({"fov_deg": 180.0}, "fov_deg"),
                                          ({"mounts": []}, "mounts"), ({"mounts": [(0, 0, 0.4, 0)]}, "mounts"),
                                          ({"near": 5.0, "far": 2.0}, "near"), ({"far": float("nan")}, "far")])
def test_bad_arguments_raise_naming_them(kwargs, name):
    args = {"layout": _box_room(4.0, 4.0, (1.0, 1.0, 0.0)), "furniture": None, "mounts": kinect_mounts(), **kwargs}
    with pytest.raises(ValueError, match=name):
        DepthRig(**args)


def test_bad_furniture_raises():
    with pytest.raises(ValueError, match="box_heights"):
        Furniture(boxes=[(0, 0, 1, 1)], box_heights=[])
    with pytest.raises(ValueError, match="tables"):
        Furniture(tables=[(1, 1, 0, 2)])


def test_pickle_close_and_del():
    layout = LAYOUTS[0]
    rig = DepthRig(layout, furnish(layout, 0), kinect_mounts())
    copy = pickle.loads(pickle.dumps(rig))
    np.testing.assert_array_equal(copy.render(layout.start), rig.render(layout.start))
    rig.close()
    rig.close()
    with pytest.raises(RuntimeError, match="close"):
        rig.render(layout.start)
    closed = pickle.loads(pickle.dumps(rig))
    with pytest.raises(RuntimeError):
        closed.render(layout.start)
    del rig, copy, closed
    gc.collect()


def test_importing_the_module_does_not_import_pybullet():
    code = "import sys, navzoo.envs.explore.rgbd; print('pybullet' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "False"


def test_rgbd_sensor_in_the_env_and_the_map_wrapper():
    """sensor="rgbd": depth images in the observation, furniture blocks the robot and the ground truth, and
    ExplorationMap's point-cloud path maps the room (spin on the spot at the start)."""
    import gymnasium as gym

    import navzoo  # noqa: F401
    from navzoo.core.geometry import point_segment_distance
    from navzoo.wrappers import ExplorationMap

    env = ExplorationMap(gym.make("ExploreRooms-v0", sensor="rgbd", max_steps=30))
    obs, info = env.reset(seed=2_000_003)
    inner = env.unwrapped
    assert env.observation_space.contains(obs) and obs["depth"].shape == (2, 120, 160)
    assert ((obs["depth"] == 0) | ((obs["depth"] >= 0.5) & (obs["depth"] <= 5.0))).all()
    legs = inner.furniture.collision_segments(0.5)
    assert len(legs) and len(inner._walls) == len(inner.layout.walls) + len(legs)
    # no explorable cell centre lies inside a box
    res = inner.config.resolution
    ii, jj = np.nonzero(inner.ground_truth()["explorable"])
    centres = np.stack([(jj + 0.5) * res, (ii + 0.5) * res], -1)
    for x0, y0, x1, y1 in inner.furniture.boxes:
        assert not ((centres[:, 0] > x0) & (centres[:, 0] < x1) & (centres[:, 1] > y0) & (centres[:, 1] < y1)).any()
    for _ in range(30):
        obs, _, terminated, truncated, info = env.step(np.array([-1.0, 1.0], np.float32))
        if terminated or truncated:
            break
    assert info["map_accuracy"] >= 0.98 and info["map_coverage"] > 0.1
    assert point_segment_distance(info["robot_pose"][:2], inner._walls).min() > inner.config.robot_radius
    env.close()
