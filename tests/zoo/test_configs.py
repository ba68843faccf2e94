"""The hydra config tree: every agent builds and learns on the native env; VecNormalize runs evaluate."""

from __future__ import annotations

import json

import pytest
from hydra import compose, initialize_config_module

from navzoo.agents.sb3 import algorithm_class, build_model
from navzoo.agents.sb3_vec import make_sb3_vec_env
from navzoo.zoo.evaluate import evaluate, spec_from_run

from ..zoo_helpers import navzoo, tiny

AGENTS = ["td3", "sac", "ppo", "a2c", "recurrent_ppo"]


def compose_cfg(*overrides):
    with initialize_config_module(config_module="navzoo.zoo_configs", version_base="1.3"):
        return compose("train", overrides=list(overrides))


@pytest.mark.parametrize("agent", AGENTS)
def test_every_agent_config_builds_and_learns(agent):
    cfg = compose_cfg(f"agent={agent}")
    venv = make_sb3_vec_env(cfg.env.id, n_envs=2, seed=0)
    model = build_model(cfg.agent, venv, seed=0)
    assert type(model) is algorithm_class(cfg.agent)
    steps = 2 * int(cfg.agent.model.get("n_steps", 32))
    model.learn(steps)
    assert model.num_timesteps >= steps


@pytest.mark.parametrize("experiment", ["quad/a2c", "quad/recurrent_ppo"])
def test_sb3_quad_baselines_run_on_an_episode_budget(tmp_path, experiment):
    navzoo("train", f"experiment={experiment}", f"run_root={tmp_path}", "agent.total_episodes=4",
           "agent.evaluation.milestones=[2]", "agent.evaluation.episodes=1", "callbacks.final_eval_episodes=1",
           "callbacks.progress_bar=false", "callbacks.eval_freq=100000", "agent.model.n_steps=8",
           *(["agent.model.batch_size=8"] if experiment == "quad/recurrent_ppo" else []))
    run = tmp_path / experiment / "0"  # runs/quad/a2c/0
    evaluations = json.loads((run / "evaluations.json").read_text())
    assert [e["milestone"] for e in evaluations] == [2] and (run / "final_model.zip").is_file()


def test_vec_normalize_run_is_evaluated_with_its_statistics(tmp_path):
    navzoo("train", *tiny(tmp_path, steps=400), "env.vec_normalize=true")
    run = tmp_path / "nav_risk" / "td3" / "0"
    assert (run / "vecnormalize.pkl").is_file()
    spec, env_kwargs, name, seed = spec_from_run(run)
    assert spec["vecnormalize"].endswith("vecnormalize.pkl")
    result, path = evaluate("nav_paper_small", spec, name, seed, env_kwargs, episodes=1, workers=0,
                            out_dir=tmp_path / "res", progress=False)
    assert json.loads(path.read_text())["cells"]["low_n4"]["episodes"] == 1
