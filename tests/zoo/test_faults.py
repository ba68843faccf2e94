"""Fault injection: kills, stop signals, damaged files, a full disk, tampered checkpoints.

Every case ends either in a correct resume (from the newest checkpoint that was complete,
so at most one checkpoint interval is lost) or in a one-line error naming the file, with
no traceback. Runs go through ``tests/zoo/fault_runner.py``, which wraps the functions
the shipped code calls (``navzoo.core.atomic.atomic_write``, SB3's callback step, Adam's
step) to fault at a known point; the code under test is unchanged.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_module

from navzoo.agents.sb3 import load_model
from navzoo.callbacks.checkpoint import checkpoint_sets, set_files
from navzoo.core.atomic import CheckpointError, ChecksumError, save_with_backup, sidecar_path, verify_checksum
from navzoo.zoo.trainers.sb3 import _resume_point

from ..zoo_helpers import ROOT, tiny

RUNNER = Path(__file__).with_name("fault_runner.py")
SB3_RUN = ("nav_risk", "td3", "0")


def run_with_fault(fault: str, *overrides: str, timeout: int = 300) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "HYDRA_FULL_ERROR": "0"}
    return subprocess.run([sys.executable, str(RUNNER), fault, "--", *overrides], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


def steps_in(model_zip: Path) -> int:
    with zipfile.ZipFile(model_zip) as z:
        return json.loads(z.read("data"))["num_timesteps"]


def sb3_overrides(root: Path, steps: int = 600, **extra) -> list[str]:
    return ["experiment=nav_risk/td3", "seed=0", "curriculum=[]", "callbacks.keep_checkpoints=3",
            *tiny(root, steps=steps, **{"callbacks.final_eval_episodes": 1, **extra})]


def no_deep_traceback(proc: subprocess.CompletedProcess) -> None:
    assert "Traceback" not in proc.stderr + proc.stdout, proc.stderr[-3000:]


def damage(path: Path, how: str) -> None:
    data = path.read_bytes()
    if how == "truncate":
        path.write_bytes(data[: len(data) // 2])
    elif how == "zero":
        path.write_bytes(b"\0" * len(data))
    elif how == "bitflip":
        i = len(data) // 2
        path.write_bytes(data[:i] + bytes([data[i] ^ 0x10]) + data[i + 1:])
    else:
        raise ValueError(how)


# ------------------------------------------------------------------ SB3: kills, signals, a full disk
def test_sigkill_at_random_points_resumes_from_the_newest_checkpoint(tmp_path):
    """Two SIGKILLs at random moments; each rerun resumes from the newest set on disk at the kill."""
    rng = random.Random(55)
    args = [sys.executable, str(RUNNER), "none", "--",
            *sb3_overrides(tmp_path, steps=2400, **{"callbacks.checkpoint_freq": 300})]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    ckpts = tmp_path.joinpath(*SB3_RUN, "checkpoints")
    newest_before = 0
    for _ in range(2):
        proc = subprocess.Popen(args, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                text=True)
        deadline = time.time() + 240
        while time.time() < deadline and max((s for s, _ in checkpoint_sets(ckpts)), default=0) <= newest_before:
            time.sleep(0.1)
        time.sleep(rng.uniform(0.0, 1.5))
        proc.kill()
        out, _ = proc.communicate()
        if newest_before:
            assert f"from model_{newest_before}.zip" in out, out  # the newest set at the last kill
        newest_before = max(s for s, _ in checkpoint_sets(ckpts))
    done = run_with_fault("none", *sb3_overrides(tmp_path, steps=2400, **{"callbacks.checkpoint_freq": 300}))
    assert done.returncode == 0, done.stderr[-2000:]
    assert f"from model_{newest_before}.zip" in done.stdout
    assert steps_in(tmp_path.joinpath(*SB3_RUN, "final_model.zip")) == 2400


@pytest.mark.parametrize("pattern", ["model_", "replay_buffer_"])
def test_kill_during_a_checkpoint_write_resumes_from_the_set_before(tmp_path, pattern):
    killed = run_with_fault(f"kill_in_write:{pattern}:2", *sb3_overrides(tmp_path))
    assert killed.returncode == -signal.SIGKILL
    ckpts = tmp_path.joinpath(*SB3_RUN, "checkpoints")
    assert [s for s, _ in checkpoint_sets(ckpts)] == [200]  # the second set never got its model file
    assert list(ckpts.glob(".*.tmp")), "the half-written temporary file is what a kill leaves"
    resumed = run_with_fault("none", *sb3_overrides(tmp_path))
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert "from model_200.zip" in resumed.stdout
    assert steps_in(tmp_path.joinpath(*SB3_RUN, "final_model.zip")) == 600
    assert not list(ckpts.glob(".*.tmp"))


def test_full_disk_during_a_checkpoint_is_a_one_line_error_and_keeps_the_last_set(tmp_path):
    full = run_with_fault("enospc:model_:2", *sb3_overrides(tmp_path))
    assert full.returncode == 1
    no_deep_traceback(full)
    lines = [line for line in full.stderr.splitlines() if "No space left on device" in line]
    assert len(lines) == 1 and "model_400.zip" in lines[0], full.stderr[-2000:]
    ckpts = tmp_path.joinpath(*SB3_RUN, "checkpoints")
    assert [s for s, _ in checkpoint_sets(ckpts)] == [200] and not list(ckpts.glob(".*.tmp"))
    assert verify_checksum(ckpts / "model_200.zip")
    resumed = run_with_fault("none", *sb3_overrides(tmp_path))
    assert resumed.returncode == 0 and "from model_200.zip" in resumed.stdout


def test_sigterm_writes_a_checkpoint_and_the_rerun_continues_from_it(tmp_path):
    stopped = run_with_fault("term_at_step:150", *sb3_overrides(tmp_path))
    assert stopped.returncode == 128 + signal.SIGTERM
    no_deep_traceback(stopped)
    ckpts = tmp_path.joinpath(*SB3_RUN, "checkpoints")
    steps = max(s for s, _ in checkpoint_sets(ckpts))
    assert 150 * 2 <= steps < 600 and f"SIGTERM: checkpoint written to {ckpts / f'model_{steps}.zip'}" in \
        stopped.stderr.replace("\n", "")
    resumed = run_with_fault("none", *sb3_overrides(tmp_path))
    assert f"from model_{steps}.zip ({steps} steps)" in resumed.stdout
    assert steps_in(tmp_path.joinpath(*SB3_RUN, "final_model.zip")) == 600


# ------------------------------------------------------------------ SB3: damaged checkpoint files
@pytest.fixture(scope="module")
def sb3_run(tmp_path_factory):
    """A finished tiny TD3 run with VecNormalize: checkpoint sets at 200, 400 and 600 steps."""
    root = tmp_path_factory.mktemp("sb3_faults")
    proc = run_with_fault("none", *sb3_overrides(root, **{"env.vec_normalize": "true"}))
    assert proc.returncode == 0, proc.stderr[-2000:]
    return root


def compose_run_cfg(root: Path):
    with initialize_config_module(config_module="navzoo.zoo_configs", version_base="1.3"):
        return compose("train", overrides=sb3_overrides(root, **{"env.vec_normalize": "true"}))


# a flipped bit in a pickle or JSON file without its checksum can still parse (that is what the
# sidecar is for), so that combination is not a case; a zip's CRC catches it in the model
DAMAGE_CASES = [(kind, how, sidecar) for kind in ("model", "replay_buffer", "vecnormalize", "rng")
                for how in ("truncate", "zero", "bitflip") for sidecar in (True, False)
                if sidecar or how != "bitflip" or kind == "model"]


@pytest.mark.parametrize("kind, how, sidecar", DAMAGE_CASES,
                         ids=[f"{k}-{h}-{'sidecar' if s else 'no-sidecar'}" for k, h, s in DAMAGE_CASES])
def test_resume_walks_back_past_a_damaged_checkpoint_file(sb3_run, tmp_path, capsys, kind, how, sidecar):
    root = tmp_path / "runs"
    shutil.copytree(sb3_run, root)
    run_dir = root.joinpath(*SB3_RUN)
    ckpt_dir = run_dir / "checkpoints"
    assert [s for s, _ in checkpoint_sets(ckpt_dir)] == [600, 400, 200]
    target = set_files(ckpt_dir, 600)[kind]
    damage(target, how)
    if not sidecar:
        for files in (set_files(ckpt_dir, s) for s in (600, 400, 200)):
            for path in files.values():
                sidecar_path(path).unlink(missing_ok=True)
    loaded = _resume_point(compose_run_cfg(root), ckpt_dir, run_dir)
    assert loaded["steps"] == 400 and loaded["model"].num_timesteps == 400
    err = capsys.readouterr().err
    assert f"skipping checkpoint {ckpt_dir / 'model_600.zip'}" in err
    assert (str(target) in err) or kind == "model", err  # the damaged file is named


def test_resume_with_every_set_damaged_is_one_error_naming_them(sb3_run, tmp_path):
    root = tmp_path / "runs"
    shutil.copytree(sb3_run, root)
    run_dir = root.joinpath(*SB3_RUN)
    for steps in (600, 400, 200):
        damage(set_files(run_dir / "checkpoints", steps)["model"], "truncate")
    with pytest.raises(CheckpointError, match=r"cannot resume .*model_600.zip, model_400.zip, model_200.zip"):
        _resume_point(compose_run_cfg(root), run_dir / "checkpoints", run_dir)


def test_a_finished_run_whose_eval_json_is_damaged_evaluates_again(sb3_run, tmp_path):
    root = tmp_path / "runs"
    shutil.copytree(sb3_run, root)
    eval_json = root.joinpath(*SB3_RUN, "eval.json")
    damage(eval_json, "truncate")
    again = run_with_fault("none", *sb3_overrides(root, **{"env.vec_normalize": "true"}))
    assert again.returncode == 0, again.stderr[-2000:]
    assert "eval.json" in again.stderr and json.loads(eval_json.read_text())["episodes"] == 1


# ------------------------------------------------------------------ A3C and gravity checkpoints
@pytest.mark.parametrize("how", ["truncate", "zero", "bitflip"])
def test_a3c_resume_falls_back_to_the_previous_checkpoint(tmp_path, capsys, how):
    from navzoo.agents.a3c import GRUA3C

    from ..agents.a3c_helpers import CountingEnv

    agent = GRUA3C({"factory": CountingEnv}, n_workers=1, hidden_size=8)
    agent.num_episodes = 10
    agent.save(tmp_path / "checkpoint.pt", keep_previous=True)
    agent.num_episodes = 20
    agent.save(tmp_path / "checkpoint.pt", keep_previous=True)
    damage(tmp_path / "checkpoint.pt", how)
    other = GRUA3C({"factory": CountingEnv}, n_workers=1, hidden_size=8)
    assert other.restore_latest(tmp_path) == tmp_path / "checkpoint.prev.pt" and other.num_episodes == 10
    assert f"skipping checkpoint {tmp_path / 'checkpoint.pt'}" in capsys.readouterr().err


@pytest.mark.parametrize("how", ["truncate", "zero", "bitflip"])
def test_gravity_resume_falls_back_to_the_previous_checkpoint(tmp_path, capsys, how):
    from navzoo.zoo.trainers.supervised import latest_training_state

    ckpt = tmp_path / "checkpoint.pt"
    for epoch in (1, 2):
        state = {"model": {"w": torch.ones(3) * epoch}, "opt": {}, "sched": {}, "epoch": epoch,
                 "rng": np.random.default_rng(epoch).bit_generator.state, "torch_rng": torch.get_rng_state()}
        save_with_backup(ckpt, lambda f, state=state: torch.save(state, f))
    damage(ckpt, how)
    path, state = latest_training_state(ckpt)
    assert path == tmp_path / "checkpoint.prev.pt" and state["epoch"] == 1
    assert f"skipping checkpoint {ckpt}" in capsys.readouterr().err


def test_gravity_sigterm_mid_epoch_resumes_as_if_never_stopped(tmp_path):
    """Stopped after 5 of 12 batches (mid-epoch 2) and resumed: the weights equal an uninterrupted run's."""
    small = ["agent.data.sizes.train=48", "agent.data.sizes.val=16", "agent.data.sizes.test=16", "agent.epochs=4",
             "agent.batch_size=16", "env.kwargs.image_size=32", "callbacks.progress_bar=false",
             "agent.model.width=8", "agent.model.hidden=16", f"agent.data.root={tmp_path / 'data'}"]
    straight = run_with_fault("none", "experiment=attitude/gravity_mle", f"run_root={tmp_path / 'a'}", *small)
    assert straight.returncode == 0, straight.stderr[-2000:]
    stopped = run_with_fault("term_at_batch:5", "experiment=attitude/gravity_mle", f"run_root={tmp_path / 'b'}",
                             *small)
    assert stopped.returncode == 128 + signal.SIGTERM and "epoch 2, sample 32" in stopped.stderr, stopped.stderr
    no_deep_traceback(stopped)
    resumed = run_with_fault("none", "experiment=attitude/gravity_mle", f"run_root={tmp_path / 'b'}", *small)
    assert resumed.returncode == 0 and "at epoch 2, sample 32" in resumed.stdout, resumed.stdout
    a = torch.load(next((tmp_path / "a").rglob("final_model.pt")), weights_only=True)["state_dict"]
    b = torch.load(next((tmp_path / "b").rglob("final_model.pt")), weights_only=True)["state_dict"]
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def test_a3c_sigterm_through_navzoo_train_checkpoints_and_the_rerun_resumes(tmp_path):
    quick = ["experiment=quad/gru_a3c", f"run_root={tmp_path}", "agent.model.checkpoint_every=2",
             "agent.model.n_workers=1", "agent.evaluation.milestones=[]", "callbacks.final_eval_episodes=1",
             "callbacks.progress_bar=false", "env.kwargs.level=1"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, str(RUNNER), "none", "--", *quick, "agent.total_episodes=400"], cwd=ROOT,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ckpt = tmp_path / "quad" / "gru_a3c" / "0" / "checkpoint.pt"
    deadline = time.time() + 240
    while time.time() < deadline and not ckpt.exists():
        time.sleep(0.2)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM and f"SIGTERM: checkpoint written to {ckpt}" in err, err[-2000:]
    episodes = torch.load(ckpt, weights_only=True)["num_episodes"]
    resumed = run_with_fault("none", *quick, f"agent.total_episodes={episodes + 2}")
    assert resumed.returncode == 0 and f"resuming from {ckpt}: {episodes} episodes" in resumed.stdout


# ------------------------------------------------------------------ shipped checkpoints
SHIPPED = sorted([*ROOT.glob("checkpoints/*/*/final_model.pt"), *ROOT.glob("checkpoints/*/*/final_model.zip")])


def test_every_shipped_checkpoint_is_in_the_manifest_and_matches():
    manifest = json.loads((ROOT / "checkpoints" / "checkpoints.json").read_text())["sha256"]
    assert sorted(manifest) == sorted(p.relative_to(ROOT / "checkpoints").as_posix() for p in SHIPPED)
    for path in SHIPPED:
        assert verify_checksum(path, required=True)


def _load_shipped(path: Path):
    if path.suffix == ".zip":
        from stable_baselines3 import TD3

        return load_model(path, TD3)
    if "quad" in path.parts:
        from navzoo.agents.a3c import GRUA3C

        return GRUA3C.load(path)
    from navzoo.estimators.attitude.gravity_net import load_checkpoint

    return load_checkpoint(path)


@pytest.mark.parametrize("drop_sidecar", [False, True], ids=["sidecar", "manifest-only"])
@pytest.mark.parametrize("kind", ["nav_risk/td3/final_model.zip", "quad/gru_a3c_cl/final_model.pt",
                                  "attitude/gravity_mle/final_model.pt"])
def test_a_tampered_shipped_checkpoint_is_refused(tmp_path, kind, drop_sidecar):
    copy = tmp_path / "checkpoints"
    (copy / kind).parent.mkdir(parents=True)
    shutil.copy(ROOT / "checkpoints" / "checkpoints.json", copy / "checkpoints.json")
    for name in (kind, kind + ".sha256"):
        shutil.copy(ROOT / "checkpoints" / name, copy / name)
    if drop_sidecar:
        sidecar_path(copy / kind).unlink()
    damage(copy / kind, "bitflip")
    with pytest.raises(ChecksumError, match=f"{copy / kind}.*refusing to load it"):
        _load_shipped(copy / kind)
