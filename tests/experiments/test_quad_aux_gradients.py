"""experiments/quad/quad_aux_gradients.py: the trunk-gradient norms that fix an auxiliary coefficient."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from navzoo.agents.a3c.model import ActorCritic

from ..agents.a3c_helpers import MovingBarColumnsEnv
from ..zoo_helpers import load_script

HP = {"n_steps": 8, "gamma": 0.99, "entropy_coef": 0.01, "value_coef": 0.5, "max_grad_norm": 40.0}


def _model(env) -> ActorCritic:
    torch.manual_seed(0)
    return ActorCritic(env.observation_space, env.action_space, hidden_size=16, mover_columns=6)


def test_summary_by_hand():
    bench = load_script("experiments/quad/quad_aux_gradients.py")
    s = bench.summary(np.array([[8.0, 10.0], [6.0, 30.0], [4.0, 0.0]]), share=0.5)
    assert (s["rest"], s["head"]) == (6.0, 10.0) and s["nonzero"] == pytest.approx(2 / 3)
    assert s["coef"] == pytest.approx(0.3)  # 0.3 x 10 = 0.5 x 6
    with pytest.raises(ValueError, match="zero on every rollout"):
        bench.summary(np.array([[1.0, 0.0]]), share=0.4)


def test_the_head_gradient_is_isolated_from_the_rest_of_the_loss():
    bench = load_script("experiments/quad/quad_aux_gradients.py")
    env = MovingBarColumnsEnv()
    model = _model(env)
    # V = 0 and rewards 0 make every advantage and value error 0; with no entropy bonus the
    # rest of the loss has no gradient, so all the trunk gradient measured is the head's
    torch.nn.init.zeros_(model.value.weight)
    torch.nn.init.zeros_(model.value.bias)
    norms = bench.trunk_norms(model, env, {**HP, "entropy_coef": 0.0}, rollouts=3, progress=False)
    assert norms.shape == (3, 2)
    np.testing.assert_array_equal(norms[:, 0], 0.0)
    assert (norms[:, 1] > 0).all()


def test_trunk_norms_replay_the_same_rollout_for_both_coefficients():
    bench = load_script("experiments/quad/quad_aux_gradients.py")
    env = MovingBarColumnsEnv()
    model = _model(env)
    before = {k: v.clone() for k, v in model.state_dict().items()}
    first = bench.trunk_norms(model, env, HP, rollouts=3, progress=False)
    again = bench.trunk_norms(model, env, HP, rollouts=3, progress=False)
    np.testing.assert_array_equal(first, again)  # seeded actions, pickled env: deterministic
    assert (first > 0).all()
    for k, v in model.state_dict().items():  # measuring steps nothing
        assert torch.equal(v, before[k]), k
