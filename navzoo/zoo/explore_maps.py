"""``navzoo explore-maps``: the final maps of exploration episodes, for the figure beside the table.

    navzoo explore-maps                         # first seed of each explore_rooms cell, every explorer
    navzoo explore-maps --suite explore_rooms_small --agents frontier pomdp

An evaluation result file holds per-episode figures, not maps. Episodes are deterministic in
their seed (the layout is drawn from it, the explorers are deterministic or seed themselves from
the start pose), so this command replays the first ``--episodes`` seeds of every cell of a suite
with each agent and stores, per episode, the built map (``ExplorationMap``'s tri-state view:
-1 unknown, 0 free, 1 occupied, cropped to the layout box) and the ground truth (the free
raster; occupied = not free) as ``results/<suite>/maps/<agent>__<cell>__<seed>.npz`` with the
episode's coverage, map accuracy and outcome. ``navzoo leaderboard`` draws them next to each
other (``tables.explore.write``) when the folder has files.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from navzoo.core.atomic import atomic_save

__all__ = ["record_final_maps", "map_file", "main", "AGENTS"]

AGENTS = ("frontier", "pomdp", "random_walk")


def map_file(out_dir: str | Path, suite: str, agent: str, cell: str, seed: int) -> Path:
    """Where the final map of one episode goes."""
    return Path(out_dir) / suite / "maps" / f"{agent}__{cell}__{int(seed)}.npz"


def _episode_map(suite, index: int, cell, seed: int, agent: str) -> dict:
    import gymnasium as gym

    import navzoo  # noqa: F401  (registers the envs)
    from navzoo.wrappers import apply_wrappers
    from navzoo.zoo.episodes import run_episode
    from navzoo.zoo.policies import default_spec, make_policy

    spec = default_spec(agent)
    env = apply_wrappers(gym.make(suite.env_id, **cell.env_kwargs), spec.get("env_wrappers"))
    policy = make_policy(spec, env)
    record = run_episode(env, policy, seed)
    grid = env.get_wrapper_attr("grid")
    m = env.get_wrapper_attr("margin_cells")
    truth = env.unwrapped.ground_truth()
    free = truth["free"]
    L = grid.log_odds[m:m + free.shape[0], m:m + free.shape[1]]
    tri = np.where(L > 0.0, 1, np.where(L < 0.0, 0, -1)).astype(np.int8)
    env.close()
    return {"map": tri, "free": free, "explorable": truth["explorable"], "resolution": float(truth["resolution"]),
            "coverage": float(record["coverage"]), "map_accuracy": float(record["map_accuracy"] or np.nan),
            "outcome": record["outcome"], "agent": agent, "cell": cell.name, "seed": int(seed)}


def record_final_maps(suite_name: str = "explore_rooms", agents=AGENTS, episodes: int = 1,
                      out_dir: str | Path = "results", progress: bool = True) -> list[Path]:
    """Replay the first ``episodes`` seeds of each cell with each agent; returns the npz files written."""
    from tqdm import tqdm

    from navzoo.zoo.suites import get_suite

    suite = get_suite(suite_name)
    jobs = [(i, cell, seed, agent) for agent in agents for i, cell in enumerate(suite.cells)
            for seed in suite.seeds(i, episodes)]
    paths = []
    for i, cell, seed, agent in tqdm(jobs, desc="final maps", disable=not progress):
        data = _episode_map(suite, i, cell, seed, agent)
        path = map_file(out_dir, suite.name, agent, cell.name, seed)
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_save(path, lambda fh, d=data: np.savez_compressed(fh, **d))
        paths.append(path)
    return paths


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="navzoo explore-maps", description=__doc__.splitlines()[0])
    p.add_argument("--suite", default="explore_rooms")
    p.add_argument("--agents", nargs="+", default=list(AGENTS), choices=list(AGENTS))
    p.add_argument("--episodes", type=int, default=1, help="seeds per cell (from the first)")
    p.add_argument("--out-dir", default="results")
    args = p.parse_args(argv)
    try:
        paths = record_final_maps(args.suite, args.agents, args.episodes, args.out_dir)
    except ValueError as exc:
        raise SystemExit(f"navzoo explore-maps: {exc}") from None
    print(f"wrote {len(paths)} map files under {Path(args.out_dir) / args.suite / 'maps'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
