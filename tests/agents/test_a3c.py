"""GRU-A3C / A3C: shared Adam, gradients, returns, hidden state, persistence, crashes, resume, zoo."""

from __future__ import annotations

import functools
import json
import math
import multiprocessing as mp
import signal
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces

import navzoo.envs  # noqa: F401  (registers the ids)
from navzoo.agents.a3c import worker as a3c_worker
from navzoo.agents.a3c.agent import A3C, GRUA3C, WorkerError
from navzoo.agents.a3c.model import ActorCritic, BoxBeta, observation_layout, to_tensor
from navzoo.agents.a3c.returns import bootstrap_value, gae_advantages, n_step_returns
from navzoo.agents.a3c.shared_adam import SharedAdam
from navzoo.agents.a3c.worker import (
    exploration_log_std_at,
    learning_rate_at,
    log_std_boost_at,
    run_update,
    scale_action,
    value_loss_sum,
)
from navzoo.callbacks.curriculum import CurriculumCallback, LevelCurriculum
from navzoo.zoo.trainers.a3c import build_a3c_agent

from ..zoo_helpers import navzoo
from .a3c_helpers import CountingEnv, RecordingOptimizer, TargetActionEnv, counting_env, failing_env

HP = {"n_steps": 5, "gamma": 0.9, "entropy_coef": 0.01, "value_coef": 0.5, "max_grad_norm": 1e9, "seed": 0}


def test_shared_adam_matches_torch_adam():
    torch.manual_seed(0)
    a, b = torch.nn.Linear(4, 3), torch.nn.Linear(4, 3)
    b.load_state_dict(a.state_dict())
    ours, theirs = SharedAdam(a.parameters(), lr=1e-2), torch.optim.Adam(b.parameters(), lr=1e-2)
    for step in range(20):
        x = torch.randn(8, 4, generator=torch.Generator().manual_seed(step))
        for model, opt in ((a, ours), (b, theirs)):
            opt.zero_grad()
            model(x).pow(2).sum().backward()
            opt.step()
    for p, q in zip(a.parameters(), b.parameters()):
        torch.testing.assert_close(p, q, rtol=0, atol=1e-7)
    state = ours.state[next(a.parameters())]
    assert all(v.is_shared() for v in state.values()) and float(state["step"]) == 20.0


def test_shared_adam_round_trips_its_state_in_place():
    model = torch.nn.Linear(2, 2)
    opt = SharedAdam(model.parameters(), lr=1e-3)
    model(torch.ones(1, 2)).sum().backward()
    opt.step()
    saved = opt.state_dict()
    other = SharedAdam(torch.nn.Linear(2, 2).parameters(), lr=1e-3)
    other.load_state_dict(saved)
    p = next(iter(other.state))
    assert other.state[p]["exp_avg"].is_shared() and float(other.state[p]["step"]) == 1.0
    with pytest.raises(ValueError, match="lr"):
        SharedAdam(model.parameters(), lr=0.0)


def test_n_step_returns_by_hand():
    np.testing.assert_allclose(n_step_returns([1.0, 2.0, 3.0], 10.0, 0.5), [1 + 1 + 0.75 + 1.25, 2 + 1.5 + 2.5, 3 + 5])
    np.testing.assert_allclose(n_step_returns([1.0, 1.0], 0.0, 1.0), [2.0, 1.0])
    assert bootstrap_value(terminated=True, last_value=7.0) == 0.0
    assert bootstrap_value(terminated=False, last_value=7.0) == 7.0  # truncation or the n-step boundary
    with pytest.raises(ValueError, match="gamma"):
        n_step_returns([1.0], 0.0, 1.5)


def _rollout_values(model, env_factory, rewards, terminated):
    """V(s_t) along a CountingEnv rollout from its start and the bootstrap value after it."""
    env = env_factory()
    obs, _ = env.reset()
    h = model.initial_state()
    values, observations = [], [obs]
    for _ in rewards:
        with torch.no_grad():
            v = model(None, torch.as_tensor(obs)[None], h)
        values.append(float(v[2][0]))
        obs = env.step(np.zeros(1))[0]
        observations.append(obs)
    with torch.no_grad():
        last = 0.0 if terminated else float(model(None, torch.as_tensor(obs)[None], h)[2][0])
    return np.array(values), last


def _value_loss(model, env_factory, rewards, terminated):
    """0.5 sum (R_t - V(s_t))^2 computed by hand for a CountingEnv rollout from its start."""
    values, last = _rollout_values(model, env_factory, rewards, terminated)
    returns = n_step_returns(rewards, last, HP["gamma"])
    return 0.5 * float(((returns - values) ** 2).sum())


@pytest.mark.parametrize("kwargs, terminated", [({"terminate_at": 3}, True),
                                                ({"terminate_at": None, "truncate_at": 3}, False)])
def test_rollout_bootstraps_only_on_truncation(kwargs, terminated):
    env_factory = functools.partial(CountingEnv, **kwargs)
    torch.manual_seed(0)
    shared = ActorCritic(env_factory().observation_space, env_factory().action_space, recurrent=False)
    local = ActorCritic(env_factory().observation_space, env_factory().action_space, recurrent=False)
    env = env_factory()
    obs, _ = env.reset()
    _, _, done, n, reward, losses, _ = run_update(local, shared, RecordingOptimizer(shared.parameters()), env, obs,
                                               local.initial_state(), HP)
    assert n == 3 and reward == 3.0 and done["terminated"] is terminated and done["truncated"] is not terminated
    assert losses[1] == pytest.approx(_value_loss(shared, env_factory, [1.0, 1.0, 1.0], terminated), rel=1e-5)
    scaled = {**HP, "reward_scale": 0.5}
    obs, _ = env.reset()
    *_, losses, _ = run_update(local, shared, RecordingOptimizer(shared.parameters()), env, obs, local.initial_state(),
                            scaled)
    assert losses[1] == pytest.approx(_value_loss(shared, env_factory, [0.5, 0.5, 0.5], terminated), rel=1e-5)


def test_gae_advantages_by_hand():
    rewards, values, boot, gamma = [1.0, 0.5, -2.0], [0.3, 0.1, 0.7], 0.4, 0.9
    deltas = [1.0 + 0.9 * 0.1 - 0.3, 0.5 + 0.9 * 0.7 - 0.1, -2.0 + 0.9 * 0.4 - 0.7]
    np.testing.assert_allclose(gae_advantages(rewards, values, boot, gamma, 0.0), deltas)  # one-step TD errors
    np.testing.assert_allclose(gae_advantages(rewards, values, boot, gamma, 0.5),
                               [deltas[0] + 0.45 * deltas[1] + 0.45 ** 2 * deltas[2], deltas[1] + 0.45 * deltas[2],
                                deltas[2]])
    np.testing.assert_allclose(gae_advantages(rewards, values, boot, gamma, 1.0),
                               n_step_returns(rewards, boot, gamma) - np.array(values))  # lambda 1: plain n-step
    with pytest.raises(ValueError, match="gae_lambda"):
        gae_advantages(rewards, values, boot, gamma, 1.5)
    with pytest.raises(ValueError, match="values"):
        gae_advantages(rewards, values[:2], boot, gamma, 0.5)


def test_value_loss_kinds():
    values, returns = torch.zeros(3), torch.tensor([0.5, -3.0, 10.0])
    assert float(value_loss_sum(values, returns, "mse")) == pytest.approx(0.5 * (0.25 + 9 + 100))
    assert float(value_loss_sum(values, returns, "huber")) == pytest.approx(0.5 * 0.25 + 2.5 + 9.5)  # linear past 1
    with pytest.raises(ValueError, match="value_loss='l1'"):
        value_loss_sum(values, returns, "l1")


@pytest.mark.parametrize("lam", [0.0, 0.5])
def test_rollout_with_gae_and_huber_trains_the_critic_on_td_lambda_targets(lam):
    env_factory = functools.partial(CountingEnv, terminate_at=None, truncate_at=3)
    torch.manual_seed(0)
    shared = ActorCritic(env_factory().observation_space, env_factory().action_space, recurrent=False)
    local = ActorCritic(env_factory().observation_space, env_factory().action_space, recurrent=False)
    env = env_factory()
    obs, _ = env.reset()
    rewards = [20.0, 20.0, 20.0]  # reward_scale 20: errors past the Huber knee
    hp = {**HP, "reward_scale": 20.0, "gae_lambda": lam, "value_loss": "huber"}
    *_, losses, _ = run_update(local, shared, RecordingOptimizer(shared.parameters()), env, obs,
                               local.initial_state(), hp)
    values, last = _rollout_values(shared, env_factory, rewards, terminated=False)
    targets = gae_advantages(rewards, values, last, HP["gamma"], lam) + values
    expected = float(torch.nn.functional.smooth_l1_loss(torch.as_tensor(values), torch.as_tensor(targets),
                                                        reduction="sum"))
    assert np.abs(targets - values).min() > 1.0 and losses[1] == pytest.approx(expected, rel=1e-5)


def test_local_gradients_do_not_accumulate():
    env_factory = functools.partial(CountingEnv, terminate_at=None)
    shared = ActorCritic(env_factory().observation_space, env_factory().action_space, recurrent=True, hidden_size=8)
    local = ActorCritic(env_factory().observation_space, env_factory().action_space, recurrent=True, hidden_size=8)
    opt = RecordingOptimizer(shared.parameters())
    for _ in range(2):  # the same rollout twice (same start, same sampling seed, weights unchanged)
        env = env_factory()
        obs, _ = env.reset()
        torch.manual_seed(123)
        run_update(local, shared, opt, env, obs, local.initial_state(), HP)
        assert all(p.grad is None for p in local.parameters())
        assert all(p.grad is None for p in shared.parameters())
    for g1, g2 in zip(*opt.grads):
        torch.testing.assert_close(g1, g2)  # accumulation would make the second twice the first


def test_model_fits_box_image_and_dict_spaces():
    act = spaces.Box(-1, 1, (2,), np.float32)
    quad = gym.make("QuadDepthAvoid-v1").observation_space
    for space in (spaces.Box(-1, 1, (5,), np.float32), spaces.Box(0, 255, (1, 84, 84), np.uint8), quad):
        model = ActorCritic(space, act)
        obs = space.sample()
        image, vector = to_tensor(model.layout, obs, batched=False)
        mean, log_std, value, h = model(image, vector, model.initial_state())
        assert mean.shape == (1, 2) and value.shape == (1,) and h.shape == (1, 256)
    assert observation_layout(quad).image_is_uint8
    with pytest.raises(ValueError, match="Dict"):
        ActorCritic(spaces.Dict({"a": spaces.Box(0, 1, (2,)), "b": spaces.Box(0, 1, (3,))}), act)
    with pytest.raises(ValueError, match="action space"):
        ActorCritic(spaces.Box(-1, 1, (3,)), spaces.Discrete(2))


def test_separate_critic_has_its_own_trunk_and_state():
    space, act = spaces.Dict({"depth": spaces.Box(0, 255, (1, 84, 84), np.uint8),
                              "state": spaces.Box(-1, 1, (5,), np.float32)}), spaces.Box(-1, 1, (2,), np.float32)
    torch.manual_seed(0)
    model = ActorCritic(space, act, hidden_size=32, separate_critic=True)
    assert model.state_size == 64 and model.initial_state(3).shape == (3, 64)
    image, vector = to_tensor(model.layout, space.sample(), batched=False)
    mean, _, value, h = model(image, vector, model.initial_state())
    assert h.shape == (1, 64) and not torch.equal(h[:, :32], h[:, 32:])
    value.sum().backward()  # the value loss must not reach the actor's trunk or head
    actor = [p for n, p in model.named_parameters() if not n.startswith(("critic_", "value"))]
    critic = [p for n, p in model.named_parameters() if n.startswith(("critic_", "value"))]
    assert all(p.grad is None for p in actor) and all(p.grad is not None for p in critic)
    model.zero_grad(set_to_none=True)
    mean.sum().backward()
    assert all(p.grad is None for p in critic)
    shared = ActorCritic(space, act, hidden_size=32)
    assert [n for n, _ in shared.named_parameters()] == [n for n, _ in model.named_parameters()
                                                        if not n.startswith("critic_")]
    with pytest.raises(ValueError, match="width 32"):
        model(image, vector, shared.initial_state())


def test_separate_critic_agent_round_trips(tmp_path):
    agent = GRUA3C(functools.partial(counting_env), hidden_size=16, separate_critic=True)
    obs = np.array([0.3], dtype=np.float32)
    a, h = agent.predict(obs)
    assert h.shape == (1, 32)
    agent.save(tmp_path / "m.pt")
    other = GRUA3C.load(tmp_path / "m.pt", env=functools.partial(counting_env))
    assert other.model.separate_critic
    np.testing.assert_array_equal(other.predict(obs, state=h)[0], agent.predict(obs, state=h)[0])


def test_layer_norm_bounds_each_branch_and_round_trips(tmp_path):
    space, act = spaces.Dict({"depth": spaces.Box(0, 255, (1, 84, 84), np.uint8),
                              "state": spaces.Box(-1, 1, (5,), np.float32)}), spaces.Box(-1, 1, (2,), np.float32)
    torch.manual_seed(0)
    plain, normed = ActorCritic(space, act, hidden_size=16), ActorCritic(space, act, hidden_size=16, layer_norm=True)
    # the default keeps its parameter names, so earlier checkpoints load
    assert [n for n, _ in plain.named_parameters()] == [n for n, _ in normed.named_parameters()
                                                        if n not in ("conv.6.weight", "conv.6.bias", "dense.1.weight",
                                                                     "dense.1.bias")]
    samples = [space.sample() for _ in range(4)]
    image, vector = to_tensor(normed.layout, {k: np.stack([o[k] for o in samples]) for k in space.spaces},
                              batched=True)
    with torch.no_grad():
        before, plain_before = (normed.conv(image), normed.dense(vector)), plain.conv(image)
        for layer in (normed.conv[4], normed.dense[0], plain.conv[4]):  # a feature blow-up of 100x
            layer.weight.mul_(100.0)
            layer.bias.mul_(100.0)
        after = normed.conv(image), normed.dense(vector)
        pre = normed.conv[:-1](image)  # the normalised pre-activation: mean 0, std 1 per frame
    for b, a in zip(before, after):  # the branch output did not grow (LayerNorm's eps aside)
        assert 0.95 < float(a.norm() / b.norm()) < 1.05 and float(torch.nn.functional.cosine_similarity(
            a.flatten(), b.flatten(), dim=0)) > 0.99
    torch.testing.assert_close(pre.mean(1), torch.zeros(4), atol=1e-4, rtol=0)
    torch.testing.assert_close(pre.std(1, unbiased=False), torch.ones(4), atol=1e-3, rtol=0)
    with torch.no_grad():
        assert plain.conv(image).norm() > 50 * plain_before.norm()  # without the norm it does grow
    agent = GRUA3C("QuadDepthAvoid-v1", hidden_size=16, layer_norm=True, seed=1)
    obs, _ = gym.make("QuadDepthAvoid-v1").reset(seed=0)
    agent.save(tmp_path / "m.pt")
    other = GRUA3C.load(tmp_path / "m.pt")
    assert other.model.layer_norm and other.model_kwargs["layer_norm"]
    np.testing.assert_array_equal(other.predict(obs)[0], agent.predict(obs)[0])


def test_a3c_encoder_keeps_the_nine_by_nine_grid_and_round_trips(tmp_path):
    space, act = spaces.Dict({"depth": spaces.Box(0, 255, (4, 84, 84), np.uint8),
                              "state": spaces.Box(-1, 1, (5,), np.float32)}), spaces.Box(-1, 1, (2,), np.float32)
    torch.manual_seed(0)
    default, a3c = (ActorCritic(space, act, hidden_size=16, layer_norm=True, encoder=e) for e in ("conv3", "a3c"))
    # the default is the 3-conv encoder on a 4 x 4 grid; a3c: two convs (9 x 9 x 32) and a dense 256
    assert [type(m).__name__ for m in default.conv] == ["Conv2d", "ReLU", "Conv2d", "ReLU", "Conv2d", "Flatten",
                                                        "LayerNorm", "ReLU"]
    assert default.conv[6].normalized_shape == (4 * 4 * 32,)
    assert [type(m).__name__ for m in a3c.conv] == ["Conv2d", "ReLU", "Conv2d", "ReLU", "Flatten", "Linear",
                                                    "LayerNorm", "ReLU"]
    assert (a3c.conv[5].in_features, a3c.conv[5].out_features) == (9 * 9 * 32, 256)
    assert a3c.core.input_size == 256 + 64 and default.core.input_size == 512 + 64
    image, vector = to_tensor(a3c.layout, space.sample(), batched=False)
    with torch.no_grad():
        features = a3c.conv(image)
        mean, log_std, value, hidden = a3c(image, vector, torch.zeros(1, 16))
    assert features.shape == (1, 256) and bool((features >= 0).all())
    assert mean.shape == (1, 2) and value.shape == (1,) and hidden.shape == (1, 16)
    plain = ActorCritic(space, act, hidden_size=16, encoder="a3c")  # without the norm: Linear, then ReLU
    assert [type(m).__name__ for m in plain.conv][-2:] == ["Linear", "ReLU"]
    with pytest.raises(ValueError, match="encoder='vgg'"):
        ActorCritic(space, act, encoder="vgg")
    agent = GRUA3C("QuadDepthAvoid-v1", hidden_size=16, layer_norm=True, encoder="a3c", seed=1)
    obs, _ = gym.make("QuadDepthAvoid-v1").reset(seed=0)
    agent.save(tmp_path / "m.pt")
    other = GRUA3C.load(tmp_path / "m.pt")
    assert other.model.encoder == "a3c" and other.model_kwargs["encoder"] == "a3c"
    np.testing.assert_array_equal(other.predict(obs)[0], agent.predict(obs)[0])


def test_box_beta_density_moments_and_entropy():
    dist = BoxBeta(torch.tensor([2.0]), torch.tensor([3.0]))
    # by hand: Beta(2, 3) pdf at u = 0.25 is u (1 - u)^2 / B(2, 3) = 0.25 * 0.5625 * 12; x = 2u - 1 halves it
    assert float(dist.log_prob(torch.tensor([-0.5])).exp()) == pytest.approx(0.25 * 0.5625 * 12 / 2, rel=1e-5)
    xs = torch.linspace(-1 + 1e-5, 1 - 1e-5, 200_001)
    assert float(torch.trapz(dist.log_prob(xs).exp(), xs)) == pytest.approx(1.0, abs=1e-4)
    assert float(dist.mean) == pytest.approx(2 * 2 / 5 - 1)
    assert float(dist.stddev) == pytest.approx(2 * np.sqrt(6 / (25 * 6)))
    torch.manual_seed(0)
    samples = torch.stack([dist.sample() for _ in range(20_000)])
    assert samples.abs().max() < 1.0
    assert float(samples.mean()) == pytest.approx(-0.2, abs=0.01)
    assert float(dist.entropy()) == pytest.approx(float(-dist.log_prob(samples).mean()), abs=0.02)


def test_beta_policy_stays_in_the_box_and_learns_an_action_near_the_bound(tmp_path):
    space, act = spaces.Box(-1, 1, (3,), np.float32), spaces.Box(-1, 1, (2,), np.float32)
    model = ActorCritic(space, act, recurrent=False, distribution="beta")
    alpha, beta, _, _ = model(None, torch.zeros(1, 3), model.initial_state())
    torch.testing.assert_close(alpha, torch.full((1, 2), 1.1), atol=1e-3, rtol=0)  # std 0.56 on [-1, 1]
    torch.testing.assert_close(beta, torch.full((1, 2), 1.1), atol=1e-3, rtol=0)
    assert not hasattr(model, "log_std")
    with torch.no_grad():
        model.concentration.weight.fill_(-100.0)
        alpha, beta, _, _ = model(None, torch.ones(4, 3), model.initial_state(4))
    assert alpha.min() >= 1.0 and beta.min() >= 1.0  # unimodal, finite density at the bounds
    action = model.deterministic_action(alpha, beta)
    assert action.abs().max() <= 1.0
    with pytest.raises(ValueError, match="distribution='cauchy'"):
        ActorCritic(space, act, distribution="cauchy")
    with pytest.raises(ValueError, match="distribution='cauchy'"):
        GRUA3C(functools.partial(TargetActionEnv), distribution="cauchy")
    # the policy gradient through the Beta moves the deterministic action to a target near the bound
    torch.manual_seed(0)
    env = TargetActionEnv(0.9)
    shared = ActorCritic(env.observation_space, env.action_space, recurrent=False, hidden_size=16,
                         distribution="beta")
    local = ActorCritic(env.observation_space, env.action_space, recurrent=False, hidden_size=16,
                        distribution="beta")
    opt = torch.optim.Adam(shared.parameters(), lr=3e-3)
    hp = {**HP, "entropy_coef": 0.0}
    for _ in range(600):
        obs, _ = env.reset()
        run_update(local, shared, opt, env, obs, local.initial_state(), hp)
    with torch.no_grad():
        alpha, beta, _, _ = shared(None, torch.zeros(1, 1), shared.initial_state())
    assert float(shared.deterministic_action(alpha, beta)) > 0.6 and float(alpha) > float(beta)
    agent = GRUA3C(functools.partial(TargetActionEnv), hidden_size=16, distribution="beta")
    a, _ = agent.predict(np.zeros(1, np.float32))
    agent.save(tmp_path / "beta.pt")
    other = GRUA3C.load(tmp_path / "beta.pt", env=functools.partial(TargetActionEnv))
    assert other.model.distribution == "beta"
    np.testing.assert_array_equal(other.predict(np.zeros(1, np.float32))[0], a)
    sampled = np.stack([agent.predict(np.zeros(1, np.float32), deterministic=False)[0] for _ in range(50)])
    assert np.abs(sampled).max() <= 1.0 and sampled.std() > 0.1


def test_running_vector_statistics_match_numpy():
    space, act = spaces.Box(-10, 10, (3,), np.float32), spaces.Box(-1, 1, (1,), np.float32)
    model = ActorCritic(space, act, hidden_size=8, normalize_vector=True)
    rng = np.random.default_rng(0)
    batches = [rng.normal([1.0, -2.0, 0.0], [0.1, 3.0, 1.0], size=(n, 3)) for n in (5, 1, 40, 7)]
    for b in batches:
        model.update_vector_stats(torch.as_tensor(b))
    x = np.concatenate(batches)
    np.testing.assert_allclose(model.vector_mean.numpy(), x.mean(0), rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(model.vector_var.numpy(), x.var(0), rtol=1e-3)
    assert float(model.vector_count) == pytest.approx(len(x), abs=1e-3)
    v = torch.as_tensor(x[:4], dtype=torch.float32)
    expected = np.clip((x[:4] - x.mean(0)) / np.sqrt(x.var(0)), -10, 10)
    np.testing.assert_allclose(model.normalized_vector(v).numpy(), expected, rtol=1e-3, atol=1e-3)
    assert float(model.normalized_vector(torch.tensor([[1e6, 0.0, 0.0]]))[0, 0]) == pytest.approx(10.0)
    plain = ActorCritic(space, act, hidden_size=8)
    plain.load_state_dict({k: t for k, t in model.state_dict().items() if not k.startswith("vector_")})
    out, ref = model(None, v, model.initial_state(4)), plain(None, model.normalized_vector(v), plain.initial_state(4))
    for a, b in zip(out, ref):  # the trunk sees the standardised vector
        torch.testing.assert_close(a, b)
    with pytest.raises(ValueError, match="normalize_vector=True"):
        plain.update_vector_stats(v)
    with pytest.raises(ValueError, match="vector part"):
        ActorCritic(spaces.Box(0, 255, (1, 84, 84), np.uint8), act, normalize_vector=True)


def test_rollout_updates_the_shared_vector_statistics_and_persists_them(tmp_path):
    env_factory = functools.partial(CountingEnv, terminate_at=None, truncate_at=50)
    env = env_factory()
    shared = ActorCritic(env.observation_space, env.action_space, hidden_size=8, normalize_vector=True)
    local = ActorCritic(env.observation_space, env.action_space, hidden_size=8, normalize_vector=True)
    obs, _ = env.reset()
    obs, *_ = run_update(local, shared, RecordingOptimizer(shared.parameters()), env, obs, local.initial_state(), HP)
    # the 5 observations seen were 0.0, 0.1, ..., 0.4
    assert float(shared.vector_count) == pytest.approx(5.0, abs=1e-3)
    assert float(shared.vector_mean[0]) == pytest.approx(0.2, abs=1e-4)
    assert float(local.vector_count) == pytest.approx(1e-4)  # the local copy gets them at the next pull
    run_update(local, shared, RecordingOptimizer(shared.parameters()), env, obs, local.initial_state(), HP)
    assert float(shared.vector_count) == pytest.approx(10.0, abs=1e-3)
    assert float(shared.vector_mean[0]) == pytest.approx(0.45, abs=1e-4)
    agent = GRUA3C(env_factory, hidden_size=8, normalize_vector=True)
    agent.model.update_vector_stats(torch.tensor([[3.0], [5.0]]))
    agent.save(tmp_path / "m.pt")
    other = GRUA3C.load(tmp_path / "m.pt", env=env_factory)
    assert float(other.model.vector_mean[0]) == pytest.approx(4.0, abs=1e-3)
    probe = np.array([4.5], dtype=np.float32)
    np.testing.assert_array_equal(other.predict(probe)[0], agent.predict(probe)[0])


def test_gru_state_resets_at_episode_start_and_a3c_has_none():
    agent = GRUA3C(functools.partial(counting_env), hidden_size=16)
    obs = np.array([[0.3], [0.3]], dtype=np.float32)
    fresh, _ = agent.predict(obs)
    _, state = agent.predict(obs, state=np.ones((2, 16), dtype=np.float32))
    carried, _ = agent.predict(obs, state=state)
    reset, _ = agent.predict(obs, state=state, episode_start=np.array([True, False]))
    np.testing.assert_array_equal(reset[0], fresh[0])
    np.testing.assert_array_equal(reset[1], carried[1])
    dense = A3C(functools.partial(counting_env), hidden_size=16)
    assert not dense.model.recurrent
    a1, _ = dense.predict(obs[0], state=np.ones((1, 16), dtype=np.float32))
    np.testing.assert_array_equal(a1, dense.predict(obs[0])[0])


def test_actions_are_scaled_to_the_box():
    box = spaces.Box(-2.0, 2.0, (1,), np.float32)
    assert scale_action(box, torch.tensor([0.5])) == pytest.approx([1.0])
    assert scale_action(box, torch.tensor([3.0])) == pytest.approx([2.0])


def test_save_load_round_trip_gives_identical_actions(tmp_path):
    agent = GRUA3C("QuadDepthAvoid-v1", hidden_size=32, seed=3)
    env = gym.make("QuadDepthAvoid-v1")
    obs, _ = env.reset(seed=0)
    a, h = agent.predict(obs)
    a2, _ = agent.predict(obs, state=h)
    agent.save(tmp_path / "m.pt")
    other = GRUA3C.load(tmp_path / "m.pt")
    b, hb = other.predict(obs)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a2, other.predict(obs, state=hb)[0])
    assert other.model_kwargs == agent.model_kwargs
    agent.save(tmp_path / "light.pt", include_optimizer=False)
    np.testing.assert_array_equal(GRUA3C.load(tmp_path / "light.pt").predict(obs)[0], a)
    assert (tmp_path / "light.pt").stat().st_size < (tmp_path / "m.pt").stat().st_size / 2


def test_learns_counts_and_curriculum_promotes(tmp_path):
    curriculum = LevelCurriculum(levels=(1, 2, 3), promote=0.5, window=5)
    agent = GRUA3C(functools.partial(counting_env), n_workers=2, hidden_size=8, curriculum=curriculum,
                   eval_milestones=[10, 20], eval_episodes=2, normalize_vector=True)
    agent.learn(total_episodes=20, log_dir=tmp_path, progress_bar=False)
    assert agent.num_episodes >= 20 and agent.num_timesteps >= 20 * 3
    # the workers' in-place updates of the shared running statistics reach the trainer's model
    # (every step observed 0.0, 0.1 or 0.2)
    assert float(agent.model.vector_count) >= 0.9 * agent.num_timesteps
    assert float(agent.model.vector_mean[0]) == pytest.approx(0.1, abs=0.02)
    assert agent.level == 3 and curriculum.level == 3  # every episode succeeds: promoted twice
    assert [e["milestone"] for e in agent.evaluations] == [10, 20]
    assert json.loads((tmp_path / "evaluations.json").read_text())[0]["success_rate"] == 1.0
    assert any((tmp_path / "tb").iterdir()) and (tmp_path / "checkpoint.pt").is_file()
    assert mp.active_children() == []
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    events = EventAccumulator(str(tmp_path / "tb"))
    events.Reload()
    levels = [e.value for e in events.Scalars("curriculum/level")]
    assert levels[0] == 1 and levels[-1] == 3 and levels == sorted(levels)
    assert all(e.value == 1.0 for e in events.Scalars("curriculum/top_level_success_rate"))
    assert all(e.value == 1.0 for e in events.Scalars("curriculum/window_success_rate"))
    tags = set(events.Tags()["scalars"])
    assert {"rollout/success_rate", "time/SPS", "train/policy_loss", "eval/success_rate"} <= tags


def test_resume_continues_from_the_checkpoint(tmp_path):
    agent = GRUA3C(functools.partial(counting_env), n_workers=1, hidden_size=8)
    agent.learn(total_episodes=10, log_dir=tmp_path, progress_bar=False)
    first = agent.num_episodes
    resumed = GRUA3C(functools.partial(counting_env), n_workers=1, hidden_size=8)
    resumed.learn(total_episodes=first + 10, log_dir=tmp_path, progress_bar=False, resume=True)
    assert resumed.num_episodes >= first + 10 and resumed.sessions == 2
    done = GRUA3C(functools.partial(counting_env), n_workers=1, hidden_size=8)
    done.learn(total_episodes=first, log_dir=tmp_path, progress_bar=False, resume=True)  # already there
    assert done.num_episodes == resumed.num_episodes


def test_a_failing_worker_stops_the_run_with_its_traceback():
    agent = GRUA3C(failing_env, n_workers=2, hidden_size=8)
    t0 = time.perf_counter()
    with pytest.raises(WorkerError, match="injected failure after 20 steps"):
        agent.learn(total_episodes=10_000, progress_bar=False)
    assert time.perf_counter() - t0 < 60
    assert mp.active_children() == []


def start_training(log_dir, n_workers: int) -> subprocess.Popen:
    """A long CountingEnv training in a subprocess, returned once its first checkpoint exists."""
    code = ("import functools, sys; sys.path.insert(0, '.');"
            "from navzoo.agents.a3c import GRUA3C; from tests.agents.a3c_helpers import counting_env;"
            f"GRUA3C(functools.partial(counting_env), n_workers={n_workers}, hidden_size=8, checkpoint_every=1).learn("
            f"total_episodes=10**7, log_dir={str(log_dir)!r}, progress_bar=False)")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while not (log_dir / "checkpoint.pt").exists() and time.time() < deadline:  # training has begun
        time.sleep(0.2)
    return proc


def test_ctrl_c_writes_a_checkpoint_and_exits(tmp_path):
    proc = start_training(tmp_path, n_workers=1)
    time.sleep(1.0)  # mid-training: TensorBoard writes and a checkpoint every episode
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode != 0 and f"KeyboardInterrupt: signal {int(signal.SIGINT)}" in err
    payload = torch.load(tmp_path / "checkpoint.pt", weights_only=True)
    assert payload["num_episodes"] > 0


@pytest.mark.parametrize("kwargs", [{"n_workers": 0}, {"n_steps": 0}, {"gamma": 2.0}, {"max_grad_norm": 0.0},
                                    {"reward_scale": 0.0}, {"gae_lambda": 1.5}, {"value_loss": "l1"},
                                    {"lr_final": -1e-5}, {"learning_rate": 1e-4, "lr_final": 2e-4}])
def test_bad_hyper_parameters_raise(kwargs):
    with pytest.raises(ValueError):
        GRUA3C(functools.partial(counting_env), **kwargs)


def test_learning_rate_schedules():
    hp = {"learning_rate": 2e-4, "lr_schedule": "linear", "budget": ("episodes", 100)}
    assert learning_rate_at(hp, 0, 0) == pytest.approx(2e-4)
    assert learning_rate_at(hp, 25, 10**6) == pytest.approx(1.5e-4)  # episodes budget: steps ignored
    assert learning_rate_at(hp, 150, 0) == 0.0
    by_steps = {**hp, "budget": ("steps", 1000)}
    assert learning_rate_at(by_steps, 10**6, 500) == pytest.approx(1e-4)
    assert learning_rate_at({**hp, "lr_schedule": "constant"}, 99, 0) == pytest.approx(2e-4)
    floored = {**hp, "lr_final": 1e-4}
    assert learning_rate_at(floored, 0, 0) == pytest.approx(2e-4)
    assert learning_rate_at(floored, 50, 0) == pytest.approx(1.5e-4)
    assert learning_rate_at(floored, 150, 0) == pytest.approx(1e-4)  # held at the floor past the budget
    with pytest.raises(ValueError, match="lr_schedule"):
        learning_rate_at({**hp, "lr_schedule": "cosine"}, 0, 0)
    with pytest.raises(ValueError, match="lr_schedule"):
        GRUA3C(functools.partial(counting_env), lr_schedule="cosine")


@pytest.mark.parametrize("schedule", ["constant", "linear"])
def test_workers_apply_the_learning_rate_schedule(tmp_path, schedule):
    agent = GRUA3C(functools.partial(counting_env), n_workers=1, hidden_size=8, learning_rate=1e-3,
                   lr_schedule=schedule)
    rates = []
    agent.learn(total_episodes=30, progress_bar=False, callback=lambda stats: rates.append(stats["learning_rate"]))
    assert len(rates) >= 30
    if schedule == "constant":
        assert rates == [pytest.approx(1e-3)] * len(rates)
    else:  # 1e-3 (1 - episodes / 30) at the last update of each episode
        assert rates[0] == pytest.approx(1e-3, rel=0.1) and rates[-1] < 1e-4
        assert all(a >= b for a, b in zip(rates, rates[1:]))
    agent.save(tmp_path / "m.pt")
    assert GRUA3C.load(tmp_path / "m.pt", env=functools.partial(counting_env)).hp["lr_schedule"] == schedule


def test_learn_needs_one_budget():
    agent = GRUA3C(functools.partial(counting_env), hidden_size=8)
    with pytest.raises(ValueError, match="exactly one"):
        agent.learn()


def test_level_curriculum_rules():
    c = LevelCurriculum(levels=(1, 2, 3), promote=0.6, demote=0.2, window=5)
    assert [c.record(True, 1) for _ in range(4)] == [None] * 4
    assert c.record(False, 1) == 2  # 4 / 5 >= 0.6
    assert c.record(True, 1) is None and len(c.history) == 0  # an old-level episode does not count
    assert [c.record(False, 2) for _ in range(5)][-1] == 1  # 0 / 5 < 0.2: demoted
    for bad in ({"promote": 0.0}, {"demote": 0.9, "promote": 0.5}, {"window": 0}, {"levels": ()}, {"start": 7}):
        with pytest.raises(ValueError):
            LevelCurriculum(**bad)


def test_rehearsal_plays_the_top_level_at_the_given_rate():
    rng = np.random.default_rng(0)
    c = LevelCurriculum(levels=(1, 2, 3), promote=0.6, window=5, rehearse=0.25)
    levels = np.array([c.episode_level(rng) for _ in range(4000)])
    assert set(levels) == {1, 3} and abs(np.mean(levels == 3) - 0.25) < 0.03
    assert c.record(True, 3) is None and len(c.history) == 0  # a rehearsal episode is not in the window
    c.level = 3
    assert {c.episode_level(rng) for _ in range(100)} == {3}
    assert {LevelCurriculum(levels=(1, 2)).episode_level(rng) for _ in range(100)} == {1}  # off by default
    for bad in (-0.1, 1.0):
        with pytest.raises(ValueError, match="rehearse"):
            LevelCurriculum(rehearse=bad)


def test_a3c_workers_rehearse_the_top_level(tmp_path):
    seen = []
    curriculum = LevelCurriculum(levels=(1, 2, 3), promote=1.0, window=1000, rehearse=0.5)
    agent = GRUA3C(functools.partial(counting_env), n_workers=2, hidden_size=8, curriculum=curriculum)
    agent.learn(total_episodes=60, callback=lambda stats: seen.append(stats["level"]), progress_bar=False)
    assert set(seen) == {1, 3} and 0.25 < seen.count(3) / len(seen) < 0.75
    assert agent.level == 1 and len(curriculum.history) == seen.count(1)  # the window saw level-1 episodes only
    agent.save(tmp_path / "m.pt")
    assert GRUA3C.load(tmp_path / "m.pt", env=functools.partial(counting_env)).curriculum.rehearse == 0.5


def test_sb3_curriculum_callback_sets_the_level():
    from stable_baselines3 import A2C
    from stable_baselines3.common.env_util import make_vec_env

    venv = make_vec_env(functools.partial(counting_env), n_envs=2)
    cb = CurriculumCallback(LevelCurriculum(levels=(1, 2), promote=1.0, window=4))
    A2C("MlpPolicy", venv, n_steps=5, seed=0).learn(100, callback=cb)
    assert cb.curriculum.level == 2 and venv.get_attr("level") == [2, 2]


def test_sb3_curriculum_callback_rehearses_per_env():
    from stable_baselines3 import A2C
    from stable_baselines3.common.env_util import make_vec_env

    venv = make_vec_env(functools.partial(counting_env), n_envs=2)
    levels = []

    class Recording(CurriculumCallback):
        def _on_step(self):
            levels.extend(self.training_env.get_attr("level"))
            return super()._on_step()

    cb = Recording(LevelCurriculum(levels=(1, 2, 3), promote=1.0, window=10_000, rehearse=0.5), seed=1)
    A2C("MlpPolicy", venv, n_steps=5, seed=0).learn(300, callback=cb)
    assert set(levels) == {1, 3} and 0.2 < levels.count(3) / len(levels) < 0.8 and cb.curriculum.level == 1


def test_zoo_trains_and_evaluates_an_a3c_run(tmp_path):
    overrides = [f"run_root={tmp_path}", "agent.total_episodes=6", "agent.model.n_workers=1",
                 "agent.model.hidden_size=16", "agent.evaluation.milestones=[3]", "agent.evaluation.episodes=1",
                 "callbacks.final_eval_episodes=2", "callbacks.progress_bar=false", "agent.model.weight_averaging=0.9"]
    out = navzoo("train", "experiment=quad/paper_gru_a3c_cl", *overrides)
    assert "final eval on level 1 of the training env over 2 episodes" in out.stdout  # not the evaluation level
    run = tmp_path / "quad" / "paper_gru_a3c_cl" / "0"
    assert (run / "final_model.pt").is_file() and json.loads((run / "eval.json").read_text())["episodes"] == 2
    assert json.loads((run / "evaluations.json").read_text())[0]["milestone"] == 3
    navzoo("evaluate", "--run", str(run), "--suite", "quad_levels_small", "--episodes", "1", "--workers", "0",
           "--out-dir", str(tmp_path / "results"))
    result = json.loads((tmp_path / "results" / "quad_levels_small" / "quad.paper_gru_a3c_cl__seed0.json").read_text())
    assert result["agent"]["kind"] == "a3c" and len(result["cells"]) == 4
    assert "averaged" in json.loads((run / "evaluations.json").read_text())[0]
    navzoo("evaluate", "--run", str(run), "--suite", "quad_levels_small", "--episodes", "1", "--workers", "0",
           "--out-dir", str(tmp_path / "results"), "--averaged")
    averaged = json.loads((tmp_path / "results" / "quad_levels_small" /
                           "quad.paper_gru_a3c_cl_averaged__seed0.json").read_text())
    assert averaged["agent"]["averaged"] is True and averaged["config_hash"] != result["config_hash"]
    bad = navzoo("evaluate", "--agent", "random", "--suite", "quad_levels_small", "--averaged", check=False)
    assert bad.returncode != 0 and "--averaged needs an A3C checkpoint" in bad.stderr


def test_run_config_builds_the_agent_it_describes():
    from hydra import compose, initialize_config_module

    with initialize_config_module(config_module="navzoo.zoo_configs", version_base="1.3"):
        cfg = compose(config_name="train", overrides=["experiment=quad/paper_gru_a3c_cl", "agent.model.hidden_size=16"])
    agent = build_a3c_agent(cfg)
    assert isinstance(agent, GRUA3C) and agent.model.recurrent and agent.n_workers == 2
    assert agent.curriculum.levels == [1, 2, 3, 4] and agent.curriculum.promote == 0.75 and agent.level == 1
    assert agent.eval_cfg["level"] == 4 and agent.eval_cfg["milestones"] == [1000, 2000, 3000, 4000, 5000]
    with initialize_config_module(config_module="navzoo.zoo_configs", version_base="1.3"):
        cfg = compose(config_name="train", overrides=["experiment=quad/paper_a3c", "agent.model.hidden_size=16"])
    plain = build_a3c_agent(cfg)
    assert isinstance(plain, A3C) and not plain.model.recurrent and plain.curriculum is None and plain.level == 4


def test_sb3_milestone_callback_evaluates_and_stops_at_the_episode_budget(tmp_path):
    from stable_baselines3 import A2C
    from stable_baselines3.common.env_util import make_vec_env

    from navzoo.callbacks.milestones import MilestoneEvalCallback

    venv = make_vec_env(functools.partial(counting_env), n_envs=2)
    cb = MilestoneEvalCallback(counting_env, {"terminate_at": 4}, milestones=[4, 8], episodes=2, total_episodes=10,
                               log_path=tmp_path / "evaluations.json")
    model = A2C("MlpPolicy", venv, n_steps=5, seed=0).learn(10_000, callback=cb)
    assert 10 <= cb.n_episodes <= 12 and model.num_timesteps < 100  # stopped by the episode budget
    assert [e["milestone"] for e in cb.evaluations] == [4, 8]
    assert cb.evaluations[0]["length"] == 4.0 and cb.evaluations[0]["success_rate"] == 1.0
    resumed = MilestoneEvalCallback(counting_env, {}, milestones=[4, 8, 12], log_path=tmp_path / "evaluations.json")
    assert resumed.n_episodes == cb.evaluations[-1]["at_episode"] and resumed._pending() == [12]


def test_policy_mean_stays_inside_the_action_box():
    model = ActorCritic(spaces.Box(-1, 1, (3,), np.float32), spaces.Box(-1, 1, (2,), np.float32), recurrent=False)
    with torch.no_grad():
        model.mean.weight.fill_(100.0)
        mean, *_ = model(None, torch.ones(4, 3), model.initial_state(4))
    assert mean.abs().max() <= 1.0 and mean.abs().min() > 0.99


@pytest.mark.parametrize("mean_reg", [0.0, 0.05])
def test_mean_reg_pulls_a_saturated_mean_back_into_the_box(mean_reg):
    """A saturated tanh mean (pre-activation 6: 1 - tanh^2 = 2.5e-5) barely moves under the
    policy gradient alone; the pre-activation penalty pulls it back by its own gradient."""
    env = CountingEnv(terminate_at=None, truncate_at=None)
    shared = ActorCritic(env.observation_space, env.action_space, recurrent=False, hidden_size=8)
    local = ActorCritic(env.observation_space, env.action_space, recurrent=False, hidden_size=8)
    with torch.no_grad():
        shared.mean.bias.fill_(6.0)
    opt = torch.optim.SGD(shared.parameters(), lr=0.01)
    obs, _ = env.reset()
    start = torch.as_tensor(obs)[None]

    def pre_activation():  # of the mean at the start observation
        with torch.no_grad():
            return float(shared.mean(shared.forward_features(None, start, shared.initial_state())[4])[0, 0])

    before = pre_activation()
    hidden = local.initial_state()
    torch.manual_seed(0)
    for _ in range(10):
        obs, hidden, *_ = run_update(local, shared, opt, env, obs, hidden, {**HP, "mean_reg": mean_reg})
    if mean_reg:
        # d/du of mean_reg u^2 = 0.6 at u = 6, summed over 5 steps: 3 per update on the bias alone
        assert before - pre_activation() > 0.2
    else:
        assert abs(before - pre_activation()) < 0.02  # only the trunk's drift under the value loss


def test_mean_reg_is_a_gaussian_option():
    with pytest.raises(ValueError, match="mean_reg=-1.0"):
        GRUA3C(functools.partial(counting_env), mean_reg=-1.0)
    with pytest.raises(ValueError, match="distribution='gaussian'"):
        GRUA3C(functools.partial(counting_env), mean_reg=1e-3, distribution="beta")
    assert GRUA3C(functools.partial(counting_env), mean_reg=1e-3).hp["mean_reg"] == 1e-3


def test_log_std_boost_falls_linearly_to_zero_at_its_episode():
    hp = {"log_std_boost": 0.25, "log_std_boost_episodes": 1000}
    assert [log_std_boost_at(hp, e) for e in (0, 500, 1000, 4000)] == [0.25, 0.125, 0.0, 0.0]
    assert log_std_boost_at({}, 0) == 0.0 and log_std_boost_at({"log_std_boost": 0.0}, 10) == 0.0


class _ActionRecorder(gym.Wrapper):
    def __init__(self, env):
        super().__init__(env)
        self.actions = []

    def step(self, action):
        self.actions.append(float(np.asarray(action)[0]))
        return self.env.step(action)


def _zero_mean_models():
    """(local, shared, optimiser) for a 1-D Gaussian policy whose mean is 0 and learned log-std
    -3, with a zero learning rate: the weights stay, so successive rollouts share the mean."""
    obs_space, act_space = spaces.Box(-10, 10, (1,), np.float32), spaces.Box(-1, 1, (1,), np.float32)
    shared = ActorCritic(obs_space, act_space, recurrent=False, hidden_size=8, init_log_std=-3.0)
    local = ActorCritic(obs_space, act_space, recurrent=False, hidden_size=8)
    with torch.no_grad():
        shared.mean.weight.zero_()
        shared.mean.bias.zero_()
    return local, shared, torch.optim.SGD(shared.parameters(), lr=0.0)


def test_log_std_offset_widens_the_sampled_actions_by_its_exponential():
    """With a zero mean the sampled action is std * noise, so the same noise draws with an
    offset of 1 give actions e times as far from the mean."""
    local, shared, opt = _zero_mean_models()
    actions = []
    for offset in (0.0, 1.0):
        env = _ActionRecorder(CountingEnv(terminate_at=None, truncate_at=None))
        obs, _ = env.reset()
        torch.manual_seed(3)
        run_update(local, shared, opt, env, obs, local.initial_state(), HP, None, offset)
        actions.append(np.array(env.actions))
    assert np.abs(actions[1]).max() < 1.0  # inside the box: no clipping
    np.testing.assert_allclose(actions[1], np.e * actions[0], rtol=1e-5)


def _worker_update_arguments(monkeypatch, hp: dict) -> list[tuple[float, float | None]]:
    """(log_std_offset, fixed_log_std) that worker_main hands run_update on five updates,
    the shared episode count rising by 250 after each."""
    seen = []
    counters = {"steps": mp.Value("q", 0), "episodes": mp.Value("q", 0), "level": mp.Value("i", 1)}
    stop = mp.Event()

    def fake_update(local, shared, optimizer, env, obs, hidden, hp, info=None, log_std_offset=0.0,
                    fixed_log_std=None, window=None):
        seen.append((log_std_offset, fixed_log_std))
        counters["episodes"].value += 250
        if len(seen) == 5:
            stop.set()
        return obs, hidden, None, 1, 0.0, (0.0,) * 6, info

    monkeypatch.setattr(a3c_worker, "run_update", fake_update)
    monkeypatch.setattr(a3c_worker, "_quiet_child", lambda: None)
    env = counting_env()
    shared = ActorCritic(env.observation_space, env.action_space, recurrent=False, hidden_size=8)
    optimizer = torch.optim.SGD(shared.parameters(), lr=0.0)
    queue = mp.SimpleQueue()
    a3c_worker.worker_main(0, {"factory": counting_env}, {"recurrent": False, "hidden_size": 8},
                           {**HP, "learning_rate": 0.0, **hp}, shared, optimizer, counters, stop, queue)
    assert queue.empty(), queue.get()  # no worker error
    return seen


def test_worker_samples_with_the_boost_of_the_current_episode(monkeypatch):
    """worker_main hands run_update the boost at the shared episode count of each update."""
    seen = _worker_update_arguments(monkeypatch, {"log_std_boost": 0.4, "log_std_boost_episodes": 1000})
    offsets, fixed = zip(*seen)
    assert fixed == (None,) * 5  # no exploration_std: the learned log-std
    np.testing.assert_allclose(offsets, [0.4, 0.3, 0.2, 0.1, 0.0])


def test_log_std_boost_is_a_gaussian_option_with_an_end():
    with pytest.raises(ValueError, match="log_std_boost=-0.1"):
        GRUA3C(functools.partial(counting_env), log_std_boost=-0.1, log_std_boost_episodes=10)
    with pytest.raises(ValueError, match="distribution='gaussian'"):
        GRUA3C(functools.partial(counting_env), log_std_boost=0.25, log_std_boost_episodes=10, distribution="beta")
    with pytest.raises(ValueError, match="log_std_boost_episodes=0"):
        GRUA3C(functools.partial(counting_env), log_std_boost=0.25)
    agent = GRUA3C(functools.partial(counting_env), log_std_boost=0.25, log_std_boost_episodes=3000)
    assert (agent.hp["log_std_boost"], agent.hp["log_std_boost_episodes"]) == (0.25, 3000)


def test_exploration_std_falls_linearly_in_std_over_the_budget():
    hp = {"exploration_std": 0.6, "exploration_std_final": 0.4, "budget": ("episodes", 1000)}
    stds = [math.exp(exploration_log_std_at(hp, e, 10**9)) for e in (0, 500, 1000, 4000)]
    np.testing.assert_allclose(stds, [0.6, 0.5, 0.4, 0.4])
    by_steps = {**hp, "budget": ("steps", 100)}
    assert math.exp(exploration_log_std_at(by_steps, 10**9, 25)) == pytest.approx(0.55)
    constant = {"exploration_std": 0.3, "budget": ("episodes", 10)}
    assert math.exp(exploration_log_std_at(constant, 7, 0)) == pytest.approx(0.3)
    assert exploration_log_std_at({}, 0, 0) is None
    assert exploration_log_std_at({"exploration_std": 0.0, "budget": ("episodes", 10)}, 0, 0) is None


def test_fixed_log_std_replaces_the_learned_one_and_takes_no_gradient():
    """With a zero mean the sampled action is std * noise: a fixed log-std of log(0.5) gives
    half the noise draws, whatever the learned log-std, and the learned log-std gets no
    gradient (the policy gradient and entropy bonus cannot move the schedule)."""
    local, shared, opt = _zero_mean_models()
    actions = []
    for fixed in (None, math.log(0.5)):
        env = _ActionRecorder(CountingEnv(terminate_at=None, truncate_at=None))
        obs, _ = env.reset()
        torch.manual_seed(3)
        grads = []
        original_step = opt.step

        def step_and_record(grads=grads, original_step=original_step):
            grads.append(shared.log_std.grad)
            original_step()

        opt.step = step_and_record
        run_update(local, shared, opt, env, obs, local.initial_state(), HP, None, 0.0, fixed_log_std=fixed)
        opt.step = original_step
        actions.append((np.array(env.actions), grads[0]))
    (learned, learned_grad), (halved, fixed_grad) = actions
    np.testing.assert_allclose(halved, learned * 0.5 / math.exp(-3.0), rtol=1e-5)
    assert learned_grad is not None and fixed_grad is None


def test_worker_samples_with_the_fixed_std_of_the_current_episode(monkeypatch):
    """worker_main hands run_update the scheduled log-std at the shared episode count."""
    seen = _worker_update_arguments(monkeypatch, {"exploration_std": 0.6, "exploration_std_final": 0.2,
                                                  "budget": ("episodes", 1000)})
    offsets, fixed = zip(*seen)
    assert offsets == (0.0,) * 5  # no boost
    np.testing.assert_allclose(np.exp(fixed), [0.6, 0.5, 0.4, 0.3, 0.2])


def test_exploration_std_is_a_gaussian_option_that_excludes_the_boost():
    with pytest.raises(ValueError, match="exploration_std=-0.1"):
        GRUA3C(functools.partial(counting_env), exploration_std=-0.1)
    with pytest.raises(ValueError, match="distribution='gaussian'"):
        GRUA3C(functools.partial(counting_env), exploration_std=0.5, distribution="beta")
    with pytest.raises(ValueError, match="log_std_boost=0.25"):
        GRUA3C(functools.partial(counting_env), exploration_std=0.5, log_std_boost=0.25, log_std_boost_episodes=10)
    with pytest.raises(ValueError, match="exploration_std_final=0.0"):
        GRUA3C(functools.partial(counting_env), exploration_std=0.5, exploration_std_final=0.0)
    with pytest.raises(ValueError, match="exploration_std_final=0.3"):
        GRUA3C(functools.partial(counting_env), exploration_std_final=0.3)
    agent = GRUA3C(functools.partial(counting_env), exploration_std=0.61, exploration_std_final=0.37)
    assert (agent.hp["exploration_std"], agent.hp["exploration_std_final"]) == (0.61, 0.37)


def test_sigterm_stops_the_workers_too(tmp_path):
    proc = start_training(tmp_path, n_workers=2)
    children = subprocess.run(["pgrep", "-f", "-P", str(proc.pid), "spawn_main"], capture_output=True,
                              text=True).stdout.split()
    assert len(children) >= 2  # the two workers
    proc.terminate()
    _, err = proc.communicate(timeout=60)
    assert f"KeyboardInterrupt: signal {int(signal.SIGTERM)}" in err
    assert torch.load(tmp_path / "checkpoint.pt", weights_only=True)["num_episodes"] > 0

    def alive():
        return [c for c in children if subprocess.run(["kill", "-0", c], capture_output=True).returncode == 0]

    deadline = time.time() + 10
    while alive() and time.time() < deadline:
        time.sleep(0.2)
    assert alive() == []


@pytest.mark.slow
def test_gru_a3c_learns_pendulum(tmp_path):
    """experiments/quad/a3c_pendulum.py defaults: 1,000 episodes, 2 workers (~1.5 min idle) reach a return of -400."""
    from ..zoo_helpers import load_script

    bench = load_script("experiments/quad/a3c_pendulum.py")
    result = bench.main(["--out", str(tmp_path / "p.json")])
    assert result["return_before"] < -900 and result["reached"], result


def test_sb3_milestone_evaluation_normalises_observations_like_training(tmp_path):
    from stable_baselines3 import A2C
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    from navzoo.callbacks.milestones import MilestoneEvalCallback

    venv = VecNormalize(make_vec_env(functools.partial(counting_env), n_envs=2), norm_obs=True, norm_reward=True)
    cb = MilestoneEvalCallback(counting_env, {}, milestones=[4], episodes=1)
    model = A2C("MlpPolicy", venv, n_steps=5, seed=0).learn(200, callback=cb)
    seen = []
    predict = model.predict
    model.predict = lambda obs, **kw: (seen.append(np.array(obs)), predict(obs, **kw))[1]
    cb._evaluate(99)
    expected = venv.normalize_obs(np.zeros(1, dtype=np.float32))  # the reset observation, normalised
    assert abs(float(expected[0])) > 0.1 and np.allclose(seen[0], expected)


@pytest.mark.parametrize("name", ["gru_a3c_cl", "gru_a3c_cl_mpred", "gru_a3c_cl_no_movers"])
def test_shipped_quad_checkpoints_load_and_act_on_their_env(name):
    """The pretrained GRU-A3C + CL models stay under 5 MB and act on the env they name."""
    from ..zoo_helpers import ROOT

    path = ROOT / "checkpoints" / "quad" / name / "final_model.pt"
    assert path.stat().st_size < 5 * 2**20
    agent = GRUA3C.load(path)
    env = gym.make(agent.env_spec["id"], **{**agent.env_spec["kwargs"], "level": 4})
    try:
        assert env.observation_space == agent.observation_space
        obs, _ = env.reset(seed=5_000_000)
        action, state = agent.predict(obs, episode_start=np.array([True]))
        again, _ = agent.predict(obs, episode_start=np.array([True]))
        assert env.action_space.contains(action.astype(np.float32)) and np.array_equal(action, again)
        assert state.shape == (1, agent.model.state_size)
        env.step(action)
    finally:
        env.close()
