"""The validated options of GRU-A3C / A3C (``navzoo.agents.a3c.config``) and the plug-in registry."""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from navzoo.agents.a3c.agent import A3C, GRUA3C
from navzoo.agents.a3c.config import (
    HP_KEYS,
    MODEL_KEYS,
    A3CConfig,
    ModelConfig,
    build_a3c_config,
    describe_options,
)
from navzoo.agents.a3c.heads import AUX_HEADS, aux_head
from navzoo.agents.a3c.model import ActorCritic

from .a3c_helpers import MovingBarColumnsEnv, MovingBarMoverEnv, counting_env

ROOT = Path(__file__).resolve().parents[2]
FIELDS = {f.name for f in dataclasses.fields(A3CConfig)}


def test_every_option_of_the_agent_presets_is_a_config_field():
    for name in ("a3c", "gru_a3c"):
        preset = OmegaConf.load(ROOT / "navzoo" / "zoo_configs" / "agent" / f"{name}.yaml")
        model = OmegaConf.to_container(preset)["model"]
        options = {k: v for k, v in model.items() if k != "_target_"}
        assert set(options) <= FIELDS, set(options) - FIELDS
        build_a3c_config(options)  # every preset value is in range


def test_hp_and_model_kwargs_keep_the_saved_keys_and_order():
    cfg = build_a3c_config({})
    assert list(cfg.hp()) == list(HP_KEYS) and list(cfg.model_kwargs()) == list(MODEL_KEYS)
    assert set(HP_KEYS) | set(MODEL_KEYS) <= FIELDS
    assert set(MODEL_KEYS) == {f.name for f in dataclasses.fields(ModelConfig)}
    for path in sorted((ROOT / "checkpoints" / "quad").glob("*/final_model.pt")):
        saved = torch.load(path, map_location="cpu", weights_only=True)["config"]
        assert set(saved["hp"]) <= set(HP_KEYS) and set(saved["model_kwargs"]) <= set(MODEL_KEYS), path


@pytest.mark.parametrize("kwargs, words", [
    ({"hidden_sizes": 8}, ["hidden_sizes", "unknown"]),
    ({"entropy_coef": -0.1}, ["entropy_coef=-0.1", "[0.0, 1000.0]"]),
    ({"weight_averaging": -0.1}, ["weight_averaging=-0.1", "[0.0, 1.0)"]),
    ({"learning_rate": 0.0}, ["learning_rate=0.0", "(0.0, 1.0]"]),
    ({"n_steps": 2.5}, ["n_steps=2.5", "integer"]),
    ({"layer_norm": 1}, ["layer_norm=1", "True or False"]),
    ({"eval_milestones": [0, 10]}, ["eval_milestones", "integers"]),
    ({"eval_level": 1.5}, ["eval_level=1.5", "None or"]),
    ({"value_loss": "l1"}, ["value_loss='l1'", "mse"]),
])
def test_bad_options_name_the_key_and_what_is_allowed(kwargs, words):
    with pytest.raises(ValueError) as info:
        GRUA3C(functools.partial(counting_env), **kwargs)
    for word in words:
        assert word in str(info.value)


def test_model_options_are_checked_by_the_model_config_too():
    env = counting_env()
    with pytest.raises(ValueError, match="unknown config key.*'hiden_size'"):
        ActorCritic(env.observation_space, env.action_space, hiden_size=8)
    with pytest.raises(ValueError, match=r"hidden_size=0 is out of range; allowed range is \[1, 65536\]"):
        ActorCritic(env.observation_space, env.action_space, hidden_size=0)


def test_class_defaults_numpy_scalars_and_optional_fields():
    assert GRUA3C(functools.partial(counting_env), hidden_size=4).model_kwargs["recurrent"] is True
    assert A3C(functools.partial(counting_env), hidden_size=4).model_kwargs["recurrent"] is False
    assert A3C(functools.partial(counting_env), hidden_size=4, recurrent=None).model_kwargs["recurrent"] is False
    agent = GRUA3C(functools.partial(counting_env), hidden_size=np.int64(4), gamma=np.float32(0.5),
                   snapshot_every=np.int64(3), eval_milestones=(20, 10.0), eval_level=2, level=3)
    assert agent.model_kwargs["hidden_size"] == 4 and type(agent.model_kwargs["hidden_size"]) is int
    assert agent.hp["gamma"] == 0.5 and agent.snapshot_every == 3 and agent.level == 3
    assert agent.eval_cfg == {"milestones": [10, 20], "episodes": 20, "level": 2, "seed_base": 5_000_000}
    assert isinstance(agent.config, A3CConfig) and agent.config.hp() == agent.hp


def test_describe_lists_every_field_with_its_allowed_values():
    table = describe_options()
    for name in FIELDS:
        assert f"| `{name}` |" in table
    assert "| `weight_averaging` | `0.0` | [0.0, 1.0) |" in table
    assert "| `exploration_std_final` | `None` | None or (0.0, 100.0] |" in table
    assert "| `eval_milestones` | `()` | integers in" in table


def test_each_aux_head_names_config_fields_and_is_registered_after_the_paper_layers():
    for head in AUX_HEADS:
        assert head.option in MODEL_KEYS and head.coef in FIELDS and aux_head(head.option) is head
    with pytest.raises(ValueError, match="no auxiliary head"):
        aux_head("reward_prediction")
    for env, option in ((MovingBarMoverEnv(), "mover_prediction"), (MovingBarColumnsEnv(), "mover_columns")):
        size = 2 if option == "mover_prediction" else 6
        torch.manual_seed(0)
        plain = ActorCritic(env.observation_space, env.action_space, hidden_size=8)
        torch.manual_seed(0)
        model = ActorCritic(env.observation_space, env.action_space, hidden_size=8, depth_prediction=6,
                            **{option: size})
        keys = list(model.state_dict())
        assert keys[:len(plain.state_dict())] == list(plain.state_dict())  # the heads come after, in order
        modules = [h.module for h in model.aux_heads]
        assert modules == ["depth_head", aux_head(option).module]
        for name, tensor in plain.state_dict().items():  # the same RNG draws for the paper's layers
            assert torch.equal(tensor, model.state_dict()[name])
