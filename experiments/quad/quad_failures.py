"""Why level-4 episodes fail: outcomes, what the collisions hit, and whether a hit mover was in view.

    python experiments/quad/quad_failures.py --runs checkpoints/quad/gru_a3c_cl
    python experiments/quad/quad_failures.py --runs runs/quad_gru_a3c_cl_n20_f4/0 --episodes 50
    python experiments/quad/quad_failures.py --runs R --max-forward 0.0   # the same policy flown slower
    python experiments/quad/quad_failures.py --runs R --no-movers         # the same courses without the movers

Each run (a ``navzoo train`` folder, or a checkpoint folder holding its ``config.yaml``)
flies ``--episodes`` deterministic episodes on ``--level`` (4) with reset seeds from
7,000,000: disjoint from the training seeds and from the milestone evaluator's
5,000,000+. The table (``experiments/quad/results/failures.md``, or ``--out``) gives per
run the success rate, the collision rate split by what was hit (``info["hit"]``), and for
the collisions with movers how long the mover had been in the camera's view: its bearing
from the heading, within half the field of view, in at least 10 of the last 20 steps
(2 s at the default control period), and whether it struck from the side: its bearing at
the hit outside half the field of view, i.e. a mover that had been seen and had left the
view when it reached the vehicle. Headings come from the quaternion in the observation's
state; mover positions from the course record at ``info["time"]``.

Those two columns judge "in view" by the mover's centre seen from the vehicle's centre,
which calls a close mover "from the side" while its body still fills part of the image.
Two more columns use the pixels instead: each image the policy acted on is rendered again
with pybullet's segmentation mask (same pose, same mover placement, so the same picture),
and a hit mover counts as "in the image" for the steps whose image shows at least one of
its pixels; "absent from the last image" counts the hits whose mover showed no pixel in
the image the last action was chosen on: the hits the policy could only have avoided
from memory.

``--max-forward A`` caps the policy's forward-speed action at A (in its [-1, 1] range, so
0.0 is the middle of the env's speed range) before each step, everything else unchanged:
whether the same policy would hit fewer movers if it flew slower. ``--no-movers`` flies the
same courses with ``movers=False`` (the static obstacles of each course unchanged), whatever
the run was trained on: how much of a policy's level-4 failure the movers cause.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
from tqdm import tqdm

import navzoo  # noqa: F401
from navzoo.core.atomic import atomic_write_text
from navzoo.envs.quad.levels import OBSTACLE_KINDS
from navzoo.zoo.episodes import episode_outcome
from navzoo.zoo.evaluate import spec_from_run
from navzoo.zoo.policies import make_policy

ROOT = Path(__file__).resolve().parent
SEED_BASE = 7_000_000
HISTORY = 20  # steps looked back from a mover hit


def yaw_of(quaternion) -> float:
    """Heading (rad) of an (x, y, z, w) quaternion."""
    x, y, z, w = (float(v) for v in quaternion)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def bearings(positions: np.ndarray, yaws: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Bearing (deg, left positive, in (-180, 180]) of ``targets`` (T, 2) from ``positions`` (T, 2) heading ``yaws``."""
    d = np.asarray(targets, dtype=float) - np.asarray(positions, dtype=float)
    angle = np.arctan2(d[:, 1], d[:, 0]) - np.asarray(yaws, dtype=float)
    return np.degrees(np.arctan2(np.sin(angle), np.cos(angle)))


def capped(action, max_forward: float | None) -> np.ndarray:
    """``action`` with its forward-speed entry (index 0) lowered to at most ``max_forward``; unchanged for None."""
    action = np.array(action, dtype=np.float32)
    if max_forward is not None:
        if not -1.0 <= max_forward <= 1.0:
            raise ValueError(f"max_forward={max_forward!r} must lie in [-1, 1], the forward action's range")
        action[..., 0] = np.minimum(action[..., 0], max_forward)
    return action


def flight_kwargs(env_kwargs: dict, level: int, movers: bool | None = None) -> dict:
    """The env kwargs a failure-table flight uses: the run's, on ``level``, with ``movers`` if it is not None."""
    if movers is not None and not isinstance(movers, bool):
        raise ValueError(f"movers={movers!r} must be True, False or None")
    kwargs = {**env_kwargs, "level": level}
    if movers is not None:
        kwargs["movers"] = movers
    return kwargs


def fly(run: str | Path, episodes: int, level: int = 4, seed_base: int = SEED_BASE, progress: bool = True,
        max_forward: float | None = None, movers: bool | None = None) -> list:
    """One record per episode: outcome, hit, and for a mover hit the steps of the last 2 s with it in view
    (``in_view``), its absolute bearing (deg) at the hit (``hit_bearing``), whether that lies outside
    half the field of view (``from_side``), the steps of the last 2 s whose image showed any of its pixels
    (``in_image``) and whether the image the last action was chosen on showed none (``absent_last``).
    ``movers`` overrides the run's ``movers`` env setting (None: as it was trained)."""
    spec, env_kwargs, _, _ = spec_from_run(run)
    env = gym.make("QuadDepthAvoid-v0", **flight_kwargs(env_kwargs, level, movers))
    policy = make_policy(spec, env)
    layout = env.unwrapped.state_layout
    q = slice(layout.index("qx"), layout.index("qw") + 1)
    half_fov = env.unwrapped.config.fov / 2.0
    records = []
    for i in tqdm(range(episodes), desc=f"{run}", disable=not progress):
        obs, info = env.reset(seed=seed_base + i)
        course = env.unwrapped.course
        state, start, done = None, np.ones((1,), dtype=bool), False
        track = []  # (position, yaw, time of the step's physics, mover pixels of the acted-on image) per step
        while not done:
            pixels = mover_pixels(env.unwrapped)
            action, state = policy.predict(obs, state=state, episode_start=start, deterministic=True)
            action = capped(action, max_forward)
            start = np.zeros((1,), dtype=bool)
            t_physics = info["time"]  # the movers stand where they were at the start of the step
            obs, _, terminated, truncated, info = env.step(action)
            track.append((np.asarray(info["position"][:2]), yaw_of(obs["state"][q]), t_physics, pixels))
            done = terminated or truncated
        record = {"seed": seed_base + i, "outcome": episode_outcome(info), "hit": info["hit"] or None, "in_view": None,
                  "hit_bearing": None, "from_side": None, "in_image": None, "absent_last": None}
        if info["hit"] == "mover":
            recent = track[-HISTORY:]
            pos = np.array([r[0] for r in recent])
            movers = np.array([course.mover_positions(r[2]) for r in recent])  # (T, K, 2)
            k = int(np.argmin(np.hypot(*(movers[-1] - pos[-1]).T)))
            off_axis = np.abs(bearings(pos, np.array([r[1] for r in recent]), movers[:, k]))
            record["in_view"] = int((off_axis <= half_fov).sum())
            record["hit_bearing"] = float(off_axis[-1])
            record["from_side"] = bool(off_axis[-1] > half_fov)
            shown = np.array([r[3][k] for r in recent])
            record["in_image"] = int((shown > 0).sum())
            record["absent_last"] = bool(shown[-1] == 0)
        records.append(record)
    env.close()
    return records


def mover_pixels(env) -> np.ndarray:
    """(K,) pixels of each mover (course order) in the env's newest image, rendered again with
    pybullet's segmentation mask from the same camera pose (the env draws no pose jitter here)."""
    movers = list(getattr(env, "_movers", []))
    if not movers:
        return np.zeros(0, dtype=int)
    if env.config.camera_jitter > 0:
        raise ValueError(f"camera_jitter={env.config.camera_jitter!r}: the image cannot be rendered again exactly")
    pos, orn = env._state[0], env._state[1]
    _, seen = env.camera.depth_and_segmentation(*env.camera.pose(pos, orn))
    return np.array([int((seen == body).sum()) for body in movers])


def _share(records: list, predicate) -> str:
    return f"{sum(map(predicate, records)) / len(records):.2f}"


def table_row(name: str, records: list) -> str:
    """One markdown row: episodes, success, collision, by kind, movers in view, from the side (both by the
    mover's centre), in the image and absent from the last image (both by its pixels), other endings."""
    movers = [r for r in records if r["hit"] == "mover"]
    seen = sum(r["in_view"] >= HISTORY // 2 for r in movers)
    side = sum(r["from_side"] for r in movers)
    pictured = sum(r["in_image"] >= HISTORY // 2 for r in movers)
    absent = sum(r["absent_last"] for r in movers)
    cells = [_share(records, lambda r: r["outcome"] == "success"),
             _share(records, lambda r: r["outcome"] == "collision"),
             *(_share(records, lambda r, k=k: r["hit"] == k) for k in OBSTACLE_KINDS),
             f"{seen} of {len(movers)}", f"{side} of {len(movers)}",
             f"{pictured} of {len(movers)}", f"{absent} of {len(movers)}",
             _share(records, lambda r: r["outcome"] not in ("success", "collision"))]
    return f"| {name} | {len(records)} | " + " | ".join(cells) + " |"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", nargs="+", required=True, help="run or checkpoint folders (with config.yaml)")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--level", type=int, default=4)
    ap.add_argument("--max-forward", type=float, default=None,
                    help="cap the forward-speed action at this value in [-1, 1] (default: no cap)")
    ap.add_argument("--no-movers", action="store_true",
                    help="fly the same courses with the movers removed (movers=False), whatever the run was trained on")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "failures.md")
    args = ap.parse_args(argv)
    if args.episodes < 1:
        raise SystemExit(f"--episodes={args.episodes} must be >= 1")
    if args.max_forward is not None and not -1.0 <= args.max_forward <= 1.0:
        raise SystemExit(f"--max-forward={args.max_forward} must lie in [-1, 1]")
    lines = [f"# QuadDepthAvoid-v0: how level-{args.level} episodes end", "",
             f"`python experiments/quad/quad_failures.py --runs ... --episodes {args.episodes}`; deterministic "
             f"episodes, reset seeds from {SEED_BASE:,}. Rates are fractions of all episodes; \"mover in view\" "
             f"counts the mover hits whose mover was within half the field of view in >= {HISTORY // 2} of the "
             f"last {HISTORY} steps; \"from the side\" counts those whose mover was outside half the field of view "
             f"at the hit (both by its centre); \"mover in the image\" counts those with any of its pixels in >= "
             f"{HISTORY // 2} of the last {HISTORY} images, \"absent from the last image\" those with none in the "
             f"image the last action was chosen on.", "",
             "| run | episodes | success | collision | " + " | ".join(f"hit {k}" for k in OBSTACLE_KINDS)
             + " | mover in view | mover from the side | mover in the image | mover absent from the last image"
             " | other (time-out, out of bounds, flipped) |",
             "|---|---:|---:|---:|" + "---:|" * len(OBSTACLE_KINDS) + "---:|---:|---:|---:|---:|"]
    tag = "" if args.max_forward is None else f" (forward action <= {args.max_forward:g})"
    tag += " (no movers)" if args.no_movers else ""
    movers = False if args.no_movers else None
    for run in args.runs:
        lines.append(table_row(f"{run}{tag}", fly(run, args.episodes, args.level, max_forward=args.max_forward,
                                                  movers=movers)))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out, "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
