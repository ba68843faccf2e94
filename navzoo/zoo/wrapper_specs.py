"""Wrapper specs from the command line: ``navzoo evaluate --wrapper NAME[:KEY=VALUE[,KEY=VALUE...]]``.

``NAME`` is an option of the ``wrappers`` config group (``zoo_configs/wrappers/<NAME>.yaml``, the
names ``navzoo train wrappers=NAME`` takes: ``slam``, ``cp``, ``iou``, ``risk``) or a dotted class
path (``navzoo.wrappers.SlamPose``). The option's wrapper specs (only its ``wrappers`` list: the
env keys and callbacks such a file may also set are for training; a suite's cells fix the
worlds) get the ``KEY=VALUE`` options, each value read as YAML (``50`` an int, ``true`` a bool,
``null`` None, anything else a string); a key goes to every wrapper of the option whose
constructor takes it. A keyword that is a string (annotated ``str``, or a string default) keeps
the text as it is, so ``pose_source=true`` is the string, not a bool. Examples::

    --wrapper slam                                    # SlamPose with the slam.yaml settings
    --wrapper slam:pose_source=odometry               # odometry only (dead reckoning)
    --wrapper slam:pose_source=true,num_particles=50  # the true pose (the filter still runs)
    --wrapper navzoo.wrappers.SlamPose:pose_source=slam

An unknown name, a malformed option or a key no wrapper of the option takes raises
``ValueError`` naming it (and what is allowed); a bad value is refused by the wrapper itself
when ``navzoo evaluate`` builds the env once before any worker starts.
"""

from __future__ import annotations

import inspect
from pathlib import Path

import yaml

__all__ = ["wrapper_options", "parse_wrapper_arg", "parse_wrapper_args", "wrapper_label"]

_GROUP = Path(__file__).resolve().parents[1] / "zoo_configs" / "wrappers"


def wrapper_options() -> dict[str, list[dict]]:
    """{option name: its wrapper specs} of the ``wrappers`` config group (``none`` left out)."""
    from omegaconf import OmegaConf

    out = {}
    for path in sorted(_GROUP.glob("*.yaml")):
        specs = OmegaConf.to_container(OmegaConf.load(path), resolve=True).get("wrappers") or []
        if specs:
            out[path.stem] = [dict(s) for s in specs]
    return out


def _parameters(target: str) -> tuple[dict[str, inspect.Parameter], bool]:
    """({keyword: parameter} of the wrapper class at ``target``, whether it takes any ``**kwargs``)."""
    from navzoo.wrappers import _split

    cls, _ = _split({"_target_": target})
    params = list(inspect.signature(cls).parameters.values())[1:]  # the first is the env
    named = {p.name: p for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
    return named, any(p.kind is p.VAR_KEYWORD for p in params)


def _value(text: str, param: inspect.Parameter | None):
    """``text`` as YAML, except for a string keyword (annotated ``str`` or with a string default), which
    keeps the text as it is (``pose_source=true`` is the string ``'true'``, not a bool)."""
    if param is not None and (param.annotation in (str, "str") or isinstance(param.default, str)):
        return text
    try:
        return yaml.safe_load(text) if text.strip() else ""
    except yaml.YAMLError:
        return text


def _options(text: str, arg: str) -> dict[str, str]:
    out = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key.isidentifier():
            raise ValueError(f"--wrapper {arg!r}: option {item!r} is not KEY=VALUE")
        if key == "_target_":
            raise ValueError(f"--wrapper {arg!r}: give the class as the name, not as _target_")
        out[key] = value.strip()
    return out


def parse_wrapper_arg(arg: str) -> list[dict]:
    """The wrapper specs (``{"_target_": ..., **kwargs}``, innermost first) of one ``--wrapper`` argument."""
    name, _, rest = str(arg).partition(":")
    name = name.strip()
    options = wrapper_options()
    if "." in name:
        specs = [{"_target_": name}]
    elif name in options:
        specs = options[name]
    else:
        raise ValueError(f"unknown wrapper {name!r} in --wrapper {arg!r}; choose one of {', '.join(options)} "
                         "or a dotted class such as navzoo.wrappers.SlamPose")
    kwargs = _options(rest, arg)
    allowed: set[str] = set()  # the keywords the option's wrappers take
    taken: set[str] = set()    # the given keys some wrapper took
    out = []
    for spec in specs:
        try:
            names, anything = _parameters(spec["_target_"])
        except ValueError as exc:
            raise ValueError(f"--wrapper {arg!r}: {exc}") from None
        mine = {k: _value(v, names.get(k)) for k, v in kwargs.items() if anything or k in names}
        taken.update(mine)
        allowed.update(names)
        out.append({**spec, **mine})
    unknown = [k for k in kwargs if k not in taken]
    if unknown:
        raise ValueError(f"--wrapper {arg!r}: unknown option {unknown[0]!r} for {name}; its options are "
                         f"{', '.join(sorted(allowed))}")
    return out


def parse_wrapper_args(args) -> list[dict]:
    """The specs of several ``--wrapper`` arguments, in order (outermost last)."""
    return [spec for arg in args or () for spec in parse_wrapper_arg(arg)]


def wrapper_label(args) -> str:
    """The suffix a default experiment name gets for these ``--wrapper`` arguments: ``+slam``,
    ``+slam.pose_source=odometry`` (``:`` and ``,`` become ``.``; empty without any)."""
    return "".join("+" + str(a).strip().replace(":", ".").replace(",", ".").replace("/", ".") for a in args or ())
