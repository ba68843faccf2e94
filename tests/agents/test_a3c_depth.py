"""The auxiliary next-depth prediction of GRU-A3C (``depth_prediction`` / ``depth_coef``)."""

from __future__ import annotations

import functools

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces

import navzoo.envs  # noqa: F401  (registers the ids)
from navzoo.agents.a3c.agent import GRUA3C
from navzoo.agents.a3c.model import ActorCritic, depth_target, to_tensor

from .a3c_helpers import MovingBarEnv, counting_env, train_aux_head

# value_coef 0: with rewards all 0 the critic's near-zero gradients, taken at full size by
# Adam, drove this toy's conv features to ~80 and saturated the GRU (measured); that would
# test the critic, not the head
HP = {"n_steps": 8, "gamma": 0.99, "entropy_coef": 0.0, "value_coef": 0.0, "max_grad_norm": 40.0}
ACT = spaces.Box(-1, 1, (2,), np.float32)


def test_depth_target_min_pools_the_newest_image():
    image = torch.ones(1, 2, 4, 6)
    image[0, 1, 0, 5] = 0.25  # newest channel: one near pixel in the top-right 2 x 2 cell
    image[0, 0, 3, 0] = 0.0   # oldest channel: ignored
    target = depth_target(image, 2)
    assert target.shape == (1, 6)
    np.testing.assert_allclose(target.numpy(), [[1.0, 1.0, 0.25, 1.0, 1.0, 1.0]])
    with pytest.raises(ValueError, match="pool=0"):
        depth_target(image, 0)


def test_depth_head_shapes_and_bad_values():
    quad = gym.make("QuadDepthAvoid-v1").observation_space
    model = ActorCritic(quad, ACT, hidden_size=32, depth_prediction=4)
    image, vector = to_tensor(model.layout, quad.sample(), batched=False)
    a, b, value, h, features = model.forward_features(image, vector, model.initial_state())
    assert torch.equal(features, h) and features.shape == (1, 32)
    predicted = model.predict_next_depth(features, a)
    assert predicted.shape == (1, 21 * 21) and bool(((predicted > 0) & (predicted < 1)).all())
    plain = ActorCritic(quad, ACT, hidden_size=32)
    assert not any(n.startswith("depth_head") for n, _ in plain.named_parameters())
    # the head comes last, so a model without it loads into one with it (strict=False)
    assert model.load_state_dict(plain.state_dict(), strict=False).missing_keys == \
        [n for n in model.state_dict() if n.startswith("depth_head")]
    with pytest.raises(ValueError, match="predict_next_depth"):
        plain.predict_next_depth(features, a)
    for bad in (-1, 2.5):
        with pytest.raises(ValueError, match=f"depth_prediction={bad}"):
            ActorCritic(quad, ACT, depth_prediction=bad)
    with pytest.raises(ValueError, match="image part"):
        ActorCritic(spaces.Box(-1, 1, (5,), np.float32), ACT, depth_prediction=2)
    with pytest.raises(ValueError, match="larger than"):
        ActorCritic(quad, ACT, depth_prediction=100)
    with pytest.raises(ValueError, match="depth_coef"):
        GRUA3C(functools.partial(counting_env), depth_coef=-1.0)


def _train(depth_coef: float, updates: int) -> tuple[ActorCritic, list[float]]:
    return train_aux_head(MovingBarEnv(), {"hidden_size": 32, "depth_prediction": 6},
                          {**HP, "depth_coef": depth_coef}, updates, loss_index=3)


def test_rollouts_train_the_head_to_predict_the_next_image():
    _, losses = _train(depth_coef=1.0, updates=300)
    # 6 x 6 cells, the bar in one or two cell columns: a head that ignores the image can do
    # no better than the per-cell mean, ~0.13 (the first updates' level, measured); after
    # 300 updates the loss was 0.012 (seed 0)
    assert np.mean(losses[:20]) > 0.1
    assert np.mean(losses[-20:]) < 0.04


def test_depth_coef_zero_leaves_the_head_untrained():
    torch.manual_seed(0)
    env = MovingBarEnv()
    start = ActorCritic(env.observation_space, env.action_space, hidden_size=32, depth_prediction=6)
    trained, losses = _train(depth_coef=0.0, updates=5)
    for (name, p0), p1 in zip(start.named_parameters(), trained.parameters()):
        if name.startswith("depth_head"):
            assert torch.equal(p0, p1), name
    assert all(loss > 0 for loss in losses)  # still measured and reported


def test_agent_with_depth_head_round_trips(tmp_path):
    agent = GRUA3C(MovingBarEnv, hidden_size=16, depth_prediction=6, depth_coef=5.0)
    assert agent.model_kwargs["depth_prediction"] == 6 and agent.hp["depth_coef"] == 5.0
    obs = MovingBarEnv().reset(seed=1)[0]
    action, state = agent.predict(obs)
    agent.save(tmp_path / "m.pt")
    other = GRUA3C.load(tmp_path / "m.pt", env=MovingBarEnv)
    assert other.model.depth_prediction == 6 and other.hp["depth_coef"] == 5.0
    np.testing.assert_array_equal(other.predict(obs, state=state)[0], agent.predict(obs, state=state)[0])
