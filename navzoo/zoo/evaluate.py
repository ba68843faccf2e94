"""``navzoo evaluate``: run an agent on a fixed-seed suite and write a result file.

    navzoo evaluate --agent dwa --suite nav_paper
    navzoo evaluate --run runs/nav_risk/td3/0 --suite nav_paper    # a training run folder
    navzoo evaluate --agent sb3 --checkpoint model.zip --algo td3 --experiment my_td3
    navzoo evaluate --run runs/quad/gru_a3c_cl/0 --suite quad_levels --averaged   # GRU-A3C's weight average
    navzoo evaluate --run checkpoints/nav_risk/td3 --suite nav_slam --wrapper slam   # with the SLAM pose
    navzoo evaluate --run checkpoints/nav_risk/td3 --suite nav_slam --wrapper slam:pose_source=odometry
    navzoo evaluate --agent frontier --suite explore_rooms_small    # frontier, pomdp, random_walk (with ExplorationMap)

``--wrapper NAME[:KEY=VALUE[,KEY=VALUE...]]`` (repeatable) adds Gymnasium wrappers on top of
those the agent brings (a run folder's ``wrappers``), outermost last: ``NAME`` is an option of
the ``wrappers`` config group (``slam``, ``cp``, ``iou``, ``risk``) or a dotted class path, the
options its keywords (``navzoo.zoo.wrapper_specs``). The result file records them
(``extra_wrappers``; ``agent.env_wrappers`` is the whole stack that ran, and the config hash
covers it), and the default experiment name gets ``+NAME...`` (``nav_risk/td3+slam``) so the
result does not overwrite the one without them.

The result goes to ``<out_dir>/<suite>/<experiment>__seed<k>.json`` (a ``/`` in the name
becomes ``.``) and holds the env id, a config hash (suite cells + env keywords + agent spec),
the agent, the seed, per-cell metrics (``navzoo.zoo.episodes.cell_metrics``), every episode's raw
record and the ``provenance`` of the evaluation (``navzoo.zoo.provenance``: navzoo version, git
commit and dirty flag, env id and version, Python and library versions). The file is written
atomically: a killed evaluation leaves the previous file or none, never a truncated one.
"""

from __future__ import annotations

import argparse
import datetime as dt
import hashlib
import json
import sys
from pathlib import Path

from omegaconf import OmegaConf

from navzoo.agents.sb3 import CheckpointError
from navzoo.core.atomic import atomic_write_json
from navzoo.zoo.episodes import cell_metrics, evaluate_cells
from navzoo.zoo.policies import POLICY_KINDS, default_spec
from navzoo.zoo.provenance import provenance
from navzoo.zoo.results import result_path
from navzoo.zoo.suites import SUITES, get_suite
from navzoo.zoo.wrapper_specs import parse_wrapper_args, wrapper_label

__all__ = ["evaluate", "spec_from_run", "main", "ALGOS"]

ALGOS = {
    "td3": "stable_baselines3.TD3", "sac": "stable_baselines3.SAC", "ppo": "stable_baselines3.PPO",
    "a2c": "stable_baselines3.A2C", "recurrent_ppo": "sb3_contrib.RecurrentPPO",
}


def spec_from_run(run_dir: str | Path) -> tuple[dict, dict, str, int]:
    """(policy spec, training env kwargs, experiment name, seed) of a ``navzoo train`` run folder."""
    run_dir = Path(run_dir)
    cfg_path = run_dir / "config.yaml"
    if not cfg_path.is_file():
        raise CheckpointError(f"{run_dir} is not a run folder: {cfg_path} is missing")
    cfg = OmegaConf.load(cfg_path)
    env_kwargs = OmegaConf.to_container(cfg.env.kwargs, resolve=True)
    if cfg.agent.get("kind", "sb3") == "a3c":
        model = next((p for p in (run_dir / "final_model.pt", run_dir / "checkpoint.pt") if p.is_file()), None)
        if model is None:
            raise CheckpointError(f"{run_dir} has neither final_model.pt nor checkpoint.pt")
        return {"kind": "a3c", "path": str(model)}, env_kwargs, str(cfg.name), int(cfg.seed)
    model = run_dir / "final_model.zip"
    if not model.is_file():
        from navzoo.callbacks import latest_checkpoint

        model, _ = latest_checkpoint(run_dir / "checkpoints")
        if model is None:
            raise CheckpointError(f"{run_dir} has neither final_model.zip nor a checkpoint")
    vecnorm = run_dir / "vecnormalize.pkl"
    spec = {"kind": "sb3", "path": str(model), "algo": cfg.agent.model._target_,
            "vecnormalize": str(vecnorm) if vecnorm.is_file() else None,
            "env_wrappers": OmegaConf.to_container(cfg.get("wrappers", []), resolve=True)}
    return spec, OmegaConf.to_container(cfg.env.kwargs, resolve=True), str(cfg.name), int(cfg.seed)


def config_hash(suite, env_kwargs: dict, spec: dict) -> str:
    """Short hash of what determines the numbers (paths excluded)."""
    agent = {k: v for k, v in spec.items() if k not in ("path", "vecnormalize")}
    payload = {"suite": suite.name, "cells": [(c.name, c.env_kwargs) for c in suite.cells],
               "episodes": suite.episodes, "seed_base": suite.seed_base, "env_kwargs": env_kwargs, "agent": agent}
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()[:12]


def _check_policy(env_id: str, env_kwargs: dict, spec: dict) -> None:
    """Build the agent once here so a bad checkpoint or a space mismatch fails before any worker starts."""
    import gymnasium as gym

    import navzoo  # noqa: F401
    from navzoo.wrappers import apply_wrappers
    from navzoo.zoo.policies import make_policy

    env = apply_wrappers(gym.make(env_id, **env_kwargs), spec.get("env_wrappers"))
    make_policy(spec, env)
    env.close()


def evaluate(suite_name: str, spec: dict, experiment: str, seed: int = 0, env_kwargs: dict | None = None,
             episodes: int | None = None, workers: int = 2, out_dir: str | Path = "results",
             progress: bool = True, extra_wrappers: list[dict] | None = None) -> tuple[dict, Path]:
    """Evaluate ``spec`` on a suite; returns (result dict, path of the written JSON).

    ``extra_wrappers``: wrapper specs applied on top of the agent's own ``env_wrappers`` (recorded
    in the result as ``extra_wrappers``)."""
    suite = get_suite(suite_name)
    extra = [dict(w) for w in extra_wrappers or ()]
    if extra:
        spec = {**spec, "env_wrappers": [*(spec.get("env_wrappers") or []), *extra]}
    env_kwargs = dict(env_kwargs or {})
    cells = [(c.name, {**env_kwargs, **c.env_kwargs}, suite.seeds(i, episodes)) for i, c in enumerate(suite.cells)]
    _check_policy(suite.env_id, cells[0][1], spec)
    records = evaluate_cells(suite.env_id, cells, spec, workers=workers, progress=progress)
    result = {
        "suite": suite.name, "env_id": suite.env_id, "experiment": experiment, "seed": int(seed),
        "agent": {k: v for k, v in spec.items()}, "config_hash": config_hash(suite, env_kwargs, spec),
        "env_kwargs": env_kwargs, "cell_env_kwargs": {name: kwargs for name, kwargs, _ in cells},
        "extra_wrappers": extra,
        "episodes_per_cell": len(cells[0][2]),
        "created": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "cells": {name: {**cell_metrics(recs), "raw": recs} for name, recs in records.items()},
        "provenance": provenance(suite.env_id),
    }
    path = atomic_write_json(result_path(out_dir, suite.name, experiment, seed), result, indent=1)
    return result, path


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="navzoo evaluate", description=__doc__.splitlines()[0])
    p.add_argument("--suite", default="nav_paper", help=f"one of {sorted(SUITES)}")
    p.add_argument("--agent", default=None, choices=list(POLICY_KINDS))
    p.add_argument("--run", default=None, help="a navzoo train run folder (implies --agent sb3)")
    p.add_argument("--checkpoint", default=None, help="SB3 .zip (with --agent sb3)")
    p.add_argument("--algo", default="td3", choices=sorted(ALGOS))
    p.add_argument("--vecnormalize", default=None, help="VecNormalize statistics of the checkpoint")
    p.add_argument("--experiment", default=None, help="row name on the leaderboard (default: agent or run name)")
    p.add_argument("--seed", type=int, default=None, help="training seed recorded in the result")
    p.add_argument("--episodes", type=int, default=None, help="episodes per cell (default: the suite's)")
    p.add_argument("--workers", type=int, default=2, help="worker processes (0: in this process)")
    p.add_argument("--averaged", action="store_true",
                   help="an A3C checkpoint's weight average (weight_averaging) instead of its weights; "
                        "the default experiment name gets '_averaged'")
    p.add_argument("--wrapper", action="append", default=[], metavar="NAME[:KEY=VALUE,...]",
                   help="add a wrapper on top of the agent's own (repeatable, outermost last): an option of the "
                        "wrappers config group (slam, cp, iou, risk) or a dotted class, with keyword options, "
                        "e.g. --wrapper slam:pose_source=odometry,num_particles=50; recorded in the result file "
                        "(extra_wrappers); the default experiment name gets '+slam...'")
    p.add_argument("--out-dir", default="results")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    env_kwargs: dict = {}
    seed = 0
    try:
        if args.run:
            spec, env_kwargs, name, seed = spec_from_run(args.run)
        elif args.agent == "sb3":
            if not args.checkpoint:
                raise CheckpointError("--agent sb3 needs --checkpoint PATH (or use --run RUN_DIR)")
            spec = {"kind": "sb3", "path": args.checkpoint, "algo": ALGOS[args.algo], "vecnormalize": args.vecnormalize}
            name = Path(args.checkpoint).stem
        elif args.agent == "a3c":
            if not args.checkpoint:
                raise CheckpointError("--agent a3c needs --checkpoint PATH.pt (or use --run RUN_DIR)")
            spec, name = {"kind": "a3c", "path": args.checkpoint}, Path(args.checkpoint).stem
        elif args.agent:
            spec, name = default_spec(args.agent), args.agent
        else:
            raise SystemExit("navzoo evaluate: give --agent or --run (see --help)")
        if args.averaged:
            if spec.get("kind") != "a3c":
                raise ValueError(f"--averaged needs an A3C checkpoint (weight_averaging), not agent kind "
                                 f"{spec.get('kind')!r}")
            from navzoo.agents.a3c.agent import AVERAGED_SUFFIX

            spec, name = {**spec, "averaged": True}, name + AVERAGED_SUFFIX
        extra = parse_wrapper_args(args.wrapper)
        experiment = args.experiment or name + wrapper_label(args.wrapper)
        seed = seed if args.seed is None else args.seed
        suite = get_suite(args.suite)
        if any(str(w["_target_"]).endswith("SlamPose") for w in extra) and not any(
                {**env_kwargs, **c.env_kwargs}.get("num_poles") for c in suite.cells):
            print(f"navzoo evaluate: note: suite {suite.name} has no poles, so the SLAM filter sees no landmarks "
                  "(its pose is dead reckoning); the nav_slam suites have them", file=sys.stderr)
        result, path = evaluate(args.suite, spec, experiment, seed, env_kwargs, args.episodes, args.workers,
                                args.out_dir, extra_wrappers=extra)
    except (CheckpointError, ValueError) as exc:
        raise SystemExit(f"navzoo evaluate: {exc}") from None
    rows = [f"{cell}: success {m['success_rate']:.2f} collision {m['collision_rate']:.2f} "
            f"timeout {m['timeout_rate']:.2f}"
            + "".join(f" {k.removesuffix('_rate').replace('_', ' ')} {m[k]:.2f}"
                      for k in ("out_of_bounds_rate", "flipped_rate") if m.get(k))
            for cell, m in result["cells"].items()]
    print(f"{experiment} on {args.suite}:\n  " + "\n  ".join(rows) + f"\nwritten to {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
