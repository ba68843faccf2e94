"""Seeded indoor layouts for the exploration wing: wall segments, a free raster, the explorable area.

``generate_layout(kind, size, rng_or_seed, **params)`` draws one world from a numpy Generator
(or a seed), so the same seed gives the same ``Layout``:

* ``rooms``: the box is cut into a grid of rooms (each side between ``room_size`` = (3, 5) m,
  never below 2 m); a door is cut into the wall of every edge of a random spanning tree of
  the room adjacency graph (randomised Kruskal), plus ``extra_doors`` more on the other
  edges (default: a quarter of them, rounded), so every room is reachable and there are loops.
* ``office``: a corridor (``corridor_width`` 1.6 m) along the long axis, its ends closed by the
  outer wall, with a band of rooms on both sides (widths as above, depth the band's); each
  room has one door into the corridor. The start is in the corridor.
* ``open``: the outer wall and up to ``num_pieces`` free-standing straight wall pieces
  (lengths in ``piece_length`` = (1, 3) m, half axis-aligned, half at a random angle), each
  ``min_gap`` (0.8 m) or more from the outer wall and from every other piece, so the free
  space stays connected for the robot.

Doors are ``door_width`` = 0.9 m wide (ours; allowed 0.8-1.4 m) and keep 0.3 m (ours) from the
corners of their wall. The robot is a disc of radius 0.18 m (the paper's platform); the start
keeps that plus 0.1 m (ours) from every wall, and its heading is uniform. Values marked "ours"
are not in the paper (its OCR has no maps).

``Layout.from_walls(walls, size, start)`` loads a user map; bad values raise ``ValueError``
naming them (shape, NaN / inf, a zero-length segment, a wall outside the size box, a start
outside the box or closer to a wall than the robot radius).

Rasters (``Layout.raster``): cell ``[i, j]`` covers ``x in [j r, (j + 1) r)``,
``y in [i r, (i + 1) r)`` (row 0 at y = 0, not image-flipped), r the resolution. A cell is a
wall cell when its centre is within r / 2 of a wall segment, i.e. the zero-thickness walls are
thickened by half a cell to each side; cells whose centre lies outside the size box are not
free either. This rule makes walls watertight for 4-connected paths: a step between 4-neighbours
is r long, so if it crossed a wall at q, one of its two centres would lie within r / 2 of q
and be a wall cell. (Diagonal steps are r sqrt 2 long and can slip through an oblique wall,
hence 4-connectivity below.)

The explorable area (``Layout.explorable``) is computed in two steps:

1. reachable robot centres: free cells whose centre is at least the robot radius from every
   wall (the configuration space, cell by cell; the start's own cell always counts),
   4-connected to the start's cell (``scipy.ndimage.label``);
2. the floor that robot can reach: free cells within ``2 ceil(radius / r) + 1`` 4-neighbour
   steps of a reachable centre, walking only through free cells (geodesic dilation). That
   covers the robot's footprint beside a wall (radius along an axis) and the pockets of right
   angled corners (up to twice the radius along a staircase), and never crosses a wall. A
   region behind a gap narrower than the robot (diameter 0.36 m) is excluded except for that
   many steps (0.45 m at 0.05 m cells) into the gap; a sealed room is excluded entirely.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from navzoo.core.geometry import min_point_segment_distance, point_segment_distance

__all__ = [
    "KINDS",
    "ROBOT_RADIUS",
    "START_MARGIN",
    "MIN_ROOM",
    "MIN_DOOR",
    "DOOR_WIDTH",
    "Layout",
    "generate_layout",
]

KINDS = ("rooms", "office", "open")
ROBOT_RADIUS = 0.18  # m, the paper's platform
START_MARGIN = 0.1  # m beyond the robot radius between the start and any wall (ours)
MIN_ROOM = 2.0  # m, the smallest room side
MIN_DOOR = 0.8  # m, the narrowest door
DOOR_WIDTH = 0.9  # m, the default door (ours)
CORNER_MARGIN = 0.3  # m between a door and the ends of its wall (ours)
MAX_DOOR = MIN_ROOM - 2 * CORNER_MARGIN
MIN_SIZE, MAX_SIZE = 2.0, 100.0  # m, the generator's box sides
MAX_CELLS = 25_000_000  # the largest raster built

_FOUR = ndimage.generate_binary_structure(2, 1)  # 4-connectivity

_DEFAULTS = {
    "rooms": {"door_width": DOOR_WIDTH, "room_size": (3.0, 5.0), "extra_doors": None, "robot_radius": ROBOT_RADIUS},
    "office": {
        "door_width": DOOR_WIDTH,
        "room_size": (3.0, 5.0),
        "corridor_width": 1.6,
        "robot_radius": ROBOT_RADIUS,
    },
    "open": {"num_pieces": None, "piece_length": (1.0, 3.0), "min_gap": 0.8, "robot_radius": ROBOT_RADIUS},
}


def _fmt(a) -> str:
    return np.array2string(np.asarray(a, dtype=float), precision=4, separator=", ")


def _as_size(size, name: str = "size") -> tuple[float, float]:
    try:
        arr = np.asarray(size, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or (width, height) in m; got {size!r}") from None
    if arr.ndim == 0:
        arr = np.array([arr, arr])
    if arr.shape != (2,):
        raise ValueError(f"{name} must be a number or (width, height) in m; got {size!r}")
    if not np.isfinite(arr).all() or (arr <= 0).any():
        raise ValueError(f"{name} must be finite and positive; got {size!r}")
    return float(arr[0]), float(arr[1])


@dataclass(frozen=True, eq=False)
class Layout:
    """One world: wall segments in a (width, height) box, a start pose, optional room boxes.

    Attributes:
        walls: (S, 4) float array [x0, y0, x1, y1] in m (read-only).
        size: (width, height) of the box [0, w] x [0, h] holding every wall.
        start: (x, y, theta) of the robot, at least ``robot_radius`` from every wall.
        rooms: (R, 4) [xmin, ymin, xmax, ymax] of the generated rooms (not the office's
            corridor); empty for ``open`` and for user maps unless given.
        kind: ``rooms``, ``office``, ``open`` or ``custom``.
        robot_radius: the robot disc (m) used for the start check and the explorable area.

    Equality compares every field (arrays by value); layouts are not hashable.
    """

    walls: np.ndarray
    size: tuple[float, float]
    start: tuple[float, float, float]
    rooms: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    kind: str = "custom"
    robot_radius: float = ROBOT_RADIUS
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        w, h = _as_size(self.size)
        r = float(self.robot_radius)
        if not (math.isfinite(r) and r > 0):
            raise ValueError(f"robot_radius must be finite and positive; got {self.robot_radius!r}")
        walls = _check_walls(self.walls, (w, h))
        start = _check_start(self.start, walls, (w, h), r)
        rooms = _check_rooms(self.rooms, (w, h))
        if not isinstance(self.kind, str):
            raise ValueError(f"kind must be a string; got {self.kind!r}")
        for name, value in (
            ("walls", walls),
            ("size", (w, h)),
            ("start", start),
            ("rooms", rooms),
            ("robot_radius", r),
        ):
            object.__setattr__(self, name, value)

    @classmethod
    def from_walls(cls, walls, size, start, *, rooms=None, robot_radius: float = ROBOT_RADIUS) -> Layout:
        """A user map: walls (S, 4) in the box [0, w] x [0, h], start (x, y[, theta]).

        Raises ``ValueError`` naming the bad value (shape, NaN / inf, a zero-length segment, a
        wall leaving the box, a start outside the box or within ``robot_radius`` of a wall).
        """
        return cls(
            walls=walls,
            size=size,
            start=start,
            rooms=np.zeros((0, 4)) if rooms is None else rooms,
            kind="custom",
            robot_radius=robot_radius,
        )

    def __eq__(self, other):
        if not isinstance(other, Layout):
            return NotImplemented
        return (
            self.kind == other.kind
            and self.size == other.size
            and self.start == other.start
            and self.robot_radius == other.robot_radius
            and np.array_equal(self.walls, other.walls)
            and np.array_equal(self.rooms, other.rooms)
        )

    __hash__ = None

    def __getstate__(self):  # pickles without the cached rasters
        state = self.__dict__.copy()
        state["_cache"] = {}
        return state

    # rasters -------------------------------------------------------------------------------
    def _grid(self, resolution):
        """Cached (free, clearance) rasters at ``resolution``; read-only."""
        res = _check_resolution(resolution, self.size)
        if res in self._cache:
            return self._cache[res]
        w, h = self.size
        nx, ny = math.ceil(w / res - 1e-9), math.ceil(h / res - 1e-9)
        xc, yc = (np.arange(nx) + 0.5) * res, (np.arange(ny) + 0.5) * res
        centres = np.stack(np.meshgrid(xc, yc), axis=-1)  # (ny, nx, 2)
        clearance = min_point_segment_distance(centres, self.walls)
        inside = (xc <= w)[None, :] & (yc <= h)[:, None]
        free = inside & (clearance > 0.5 * res * (1.0 + 1e-9))
        free.setflags(write=False)
        clearance.setflags(write=False)
        self._cache[res] = (free, clearance)
        return free, clearance

    def raster(self, resolution: float = 0.05) -> np.ndarray:
        """Boolean (ny, nx) raster, True = free; walls thickened by half a cell (module docstring)."""
        return self._grid(resolution)[0].copy()

    def clearance(self, resolution: float = 0.05) -> np.ndarray:
        """Distance (ny, nx) in m from each cell centre to the nearest wall (inf without walls)."""
        return self._grid(resolution)[1].copy()

    def cell_of(self, xy, resolution: float = 0.05) -> tuple[int, int]:
        """(row, column) of the raster cell holding the point (x, y)."""
        res = _check_resolution(resolution, self.size)
        free = self._grid(res)[0]
        x, y = float(xy[0]), float(xy[1])
        i = min(int(y // res), free.shape[0] - 1)
        j = min(int(x // res), free.shape[1] - 1)
        return i, j

    def explorable(self, resolution: float = 0.05, start=None) -> np.ndarray:
        """Boolean (ny, nx) mask of the free cells the robot can reach from ``start``.

        ``start`` (x, y[, theta]) defaults to the layout's start and is checked like it. The
        reachable centres are 4-connected to the start in the robot's configuration space; the
        mask adds the floor within ``2 ceil(radius / resolution) + 1`` free 4-steps of them
        (see the module docstring).
        """
        res = _check_resolution(resolution, self.size)
        if start is None:
            start = self.start
        else:
            start = _check_start(start, self.walls, self.size, self.robot_radius)
        free, clearance = self._grid(res)
        i, j = self.cell_of(start, res)
        if not free[i, j]:  # pragma: no cover - the start check keeps it away from walls
            raise ValueError(f"start {start[:2]} lies in a wall cell at resolution {res}")
        centres = free & (clearance >= self.robot_radius)
        centres[i, j] = True
        labels, _ = ndimage.label(centres, structure=_FOUR)
        reach = labels == labels[i, j]
        steps = 2 * math.ceil(self.robot_radius / res - 1e-9) + 1
        return ndimage.binary_dilation(reach, structure=_FOUR, iterations=steps, mask=free)


def _check_resolution(resolution, size) -> float:
    try:
        res = float(resolution)
    except (TypeError, ValueError):
        raise ValueError(f"resolution must be a number of metres; got {resolution!r}") from None
    if not (math.isfinite(res) and 0 < res <= 1.0):
        raise ValueError(f"resolution={resolution!r} is out of range (0, 1] m")
    cells = math.ceil(size[0] / res) * math.ceil(size[1] / res)
    if cells > MAX_CELLS:
        raise ValueError(f"resolution={resolution!r} gives {cells} cells for size {size}; at most {MAX_CELLS}")
    return res


def _check_walls(walls, size) -> np.ndarray:
    try:
        arr = np.array(walls, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"walls must be an (S, 4) array of [x0, y0, x1, y1]; got {walls!r}") from None
    if arr.size == 0:
        arr = arr.reshape(0, 4)
    if arr.ndim != 2 or arr.shape[1] != 4:
        raise ValueError(f"walls must have shape (S, 4) [x0, y0, x1, y1]; got shape {arr.shape}")
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ValueError(f"walls[{k}] = {_fmt(arr[k])} is not finite (NaN or inf)")
    length = np.hypot(arr[:, 2] - arr[:, 0], arr[:, 3] - arr[:, 1])
    bad = length <= 1e-9
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ValueError(f"walls[{k}] = {_fmt(arr[k])} is degenerate (zero length)")
    w, h = size
    tol = 1e-9 * max(w, h)
    xs, ys = arr[:, 0::2], arr[:, 1::2]
    bad = ((xs < -tol) | (xs > w + tol) | (ys < -tol) | (ys > h + tol)).any(axis=1)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ValueError(f"walls[{k}] = {_fmt(arr[k])} leaves the size box [0, {w:g}] x [0, {h:g}]")
    arr.setflags(write=False)
    return arr


def _check_start(start, walls, size, radius) -> tuple[float, float, float]:
    try:
        arr = np.asarray(start, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"start must be (x, y, theta); got {start!r}") from None
    if arr.shape == (2,):
        arr = np.append(arr, 0.0)
    if arr.shape != (3,):
        raise ValueError(f"start must be (x, y, theta) or (x, y); got {start!r}")
    if not np.isfinite(arr).all():
        raise ValueError(f"start = {_fmt(arr)} is not finite (NaN or inf)")
    x, y, theta = (float(v) for v in arr)
    w, h = size
    if not (0.0 <= x <= w and 0.0 <= y <= h):
        raise ValueError(f"start ({x:g}, {y:g}) lies outside the size box [0, {w:g}] x [0, {h:g}]")
    if len(walls):
        d = point_segment_distance(arr[:2], walls)
        k = int(np.argmin(d))
        if d[k] < radius:
            raise ValueError(
                f"start ({x:g}, {y:g}) is {d[k]:.3g} m from walls[{k}] = {_fmt(walls[k])}: inside a wall "
                f"for a robot of radius {radius:g} m"
            )
    return x, y, theta


def _check_rooms(rooms, size) -> np.ndarray:
    arr = np.array(rooms, dtype=np.float64)
    if arr.size == 0:
        arr = arr.reshape(0, 4)
    if arr.ndim != 2 or arr.shape[1] != 4 or not np.isfinite(arr).all():
        raise ValueError(f"rooms must be a finite (R, 4) array [xmin, ymin, xmax, ymax]; got {rooms!r}")
    bad = (arr[:, 2] <= arr[:, 0]) | (arr[:, 3] <= arr[:, 1])
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ValueError(f"rooms[{k}] = {_fmt(arr[k])} is empty (needs xmin < xmax and ymin < ymax)")
    arr.setflags(write=False)
    return arr


# generator ----------------------------------------------------------------------------------
def _as_rng(rng_or_seed) -> np.random.Generator:
    if isinstance(rng_or_seed, np.random.Generator):
        return rng_or_seed
    if isinstance(rng_or_seed, int | np.integer) and not isinstance(rng_or_seed, bool) and rng_or_seed >= 0:
        return np.random.default_rng(int(rng_or_seed))
    raise ValueError(f"rng_or_seed must be a non-negative int or a numpy Generator; got {rng_or_seed!r}")


def _number(name, value, lo, hi, integer=False):
    ok = isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)
    if ok and integer:
        ok = float(value).is_integer()
    if not ok or not (lo <= value <= hi):
        kind = "an integer" if integer else "a number"
        raise ValueError(f"{name}={value!r} must be {kind} in [{lo:g}, {hi:g}]")
    return int(value) if integer else float(value)


def _range(name, value, lo, hi):
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r} must be a pair (low, high) in [{lo:g}, {hi:g}]") from None
    if not (lo <= a <= b <= hi):
        raise ValueError(f"{name}={value!r} must be a pair low <= high in [{lo:g}, {hi:g}]")
    return a, b


def _params(kind, params):
    allowed = _DEFAULTS[kind]
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown} for kind {kind!r}; allowed: {sorted(allowed)}")
    p = {**allowed, **params}
    p["robot_radius"] = _number("robot_radius", p["robot_radius"], 0.05, 0.35)
    if "door_width" in p:
        p["door_width"] = _number("door_width", p["door_width"], MIN_DOOR, MAX_DOOR)
        p["room_size"] = _range("room_size", p["room_size"], MIN_ROOM, MAX_SIZE)
    if kind == "rooms" and p["extra_doors"] is not None:
        p["extra_doors"] = _number("extra_doors", p["extra_doors"], 0, 10_000, integer=True)
    if kind == "office":
        p["corridor_width"] = _number("corridor_width", p["corridor_width"], 1.0, 4.0)
    if kind == "open":
        if p["num_pieces"] is not None:
            p["num_pieces"] = _number("num_pieces", p["num_pieces"], 0, 100, integer=True)
        p["piece_length"] = _range("piece_length", p["piece_length"], 0.2, MAX_SIZE)
        p["min_gap"] = _number("min_gap", p["min_gap"], MIN_DOOR, 10.0)
    return p


def generate_layout(kind: str, size, rng_or_seed, **params) -> Layout:
    """Draw a ``rooms``, ``office`` or ``open`` layout in a box of ``size`` (m, or (w, h)).

    ``rng_or_seed`` is a ``numpy.random.Generator`` (consumed) or a non-negative int seed.
    Parameters (defaults in the module docstring): ``rooms``: door_width, room_size,
    extra_doors; ``office``: door_width, room_size, corridor_width; ``open``: num_pieces,
    piece_length, min_gap; all: robot_radius. Unknown or out-of-range values raise
    ``ValueError`` naming them.
    """
    if kind not in KINDS:
        raise ValueError(f"kind={kind!r} is not one of {list(KINDS)}")
    w, h = _as_size(size)
    if not (MIN_SIZE <= w <= MAX_SIZE and MIN_SIZE <= h <= MAX_SIZE):
        raise ValueError(f"size={size!r}: each side must be in [{MIN_SIZE:g}, {MAX_SIZE:g}] m")
    p = _params(kind, params)
    rng = _as_rng(rng_or_seed)
    build = {"rooms": _rooms, "office": _office, "open": _open}[kind]
    walls, rooms, start = build(w, h, rng, p, size)
    return Layout(
        walls=np.asarray(walls, dtype=np.float64).reshape(-1, 4),
        size=(w, h),
        start=start,
        rooms=np.asarray(rooms, dtype=np.float64).reshape(-1, 4),
        kind=kind,
        robot_radius=p["robot_radius"],
    )


def _outer(w, h):
    return [[0.0, 0.0, w, 0.0], [w, 0.0, w, h], [w, h, 0.0, h], [0.0, h, 0.0, 0.0]]


def _partition(length, rng, lo, hi) -> np.ndarray:
    """Edges 0 = e0 < ... < en = length of n parts, each >= MIN_ROOM, mean side in [lo, hi]."""
    n_hi = max(1, min(math.floor(length / lo + 1e-9), math.floor(length / MIN_ROOM + 1e-9)))
    n_lo = min(max(1, math.ceil(length / hi - 1e-9)), n_hi)
    n = int(rng.integers(n_lo, n_hi + 1))
    if n == 1:
        return np.array([0.0, length])
    base = max(MIN_ROOM, 0.75 * length / n)  # every part >= base; the rest split at random
    widths = base + (length - n * base) * rng.dirichlet(np.full(n, 4.0))
    edges = np.concatenate([[0.0], np.cumsum(widths)])
    edges[-1] = length
    return edges


def _door_gap(lo, hi, door, rng) -> tuple[float, float]:
    """A door [a, a + door] inside [lo, hi], CORNER_MARGIN from both ends."""
    a = rng.uniform(lo + CORNER_MARGIN, hi - CORNER_MARGIN - door)
    return a, a + door


def _line_with_gaps(fixed, lo, hi, gaps, vertical):
    """Segments along x = fixed (vertical) or y = fixed from lo to hi, skipping the gaps."""
    out, pos = [], lo
    for a, b in sorted(gaps):
        out.append((pos, a))
        pos = b
    out.append((pos, hi))
    if vertical:
        return [[fixed, a, fixed, b] for a, b in out]
    return [[a, fixed, b, fixed] for a, b in out]


def _sample_start(rng, walls, lo, hi, clearance):
    """First uniform candidate in the box lo..hi at least ``clearance`` from every wall."""
    walls = np.asarray(walls, dtype=np.float64)
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    for _ in range(200):
        cand = rng.uniform(lo, hi, size=(64, 2))
        ok = min_point_segment_distance(cand, walls) >= clearance
        if ok.any():
            x, y = cand[int(np.argmax(ok))]
            return float(x), float(y), float(rng.uniform(-math.pi, math.pi))
    raise RuntimeError("could not place the start with the required wall clearance")  # pragma: no cover


def _rooms(w, h, rng, p, size):
    if min(w, h) < MIN_ROOM:  # pragma: no cover - MIN_SIZE == MIN_ROOM
        raise ValueError(f"size={size!r} is smaller than one room ({MIN_ROOM:g} m)")
    xs = _partition(w, rng, *p["room_size"])
    ys = _partition(h, rng, *p["room_size"])
    nx, ny = len(xs) - 1, len(ys) - 1
    # edges of the adjacency graph: (room a, room b, fixed coordinate, lo, hi, vertical wall)
    edges = []
    for j in range(ny):
        for i in range(1, nx):
            edges.append((j * nx + i - 1, j * nx + i, xs[i], ys[j], ys[j + 1], True))
    for j in range(1, ny):
        for i in range(nx):
            edges.append(((j - 1) * nx + i, j * nx + i, ys[j], xs[i], xs[i + 1], False))
    parent = list(range(nx * ny))

    def root(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    tree, rest = [], []
    for k in rng.permutation(len(edges)):
        a, b = root(edges[k][0]), root(edges[k][1])
        if a != b:
            parent[a] = b
            tree.append(int(k))
        else:
            rest.append(int(k))
    extra = round(0.25 * len(rest)) if p["extra_doors"] is None else min(p["extra_doors"], len(rest))
    doors = set(tree) | set(rest[:extra])
    walls = _outer(w, h)
    for k, (_, _, fixed, lo, hi, vertical) in enumerate(edges):
        gaps = [_door_gap(lo, hi, p["door_width"], rng)] if k in doors else []
        walls += _line_with_gaps(fixed, lo, hi, gaps, vertical)
    rooms = [[xs[i], ys[j], xs[i + 1], ys[j + 1]] for j in range(ny) for i in range(nx)]
    clr = p["robot_radius"] + START_MARGIN
    start = _sample_start(rng, walls, (clr, clr), (w - clr, h - clr), clr)
    return walls, rooms, start


def _office(w, h, rng, p, size):
    transpose = h > w
    length, depth = (h, w) if transpose else (w, h)
    cw = p["corridor_width"]
    if depth < 2 * MIN_ROOM + cw:
        raise ValueError(
            f"size={size!r}: an office needs a short side >= {2 * MIN_ROOM + cw:g} m "
            f"(two {MIN_ROOM:g} m rooms and the {cw:g} m corridor)"
        )
    band = depth - cw
    low = float(np.clip(band / 2 + rng.uniform(-0.1, 0.1) * band, MIN_ROOM, band - MIN_ROOM))
    y0, y1 = low, low + cw  # corridor walls
    walls, rooms = _outer(length, depth), []
    for ya, yb, wall_y in ((0.0, y0, y0), (y1, depth, y1)):
        xs = _partition(length, rng, *p["room_size"])
        gaps = []
        for i in range(len(xs) - 1):
            rooms.append([xs[i], ya, xs[i + 1], yb])
            gaps.append(_door_gap(xs[i], xs[i + 1], p["door_width"], rng))
            if i:
                walls.append([xs[i], ya, xs[i], yb])
        walls += _line_with_gaps(wall_y, 0.0, length, gaps, vertical=False)
    clr = p["robot_radius"] + START_MARGIN
    start = _sample_start(rng, walls, (clr, y0 + clr), (length - clr, y1 - clr), clr)
    walls, rooms = np.asarray(walls), np.asarray(rooms)
    if transpose:
        walls, rooms = walls[:, [1, 0, 3, 2]], rooms[:, [1, 0, 3, 2]]
        start = (start[1], start[0], start[2])
    return walls, rooms, start


def _segments_distance(a, others) -> np.ndarray:
    """Distances between segment a (4,) and segments others (K, 4) (0 where they cross)."""
    a = np.asarray(a, dtype=np.float64)
    others = np.asarray(others, dtype=np.float64).reshape(-1, 4)
    d = np.minimum(
        point_segment_distance(a.reshape(2, 2), others).min(axis=0),
        point_segment_distance(others.reshape(-1, 2, 2), a[None]).reshape(-1, 2).min(axis=1),
    )

    def cross(o, p, q):
        return (p[..., 0] - o[..., 0]) * (q[..., 1] - o[..., 1]) - (p[..., 1] - o[..., 1]) * (q[..., 0] - o[..., 0])

    p0, p1, q0, q1 = a[:2], a[2:], others[:, :2], others[:, 2:]
    crosses = (np.sign(cross(p0, p1, q0)) * np.sign(cross(p0, p1, q1)) < 0) & (
        np.sign(cross(q0, q1, p0)) * np.sign(cross(q0, q1, p1)) < 0
    )
    return np.where(crosses, 0.0, d)


def _open(w, h, rng, p, size):
    gap = p["min_gap"]
    num = p["num_pieces"]
    if num is None:
        num = int(np.clip(round(w * h / 15.0), 2, 12))
    lo_len, hi_len = p["piece_length"]
    pieces = []
    for _ in range(num):
        for _attempt in range(200):
            length = rng.uniform(lo_len, hi_len)
            angle = rng.choice([0.0, math.pi / 2]) if rng.random() < 0.5 else rng.uniform(0.0, math.pi)
            c = rng.uniform((0.0, 0.0), (w, h))
            half = 0.5 * length * np.array([math.cos(angle), math.sin(angle)])
            seg = np.concatenate([c - half, c + half])
            xs, ys = seg[0::2], seg[1::2]
            if xs.min() < gap or ys.min() < gap or xs.max() > w - gap or ys.max() > h - gap:
                continue
            if pieces and _segments_distance(seg, pieces).min() < gap:
                continue
            pieces.append(seg)
            break
    walls = _outer(w, h) + [list(s) for s in pieces]
    clr = p["robot_radius"] + START_MARGIN
    start = _sample_start(rng, walls, (clr, clr), (w - clr, h - clr), clr)
    return walls, np.zeros((0, 4)), start
