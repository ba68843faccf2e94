"""A3C worker and evaluator processes (spawned; one torch thread each).

Each worker runs A3C (Mnih et al. 2016, Algorithm S3) on a local copy theta' of the shared
actor-critic theta, until the trainer stops it:

    theta' <- theta                                 pull the shared weights
    play k <= n_steps steps, a_t ~ pi(. | s_t; theta'), stopping early at an episode end
    R_k = 0 if s_k is terminal, else V(s_k)          bootstrap: on the n-step boundary and on
                                                     truncation (time-out), never on termination
    R_t = r_t + gamma R_{t+1},  A_t = R_t - V(s_t)   n-step returns and advantages (returns.py)
    L = - sum_t log pi(a_t | s_t) A_t                policy gradient (A_t detached)
        + value_coef sum_t (R_t - V(s_t))^2 / 2      value loss
        - entropy_coef sum_t H(pi(. | s_t))          entropy bonus
    theta <- Adam(theta, clip(grad_theta' L, max_grad_norm))   shared Adam, hogwild (no lock)

(:func:`run_update`; the loss is :func:`a3c_loss`). The local gradients are handed to the
shared parameters and set to None after every update, so they never accumulate. The GRU
state is reset at episode starts and detached at every rollout boundary.

Research options, each at a marked point of :func:`run_update` (off by default):

- ``reward_scale``: the returns are computed from rewards times this (reported rewards stay
  unscaled); ``gae_lambda`` < 1: A_t is the GAE advantage and R_t = A_t + V(s_t) its
  TD(lambda) target (``returns.py``); ``value_loss="huber"`` (:func:`value_loss_sum`).
- ``lr_schedule``, ``log_std_boost``, ``exploration_std``: the learning rate and the
  sampled actions' log-std follow schedules (``schedules.py``).
- ``mean_reg``: + mean_reg sum_t |u_t|^2, u_t the Gaussian mean's pre-tanh activation (the
  penalty of SAC's reference implementations, Haarnoja et al. 2018; rlkit's
  ``policy_mean_reg_weight`` = 1e-3). Its pull 2 mean_reg u does not vanish where tanh
  saturates (1 - tanh^2 ~ 1e-3 at |u| = 3.8), where the policy gradient can hardly move the
  mean back, and is negligible against the policy gradient inside the box.
- Auxiliary heads (``heads.py``): + coef sum_t e_t per head, e_t the error of the head's
  prediction from (f_t, a_t) against the next step's target.
- ``privileged_critic`` (``heads.py``): the critic also reads each state's ``info["movers"]``,
  from the info that came with that observation (from ``reset`` or the step that produced
  it), which is why ``run_update`` takes the current ``info`` and returns the newest one.
- ``normalize_vector``: after the update the rollout's raw state vectors update the shared
  model's running mean and variance (the next rollout's pull brings them to the local copy).
- ``bptt_window``: the rollout's start state is re-run over the steps before it, with
  gradient (``bptt.py``).

Messages to the trainer go through one queue: ``("episode", rank, stats)`` at every
episode end, ``("eval", stats)`` from the evaluator and ``("error", name, traceback)``
when a process raises (it then exits; the trainer stops the run). A worker whose trainer
died without stopping it (e.g. SIGKILL) notices at its next rollout and exits.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
import time
import traceback

import numpy as np
import torch

from navzoo.agents.a3c.bptt import BPTTWindow
from navzoo.agents.a3c.config import LR_SCHEDULES, VALUE_LOSSES
from navzoo.agents.a3c.heads import AUX_HEADS, info_target
from navzoo.agents.a3c.model import ActorCritic, to_tensor
from navzoo.agents.a3c.returns import bootstrap_value, gae_advantages
from navzoo.agents.a3c.schedules import exploration_log_std_at, learning_rate_at, log_std_boost_at
from navzoo.callbacks.curriculum import rehearsal_level
from navzoo.callbacks.milestones import play_episodes

__all__ = ["make_env", "worker_main", "evaluator_main", "run_update", "a3c_loss", "BPTTWindow", "set_env_level",
           "scale_action", "evaluate_policy", "learning_rate_at", "log_std_boost_at", "exploration_log_std_at",
           "LR_SCHEDULES", "VALUE_LOSSES", "value_loss_sum"]


def scale_action(space, action: torch.Tensor) -> np.ndarray:
    """A policy output clipped to [-1, 1] and mapped affinely onto the Box's bounds (identity for [-1, 1])."""
    a = action.detach().clamp(-1.0, 1.0).numpy().astype(np.float64)
    low, high = np.asarray(space.low, dtype=np.float64), np.asarray(space.high, dtype=np.float64)
    finite = np.isfinite(low) & np.isfinite(high)
    a = np.where(finite, low + (a + 1.0) * 0.5 * (high - low), a)
    return a.astype(space.dtype)


def make_env(env_spec: dict):
    """Build an env from ``{"id": ..., "kwargs": {...}}`` or ``{"factory": callable}``."""
    if "factory" in env_spec:
        return env_spec["factory"]()
    import gymnasium as gym

    import navzoo  # noqa: F401  (registers the navzoo ids in a spawned process)

    return gym.make(env_spec["id"], **env_spec.get("kwargs", {}))


def set_env_level(env, level: int) -> None:
    """Call the env's ``set_level`` (a curriculum env) for a level >= 1; others are left alone."""
    if int(level) < 1:
        return
    setter = getattr(env.unwrapped, "set_level", None)
    if setter is not None:
        setter(int(level))


def _quiet_child() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the trainer's to handle
    torch.set_num_threads(1)


def value_loss_sum(values: torch.Tensor, returns: torch.Tensor, kind: str) -> torch.Tensor:
    """Critic loss summed over a rollout: ``mse`` sum (R - V)^2 / 2, or ``huber`` (the same
    inside |R - V| <= 1, linear outside, so one surprising -200 cannot swamp the shared trunk)."""
    if kind == "mse":
        return 0.5 * (returns - values).pow(2).sum()
    if kind == "huber":
        return torch.nn.functional.smooth_l1_loss(values, returns, reduction="sum", beta=1.0)
    raise ValueError(f"value_loss={kind!r} must be one of {list(VALUE_LOSSES)}")


def a3c_loss(log_probs: list, values: list, entropies: list, rewards: list, bootstrap: float, hp: dict):
    """The A3C loss of a rollout: (policy loss, value loss, entropy sum, total loss).

    ``log_probs``, ``values``, ``entropies``: per step, log pi(a_t | s_t), V(s_t) and H_t with
    gradient; ``rewards`` r_t (already times ``reward_scale``); ``bootstrap``: R_k.
    A_t = R_t - V(s_t) (``gae_lambda`` = 1) or the GAE advantage, detached; R_t = A_t + V(s_t).
    """
    values_t = torch.stack(values)
    gae = gae_advantages(rewards, values_t.detach().numpy(), bootstrap, hp["gamma"], hp.get("gae_lambda", 1.0))
    advantages = torch.as_tensor(gae, dtype=torch.float32)
    returns = advantages + values_t.detach()  # the n-step / TD(lambda) target
    policy_loss = -(torch.stack(log_probs) * advantages).sum()
    value_loss = value_loss_sum(values_t, returns, hp.get("value_loss", "mse"))
    entropy = torch.stack(entropies).sum()
    loss = policy_loss + hp["value_coef"] * value_loss - hp["entropy_coef"] * entropy
    return policy_loss, value_loss, entropy, loss


def _critic_movers(local: ActorCritic, info: dict | None):
    """The privileged critic's input for the state ``info`` came with (None without that critic)."""
    if not local.privileged_critic:
        return None
    if info is None:
        raise ValueError(f"privileged_critic={local.privileged_critic} needs the info that came with the "
                         f"observation (run_update's info argument)")
    return local.privileged_input(info_target(info, "movers", "privileged_critic", local.privileged_critic))


def run_update(local: ActorCritic, shared: ActorCritic, optimizer, env, obs, hidden, hp: dict,
               info: dict | None = None, log_std_offset: float = 0.0, fixed_log_std: float | None = None,
               window: BPTTWindow | None = None):
    """One n-step rollout and update from ``obs`` (and the ``info`` that came with it, read
    only by a ``privileged_critic``); ``log_std_offset`` is added to a Gaussian policy's
    log-std for this rollout's samples (``schedules.log_std_boost_at``); ``fixed_log_std``,
    where given, replaces it (``schedules.exploration_log_std_at``; the learned log-std then
    gets no gradient). With a ``window`` (:class:`BPTTWindow`) the rollout's start state is
    re-run over the window's stored steps with gradient, and the rollout's steps then join
    the window (cleared when the episode ends).

    Returns (obs, hidden, finished-episode info or None, steps, reward sum, (policy loss,
    value loss, mean entropy, then the mean loss of each auxiliary head of ``heads.AUX_HEADS``:
    depth, mover, mover-column; 0 without the head), the info that came with the returned obs).
    """
    local.load_state_dict(shared.state_dict())  # theta' <- theta
    hidden = hidden.detach() if window is None else window.replay(local, hidden)
    log_probs, values, entropies, rewards = [], [], [], []
    heads = local.aux_heads
    aux_errors = {head.option: [] for head in heads}  # per head, per step: its error e_t
    mean_penalties = []  # mean_reg: per step, the squared pre-tanh activation of the Gaussian mean
    mean_reg = hp.get("mean_reg", 0.0)
    vectors, window_steps = [], []  # normalize_vector: the raw vectors; bptt_window: (image, vector, state before)
    terminated = truncated = False
    critic_movers = _critic_movers(local, info)
    info = {} if info is None else info
    image, vector = to_tensor(local.layout, obs, batched=False)
    for _ in range(hp["n_steps"]):
        if local.normalize_vector:
            vectors.append(vector)
        if window is not None and window.steps:
            window_steps.append((image, vector, hidden))
        a, b, value, hidden, features = local.forward_features(image, vector, hidden, critic_movers)
        if mean_reg:
            mean_penalties.append(local.mean(features).pow(2).sum())
        if fixed_log_std is not None:  # exploration_std
            b = torch.full_like(b, fixed_log_std)
        elif log_std_offset:  # log_std_boost
            b = b + log_std_offset
        dist = local.action_distribution(a, b)
        action = dist.sample()
        log_probs.append(dist.log_prob(action).sum())
        entropies.append(dist.entropy().sum())
        values.append(value[0])
        obs, reward, terminated, truncated, info = env.step(scale_action(env.action_space, action[0]))
        rewards.append(float(reward))
        image, vector = to_tensor(local.layout, obs, batched=False)  # the next step's input (and target)
        critic_movers = _critic_movers(local, info)
        taken = action.detach().clamp(-1.0, 1.0)
        for head in heads:  # ---- plug-ins: each auxiliary head's error against the next step's target
            target = head.target(getattr(local, head.option), image, info)
            aux_errors[head.option].append(head.error(local.predict_aux(head.option, features, taken), target))
        if terminated or truncated:
            break
    last_value = 0.0
    if not terminated:
        with torch.no_grad():
            last_value = float(local(image, vector, hidden, critic_movers)[2][0])
    scale = hp.get("reward_scale", 1.0)  # the critic learns scaled returns; reported rewards stay unscaled
    policy_loss, value_loss, entropy, loss = a3c_loss(log_probs, values, entropies, [scale * r for r in rewards],
                                                      bootstrap_value(terminated, last_value), hp)
    aux_totals = []
    for head in AUX_HEADS:  # ---- plug-ins: + coef * sum_t e_t per auxiliary head
        errors = aux_errors.get(head.option)
        total = torch.stack(errors).sum() if errors else torch.zeros(())
        if errors:
            loss = loss + hp.get(head.coef, 1.0) * total
        aux_totals.append(total)
    if mean_penalties:  # ---- mean_reg
        loss = loss + mean_reg * torch.stack(mean_penalties).sum()
    local.zero_grad(set_to_none=True)
    loss.backward()
    torch.nn.utils.clip_grad_norm_(local.parameters(), hp["max_grad_norm"])
    for lp, sp in zip(local.parameters(), shared.parameters()):  # hand the local gradients to the shared model
        sp.grad = None if lp.grad is None else lp.grad.clone()
    optimizer.step()
    for sp in shared.parameters():
        sp.grad = None
    if local.normalize_vector:  # ---- normalize_vector: the rollout's raw vectors join the shared statistics
        shared.update_vector_stats(torch.cat(vectors))
    local.zero_grad(set_to_none=True)
    n = len(rewards)
    losses = (float(policy_loss.detach()), float(value_loss.detach()), float(entropy.detach()) / n,
              *(float(total.detach()) / n for total in aux_totals))
    if window is not None and (terminated or truncated):  # ---- bptt_window
        window.clear()
    elif window is not None:
        window.extend(window_steps)
    done_info = {"terminated": terminated, "truncated": truncated, **info} if terminated or truncated else None
    return obs, hidden, done_info, n, float(sum(rewards)), losses, info


def _episode_level(counters: dict, hp: dict, rng: np.random.Generator) -> int:
    """The shared level, or the curriculum's top level for a rehearsal episode (``hp["rehearse"]``)."""
    level = counters["level"].value
    if hp.get("rehearse", 0.0) > 0.0 and level >= 1:
        return rehearsal_level(level, hp["top_level"], hp["rehearse"], rng)
    return level


def worker_main(rank: int, env_spec: dict, model_kwargs: dict, hp: dict, shared: ActorCritic, optimizer,
                counters: dict, stop, queue) -> None:
    """Body of worker ``rank``: play and update until ``stop`` is set."""
    try:
        _quiet_child()
        torch.manual_seed(hp["seed"] * 1000 + rank)
        env = make_env(env_spec)
        local = ActorCritic(env.observation_space, env.action_space, **model_kwargs)
        rng = np.random.default_rng([hp["seed"], rank, hp.get("session", 0)])  # rehearsal draws
        level = _episode_level(counters, hp, rng)
        set_env_level(env, level)
        obs, info = env.reset(seed=hp["seed"] * 1000 + rank + 100 * hp.get("session", 0))
        hidden = local.initial_state()
        window = BPTTWindow(int(hp.get("bptt_window", 0))) if hp.get("bptt_window", 0) else None
        ep_return, ep_len, losses_sum, updates = 0.0, 0, np.zeros(3 + len(AUX_HEADS)), 0
        t0 = time.perf_counter()
        parent = mp.parent_process()
        while not stop.is_set():
            if parent is not None and not parent.is_alive():
                return  # the trainer was killed: do not outlive it
            lr = learning_rate_at(hp, counters["episodes"].value, counters["steps"].value)
            for group in optimizer.param_groups:  # this process's view; the moments stay shared
                group["lr"] = lr
            offset = log_std_boost_at(hp, counters["episodes"].value)
            fixed = exploration_log_std_at(hp, counters["episodes"].value, counters["steps"].value)
            obs, hidden, done, n, reward, losses, info = run_update(local, shared, optimizer, env, obs, hidden, hp,
                                                                    info, offset, fixed_log_std=fixed, window=window)
            with counters["steps"].get_lock():
                counters["steps"].value += n
            ep_len += n
            losses_sum += losses
            updates += 1
            ep_return += reward
            if done is not None:
                with counters["episodes"].get_lock():
                    counters["episodes"].value += 1
                    episode = counters["episodes"].value
                stats = {
                    "episode": episode, "return": ep_return, "length": ep_len,
                    "success": bool(done.get("is_success", False)), "level": int(done.get("level", level)),
                    "terminated": bool(done["terminated"]), "truncated": bool(done["truncated"]),
                    "policy_loss": losses_sum[0] / updates, "value_loss": losses_sum[1] / updates,
                    "entropy": losses_sum[2] / updates,
                    **{head.stat: losses_sum[3 + i] / updates for i, head in enumerate(AUX_HEADS)},
                    "learning_rate": lr, "seconds": time.perf_counter() - t0,
                }
                queue.put(("episode", rank, stats))
                level = _episode_level(counters, hp, rng)
                set_env_level(env, level)
                obs, info = env.reset()
                hidden = local.initial_state()
                ep_return, ep_len, losses_sum, updates = 0.0, 0, np.zeros(3 + len(AUX_HEADS)), 0
    except Exception:
        queue.put(("error", f"worker {rank}", traceback.format_exc()))


class _MeanPolicy:
    """An actor-critic behind SB3's ``predict`` call: the deterministic action, the GRU state carried."""

    def __init__(self, model: ActorCritic, action_space):
        self.model, self.action_space = model, action_space

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        hidden = self.model.initial_state() if state is None or (episode_start is not None and episode_start[0]) \
            else state
        with torch.no_grad():
            image, vector = to_tensor(self.model.layout, observation, batched=False)
            a, b, _, hidden = self.model(image, vector, hidden)
        return scale_action(self.action_space, self.model.deterministic_action(a, b)[0]), hidden


def evaluate_policy(model: ActorCritic, env, episodes: int, seed_base: int) -> dict:
    """Deterministic (mean action) episodes with fixed seeds: success rate, mean return and length."""
    return play_episodes(_MeanPolicy(model, env.action_space), env, episodes, seed_base)


def evaluator_main(env_spec: dict, model_kwargs: dict, eval_cfg: dict, shared: ActorCritic, counters: dict,
                   stop, queue, averaged: ActorCritic | None = None) -> None:
    """Evaluate snapshots of the shared model when the episode count passes each milestone.

    With ``averaged`` (the trainer's weight average, in shared memory) each milestone is also
    played with a snapshot of it, on the same episode seeds; its result is the ``averaged``
    field of the milestone's entry.
    """
    try:
        _quiet_child()
        env = make_env(env_spec)
        if eval_cfg.get("level") is not None:
            set_env_level(env, eval_cfg["level"])
        model = ActorCritic(env.observation_space, env.action_space, **model_kwargs)
        pending = sorted(int(m) for m in eval_cfg["milestones"] if int(m) > eval_cfg.get("done_until", 0))
        parent = mp.parent_process()
        while pending:
            if parent is not None and not parent.is_alive():
                return
            episodes = counters["episodes"].value
            if episodes >= pending[0]:
                milestone = pending.pop(0)
                at_step = counters["steps"].value
                model.load_state_dict(shared.state_dict())
                snapshot = None if averaged is None else {k: v.clone() for k, v in averaged.state_dict().items()}
                result = evaluate_policy(model, env, int(eval_cfg["episodes"]), int(eval_cfg["seed_base"]))
                if snapshot is not None:
                    model.load_state_dict(snapshot)
                    result["averaged"] = evaluate_policy(model, env, int(eval_cfg["episodes"]),
                                                         int(eval_cfg["seed_base"]))
                queue.put(("eval", {"milestone": milestone, "at_episode": episodes, "at_step": at_step, **result}))
            elif stop.is_set() and counters["final"].value:
                break  # training ended before this milestone
            else:
                time.sleep(0.2)
        queue.put(("eval_done", None))
    except Exception:
        queue.put(("error", "evaluator", traceback.format_exc()))
