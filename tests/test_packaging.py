"""What the wheel ships and what the base install needs: the lab notebook stays out, env users install light."""

from __future__ import annotations

import subprocess
import sys
import tomllib

from setuptools import find_namespace_packages

from .zoo_helpers import ROOT

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_the_wheel_holds_the_package_and_the_ray_plugin_not_the_notebook():
    include = PYPROJECT["tool"]["setuptools"]["packages"]["find"]["include"]
    packages = find_namespace_packages(where=str(ROOT), include=include)  # pyproject: namespaces on
    assert "navzoo" in packages and "navzoo.zoo.tables" in packages and "hydra_plugins.navzoo_ray_launcher" in packages
    assert not [p for p in packages if p.split(".")[0] in ("experiments", "tests", "benchmarks", "docs")]


def test_the_base_install_brings_only_what_the_nav_env_needs():
    base = " ".join(PYPROJECT["project"]["dependencies"])
    for heavy in ("torch", "pybullet", "stable-baselines3", "hydra-core", "tensorboard", "matplotlib"):
        assert heavy not in base, f"{heavy} is a base dependency"
    extras = PYPROJECT["project"]["optional-dependencies"]
    assert any("pybullet" in d for d in extras["sim"]) and any("torch" in d for d in extras["zoo"])
    everything = extras["all"][0]
    for name in ("sim", "zoo", "slurm", "ray", "zoo3", "dev"):
        assert name in everything, f"[all] lacks [{name}]"


def test_import_navzoo_and_the_nav_env_load_no_heavy_module():
    code = ("import sys, gymnasium as gym, navzoo; env = gym.make('DynamicObstacleNav-v0'); env.reset(seed=0); "
            "print(sorted(m for m in ('torch', 'pybullet', 'stable_baselines3', 'hydra') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.strip() == "[]"


def test_version_and_module_entry_point():
    """`python -m navzoo` (navzoo/__main__.py) is the navzoo command: --version, --help, a bad command."""
    import navzoo

    out = subprocess.run([sys.executable, "-m", "navzoo", "--version"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == f"navzoo {navzoo.__version__}"
    out = subprocess.run([sys.executable, "-m", "navzoo", "--help"], capture_output=True, text=True, timeout=60)
    lines = out.stdout.splitlines()
    for command in ("train", "evaluate", "leaderboard", "demo", "dataset"):
        assert any(line.strip().startswith(command + " ") for line in lines), f"--help lacks {command}"
    out = subprocess.run([sys.executable, "-m", "navzoo", "nonsense"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "unknown command 'nonsense'" in out.stderr
