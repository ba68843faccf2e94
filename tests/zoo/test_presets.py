"""The canonical presets: few, flat, named by paper row, each equal to the research preset it replaces."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from hydra import compose, initialize_config_module
from omegaconf import OmegaConf

import navzoo.zoo_configs
from navzoo.zoo.cli import research_searchpath
from navzoo.zoo.results import LEGACY_NAMES

PRESETS = Path(navzoo.zoo_configs.__file__).parent / "experiment"
CANONICAL = sorted(str(p.relative_to(PRESETS).with_suffix("")) for p in PRESETS.rglob("*.yaml"))


def compose_cfg(*overrides):
    with initialize_config_module(config_module="navzoo.zoo_configs", version_base="1.3"):
        return compose("train", overrides=[*overrides, research_searchpath()])


def test_at_most_thirty_presets_each_a_paper_row_or_the_demo():
    assert len(CANONICAL) <= 30
    assert set(CANONICAL) == set(LEGACY_NAMES) | {"demo"}
    assert {p.split("/")[0] for p in CANONICAL} == {"nav_risk", "quad", "attitude", "demo"}


@pytest.mark.parametrize("name", CANONICAL)
def test_preset_is_flat_named_by_its_path_and_says_what_it_produced(name):
    text = (PRESETS / f"{name}.yaml").read_text()
    body = yaml.safe_load(text)
    assert body["name"] == name
    for entry in body.get("defaults", []):  # only config-group choices, no chains of presets
        (key,) = entry
        assert key.startswith("override /") and key.split("/")[1] in {"env", "agent", "wrappers", "callbacks"}
    if name != "demo":
        assert "# Produced: results/" in text


@pytest.mark.parametrize("name", sorted(LEGACY_NAMES))
def test_canonical_preset_composes_to_the_research_preset_it_replaces(name):
    """The numbers under a canonical row came from the legacy preset: the configs must agree."""
    new = OmegaConf.to_container(compose_cfg(f"experiment={name}"), resolve=True)
    old = OmegaConf.to_container(compose_cfg(f"experiment={LEGACY_NAMES[name]}"), resolve=True)
    assert new.pop("name") == name and old.pop("name") == LEGACY_NAMES[name]
    assert new == old


# a few hundred steps (or a few episodes) per kind of trainer
_SB3_NAV = ["agent.total_timesteps=300", "agent.model.learning_starts=100", "agent.model.buffer_size=2000",
            "env.n_envs=2", "callbacks.eval_freq=1000", "callbacks.n_eval_episodes=1", "callbacks.checkpoint_freq=300",
            "callbacks.final_eval_episodes=1", "callbacks.progress_bar=false"]
_A3C = ["agent.total_episodes=2", "agent.model.n_workers=1", "agent.model.hidden_size=16",
        "agent.evaluation.milestones=[2]", "agent.evaluation.episodes=1", "callbacks.final_eval_episodes=1",
        "callbacks.progress_bar=false"]
_SB3_QUAD = ["agent.total_episodes=2", "agent.evaluation.milestones=[2]", "agent.evaluation.episodes=1",
             "callbacks.final_eval_episodes=1", "callbacks.progress_bar=false", "callbacks.eval_freq=100000",
             "agent.model.n_steps=8"]
_GRAVITY = ["agent.data.sizes.train=32", "agent.data.sizes.val=16", "agent.data.sizes.test=16", "agent.epochs=1",
            "agent.batch_size=16", "env.kwargs.image_size=32", "callbacks.progress_bar=false"]


def _tiny(name: str, data_root) -> list[str]:
    if name.startswith("nav_risk/"):
        return _SB3_NAV
    if name in ("quad/a2c", "quad/recurrent_ppo"):
        return _SB3_QUAD + (["agent.model.batch_size=8"] if name == "quad/recurrent_ppo" else [])
    if name.startswith("quad/"):
        return _A3C
    return [*_GRAVITY, f"agent.data.root={data_root}"]


@pytest.fixture(scope="module")
def gravity_data(tmp_path_factory):
    return tmp_path_factory.mktemp("gravity_data")


@pytest.mark.parametrize("name", sorted(LEGACY_NAMES))
def test_canonical_preset_trains_from_the_installed_package(name, tmp_path, monkeypatch, gravity_data):
    """Outside a checkout (no experiments/ on the search path) every preset builds and learns a little."""
    from navzoo.zoo.train import run_training

    monkeypatch.chdir(tmp_path)
    assert research_searchpath() is None
    with initialize_config_module(config_module="navzoo.zoo_configs", version_base="1.3"):
        cfg = compose("train", overrides=[f"experiment={name}", f"run_root={tmp_path / 'runs'}",
                                          *_tiny(name, gravity_data)])
    result = run_training(cfg)
    run = tmp_path / "runs" / name / "0"
    assert (run / "config.yaml").is_file() and (run / "eval.json").is_file()
    assert any(run.glob("final_model.*"))
    assert ("success_rate" in result) != name.startswith("attitude/")
