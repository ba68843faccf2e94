"""Validated options of GRU-A3C / A3C (``GRUA3C(env, seed=..., **options)``).

Every keyword the agents take, but for ``env`` and ``curriculum``, is a field here with its
allowed range or choices, checked by ``navzoo.core.config``: an unknown key, a wrong type or
an out-of-range value raises a ``ValueError`` that names the key. :class:`ModelConfig` holds
the network's options (``ActorCritic(observation_space, action_space, **options)``);
:class:`A3CConfig` adds those of the algorithm and the run. Fields marked "paper" are those
of Mnih et al. 2016 and of the GRU-A3C spec (``docs/papers/quad_gru_a3c.md``); the others are
research options, off by default.

Checks that need the env (an auxiliary head that needs an image part, a strip width that
must divide the image) are made where the model is built (``model.py``, ``heads.py``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from navzoo.core.config import bounded, build_config, choice, describe, flag, validate_fields
from navzoo.core.seeding import TRAINING_EVAL_SEED_BASE

__all__ = ["ModelConfig", "A3CConfig", "build_model_config", "build_a3c_config", "describe_options", "DISTRIBUTIONS",
           "ENCODERS", "LR_SCHEDULES", "VALUE_LOSSES", "MODEL_KEYS", "HP_KEYS"]

DISTRIBUTIONS = ("gaussian", "beta")
ENCODERS = ("conv3", "a3c")
LR_SCHEDULES = ("constant", "linear")
VALUE_LOSSES = ("mse", "huber")

#: the keys of ``agent.model_kwargs`` and ``agent.hp``, in the order saved checkpoints hold them
MODEL_KEYS = ("recurrent", "hidden_size", "init_log_std", "separate_critic", "normalize_vector", "distribution",
              "depth_prediction", "layer_norm", "mover_prediction", "mover_columns", "privileged_critic", "encoder")
HP_KEYS = ("n_steps", "gamma", "entropy_coef", "value_coef", "max_grad_norm", "reward_scale", "lr_schedule",
           "lr_final", "gae_lambda", "value_loss", "depth_coef", "mean_reg", "mover_coef", "mover_columns_coef",
           "weight_averaging", "log_std_boost", "log_std_boost_episodes", "exploration_std", "exploration_std_final",
           "bptt_window", "seed")


def _interval(default: Any, low: float, high: float, doc: str, *, low_open: bool = False,
              high_open: bool = False) -> Any:
    """``bounded`` with an open end, (low, high] or [low, high): the range by :func:`_check_open`,
    the type by ``validate_fields``."""
    allowed = f"{'(' if low_open else '['}{low}, {high}{')' if high_open else ']'}"
    return dataclasses.field(default=default, metadata={"range": (low, high), "doc": doc, "allowed": allowed,
                                                        "open": (low_open, high_open)})


def _optional(low: float, high: float, kind: type, doc: str, *, low_open: bool = False) -> Any:
    """A number in [low, high] (``low_open``: (low, high]) of type ``kind``, or None."""
    allowed = f"None or {'(' if low_open else '['}{low}, {high}]"
    return dataclasses.field(default=None, metadata={"optional": (kind, low, high, low_open), "doc": doc,
                                                     "allowed": allowed})


def _sequence(doc: str, low: int, high: int) -> Any:
    """A (possibly empty) sequence of integers in [low, high], kept as a tuple."""
    return dataclasses.field(default=(), metadata={"integers": (low, high), "doc": doc,
                                                   "allowed": f"integers in [{low}, {high}]"})


def _is_number(value: Any) -> bool:
    return not isinstance(value, bool) and isinstance(value, int | float)


def _check_open(config: Any) -> None:
    """The open ends of ``_interval`` fields (before ``validate_fields``, so that the message
    gives the half-open range)."""
    for f in dataclasses.fields(config):
        value, meta = getattr(config, f.name), f.metadata
        if "open" in meta and _is_number(value):
            (low, high), (low_open, high_open) = meta["range"], meta["open"]
            if not ((low < value if low_open else low <= value) and (value < high if high_open else value <= high)):
                raise ValueError(f"{f.name}={value!r} is out of range; allowed range is {meta['allowed']}")


def _check_extra(config: Any) -> None:
    """The checks ``validate_fields`` does not make: optional numbers and integer lists."""
    for f in dataclasses.fields(config):
        name, value, meta = f.name, getattr(config, f.name), f.metadata
        if "optional" in meta and value is not None:
            kind, low, high, low_open = meta["optional"]
            if _is_number(value) and kind is int and isinstance(value, float) and value.is_integer():
                value = int(value)
            if not _is_number(value) or (kind is int and not isinstance(value, int)) or not math.isfinite(value) \
                    or not (low < value if low_open else low <= value) or value > high:
                raise ValueError(f"{name}={value!r} is out of range; allowed: {meta['allowed']}")
            object.__setattr__(config, name, kind(value))
        elif "integers" in meta:
            low, high = meta["integers"]
            if isinstance(value, str | bytes) or not hasattr(value, "__iter__"):
                raise ValueError(f"{name}={value!r} must be a sequence of integers in [{low}, {high}]")
            items = tuple(value)
            for v in items:
                if not _is_number(v) or not float(v).is_integer() or not low <= v <= high:
                    raise ValueError(f"{name}={value!r} must be a sequence of integers in [{low}, {high}]")
            object.__setattr__(config, name, tuple(int(v) for v in items))


@dataclass(frozen=True)
class ModelConfig:
    """Options of the actor-critic network (``model_kwargs``)."""

    # the paper's network: conv trunk + state branch -> GRU(256) -> policy and value heads
    recurrent: bool = flag(True, "paper: a GRU core (GRU-A3C); False: a dense layer of the same width (the A3C "
                           "ablation; A3C's default)")
    hidden_size: int = bounded(256, 1, 65536, "paper: width of the core (GRU(256))")
    init_log_std: float = bounded(-0.5, -20.0, 5.0, "initial log-std of the Gaussian policy (learned, "
                                  "state-independent)")
    # research options of the network (ours)
    separate_critic: bool = flag(False, "the critic gets its own conv / dense / core trunk")
    normalize_vector: bool = flag(False, "running mean / variance standardisation of the state vector "
                                  "(VecNormalize-style), kept in the model's buffers")
    distribution: str = choice("gaussian", DISTRIBUTIONS, "policy distribution: gaussian (tanh mean, paper) or "
                               "beta (a Beta on the action box, Chou et al. 2017)")
    depth_prediction: int = bounded(0, 0, 4096, "auxiliary head (heads.py): p > 0 predicts the next depth image "
                                    "min-pooled over p x p cells; 0: off")
    layer_norm: bool = flag(False, "LayerNorm on the conv and state branches before their last ReLU")
    mover_prediction: int = bounded(0, 0, 64, "auxiliary head (heads.py): k > 0 predicts the first k movers' next "
                                    "state (env info['movers']); 0: off")
    mover_columns: int = bounded(0, 0, 4096, "auxiliary head (heads.py): p > 0 predicts the movers' share of each "
                                 "p-column strip of the next image (env info['mover_columns']); 0: off")
    privileged_critic: int = bounded(0, 0, 64, "k > 0: the critic (only) also reads the first k movers' true "
                                     "state (env info['movers']; heads.py); 0: off")
    encoder: str = choice("conv3", ENCODERS, "image encoder: conv3 (3 conv layers) or a3c (conv, conv, dense 256 "
                          "of Mnih et al. 2016)")

    def __post_init__(self) -> None:
        _check_open(self)
        validate_fields(self)
        _check_extra(self)

    def model_kwargs(self) -> dict:
        """The network's options as ``ActorCritic`` takes them (and checkpoints store them)."""
        return {k: getattr(self, k) for k in MODEL_KEYS}


@dataclass(frozen=True)
class A3CConfig(ModelConfig):
    """Options of ``GRUA3C`` / ``A3C``: the network's, the algorithm's and the run's."""

    # the A3C algorithm (Mnih et al. 2016; docs/papers/quad_gru_a3c.md)
    n_workers: int = bounded(2, 1, 1024, "paper: asynchronous worker processes")
    n_steps: int = bounded(5, 1, 100_000, "paper: steps per rollout (n-step returns; 5 in the paper)")
    gamma: float = bounded(0.99, 0.0, 1.0, "paper: discount factor")
    learning_rate: float = _interval(1e-4, 0.0, 1.0, "paper: shared Adam's learning rate", low_open=True)
    entropy_coef: float = bounded(0.01, 0.0, 1e3, "paper: weight beta of the entropy bonus")
    value_coef: float = bounded(0.5, 0.0, 1e3, "weight of the value loss")
    max_grad_norm: float = _interval(40.0, 0.0, 1e12, "each update's gradient is clipped to this norm",
                                     low_open=True)
    seed: int = bounded(0, 0, 2**32 - 1, "seed of the shared model's initialisation and of the workers")
    # returns, losses and the learning-rate schedule (ours)
    reward_scale: float = _interval(1.0, 0.0, 1e6, "the critic learns returns of rewards times this",
                                    low_open=True)
    lr_schedule: str = choice("constant", LR_SCHEDULES, "constant, or linear: annealed to lr_final over the "
                              "budget (Mnih et al. 2016: to 0)")
    lr_final: float = bounded(0.0, 0.0, 1.0, "where the linear schedule ends; at most learning_rate")
    gae_lambda: float = bounded(1.0, 0.0, 1.0, "1: the n-step advantages of the paper; < 1: GAE "
                                "(Schulman et al. 2016)")
    value_loss: str = choice("mse", VALUE_LOSSES, "mse (paper), or huber: linear beyond a return error of 1")
    # the auxiliary heads' loss weights (heads.py)
    depth_coef: float = bounded(1.0, 0.0, 1e6, "weight of the depth_prediction head's squared error")
    mover_coef: float = bounded(1.0, 0.0, 1e6, "weight of the mover_prediction head's squared error")
    mover_columns_coef: float = bounded(1.0, 0.0, 1e6, "weight of the mover_columns head's squared error")
    # exploration, regularisation, truncated BPTT, weight averaging (research options)
    mean_reg: float = bounded(0.0, 0.0, 1e3, "> 0: penalty on the Gaussian mean's pre-tanh activation (SAC's "
                              "1e-3), against saturation")
    log_std_boost: float = bounded(0.0, 0.0, 20.0, "> 0: extra exploration log-std at the start, falling "
                                   "linearly to 0 at log_std_boost_episodes (Gaussian only)")
    log_std_boost_episodes: int = bounded(0, 0, 10**9, "the episode at which log_std_boost reaches 0 (>= 1 with "
                                          "a boost)")
    exploration_std: float = bounded(0.0, 0.0, 100.0, "> 0: a fixed std replaces the learned one (Gaussian "
                                     "only), falling linearly to exploration_std_final over the budget")
    exploration_std_final: float | None = _optional(0.0, 100.0, float, "where the exploration_std schedule "
                                                    "ends; None: constant", low_open=True)
    bptt_window: int = bounded(0, 0, 10**6, "k > 0: also back-propagate through the k steps before each rollout "
                               "(same episode; recurrent models only)")
    weight_averaging: float = _interval(0.0, 0.0, 1.0, "beta > 0: also keep and evaluate an EMA of the weights, "
                                        "one step per episode (horizon ~1/(1-beta)); 0: off", high_open=True)
    # the run: start level, milestone evaluator, checkpoints
    level: int | None = _optional(0, 10**6, int, "the env level the workers start at without a curriculum "
                                  "(None or 0: the env's own)")
    eval_milestones: tuple = _sequence("episode counts at which the evaluator process plays the shared model",
                                       1, 10**12)
    eval_episodes: int = bounded(20, 1, 10**6, "deterministic episodes per milestone")
    eval_level: int | None = _optional(0, 10**6, int, "level of the milestone evaluations (None or 0: the env's "
                                       "own)")
    eval_seed_base: int = bounded(TRAINING_EVAL_SEED_BASE, 0, 2**63 - 1, "reset seed of the first evaluation "
                                  "episode (the others follow it)")
    checkpoint_every: int = bounded(500, 1, 10**12, "episodes between checkpoint.pt writes")
    log_window: int = bounded(100, 1, 10**9, "episodes in the logged running means")
    snapshot_every: int = bounded(0, 0, 10**12, "k > 0 keeps snapshots/episodes_NNNNN.pt every k episodes "
                                  "(model selection); 0: none")

    def __post_init__(self) -> None:
        _check_open(self)
        validate_fields(self)
        _check_extra(self)
        if self.lr_final > self.learning_rate:
            raise ValueError(f"lr_final={self.lr_final!r} must lie in [0, learning_rate={self.learning_rate!r}]")
        gaussian_only = {"mean_reg": "it penalises the tanh mean's pre-activation",
                         "log_std_boost": "it raises the Gaussian's log-std",
                         "exploration_std": "it fixes the Gaussian's std"}
        for key, why in gaussian_only.items():
            if getattr(self, key) > 0 and self.distribution != "gaussian":
                raise ValueError(f"{key}={getattr(self, key)!r} needs distribution='gaussian' ({why}), got "
                                 f"distribution={self.distribution!r}")
        if self.log_std_boost > 0 and self.log_std_boost_episodes < 1:
            raise ValueError(f"log_std_boost_episodes={self.log_std_boost_episodes!r} must be >= 1 with "
                             f"log_std_boost={self.log_std_boost!r} (the episode at which the boost reaches 0)")
        if self.exploration_std > 0 and self.log_std_boost > 0:
            raise ValueError(f"exploration_std={self.exploration_std!r} replaces the learned log-std, so "
                             f"log_std_boost={self.log_std_boost!r} would have no effect: set one of them")
        if self.exploration_std_final is not None and not self.exploration_std > 0:
            raise ValueError(f"exploration_std_final={self.exploration_std_final!r} needs exploration_std > 0 "
                             f"(got {self.exploration_std!r})")
        if self.bptt_window and not self.recurrent:
            raise ValueError(f"bptt_window={self.bptt_window!r} needs a recurrent model (A3C's dense core keeps "
                             f"no state)")

    def hp(self) -> dict:
        """The algorithm's options as the workers read them (``agent.hp``; checkpoints store them)."""
        return {k: getattr(self, k) for k in HP_KEYS}


def _plain(value: Any) -> Any:
    """A numpy scalar as the Python number it holds (hydra and numpy callers alike)."""
    return value.item() if hasattr(value, "item") and getattr(value, "ndim", None) == 0 else value


def build_model_config(options: Mapping[str, Any]) -> ModelConfig:
    """:class:`ModelConfig` from an ``ActorCritic``'s keywords."""
    return build_config(ModelConfig, {k: _plain(v) for k, v in options.items()})


def build_a3c_config(options: Mapping[str, Any], recurrent_default: bool = True) -> A3CConfig:
    """:class:`A3CConfig` from an agent's keywords; ``recurrent=None`` (or absent) is ``recurrent_default``."""
    options = {k: _plain(v) for k, v in options.items()}
    if options.get("recurrent") is None:
        options["recurrent"] = recurrent_default
    return build_config(A3CConfig, options)


def describe_options(cls: type = A3CConfig) -> str:
    """``navzoo.core.config.describe`` of an A3C config class, with the allowed values of the
    fields it cannot tell (open ends, None, integer lists)."""
    table = describe(cls)
    for f in dataclasses.fields(cls):
        if "allowed" in f.metadata:  # describe wrote the closed range, or True, False where it saw no range
            low, high = f.metadata.get("range", (None, None))
            generic = f"[{low}, {high}]" if "range" in f.metadata else "True, False"
            table = table.replace(f"| `{f.name}` | `{f.default!r}` | {generic} |",
                                  f"| `{f.name}` | `{f.default!r}` | {f.metadata['allowed']} |")
    return table
