"""Labelled gravity datasets from GravityFromImage-v0's static mode, as sharded ``.npz`` files.

``write_dataset(out, n, seed)`` renders ``n`` frames in episodes of ``frames_per_town``
poses (one town per episode) and writes shards ``shard_00000.npz``, ... of at most
``shard_size`` frames with arrays ``images`` (N, S, S, 3) uint8, ``gravity`` (N, 3)
float32 (body-frame down vector), ``roll``, ``pitch``, ``yaw`` (N,) float32 rad, plus
``meta.json`` (count, seed, env config). Episode j is seeded from
``SeedSequence([seed, j])``, so a dataset is a pure function of (seed, n, config) and
datasets of different seeds share no town or pose stream: use distinct seeds for the
training, validation and test splits (the zoo uses 0, 1 and 2).
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict

import numpy as np
from tqdm import tqdm

from navzoo.core.atomic import atomic_save, atomic_write_json

__all__ = ["write_dataset", "load_dataset", "episode_seed"]


def episode_seed(seed: int, episode: int) -> int:
    """The reset seed of episode ``episode`` of the dataset with ``seed``."""
    return int(np.random.SeedSequence([seed, episode]).generate_state(1)[0])


def write_dataset(out: str, n: int, seed: int, shard_size: int = 1000, frames_per_town: int = 50,
                  progress: bool = True, **env_kwargs) -> dict:
    """Render ``n`` labelled frames into ``out``; returns the metadata written to ``meta.json``."""
    from navzoo.envs.gravity.env import GravityFromImageEnv

    if n < 1:
        raise ValueError(f"n={n!r} must be a positive number of frames")
    if shard_size < 1:
        raise ValueError(f"shard_size={shard_size!r} must be positive")
    if seed < 0:
        raise ValueError(f"seed={seed!r} must be non-negative")
    env = GravityFromImageEnv(mode="static", max_steps=frames_per_town, **env_kwargs)
    os.makedirs(out, exist_ok=True)
    buf: dict[str, list] = {k: [] for k in ("images", "gravity", "roll", "pitch", "yaw")}
    shards, episode, written = [], 0, 0
    bar = tqdm(total=n, desc=f"gravity dataset seed {seed}", unit="frame", disable=not progress)

    def flush() -> None:
        path = os.path.join(out, f"shard_{len(shards):05d}.npz")
        arrays = {k: np.asarray(v, dtype=np.uint8 if k == "images" else np.float32) for k, v in buf.items()}
        atomic_save(path, lambda f: np.savez_compressed(f, **arrays))
        shards.append(os.path.basename(path))
        for v in buf.values():
            v.clear()

    obs, info = env.reset(seed=episode_seed(seed, episode))
    while written < n:
        buf["images"].append(obs)
        buf["gravity"].append(info["gravity"])
        for key in ("roll", "pitch", "yaw"):
            buf[key].append(info[key])
        written += 1
        bar.update(1)
        if len(buf["images"]) == shard_size or written == n:
            flush()
        if written == n:
            break
        obs, _, _, truncated, info = env.step(info["gravity"].astype(np.float32))
        if truncated:
            episode += 1
            obs, info = env.reset(seed=episode_seed(seed, episode))
    bar.close()
    env.close()
    meta = {"count": n, "seed": seed, "shards": shards, "frames_per_town": frames_per_town,
            "config": {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(env.config).items()}}
    atomic_write_json(os.path.join(out, "meta.json"), meta, indent=1, end="")  # last: a dataset with meta.json is whole
    return meta


def load_dataset(folder: str) -> dict[str, np.ndarray]:
    """All shards of a dataset folder concatenated: ``images``, ``gravity``, ``roll``, ``pitch``, ``yaw``."""
    meta_path = os.path.join(folder, "meta.json")
    if not os.path.exists(meta_path):
        raise FileNotFoundError(f"{folder!r} has no meta.json; write it with `navzoo dataset gravity`")
    with open(meta_path) as f:
        meta = json.load(f)
    parts = []
    for name in meta["shards"]:
        with np.load(os.path.join(folder, name)) as z:
            parts.append({k: z[k] for k in z.files})
    return {k: np.concatenate([part[k] for part in parts]) for k in parts[0]}
