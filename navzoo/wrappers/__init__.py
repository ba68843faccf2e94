"""Gymnasium wrappers: risk perception (collision probability), path selection (passability),
attitude estimate (EKF fusion), exploration map (occupancy grid), SLAM pose (goal slots from
PHD-SLAM), same-step autoreset; and applying wrapper specs from configs.

A wrapper spec is a mapping ``{"_target_": "navzoo.wrappers.CollisionProbability", **kwargs}``
(the form of ``zoo_configs/wrappers/*.yaml``). ``apply_wrappers`` wraps a single env with
the targets; ``apply_vector_wrappers`` wraps a native vector env with each target's
``vector_class``.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping, Sequence

from navzoo.wrappers.attitude import AttitudeEstimate
from navzoo.wrappers.autoreset import SameStepAutoreset
from navzoo.wrappers.exploration import ExplorationMap
from navzoo.wrappers.passability import Passability, PassabilityVector
from navzoo.wrappers.risk import CollisionProbability, CollisionProbabilityVector
from navzoo.wrappers.slam import SlamPose, SlamPoseVector

__all__ = ["AttitudeEstimate", "CollisionProbability", "CollisionProbabilityVector", "ExplorationMap", "Passability",
           "PassabilityVector",
           "SameStepAutoreset", "SlamPose", "SlamPoseVector", "apply_wrappers", "apply_vector_wrappers"]


def _split(spec: Mapping):
    spec = dict(spec)
    target = spec.pop("_target_", None)
    if not isinstance(target, str) or "." not in target:
        raise ValueError(f"wrapper spec {spec} needs a dotted _target_ such as navzoo.wrappers.CollisionProbability")
    module, _, name = target.rpartition(".")
    try:
        cls = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"wrapper _target_ {target!r} cannot be imported: {exc}") from None
    return cls, spec


def apply_wrappers(env, specs: Sequence[Mapping] | None):
    """``env`` wrapped by each spec in order (innermost first)."""
    for spec in specs or ():
        cls, kwargs = _split(spec)
        env = cls(env, **kwargs)
    return env


def apply_vector_wrappers(venv, specs: Sequence[Mapping] | None):
    """A native vector env wrapped by each spec's ``vector_class`` in order."""
    for spec in specs or ():
        cls, kwargs = _split(spec)
        vector_cls = getattr(cls, "vector_class", None)
        if vector_cls is None:
            raise ValueError(f"{cls.__name__} has no batched version (vector_class) for the native vector env")
        venv = vector_cls(venv, **kwargs)
    return venv
