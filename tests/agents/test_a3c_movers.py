"""The auxiliary mover prediction of GRU-A3C (``mover_prediction`` / ``mover_coef``)."""

from __future__ import annotations

import functools

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces

import navzoo.envs  # noqa: F401  (registers the ids)
from navzoo.agents.a3c.agent import GRUA3C
from navzoo.agents.a3c.model import ActorCritic, mover_loss, to_tensor
from navzoo.agents.a3c.worker import run_update

from .a3c_helpers import MovingBarEnv, MovingBarMoverEnv, counting_env, train_aux_head

HP = {"n_steps": 8, "gamma": 0.99, "entropy_coef": 0.0, "value_coef": 0.0, "max_grad_norm": 40.0}
ACT = spaces.Box(-1, 1, (2,), np.float32)


def test_mover_loss_counts_only_movers_in_range():
    predicted = torch.tensor([[0.5, 0.0, 0.0, 0.0, 9.0, 9.0, 9.0, 9.0]])  # two slots of (x, y, vx, vy)
    target = np.array([[1.0, 0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0]])  # the second is out of range
    # slot 1: 0.5^2 + 1^2 = 1.25; slot 2 masked; mean over the 2 slots
    assert float(mover_loss(predicted, target)) == pytest.approx(0.625)
    batch = torch.zeros(3, 8)
    assert float(mover_loss(batch, np.zeros((3, 2, 5)))) == 0.0  # nothing in range: no loss
    with pytest.raises(ValueError, match=r"\(2, 5\)"):
        mover_loss(predicted, np.zeros((3, 5)))
    with pytest.raises(ValueError, match="does not fit"):
        mover_loss(predicted, np.zeros((2, 2, 5)))  # two samples for one prediction


def test_mover_head_shapes_and_bad_values():
    quad = gym.make("QuadDepthAvoid-v1").observation_space
    model = ActorCritic(quad, ACT, hidden_size=32, mover_prediction=3)
    image, vector = to_tensor(model.layout, quad.sample(), batched=False)
    a, b, value, h, features = model.forward_features(image, vector, model.initial_state())
    predicted = model.predict_movers(features, a)
    assert predicted.shape == (1, 12) and bool((predicted.abs() < 1).all())
    plain = ActorCritic(quad, ACT, hidden_size=32)
    assert not any(n.startswith("mover_head") for n, _ in plain.named_parameters())
    # the head comes last, so a model without it loads into one with it (strict=False)
    assert model.load_state_dict(plain.state_dict(), strict=False).missing_keys == \
        [n for n in model.state_dict() if n.startswith("mover_head")]
    with pytest.raises(ValueError, match="predict_movers"):
        plain.predict_movers(features, a)
    for bad in (-1, 1.5):
        with pytest.raises(ValueError, match=f"mover_prediction={bad}"):
            ActorCritic(quad, ACT, mover_prediction=bad)
    with pytest.raises(ValueError, match="mover_coef"):
        GRUA3C(functools.partial(counting_env), mover_coef=-0.1)


def _train(mover_coef: float, updates: int) -> tuple[ActorCritic, list[float]]:
    return train_aux_head(MovingBarMoverEnv(), {"hidden_size": 32, "mover_prediction": 2},
                          {**HP, "mover_coef": mover_coef}, updates, loss_index=4)


def test_rollouts_train_the_head_to_predict_the_next_mover_state():
    _, losses = _train(mover_coef=1.0, updates=300)
    # x of the next bar position is uniform on [-1, 1) (variance 1/3, halved by the mean over
    # two slots): a head that ignores the image can do no better than ~0.17 per step
    assert np.mean(losses[:20]) > 0.1
    assert np.mean(losses[-20:]) < 0.05


def test_mover_coef_zero_leaves_the_head_untrained():
    torch.manual_seed(0)
    env = MovingBarMoverEnv()
    start = ActorCritic(env.observation_space, env.action_space, hidden_size=32, mover_prediction=2)
    trained, losses = _train(mover_coef=0.0, updates=5)
    for (name, p0), p1 in zip(start.named_parameters(), trained.parameters()):
        if name.startswith("mover_head"):
            assert torch.equal(p0, p1), name
    assert all(loss > 0 for loss in losses)  # still measured and reported


def test_mover_head_needs_the_envs_mover_info():
    env = MovingBarEnv()  # no info["movers"]
    local = ActorCritic(env.observation_space, env.action_space, hidden_size=16, mover_prediction=2)
    shared = ActorCritic(env.observation_space, env.action_space, hidden_size=16, mover_prediction=2)
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match=r"info\['movers'\]"):
        run_update(local, shared, torch.optim.Adam(shared.parameters()), env, obs, local.initial_state(), HP)


def test_quad_info_movers_fit_the_head():
    env = gym.make("QuadDepthAvoid-v1", level=4, info_movers=3)
    model = ActorCritic(env.observation_space, env.action_space, hidden_size=16, mover_prediction=3)
    obs, _ = env.reset(seed=2)  # a course whose three movers start within range (x 3.7-8.9 m)
    image, vector = to_tensor(model.layout, obs, batched=False)
    a, b, _, _, features = model.forward_features(image, vector, model.initial_state())
    obs, _, _, _, info = env.step(np.zeros(2))
    assert info["movers"].shape == (3, 5) and info["movers"][:, 0].sum() == 3
    assert float(mover_loss(model.predict_movers(features, a), info["movers"]).detach()) > 0


def test_agent_with_mover_head_round_trips(tmp_path):
    agent = GRUA3C(MovingBarMoverEnv, hidden_size=16, mover_prediction=2, mover_coef=0.3)
    assert agent.model_kwargs["mover_prediction"] == 2 and agent.hp["mover_coef"] == 0.3
    obs = MovingBarMoverEnv().reset(seed=1)[0]
    action, state = agent.predict(obs)
    agent.save(tmp_path / "m.pt")
    other = GRUA3C.load(tmp_path / "m.pt", env=MovingBarMoverEnv)
    assert other.model.mover_prediction == 2 and other.hp["mover_coef"] == 0.3
    np.testing.assert_array_equal(other.predict(obs, state=state)[0], agent.predict(obs, state=state)[0])
