"""Validated configuration dataclasses.

Every env in navzoo is configured by a frozen dataclass whose fields carry their allowed
range (or set of choices) in the field metadata. ``build_config`` turns the keyword
arguments of ``gym.make`` into such a dataclass and rejects unknown keys, wrong types and
out-of-range values with a ``ValueError`` that names the key and what is allowed, so a
typo never silently falls back to a default.

Written here rather than taken from a library because the checks are a few lines and a
dependency (pydantic) would be heavier than the whole module.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any, TypeVar

C = TypeVar("C")

__all__ = ["bounded", "choice", "flag", "build_config", "validate_fields", "check_ordered", "check_render_mode",
           "describe"]


def bounded(default: Any, low: float, high: float, doc: str, lengths: tuple[int, int] | None = None) -> Any:
    """A numeric field (or tuple of numbers) whose every element must lie in [low, high].

    A tuple field has the default's length, or any length in ``lengths`` = (min, max) when given.
    """
    meta = {"range": (low, high), "doc": doc}
    if lengths is not None:
        meta["lengths"] = tuple(lengths)
    return dataclasses.field(default=default, metadata=meta)


def choice(default: str, options: Sequence[str], doc: str) -> Any:
    """A string field restricted to ``options``."""
    return dataclasses.field(default=default, metadata={"choices": tuple(options), "doc": doc})


def flag(default: bool, doc: str) -> Any:
    """A boolean field."""
    return dataclasses.field(default=default, metadata={"doc": doc})


def _check_number(name: str, value: Any, kind: type, low: float, high: float) -> Any:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{name}={value!r} must be a number in [{low}, {high}]")
    if kind is int:
        if isinstance(value, float) and not value.is_integer():
            raise ValueError(f"{name}={value!r} must be an integer in [{low}, {high}]")
        value = int(value)
    else:
        value = float(value)
    if not math.isfinite(value) or not (low <= value <= high):
        raise ValueError(f"{name}={value!r} is out of range; allowed range is [{low}, {high}]")
    return value


def validate_fields(config: Any) -> None:
    """Check every field of a dataclass instance against its metadata (in place).

    Ints given as integral floats are converted; tuples are checked element-wise.
    Raises ``ValueError`` naming the offending key.
    """
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        meta = f.metadata
        if "choices" in meta:
            if value not in meta["choices"]:
                raise ValueError(f"{f.name}={value!r} is not one of {list(meta['choices'])}")
        elif "range" in meta:
            low, high = meta["range"]
            default = f.default
            if isinstance(default, tuple):
                n_min, n_max = meta.get("lengths", (len(default), len(default)))
                if not isinstance(value, Sequence) or isinstance(value, str) or not n_min <= len(value) <= n_max:
                    count = f"{n_min}" if n_min == n_max else f"{n_min} to {n_max}"
                    raise ValueError(f"{f.name}={value!r} must be a sequence of {count} numbers in [{low}, {high}]")
                kind = type(default[0])
                value = tuple(_check_number(f.name, v, kind, low, high) for v in value)
            else:
                value = _check_number(f.name, value, type(default), low, high)
        elif isinstance(f.default, bool):
            if not isinstance(value, (bool,)) and not (hasattr(value, "dtype") and value.dtype == bool):
                raise ValueError(f"{f.name}={value!r} must be True or False")
            value = bool(value)
        object.__setattr__(config, f.name, value)


def check_ordered(config: Any, *names: str) -> None:
    """Raise ``ValueError`` naming the key if a ``(low, high)`` field of ``config`` has low > high."""
    for name in names:
        lo, hi = getattr(config, name)
        if lo > hi:
            raise ValueError(f"{name}={getattr(config, name)!r} must be (low, high) with low <= high")


def check_render_mode(render_mode: str | None, metadata: Mapping[str, Any]) -> None:
    """Raise ``ValueError`` if ``render_mode`` is neither None nor one of ``metadata["render_modes"]``."""
    if render_mode is not None and render_mode not in metadata["render_modes"]:
        raise ValueError(f"render_mode={render_mode!r} is not one of {metadata['render_modes']}")


def build_config(cls: type[C], overrides: Mapping[str, Any] | None = None) -> C:
    """Create ``cls`` from keyword overrides, rejecting keys ``cls`` does not define."""
    overrides = dict(overrides or {})
    names = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(overrides) - set(names))
    if unknown:
        raise ValueError(
            f"unknown config key(s) {unknown} for {cls.__name__}; allowed keys: {', '.join(names)}"
        )
    return cls(**overrides)


def describe(cls: type) -> str:
    """A Markdown table of a config class: key, default, allowed values, meaning."""
    rows = ["| key | default | allowed | meaning |", "|---|---|---|---|"]
    for f in dataclasses.fields(cls):
        meta = f.metadata
        if "choices" in meta:
            allowed = ", ".join(meta["choices"])
        elif "range" in meta:
            allowed = f"[{meta['range'][0]}, {meta['range'][1]}]"
        else:
            allowed = "True, False"
        rows.append(f"| `{f.name}` | `{f.default!r}` | {allowed} | {meta.get('doc', '')} |")
    return "\n".join(rows)
