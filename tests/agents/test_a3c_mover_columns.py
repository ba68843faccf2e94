"""The mover-column auxiliary of GRU-A3C (``mover_columns`` / ``mover_columns_coef``) and
QuadDepthAvoid's ``info_mover_columns`` target."""

from __future__ import annotations

import functools

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces

import navzoo.envs  # noqa: F401  (registers the ids)
from navzoo.agents.a3c.agent import GRUA3C
from navzoo.agents.a3c.model import ActorCritic, mover_columns_loss, to_tensor
from navzoo.agents.a3c.worker import run_update
from navzoo.envs.quad.camera import body_column_fractions
from navzoo.envs.quad.levels import Course

from .a3c_helpers import MovingBarColumnsEnv, MovingBarEnv, counting_env, train_aux_head

HP = {"n_steps": 8, "gamma": 0.99, "entropy_coef": 0.0, "value_coef": 0.0, "max_grad_norm": 40.0}
ACT = spaces.Box(-1, 1, (2,), np.float32)


def test_body_column_fractions_by_hand():
    seg = np.full((2, 6), -1)
    seg[0, 0] = 7  # a mover pixel in strip 0
    seg[:, 4:] = 9  # a second mover fills strip 2
    seg[1, 2] = 3  # a tree: not a mover
    np.testing.assert_allclose(body_column_fractions(seg, [7, 9], 2), [0.25, 0.0, 1.0])
    np.testing.assert_allclose(body_column_fractions(seg, [], 3), [0.0, 0.0])  # no movers
    for bad in (0, 4):
        with pytest.raises(ValueError, match=f"strip={bad}"):
            body_column_fractions(seg, [7], bad)


def test_info_mover_columns_must_divide_the_image():
    with pytest.raises(ValueError, match="info_mover_columns=5"):
        gym.make("QuadDepthAvoid-v1", info_mover_columns=5)


def test_quad_mover_columns_see_a_mover_ahead_and_not_a_tree():
    env = gym.make("QuadDepthAvoid-v1", info_mover_columns=6)
    # a mover standing still 4 m ahead on the axis, a tree of the same size 2 m to its left
    course = Course(level=1, goal=np.array([200.0, 0.0]), width=200.0, start_yaw=0.0,
                    trees=np.array([[4.0, 2.0, 0.3]]), movers=np.array([[4.0, 0.0, 0.3, 0.0, 0.0]]))
    obs, info = env.reset(seed=0, options={"course": course})
    columns = info["mover_columns"]
    assert columns.shape == (14,) and columns.dtype == np.float64
    # half-width asin(0.3 / 4) = 4.3 deg = 4 px about the centre (84 px over 90 deg): strips 6 and 7 only
    assert columns[6] > 0.05 and columns[7] > 0.05
    # symmetric about the axis up to rasterisation (pixels 39-45: 3 in strip 6, 4 in strip 7)
    assert columns[7] / columns[6] == pytest.approx(4 / 3, rel=0.05)
    assert np.count_nonzero(columns) == 2  # the tree (about 27 deg left, pixels 16-23) is not counted
    plain = gym.make("QuadDepthAvoid-v1")
    plain_obs, plain_info = plain.reset(seed=0, options={"course": course})
    assert "mover_columns" not in plain_info
    for key in obs:  # a training signal only: the observation is unchanged
        np.testing.assert_array_equal(obs[key], plain_obs[key])
    assert plain_obs["depth"][0, 42, 20] < plain_obs["depth"][0, 42, 0]  # the tree is in view


def test_quad_mover_columns_are_zero_without_movers_and_follow_the_course():
    env = gym.make("QuadDepthAvoid-v1", level=1, info_mover_columns=12)
    _, info = env.reset(seed=3)
    assert info["mover_columns"].shape == (7,) and not info["mover_columns"].any()
    env = gym.make("QuadDepthAvoid-v1", level=4, info_mover_columns=6)
    _, info = env.reset(seed=2)  # a course with movers in view at the start
    seen = [info["mover_columns"]]
    for _ in range(10):
        *_, info = env.step(np.zeros(2))
        seen.append(info["mover_columns"])
    seen = np.array(seen)
    assert seen.min() >= 0.0 and seen.max() <= 1.0 and seen.any()
    assert not np.array_equal(seen[0], seen[-1])  # the movers move (and so does the vehicle)


def test_mover_columns_loss_by_hand():
    predicted = torch.tensor([[0.5, 0.0, 1.0]])
    target = np.array([0.0, 0.0, 0.5])
    assert float(mover_columns_loss(predicted, target)) == pytest.approx(0.5)  # 0.25 + 0 + 0.25
    assert float(mover_columns_loss(torch.zeros(2, 3), np.zeros((2, 3)))) == 0.0
    with pytest.raises(ValueError, match="does not fit"):
        mover_columns_loss(predicted, np.zeros(4))


def test_mover_columns_head_shapes_and_bad_values():
    quad = gym.make("QuadDepthAvoid-v1").observation_space
    model = ActorCritic(quad, ACT, hidden_size=32, mover_columns=6)
    image, vector = to_tensor(model.layout, quad.sample(), batched=False)
    a, b, value, h, features = model.forward_features(image, vector, model.initial_state())
    predicted = model.predict_mover_columns(features, a)
    assert predicted.shape == (1, 14) and bool(((predicted > 0) & (predicted < 1)).all())
    plain = ActorCritic(quad, ACT, hidden_size=32)
    assert not any(n.startswith("mover_columns_head") for n, _ in plain.named_parameters())
    # the head comes last, so a model without it loads into one with it (strict=False)
    assert model.load_state_dict(plain.state_dict(), strict=False).missing_keys == \
        [n for n in model.state_dict() if n.startswith("mover_columns_head")]
    with pytest.raises(ValueError, match="predict_mover_columns"):
        plain.predict_mover_columns(features, a)
    for bad in (-1, 1.5, 5):
        with pytest.raises(ValueError, match=f"mover_columns={bad}"):
            ActorCritic(quad, ACT, mover_columns=bad)
    vector_only = spaces.Box(-1, 1, (3,), np.float32)
    with pytest.raises(ValueError, match="needs an image part"):
        ActorCritic(vector_only, ACT, mover_columns=2)
    with pytest.raises(ValueError, match="mover_columns_coef"):
        GRUA3C(functools.partial(counting_env), mover_columns_coef=-0.1)


def _train(coef: float, updates: int) -> tuple[ActorCritic, list[float]]:
    return train_aux_head(MovingBarColumnsEnv(), {"hidden_size": 32, "mover_columns": 6},
                          {**HP, "mover_columns_coef": coef}, updates, loss_index=5)


def test_rollouts_train_the_head_to_predict_the_next_mover_columns():
    _, losses = _train(coef=1.0, updates=300)
    # the next bar fills one of the 6 strips: the best constant (1/6 each) errs by 5/6 per step
    assert np.mean(losses[:20]) > 0.75
    assert np.mean(losses[-20:]) < 0.5


def test_mover_columns_coef_zero_leaves_the_head_untrained():
    torch.manual_seed(0)
    env = MovingBarColumnsEnv()
    start = ActorCritic(env.observation_space, env.action_space, hidden_size=32, mover_columns=6)
    trained, losses = _train(coef=0.0, updates=5)
    for (name, p0), p1 in zip(start.named_parameters(), trained.parameters()):
        if name.startswith("mover_columns_head"):
            assert torch.equal(p0, p1), name
    assert all(loss > 0 for loss in losses)  # still measured and reported


def test_mover_columns_head_needs_the_envs_info():
    env = MovingBarEnv()  # no info["mover_columns"]
    local = ActorCritic(env.observation_space, env.action_space, hidden_size=16, mover_columns=6)
    shared = ActorCritic(env.observation_space, env.action_space, hidden_size=16, mover_columns=6)
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match=r"info\['mover_columns'\]"):
        run_update(local, shared, torch.optim.Adam(shared.parameters()), env, obs, local.initial_state(), HP)


def test_agent_with_mover_columns_head_round_trips(tmp_path):
    agent = GRUA3C(MovingBarColumnsEnv, hidden_size=16, mover_columns=6, mover_columns_coef=0.3)
    assert agent.model_kwargs["mover_columns"] == 6 and agent.hp["mover_columns_coef"] == 0.3
    obs = MovingBarColumnsEnv().reset(seed=1)[0]
    action, state = agent.predict(obs)
    agent.save(tmp_path / "m.pt")
    other = GRUA3C.load(tmp_path / "m.pt", env=MovingBarColumnsEnv)
    assert other.model.mover_columns == 6 and other.hp["mover_columns_coef"] == 0.3
    np.testing.assert_array_equal(other.predict(obs, state=state)[0], agent.predict(obs, state=state)[0])
