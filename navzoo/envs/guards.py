"""The misuse rules every navzoo env and vector env follows, with one wording of their errors.

- ``step()`` before the first ``reset()`` raises ``gymnasium.error.ResetNeeded`` (what
  Gymnasium's ``OrderEnforcing`` wrapper raises under ``gym.make``), also on the raw class.
- After ``close()``, ``step()``, ``reset()`` and ``render()`` raise
  ``gymnasium.error.ClosedEnvironmentError`` (what Gymnasium's ``AsyncVectorEnv`` raises);
  ``close()`` again does nothing.
- ``reset(options=...)`` takes ``None`` or a dict; a key the env does not document, or a
  value of the wrong type or range, raises ``ValueError`` naming the option and the value.
- Actions must have exactly the action space's shape (``Box.contains``' rule): a list or
  tuple is fine when it has that shape, but an extra batch axis (``(1, 2)`` for
  ``Box((2,))``), a flattened batch, a scalar or a wrong length raise ``ValueError`` naming
  the shape; NaN or inf raise ``ValueError``; finite values outside the box are clipped.

Every message starts with the env's name: its registered id when made by ``gym.make`` /
``gym.make_vec`` (``env.spec``), and the class name.

The envs keep one boolean ``_ready`` (reset done and not closed) so that the per-step cost
of these rules is one attribute test; the errors are built only on the failing path.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from gymnasium.error import ClosedEnvironmentError, ResetNeeded

__all__ = [
    "env_name", "not_ready_error", "check_options", "check_action_array", "action_shape_error", "short_repr",
    "ClosedEnvironmentError", "ResetNeeded",
]


def env_name(env) -> str:
    """``"<id> (<Class>)"`` for an env made from the registry, else ``"<Class>"``."""
    cls = type(env).__name__
    spec = getattr(env, "spec", None)
    env_id = getattr(spec, "id", None)
    return f"{env_id} ({cls})" if env_id else cls


def short_repr(value: Any, limit: int = 80) -> str:
    """``repr(value)``, cut to ``limit`` characters."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def not_ready_error(env, method: str, closed: bool) -> Exception:
    """The error of ``env.<method>()`` called after ``close()`` or (``step``) before ``reset()``."""
    name = env_name(env)
    if closed:
        return ClosedEnvironmentError(
            f"{name} was closed: cannot call env.{method}() after env.close(); make a new env"
        )
    return ResetNeeded(f"{name}: cannot call env.{method}() before calling env.reset()")


def check_options(env, options, allowed: Mapping[str, Callable[[Any], None]]) -> Mapping:
    """Validate ``reset(options=...)``: ``None`` or a mapping whose keys are in ``allowed``.

    ``allowed[key](value)`` raises ``ValueError`` for a bad value of a known key; its
    message is prefixed with the env's name and the option. Returns the options ({} for None).
    """
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise ValueError(
            f"{env_name(env)}: reset options must be a dict or None, got {type(options).__name__} "
            f"{short_repr(options)}"
        )
    unknown = [k for k in options if k not in allowed]
    if unknown:
        shown = ", ".join(f"{k!r}={short_repr(options[k])}" for k in unknown)
        accepted = ", ".join(repr(k) for k in allowed) if allowed else "none (this env takes no reset options)"
        raise ValueError(
            f"{env_name(env)}: unknown reset option{'s' if len(unknown) > 1 else ''} {shown}; allowed: {accepted}"
        )
    for key, value in options.items():
        try:
            allowed[key](value)
        except ValueError as err:
            raise ValueError(f"{env_name(env)}: reset option {key!r}={short_repr(value)}: {err}") from None
    return options


def check_action_array(env, action, shape: tuple, clip: bool = True) -> np.ndarray:
    """``action`` as a float64 array of exactly ``shape``, finite, clipped to [-1, 1] if ``clip``."""
    a = np.asarray(action, dtype=np.float64)
    if a.shape != shape:
        raise action_shape_error(env, a.shape, shape)
    if not np.isfinite(a).all():
        raise ValueError(f"{env_name(env)}: action contains NaN or inf: {short_repr(action)}")
    return np.minimum(np.maximum(a, -1.0), 1.0) if clip else a


def action_shape_error(env, got: tuple, shape: tuple) -> ValueError:
    """The error for an action of shape ``got`` where ``shape`` is expected."""
    return ValueError(f"{env_name(env)}: action has shape {got}; expected {shape}, the action space's shape exactly")
