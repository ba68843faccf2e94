"""GRU-A3C weight averaging: the per-episode EMA of the shared weights, its evaluation and persistence."""

from __future__ import annotations

import functools
import json

import numpy as np
import pytest
import torch
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn

from navzoo.agents.a3c.agent import GRUA3C
from navzoo.agents.a3c.model import ActorCritic

from .a3c_helpers import CountingEnv, counting_env


def _flat(model: torch.nn.Module) -> torch.Tensor:
    return torch.cat([p.detach().reshape(-1) for p in model.parameters()])


def test_ema_step_is_beta_average_plus_one_minus_beta_new():
    env = CountingEnv()
    model = ActorCritic(env.observation_space, env.action_space, hidden_size=4)
    ema = AveragedModel(model, multi_avg_fn=get_ema_multi_avg_fn(0.9), use_buffers=True)
    ema.update_parameters(model)  # the first update copies
    start = _flat(model).clone()
    with torch.no_grad():
        for p in model.parameters():
            p.add_(1.0)
    ema.update_parameters(model)
    np.testing.assert_allclose(_flat(ema.module).numpy(), (start + 0.1).numpy(), rtol=0, atol=1e-6)


@pytest.mark.parametrize("beta", [-0.1, 1.0, 1.5])
def test_bad_weight_averaging_raises(beta):
    with pytest.raises(ValueError, match="weight_averaging"):
        GRUA3C(functools.partial(counting_env), hidden_size=4, weight_averaging=beta)


def test_training_keeps_an_average_evaluates_it_and_round_trips(tmp_path):
    agent = GRUA3C(functools.partial(counting_env), n_workers=1, hidden_size=8, weight_averaging=0.5,
                   learning_rate=1e-2, eval_milestones=[10], eval_episodes=2)
    initial = _flat(agent.model).clone()
    agent.learn(total_episodes=12, log_dir=tmp_path, progress_bar=False)
    trained, averaged = _flat(agent.model), _flat(agent.averaged.module)
    # the average moved from the initial weights towards the trained ones, and lags behind them
    assert not torch.allclose(averaged, initial) and not torch.allclose(averaged, trained)
    assert torch.linalg.norm(averaged - trained) < torch.linalg.norm(initial - trained)
    assert int(agent.averaged.n_averaged) == agent.num_episodes  # one EMA step per finished episode
    entry = json.loads((tmp_path / "evaluations.json").read_text())[0]
    assert entry["milestone"] == 10 and set(entry["averaged"]) >= {"success_rate", "successes", "return"}
    assert len(entry["averaged"]["successes"]) == 2
    agent.save(tmp_path / "m.pt")
    env = functools.partial(counting_env)
    plain, avg = GRUA3C.load(tmp_path / "m.pt", env=env), GRUA3C.load(tmp_path / "m.pt", env=env, averaged=True)
    np.testing.assert_array_equal(_flat(plain.model).numpy(), trained.numpy())
    np.testing.assert_array_equal(_flat(avg.model).numpy(), averaged.numpy())
    np.testing.assert_array_equal(_flat(plain.averaged.module).numpy(), averaged.numpy())
    obs = np.array([0.3], dtype=np.float32)
    assert not np.array_equal(plain.predict(obs)[0], avg.predict(obs)[0])


def test_averaged_load_needs_an_average(tmp_path):
    agent = GRUA3C(functools.partial(counting_env), hidden_size=4)
    assert agent.averaged is None
    agent.save(tmp_path / "m.pt")
    with pytest.raises(ValueError, match="no averaged weights"):
        GRUA3C.load(tmp_path / "m.pt", env=functools.partial(counting_env), averaged=True)


def test_snapshots_keep_the_weights_and_average_at_each_multiple(tmp_path):
    from navzoo.agents.a3c.agent import snapshot_path

    agent = GRUA3C(functools.partial(counting_env), n_workers=1, hidden_size=8, weight_averaging=0.5,
                   learning_rate=1e-2, snapshot_every=4)
    agent.learn(total_episodes=10, log_dir=tmp_path, progress_bar=False)
    names = sorted(p.name for p in (tmp_path / "snapshots").iterdir())
    assert names == ["episodes_00004.pt", "episodes_00004.pt.sha256", "episodes_00008.pt", "episodes_00008.pt.sha256"]
    env = functools.partial(counting_env)
    first, second = GRUA3C.load(snapshot_path(tmp_path, 4), env=env), GRUA3C.load(snapshot_path(tmp_path, 8), env=env)
    assert 4 <= first.num_episodes < 8 <= second.num_episodes < 10
    assert not torch.equal(_flat(first.model), _flat(second.model))  # taken at different points of training
    assert not torch.equal(_flat(second.model), _flat(agent.model))
    averaged = GRUA3C.load(snapshot_path(tmp_path, 8), env=env, averaged=True)
    assert not torch.equal(_flat(averaged.model), _flat(second.model))
    assert torch.load(snapshot_path(tmp_path, 8), weights_only=True)["optimizer"] is None  # weights only: small
    assert second.snapshot_every == 4  # the setting round-trips


@pytest.mark.parametrize("every", [-1, 2.5])
def test_bad_snapshot_every_raises(every):
    with pytest.raises(ValueError, match="snapshot_every"):
        GRUA3C(functools.partial(counting_env), hidden_size=4, snapshot_every=every)


def test_no_snapshots_by_default(tmp_path):
    agent = GRUA3C(functools.partial(counting_env), n_workers=1, hidden_size=4)
    agent.learn(total_episodes=3, log_dir=tmp_path, progress_bar=False)
    assert not (tmp_path / "snapshots").exists()
