"""The supervised trainer of ``navzoo train``: the gravity CNN (agent configs with ``kind: gravity_cnn``).

``navzoo train experiment=attitude/gravity_mle`` (or ``attitude/gravity_regression``;
docs/papers/attitude.md, "Network (MLE)"). The datasets come from GravityFromImage-v0's static
mode (``navzoo dataset gravity``) and are written on first use under ``data_root`` with the
split seeds of the config (train 0, validation 1, test 2: disjoint towns and poses).
Training: Adam, the head's loss (NLL of the label under N(mu, L L^T), or MSE), the spec's
augmentation on the fly, TensorBoard scalars per epoch, a checkpoint per epoch
(``checkpoint.pt``, the one before kept as ``checkpoint.prev.pt``, both atomic with sha256
sidecars and read back with ``weights_only=True``). Rerunning resumes, from the previous
checkpoint when the newest is damaged. SIGINT / SIGTERM stop between two batches: the
checkpoint then also holds the epoch's sample order and losses so far, and the resumed run
goes on from that batch with the same generator states, as if never stopped.

After training, on the **validation** split only:
- the residual variance (the fixed R of the regression head in the EKF), and for the MLE
  head the covariance scale the EKF uses (``R = cov_scale * cov``) is calibrated so the mean
  normalised innovation squared of the residuals matches its dof (tangent plane, 2);
- the rejection threshold on ``sqrt(S00 S11 S22)`` is the paper's 1e-4 unless
  ``rejection.keep`` is set, in which case it is the validation quantile keeping that
  fraction (the paper's threshold belongs to its VGG network's covariance scale).
The test split is touched once, for ``eval.json``: MAE roll / pitch (deg) of every
prediction, of the kept ones and the kept fraction, and the "statistics" baseline (the
mean training label, spec: 15.3 / 14.8 deg).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from navzoo.core.atomic import (
    CheckpointError,
    backup_path,
    first_loadable,
    remove_stale_temporaries,
    save_with_backup,
    sidecar_path,
    verify_checksum,
)
from navzoo.core.signals import stop_on_signals
from navzoo.zoo.runs import finished_result, run_dir_for, save_run_config, write_eval

__all__ = ["run_gravity_training", "latest_training_state", "ensure_split", "attitude_mae", "residual_variance"]


def ensure_split(cfg: DictConfig, split: str) -> dict[str, np.ndarray]:
    """The dataset split ``split`` of the run config, rendered first if it is not on disk."""
    from navzoo.envs.gravity.dataset import load_dataset, write_dataset

    data = cfg.agent.data
    env_kwargs = OmegaConf.to_container(cfg.env.kwargs, resolve=True)
    size = int(env_kwargs.get("image_size", 64))
    folder = Path(data.root) / f"{size}px" / split
    n, seed = int(data.sizes[split]), int(data.seeds[split])
    meta = folder / "meta.json"
    if meta.exists():
        info = json.loads(meta.read_text())
        if info["count"] != n or info["seed"] != seed:
            raise ValueError(f"{folder} holds {info['count']} frames of seed {info['seed']}, the config asks for "
                             f"{n} of seed {seed}; remove the folder or change agent.data.root")
    else:
        write_dataset(str(folder), n, seed, **env_kwargs)
    return load_dataset(str(folder))


def attitude_mae(g_pred: np.ndarray, g_true: np.ndarray) -> tuple[float | None, float | None]:
    """Mean absolute roll and pitch errors (deg) of predicted vs true body-frame down vectors (None if empty)."""
    from navzoo.core.rotations import attitude_error_deg, attitude_from_gravity

    if len(g_pred) == 0:
        return None, None
    er, ep = attitude_error_deg(*attitude_from_gravity(g_pred), *attitude_from_gravity(g_true))
    return float(np.mean(er)), float(np.mean(ep))


def residual_variance(g_pred: np.ndarray, g_true: np.ndarray) -> float:
    """Per-axis variance (rad^2) of the tangent-plane residual: mean squared angle / 2 (2 dof)."""
    cos = np.clip(np.sum(g_pred * g_true, axis=1), -1.0, 1.0)
    return float(np.mean(np.arccos(cos) ** 2) / 2.0)


def _augmented_batch(images, labels, rng, aug: dict):
    from navzoo.estimators.attitude.augment import random_augment, to_tensor

    if not aug.get("enabled", True):
        return to_tensor(images), torch.as_tensor(labels, dtype=torch.float32)
    out_i, out_l = [], []
    for img, lab in zip(images, labels):
        i, lab2 = random_augment(img, lab, rng, flip_p=float(aug["flip_p"]), max_roll_deg=float(aug["max_roll_deg"]),
                                 max_pitch_deg=float(aug["max_pitch_deg"]), fov_deg=float(aug["fov_deg"]))
        out_i.append(i)
        out_l.append(lab2)
    return to_tensor(np.stack(out_i)), torch.as_tensor(np.stack(out_l), dtype=torch.float32)


def _evaluate(model, data: dict, threshold: float | None) -> dict:
    from navzoo.estimators.attitude.gravity_net import predict, rejection_score_cov

    g, cov = predict(model, data["images"])
    roll, pitch = attitude_mae(g, data["gravity"])
    out = {"mae_roll": roll, "mae_pitch": pitch, "n": int(len(g))}
    if cov is not None and threshold is not None:
        keep = rejection_score_cov(cov) <= threshold
        kr, kp = attitude_mae(g[keep], data["gravity"][keep])
        out.update({"mae_roll_rejected": kr, "mae_pitch_rejected": kp, "kept_fraction": float(keep.mean())})
    return out


def _read_training_state(path: Path) -> dict:
    """A training checkpoint, read safely (``weights_only=True``) after its sidecar check."""
    verify_checksum(path)
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:
        raise CheckpointError(f"checkpoint {path} could not be loaded: {type(exc).__name__}: "
                              f"{str(exc).splitlines()[0] if str(exc) else ''}") from exc
    missing = {"model", "opt", "sched", "rng", "torch_rng", "epoch"} - set(state if isinstance(state, dict) else ())
    if missing:
        raise CheckpointError(f"checkpoint {path} lacks {sorted(missing)}")
    return state


def latest_training_state(ckpt_path: Path) -> tuple[Path | None, dict | None]:
    """(path, state) of ``checkpoint.pt``, or of ``checkpoint.prev.pt`` when that one is damaged (saying so)."""
    remove_stale_temporaries(ckpt_path.parent)
    return first_loadable([ckpt_path, backup_path(ckpt_path)], _read_training_state,
                          log=lambda line: print(line, file=sys.stderr))


def run_gravity_training(cfg: DictConfig) -> dict:
    """Train (or resume) a gravity-CNN run; returns the test evaluation written to ``eval.json``."""
    from torch.utils.tensorboard import SummaryWriter

    from navzoo.estimators.attitude.gravity_net import (
        GravityNet,
        calibrate_covariance_scale,
        load_checkpoint,
        predict,
        rejection_score_cov,
        save_checkpoint,
    )

    torch.set_num_threads(int(cfg.torch_threads))
    agent = cfg.agent
    run_dir = run_dir_for(cfg)
    final_path, ckpt_path = run_dir / "final_model.pt", run_dir / "checkpoint.pt"
    done = finished_result(cfg, run_dir, final_path.exists())
    if done is not None:
        return done
    if not cfg.resume:
        for p in (final_path, ckpt_path, backup_path(ckpt_path), run_dir / "eval.json"):
            p.unlink(missing_ok=True)
            sidecar_path(p).unlink(missing_ok=True)
    save_run_config(cfg, run_dir)
    seed = int(cfg.seed)
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    train, val = ensure_split(cfg, "train"), ensure_split(cfg, "val")
    size = train["images"].shape[1]
    model_kwargs = OmegaConf.to_container(agent.model, resolve=True)
    model = GravityNet(image_size=size, **model_kwargs)
    opt = torch.optim.Adam(model.parameters(), lr=float(agent.learning_rate), weight_decay=float(agent.weight_decay))
    epochs, batch = int(agent.epochs), int(agent.batch_size)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=epochs)
    start, resume_at, order, losses = 0, 0, None, []
    if cfg.resume:
        found, state = latest_training_state(ckpt_path)
        if found is not None:
            model.load_state_dict(state["model"])
            opt.load_state_dict(state["opt"])
            sched.load_state_dict(state["sched"])
            rng.bit_generator.state = state["rng"]
            torch.set_rng_state(state["torch_rng"])
            start, resume_at = int(state["epoch"]), int(state.get("batch_start", 0))
            if resume_at:  # stopped mid-epoch: the epoch's order and losses so far
                order, losses = state["order"].numpy(), list(state["losses"])
            print(f"resuming {run_dir} from {found.name} at epoch {start + 1}" +
                  (f", sample {resume_at}" if resume_at else ""))
    aug = OmegaConf.to_container(agent.augmentation, resolve=True)
    writer = SummaryWriter(str(run_dir / "tb"))
    t0 = time.perf_counter()
    n = len(train["images"])

    def checkpoint(epoch: int, batch_start: int = 0) -> None:
        state = {"model": model.state_dict(), "opt": opt.state_dict(), "sched": sched.state_dict(),
                 "rng": rng.bit_generator.state, "torch_rng": torch.get_rng_state(), "epoch": epoch,
                 "batch_start": batch_start}
        if batch_start:
            state |= {"order": torch.as_tensor(order), "losses": [float(v) for v in losses]}
        save_with_backup(ckpt_path, lambda f: torch.save(state, f))

    with stop_on_signals() as request:
        for epoch in range(start, epochs):
            model.train()
            if not resume_at:
                order, losses = rng.permutation(n), []
            bar = tqdm(range(resume_at, n, batch), desc=f"{cfg.name} epoch {epoch + 1}/{epochs}", unit="batch",
                       disable=not bool(cfg.callbacks.progress_bar), leave=False)
            resume_at = 0
            for i in bar:
                if request.requested:  # between batches: the epoch goes on from sample i after a resume
                    bar.close()
                    checkpoint(epoch, i)
                    writer.close()
                    print(f"{request.name}: checkpoint written to {ckpt_path} at epoch {epoch + 1}, sample {i}; "
                          "rerun the same command to resume", file=sys.stderr)
                    raise SystemExit(request.exit_code)
                idx = order[i:i + batch]
                x, y = _augmented_batch(train["images"][idx], train["gravity"][idx], rng, aug)
                loss = model.loss(x, y)
                opt.zero_grad(set_to_none=True)
                loss.backward()
                for group in model.clip_groups():
                    torch.nn.utils.clip_grad_norm_(group, float(agent.max_grad_norm))
                opt.step()
                losses.append(loss.item())
            sched.step()
            model.eval()
            with torch.no_grad():
                from navzoo.estimators.attitude.augment import to_tensor

                val_loss = float(model.loss(to_tensor(val["images"]), torch.as_tensor(val["gravity"])))
            v = _evaluate(model, val, None)
            step = epoch + 1
            writer.add_scalar("train/loss", float(np.mean(losses)), step)
            writer.add_scalar("val/loss", val_loss, step)
            writer.add_scalar("val/mae_roll_deg", v["mae_roll"], step)
            writer.add_scalar("val/mae_pitch_deg", v["mae_pitch"], step)
            writer.add_scalar("train/lr", opt.param_groups[0]["lr"], step)
            writer.flush()
            print(f"{cfg.name} epoch {step}/{epochs}: train loss {np.mean(losses):.4f}, val loss {val_loss:.4f}, "
                  f"val MAE roll {v['mae_roll']:.2f} pitch {v['mae_pitch']:.2f} deg "
                  f"({time.perf_counter() - t0:.0f} s)", flush=True)
            checkpoint(step)
    writer.close()
    train_seconds = time.perf_counter() - t0

    # calibration on the validation split (never the test split)
    model.eval()
    extra = {"fov_deg": float(aug["fov_deg"]), "image_size": int(size), "experiment": str(cfg.name)}
    threshold = None
    g_val, cov_val = predict(model, val["images"])
    extra["residual_var"] = residual_variance(g_val, val["gravity"])  # the regression head's fixed EKF R
    if model.head == "mle":
        extra["cov_scale"] = float(calibrate_covariance_scale(g_val, cov_val, val["gravity"]))
        keep = agent.rejection.get("keep")
        if keep is None:
            threshold = float(agent.rejection.threshold)
        else:
            threshold = float(np.quantile(rejection_score_cov(cov_val), float(keep)))
        extra["reject_threshold"] = threshold
    save_checkpoint(final_path, model, extra)
    model, extra = load_checkpoint(final_path)

    test = ensure_split(cfg, "test")
    result = {"experiment": str(cfg.name), "env_id": str(cfg.env.id), "seed": seed, "head": model.head,
              "train_frames": int(n), "val_frames": int(len(val["images"])), "test_frames": int(len(test["images"])),
              "dataset_seeds": OmegaConf.to_container(agent.data.seeds), "epochs": epochs,
              "train_seconds_this_session": train_seconds, "parameters": model.num_parameters(), **extra}
    result["test"] = _evaluate(model, test, threshold)
    mean_label = train["gravity"].mean(axis=0)
    result["test"]["statistics_mae_roll"], result["test"]["statistics_mae_pitch"] = attitude_mae(
        np.broadcast_to(mean_label / np.linalg.norm(mean_label), test["gravity"].shape), test["gravity"])
    write_eval(run_dir, result, indent=1, end="")
    t = result["test"]
    rejected = (f"; with rejection {t['mae_roll_rejected']} / {t['mae_pitch_rejected']} keeping "
                f"{t['kept_fraction']:.2f}") if "kept_fraction" in t else ""
    print(f"{cfg.name} seed {seed}: test MAE roll {t['mae_roll']:.2f} pitch {t['mae_pitch']:.2f} deg{rejected} "
          f"-> {run_dir}")
    return result
