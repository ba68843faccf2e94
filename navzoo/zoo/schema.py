"""Typed schemas of the ``navzoo train`` config: hydra structured configs and a check of the overrides.

What is checked: every section of the run config has a dataclass schema here, registered in
hydra's ConfigStore (:func:`register`, run when hydra imports ``navzoo.zoo_configs``) and
named by the yaml files of ``navzoo/zoo_configs`` in their defaults lists (``train.yaml``:
``/schema/train@_here_``, ``agent/td3.yaml``: ``/schema/agent/sb3@_here_``, ...). Hydra merges
each yaml file, each experiment preset and each command-line override onto the typed nodes,
so a wrong type (``seed=abc``, ``env.n_envs=2.7``, ``agent.total_timesteps=ten``,
``callbacks.eval_freq=1.5``) or an unknown key (``callbacks.bogus=1``, a typo in a preset)
fails while the config is composed, with hydra's message naming the key, before hydra makes
any run folder.

Why: the overrides were untyped, so ``env.n_envs=2.7`` trained with 2 envs, ``seed=abc``
failed deep inside a trainer after the run folder was made, and a misspelt key in a preset
was silently ignored.

Booleans are stricter than OmegaConf's: OmegaConf turns ``'off'``, ``'no'``, ``'y'`` or ``0``
into a bool, and before the schema ``resume=off`` was the (truthy) string ``'off'``. The hydra
callback :class:`OverrideCheck` (``hydra.callbacks`` in ``train.yaml``) runs
:func:`check_overrides` after composition and before hydra creates the run folder (or, for
``-m``, the sweep folder): an override of a bool key must be ``true`` or ``false``, anything
else fails in one line naming the key and the value. For ``-m`` it also tries each value of
a swept key against the schema (hydra composes those per job, after the sweep folder exists).

The sections and their schemas (the consumers' own validation still applies: env keywords
by the env's config, A3C ranges by ``A3CConfig``, SB3 keywords by SB3):

- the top level, :class:`TrainSchema`; ``curriculum`` entries, :class:`CurriculumStageSchema`;
- ``env``: :class:`EnvSchema` (``env/gravity.yaml``) or :class:`VecEnvSchema` (with the SB3
  ``VecNormalize`` options: ``env/nav2d.yaml``, ``env/quad.yaml``); ``env.kwargs`` is open;
- ``callbacks``: :class:`CallbacksSchema`;
- ``agent``: :class:`SB3AgentSchema` (``model`` is an open dict with ``_target_``, the SB3
  class's keywords), :class:`GRUA3CAgentSchema` and :class:`A3CAgentSchema` (``model``
  generated from ``navzoo.agents.a3c.config.A3CConfig``: its fields and types, one source of
  truth) or :class:`GravityAgentSchema` (``model`` mirrors ``GravityNet``'s keywords).

A schema gives a default only to keys a config may leave out, and then the consumer's own
default (``agent.kind``: ``sb3`` for the SB3 algorithms; ``agent.total_episodes`` and
``agent.evaluation``: None for SB3, as the trainer reads an absent key; ``rehearse`` of an A3C
curriculum: 0.0, ``LevelCurriculum``'s), so every preset composes to the values it had, plus
those keys (``tests/zoo/test_schema.py`` composes each preset with and without the schemas).
"""

import copy
import dataclasses
import sys
import typing
from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import Override
from hydra.errors import ConfigCompositionException
from hydra.experimental.callback import Callback
from omegaconf import MISSING, DictConfig, ListConfig, OmegaConf, open_dict
from omegaconf.errors import OmegaConfBaseException
from omegaconf.nodes import BooleanNode

from navzoo.agents.a3c.config import A3CConfig

__all__ = ["TrainSchema", "CurriculumStageSchema", "EnvSchema", "VecEnvSchema", "NormalizeSchema",
           "CallbacksSchema", "EvaluationSchema", "A3CEvaluationSchema", "SB3AgentSchema", "LevelCurriculumSchema",
           "GRUA3CModelSchema", "A3CModelSchema", "GRUA3CAgentSchema", "A3CAgentSchema", "GravityModelSchema",
           "AugmentationSchema", "RejectionSchema", "SplitsSchema", "DataSchema", "GravityAgentSchema",
           "A3C_TRAINER_KEYS", "A3C_HIDDEN_KEYS", "SCHEMAS", "register", "check_overrides", "OverrideCheck"]


# --- env, callbacks, top level ------------------------------------------------------------------------------------

@dataclass
class EnvSchema:
    """``env``: a registered env id, the number of training envs and its ``gym.make`` keywords (open: the
    env's own config validates them)."""

    id: str = MISSING
    n_envs: int = MISSING
    kwargs: dict[str, Any] = field(default_factory=dict)


@dataclass
class NormalizeSchema:
    """``env.normalize_kwargs``: the ``VecNormalize`` options the zoo sets."""

    norm_obs: bool = MISSING
    norm_reward: bool = MISSING


@dataclass
class VecEnvSchema(EnvSchema):
    """``env`` of the envs SB3 trains on: also whether to wrap them in ``VecNormalize``, and how."""

    vec_normalize: bool = MISSING
    normalize_kwargs: NormalizeSchema = field(default_factory=NormalizeSchema)


@dataclass
class CallbacksSchema:
    """``callbacks``: evaluation during training, checkpoints, the final evaluation and logging."""

    eval_freq: int = MISSING
    n_eval_episodes: int = MISSING
    eval_seed: int = MISSING
    checkpoint_freq: int = MISSING
    keep_checkpoints: int = MISSING
    final_eval_episodes: int = MISSING
    progress_bar: bool = MISSING
    log_window: int = MISSING
    # further SB3 callbacks of the SB3 trainer, each {_target_: dotted.class, ...its keywords}
    # (``wrappers/slam.yaml`` adds ``navzoo.callbacks.SlamMetricsCallback``)
    extra: list[dict[str, Any]] = field(default_factory=list)


@dataclass
class CurriculumStageSchema:
    """One stage of the SB3 curriculum of worlds: env keywords until a fraction of ``total_timesteps``."""

    until: float = MISSING
    kwargs: dict[str, Any] = field(default_factory=dict)


@dataclass
class TrainSchema:
    """The top level of the run config (``train.yaml``); the sections have schemas of their own, picked by
    the config group files (the agent's depends on its kind)."""

    seed: int = MISSING
    run_root: str = MISSING
    name: str = MISSING
    resume: bool = MISSING
    torch_threads: int = MISSING
    curriculum: list[CurriculumStageSchema] = field(default_factory=list)
    env: Any = MISSING
    agent: Any = MISSING
    wrappers: list[dict[str, Any]] = field(default_factory=list)  # {_target_: dotted.path, ...its keywords}
    callbacks: Any = MISSING


# --- agents -------------------------------------------------------------------------------------------------------

@dataclass
class EvaluationSchema:
    """``agent.evaluation``: deterministic episodes on one level at each episode milestone (SB3: 50 episodes
    by default, as ``trainers/sb3.py`` reads an absent key)."""

    level: int | None = None
    episodes: int = 50
    milestones: list[int] = field(default_factory=list)


@dataclass
class A3CEvaluationSchema(EvaluationSchema):
    """``agent.evaluation`` of the A3C family (``trainers/a3c.py``: 20 episodes by default)."""

    episodes: int = 20


@dataclass
class SB3AgentSchema:
    """``agent`` of the SB3 algorithms (``agent/{td3,sac,ppo,a2c,recurrent_ppo}.yaml``).

    ``model`` holds ``_target_`` (the SB3 class) and its keywords, which SB3 checks. A budget in episodes
    (``total_episodes``, with milestone ``evaluation``) is optional; ``total_timesteps`` is always needed.
    """

    name: str = MISSING
    kind: str = "sb3"
    total_timesteps: int = MISSING
    action_noise_sigma: float = 0.0
    model: dict[str, Any] = MISSING
    total_episodes: int | None = None
    evaluation: EvaluationSchema | None = None


@dataclass
class LevelCurriculumSchema:
    """``agent.curriculum`` of the A3C family: ``navzoo.callbacks.LevelCurriculum``'s keywords and defaults
    (``start`` is the env's ``level``)."""

    levels: list[int] = field(default_factory=lambda: [1, 2, 3, 4])
    promote: float = 0.8
    demote: float | None = None
    window: int = 50
    rehearse: float = 0.0


#: ``A3CConfig`` fields the a3c trainer sets itself: from ``seed``, ``env.kwargs.level``, ``agent.evaluation``
#: and ``callbacks.eval_seed``
A3C_TRAINER_KEYS = ("seed", "level", "eval_milestones", "eval_episodes", "eval_level", "eval_seed_base")
#: ``A3CConfig`` fields the zoo does not expose: ``recurrent`` is the class's (GRUA3C or A3C), ``log_window``
#: keeps its default
A3C_HIDDEN_KEYS = ("recurrent", "log_window")


def _a3c_model_schema(name: str, exclude: tuple[str, ...], doc: str) -> type:
    """A dataclass with ``_target_`` and the fields of ``A3CConfig`` (their types and defaults) but ``exclude``."""
    hints = typing.get_type_hints(A3CConfig)
    fields = [("_target_", str, field(default=MISSING))]
    fields += [(f.name, hints[f.name], field(default=f.default)) for f in dataclasses.fields(A3CConfig)
               if f.name not in exclude]
    cls = dataclasses.make_dataclass(name, fields)
    cls.__module__, cls.__doc__ = __name__, doc
    return cls


GRUA3CModelSchema = _a3c_model_schema(
    "GRUA3CModelSchema", A3C_TRAINER_KEYS + A3C_HIDDEN_KEYS,
    "``agent.model`` of GRU-A3C: ``_target_`` and ``A3CConfig``'s options (ranges checked by it).")
A3CModelSchema = _a3c_model_schema(
    "A3CModelSchema", A3C_TRAINER_KEYS + A3C_HIDDEN_KEYS + ("bptt_window",),
    "``agent.model`` of A3C: as GRU-A3C's but ``bptt_window`` (its dense core keeps no state).")


@dataclass
class GRUA3CAgentSchema:
    """``agent`` of GRU-A3C (``agent/gru_a3c.yaml``): an episode budget, the model, an optional level
    curriculum and the milestone evaluations."""

    name: str = MISSING
    kind: str = "a3c"
    total_episodes: int = MISSING
    model: GRUA3CModelSchema = field(default_factory=GRUA3CModelSchema)
    curriculum: LevelCurriculumSchema | None = None
    evaluation: A3CEvaluationSchema = field(default_factory=A3CEvaluationSchema)


@dataclass
class A3CAgentSchema(GRUA3CAgentSchema):
    """``agent`` of the feed-forward A3C (``agent/a3c.yaml``)."""

    model: A3CModelSchema = field(default_factory=A3CModelSchema)


@dataclass
class GravityModelSchema:
    """``agent.model`` of the gravity CNN: ``GravityNet``'s keywords and defaults (``image_size`` comes from
    ``env.kwargs``; ``pool`` keeps its default)."""

    head: str = "mle"
    width: int = 32
    hidden: int = 256
    dropout: float = 0.1
    nll_beta: float = 0.0
    faithful: bool = False


@dataclass
class AugmentationSchema:
    """``agent.augmentation``: flips, in-plane rotations and pitch homographies of the training frames."""

    enabled: bool = MISSING
    flip_p: float = MISSING
    max_roll_deg: float = MISSING
    max_pitch_deg: float = MISSING
    fov_deg: float = MISSING


@dataclass
class RejectionSchema:
    """``agent.rejection``: the covariance threshold of rejected frames, or the validation fraction kept."""

    threshold: float = MISSING
    keep: float | None = None


@dataclass
class SplitsSchema:
    """One integer per dataset split."""

    train: int = MISSING
    val: int = MISSING
    test: int = MISSING


@dataclass
class DataSchema:
    """``agent.data``: where the frame dataset lives, its split sizes and seeds."""

    root: str = MISSING
    sizes: SplitsSchema = field(default_factory=SplitsSchema)
    seeds: SplitsSchema = field(default_factory=SplitsSchema)


@dataclass
class GravityAgentSchema:
    """``agent`` of the supervised gravity CNN (``agent/gravity_cnn.yaml``)."""

    name: str = MISSING
    kind: str = "gravity_cnn"
    model: GravityModelSchema = field(default_factory=GravityModelSchema)
    epochs: int = MISSING
    batch_size: int = MISSING
    learning_rate: float = MISSING
    weight_decay: float = MISSING
    max_grad_norm: float = MISSING
    augmentation: AugmentationSchema = field(default_factory=AugmentationSchema)
    rejection: RejectionSchema = field(default_factory=RejectionSchema)
    data: DataSchema = field(default_factory=DataSchema)


#: ConfigStore ``(group, name) -> schema``; the yaml files name them in their defaults lists
SCHEMAS: dict[tuple[str, str], type] = {
    ("schema", "train"): TrainSchema,
    ("schema/env", "env"): EnvSchema,
    ("schema/env", "vec_env"): VecEnvSchema,
    ("schema/callbacks", "callbacks"): CallbacksSchema,
    ("schema/agent", "sb3"): SB3AgentSchema,
    ("schema/agent", "gru_a3c"): GRUA3CAgentSchema,
    ("schema/agent", "a3c"): A3CAgentSchema,
    ("schema/agent", "gravity_cnn"): GravityAgentSchema,
}


def register() -> None:
    """Store the schemas in hydra's ConfigStore (idempotent)."""
    store = ConfigStore.instance()
    for (group, name), node in SCHEMAS.items():
        store.store(group=group, name=name, node=node, provider="navzoo")


# --- the override check -------------------------------------------------------------------------------------------

def _node(cfg: DictConfig, key: str) -> tuple[Any, str, Any]:
    """``(parent, last key, node)`` at dotted ``key`` of ``cfg``; the node (or the parent) is None when absent."""
    parent_key, _, last = key.rpartition(".")
    parent = OmegaConf.select(cfg, parent_key, throw_on_missing=False) if parent_key else cfg
    if isinstance(parent, ListConfig):
        index = int(last) if last.lstrip("-").isdigit() else None
        ok = index is not None and -len(parent) <= index < len(parent)
        return parent, last, parent._get_node(index) if ok else None
    if isinstance(parent, DictConfig):
        return parent, last, parent._get_node(last)
    return None, last, None


def _fail(override: Override, reason: str) -> ConfigCompositionException:
    """The one-line error of a bad override."""
    return ConfigCompositionException(f"Error in override {override.input_line}: {reason}")


def _check_added_key(cfg: DictConfig, override: Override) -> None:
    """``+key=value`` adds to an open dict (``env.kwargs``, an SB3 ``agent.model``), never to a schema."""
    parent, last, _ = _node(cfg, override.key_or_group)
    schema = OmegaConf.get_type(parent) if isinstance(parent, DictConfig) else None
    if schema is not None and dataclasses.is_dataclass(schema) \
            and last not in {f.name for f in dataclasses.fields(schema)}:
        raise _fail(override, f"{override.key_or_group}: '{last}' is not a key of {schema.__name__} "
                              f"(the schema of {override.key_or_group.rpartition('.')[0] or 'the config'})")


def _apply(cfg: DictConfig, override: Override, value: Any) -> None:
    """Set one value of a swept ``override`` on ``cfg`` as hydra will for its job (one line naming the key)."""
    key = override.key_or_group
    try:
        OmegaConf.update(cfg, key, value, merge=True, force_add=override.is_add() or override.is_force_add())
    except (OmegaConfBaseException, AssertionError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise _fail(override, f"{key}={value!r}: {reason}") from None


def check_overrides(cfg: DictConfig, overrides: list[str] | None = None) -> None:
    """Raise ``ConfigCompositionException`` (one line, naming the key) for a bad override of ``cfg``.

    ``cfg``: a composed config; ``overrides``: its command line (default: ``cfg.hydra.overrides.task``,
    for a config composed with its hydra node). Checks what composition lets through:

    - a bool key takes ``true`` or ``false`` only (OmegaConf would read ``off``, ``no`` or ``0`` as False);
    - ``+key=value`` adds to an open dict only, not an unknown key to a schema (``+callbacks.bogus=1``);
    - with ``-m``, each value of a swept key fits the schema (hydra composes them only per job, once the
      sweep folder exists); skipped when a config group is swept too, as each job's schema may differ.
    """
    if overrides is None:
        overrides = list(cfg.hydra.overrides.task)
    parsed = OverridesParser.create().parse_overrides(list(overrides))
    choices = set(cfg.hydra.runtime.choices) if "hydra" in cfg else set()
    is_group = [o.key_or_group in choices or o.package is not None for o in parsed]
    group_sweep = any(g and o.is_sweep_override() for o, g in zip(parsed, is_group))
    trial = None  # the config the swept values are tried on
    for o, group in zip(parsed, is_group):
        if group or o.is_delete() or o.is_hydra_override():
            continue
        target = cfg
        if o.is_sweep_override():
            if group_sweep or not o.is_discrete_sweep():
                continue
            if trial is None:
                trial = copy.deepcopy(cfg)
                if "hydra" in trial:
                    with open_dict(trial):
                        del trial["hydra"]
            items = [Override._convert_value(v) for v in o.sweep_iterator()]
            for item in items:
                _apply(trial, o, item)
            target = trial
        else:
            items = [o.value()]
        if o.is_add() or o.is_force_add():
            _check_added_key(target, o)
        if isinstance(_node(target, o.key_or_group)[2], BooleanNode):
            for item in items:
                if not isinstance(item, bool):
                    raise _fail(o, f"{o.key_or_group} takes true or false, not {item!r}")


class OverrideCheck(Callback):
    """Hydra callback: :func:`check_overrides` before hydra creates the run (or sweep) folder.

    A bad override prints its one-line message and exits with status 1 (``SystemExit``: hydra turns the
    exceptions a callback raises into warnings and carries on).
    """

    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        _check_or_exit(config)

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        _check_or_exit(config)


def _check_or_exit(config: DictConfig) -> None:
    """:func:`check_overrides`; a bad override prints its message to stderr and exits with status 1."""
    try:
        check_overrides(config)
    except ConfigCompositionException as exc:
        print(exc, file=sys.stderr)
        raise SystemExit(1) from None
