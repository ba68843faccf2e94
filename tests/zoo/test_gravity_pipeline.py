"""Gravity CNN training run, attitude fusion, the AttitudeEstimate wrapper and the attitude tables."""

from __future__ import annotations

import json
import math

import gymnasium as gym
import numpy as np
import pytest
import torch

from navzoo.callbacks import AttitudeMAECallback
from navzoo.core.rotations import gravity_from_attitude
from navzoo.estimators.attitude.fusion import AttitudeFusion
from navzoo.estimators.attitude.gravity_net import GravityNet, load_checkpoint
from navzoo.wrappers import AttitudeEstimate
from navzoo.zoo.tables import attitude
from navzoo.zoo.trainers.supervised import attitude_mae, residual_variance

from ..zoo_helpers import load_script, navzoo

TINY = ["agent.data.sizes.train=48", "agent.data.sizes.val=24", "agent.data.sizes.test=24", "agent.epochs=2",
        "agent.batch_size=16", "env.kwargs.image_size=32", "callbacks.progress_bar=false"]


@pytest.fixture(scope="module")
def gravity_runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("gravity")
    common = [f"run_root={root / 'runs'}", f"agent.data.root={root / 'data'}", *TINY]
    navzoo("train", "experiment=gravity_mle", *common)
    navzoo("train", "experiment=gravity_regression", *common)
    return root


def test_training_writes_a_run_folder_and_a_calibrated_checkpoint(gravity_runs):
    run = gravity_runs / "runs" / "gravity_mle" / "0"
    for name in ("config.yaml", "checkpoint.pt", "final_model.pt", "eval.json"):
        assert (run / name).exists(), name
    assert list((run / "tb").glob("events.out.tfevents.*"))
    result = json.loads((run / "eval.json").read_text())
    assert result["dataset_seeds"] == {"train": 0, "val": 1, "test": 2}
    assert result["test_frames"] == 24 and result["train_frames"] == 48
    t = result["test"]
    assert 0 < t["mae_roll"] < 90 and 0 < t["mae_pitch"] < 90 and 0 <= t["kept_fraction"] <= 1
    assert t["statistics_mae_roll"] > 0
    model, extra = load_checkpoint(run / "final_model.pt")
    assert model.head == "mle" and extra["cov_scale"] > 0 and extra["residual_var"] > 0
    assert extra["reject_threshold"] == pytest.approx(1e-4)
    # the three splits were rendered once each, from their own seeds
    assert sorted(p.name for p in (gravity_runs / "data" / "32px").iterdir()) == ["test", "train", "val"]


def test_completed_run_is_not_retrained(gravity_runs):
    out = navzoo("train", "experiment=gravity_mle", f"run_root={gravity_runs / 'runs'}",
                 f"agent.data.root={gravity_runs / 'data'}", *TINY)
    assert "nothing to do" in out.stdout


def test_dataset_size_mismatch_is_refused(gravity_runs):
    out = navzoo("train", "experiment=gravity_mle", f"run_root={gravity_runs / 'other'}",
                 f"agent.data.root={gravity_runs / 'data'}", *TINY[1:], "agent.data.sizes.train=50", check=False)
    assert out.returncode != 0 and "holds 48 frames" in out.stderr + out.stdout


def test_static_table(gravity_runs, tmp_path):
    table = load_script("experiments/attitude/static_table.py")
    assert table.main(["--runs", str(gravity_runs / "runs"), "--out", str(tmp_path)]) == 0
    rows = json.loads((tmp_path / "attitude_static.json").read_text())["rows"]
    assert set(rows) == {"MLE with rejection", "MLE without rejection", "Regression", "Statistics (mean label)",
                         *(f"MLE with rejection, keep {k:.0%} of validation" for k in (0.9, 0.8, 0.7))}
    kept = [rows[f"MLE with rejection, keep {k:.0%} of validation"]["kept"][0] for k in (0.9, 0.8, 0.7)]
    assert kept == sorted(kept, reverse=True)  # a lower validation quantile keeps fewer test frames
    data = json.loads((tmp_path / "attitude_static.json").read_text())
    assert [r["seed"] for r in data["mle_runs"]] == [0] and data["mle_runs"][0]["reject_threshold"] > 0
    assert (tmp_path / "figures" / "attitude_static_frames.png").stat().st_size > 1000
    text = attitude.write(tmp_path).read_text()  # what navzoo leaderboard makes of the data
    assert "| Regression | 1 |" in text and "paper's threshold on sqrt(S00 S11 S22)" in text
    # a training-budget variant (runs/gravity_mle_<suffix> + gravity_regression_<suffix>) gets its own rows
    import shutil

    variant = tmp_path / "variant_runs"
    shutil.copytree(gravity_runs / "runs", variant)
    for head in ("mle", "regression"):
        shutil.copytree(variant / f"gravity_{head}", variant / f"gravity_{head}_long")
    assert table.main(["--runs", str(variant), "--out", str(tmp_path / "v")]) == 0
    rows = json.loads((tmp_path / "v" / "attitude_static.json").read_text())["rows"]
    assert {"Regression [2 epochs]", "MLE with rejection [2 epochs]", "Regression"} <= set(rows)
    # a beta-NLL variant (no regression twin) is labelled by its beta
    from omegaconf import OmegaConf

    shutil.copytree(variant / "gravity_mle", variant / "gravity_mle_beta")
    for cfg_path in (variant / "gravity_mle_beta").glob("*/config.yaml"):
        cfg = OmegaConf.load(cfg_path)
        cfg.agent.model.nll_beta = 0.5
        OmegaConf.save(cfg, cfg_path)
    assert table.main(["--runs", str(variant), "--out", str(tmp_path / "b")]) == 0
    rows = json.loads((tmp_path / "b" / "attitude_static.json").read_text())["rows"]
    assert "MLE with rejection [2 epochs, beta-NLL 0.5]" in rows
    assert "Regression [2 epochs, beta-NLL 0.5]" not in rows
    shutil.rmtree(variant / "gravity_mle_beta")
    shutil.copytree(variant / "gravity_mle", variant / "gravity_mle_faithful")
    for cfg_path in (variant / "gravity_mle_faithful").glob("*/config.yaml"):
        cfg = OmegaConf.load(cfg_path)
        cfg.agent.model.faithful = True
        OmegaConf.save(cfg, cfg_path)
    assert table.main(["--runs", str(variant), "--out", str(tmp_path / "f")]) == 0
    rows = json.loads((tmp_path / "f" / "attitude_static.json").read_text())["rows"]
    assert "MLE with rejection [2 epochs, faithful]" in rows


def test_mae_helpers():
    g = gravity_from_attitude(np.radians([10.0, -20.0]), np.radians([5.0, 0.0]))
    assert attitude_mae(g, g) == pytest.approx((0.0, 0.0))
    tilted = gravity_from_attitude(np.radians([12.0, -20.0]), np.radians([5.0, 3.0]))
    roll, pitch = attitude_mae(tilted, g)
    assert roll == pytest.approx(1.0) and pitch == pytest.approx(1.5)
    assert attitude_mae(g[:0], g[:0]) == (None, None)
    one_deg = gravity_from_attitude(np.radians(1.0), 0.0)[None]
    assert residual_variance(one_deg, gravity_from_attitude(0.0, 0.0)[None]) == pytest.approx(
        np.radians(1.0) ** 2 / 2)


def _static_stream(n: int, roll: float, pitch: float, gyro_noise: float, seed: int = 0):
    rng = np.random.default_rng(seed)
    gyro = rng.normal(0.0, gyro_noise, (n, 3))
    accel = -9.81 * gravity_from_attitude(roll, pitch) + rng.normal(0, 0.1, (n, 3))
    return gyro, accel


def test_fusion_gyro_only_is_integration_and_acc_corrects_it():
    gyro, accel = _static_stream(3000, 0.2, -0.1, 0.1)
    gyro_only = AttitudeFusion((), roll0=0.2, pitch0=-0.1)
    with_acc = AttitudeFusion(("acc",), roll0=0.0, pitch0=0.0, init_std_deg=20.0)
    for w, f in zip(gyro, accel):
        gyro_only.step(w, 0.01, accel=f)
        with_acc.step(w, 0.01, accel=f)
    assert gyro_only.counts == {}  # no gravity source: the accelerometer is ignored
    drift = math.hypot(gyro_only.roll - 0.2, gyro_only.pitch + 0.1)
    assert 0.005 < drift < 0.2  # random walk of 0.1 rad/s over 30 s: sigma ~0.055 rad per axis
    assert abs(with_acc.roll - 0.2) < np.radians(1) and abs(with_acc.pitch + 0.1) < np.radians(1)
    accepted, offered = with_acc.counts["acc"]
    assert offered == 3000 and accepted > 2900


def test_fusion_uses_the_cnn_covariance_and_rejects_uncertain_predictions():
    torch.manual_seed(0)
    net = GravityNet(image_size=32, head="mle")
    image = np.zeros((32, 32, 3), np.uint8)
    strict = AttitudeFusion(("cnn",), cnn=net, cnn_extra={"cov_scale": 1.0, "reject_threshold": 1e-12})
    loose = AttitudeFusion(("cnn",), cnn=net, cnn_extra={"cov_scale": 1.0, "reject_threshold": 1e3},
                           init_std_deg=20.0)
    for f in (strict, loose):
        f.step(np.zeros(3), 0.01, image=image)
    assert strict.counts["cnn"] == [0, 1]  # offered, rejected by sqrt(S00 S11 S22)
    assert loose.counts["cnn"][1] == 1
    with pytest.raises(ValueError, match="cnn"):
        AttitudeFusion(("cnn",))
    with pytest.raises(ValueError, match="gravity_sources"):
        AttitudeFusion(("magnetometer",))


def test_attitude_wrapper_tracks_the_truth_in_flight():
    env = AttitudeEstimate(gym.make("GravityFromImage-v0", mode="flight", flight_duration=4.0))
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    cb = AttitudeMAECallback(log_freq=10_000)
    errors = []
    for _ in range(399):
        obs, _, _, truncated, info = env.step(np.array([0, 0, -1], np.float32))
        cb.locals = {"infos": [info]}
        cb.n_calls += 1
        cb._on_step()
        errors.append(abs(obs["attitude"][0] - info["roll"]) + abs(obs["attitude"][1] - info["pitch"]))
        if truncated:
            break
    assert env.observation_space.contains(obs)
    assert np.degrees(np.mean(errors)) < 3.0  # DGSphere keeps the gyro's drift in check
    roll_mae, pitch_mae = cb.mae()
    assert 0 < roll_mae < 3.0 and 0 < pitch_mae < 3.0
    with pytest.raises(ValueError, match="flight"):
        AttitudeEstimate(gym.make("GravityFromImage-v0"))
    with pytest.raises(ValueError, match="checkpoint"):
        AttitudeEstimate(gym.make("GravityFromImage-v0", mode="flight"), sources=("cnn",))
    with pytest.raises(ValueError, match="log_freq"):
        AttitudeMAECallback(log_freq=0)


def test_flight_table_runs_every_method(gravity_runs, tmp_path):
    table = load_script("experiments/attitude/flight_table.py")
    runs = gravity_runs / "runs"
    assert table.main(["--flights", "1", "--duration", "3", "--mle", str(runs / "gravity_mle/0/final_model.pt"),
                       "--regression", str(runs / "gravity_regression/0/final_model.pt"),
                       "--out", str(tmp_path)]) == 0
    result = json.loads((tmp_path / "attitude_flight.json").read_text())
    assert set(result["rows"]) == {"Gyro", "Gyro+Acc", "Gyro+Regression", "Gyro+MLE", "Gyro+DGSphere",
                                   "Gyro+MLE+DGSphere", "Madgwick", "Mahony"}
    assert (tmp_path / "figures" / "attitude_flight.png").stat().st_size > 10_000
    md = attitude.write(tmp_path).read_text()  # what navzoo leaderboard makes of the data
    assert "## Flight" in md and "Gyro+MLE+DGSphere" in md and "## Static" not in md


@pytest.mark.parametrize("experiment, head", [("gravity_mle", "mle"), ("gravity_regression", "regression")])
def test_shipped_checkpoints_load_with_their_calibration(experiment, head):
    from ..zoo_helpers import ROOT

    path = ROOT / "checkpoints" / "attitude" / experiment / "final_model.pt"
    assert path.stat().st_size < 5 * 2**20
    model, extra = load_checkpoint(path)
    assert model.head == head and extra["image_size"] == 64 and extra["residual_var"] > 0
    if head == "mle":
        assert extra["cov_scale"] > 0 and extra["reject_threshold"] > 0
    level = np.full((1, 64, 64, 3), 128, np.uint8)
    from navzoo.estimators.attitude.gravity_net import predict

    g, _ = predict(model, level)
    assert np.isclose(np.linalg.norm(g), 1.0)
