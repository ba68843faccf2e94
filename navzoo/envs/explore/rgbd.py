"""The RGB-D rig of ExploreRooms' ``sensor="rgbd"``: furniture and two rendered depth cameras (issue 57, paper 003).

``furnish(layout, rng)`` places seeded ``Furniture`` in a ``Layout``: tables (top at
``table_height`` 0.72 m, a 0.03 m slab on four 0.05 m square legs at the corners) and low boxes
(0.15-0.4 m high), axis-aligned. Each piece keeps ``WALL_CLEARANCE`` (0.6 m) from every wall, so
doors and corridors stay passable, and ``PIECE_CLEARANCE`` (0.8 m) from the start and from every
other piece. By default every room of the layout gets one table and one box (a room too small or
too crowded for a piece after ``ATTEMPTS`` draws gets none); a layout without rooms gets
``max(1, round(w h / 25))`` of each anywhere in the box. Explicit ``n_tables`` / ``n_boxes`` put
each piece in a random room (or anywhere) and raise ``ValueError`` when one does not fit. Sizes
(ours): tables 0.8-1.4 x 0.6-0.9 m, boxes 0.3-0.6 m a side. ``Furniture.collision_segments``
gives what a robot of a given height runs into as wall-like segments: the edges of every box and
of every table leg, and the table tops' edges only for a robot taller than the underside (0.69 m).

``DepthRig(layout, furniture, mounts)`` extrudes the layout in one pybullet DIRECT client
(imported lazily; TinyRenderer, headless): a floor with its top at z = 0, every wall segment as a
box ``wall_thickness`` (0.05 m, ours) thick centred on the segment and ``wall_height`` (2.5 m)
high, so a wall's faces lie ``wall_thickness / 2`` in front of its line (the ground-truth rasters
thicken walls by half a cell, 0.025 m at the default resolution), and the furniture.
``render(pose)`` gives one depth image per mount, (S, height, width) float32.

Conventions (those of ``navzoo.estimators.mapping.depth_to_points``, so its back-projection of a
rendered image reproduces the scene):

* a mount is ``(x, y, z, yaw, pitch)`` in the robot frame (m, rad): the camera at (x, y, z) looks
  along ``Rz(yaw) Ry(pitch) e_x`` (positive pitch lowers the nose), body z up; the robot pose
  (x, y, theta) is on the floor;
* intrinsics ``core.pinhole.camera_matrix(width, height, fov_deg)``: horizontal field of view,
  square pixels, principal point ((W - 1) / 2, (H - 1) / 2); pass ``fov_deg`` (or ``rig.K``) as
  ``depth_to_points``' ``camera``;
* depth is planar, metres along the optical axis (not the range along the pixel's ray), from the
  OpenGL depth buffer z by ``far near / (far - (far - near) z)``; a pixel with no surface nearer
  than ``far`` reads 0 ("no data" to ``depth_to_points``).

pybullet's symmetric projection (``computeProjectionMatrixFOV``) samples TinyRenderer's pixels
half a pixel off this camera (measured: ~1 cm of depth error on the floor 1-3 m ahead at
160 x 120), so the rig builds its own projection matrix with that half pixel shifted back
(``projection_matrix``); the pinhole model then holds to the depth buffer's float precision.
pybullet's visual shape arrays hold at most 16 shapes (more ends the process), so the boxes
go in bodies of ``SHAPES_PER_BODY``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from navzoo.core.geometry import point_box_distance, point_segment_distance
from navzoo.core.pinhole import camera_matrix, focal_length
from navzoo.core.rotations import rot_y, rot_z
from navzoo.envs.explore.layouts import Layout

__all__ = ["Furniture", "furnish", "DepthRig", "kinect_mounts", "projection_matrix", "TABLE_HEIGHT",
           "WALL_CLEARANCE", "PIECE_CLEARANCE", "WALL_THICKNESS"]

TABLE_HEIGHT = 0.72  # m, top surface (ours)
TABLE_TOP = 0.03  # m, slab thickness (ours)
LEG = 0.05  # m, side of a square table leg (ours)
TABLE_SIZE = ((0.8, 1.4), (0.6, 0.9))  # m, long and short side (ours)
BOX_SIDE = (0.3, 0.6)  # m (ours)
BOX_HEIGHT = (0.15, 0.4)  # m (ours)
WALL_CLEARANCE = 0.6  # m between a piece and any wall (ours)
PIECE_CLEARANCE = 0.8  # m between a piece and the start or another piece (ours)
WALL_THICKNESS = 0.05  # m (ours)
ATTEMPTS = 200  # candidate draws per piece
SHAPES_PER_BODY = 16  # pybullet's limit on a visual shape array
MAX_PIXELS = 1920 * 1080

_FLOOR, _WALL, _TABLE, _BOX = [0.8, 0.78, 0.72, 1], [0.9, 0.9, 0.88, 1], [0.55, 0.38, 0.22, 1], [0.3, 0.45, 0.7, 1]


def _rects(name, value) -> np.ndarray:
    arr = np.array(value, dtype=np.float64)
    if arr.size == 0:
        arr = arr.reshape(0, 4)
    if arr.ndim != 2 or arr.shape[1] != 4 or not np.isfinite(arr).all():
        raise ValueError(f"{name} must be a finite (K, 4) array [xmin, ymin, xmax, ymax]; got shape {arr.shape}")
    if ((arr[:, 2] <= arr[:, 0]) | (arr[:, 3] <= arr[:, 1])).any():
        raise ValueError(f"{name}: every footprint needs xmin < xmax and ymin < ymax")
    arr.setflags(write=False)
    return arr


def _edges(rects: np.ndarray) -> np.ndarray:
    """The four edges (4 K, 4) of axis-aligned rectangles (K, 4)."""
    x0, y0, x1, y1 = rects.T
    e = np.stack([np.stack([x0, y0, x1, y0], 1), np.stack([x1, y0, x1, y1], 1),
                  np.stack([x1, y1, x0, y1], 1), np.stack([x0, y1, x0, y0], 1)], axis=1)
    return e.reshape(-1, 4)


@dataclass(frozen=True, eq=False)
class Furniture:
    """Axis-aligned furniture of one layout (module docstring); arrays are read-only.

    Attributes:
        tables: (K, 4) footprints [xmin, ymin, xmax, ymax] (m), legs inside the corners.
        boxes: (M, 4) footprints.
        box_heights: (M,) heights (m).
        table_height: height of the table tops' upper surface (m).
    """

    tables: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    boxes: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    box_heights: np.ndarray = field(default_factory=lambda: np.zeros(0))
    table_height: float = TABLE_HEIGHT

    def __post_init__(self):
        tables, boxes = _rects("tables", self.tables), _rects("boxes", self.boxes)
        if ((tables[:, 2:] - tables[:, :2]) < 2 * LEG).any():
            raise ValueError(f"tables: every side must be >= {2 * LEG:g} m (two legs)")
        heights = np.array(self.box_heights, dtype=np.float64).reshape(-1)
        if heights.shape != (len(boxes),) or not (np.isfinite(heights).all() and (heights > 0).all()):
            raise ValueError(f"box_heights must be {len(boxes)} finite positive heights; got {self.box_heights!r}")
        heights.setflags(write=False)
        th = float(self.table_height)
        if not (math.isfinite(th) and th > TABLE_TOP):
            raise ValueError(f"table_height={self.table_height!r} must be finite and > {TABLE_TOP:g} m")
        for name, value in (("tables", tables), ("boxes", boxes), ("box_heights", heights), ("table_height", th)):
            object.__setattr__(self, name, value)

    def __eq__(self, other):
        if not isinstance(other, Furniture):
            return NotImplemented
        return (self.table_height == other.table_height and np.array_equal(self.tables, other.tables)
                and np.array_equal(self.boxes, other.boxes) and np.array_equal(self.box_heights, other.box_heights))

    __hash__ = None

    def legs(self) -> np.ndarray:
        """(4 K, 4) footprints of the table legs, table by table (corners in the order of ``_edges``)."""
        x0, y0, x1, y1 = self.tables.T
        legs = [np.stack([x0, y0, x0 + LEG, y0 + LEG], 1), np.stack([x1 - LEG, y0, x1, y0 + LEG], 1),
                np.stack([x1 - LEG, y1 - LEG, x1, y1], 1), np.stack([x0, y1 - LEG, x0 + LEG, y1], 1)]
        return np.stack(legs, axis=1).reshape(-1, 4)

    def collision_segments(self, robot_height: float = 0.5) -> np.ndarray:
        """Wall-like segments (S', 4) a robot ``robot_height`` tall collides with: every box's edges and
        every leg's, plus the table tops' edges when the robot reaches the underside of the top."""
        h = float(robot_height)
        if not (math.isfinite(h) and h > 0):
            raise ValueError(f"robot_height={robot_height!r} must be finite and positive")
        parts = [_edges(self.boxes), _edges(self.legs())]
        if h >= self.table_height - TABLE_TOP:
            parts.append(_edges(self.tables))
        return np.concatenate(parts).reshape(-1, 4)


# placement ----------------------------------------------------------------------------------------
def _rect_segment_distance(rect: np.ndarray, segs: np.ndarray) -> np.ndarray:
    """Distances (S,) between a rectangle (4,) and segments (S, 4); 0 where they touch or cross."""
    if len(segs) == 0:
        return np.zeros(0)
    corners = rect[[0, 1, 2, 1, 2, 3, 0, 3]].reshape(4, 2)
    d = point_segment_distance(corners, segs).min(axis=0)
    ends, _ = point_box_distance(segs.reshape(-1, 2, 2), rect[None])
    d = np.minimum(d, ends[..., 0].min(axis=1))
    edges = _edges(rect[None])  # a segment crossing the rectangle with both ends outside crosses two edges

    def side(o, a, b):
        cross = (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])
        return np.sign(cross)

    p0, p1 = segs[:, None, :2], segs[:, None, 2:]
    q0, q1 = edges[None, :, :2], edges[None, :, 2:]
    cross = ((side(p0, p1, q0) * side(p0, p1, q1) < 0) & (side(q0, q1, p0) * side(q0, q1, p1) < 0)).any(axis=1)
    return np.where(cross, 0.0, d)


def _rect_rect_distance(rect: np.ndarray, others: np.ndarray) -> np.ndarray:
    dx = np.maximum(0.0, np.maximum(others[:, 0] - rect[2], rect[0] - others[:, 2]))
    dy = np.maximum(0.0, np.maximum(others[:, 1] - rect[3], rect[1] - others[:, 3]))
    return np.hypot(dx, dy)


def _count(name, value):
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or not 0 <= value <= 1000:
        raise ValueError(f"{name}={value!r} must be None or an integer in [0, 1000]")
    return int(value)


def furnish(layout: Layout, rng, n_tables: int | None = None, n_boxes: int | None = None) -> Furniture:
    """Seeded furniture for ``layout`` (module docstring); ``rng`` is a numpy Generator (consumed) or an int seed.

    Tables are placed first, then boxes, each at the first of ``ATTEMPTS`` uniform candidates that keeps
    the clearances. Raises ``ValueError`` for a bad count or when an explicitly requested piece does not fit.
    """
    if not isinstance(layout, Layout):
        raise ValueError(f"layout must be a Layout; got {type(layout).__name__}")
    if isinstance(rng, int | np.integer) and not isinstance(rng, bool) and rng >= 0:
        rng = np.random.default_rng(int(rng))
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy Generator or a non-negative int seed; got {rng!r}")
    counts = {"n_tables": _count("n_tables", n_tables), "n_boxes": _count("n_boxes", n_boxes)}
    w, h = layout.size
    regions = np.asarray(layout.rooms, dtype=np.float64).reshape(-1, 4)
    if len(regions) == 0:
        regions = np.array([[0.0, 0.0, w, h]])
    default = len(layout.rooms) if len(layout.rooms) else max(1, round(w * h / 25.0))
    walls = np.asarray(layout.walls, dtype=np.float64).reshape(-1, 4)
    start = np.asarray(layout.start[:2], dtype=np.float64)
    placed: list[np.ndarray] = []
    out = {"tables": [], "boxes": [], "box_heights": []}

    def size(kind):
        if kind == "tables":
            a, b = rng.uniform(*TABLE_SIZE[0]), rng.uniform(*TABLE_SIZE[1])
            return (a, b) if rng.random() < 0.5 else (b, a)
        return rng.uniform(*BOX_SIDE, size=2)

    def place(kind, region) -> bool:
        for _ in range(ATTEMPTS):
            room = regions[region if region is not None else rng.integers(len(regions))]
            sx, sy = size(kind)
            lo = room[:2] + WALL_CLEARANCE  # rooms are walled, the box may not be: shrink both
            hi = room[2:] - WALL_CLEARANCE - (sx, sy)
            if (hi < lo).any():
                continue
            x, y = rng.uniform(lo, hi)
            rect = np.array([x, y, x + sx, y + sy])
            if len(walls) and _rect_segment_distance(rect, walls).min() < WALL_CLEARANCE:
                continue
            if point_box_distance(start, rect[None])[0][0] < PIECE_CLEARANCE:
                continue
            if placed and _rect_rect_distance(rect, np.array(placed)).min() < PIECE_CLEARANCE:
                continue
            placed.append(rect)
            out[kind].append(rect)
            if kind == "boxes":
                out["box_heights"].append(rng.uniform(*BOX_HEIGHT))
            return True
        return False

    for kind, key in (("tables", "n_tables"), ("boxes", "n_boxes")):
        n = counts[key]
        if n is None:  # one per room, in room order; a piece that does not fit is left out
            for region in range(len(regions)) if len(layout.rooms) else [None] * default:
                place(kind, region)
        else:
            for k in range(n):
                if not place(kind, None):
                    raise ValueError(f"{key}={n}: piece {k} does not fit with {WALL_CLEARANCE:g} m from the walls "
                                     f"and {PIECE_CLEARANCE:g} m from the start and the other pieces")
    return Furniture(np.array(out["tables"]).reshape(-1, 4), np.array(out["boxes"]).reshape(-1, 4),
                     np.array(out["box_heights"]))


# rendering ----------------------------------------------------------------------------------------
def kinect_mounts(yaws_deg=(0.0, -90.0), heights=(0.45, 0.35), pitches_deg=(0.0, 10.0), offset: float = 0.1):
    """Mounts (x, y, z, yaw, pitch) (m, rad) of cameras ``offset`` from the robot centre along their yaw.

    Defaults (ours; the paper says only "different heights / orientations"): the env's yaws 0 and
    -90 deg, the front camera at 0.45 m level, the side one at 0.35 m pitched 10 deg down."""
    if not (len(yaws_deg) == len(heights) == len(pitches_deg)) or not len(yaws_deg):
        raise ValueError("yaws_deg, heights and pitches_deg must be non-empty and of one length")
    return tuple((offset * math.cos(math.radians(y)), offset * math.sin(math.radians(y)), float(z), math.radians(y),
                  math.radians(p)) for y, z, p in zip(yaws_deg, heights, pitches_deg))


def projection_matrix(width: int, height: int, fov_deg: float, near: float, far: float) -> list[float]:
    """OpenGL projection (column-major 16 floats) of ``core.pinhole``'s camera for TinyRenderer's pixel
    sampling: the symmetric frustum shifted by half a pixel (module docstring)."""
    f = focal_length(width, fov_deg)
    P = np.zeros((4, 4))
    P[0, 0], P[1, 1] = 2.0 * f / width, 2.0 * f / height
    P[0, 2], P[1, 2] = 1.0 / width, 1.0 / height
    P[2, 2], P[2, 3], P[3, 2] = -(far + near) / (far - near), -2.0 * far * near / (far - near), -1.0
    return P.T.ravel().tolist()


def _positive_int(name, value, hi):
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or not 1 <= value <= hi:
        raise ValueError(f"{name}={value!r} must be an integer in [1, {hi}]")
    return int(value)


def _positive(name, value):
    ok = isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)
    if not ok or not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name}={value!r} must be a finite number > 0")
    return float(value)


class DepthRig:
    """Depth cameras on a robot in an extruded layout with furniture (module docstring for the conventions).

    ``mounts``: a sequence of (x, y, z, yaw, pitch); ``width`` x ``height`` pixels (160 x 120 default,
    640 x 480 the Kinect's); ``fov_deg`` horizontal; ``near`` / ``far`` the clip planes (m). Picklable
    (a copy rebuilds its own client from the construction arguments); ``close()`` frees the client.
    """

    def __init__(self, layout: Layout, furniture: Furniture | None, mounts, width: int = 160, height: int = 120,
                 fov_deg: float = 57.0, near: float = 0.05, far: float = 8.0, wall_height: float = 2.5,
                 wall_thickness: float = WALL_THICKNESS):
        if not isinstance(layout, Layout):
            raise ValueError(f"layout must be a Layout; got {type(layout).__name__}")
        if furniture is None:
            furniture = Furniture()
        if not isinstance(furniture, Furniture):
            raise ValueError(f"furniture must be a Furniture or None; got {type(furniture).__name__}")
        width, height = _positive_int("width", width, 1920), _positive_int("height", height, 1920)
        if width * height > MAX_PIXELS:
            raise ValueError(f"width={width} x height={height} exceeds {MAX_PIXELS} pixels")
        fov = _positive("fov_deg", fov_deg)
        if not fov < 180.0:
            raise ValueError(f"fov_deg={fov_deg!r} must be in (0, 180)")
        near, far = _positive("near", near), _positive("far", far)
        if not near < far:
            raise ValueError(f"near={near!r} must be < far={far!r}")
        wall_height, wall_thickness = _positive("wall_height", wall_height), _positive("wall_thickness", wall_thickness)
        try:
            m = np.array(mounts, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"mounts must be a sequence of (x, y, z, yaw, pitch); got {mounts!r}") from None
        if m.ndim != 2 or m.shape[0] == 0 or m.shape[1] != 5 or not np.isfinite(m).all():
            raise ValueError(f"mounts must be a non-empty sequence of finite (x, y, z, yaw, pitch); got {mounts!r}")
        self._args = (layout, furniture, tuple(tuple(float(v) for v in row) for row in m), width, height, fov, near,
                      far, wall_height, wall_thickness)
        self.layout, self.furniture, self.mounts = layout, furniture, self._args[2]
        self.width, self.height, self.fov_deg, self.near, self.far = width, height, fov, near, far
        self.wall_height, self.wall_thickness = wall_height, wall_thickness
        self.K = camera_matrix(width, height, fov)
        # camera axes in the robot frame: forward and up columns of Rz(yaw) Ry(pitch), and positions
        R = rot_z(m[:, 3]) @ rot_y(m[:, 4])
        self._forward, self._up, self._offset = R[:, :, 0], R[:, :, 2], m[:, :3]
        self._client = -1
        self._connect()

    # scene ------------------------------------------------------------------------------------
    def _boxes(self) -> list[tuple[list, list, float, list]]:
        """(centre, half extents, yaw, rgba) of every box of the scene."""
        w, h = self.layout.size
        out = [([w / 2, h / 2, -0.05], [w / 2 + 2.0, h / 2 + 2.0, 0.05], 0.0, _FLOOR)]
        t, H = self.wall_thickness, self.wall_height
        for x0, y0, x1, y1 in np.asarray(self.layout.walls, dtype=np.float64).reshape(-1, 4):
            length = math.hypot(x1 - x0, y1 - y0)
            out.append(([(x0 + x1) / 2, (y0 + y1) / 2, H / 2], [length / 2 + t / 2, t / 2, H / 2],
                        math.atan2(y1 - y0, x1 - x0), _WALL))
        f = self.furniture
        top = f.table_height - TABLE_TOP
        for x0, y0, x1, y1 in f.tables:
            out.append(([(x0 + x1) / 2, (y0 + y1) / 2, top + TABLE_TOP / 2], [(x1 - x0) / 2, (y1 - y0) / 2,
                                                                             TABLE_TOP / 2], 0.0, _TABLE))
        for x0, y0, x1, y1 in f.legs():
            out.append(([(x0 + x1) / 2, (y0 + y1) / 2, top / 2], [(x1 - x0) / 2, (y1 - y0) / 2, top / 2], 0.0, _TABLE))
        for (x0, y0, x1, y1), bh in zip(f.boxes, f.box_heights):
            out.append(([(x0 + x1) / 2, (y0 + y1) / 2, bh / 2], [(x1 - x0) / 2, (y1 - y0) / 2, bh / 2], 0.0, _BOX))
        return out

    def _connect(self) -> None:
        import pybullet as p

        self._p = p
        self._client = c = p.connect(p.DIRECT)
        boxes = self._boxes()
        for k in range(0, len(boxes), SHAPES_PER_BODY):
            chunk = boxes[k:k + SHAPES_PER_BODY]
            vis = p.createVisualShapeArray(
                shapeTypes=[p.GEOM_BOX] * len(chunk), halfExtents=[b[1] for b in chunk],
                visualFramePositions=[b[0] for b in chunk], rgbaColors=[b[3] for b in chunk],
                visualFrameOrientations=[[0.0, 0.0, math.sin(b[2] / 2), math.cos(b[2] / 2)] for b in chunk],
                physicsClientId=c)
            p.createMultiBody(0.0, -1, vis, [0.0, 0.0, 0.0], physicsClientId=c)
        self._projection = projection_matrix(self.width, self.height, self.fov_deg, self.near, self.far)

    # rendering --------------------------------------------------------------------------------
    def camera_poses(self, pose) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World eye positions, forward and up unit vectors (S, 3) of every camera at robot ``pose``."""
        q = np.asarray(pose, dtype=np.float64)
        if q.shape != (3,) or not np.isfinite(q).all():
            raise ValueError(f"pose must be finite (x, y, theta); got {pose!r}")
        Rw = rot_z(q[2])
        eye = self._offset @ Rw.T + np.array([q[0], q[1], 0.0])
        return eye, self._forward @ Rw.T, self._up @ Rw.T

    def render(self, pose) -> np.ndarray:
        """(S, height, width) float32 planar depth (m) of every mount at robot pose (x, y, theta); 0: no surface
        nearer than ``far``."""
        if self._client < 0:
            raise RuntimeError("DepthRig.render() after close()")
        p, c = self._p, self._client
        out = np.empty((len(self.mounts), self.height, self.width), dtype=np.float32)
        for s, (eye, fwd, up) in enumerate(zip(*self.camera_poses(pose))):
            view = p.computeViewMatrix(eye.tolist(), (eye + fwd).tolist(), up.tolist(), physicsClientId=c)
            z = p.getCameraImage(self.width, self.height, view, self._projection, renderer=p.ER_TINY_RENDERER,
                                 flags=p.ER_NO_SEGMENTATION_MASK, shadow=0, physicsClientId=c)[3]
            z = np.asarray(z, dtype=np.float64).reshape(self.height, self.width)
            depth = self.far * self.near / (self.far - (self.far - self.near) * z)
            out[s] = np.where(z < 1.0, depth, 0.0)
        return out

    # lifetime ---------------------------------------------------------------------------------
    def close(self) -> None:
        """Disconnect the pybullet client; a second close is fine, ``render`` raises afterwards."""
        client, self._client = getattr(self, "_client", -1), -1
        p = getattr(self, "_p", None)
        if client >= 0 and p is not None:
            try:
                p.disconnect(physicsClientId=client)
            except Exception:  # pybullet.error, or a module half torn down at interpreter shutdown
                pass

    def __del__(self):
        self.close()

    def __getstate__(self) -> dict:
        return {"args": self._args, "closed": self._client < 0}

    def __setstate__(self, state: dict) -> None:
        self.__init__(*state["args"])
        if state["closed"]:
            self.close()
