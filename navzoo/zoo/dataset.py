"""``navzoo dataset gravity --n 10000 --seed 0 --out DIR``: write a labelled gravity dataset.

Renders GravityFromImage-v0 static frames into sharded ``.npz`` files with a progress bar
(``navzoo.envs.gravity.dataset``). Deterministic by seed; use distinct seeds for the
splits (the ``gravity_*`` experiments use 0 = train, 1 = validation, 2 = test).
"""

from __future__ import annotations

import argparse

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="navzoo dataset", description=__doc__.splitlines()[0])
    parser.add_argument("kind", choices=["gravity"], help="which dataset")
    parser.add_argument("--n", type=int, default=10_000, help="number of frames (default 10000)")
    parser.add_argument("--seed", type=int, default=0, help="dataset seed (0 train, 1 val, 2 test)")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--image-size", type=int, default=64, help="square image side (px, default 64)")
    parser.add_argument("--shard-size", type=int, default=1000, help="frames per shard")
    parser.add_argument("--frames-per-town", type=int, default=50, help="poses per procedural town")
    args = parser.parse_args(argv)
    from navzoo.envs.gravity.dataset import write_dataset

    meta = write_dataset(args.out, args.n, args.seed, shard_size=args.shard_size,
                         frames_per_town=args.frames_per_town, image_size=args.image_size)
    print(f"wrote {meta['count']} frames in {len(meta['shards'])} shards to {args.out}")
    return 0
