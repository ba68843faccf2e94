"""navzoo.zoo.provenance: the record every result file and run folder carries, in and outside a git checkout."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import time
from importlib import metadata

from omegaconf import OmegaConf

from navzoo.zoo import provenance as prov
from navzoo.zoo.provenance import env_of, env_version, git_state, is_dirty, provenance
from navzoo.zoo.runs import save_run_config, write_eval

from ..zoo_helpers import ROOT

FIELDS = {"navzoo_version", "git_commit", "git_dirty", "env_id", "env_version", "python", "packages"}


def _git(repo, *args):
    subprocess.run(["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t", *args], check=True,
                   capture_output=True)


def test_the_record_names_the_code_the_env_and_the_libraries():
    import navzoo

    record = provenance("QuadDepthAvoid-v1")
    assert set(record) == FIELDS and json.loads(json.dumps(record)) == record  # plain JSON
    assert record["navzoo_version"] == navzoo.__version__ and record["python"] == platform.python_version()
    assert record["env_id"] == "QuadDepthAvoid-v1" and record["env_version"] == 1
    assert set(record["packages"]) == {"gymnasium", "stable-baselines3", "torch", "pybullet"}
    assert record["packages"]["gymnasium"] == metadata.version("gymnasium")
    assert record["packages"]["stable-baselines3"] == metadata.version("stable-baselines3")
    assert prov.package_versions(["surely-not-installed-navzoo-x"]) == {"surely-not-installed-navzoo-x": None}
    assert (record["git_commit"], record["git_dirty"]) == git_state()  # this checkout's, when it is one


def test_env_versions_come_from_gymnasiums_id_parser():
    assert env_version("QuadDepthAvoid-v1") == 1 and env_version("navzoo:DynamicObstacleNav-v0") == 0
    assert env_version("ns/Thing-v12") == 12
    assert env_version("NoVersion") is None and env_version(None) is None and env_version("bad id -v") is None
    assert provenance(None)["env_version"] is None


def test_git_commit_and_dirty_flag_of_a_checkout(tmp_path):
    repo = tmp_path / "repo"
    repo.mkdir()
    _git(repo, "init", "-q")
    assert git_state(repo, cached=False) == (None, None)  # a repository without a commit
    (repo / "a.py").write_text("x = 1\n")
    _git(repo, "add", "a.py")
    _git(repo, "commit", "-q", "-m", "one")
    head = subprocess.run(["git", "-C", str(repo), "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    assert git_state(repo, cached=False) == (head, False)
    (repo / "untracked.txt").write_text("not tracked\n")
    assert git_state(repo, cached=False) == (head, False)  # untracked files do not make a tree dirty
    (repo / "a.py").write_text("x = 2\n")
    assert git_state(repo, cached=False) == (head, True)
    record = provenance("X-v0", root=repo)
    assert record["git_commit"] == head and record["git_dirty"] is True
    # a folder inside a checkout is not the checkout navzoo runs from (site-packages in a project's tree)
    (repo / "sub").mkdir()
    assert git_state(repo / "sub", cached=False) == (None, None)


def test_outside_a_git_checkout_and_without_git(tmp_path, monkeypatch):
    record = provenance("DynamicObstacleNav-v0", root=tmp_path)
    assert record["git_commit"] is None and record["git_dirty"] is None
    assert record["env_version"] == 0 and record["navzoo_version"] and record["packages"]["gymnasium"]
    monkeypatch.setenv("PATH", str(tmp_path))  # no git on the PATH
    assert git_state(ROOT, cached=False) == (None, None)
    fake = tmp_path / "git"  # a git that hangs: given up after the timeout
    fake.write_text("#!/bin/sh\nsleep 30\n")
    fake.chmod(0o755)
    monkeypatch.setattr(prov, "GIT_TIMEOUT_S", 0.3)
    start = time.perf_counter()
    assert git_state(ROOT, cached=False) == (None, None)
    assert time.perf_counter() - start < 5


def test_git_runs_once_per_process(monkeypatch):
    calls = []
    real = subprocess.run

    def counting(*args, **kwargs):
        calls.append(args)
        return real(*args, **kwargs)

    monkeypatch.setattr(prov.subprocess, "run", counting)
    prov._cached_git_state.cache_clear()
    first = provenance("X-v0")
    n = len(calls)
    assert 1 <= n <= 3
    assert provenance("Y-v1")["git_commit"] == first["git_commit"] and len(calls) == n


def test_env_and_dirty_readers_treat_legacy_files_as_unknown():
    assert env_of({"env_id": "QuadDepthAvoid-v0"}) == "QuadDepthAvoid-v0"  # landed: the file's own field
    assert env_of({"env_id": "QuadDepthAvoid-v0", "provenance": {"env_id": "navzoo:QuadDepthAvoid-v1"}}) \
        == "QuadDepthAvoid-v1"
    assert env_of({}) is None and env_of({"provenance": None}) is None
    assert not is_dirty({}) and not is_dirty({"provenance": {"git_dirty": None}})
    assert is_dirty({"provenance": {"git_dirty": True}})


def test_run_folders_record_provenance(tmp_path):
    cfg = OmegaConf.create({"name": "x", "seed": 0, "resume": False,
                            "env": {"id": "QuadDepthAvoid-v1", "n": "${seed}"}})
    run = tmp_path / "x" / "0"
    save_run_config(cfg, run)
    assert OmegaConf.load(run / "config.yaml").env.n == 0  # resolved
    first = json.loads((run / "provenance.json").read_text())
    assert set(first) == FIELDS and first["env_id"] == "QuadDepthAvoid-v1" and first["env_version"] == 1
    assert not [p for p in os.listdir(run) if p.endswith(".tmp")]  # atomic writes leave no temporary file
    # a resumed run keeps the provenance it started with; a changed one is kept beside it
    (run / "provenance.json").write_text(json.dumps({**first, "git_commit": "0" * 40}))
    save_run_config(OmegaConf.merge(cfg, {"resume": True}), run)
    assert json.loads((run / "provenance.json").read_text())["git_commit"] == "0" * 40
    assert json.loads((run / "provenance_resumed.json").read_text()) == first
    save_run_config(cfg, run)  # started over: its own provenance
    assert json.loads((run / "provenance.json").read_text()) == first
    result = {"experiment": "x", "env_id": "DynamicObstacleNav-v0", "success_rate": 0.5}
    write_eval(run, result, indent=1, end="")
    data = json.loads((run / "eval.json").read_text())
    assert data["provenance"]["env_id"] == "DynamicObstacleNav-v0" and data["success_rate"] == 0.5
    assert result["provenance"] == data["provenance"]  # the caller's record has it too


def test_nothing_heavy_is_imported():
    """Package versions come from distribution metadata: asking for torch's does not import torch."""
    code = ("import sys; from navzoo.zoo.provenance import provenance; provenance('QuadDepthAvoid-v1'); "
            "print('torch' in sys.modules, 'pybullet' in sys.modules, 'stable_baselines3' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.split() == ["False", "False", "False"]
