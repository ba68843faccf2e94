"""Provenance of a result file or a run folder: which code, env version and libraries made it.

:func:`provenance` returns a plain-JSON dict::

    {"navzoo_version": "0.2.0",
     "git_commit": "f4ed9cf...",  # the checkout navzoo runs from; None when not a git checkout
     "git_dirty": False,          # uncommitted changes to tracked files; None when git_commit is
     "env_id": "QuadDepthAvoid-v1", "env_version": 1,
     "python": "3.11.7",
     "packages": {"gymnasium": "1.1.1", "stable-baselines3": "2.6.0", "torch": "2.7.0", "pybullet": None}}

``navzoo evaluate`` puts it in every result file (``"provenance"``), a run folder gets
``provenance.json`` when it is made and a ``provenance`` field in ``eval.json``; the
attitude scripts and ``python -m navzoo.zoo.tables.quad`` record it in theirs. The
leaderboard reads it (:func:`env_of`, :func:`is_dirty`): rows whose files name different
env ids are not pooled, and rows built from a dirty tree are marked. Files written before
provenance existed have none: their env id is the file's own ``env_id`` field, their tree
state unknown.

Nothing heavy is imported: package versions come from the installed distributions'
metadata (``None`` when one is not installed), and git runs once per process in a
subprocess with a short timeout, never failing the caller (``None`` fields when navzoo does
not run from a git checkout, or git is missing, slow or broken).
"""

from __future__ import annotations

import functools
import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path

__all__ = ["provenance", "git_state", "env_version", "package_versions", "env_of", "is_dirty", "PACKAGES"]

PACKAGES = ("gymnasium", "stable-baselines3", "torch", "pybullet")
GIT_TIMEOUT_S = 3.0
_PACKAGE_ROOT = Path(__file__).resolve().parents[2]  # the folder holding navzoo/ (a checkout's root, or site-packages)


def _git(root: Path, *args: str) -> str | None:
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0", "LC_ALL": "C"}  # a status never takes the index lock
    try:
        out = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=GIT_TIMEOUT_S,
                             env=env, stdin=subprocess.DEVNULL, check=False)
    except (OSError, subprocess.SubprocessError, ValueError):  # no git, a timeout, a bad path
        return None
    return out.stdout if out.returncode == 0 else None


def _git_state(root: Path) -> tuple[str | None, bool | None]:
    top = _git(root, "rev-parse", "--show-toplevel")
    try:
        if top is None or Path(top.strip()).resolve() != root.resolve():
            return None, None  # not a checkout, or navzoo installed inside some other repository's tree
    except OSError:
        return None, None
    commit = _git(root, "rev-parse", "--verify", "HEAD")
    if commit is None:
        return None, None  # a repository without commits
    status = _git(root, "status", "--porcelain", "--untracked-files=no")
    return commit.strip(), (None if status is None else bool(status.strip()))


@functools.cache
def _cached_git_state(root: Path) -> tuple[str | None, bool | None]:
    return _git_state(root)


def git_state(root: str | Path | None = None, cached: bool = True) -> tuple[str | None, bool | None]:
    """(commit, dirty) of the git checkout whose root is ``root`` (default: the one navzoo runs from).

    ``(None, None)`` when ``root`` is not the top of a git checkout with a commit or git is
    unavailable; ``dirty`` is ``None`` when ``git status`` fails. ``cached``: once per process.
    """
    root = Path(root) if root is not None else _PACKAGE_ROOT
    return _cached_git_state(root) if cached else _git_state(root)


def env_version(env_id: str | None) -> int | None:
    """The version of a Gymnasium env id (``QuadDepthAvoid-v1`` -> 1, ``navzoo:X-v0`` -> 0); None without one."""
    if not env_id:
        return None
    from gymnasium.envs.registration import parse_env_id

    try:
        return parse_env_id(str(env_id).split(":")[-1])[2]
    except Exception:  # noqa: BLE001 (gymnasium raises its own error type for a malformed id)
        return None


def package_versions(names=PACKAGES) -> dict[str, str | None]:
    """{distribution: installed version or None}, read from the metadata (nothing is imported)."""
    out: dict[str, str | None] = {}
    for name in names:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def _navzoo_version() -> str | None:
    try:
        import navzoo

        return str(navzoo.__version__)
    except (ImportError, AttributeError):
        try:
            return metadata.version("navzoo")
        except metadata.PackageNotFoundError:
            return None


def provenance(env_id: str | None = None, root: str | Path | None = None) -> dict:
    """The provenance record (module docstring) of a result made now on ``env_id``.

    ``root``: the checkout to read the commit of (default: the one navzoo runs from)."""
    commit, dirty = git_state(root)
    return {"navzoo_version": _navzoo_version(), "git_commit": commit, "git_dirty": dirty,
            "env_id": None if env_id is None else str(env_id), "env_version": env_version(env_id),
            "python": platform.python_version(), "packages": package_versions()}


def env_of(data: dict) -> str | None:
    """The env id a result file was made on: its provenance's, else its own ``env_id`` field (legacy files).

    A ``module:`` prefix (``navzoo:QuadDepthAvoid-v0``) is dropped; None when neither says."""
    prov = data.get("provenance")
    env_id = prov.get("env_id") if isinstance(prov, dict) else None
    env_id = env_id or data.get("env_id")
    return str(env_id).split(":")[-1] if env_id else None


def is_dirty(data: dict) -> bool:
    """Whether a result file says it was made from a git tree with uncommitted changes (unknown: False)."""
    prov = data.get("provenance")
    return isinstance(prov, dict) and prov.get("git_dirty") is True
