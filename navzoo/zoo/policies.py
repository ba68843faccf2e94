"""Agents for evaluation, described by small picklable specs so worker processes can build them.

Spec kinds: ``{"kind": "sb3", "path": ..., "algo": "stable_baselines3.TD3",
"vecnormalize": path-or-None, "env_wrappers": [wrapper specs]}`` (the perception wrappers
the model was trained with, applied to the evaluation env by ``zoo.episodes``),
``{"kind": "dwa", "kwargs": {...}}``, ``{"kind": "go_to_goal", "kwargs": {...}}``,
``{"kind": "depth_reactive", "kwargs": {...}}`` and ``{"kind": "course_planner", "kwargs": {...}}``
(QuadDepthAvoid; the planner is privileged: it reads the course map), ``{"kind": "a3c", "path": ...}``
(a GRU-A3C / A3C ``.pt`` file), ``{"kind": "random"}``, and the ExploreRooms explorers
``{"kind": "frontier" | "pomdp" | "random_walk", "kwargs": {...}, "env_wrappers": EXPLORATION_WRAPPERS}``
(``navzoo.agents.explorers``; they read the map of ``navzoo.wrappers.ExplorationMap``, which
``default_spec`` adds).
Every built policy has SB3's ``predict(obs, state, episode_start, deterministic)`` call.
"""

from __future__ import annotations

import copy
import pickle
from pathlib import Path

from hydra.utils import get_class

from navzoo.agents.classical import (
    CoursePlanner,
    DepthReactiveController,
    DynamicWindowApproach,
    GapFollowingGoToGoal,
)
from navzoo.agents.explorers import EXPLORER_KINDS, make_explorer
from navzoo.agents.sb3 import CheckpointError, load_model
from navzoo.core.atomic import verify_checksum

__all__ = ["make_policy", "POLICY_KINDS", "EXPLORATION_WRAPPERS", "default_spec"]

POLICY_KINDS = ("sb3", "a3c", "dwa", "go_to_goal", "depth_reactive", "course_planner", "random", *EXPLORER_KINDS)

#: the wrapper the explorer kinds imply (they read its map)
EXPLORATION_WRAPPERS = [{"_target_": "navzoo.wrappers.ExplorationMap"}]


class RandomPolicy:
    """Uniform random actions from the env's action space (seeded)."""

    def __init__(self, action_space, seed: int = 0):
        self.action_space = copy.deepcopy(action_space)  # its own generator, not the env's
        self.action_space.seed(seed)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.action_space.sample(), state


class NormalisedPolicy:
    """An SB3 model trained under VecNormalize: observations are normalised with its saved statistics."""

    def __init__(self, model, vecnormalize_path: Path):
        verify_checksum(vecnormalize_path)  # a pickle: refuse one that is not the file training wrote
        try:
            with open(vecnormalize_path, "rb") as fh:
                stats = pickle.load(fh)
        except Exception as exc:
            raise CheckpointError(f"normalisation statistics {vecnormalize_path} could not be loaded: {exc}") from exc
        self.model, self.stats = model, stats

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = self.stats.normalize_obs(observation)
        return self.model.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)


class _NoEnv:
    """A stand-in env factory that only carries spaces (loading an agent needs no second env)."""

    def __init__(self, env):
        self.observation_space, self.action_space = env.observation_space, env.action_space

    def __call__(self):
        return self

    def close(self) -> None:
        pass


def default_spec(kind: str) -> dict:
    """The spec of a built-in agent kind with what it implies (the explorers: ``ExplorationMap``)."""
    if kind in EXPLORER_KINDS:
        return {"kind": kind, "env_wrappers": [dict(w) for w in EXPLORATION_WRAPPERS]}
    return {"kind": kind}


def make_policy(spec: dict, env):
    """Build the policy described by ``spec`` for ``env`` (spaces are checked for SB3 models)."""
    kind = spec.get("kind")
    if kind not in POLICY_KINDS:
        raise ValueError(f"unknown agent kind {kind!r}; choose one of {list(POLICY_KINDS)}")
    if kind == "random":
        return RandomPolicy(env.action_space, spec.get("seed", 0))
    if kind in EXPLORER_KINDS:
        return make_explorer(kind, env, **spec.get("kwargs", {}))
    if kind == "dwa":
        return DynamicWindowApproach.from_env(env, **spec.get("kwargs", {}))
    if kind == "go_to_goal":
        return GapFollowingGoToGoal.from_env(env, **spec.get("kwargs", {}))
    if kind == "depth_reactive":
        return DepthReactiveController.from_env(env, **spec.get("kwargs", {}))
    if kind == "course_planner":
        return CoursePlanner.from_env(env, **spec.get("kwargs", {}))
    if kind == "a3c":
        from navzoo.agents.a3c import GRUA3C

        agent = GRUA3C.load(spec["path"], env={"factory": _NoEnv(env)}, averaged=bool(spec.get("averaged")))
        for name in ("observation_space", "action_space"):
            if getattr(agent, name) != getattr(env, name):
                raise CheckpointError(f"checkpoint {spec['path']} expects {name} {getattr(agent, name)} but the env "
                                      f"has {getattr(env, name)}")
        return agent
    model = load_model(spec["path"], get_class(spec["algo"]), env=None)
    for name in ("observation_space", "action_space"):
        mine, theirs = getattr(model, name), getattr(env, name)
        if mine.shape != theirs.shape or type(mine) is not type(theirs):
            raise CheckpointError(f"checkpoint {spec['path']} expects {name} {mine} but the env has {theirs}")
    if spec.get("vecnormalize"):
        return NormalisedPolicy(model, Path(spec["vecnormalize"]))
    return model

