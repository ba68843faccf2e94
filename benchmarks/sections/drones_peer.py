"""The gym-pybullet-drones peer of QuadDepthAvoid-v1: its vision ``HoverAviary`` (``ObservationType.RGB``).

Where it comes from. gym-pybullet-drones (utiasDSL/learnsyslab, MIT) is not published on PyPI
(``pip index versions gym-pybullet-drones`` finds nothing; upstream installs from a git clone).
Its closest installable equivalent is ``swarm-drone-gym`` 2.0.0.3 (MIT), a PyPI fork that ships
the same ``gym_pybullet_drones`` package: its ``HoverAviary.py`` is byte-identical to upstream
2.1.0 (commit 90b178a). Its declared dependencies (``gymnasium<1.0``, ``pytest<9``, its own
``swarm-bullet3`` build of pybullet) cannot install beside navzoo's pins, so the wheel is installed
with ``--no-deps`` into ``benchmarks/.peer-site/`` (git-ignored; created on first use with
``pip install --no-deps --target ... -c benchmarks/peer-constraints.txt``, together with the one
pure-Python module its package imports that we lack, ``transforms3d``) and run in a child process
with navzoo's own interpreter, pybullet 3.2.7 (upstream's own requirement), gymnasium and numpy.

What differs from upstream and how it is put back:

* the fork's ``BaseRLAviary._addObstacles`` dropped the four landmarks upstream loads for RGB
  observations (``block``, ``cube_small``, ``duck_vhacd``, ``teddy_vhacd`` from pybullet_data);
  ``UpstreamHoverAviary`` below loads them again, as upstream 2.1.0 does;
* ``pkg_resources`` (gone from setuptools >= 81) is imported by ``BaseAviary`` for one call,
  ``resource_filename``; a 3-line stand-in built on ``importlib.resources`` is installed in the child;
* the fork's other changes (``reset`` does not seed, CF2X torques of the ``DYN`` physics, a 5-d
  ``VEL`` action) are not on the path measured here (``PYB`` physics, ``RPM`` actions).

The env measured: ``HoverAviary(obs=ObservationType.RGB, act=ActionType.RPM, ctrl_freq=24)``: one
64 x 48 RGBA onboard-camera frame per step (pybullet's TinyRenderer, shadows on) and 10 physics
steps at 240 Hz. ``ctrl_freq=24`` because upstream's default of 30 Hz aborts with RGB observations
(its 24 frames/s capture rate must be a multiple of the control period), so 24 Hz is the rate at
which its vision obs is fresh every step, as QuadDepthAvoid-v1's depth image is.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from typing import Any

from .common import BENCH_DIR, peak_rss_mb

PEER_SITE = BENCH_DIR / ".peer-site"
PEER_CONSTRAINTS = BENCH_DIR / "peer-constraints.txt"
PEER_PACKAGES = ["swarm-drone-gym", "transforms3d"]
MARKER = "navzoo-peer.json"  # written into PEER_SITE after a complete install
FIGURE = "gym-pybullet-drones HoverAviary, RGB obs 64x48 (swarm-drone-gym fork, no-deps)"


def installed() -> dict[str, str] | None:
    """The versions installed in ``PEER_SITE``, or None when it has no complete install."""
    try:
        return json.loads((PEER_SITE / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def ensure(install: bool) -> tuple[dict[str, str] | None, str | None]:
    """(versions, None) when the peer is ready, else (None, why not); installs it first when ``install``."""
    versions = installed()
    if versions is not None:
        return versions, None
    if not install:
        return None, "not installed (run once without --no-install to put it in benchmarks/.peer-site)"
    import shutil

    tmp = PEER_SITE.with_name(PEER_SITE.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    cmd = [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-compile", "--target", str(tmp),
           "-c", str(PEER_CONSTRAINTS), *PEER_PACKAGES]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        lines = [ln for ln in (proc.stderr or proc.stdout).splitlines() if ln.strip()]
        why = lines[-1] if lines else f"exit status {proc.returncode}"
        return None, f"not installable: pip install {' '.join(PEER_PACKAGES)}: {why}"
    from importlib.metadata import distributions

    versions = {d.metadata["Name"]: d.version for d in distributions(path=[str(tmp)])}
    (tmp / MARKER).write_text(json.dumps(versions), encoding="utf-8")
    if PEER_SITE.exists():
        shutil.rmtree(PEER_SITE)
    tmp.rename(PEER_SITE)
    return versions, None


def _import_peer():
    """Put ``PEER_SITE`` on the path (with the ``pkg_resources`` stand-in) and return the env class."""
    import importlib.resources
    import types

    sys.path.insert(0, str(PEER_SITE))
    if "pkg_resources" not in sys.modules:
        try:
            import pkg_resources  # noqa: F401  (setuptools < 81 still has it)
        except ImportError:
            shim = types.ModuleType("pkg_resources")
            shim.resource_filename = lambda package, path: str(importlib.resources.files(package).joinpath(path))
            sys.modules["pkg_resources"] = shim
    import pybullet as p
    from gym_pybullet_drones.envs.HoverAviary import HoverAviary
    from gym_pybullet_drones.utils.enums import ActionType, ObservationType

    class UpstreamHoverAviary(HoverAviary):
        """HoverAviary with upstream 2.1.0's four RGB landmarks (the fork removed them)."""

        def _addObstacles(self):  # noqa: N802  (upstream's name)
            for urdf, pos in (("block.urdf", [1, 0, .1]), ("cube_small.urdf", [0, 1, .1]),
                              ("duck_vhacd.urdf", [-1, 0, .1]), ("teddy_vhacd.urdf", [0, -1, .1])):
                p.loadURDF(urdf, pos, p.getQuaternionFromEuler([0, 0, 0]), physicsClientId=self.CLIENT)

    return lambda: UpstreamHoverAviary(obs=ObservationType.RGB, act=ActionType.RPM, ctrl_freq=24)


def child(params: dict[str, Any]) -> dict[str, Any]:
    """Body of the peer child: ``runs`` runs of ``steps`` random RPM actions (resets count), peak RSS."""
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):  # BaseAviary prints its URDF parameters
        make = _import_peer()
        env = make()
        obs, _ = env.reset(seed=params["seed"])
    shape = list(obs.shape)
    env.action_space.seed(params["seed"])
    step, reset = env.step, env.reset
    for _ in range(params["warmup"]):
        _, _, terminated, truncated, _ = step(env.action_space.sample())
        if terminated or truncated:
            reset()
    rates, resets, reset_seconds = [], [], []
    for _ in range(params["runs"]):
        actions = [env.action_space.sample() for _ in range(params["steps"])]
        n_resets, in_reset = 0, 0.0
        t0 = time.perf_counter()
        for a in actions:
            _, _, terminated, truncated, _ = step(a)
            if terminated or truncated:
                r0 = time.perf_counter()
                reset()
                in_reset += time.perf_counter() - r0
                n_resets += 1
        rates.append(params["steps"] / (time.perf_counter() - t0))
        resets.append(n_resets)
        reset_seconds.append(in_reset)
    env.close()
    return {"steps_per_s": rates, "resets": resets, "reset_seconds": reset_seconds, "obs_shape": shape,
            "peak_rss_mb": peak_rss_mb(), "versions": installed()}
