"""Section ``explore``: paper 003's mapping and exploration pieces (issue 57's performance targets).

Rows, each the median of ``runs`` runs after an untimed warm-up:

* ``grid_update``: ``OccupancyGrid.integrate_scan`` (numba kernel) on a 400 x 400 grid at 0.05 m
  (20 m x 20 m), scans of 2 x 640 beams of 5 m: two 57 deg fans (the Kinect pair's field of view,
  one beam per depth column), one facing ahead and one turned 90 deg, from origins that wander
  around the grid's centre; about half the beams return from a seeded range in 0.5-5 m (hits), the
  others are max-range returns (free to 5 m); ``explore_scans`` scans per run, scans/s;
* ``cloud_pipeline`` and ``cloud_pipeline_dec4``: ``depths_to_cells`` for one robot pose with a
  640 x 480 depth pair (57 deg, the two mounts below) at decimation 1 and 4: back-projection,
  0.05 m voxels, k = 20 normals, segmentation and projection onto the 400 x 400 grid, Hz
  (``explore_cloud_reps`` frames per run, on one thread: serial numba kernels, ``workers=1``);
* ``cloud_voxel_normals``: the like-for-like part of that pipeline, ``voxel_downsample`` (0.05 m)
  + ``estimate_normals`` (k = 20) on the pair's back-projected cloud (~580,000 points), Hz, beside
  the peer open3d (the ``[bench]`` extra) on the same cloud in the same run:
  ``PointCloud(Vector3dVector(points)).voxel_down_sample(0.05)`` then
  ``estimate_normals(KDTreeSearchParamKNN(20))`` (its own threads, OpenMP on every core; the
  numpy -> open3d conversion of the C-contiguous array is part of its figure, as it is part of a
  numpy caller's cost); open3d's voxel grid starts at the cloud's minimum - voxel / 2, navzoo's
  at the world origin, so the cloud is moved to make the two grids coincide: both get the same
  voxels (the counts are reported);
* ``frontier_plan``: ``FrontierPlanner.plan`` (explore_lite's rules, numba Dijkstra) on a
  deterministic synthetic 400 x 400 tri-state grid (four rooms with doors, a disc of 7 m known
  around the robot: free inside, its walls occupied, unknown beyond), ms per decision.

The depth scene: a 6 m x 5.5 m room (floor, four walls) with a 0.6 m x 0.6 m x 0.4 m box, seen
from the pose (1.0, 0.5, 0.3 rad) by mounts (x, y, z, yaw, pitch) = (0.1, 0, 0.3, 0.45, 0.3)
and (0.1, 0, 0.5, -0.45, 0.1), 0.2 % depth noise (seeded); every pixel sees a surface, ~5 % of
them nearer than 0.5 m.

The section is a list of task functions (``TASKS``); more rows (env steps/s, env + ExplorationMap
steps/s, POMDP decision s) are further functions appended there, each returning its rows.
Design targets (issue 57): grid >= 2,000 scans/s, pipeline >= 10 Hz (>= 20 Hz at decimation 4),
frontier decision <= 50 ms on 400 x 400.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
from tqdm import tqdm

from .common import peer_figure, peer_skipped, row

TITLE = "Exploration throughput (mapping, planners, ExploreRooms-v0)"
TARGETS = {"grid": 2000.0, "cloud": 10.0, "cloud_dec4": 20.0, "frontier_ms": 50.0, "pomdp_ms": 250.0, "env": 2000.0,
           "env_map": 500.0}
DEFAULTS = {"runs": 5, "explore_scans": 400, "explore_cloud_reps": 5, "explore_frontier_reps": 10,
            "explore_pomdp_reps": 5, "explore_env_steps": 2000}
QUICK = {"runs": 2, "explore_scans": 20, "explore_cloud_reps": 1, "explore_frontier_reps": 2,
         "explore_pomdp_reps": 1, "explore_env_steps": 50}

GRID = {"resolution": 0.05, "origin": (0.0, 0.0), "shape": (400, 400)}
FOV_DEG, BEAMS, MAX_RANGE = 57.0, 640, 5.0
IMAGE = (480, 640)
MOUNTS = ((0.1, 0.0, 0.3, 0.45, 0.3), (0.1, 0.0, 0.5, -0.45, 0.1))
POSE = (1.0, 0.5, 0.3)
# the box's top (z = 0.4) and front face (x = 2.2): (axis, value, (lower, upper) corner of the face)
BOX_FACES = ((2, 0.4, ((2.2, 0.9, 0.0), (2.8, 1.5, 1.0))), (0, 2.2, ((0.0, 0.9, 0.0), (9.0, 1.5, 0.4))))
CLOUD_GRID = {"origin": (-10.0, -10.0), "resolution": 0.05, "shape": (400, 400)}


def rate(fn: Callable[[], Any], calls: int) -> float:
    """Calls per second of ``fn`` over ``calls`` calls."""
    t0 = time.perf_counter()
    for _ in range(calls):
        fn()
    return calls / (time.perf_counter() - t0)


# --------------------------------------------------------------------------- inputs
def make_scans(n: int, seed: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """``n`` seeded scans (origin (2,), endpoints (1280, 2), hits (1280,)) near the grid's centre."""
    rng = np.random.default_rng(seed)
    half = np.radians(FOV_DEG) / 2
    scans = []
    for _ in range(n):
        origin = np.array([10.0, 10.0]) + rng.uniform(-2.0, 2.0, 2)
        heading = rng.uniform(-np.pi, np.pi)
        ends, hits = [], []
        for yaw in (0.0, -np.pi / 2):
            a = heading + yaw + np.linspace(-half, half, BEAMS)
            hit = rng.uniform(size=BEAMS) < 0.5
            r = np.where(hit, rng.uniform(0.5, MAX_RANGE, BEAMS), MAX_RANGE)
            ends.append(origin + r[:, None] * np.stack([np.cos(a), np.sin(a)], axis=1))
            hits.append(hit)
        scans.append((origin, np.concatenate(ends), np.concatenate(hits)))
    return scans


def room_depths(seed: int) -> list[np.ndarray]:
    """The depth pair (z-depth along each camera's optical axis) of the room scene (module docstring)."""
    from navzoo.core.pinhole import pixel_rays
    from navzoo.core.rotations import rot_y, rot_z

    rays = pixel_rays(*IMAGE, FOV_DEG)  # body rays with x = 1: a range along them is the z-depth
    rng = np.random.default_rng(seed)
    planes = ((2, 0.0), (0, 4.0), (0, -2.0), (1, 3.0), (1, -2.5))  # floor and walls: (axis, value)
    depths = []
    for mount in MOUNTS:
        R = rot_z(POSE[2]) @ rot_z(mount[3]) @ rot_y(mount[4])
        t = rot_z(POSE[2]) @ np.array(mount[:3]) + np.array([POSE[0], POSE[1], 0.0])
        d = rays @ R.T
        best = np.full(IMAGE, np.inf)
        with np.errstate(divide="ignore", invalid="ignore"):
            for axis, value in planes:
                s = (value - t[axis]) / d[..., axis]
                best = np.where((s > 0) & (s < best), s, best)
            for axis, value, inside in BOX_FACES:
                s = (value - t[axis]) / d[..., axis]
                q = t + s[..., None] * d
                lo, hi = np.array(inside[0]), np.array(inside[1])
                hit = (s > 0) & (s < best) & np.all((q >= lo) & (q <= hi), axis=-1)
                best = np.where(hit, s, best)
        depths.append(best * (1.0 + rng.normal(0.0, 0.002, IMAGE)))
    return depths


def frontier_grid() -> tuple[np.ndarray, tuple[float, float]]:
    """The synthetic 400 x 400 tri-state grid (-1 unknown, 0 free, 1 occupied) and the robot's (x, y)."""
    rows, cols = GRID["shape"]
    res = GRID["resolution"]
    r, c = np.mgrid[0:rows, 0:cols]
    wall = (r < 2) | (r >= rows - 2) | (c < 2) | (c >= cols - 2)
    wall |= ((c >= 199) & (c <= 201)) & ~(((r >= 90) & (r < 110)) | ((r >= 290) & (r < 310)))  # doors 1 m
    wall |= ((r >= 199) & (r <= 201)) & ~(((c >= 60) & (c < 80)) | ((c >= 320) & (c < 340)))
    robot = (5.0, 6.0)
    known = np.hypot((c + 0.5) * res - robot[0], (r + 0.5) * res - robot[1]) < 7.0
    grid = np.full((rows, cols), -1, dtype=np.int8)
    grid[known] = 0
    grid[known & wall] = 1
    return grid, robot


# --------------------------------------------------------------------------- tasks
def task_grid_update(s: dict[str, Any], reps) -> list[dict[str, Any]]:
    from navzoo.estimators.mapping import OccupancyGrid

    scans = make_scans(s["explore_scans"], s["seed"])

    def one_run() -> float:
        grid = OccupancyGrid(**GRID)
        grid.integrate_scan(*scans[0])  # warm-up (and the numba compile on the first run)
        t0 = time.perf_counter()
        for scan in scans:
            grid.integrate_scan(*scan)
        return len(scans) / (time.perf_counter() - t0)

    values = [one_run() for _ in reps("grid update")]
    return [row("grid_update", f"OccupancyGrid.integrate_scan, 2 x {BEAMS} beams of {MAX_RANGE:g} m, 400 x 400 grid "
                               "at 0.05 m", "scans/s", values, target=(">=", TARGETS["grid"]),
                scans_per_run=len(scans), beams_per_scan=2 * BEAMS)]


def open3d_version() -> tuple[Any, str | None]:
    """(the module, None) when open3d imports, else (None, the reason)."""
    try:
        import open3d
    except ImportError:
        return None, "not installed (the [bench] extra)"
    except Exception as exc:  # noqa: BLE001 - any import failure is reported, never hidden
        return None, f"does not import ({type(exc).__name__}: {exc})"
    return open3d, None


def task_cloud(s: dict[str, Any], reps) -> list[dict[str, Any]]:
    from navzoo.estimators.mapping import depth_to_points, depths_to_cells, estimate_normals, voxel_downsample

    depths = room_depths(s["seed"])
    n = s["explore_cloud_reps"]
    rows = []
    for dec, key in ((1, "cloud_pipeline"), (4, "cloud_pipeline_dec4")):
        def frame(dec=dec):
            return depths_to_cells(depths, FOV_DEG, MOUNTS, POSE, decimation=dec, **CLOUD_GRID)

        out = frame()  # warm-up
        values = [rate(frame, n) for _ in reps(key)]
        target = TARGETS["cloud"] if dec == 1 else TARGETS["cloud_dec4"]
        rows.append(row(key, f"depths_to_cells, 640 x 480 depth pair, decimation {dec} ({out.depth.valid:,} points, "
                             f"{len(out.points):,} voxels)", "Hz", values, target=(">=", target),
                        decimation=dec, frames_per_run=n, points=out.depth.valid, voxels=len(out.points)))

    points = np.concatenate([depth_to_points(d, FOV_DEG, m, POSE)[0] for d, m in zip(depths, MOUNTS)])
    # open3d's voxels start at the cloud's minimum - voxel / 2, navzoo's at the world origin: the cloud moved
    # so that the two grids coincide gives both the same voxels (a floor at z = 0 would straddle navzoo's)
    points = np.ascontiguousarray(points - (points.min(axis=0) - 0.025))
    sensor = np.mean([m[:3] for m in MOUNTS], axis=0)  # any viewpoint: orientation is not what is timed

    def ours():
        return estimate_normals(voxel_downsample(points, 0.05), 20, sensor)

    voxels = len(ours()[0])
    values = [rate(ours, n) for _ in reps("voxel + normals")]
    o3d, reason = (None, "skipped (--no-peer)") if s["no_peer"] else open3d_version()
    desc = "open3d voxel_down_sample(0.05) + estimate_normals(KNN 20)"
    if o3d is None:
        peer = peer_skipped(desc, reason)
    else:
        def theirs():
            cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points)).voxel_down_sample(0.05)
            cloud.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(20))
            return cloud

        peer_voxels = len(theirs().points)
        peer = peer_figure(f"open3d {o3d.__version__} voxel_down_sample(0.05) + estimate_normals(KNN 20), "
                           f"{peer_voxels:,} voxels", [rate(theirs, n) for _ in reps("open3d")],
                           version=o3d.__version__, voxels=peer_voxels)
    rows.append(row("cloud_voxel_normals", f"voxel_downsample(0.05) + estimate_normals(k = 20), the pair's "
                                           f"{len(points):,} points ({voxels:,} voxels)", "Hz", values, peer=peer,
                    frames_per_run=n, points=len(points), voxels=voxels))
    return rows


def task_frontier(s: dict[str, Any], reps) -> list[dict[str, Any]]:
    from navzoo.estimators.exploration.frontier import FrontierPlanner

    grid, robot = frontier_grid()
    planner = FrontierPlanner(resolution=GRID["resolution"], origin=GRID["origin"])
    goal = planner.plan(grid, robot)  # warm-up (numba compile)
    n = s["explore_frontier_reps"]
    values = [1e3 / rate(lambda: planner.plan(grid, robot), n) for _ in reps("frontier")]
    return [row("frontier_plan", f"FrontierPlanner.plan, synthetic 400 x 400 grid ({int((grid == 0).sum()):,} free "
                                 f"cells, {goal.reachable if goal else 0} reachable frontiers)", "ms/decision", values,
                higher_is_better=False, target=("<=", TARGETS["frontier_ms"]), calls_per_run=n)]


def _spin_steps(env, n: int) -> None:
    """``n`` steps turning on the spot and creeping forward (no collision, every sensor ray cast)."""
    action = np.array([-0.9, 0.6], dtype=np.float32)
    for _ in range(n):
        env.step(action)


def task_env(s: dict[str, Any], reps) -> list[dict[str, Any]]:
    import gymnasium as gym

    import navzoo  # noqa: F401  (registers the envs)
    from navzoo.wrappers import ExplorationMap

    rows, n = [], s["explore_env_steps"]
    for key, label, wrap, target in (("explore_env", "ExploreRooms-v0 (2 x 64 beams, 10 m rooms)", False,
                                      TARGETS["env"]),
                                     ("explore_env_map", "ExploreRooms-v0 + ExplorationMap (2 x 640 beams)", True,
                                      TARGETS["env_map"])):
        env = gym.make("ExploreRooms-v0", max_steps=10 * n + 10)
        env = ExplorationMap(env) if wrap else env
        env.reset(seed=s["seed"])
        _spin_steps(env, 20)  # warm-up (numba compile)
        values = []
        for _ in reps(key):
            env.reset(seed=s["seed"])
            t0 = time.perf_counter()
            _spin_steps(env, n)
            values.append(n / (time.perf_counter() - t0))
        env.close()
        rows.append(row(key, label, "steps/s", values, target=(">=", target), steps_per_run=n))
    return rows


def task_pomdp(s: dict[str, Any], reps) -> list[dict[str, Any]]:
    from navzoo.estimators.exploration import PartialMapSimulation

    grid, robot = frontier_grid()
    prob = np.where(grid == 0, 0.12, np.where(grid == 1, 0.97, 0.5))
    planner = PartialMapSimulation(resolution=GRID["resolution"], origin=GRID["origin"], observed_p=(0.12, 0.97))
    pose = np.array([robot[0], robot[1], 0.0])
    planner.plan(prob, pose, np.random.default_rng(0))  # warm-up (numba compile)
    n = s["explore_pomdp_reps"]
    values = []
    for k in reps("pomdp"):
        rng = np.random.default_rng(k)
        t0 = time.perf_counter()
        for _ in range(n):
            planner.plan(prob, pose, rng)
        values.append(1e3 * (time.perf_counter() - t0) / n)
    return [row("pomdp_plan", "PartialMapSimulation.plan (N 10, H 3 x 1 s, I 5), the same 400 x 400 grid",
                "ms/decision", values, higher_is_better=False, target=("<=", TARGETS["pomdp_ms"]), calls_per_run=n)]


# (name for the progress bar, task): each task returns its rows; add new rows as new tasks here
TASKS: list[tuple[str, Callable[..., list[dict[str, Any]]]]] = [
    ("grid update", task_grid_update),
    ("point-cloud pipeline + open3d", task_cloud),
    ("frontier decision", task_frontier),
    ("POMDP decision", task_pomdp),
    ("env steps", task_env),
]


def tasks(s: dict[str, Any]) -> list[str]:
    return [name for name, _ in TASKS]


def run(s: dict[str, Any], bar: tqdm) -> tuple[list[dict[str, Any]], dict[str, Any], list[str]]:
    """Measure the section; returns (rows, extra JSON, notes)."""
    for key in ("explore_scans", "explore_cloud_reps", "explore_frontier_reps", "explore_pomdp_reps",
                "explore_env_steps"):
        if s[key] < 1:
            raise ValueError(f"{key}={s[key]} must be >= 1")
    reps = lambda desc: tqdm(range(s["runs"]), desc=desc, unit="run", leave=False)
    rows: list[dict[str, Any]] = []
    for name, task in TASKS:
        bar.set_postfix_str(name)
        rows.extend(task(s, reps))
        bar.update()
    o3d, _ = (None, None) if s["no_peer"] else open3d_version()
    extra = {"grid": {"resolution": GRID["resolution"], "shape": list(GRID["shape"])},
             "depth_scene": {"image": list(IMAGE), "fov_deg": FOV_DEG, "mounts": [list(m) for m in MOUNTS],
                             "pose": list(POSE), "seed": s["seed"]},
             "open3d_version": getattr(o3d, "__version__", None)}
    notes = ["grid: 400 x 400 cells of 0.05 m; each scan two 57 deg fans of 640 beams (one ahead, one turned 90 deg), "
             "about half of them hits in 0.5-5 m, the rest max-range (5 m) returns; seeded origins near the centre",
             "point cloud: one 640 x 480 depth pair of a seeded room scene (floor, walls, a box), navzoo on one "
             "thread (serial numba kernels, cKDTree workers=1 where used); open3d on its own threads (all cores), "
             "its figure includes the numpy -> open3d conversion; for the voxel + normals row the cloud is moved so "
             "that open3d's voxel grid (from the cloud's minimum - voxel / 2) and navzoo's (from the world origin) "
             "coincide",
             "frontier and POMDP: a deterministic synthetic grid (four rooms with 1 m doors, 7 m known around the "
             "robot; for the POMDP free 0.12, occupied 0.97, unknown 0.5); env: turning on the spot and creeping "
             "forward in a seeded 10 m rooms layout, no collision, every step's rays cast",
             f"design targets (issue 57): grid >= {TARGETS['grid']:,.0f} scans/s, pipeline >= {TARGETS['cloud']:g} Hz "
             f"(>= {TARGETS['cloud_dec4']:g} Hz at decimation 4), frontier decision <= {TARGETS['frontier_ms']:g} ms, "
             f"POMDP decision <= {TARGETS['pomdp_ms']:g} ms, env >= {TARGETS['env']:,.0f} steps/s and >= "
             f"{TARGETS['env_map']:,.0f} with ExplorationMap"]
    return rows, extra, notes
