"""A3C worker and evaluator processes (spawned; one torch thread each).

A worker keeps a local copy of the shared actor-critic. Each update it pulls the shared
weights, plays up to ``n_steps`` steps (stopping early at an episode end), computes
n-step returns (``returns.py``; bootstrapped from V(s_T) at the n-step boundary and on
truncation, 0 on termination), and the loss

    L = -sum log pi(a_t|s_t) A_t - entropy_coef sum H_t + value_coef sum (R_t - V(s_t))^2 / 2

(plus ``depth_coef`` times the auxiliary next-depth loss, sum_t mean_cells (d^_t -
d_{t+1})^2 with d_{t+1} = ``depth_target`` of the next observation, when the model has
``depth_prediction``; plus ``mover_coef`` times the auxiliary mover loss (``model.mover_loss``
of the prediction against the next step's ``info["movers"]``) when the model has
``mover_prediction``; plus ``mover_columns_coef`` times the auxiliary mover-column loss
(``model.mover_columns_loss`` against the next step's ``info["mover_columns"]``) when the
model has ``mover_columns``; plus ``mean_reg`` times sum_t |u_t|^2, u_t the Gaussian mean's
pre-tanh activation, when ``mean_reg`` > 0), with A_t = R_t - V(s_t) detached (or, with
``gae_lambda`` < 1, the GAE advantage and its TD(lambda) target R_t = A_t + V(s_t)), the
squared error optionally a Huber loss (``value_loss="huber"``), and the rewards
multiplied by ``reward_scale`` (the quad's +-200 terms would otherwise make the critic's
gradient swamp the policy's under clipping). The local gradients, clipped to
``max_grad_norm``, are handed to the shared parameters and the shared Adam steps them
(hogwild: no lock), at the learning rate of ``learning_rate_at`` (constant, or annealed
linearly to ``lr_final`` over the run's budget). The ``mean_reg`` term is the penalty on the
Gaussian's pre-tanh mean of SAC's reference implementations (Haarnoja et al. 2018;
rlkit's ``policy_mean_reg_weight`` = 1e-3): once tanh saturates (1 - tanh^2 ~ 1e-3 at
|u| = 3.8) the policy gradient can hardly move the mean back (quad runs that collapsed
onto a bound, full yaw or minimum speed, stayed there for thousands of episodes or for
good); the penalty's pull 2 mean_reg u does not vanish there, and is negligible against
the policy gradient inside the box. It does nothing against a collapse whose mean sits
inside the box.
With ``privileged_critic`` the critic also reads each state's ``info["movers"]``, the info
that came with that observation (from ``reset`` or the step that produced it), which is why
``run_update`` takes the current ``info`` and returns the newest one.
Local gradients are set to None after every update so they never accumulate. With
``normalize_vector`` the rollout's raw state vectors then update the shared model's
running mean and variance (the next rollout's pull brings them to the local copy). The GRU
state is reset at episode starts and detached at every rollout boundary (with a
``bptt_window``, at the start of the window before it: :class:`BPTTWindow`).

Messages to the trainer go through one queue: ``("episode", rank, stats)`` at every
episode end, ``("eval", stats)`` from the evaluator and ``("error", name, traceback)``
when a process raises (it then exits; the trainer stops the run). A worker whose trainer
died without stopping it (e.g. SIGKILL) notices at its next rollout and exits.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import signal
import time
import traceback

import numpy as np
import torch

from navzoo.agents.a3c.model import ActorCritic, depth_target, mover_columns_loss, mover_loss, to_tensor
from navzoo.agents.a3c.returns import bootstrap_value, gae_advantages
from navzoo.callbacks.curriculum import rehearsal_level
from navzoo.callbacks.milestones import play_episodes

__all__ = ["make_env", "worker_main", "evaluator_main", "run_update", "BPTTWindow", "set_env_level", "scale_action",
           "evaluate_policy", "learning_rate_at", "log_std_boost_at",
           "exploration_log_std_at", "LR_SCHEDULES", "VALUE_LOSSES", "value_loss_sum"]

LR_SCHEDULES = ("constant", "linear")


def learning_rate_at(hp: dict, episodes: int, steps: int) -> float:
    """The learning rate after ``episodes`` / ``steps`` of the run (all sessions counted).

    ``constant``: ``hp["learning_rate"]``. ``linear``: annealed linearly over the budget
    ``hp["budget"] = ("episodes" | "steps", total)`` to ``hp["lr_final"]`` (default 0, as in
    Mnih et al. 2016), and held there past the budget.
    """
    lr = float(hp["learning_rate"])
    schedule = hp.get("lr_schedule", "constant")
    if schedule == "constant":
        return lr
    if schedule != "linear":
        raise ValueError(f"lr_schedule={schedule!r} must be one of {list(LR_SCHEDULES)}")
    final = float(hp.get("lr_final", 0.0))
    return final + (lr - final) * _budget_left(hp, episodes, steps)


def _budget_left(hp: dict, episodes: int, steps: int) -> float:
    """The fraction of the run's budget ``hp["budget"] = ("episodes" | "steps", total)`` still
    to go after ``episodes`` / ``steps``: 1 at the start, 0 at the end and past it."""
    unit, total = hp["budget"]
    done = episodes if unit == "episodes" else steps
    return max(0.0, 1.0 - done / max(int(total), 1))


def log_std_boost_at(hp: dict, episodes: int) -> float:
    """The extra exploration log-std added to the Gaussian policy's learned one after
    ``episodes`` of the run: ``hp["log_std_boost"]`` at the start, falling linearly to 0 at
    ``hp["log_std_boost_episodes"]`` and 0 from there on (0 throughout without a boost).

    The learned log-std moves little over a 5,000-episode run (entropy per step 1.84 ->
    1.60), so its start value fixes the exploration of a whole run; this schedules it
    instead: a noisier start that ends at the learned value (measured on QuadDepthAvoid: the
    learned log-std shrinks under the boost, so the noise after it is lower than without;
    ``quad_experiments.md``, ``_mpred_boost``). It changes the sampled actions
    and their log-probabilities only; the deterministic (evaluation) action is the mean.
    """
    boost = float(hp.get("log_std_boost", 0.0))
    if not boost:
        return 0.0
    return boost * max(0.0, 1.0 - episodes / max(int(hp["log_std_boost_episodes"]), 1))


def exploration_log_std_at(hp: dict, episodes: int, steps: int) -> float | None:
    """The fixed log-std of the sampled actions after ``episodes`` / ``steps`` of the run, or
    None where the policy's learned log-std is used (``hp["exploration_std"]`` 0 or absent).

    The std (not its log) falls linearly from ``hp["exploration_std"]`` at the start to
    ``hp["exploration_std_final"]`` (default: the same, a constant std) over the run's budget
    ``hp["budget"]``, on the same clock as :func:`learning_rate_at`, and stays there past it.
    Unlike :func:`log_std_boost_at`, which adds to the learned log-std, this replaces it, so
    the policy gradient and the entropy bonus cannot undo the schedule (on QuadDepthAvoid the
    learned log-std shrank under a boost: ``quad_experiments.md``, ``_mpred_boost``). The
    deterministic (evaluation) action is the mean, unaffected.
    """
    start = float(hp.get("exploration_std", 0.0) or 0.0)
    if not start:
        return None
    final = hp.get("exploration_std_final")
    final = start if final is None else float(final)
    return math.log(final + (start - final) * _budget_left(hp, episodes, steps))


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


VALUE_LOSSES = ("mse", "huber")


def value_loss_sum(values: torch.Tensor, returns: torch.Tensor, kind: str) -> torch.Tensor:
    """Critic loss summed over a rollout: ``mse`` sum (R - V)^2 / 2, or ``huber`` (the same
    inside |R - V| <= 1, linear outside, so one surprising -200 cannot swamp the shared trunk)."""
    if kind == "mse":
        return 0.5 * (returns - values).pow(2).sum()
    if kind == "huber":
        return torch.nn.functional.smooth_l1_loss(values, returns, reduction="sum", beta=1.0)
    raise ValueError(f"value_loss={kind!r} must be one of {list(VALUE_LOSSES)}")


def _info_target(info: dict, key: str, head: str, value: int):
    """``info[key]``, the target of the auxiliary head ``head=value`` (QuadDepthAvoid-v0: ``info_<key>``)."""
    if key not in info:
        raise ValueError(f"{head}={value} needs the env's info['{key}'] (QuadDepthAvoid-v0: info_{key}={value})")
    return info[key]


def _critic_movers(local: ActorCritic, info: dict | None):
    """The privileged critic's input for the state ``info`` came with (None without that critic)."""
    if not local.privileged_critic:
        return None
    if info is None:
        raise ValueError(f"privileged_critic={local.privileged_critic} needs the info that came with the "
                         f"observation (run_update's info argument)")
    return local.privileged_input(_info_target(info, "movers", "privileged_critic", local.privileged_critic))


class BPTTWindow:
    """The inputs of the last ``steps`` steps of the current episode before the next rollout,
    and the (detached) GRU state before the first of them: with it, :func:`run_update`
    back-propagates through up to ``steps`` steps before its rollout, not only through the
    rollout itself.

    Plain A3C truncates back-propagation through time at the rollout boundary (Mnih et al.
    2016), so with ``n_steps`` = 10 a step's loss reaches the GRU's inputs 0-9 steps (0.0-0.9 s
    on QuadDepthAvoid) back, 4.5 on average. The window re-runs the model, with gradient, over
    the stored inputs from the stored state before the rollout's first step (the truncated BPTT
    with overlapping windows of Williams and Peng 1990 / R2D2's stored-state replay, here
    on-policy: the stored inputs were seen under slightly older weights, and the re-run state
    replaces the carried one). The loss is still the rollout's only. Cleared at episode starts.
    """

    def __init__(self, steps: int):
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
            raise ValueError(f"bptt_window={steps!r} must be an int >= 0 (0: back-propagate through the rollout only)")
        self.steps = steps
        self.steps_seen: list[tuple] = []  # (image, vector, detached state before the step), oldest first

    def clear(self) -> None:
        """Forget the window (an episode start)."""
        self.steps_seen = []

    def replay(self, local: ActorCritic, hidden: torch.Tensor) -> torch.Tensor:
        """The GRU state before the rollout: re-run over the window with gradient, or ``hidden`` detached."""
        if not self.steps_seen:
            return hidden.detach()
        h = self.steps_seen[0][2]
        for image, vector, _ in self.steps_seen:
            h = local(image, vector, h)[3]
        return h

    def extend(self, steps: list[tuple]) -> None:
        """Add a rollout's ``(image, vector, state before)`` steps, keeping the last ``self.steps``."""
        if self.steps:
            self.steps_seen = (self.steps_seen + [(i, v, h.detach()) for i, v, h in steps])[-self.steps:]


def run_update(local: ActorCritic, shared: ActorCritic, optimizer, env, obs, hidden, hp: dict,
               info: dict | None = None, log_std_offset: float = 0.0, fixed_log_std: float | None = None,
               window: BPTTWindow | None = None):
    """One n-step rollout and update from ``obs`` (and the ``info`` that came with it, read
    only by a ``privileged_critic``); ``log_std_offset`` is added to a Gaussian policy's
    log-std for this rollout's samples (:func:`log_std_boost_at`); ``fixed_log_std``, where
    given, replaces it (:func:`exploration_log_std_at`; the learned log-std then gets no
    gradient). With a ``window`` (:class:`BPTTWindow`) the rollout's start state is re-run over
    the window's stored steps with gradient, and the rollout's steps then join the window
    (cleared when the episode ends).

    Returns (obs, hidden, finished-episode info or None, steps, reward sum, (policy loss,
    value loss, mean entropy, mean auxiliary depth loss, mean auxiliary mover loss, mean
    auxiliary mover-column loss (each 0 without its head)), the info that came with the
    returned obs).
    """
    local.load_state_dict(shared.state_dict())
    hidden = hidden.detach() if window is None else window.replay(local, hidden)
    window_steps = []  # this rollout's (image, vector, state before), for the window
    log_probs, values, entropies, rewards, vectors = [], [], [], [], []
    depth_errors = []  # per step: mean squared error of the next-depth prediction
    mover_errors = []  # per step: squared error of the next mover states
    column_errors = []  # per step: squared error of the next mover columns
    mean_penalties = []  # per step: squared pre-tanh activation of the Gaussian mean (mean_reg)
    mean_reg = hp.get("mean_reg", 0.0)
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
        if fixed_log_std is not None:
            b = torch.full_like(b, fixed_log_std)
        elif log_std_offset:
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
        if local.depth_prediction:
            target = depth_target(image, local.depth_prediction)
            depth_errors.append((local.predict_next_depth(features, taken) - target).pow(2).mean())
        if local.mover_prediction:
            target = _info_target(info, "movers", "mover_prediction", local.mover_prediction)
            mover_errors.append(mover_loss(local.predict_movers(features, taken), target))
        if local.mover_columns:
            target = _info_target(info, "mover_columns", "mover_columns", local.mover_columns)
            column_errors.append(mover_columns_loss(local.predict_mover_columns(features, taken), target))
        if terminated or truncated:
            break
    last_value = 0.0
    if not terminated:
        with torch.no_grad():
            last_value = float(local(image, vector, hidden, critic_movers)[2][0])
    scale = hp.get("reward_scale", 1.0)  # the critic learns scaled returns; reported rewards stay unscaled
    scaled = [scale * r for r in rewards]
    bootstrap = bootstrap_value(terminated, last_value)
    values_t = torch.stack(values)
    # lambda = 1 (default): A_t = R_t - V(s_t) with the n-step return R_t (returns.py)
    gae = gae_advantages(scaled, values_t.detach().numpy(), bootstrap, hp["gamma"], hp.get("gae_lambda", 1.0))
    policy_advantages = torch.as_tensor(gae, dtype=torch.float32)
    returns = policy_advantages + values_t.detach()  # the n-step / TD(lambda) target
    policy_loss = -(torch.stack(log_probs) * policy_advantages).sum()
    value_loss = value_loss_sum(values_t, returns, hp.get("value_loss", "mse"))
    entropy = torch.stack(entropies).sum()
    loss = policy_loss + hp["value_coef"] * value_loss - hp["entropy_coef"] * entropy
    depth_loss = torch.stack(depth_errors).sum() if depth_errors else torch.zeros(())
    if depth_errors:
        loss = loss + hp.get("depth_coef", 1.0) * depth_loss
    mover_total = torch.stack(mover_errors).sum() if mover_errors else torch.zeros(())
    if mover_errors:
        loss = loss + hp.get("mover_coef", 1.0) * mover_total
    column_total = torch.stack(column_errors).sum() if column_errors else torch.zeros(())
    if column_errors:
        loss = loss + hp.get("mover_columns_coef", 1.0) * column_total
    if mean_penalties:
        loss = loss + mean_reg * torch.stack(mean_penalties).sum()
    local.zero_grad(set_to_none=True)
    loss.backward()
    torch.nn.utils.clip_grad_norm_(local.parameters(), hp["max_grad_norm"])
    for lp, sp in zip(local.parameters(), shared.parameters()):
        sp.grad = None if lp.grad is None else lp.grad.clone()
    optimizer.step()
    for sp in shared.parameters():
        sp.grad = None
    if local.normalize_vector:  # the raw vectors of this rollout join the shared running statistics
        shared.update_vector_stats(torch.cat(vectors))
    local.zero_grad(set_to_none=True)
    losses = (float(policy_loss.detach()), float(value_loss.detach()), float(entropy.detach()) / len(rewards),
              float(depth_loss.detach()) / len(rewards), float(mover_total.detach()) / len(rewards),
              float(column_total.detach()) / len(rewards))
    done_info = None
    if window is not None and (terminated or truncated):
        window.clear()
    elif window is not None:
        window.extend(window_steps)
    if terminated or truncated:
        done_info = {"terminated": terminated, "truncated": truncated, **info}
    return obs, hidden, done_info, len(rewards), float(sum(rewards)), losses, info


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
        ep_return, ep_len, losses_sum, updates = 0.0, 0, np.zeros(6), 0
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
                    "entropy": losses_sum[2] / updates, "depth_loss": losses_sum[3] / updates,
                    "mover_loss": losses_sum[4] / updates,
                    "mover_columns_loss": losses_sum[5] / updates,
                    "learning_rate": lr, "seconds": time.perf_counter() - t0,
                }
                queue.put(("episode", rank, stats))
                level = _episode_level(counters, hp, rng)
                set_env_level(env, level)
                obs, info = env.reset()
                hidden = local.initial_state()
                ep_return, ep_len, losses_sum, updates = 0.0, 0, np.zeros(6), 0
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
