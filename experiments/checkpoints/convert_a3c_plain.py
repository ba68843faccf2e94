"""Rewrite navzoo <= 0.2 A3C checkpoints in the plain-data format (issue 55) and write sha256 sidecars.

    python experiments/checkpoints/convert_a3c_plain.py checkpoints/quad/*/final_model.pt
    python experiments/checkpoints/convert_a3c_plain.py --sidecars-only checkpoints/*/*/final_model.*

The old payload held the two Gymnasium spaces as pickled objects; the new one holds their
``space_summary`` (plain data) and a ``format`` tag, so ``GRUA3C.load`` reads it with
``torch.load(weights_only=True)`` and no allowed globals. Everything else (weights, optimizer
state, counters, curriculum, evaluations) is carried over unchanged: the script checks every
tensor is ``torch.equal`` to the original. The legacy file is read under ``weights_only=True``
too, with only the five globals its spaces need (``navzoo.agents.a3c.agent._legacy_globals``).
"""

from __future__ import annotations

import argparse
import io
from pathlib import Path

import torch

from navzoo.agents.a3c.agent import CHECKPOINT_FORMAT, _legacy_globals, space_summary
from navzoo.core.atomic import atomic_save, write_sidecar


def _tensors(obj, prefix=""):
    if isinstance(obj, torch.Tensor):
        yield prefix, obj
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from _tensors(v, f"{prefix}.{k}")
    elif isinstance(obj, list | tuple):
        for i, v in enumerate(obj):
            yield from _tensors(v, f"{prefix}[{i}]")


def convert(path: Path) -> str:
    with torch.serialization.safe_globals(_legacy_globals()):
        old = torch.load(path, map_location="cpu", weights_only=True)
    if "spaces" in old:
        write_sidecar(path)
        return "already plain (sidecar written)"
    new = {"format": CHECKPOINT_FORMAT, "config": old["config"],
           "spaces": {"observation": space_summary(old["observation_space"]),
                      "action": space_summary(old["action_space"])},
           **{k: v for k, v in old.items() if k not in ("config", "observation_space", "action_space")}}
    buffer = io.BytesIO()
    torch.save(new, buffer)
    buffer.seek(0)
    check = torch.load(buffer, map_location="cpu", weights_only=True)
    before, after = dict(_tensors(old)), dict(_tensors(check))
    assert before.keys() == after.keys() and all(torch.equal(before[k], after[k]) for k in before), path
    atomic_save(path, lambda f: f.write(buffer.getvalue()), sidecar=True)
    return f"converted ({len(before)} tensors equal)"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("paths", nargs="+", type=Path)
    p.add_argument("--sidecars-only", action="store_true", help="only write <file>.sha256 for each path")
    args = p.parse_args()
    for path in args.paths:
        print(path, write_sidecar(path).name if args.sidecars_only else convert(path))


if __name__ == "__main__":
    main()
