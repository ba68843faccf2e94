"""The asymmetric (privileged) critic of GRU-A3C (``privileged_critic``): the critic reads the
movers' true state from ``info["movers"]``, the actor never does."""

from __future__ import annotations

import functools

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces

import navzoo.envs  # noqa: F401  (registers the ids)
from navzoo.agents.a3c.agent import GRUA3C
from navzoo.agents.a3c.model import ActorCritic, to_tensor
from navzoo.agents.a3c.returns import n_step_returns
from navzoo.agents.a3c.worker import run_update

from .a3c_helpers import CountingEnv, CountingMoverEnv, counting_mover_env

HP = {"n_steps": 5, "gamma": 0.9, "entropy_coef": 0.0, "value_coef": 0.5, "max_grad_norm": 1e9, "seed": 0}
ACT = spaces.Box(-1, 1, (2,), np.float32)


class _NoStep(torch.optim.Optimizer):
    """An optimiser that leaves the weights alone (the test reads the losses only)."""

    def __init__(self, params):
        super().__init__(params, {})

    def step(self, closure=None):
        return None


def test_privileged_head_starts_as_the_plain_critic_and_never_reaches_the_actor():
    quad = gym.make("QuadDepthAvoid-v1").observation_space
    torch.manual_seed(0)
    plain = ActorCritic(quad, ACT, hidden_size=32)
    torch.manual_seed(0)
    model = ActorCritic(quad, ACT, hidden_size=32, privileged_critic=3)
    # the head is registered last, so the plain model's weights load into it
    missing = model.load_state_dict(plain.state_dict(), strict=False).missing_keys
    assert missing == [n for n in model.state_dict() if n.startswith("privileged_value")]
    image, vector = to_tensor(model.layout, quad.sample(), batched=False)
    h0 = model.initial_state()
    movers = np.random.default_rng(0).uniform(-1, 1, (3, 5))
    expected = plain(image, vector, h0)
    got = model(image, vector, h0, model.privileged_input(movers))
    for e, g in zip(expected, got):  # output layer at 0: the same value as the plain critic
        torch.testing.assert_close(g, e)
    with torch.no_grad():
        model.privileged_value[2].weight.normal_()
    a0, b0, v0, _ = model(image, vector, h0, model.privileged_input(movers))
    a1, b1, v1, _ = model(image, vector, h0, model.privileged_input(-movers))
    assert not torch.allclose(v0, v1)  # the critic reads the movers
    torch.testing.assert_close(a0, a1)  # the actor does not
    torch.testing.assert_close(b0, b1)
    # None: zeros (no mover in range), the value a caller without the simulator gets
    torch.testing.assert_close(model(image, vector, h0)[2], model(image, vector, h0, np.zeros((3, 5)))[2])


def test_privileged_critic_bad_values():
    quad = gym.make("QuadDepthAvoid-v1").observation_space
    for bad in (-1, 1.5):
        with pytest.raises(ValueError, match=f"privileged_critic={bad}"):
            ActorCritic(quad, ACT, privileged_critic=bad)
    model = ActorCritic(quad, ACT, hidden_size=16, privileged_critic=2)
    with pytest.raises(ValueError, match=r"\(1, 3, 5\) does not fit privileged_critic=2"):
        model.privileged_input(np.zeros((3, 5)))
    with pytest.raises(ValueError, match="privileged_input needs"):
        ActorCritic(quad, ACT, hidden_size=16).privileged_input(np.zeros((2, 5)))
    with pytest.raises(ValueError, match="privileged_critic=-2"):
        GRUA3C(functools.partial(counting_mover_env), privileged_critic=-2)


def _value_from_mover_x(model: ActorCritic) -> None:
    """Make V(s) = the first mover's x (info["movers"][0, 1]) exactly: the plain value head and
    the trunk's part of the privileged head at 0, one ReLU unit passing x through."""
    with torch.no_grad():
        model.value.weight.zero_()
        model.value.bias.zero_()
        first, last = model.privileged_value[0], model.privileged_value[2]
        first.weight.zero_()
        first.bias.zero_()
        first.weight[0, model.hidden_size + 1] = 1.0  # entry 1 of the movers block: x of mover 0
        last.weight.zero_()
        last.weight[0, 0] = 1.0
        last.bias.zero_()


@pytest.mark.parametrize("kwargs, terminated", [({"terminate_at": 3}, True),
                                                ({"terminate_at": None, "truncate_at": 3}, False)])
def test_rollout_values_read_the_info_of_their_own_state(kwargs, terminated):
    env = CountingMoverEnv(**kwargs)
    torch.manual_seed(0)
    local = ActorCritic(env.observation_space, env.action_space, recurrent=False, hidden_size=16,
                        privileged_critic=2)
    shared = ActorCritic(env.observation_space, env.action_space, recurrent=False, hidden_size=16,
                         privileged_critic=2)
    _value_from_mover_x(shared)
    obs, info = env.reset()
    _, _, done, n, _, losses, last_info = run_update(local, shared, _NoStep(shared.parameters()), env, obs,
                                                     local.initial_state(), HP, info)
    assert n == 3 and done["terminated"] is terminated
    # V(s_t) = t / 10 from the info of state t (reset's for s_0); on truncation the bootstrap
    # reads s_3's info, 0.3; an info off by one step would give 0.1, 0.2, 0.3 (and 0.4)
    values = np.array([0.0, 0.1, 0.2])
    returns = n_step_returns([1.0, 1.0, 1.0], 0.0 if terminated else 0.3, HP["gamma"])
    assert losses[1] == pytest.approx(0.5 * float(((returns - values) ** 2).sum()), rel=1e-5)
    assert last_info["movers"][0, 1] == pytest.approx(0.3)  # the info that came with the returned obs


def test_privileged_critic_needs_the_info_and_its_movers():
    env = CountingEnv()
    local = ActorCritic(env.observation_space, env.action_space, recurrent=False, privileged_critic=2)
    shared = ActorCritic(env.observation_space, env.action_space, recurrent=False, privileged_critic=2)
    obs, info = env.reset()
    with pytest.raises(ValueError, match="info argument"):
        run_update(local, shared, _NoStep(shared.parameters()), env, obs, local.initial_state(), HP)
    with pytest.raises(ValueError, match=r"info\['movers'\]"):
        run_update(local, shared, _NoStep(shared.parameters()), env, obs, local.initial_state(), HP, info)


def test_privileged_critic_trains_through_the_workers_and_round_trips(tmp_path):
    agent = GRUA3C(functools.partial(counting_mover_env, terminate_at=4), n_workers=2, hidden_size=16,
                   privileged_critic=2, learning_rate=1e-2, seed=3)
    start = [p.detach().clone() for p in agent.model.privileged_value.parameters()]
    agent.learn(total_episodes=12, log_dir=tmp_path, progress_bar=False)
    moved = [not torch.equal(p0, p1) for p0, p1 in zip(start, agent.model.privileged_value.parameters())]
    assert all(moved)  # the workers' updates reached the head, so they passed the movers in
    other = GRUA3C.load(tmp_path / "checkpoint.pt", env=functools.partial(counting_mover_env, terminate_at=4))
    assert other.model.privileged_critic == 2
    obs = np.array([0.2], dtype=np.float32)
    np.testing.assert_array_equal(other.predict(obs)[0], agent.predict(obs)[0])
