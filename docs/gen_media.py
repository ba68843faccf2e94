"""Render one short GIF per navzoo env id into docs/assets/envs/<id>.gif (README and docs show them).

    .venv/bin/python docs/gen_media.py            # every id
    .venv/bin/python docs/gen_media.py --ids DynamicObstacleNav-v0

Each clip is a few dozen ``render_mode="rgb_array"`` frames of one seeded episode, driven by a
simple scripted controller (the classical baselines of the zoo) so the motion means something:
the gap-following go-to-goal controller on the nav env, the depth-reactive controller on the
quad env, the true gravity label as the action on the gravity env (whose frames are
independent poses), and the frontier explorer on ExploreRooms-v0 (under ``ExplorationMap``,
one frame every few steps so the clip shows the explored area growing). Every file must stay
under 1 MB; the script fails when one does not.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import navzoo  # noqa: F401  (registers the envs)

OUT = Path(__file__).resolve().parent / "assets" / "envs"
MAX_BYTES = 1_000_000


def save_small_gif(frames: list[np.ndarray], path: Path, fps: float, colors: int = 32) -> Path:
    """A looping GIF with one shared palette and no dithering (the laser fan's anti-aliased
    lines make per-frame palettes and dithering cost several times the bytes)."""
    from PIL import Image

    sample = np.concatenate(frames[:: max(1, len(frames) // 8)], axis=0)
    palette = Image.fromarray(sample).quantize(colors=colors, method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
    path.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(round(1000 / fps)), loop=0,
                   optimize=True)
    return path


def _rollout(env, agent, seed: int, n: int) -> list[np.ndarray]:
    """``n`` rendered frames of ``agent`` flying ``env`` from ``reset(seed)``, resetting on episode ends."""
    obs, _ = env.reset(seed=seed)
    frames = [env.render()]
    while len(frames) < n:
        action, _ = agent.predict(obs, deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action)
        frames.append(env.render())
        if terminated or truncated:
            obs, _ = env.reset()
    env.close()
    return frames


def _nav_frames(n: int) -> list[np.ndarray]:
    from navzoo.agents.classical import GapFollowingGoToGoal

    env = gym.make("DynamicObstacleNav-v0", num_obstacles=8, obstacle_speed=0.5, render_mode="rgb_array",
                   render_size=240)
    return _rollout(env, GapFollowingGoToGoal.from_env(env), 3, n)


def _quad_frames(n: int) -> list[np.ndarray]:
    from navzoo.agents.classical import DepthReactiveController

    env = gym.make("QuadDepthAvoid-v1", level=2, render_mode="rgb_array", render_width=256, render_height=192)
    return _rollout(env, DepthReactiveController.from_env(env), 1, n)


def _gravity_frames(n: int) -> list[np.ndarray]:
    env = gym.make("GravityFromImage-v0", render_mode="rgb_array", render_size=192)
    _, info = env.reset(seed=0)
    frames = [env.render()]
    while len(frames) < n:
        _, _, terminated, truncated, info = env.step(np.asarray(info["gravity"], dtype=np.float32))
        frames.append(env.render())
        if terminated or truncated:
            _, info = env.reset()
    env.close()
    return frames


def _explore_frames(n: int, every: int = 6) -> list[np.ndarray]:
    """The frontier explorer on a seeded 10 m x 10 m rooms layout, one frame every ``every`` steps
    (rendered by the inner env: ``ExplorationMap`` passes ``render`` through), until the episode ends."""
    from navzoo.agents.explorers import FrontierExplorer
    from navzoo.wrappers import ExplorationMap

    env = ExplorationMap(gym.make("ExploreRooms-v0", render_mode="rgb_array", render_size=240))
    agent = FrontierExplorer.from_env(env)
    obs, _ = env.reset(seed=1)
    frames, start, step = [env.render()], True, 0
    while len(frames) < n:
        action, _ = agent.predict(obs, episode_start=np.array([start]))
        start = False
        obs, _, terminated, truncated, _ = env.step(action)
        step += 1
        if step % every == 0 or terminated or truncated:
            frames.append(env.render())
        if terminated or truncated:
            frames.extend([frames[-1]] * min(5, n - len(frames)))  # hold the explored map for half a second
            break
    env.close()
    return frames


#: id -> (frame maker, number of frames, frames per second)
CLIPS = {
    "DynamicObstacleNav-v0": (_nav_frames, 60, 10.0),
    "QuadDepthAvoid-v1": (_quad_frames, 40, 10.0),
    "GravityFromImage-v0": (_gravity_frames, 12, 2.0),
    "ExploreRooms-v0": (_explore_frames, 80, 10.0),
}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ids", nargs="*", default=list(CLIPS), choices=list(CLIPS))
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    failed = False
    for env_id in args.ids:
        make, n, fps = CLIPS[env_id]
        frames = [np.ascontiguousarray(f[..., :3], dtype=np.uint8) for f in make(n)]
        path = save_small_gif(frames, args.out / f"{env_id}.gif", fps=fps)
        size = path.stat().st_size
        ok = size < MAX_BYTES
        failed |= not ok
        print(f"{'ok  ' if ok else 'FAIL'} {path} {len(frames)} frames {frames[0].shape[1]}x{frames[0].shape[0]} "
              f"{size / 1e3:.0f} kB")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
