"""How hard an auxiliary head of GRU-A3C pulls on the shared trunk, against the rest of the loss.

    python experiments/quad/quad_aux_gradients.py --run checkpoints/quad/gru_a3c_cl_mpred \
        --mover-columns 6

Fixes an auxiliary coefficient before any run, as ``mover_coef`` was: on ``--rollouts``
level-4 rollouts of the run's ``n_steps`` each (episode seeds from 7,900,000, disjoint from
the training seeds, the milestone evaluator's 5,000,000+, the failure table's 7,000,000+
and the mover probe's 7,800,000+; three rollouts per episode, starting 0, 20 and 40 steps in,
the steps before flown by the deterministic policy), it measures the gradient norm on the
trunk (conv, dense and GRU parameters) of the training loss without the new head and of the
new head's loss at coefficient 1. Both come from one rollout: the env is pickled before it
and the action noise seeded, the update is run with the head's coefficient at 0 and at 1,
and the head's gradient is the difference (the loss is linear in the coefficient; gradient
clipping is off for the measurement). The new head (``mover_columns``, untrained) is added to
the run's trained model, and with ``--fresh`` also to a freshly initialised model of the
same shape. The suggested coefficient puts the medians' ratio at ``--share``.
"""

from __future__ import annotations

import argparse
import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from tqdm import tqdm

import navzoo  # noqa: F401
from navzoo.agents.a3c.agent import GRUA3C
from navzoo.agents.a3c.model import ActorCritic, to_tensor
from navzoo.agents.a3c.worker import run_update, scale_action
from navzoo.zoo.evaluate import spec_from_run

SEED_BASE = 7_900_000
OFFSETS = (0, 20, 40)
TRUNK = ("conv.", "dense.", "core.")


class _GradientRecorder:
    """Stands in for the shared optimiser: records the trunk gradient norm and steps nothing."""

    def __init__(self, model: ActorCritic):
        self.trunk = [p for name, p in model.named_parameters() if name.startswith(TRUNK)]
        self.grads: list[torch.Tensor] = []

    def step(self) -> None:
        self.grads = [torch.zeros_like(p) if p.grad is None else p.grad.clone() for p in self.trunk]


def with_head(agent: GRUA3C, mover_columns: int, fresh: bool, seed: int = 0) -> ActorCritic:
    """The agent's model (or a fresh one of its shape) with an untrained mover-column head."""
    torch.manual_seed(seed)
    kwargs = {**agent.model_kwargs, "mover_columns": mover_columns}
    model = ActorCritic(agent.observation_space, agent.action_space, **kwargs)
    if not fresh:
        missing = model.load_state_dict(agent.model.state_dict(), strict=False).missing_keys
        if any(not k.startswith("mover_columns_head") for k in missing):
            raise ValueError(f"the run's model lacks {missing}: not the shape of a mover-column model")
    return model


def trunk_norms(model: ActorCritic, env, hp: dict, rollouts: int, seed_base: int = SEED_BASE,
                progress: bool = True) -> np.ndarray:
    """(rollouts, 2): trunk gradient norm of the loss without the head and of the head's loss (coef 1)."""
    local = ActorCritic(env.observation_space, env.action_space, **_kwargs(model))
    recorder = _GradientRecorder(model)
    hp = {**hp, "max_grad_norm": 1e12}
    out = []
    for i in tqdm(range(rollouts), desc="rollouts", disable=not progress):
        obs, _ = env.reset(seed=seed_base + i // len(OFFSETS))
        hidden, done = model.initial_state(1), False
        for _ in range(OFFSETS[i % len(OFFSETS)]):
            image, vector = to_tensor(model.layout, obs, batched=False)
            with torch.no_grad():
                a, b, _, hidden = model(image, vector, hidden)
                action = model.deterministic_action(a, b)[0]
            obs, _, terminated, truncated, _ = env.step(scale_action(env.action_space, action))
            if terminated or truncated:
                done = True
                break
        if done:
            obs, _ = env.reset(seed=seed_base + i // len(OFFSETS))  # a short episode: from its start instead
            hidden = model.initial_state(1)
        snapshot = pickle.dumps(env.unwrapped)
        grads = []
        for coef in (0.0, 1.0):
            torch.manual_seed(seed_base + i)
            run_update(local, model, recorder, pickle.loads(snapshot), obs, hidden, {**hp, "mover_columns_coef": coef})
            grads.append(recorder.grads)
        rest = torch.sqrt(sum(g.pow(2).sum() for g in grads[0]))
        head = torch.sqrt(sum((g1 - g0).pow(2).sum() for g0, g1 in zip(*grads)))
        out.append((float(rest), float(head)))
    return np.array(out)


def _kwargs(model: ActorCritic) -> dict:
    return {"recurrent": model.recurrent, "hidden_size": model.hidden_size, "separate_critic": model.separate_critic,
            "normalize_vector": model.normalize_vector, "distribution": model.distribution,
            "depth_prediction": model.depth_prediction, "layer_norm": model.layer_norm,
            "mover_prediction": model.mover_prediction, "mover_columns": model.mover_columns}


def summary(norms: np.ndarray, share: float) -> dict:
    """Medians of both norms and the coefficient that puts the head's at ``share`` of the rest."""
    rest, head = np.median(norms, axis=0)
    if head <= 0:
        raise ValueError("the head's gradient is zero on every rollout (no mover in view?): fly more rollouts")
    return {"rest": float(rest), "head": float(head), "nonzero": float(np.mean(norms[:, 1] > 0)),
            "coef": float(share * rest / head)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", required=True, help="a navzoo train folder of a GRU-A3C model")
    ap.add_argument("--mover-columns", type=int, default=6, help="strip width p of the new head")
    ap.add_argument("--rollouts", type=int, default=30)
    ap.add_argument("--share", type=float, default=0.4, help="head / rest ratio the suggested coefficient gives")
    ap.add_argument("--fresh", action="store_true", help="also measure a freshly initialised model")
    args = ap.parse_args(argv)
    if args.rollouts < 1 or not args.share > 0:
        raise SystemExit(f"--rollouts={args.rollouts} must be >= 1 and --share={args.share} > 0")
    spec, env_kwargs, _, _ = spec_from_run(args.run)
    agent = GRUA3C.load(Path(spec["path"]))
    env = gym.make("QuadDepthAvoid-v0", **{**env_kwargs, "level": 4, "info_mover_columns": args.mover_columns})
    hp = {**agent.hp, "mover_columns_coef": 0.0}
    for fresh in (False, True) if args.fresh else (False,):
        model = with_head(agent, args.mover_columns, fresh)
        s = summary(trunk_norms(model, env, hp, args.rollouts), args.share)
        print(f"{'fresh' if fresh else 'trained'} model: trunk gradient median {s['rest']:.3f} (loss without the head) "
              f"against {s['head']:.3f} x coef (mover-column head; nonzero on {s['nonzero']:.0%} of "
              f"{args.rollouts} rollouts): coef {s['coef']:.3f} puts it at {args.share:.0%}")
    env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
