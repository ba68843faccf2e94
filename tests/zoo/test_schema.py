"""Typed configs (``navzoo.zoo.schema``): bad overrides fail at compose time, presets compose as before."""

from __future__ import annotations

import dataclasses
import inspect
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_module
from hydra.core.config_store import ConfigStore
from hydra.errors import ConfigCompositionException
from omegaconf import OmegaConf

import navzoo.zoo_configs
from navzoo.zoo import schema
from navzoo.zoo.cli import research_searchpath

from ..zoo_helpers import ROOT, tiny

PRESETS = Path(navzoo.zoo_configs.__file__).parent / "experiment"
CANONICAL = sorted(str(p.relative_to(PRESETS).with_suffix("")) for p in PRESETS.rglob("*.yaml"))
RESEARCH = sorted(p.stem for p in (ROOT / "experiments").glob("*/configs/experiment/*.yaml"))
SEARCHPATH = research_searchpath(ROOT / "experiments")

AGENT_SCHEMAS = {"sb3": {schema.SB3AgentSchema}, "a3c": {schema.GRUA3CAgentSchema, schema.A3CAgentSchema},
                 "gravity_cnn": {schema.GravityAgentSchema}}
#: the keys a schema adds to a preset that leaves them out, with their values (the consumers' defaults)
ADDED_DEFAULTS = {"agent.kind": "sb3", "agent.total_episodes": None, "agent.evaluation": None,
                  "agent.curriculum.rehearse": 0.0}


def compose_cfg(*overrides: str, hydra: bool = False):
    with initialize_config_module(config_module="navzoo.zoo_configs", version_base="1.3"):
        return compose("train", overrides=[*overrides, SEARCHPATH], return_hydra_config=hydra)


def composition_error(*overrides: str) -> str:
    """The message (with its cause's, as hydra prints them) of a composition that must fail."""
    with pytest.raises(ConfigCompositionException) as info:
        schema.check_overrides(compose_cfg(*overrides, hydra=True))
    exc = info.value
    return f"{exc}\n{exc.__cause__ or ''}"


@pytest.fixture
def untyped():
    """The config tree without its schemas (each replaced by an empty node), as it composed before them."""
    store = ConfigStore.instance()
    for group, name in schema.SCHEMAS:
        store.store(group=group, name=name, node={})
    try:
        yield
    finally:
        schema.register()


# --- bad overrides ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("overrides, key", [
    (["seed=abc"], "seed"),
    (["env.n_envs=2.7"], "env.n_envs"),
    (["agent.total_timesteps=ten"], "agent.total_timesteps"),
    (["callbacks.eval_freq=1.5"], "callbacks.eval_freq"),
    (["callbacks.bogus=1"], "callbacks.bogus"),
    (["curriculum=[{until: soon}]"], "until"),  # a whole list: OmegaConf names the item key
    (["experiment=quad/a2c", "agent.evaluation.milestones=[x]"], "agent.evaluation.milestones[0]"),
    (["experiment=quad/gru_a3c", "agent.model.n_workers=1.5"], "agent.model.n_workers"),
    (["experiment=quad/gru_a3c", "agent.model.hidden_sise=16"], "agent.model.hidden_sise"),
    (["experiment=quad/a3c", "agent.model.bptt_window=4"], "agent.model.bptt_window"),  # GRU-A3C only
    (["experiment=quad/gru_a3c_cl", "agent.curriculum.window=many"], "agent.curriculum.window"),
    (["experiment=attitude/gravity_mle", "agent.epochs=2.5"], "agent.epochs"),
    (["experiment=attitude/gravity_mle", "agent.data.sizes.train=big"], "agent.data.sizes.train"),
])
def test_wrong_type_or_unknown_override_fails_at_compose_time_naming_the_key(overrides, key):
    with pytest.raises(ConfigCompositionException) as info:
        compose_cfg(*overrides)
    assert f"full_key: {key}" in str(info.value.__cause__)


@pytest.mark.parametrize("override", ["resume=off", "resume=on", "resume=no", "resume=yes", "resume=0", "resume=1",
                                      "resume='true'", "callbacks.progress_bar=no", "env.vec_normalize=on",
                                      "env.normalize_kwargs.norm_obs=off"])
def test_bool_override_takes_true_or_false_only(override):
    key, value = override.split("=")
    message = composition_error(override)
    assert message.startswith(f"Error in override {override}: {key} takes true or false, not ")
    assert value.strip("'") in message and len(message.strip().splitlines()) == 1


@pytest.mark.parametrize("overrides", [["experiment=attitude/gravity_mle", "agent.model.faithful=off"],
                                       ["experiment=quad/gru_a3c", "agent.model.layer_norm=n"]])
def test_bool_keys_of_each_agent_kind_are_strict_too(overrides):
    assert f"{overrides[1].split('=')[0]} takes true or false" in composition_error(*overrides)


def test_added_key_goes_into_an_open_dict_only():
    assert "'bogus' is not a key of CallbacksSchema" in composition_error("+callbacks.bogus=1")
    assert "'bogus' is not a key of GRUA3CModelSchema" in composition_error("experiment=quad/gru_a3c",
                                                                            "+agent.model.bogus=1")
    cfg = compose_cfg("+env.kwargs.speed_limit=2", "+agent.model.policy_kwargs.ortho_init=false", hydra=True)
    schema.check_overrides(cfg)  # env keywords and SB3 keywords are checked by the env and by SB3
    assert cfg.env.kwargs.speed_limit == 2 and cfg.agent.model.policy_kwargs.ortho_init is False


@pytest.mark.parametrize("sweep, message", [
    (["seed=0,abc"], "seed='abc': Value 'abc' of type 'str' could not be converted to Integer"),
    (["resume=true,off"], "resume takes true or false, not 'off'"),
    (["seed=0,1", "env.n_envs=1,2.5"], "env.n_envs=2.5"),
    (["callbacks.bogus=1,2"], "Key 'bogus' not in 'CallbacksSchema'"),
])
def test_each_swept_value_is_checked_before_the_sweep_starts(sweep, message):
    cfg = compose_cfg(hydra=True)  # -m composes without the swept values
    with pytest.raises(ConfigCompositionException, match=message):
        schema.check_overrides(cfg, sweep)


def test_valid_sweeps_pass_the_check():
    cfg = compose_cfg(hydra=True)
    for sweep in (["seed=0,1,2"], ["seed=range(0,3)", "resume=false"], ["agent.model.learning_rate=1e-3,3e-4"],
                  ["experiment=quad/a3c,quad/gru_a3c", "agent.model.n_workers=1,2"]):  # per job: each job's schema
        schema.check_overrides(cfg, sweep)


def test_valid_overrides_compose_to_their_values():
    overrides = ["resume=false", "seed=3", "env.n_envs=4", "callbacks.progress_bar=true", "env.vec_normalize=TRUE",
                 "agent.model.learning_rate=3e-4", "seed=3"]
    cfg = compose_cfg(*overrides, hydra=True)
    schema.check_overrides(cfg)
    assert cfg.resume is False and cfg.seed == 3 and cfg.env.n_envs == 4 and cfg.callbacks.progress_bar is True
    assert cfg.env.vec_normalize is True and cfg.agent.model.learning_rate == 3e-4
    assert compose_cfg("resume=true").resume is True


def _run_cli(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "HYDRA_FULL_ERROR": "0"}
    return subprocess.run([sys.executable, "-m", "navzoo.zoo.cli", "train", *args, *tiny(tmp_path / "runs")],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("args, first_line", [
    (["resume=off"], "Error in override resume=off: resume takes true or false, not 'off'"),
    (["seed=abc"], "Error merging override seed=abc"),
    (["env.n_envs=2.7"], "Error merging override env.n_envs=2.7"),
    (["-m", "seed=0,abc"], "Error in override seed=0,abc: seed='abc'"),
])
def test_cli_fails_before_making_any_folder(tmp_path, args, first_line):
    out = _run_cli(tmp_path, *args)
    assert out.returncode == 1, out.stdout[-2000:] + out.stderr[-2000:]
    assert out.stderr.startswith(first_line), out.stderr
    assert "Traceback" not in out.stderr
    key = args[-1].split("=")[0]
    assert f"full_key: {key}" in out.stderr or f"{key} takes" in out.stderr or f"{key}=" in out.stderr
    assert list(tmp_path.iterdir()) == []  # no run folder, no sweep folder, no log


# --- presets ---------------------------------------------------------------------------------------------------

def _compare(before, after, path: str, problems: list[str]) -> None:
    """Every key/value of ``before`` (same type) in ``after``; keys only ``after`` has must be ADDED_DEFAULTS."""
    if isinstance(before, dict) and isinstance(after, dict):
        for k in before.keys() - after.keys():
            problems.append(f"{path}{k} lost")
        for k in after.keys() - before.keys():
            default = ADDED_DEFAULTS.get(f"{path}{k}", ...)
            if type(default) is not type(after[k]) or default != after[k]:
                problems.append(f"{path}{k}={after[k]!r} added")
        for k in before.keys() & after.keys():
            _compare(before[k], after[k], f"{path}{k}.", problems)
    elif isinstance(before, list) and isinstance(after, list) and len(before) == len(after):
        for i, (b, a) in enumerate(zip(before, after)):
            _compare(b, a, f"{path}{i}.", problems)
    elif type(before) is not type(after) or before != after:
        problems.append(f"{path[:-1]}: {before!r} -> {after!r}")


@pytest.mark.parametrize("name", CANONICAL + RESEARCH)
def test_preset_composes_under_the_schema_to_the_values_it_had(name, untyped):
    before = OmegaConf.to_container(compose_cfg(f"experiment={name}"), resolve=True)
    schema.register()
    cfg = compose_cfg(f"experiment={name}")
    assert OmegaConf.get_type(cfg) is schema.TrainSchema
    assert OmegaConf.get_type(cfg.agent) in AGENT_SCHEMAS[cfg.agent.get("kind", "sb3")]
    assert OmegaConf.get_type(cfg.env) in (schema.EnvSchema, schema.VecEnvSchema)
    assert OmegaConf.get_type(cfg.callbacks) is schema.CallbacksSchema
    problems: list[str] = []
    _compare(before, OmegaConf.to_container(cfg, resolve=True), "", problems)
    assert not problems


def test_the_comparison_sees_a_changed_or_added_value():
    problems: list[str] = []
    _compare({"agent": {"n": 1}, "seed": 0}, {"agent": {"n": 1.0, "kind": "sb3", "x": None}, "seed": 0}, "", problems)
    assert sorted(problems) == ["agent.n: 1 -> 1.0", "agent.x=None added"]


def test_default_experiment_keys_do_not_leak_onto_another_agent_kind():
    """``agent=gru_a3c`` alone keeps the default SB3 preset, whose ``total_timesteps`` A3C has no use for."""
    with pytest.raises(ConfigCompositionException) as info:
        compose_cfg("agent=gru_a3c")
    assert "'experiment/nav_risk/td3'" in str(info.value) and "full_key: agent.total_timesteps" in str(info.value)
    assert compose_cfg("agent=gru_a3c", "env=quad", "experiment=quad/gru_a3c").agent.kind == "a3c"


# --- the schemas mirror what consumes the config -----------------------------------------------------------------

def test_a3c_model_schema_is_a3c_config_without_the_keys_the_trainer_sets():
    from navzoo.agents.a3c.config import A3CConfig, build_a3c_config

    fields = {f.name for f in dataclasses.fields(A3CConfig)}
    gru = {f.name for f in dataclasses.fields(schema.GRUA3CModelSchema)} - {"_target_"}
    assert gru == fields - set(schema.A3C_TRAINER_KEYS) - set(schema.A3C_HIDDEN_KEYS)
    assert {f.name for f in dataclasses.fields(schema.A3CModelSchema)} == gru - {"bptt_window"} | {"_target_"}
    for name, recurrent in (("quad/gru_a3c_cl_mpred", True), ("quad/a3c", False)):
        model = OmegaConf.to_container(compose_cfg(f"experiment={name}").agent.model)
        model.pop("_target_")
        assert build_a3c_config(model, recurrent_default=recurrent).recurrent is recurrent


def test_gravity_model_schema_mirrors_gravity_net_keywords():
    from navzoo.estimators.attitude.gravity_net import GravityNet

    params = inspect.signature(GravityNet.__init__).parameters
    for f in dataclasses.fields(schema.GravityModelSchema):
        assert params[f.name].default == f.default, f.name
        assert params[f.name].annotation in (f.type, f.type.__name__), f.name


def test_curriculum_schema_mirrors_level_curriculum_keywords():
    from navzoo.callbacks.curriculum import LevelCurriculum

    params = dict(inspect.signature(LevelCurriculum.__init__).parameters)
    params.pop("self"), params.pop("start")
    defaults = {f.name: f.default if f.default_factory is dataclasses.MISSING else f.default_factory()
                for f in dataclasses.fields(schema.LevelCurriculumSchema)}
    assert defaults == {k: list(p.default) if isinstance(p.default, tuple) else p.default for k, p in params.items()}
