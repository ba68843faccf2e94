"""The POMDP exploration planner of paper 003: "partial map simulation" (the seed's Procedure 1).

Procedure 1 of ``seeds/003_*.txt`` ("The partial map simulation process based on the POMDP
model") is Lauri & Ritala's forward-simulation planner: N control sequences ("particles") of H
decision epochs are rolled out on the current grid with simulated ray observations, weighted by
their accumulated information gain, resampled when the weights degenerate, perturbed by a
Gaussian kernel and re-evaluated, I times; the best sequence gives the goal pose X_g and its
reward R_g. Where the OCR garbles a value, it is filled from Lauri & Ritala's planner or from
the issue, as listed here.

Model (``spec/exploration.md``):

* state: the pose (x, y, theta) and the occupancy-probability grid (0.5 = unknown); controls
  (v, w) held for one decision epoch; unicycle motion integrated exactly at ``sim_dt`` (the arc
  of ``navzoo.core.motion.integrate_unicycle``, sinc form, exact for w -> 0; the seed's eq. 4);
* observation: the two depth sensors as wedges of beams (``DepthWedges``: Kinect 57 deg FOV,
  0.5-5 m, the second one mounted at -90 deg; the seed's platform section), each beam walked cell
  by cell through the grid (Amanatides & Woo). Unknown cells are simulated as free (the ray passes
  on); a known-occupied cell (p > 0.5) is observed and stops the ray; a cell is observed when the
  part of the ray between ``min_range`` and ``max_range`` passes through it;
* reward: information gain, the entropy drop of the observed cells, with cell entropy
  E(p) = -p ln p - (1 - p) ln(1 - p) (the seed's eq. 5) in nats. A simulated observation makes a
  cell certain (the issue's model), so its gain is its current entropy (ln 2 for an unknown cell),
  and a cell counts once per rollout (a per-rollout stamp array; the map is never copied).
  ``observed_p`` (free, occupied), default (0, 1), is the probability an observation leaves (the
  gain is max(E(p) - E(p'), 0)): a map whose probabilities are clamped (``OccupancyGrid``'s
  [0.12, 0.97]) never reaches entropy 0, so with the default a converged free cell still pays
  E(0.12) = 0.37 nats; pass ``observed_p=(0.12, 0.97)`` there so that known space pays nothing;
* collision: a rollout stops at the first simulated pose (after the start, which is exempt: the
  robot is where it is) whose disc of ``robot_radius`` touches a known-occupied cell or leaves the
  grid; the last collision-free pose is the sequence's end pose (its goal).

Procedure 1 with our values:

* iteration 1 draws the N sequences uniformly over ``v_range`` x ``w_range`` per epoch (the issue's
  reading of line 5, "U ~ G(U_range)"); each later iteration i perturbs them with a Gaussian kernel
  whose standard deviation is ``kernel_std`` (0.25) of each control's range times
  ``kernel_shrink ** (i - 2)`` (0.5), clipped to the ranges (line 7). Our choice, as neither the OCR
  nor the issue gives the kernel: a first step of a quarter range (a little below the spread of
  the uniform draw, range / sqrt 12 = 0.29 range) moves the particles to new neighbourhoods, and
  halving it each iteration ends at 1/32 of the range at i = 5 (0.0125 m/s, 0.0625 rad/s): a
  coarse-to-fine search, as the shrinking kernels of Lauri & Ritala's planner do;
* weights are the sequences' rewards normalised to sum 1 (uniform when all are 0); systematic
  resampling when the effective sample size 1 / sum w^2 < ``ess_threshold`` N (line 24's
  "W < eps N", with the issue's eps = 0.33);
  the best sequence over all iterations is kept (line 28's argmax);
* "4i + 3 simulated observations" (the issue; line 10's c_i): iteration i simulates 4i + 3
  observations evenly spaced along the H x epoch horizon, at t_j = j T / (4i + 3), j = 1..4i+3
  (the current pose's own view is already in the map), so later iterations refine the reward
  estimate. Only instants the rollout reaches collision-free are observed. Procedure 1's inner
  loop over j = 1..c_i repeats the simulation with sampled map hypotheses; our simulation is
  deterministic (unknown = free), so repeats would be identical and the count goes into the
  number of observation instants instead;
* defaults: N = 10 sequences, H = 3 epochs of 1 s, I = 5 iterations, v in [0.3, 0.7] m/s (0.7 is
  the Kobuki's top speed), w in [-1, 1] rad/s, ``sim_dt`` 0.1 s (the issue's values, Lauri &
  Ritala's scale); robot radius 0.18 m (the issue's, as ``FrontierPlanner``'s);
  ``min_reward_cells`` = 30: R_g below 30 ln 2 nats (30 unknown cells' worth; 30 (ln 2 -
  E(observed_p[0])) in general) falls back to frontier search (``min_reward``), the issue's
  threshold.

Two implementations of the rollouts with identical observed cell sets, end poses and rewards: a
numba kernel (per ray, per-rollout stamps, observed cells summed in index order) and a numpy
reference (``backend="numpy"``: the rays of all observations of a rollout walked in lockstep,
the cells made unique with ``np.unique``). Written here, not taken from a library: no maintained
Python package simulates sensor information gain on an occupancy grid (Lauri & Ritala's code is
C++ / ROS).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from navzoo.core.raycast import HAVE_NUMBA

if HAVE_NUMBA:
    import numba

__all__ = ["DepthWedges", "PartialMapSimulation", "PomdpDecision", "Rollout", "cell_entropy"]

_BACKENDS = ("numba", "numpy")
_LN2 = math.log(2.0)


def cell_entropy(p):
    """E(p) = -p ln p - (1 - p) ln(1 - p) in nats (0 at p = 0 and p = 1)."""
    p = np.asarray(p, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        e = -(p * np.log(p)) - (1.0 - p) * np.log1p(-p)
    return np.where((p <= 0.0) | (p >= 1.0), 0.0, e)


def _number(value, name: str, lo: float | None = None, lo_open: bool = False, hi: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}={value!r} must be a number")
    v = float(value)
    ok = math.isfinite(v)
    if ok and lo is not None:
        ok = v > lo if lo_open else v >= lo
    if ok and hi is not None:
        ok = v <= hi
    if not ok:
        rng = f"{'(' if lo_open else '['}{lo if lo is not None else '-inf'}, {hi if hi is not None else 'inf'}]"
        raise ValueError(f"{name}={value!r} must be a finite number in {rng}")
    return v


def _integer(value, name: str, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
        raise ValueError(f"{name}={value!r} must be an integer >= {lo}")
    return int(value)


def _interval(value, name: str) -> tuple[float, float]:
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r} must be a pair (low, high)") from None
    lo, hi = _number(lo, f"{name}[0]"), _number(hi, f"{name}[1]")
    if lo > hi:
        raise ValueError(f"{name}={value!r} must have low <= high")
    return lo, hi


@dataclass(frozen=True)
class DepthWedges:
    """The robot's depth sensors as planar wedges of beams (the seed's two Kinects: 57 deg
    horizontal FOV, 0.5-5 m; the second one looking sideways, at -90 deg, to widen the view).

    Beam k of the wedge mounted at yaw ``m`` points at ``m + fov ((k + 0.5) / n_beams - 0.5)`` in
    the robot frame. ``n_beams`` = 64 per wedge (0.9 deg apart: at 5 m, 0.078 m, about one
    0.05 m cell, so the wedge's far edge is covered)."""

    mount_yaws: tuple[float, ...] = (0.0, -math.pi / 2)
    fov: float = math.radians(57.0)
    n_beams: int = 64
    min_range: float = 0.5
    max_range: float = 5.0

    def __post_init__(self) -> None:
        yaws = self.mount_yaws
        if not isinstance(yaws, (tuple, list)) or not yaws:
            raise ValueError(f"mount_yaws={yaws!r} must be a non-empty tuple of angles")
        for k, yaw in enumerate(yaws):
            _number(yaw, f"mount_yaws[{k}]")
        object.__setattr__(self, "mount_yaws", tuple(float(y) for y in yaws))
        _number(self.fov, "fov", 0.0, True, 2.0 * math.pi)
        _integer(self.n_beams, "n_beams", 1)
        _number(self.min_range, "min_range", 0.0)
        _number(self.max_range, "max_range", 0.0, True)
        if not self.min_range < self.max_range:
            raise ValueError(f"min_range={self.min_range!r} must be below max_range={self.max_range!r}")

    def beam_angles(self) -> np.ndarray:
        """All beams' angles in the robot frame, wedge by wedge, (len(mount_yaws) * n_beams,)."""
        k = (np.arange(self.n_beams) + 0.5) / self.n_beams - 0.5
        return np.concatenate([yaw + self.fov * k for yaw in self.mount_yaws])


class Rollout(NamedTuple):
    """One simulated sequence: its ``reward`` (nats), ``end_pose`` (the last collision-free pose),
    the collision-free ``poses`` (P, 3) at ``sim_dt`` from the start, ``stopped`` (True when a
    collision or the grid's edge cut it short) and the ``observed`` cells (H, W) bool."""

    reward: float
    end_pose: np.ndarray
    poses: np.ndarray
    stopped: bool
    observed: np.ndarray


class PomdpDecision(NamedTuple):
    """What ``PartialMapSimulation.plan`` returns.

    ``goal`` (3,): the best sequence's end pose (its last collision-free pose); ``controls``
    (H, 2): its (v, w) per epoch; ``reward``: its information gain (nats); ``rewards`` (N,): the
    final iteration's rewards; ``fallback``: ``reward < min_reward`` (use frontier search);
    ``path`` (P, 3): the best sequence's collision-free poses at ``sim_dt``; ``n_rollouts``: the
    rollouts simulated; ``iterations``; ``resampled``: how many iterations resampled."""

    goal: np.ndarray
    controls: np.ndarray
    reward: float
    rewards: np.ndarray
    fallback: bool
    path: np.ndarray
    n_rollouts: int
    iterations: int
    resampled: int


@dataclass(frozen=True)
class PartialMapSimulation:
    """Procedure 1's planner (module docstring for the model and where each default comes from).

    ``resolution`` / ``origin``: the grid's (cell (row, col) centred at ``origin + ((col + 0.5) r,
    (row + 0.5) r)``, as ``OccupancyGrid``); ``n_sequences`` N, ``horizon`` H epochs of ``epoch``
    seconds, ``iterations`` I; ``kernel_std`` (a fraction of each control range) and
    ``kernel_shrink`` the perturbation kernel; ``backend`` ``"numba"`` (numpy without numba) or
    ``"numpy"``."""

    resolution: float = 0.05
    origin: tuple[float, float] = (0.0, 0.0)
    sensor: DepthWedges = field(default_factory=DepthWedges)
    robot_radius: float = 0.18
    v_range: tuple[float, float] = (0.3, 0.7)
    w_range: tuple[float, float] = (-1.0, 1.0)
    n_sequences: int = 10
    horizon: int = 3
    epoch: float = 1.0
    sim_dt: float = 0.1
    iterations: int = 5
    ess_threshold: float = 0.33
    kernel_std: float = 0.25
    kernel_shrink: float = 0.5
    min_reward_cells: float = 30.0
    observed_p: tuple[float, float] = (0.0, 1.0)
    backend: str = "numba"

    def __post_init__(self) -> None:
        _number(self.resolution, "resolution", 0.0, True)
        try:
            ox, oy = self.origin
        except (TypeError, ValueError):
            raise ValueError(f"origin={self.origin!r} must be two finite numbers") from None
        _number(ox, "origin[0]")
        _number(oy, "origin[1]")
        if not isinstance(self.sensor, DepthWedges):
            raise ValueError(f"sensor={self.sensor!r} must be a DepthWedges")
        _number(self.robot_radius, "robot_radius", 0.0)
        object.__setattr__(self, "v_range", _interval(self.v_range, "v_range"))
        object.__setattr__(self, "w_range", _interval(self.w_range, "w_range"))
        _integer(self.n_sequences, "n_sequences", 1)
        _integer(self.horizon, "horizon", 1)
        _integer(self.iterations, "iterations", 1)
        _number(self.epoch, "epoch", 0.0, True)
        _number(self.sim_dt, "sim_dt", 0.0, True, self.epoch)
        ratio = self.epoch / self.sim_dt
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValueError(f"sim_dt={self.sim_dt!r} must divide epoch={self.epoch!r} into whole steps")
        _number(self.ess_threshold, "ess_threshold", 0.0, False, 1.0)
        _number(self.kernel_std, "kernel_std", 0.0)
        _number(self.kernel_shrink, "kernel_shrink", 0.0, True, 1.0)
        _number(self.min_reward_cells, "min_reward_cells", 0.0)
        pf, po = _interval(self.observed_p, "observed_p")
        if not (0.0 <= pf <= 0.5 <= po <= 1.0):
            raise ValueError(f"observed_p={self.observed_p!r} must be (free, occupied) with 0 <= free <= 0.5 <= "
                             "occupied <= 1")
        object.__setattr__(self, "observed_p", (pf, po))
        if self.backend not in _BACKENDS:
            raise ValueError(f"backend={self.backend!r} is not one of {list(_BACKENDS)}")

    # ------------------------------------------------------------------------------------------
    @property
    def min_reward(self) -> float:
        """The fallback threshold: ``min_reward_cells`` unknown cells' gain, ``min_reward_cells (ln 2 -
        E(observed_p[0]))`` nats (``min_reward_cells ln 2`` with the default ``observed_p``)."""
        return float(self.min_reward_cells) * (_LN2 - float(cell_entropy(self.observed_p[0])))

    @property
    def steps_per_epoch(self) -> int:
        return int(round(self.epoch / self.sim_dt))

    @staticmethod
    def observations_at(iteration: int) -> int:
        """The simulated observations per rollout at ``iteration`` (1-based): 4 i + 3."""
        return 4 * int(iteration) + 3

    # ------------------------------------------------------------------------------------------
    def plan(self, probability, pose, rng=None) -> PomdpDecision:
        """Procedure 1 on an (H, W) occupancy-probability grid from ``pose`` (x, y, theta);
        ``rng`` a ``numpy.random.Generator`` (or a seed)."""
        prob = _probability_grid(probability)
        start = self._pose(pose, prob.shape)
        occ, ent = _maps(prob, self.observed_p)
        rng = np.random.default_rng(rng)
        N, He = self.n_sequences, self.horizon
        lo = np.array([self.v_range[0], self.w_range[0]])
        hi = np.array([self.v_range[1], self.w_range[1]])
        stamp = np.zeros(prob.size, dtype=np.int32)
        U = rng.uniform(lo, hi, size=(N, He, 2))
        best_reward, best = -math.inf, None
        rewards = np.zeros(N)
        resampled = 0
        for i in range(1, self.iterations + 1):
            if i > 1:
                total = rewards.sum()
                w = rewards / total if total > 0.0 else np.full(N, 1.0 / N)
                if 1.0 / np.sum(w * w) < self.ess_threshold * N:
                    U = U[_systematic(w, rng)]
                    resampled += 1
                std = self.kernel_std * (hi - lo) * self.kernel_shrink ** (i - 2)
                U = np.clip(U + rng.normal(size=U.shape) * std, lo, hi)
            rewards, ends, safe, paths = self._simulate(occ, ent, start, U, self.observations_at(i), stamp,
                                                        1 + (i - 1) * N)
            k = int(np.argmax(rewards))
            if rewards[k] > best_reward:
                best_reward = float(rewards[k])
                best = (ends[k].copy(), U[k].copy(), paths[k, :safe[k] + 1].copy())
        goal, controls, path = best
        return PomdpDecision(goal, controls, best_reward, rewards.copy(), bool(best_reward < self.min_reward),
                             path, N * self.iterations, self.iterations, resampled)

    def rollout(self, probability, pose, controls, n_observations: int | None = None) -> Rollout:
        """Simulate one control sequence ``controls`` (H, 2) of (v, w) per epoch from ``pose``, with
        ``n_observations`` evenly spaced observations (default: the last iteration's 4 I + 3)."""
        prob = _probability_grid(probability)
        start = self._pose(pose, prob.shape)
        U = np.asarray(controls, dtype=np.float64)
        if U.shape != (self.horizon, 2) or not np.isfinite(U).all():
            raise ValueError(f"controls must be a finite ({self.horizon}, 2) array, got shape {U.shape}")
        n_obs = self.observations_at(self.iterations) if n_observations is None else \
            _integer(n_observations, "n_observations", 0)
        occ, ent = _maps(prob, self.observed_p)
        stamp = np.zeros(prob.size, dtype=np.int32)
        rewards, ends, safe, paths = self._simulate(occ, ent, start, U[None], n_obs, stamp, 1)
        n_steps = self.horizon * self.steps_per_epoch
        return Rollout(float(rewards[0]), ends[0], paths[0, :safe[0] + 1].copy(), bool(safe[0] < n_steps),
                       (stamp == 1).reshape(prob.shape))

    # ------------------------------------------------------------------------------------------
    def _pose(self, pose, shape) -> np.ndarray:
        try:
            p = np.asarray(pose, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"pose={pose!r} must be (x, y, theta)") from None
        if p.shape != (3,) or not np.isfinite(p).all():
            raise ValueError(f"pose={pose!r} must be three finite numbers (x, y, theta)")
        u = (p[0] - self.origin[0]) / self.resolution
        v = (p[1] - self.origin[1]) / self.resolution
        if not (0.0 <= u < shape[1] and 0.0 <= v < shape[0]):
            raise ValueError(f"pose={pose!r} is outside the {shape[0]} x {shape[1]} grid")
        return p

    def _simulate(self, occ, ent, start, U, n_obs, stamp, stamp0):
        N = U.shape[0]
        spe = self.steps_per_epoch
        n_steps = self.horizon * spe
        rewards = np.zeros(N)
        ends = np.zeros((N, 3))
        safe = np.zeros(N, dtype=np.int64)
        paths = np.zeros((N, n_steps + 1, 3))
        args = (occ, ent, float(self.origin[0]), float(self.origin[1]), float(self.resolution), start,
                np.ascontiguousarray(U, dtype=np.float64), spe, float(self.sim_dt), int(n_obs),
                self.sensor.beam_angles(), self.sensor.min_range / self.resolution,
                self.sensor.max_range / self.resolution, self.robot_radius / self.resolution)
        if self.backend == "numba" and HAVE_NUMBA:
            buf = np.empty(occ.size, dtype=np.int64)
            _rollouts_numba(*args, stamp, int(stamp0), buf, rewards, ends, safe, paths)
        else:
            _rollouts_numpy(*args, stamp, int(stamp0), rewards, ends, safe, paths)
        return rewards, ends, safe, paths


def _probability_grid(probability) -> np.ndarray:
    try:
        arr = np.asarray(probability)
    except (TypeError, ValueError):
        raise ValueError("probability must be a 2-D array of occupancy probabilities") from None
    if arr.dtype.kind not in "fiub":
        raise ValueError(f"probability must be a numeric array, got dtype {arr.dtype}")
    if arr.ndim != 2 or arr.size == 0:
        raise ValueError(f"probability must be a non-empty 2-D grid, got shape {arr.shape}")
    arr = arr.astype(np.float64)
    if not np.isfinite(arr).all():
        raise ValueError("probability holds NaN or inf")
    if arr.min() < 0.0 or arr.max() > 1.0:
        raise ValueError(f"probability holds values outside [0, 1] (min {arr.min()}, max {arr.max()})")
    return arr


def _maps(prob: np.ndarray, observed_p=(0.0, 1.0)):
    """The known-occupied mask (p > 0.5) and each cell's gain when observed, max(E(p) - E(p'), 0)
    with p' = ``observed_p`` (free, occupied) by the cell's kind (E(p) for the default (0, 1))."""
    occupied = prob > 0.5
    occ = np.ascontiguousarray(occupied, dtype=np.uint8)
    after = np.where(occupied, cell_entropy(observed_p[1]), cell_entropy(observed_p[0]))
    gain = np.ascontiguousarray(np.maximum(cell_entropy(prob) - after, 0.0))
    return occ, gain


def _systematic(w: np.ndarray, rng) -> np.ndarray:
    """Systematic resampling: the indices of N draws from ``w`` with one uniform offset."""
    n = len(w)
    positions = (rng.uniform() + np.arange(n)) / n
    return np.minimum(np.searchsorted(np.cumsum(w), positions, side="right"), n - 1)


# ----------------------------------------------------------------------------------------------
# shared scalar pieces (pure Python; the numba kernel compiles the same source)
# ----------------------------------------------------------------------------------------------

def _arc(x, y, th, v, w, dt):
    """The exact arc of a constant twist over ``dt`` (``core.motion.integrate_unicycle``'s)."""
    half = 0.5 * w * dt
    sinc = 1.0 if half == 0.0 else math.sin(half) / half
    chord = v * dt * sinc
    mid = th + half
    return (x + chord * math.cos(mid), y + chord * math.sin(mid),
            (th + w * dt + math.pi) % (2.0 * math.pi) - math.pi)


def _collides(occ, x, y, ox, oy, res, rg):
    """Whether the disc of radius ``rg`` cells at (x, y) leaves the grid or touches an occupied
    cell's closed square."""
    rows, cols = occ.shape
    cx = (x - ox) / res
    cy = (y - oy) / res
    if cx - rg < 0.0 or cx + rg > cols or cy - rg < 0.0 or cy + rg > rows:
        return True
    c0 = int(math.floor(cx - rg))
    c1 = min(int(math.floor(cx + rg)), cols - 1)
    r0 = int(math.floor(cy - rg))
    r1 = min(int(math.floor(cy + rg)), rows - 1)
    r2 = rg * rg
    for r in range(r0, r1 + 1):
        dy = max(r - cy, 0.0, cy - (r + 1))
        for c in range(c0, c1 + 1):
            if occ[r, c]:
                dx = max(c - cx, 0.0, cx - (c + 1))
                if dx * dx + dy * dy <= r2:
                    return True
    return False


def _make_path(arc, collides):
    """The sequence integrator on the given arc and collision functions (plain, or their numba builds)."""

    def path_of(occ, ox, oy, res, x, y, th, controls, spe, dt, rg, path):
        """Integrate the sequence at ``dt`` into ``path`` (n_steps + 1, 3); returns the index of the last
        collision-free pose."""
        n_steps = controls.shape[0] * spe
        path[0, 0] = x
        path[0, 1] = y
        path[0, 2] = th
        for s in range(n_steps):
            k = s // spe
            x1, y1, th1 = arc(x, y, th, float(controls[k, 0]), float(controls[k, 1]), dt)
            if collides(occ, x1, y1, ox, oy, res, rg):
                return s
            x, y, th = x1, y1, th1
            path[s + 1, 0] = x
            path[s + 1, 1] = y
            path[s + 1, 2] = th
        return n_steps

    return path_of


_path = _make_path(_arc, _collides)


def _obs_pose(path, controls, spe, dt, n_steps, n_obs, j):
    """The pose at observation instant j of n_obs (t_j = j T / n_obs), from the lattice pose before it."""
    num = j * n_steps
    s = num // n_obs
    rem = num - s * n_obs
    px, py, pth = float(path[s, 0]), float(path[s, 1]), float(path[s, 2])
    if rem > 0:
        k = s // spe
        px, py, pth = _arc(px, py, pth, float(controls[k, 0]), float(controls[k, 1]), dt * rem / n_obs)
    return px, py, pth


if HAVE_NUMBA:
    _arc_nb = numba.njit(cache=True)(_arc)
    _collides_nb = numba.njit(cache=True)(_collides)

    _path_nb = numba.njit(_make_path(_arc_nb, _collides_nb))

    @numba.njit(cache=True)
    def _rollouts_numba(occ, ent, ox, oy, res, pose, U, spe, dt, n_obs, beams, rmin, rmax, rg,
                        stamp, stamp0, buf, rewards, ends, safe, paths):  # pragma: no cover - compiled
        """Every sequence of ``U`` (N, H, 2): path, then the observations; each ray walked cell by
        cell, its new cells (stamp != this rollout's id) collected in ``buf`` and summed in index
        order after the rollout (the numpy reference's order)."""
        rows, cols = occ.shape
        N = U.shape[0]
        n_steps = U.shape[1] * spe
        B = beams.shape[0]
        ent_flat = ent.ravel()
        for n in range(N):
            sid = stamp0 + n
            ctrl = U[n]
            path = paths[n]
            stop = _path_nb(occ, ox, oy, res, pose[0], pose[1], pose[2], ctrl, spe, dt, rg, path)
            safe[n] = stop
            ends[n, 0] = path[stop, 0]
            ends[n, 1] = path[stop, 1]
            ends[n, 2] = path[stop, 2]
            m = 0
            for j in range(1, n_obs + 1):
                if j * n_steps > n_obs * stop:
                    break
                num = j * n_steps
                s = num // n_obs
                rem = num - s * n_obs
                px, py, pth = path[s, 0], path[s, 1], path[s, 2]
                if rem > 0:
                    k = s // spe
                    px, py, pth = _arc_nb(px, py, pth, ctrl[k, 0], ctrl[k, 1], dt * rem / n_obs)
                u = (px - ox) / res
                v = (py - oy) / res
                for b in range(B):
                    a = pth + beams[b]
                    dx = math.cos(a)
                    dy = math.sin(a)
                    col = int(math.floor(u))
                    row = int(math.floor(v))
                    if dx > 0.0:
                        sc, tmx, tdx = 1, (col + 1 - u) / dx, 1.0 / dx
                    elif dx < 0.0:
                        sc, tmx, tdx = -1, (col - u) / dx, -1.0 / dx
                    else:
                        sc, tmx, tdx = 0, np.inf, np.inf
                    if dy > 0.0:
                        sr, tmy, tdy = 1, (row + 1 - v) / dy, 1.0 / dy
                    elif dy < 0.0:
                        sr, tmy, tdy = -1, (row - v) / dy, -1.0 / dy
                    else:
                        sr, tmy, tdy = 0, np.inf, np.inf
                    tin = 0.0
                    while row >= 0 and row < rows and col >= 0 and col < cols and tin < rmax:
                        tout = min(tmx, tmy)
                        idx = row * cols + col
                        if tout > rmin and stamp[idx] != sid:
                            stamp[idx] = sid
                            buf[m] = idx
                            m += 1
                        if occ[row, col]:
                            break
                        if tmx < tmy:
                            col += sc
                            tin = tmx
                            tmx += tdx
                        else:
                            row += sr
                            tin = tmy
                            tmy += tdy
            cells = np.sort(buf[:m])
            total = 0.0
            for q in range(m):
                total += ent_flat[cells[q]]
            rewards[n] = total

else:  # pragma: no cover - numba is a declared dependency

    def _rollouts_numba(*args):
        raise RuntimeError("numba is not installed")


def _rollouts_numpy(occ, ent, ox, oy, res, pose, U, spe, dt, n_obs, beams, rmin, rmax, rg,
                    stamp, stamp0, rewards, ends, safe, paths):
    """The reference: the path in plain Python, then the rays of all observations of a rollout
    walked in lockstep with numpy and their cells made unique (a set, not stamps)."""
    rows, cols = occ.shape
    occ_flat = occ.ravel().astype(bool)
    ent_flat = ent.ravel()
    n_steps = U.shape[1] * spe
    for n in range(U.shape[0]):
        ctrl = U[n]
        stop = _path(occ, ox, oy, res, float(pose[0]), float(pose[1]), float(pose[2]), ctrl, spe, dt, rg, paths[n])
        safe[n] = stop
        ends[n] = paths[n, stop]
        origins, angles = [], []
        for j in range(1, n_obs + 1):
            if j * n_steps > n_obs * stop:
                break
            px, py, pth = _obs_pose(paths[n], ctrl, spe, dt, n_steps, n_obs, j)
            for b in beams.tolist():
                origins.append(((px - ox) / res, (py - oy) / res))
                angles.append(pth + b)
        cells = _walk_numpy(occ_flat, rows, cols, origins, angles, rmin, rmax)
        stamp[cells] = stamp0 + n
        rewards[n] = float(np.cumsum(ent_flat[cells])[-1]) if len(cells) else 0.0


def _walk_numpy(occ_flat, rows, cols, origins, angles, rmin, rmax) -> np.ndarray:
    """The sorted distinct flat cells the rays observe (lockstep Amanatides & Woo walk)."""
    if not angles:
        return np.zeros(0, dtype=np.int64)
    o = np.asarray(origins, dtype=np.float64)
    u, v = o[:, 0], o[:, 1]
    dx = np.array([math.cos(a) for a in angles])
    dy = np.array([math.sin(a) for a in angles])
    col = np.floor(u)
    row = np.floor(v)
    with np.errstate(divide="ignore", invalid="ignore"):
        sc = np.sign(dx).astype(np.int64)
        sr = np.sign(dy).astype(np.int64)
        tmx = np.where(dx > 0, (col + 1 - u) / dx, np.where(dx < 0, (col - u) / dx, np.inf))
        tmy = np.where(dy > 0, (row + 1 - v) / dy, np.where(dy < 0, (row - v) / dy, np.inf))
        tdx = np.where(dx > 0, 1.0 / dx, np.where(dx < 0, -1.0 / dx, np.inf))
        tdy = np.where(dy > 0, 1.0 / dy, np.where(dy < 0, -1.0 / dy, np.inf))
    col = col.astype(np.int64)
    row = row.astype(np.int64)
    tin = np.zeros(len(angles))
    seen = []
    while len(row):
        keep = (row >= 0) & (row < rows) & (col >= 0) & (col < cols) & (tin < rmax)
        row, col, tin, tmx, tmy, tdx, tdy, sc, sr = (a[keep] for a in (row, col, tin, tmx, tmy, tdx, tdy, sc, sr))
        if not len(row):
            break
        flat = row * cols + col
        seen.append(flat[np.minimum(tmx, tmy) > rmin])
        go = ~occ_flat[flat]
        row, col, tin, tmx, tmy, tdx, tdy, sc, sr = (a[go] for a in (row, col, tin, tmx, tmy, tdx, tdy, sc, sr))
        stepx = tmx < tmy
        col = np.where(stepx, col + sc, col)
        row = np.where(stepx, row, row + sr)
        tin = np.where(stepx, tmx, tmy)
        tmx = np.where(stepx, tmx + tdx, tmx)
        tmy = np.where(stepx, tmy, tmy + tdy)
    return np.unique(np.concatenate(seen)) if seen else np.zeros(0, dtype=np.int64)
