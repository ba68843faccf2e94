"""Back-propagation through time past the rollout boundary (``bptt_window``, ``BPTTWindow``)."""

from __future__ import annotations

import functools
import multiprocessing as mp

import pytest
import torch

from navzoo.agents.a3c import worker as a3c_worker
from navzoo.agents.a3c.agent import A3C, GRUA3C
from navzoo.agents.a3c.model import ActorCritic, to_tensor
from navzoo.agents.a3c.worker import BPTTWindow, run_update

from .a3c_helpers import CountingEnv, RecordingOptimizer, counting_env

HP = {"n_steps": 3, "gamma": 0.9, "entropy_coef": 0.01, "value_coef": 0.5, "max_grad_norm": 1e9, "seed": 0}


def _models():
    env = CountingEnv(terminate_at=None)
    torch.manual_seed(0)
    shared = ActorCritic(env.observation_space, env.action_space, recurrent=True, hidden_size=8)
    local = ActorCritic(env.observation_space, env.action_space, recurrent=True, hidden_size=8)
    return env, shared, local


def _state_after(model, observations, hidden):
    """The GRU state after feeding ``observations`` from ``hidden``."""
    for obs in observations:
        image, vector = to_tensor(model.layout, obs, batched=False)
        hidden = model(image, vector, hidden)[3]
    return hidden


def test_window_keeps_the_last_steps_and_their_states_and_replays_the_carried_state():
    env, shared, local = _models()
    opt = RecordingOptimizer(shared.parameters())  # never steps the weights: replays are exact
    window = BPTTWindow(5)
    obs, _ = env.reset()
    hidden = local.initial_state()
    seen = [obs]
    for _ in range(3):
        obs, hidden, *_ = run_update(local, shared, opt, env, obs, hidden, HP, window=window)
        seen.append(obs)
    assert len(window.steps_seen) == 5  # 9 steps played, the last 5 kept
    kept = [float(v[0, 0]) for _, v, _ in window.steps_seen]
    assert kept == pytest.approx([0.4, 0.5, 0.6, 0.7, 0.8])  # CountingEnv's obs = step / 10: steps 4-8
    assert all(not h.requires_grad for *_, h in window.steps_seen)
    with torch.no_grad():  # the stored state before step 4 is the state after observations 0-3
        start = _state_after(shared, [[0.0], [0.1], [0.2], [0.3]], shared.initial_state())
        torch.testing.assert_close(window.steps_seen[0][2], start)
        replayed = window.replay(local, hidden)
    torch.testing.assert_close(replayed, hidden.detach())  # same weights: the re-run gives the carried state


def test_window_gradient_reaches_the_gru_but_not_the_heads():
    grads = {}
    for steps in (0, 6):
        env, shared, local = _models()
        opt = RecordingOptimizer(shared.parameters())
        window = BPTTWindow(steps)
        obs, _ = env.reset()
        hidden = local.initial_state()
        torch.manual_seed(7)
        for _ in range(3):  # the same samples both times (same seed, weights never stepped)
            obs, hidden, *_ = run_update(local, shared, opt, env, obs, hidden, HP, window=window)
        grads[steps] = dict(zip([n for n, _ in shared.named_parameters()], opt.grads[-1]))
    for name in ("mean.weight", "value.weight", "log_std"):  # the heads see the same features either way
        torch.testing.assert_close(grads[6][name], grads[0][name])
    for name in ("core.weight_hh", "core.weight_ih", "dense.0.weight"):
        assert not torch.allclose(grads[6][name], grads[0][name])  # the window adds the earlier steps' paths


def test_window_is_cleared_at_an_episode_end():
    env = CountingEnv(terminate_at=4)
    torch.manual_seed(0)
    shared = ActorCritic(env.observation_space, env.action_space, recurrent=True, hidden_size=8)
    local = ActorCritic(env.observation_space, env.action_space, recurrent=True, hidden_size=8)
    window = BPTTWindow(10)
    obs, _ = env.reset()
    obs, hidden, done, *_ = run_update(local, shared, RecordingOptimizer(shared.parameters()), env, obs,
                                       local.initial_state(), HP, window=window)
    assert done is None and len(window.steps_seen) == 3
    obs, hidden, done, n, *_ = run_update(local, shared, RecordingOptimizer(shared.parameters()), env, obs, hidden,
                                          HP, window=window)
    assert done is not None and n == 1 and window.steps_seen == []
    assert torch.equal(window.replay(local, local.initial_state()), local.initial_state())


@pytest.mark.parametrize("steps", [-1, 2.5, True, "10"])
def test_bad_window_sizes_raise(steps):
    with pytest.raises(ValueError, match=f"bptt_window={steps!r}"):
        BPTTWindow(steps)
    with pytest.raises(ValueError, match="bptt_window"):
        GRUA3C(functools.partial(counting_env), hidden_size=8, bptt_window=steps)


def test_window_needs_a_recurrent_core():
    with pytest.raises(ValueError, match="bptt_window=4 needs a recurrent model"):
        A3C(functools.partial(counting_env), bptt_window=4)
    with pytest.raises(ValueError, match="bptt_window=4 needs a recurrent model"):
        GRUA3C(functools.partial(counting_env), recurrent=False, bptt_window=4)


def test_agent_trains_with_a_window_and_round_trips_it(tmp_path):
    agent = GRUA3C(functools.partial(counting_env), n_workers=1, n_steps=2, hidden_size=8, bptt_window=4)
    agent.learn(total_episodes=6, log_dir=tmp_path, progress_bar=False)
    assert agent.num_episodes >= 6
    agent.save(tmp_path / "a.pt")
    assert GRUA3C.load(tmp_path / "a.pt", env=functools.partial(counting_env)).hp["bptt_window"] == 4


@pytest.mark.parametrize("steps", [0, 4])
def test_worker_carries_one_window_of_its_size_across_updates(monkeypatch, steps):
    seen = []
    counters = {"steps": mp.Value("q", 0), "episodes": mp.Value("q", 0), "level": mp.Value("i", 1)}
    stop = mp.Event()
    real_update = a3c_worker.run_update

    def spy(*args, **kwargs):
        window = kwargs.get("window")
        seen.append((window, None if window is None else len(window.steps_seen)))
        if len(seen) == 3:
            stop.set()
        return real_update(*args, **kwargs)

    monkeypatch.setattr(a3c_worker, "run_update", spy)
    monkeypatch.setattr(a3c_worker, "_quiet_child", lambda: None)
    factory = functools.partial(counting_env, terminate_at=None)
    env = factory()
    shared = ActorCritic(env.observation_space, env.action_space, recurrent=True, hidden_size=8)
    optimizer = torch.optim.SGD(shared.parameters(), lr=0.0)
    queue = mp.SimpleQueue()
    a3c_worker.worker_main(0, {"factory": factory}, {"recurrent": True, "hidden_size": 8},
                           {**HP, "learning_rate": 0.0, "bptt_window": steps}, shared, optimizer, counters, stop,
                           queue)
    assert queue.empty(), queue.get()  # no worker error
    if steps == 0:
        assert [w for w, _ in seen] == [None] * 3
    else:
        assert len({id(w) for w, _ in seen}) == 1 and seen[0][0].steps == 4
        assert [n for _, n in seen] == [0, 3, 4]  # filled by the n = 3 rollouts, capped at 4
