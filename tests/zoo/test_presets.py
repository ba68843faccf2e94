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
