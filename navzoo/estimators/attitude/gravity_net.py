"""Gravity-from-image CNN with uncertainty (docs/papers/attitude.md, "Network (MLE)").

A compact CNN trained from scratch (the paper's ImageNet VGG16 cannot be downloaded here) maps
one camera image (conventions in :mod:`navzoo.estimators.attitude.augment`: uint8 H x W x 3, or
float N x 3 x H x W normalised with mean = std = 0.5) to the body-frame DOWN unit vector ``g``
(:mod:`navzoo.core.rotations`; level = (0, 0, -1)).

Heads
-----
* ``head="mle"``: 9 outputs ``o``. Mean ``mu = o[0:3] / |o[0:3]|``. With ``l = o[3:9]``
  (``l0 .. l5``) the lower-triangular Cholesky factor is, row by row::

      L = [[exp(l0),       0,       0],
           [     l1, exp(l2),       0],
           [     l3,      l4, exp(l5)]]        S = L L^T

  (``o[3] -> L00``, ``o[4] -> L10``, ``o[5] -> L11``, ``o[6] -> L20``, ``o[7] -> L21``,
  ``o[8] -> L22``). The log-diagonal entries are clamped to ``[LOG_DIAG_MIN, LOG_DIAG_MAX]`` =
  [-9, 3] before ``exp`` so the NLL stays finite: the residual of two unit vectors has a
  second-order radial component only, and the network may otherwise drive one variance to 0.
  Loss: :func:`mle_nll` = mean of ``-MultivariateNormal(mu, scale_tril=L).log_prob(target)``
  (computed in closed form with a triangular solve; equal to torch's, see the tests).
  ``nll_beta = b > 0`` turns it into the beta-NLL of Seitzer et al. (ICLR 2022): each sample's
  NLL is weighted by ``stopgrad(det(S)^(1/3))^b``, so samples the network calls uncertain do
  not lose their pull on the mean (plain NLL scales the mean's gradient by ``S^-1``, which
  starves exactly the hard frames). ``b = 0`` (default) is the spec's plain NLL, ``b = 1``
  gives the mean an MSE-like gradient while the covariance is still fitted.
  ``faithful=True`` is the "faithful heteroscedastic regression" of Stirn et al. (AISTATS
  2023): the mean outputs ``o[0:3]`` are trained by the regression head's MSE, and the
  covariance by the NLL with the mean detached and the covariance outputs computed from
  detached penultimate features by a head of its own (``cov_head``), so the covariance cannot
  pull the mean or the shared trunk; :meth:`GravityNet.clip_groups` clips the two heads'
  gradients separately. The mean is then trained like a regression network's, and rejection
  still uses ``S``.
* ``head="regression"`` (the paper's baseline): 3 raw outputs, loss :func:`regression_loss` = MSE
  between the **raw** outputs and the unit label (the network learns unit-length outputs);
  :func:`predict` returns the outputs L2-normalised, and no covariance.

Rejection (spec): :func:`rejection_score` = ``sqrt(S00) sqrt(S11) sqrt(S22)``; a prediction is
dropped when the score exceeds a threshold (paper: 1e-4 offline, 1.2e-4 in flight; those
numbers belong to the paper's network, hence the threshold is a parameter everywhere).

Covariance calibration for the EKF (``R = s * cov``): :func:`calibrate_covariance_scale`.

No Gymnasium import here.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from navzoo.core.atomic import atomic_save, verify_checksum
from navzoo.estimators.attitude.augment import to_tensor

__all__ = [
    "HEADS",
    "LOG_DIAG_MIN",
    "LOG_DIAG_MAX",
    "REJECT_THRESHOLD_OFFLINE",
    "REJECT_THRESHOLD_FLIGHT",
    "GravityNet",
    "mle_outputs_to_mu_tril",
    "mle_nll",
    "regression_loss",
    "rejection_score",
    "rejection_score_cov",
    "reject",
    "images_to_tensor",
    "predict",
    "calibrate_covariance_scale",
    "save_checkpoint",
    "load_checkpoint",
]

HEADS = ("mle", "regression")
LOG_DIAG_MIN = -9.0
LOG_DIAG_MAX = 3.0
REJECT_THRESHOLD_OFFLINE = 1e-4
REJECT_THRESHOLD_FLIGHT = 1.2e-4
MIN_IMAGE_SIZE, MAX_IMAGE_SIZE = 16, 224
_CKPT_FORMAT = "navzoo.gravity_net"
_CKPT_VERSION = 1
_LOG_2PI = math.log(2.0 * math.pi)


def _image_hw(image_size) -> tuple[int, int]:
    if isinstance(image_size, (int, np.integer)) and not isinstance(image_size, bool):
        hw = (int(image_size), int(image_size))
    elif (isinstance(image_size, Sequence) and len(image_size) == 2
          and all(isinstance(s, (int, np.integer)) and not isinstance(s, bool) for s in image_size)):
        hw = (int(image_size[0]), int(image_size[1]))
    else:
        raise ValueError(f"image_size must be an int or a (height, width) pair of ints, got {image_size!r}")
    if not all(MIN_IMAGE_SIZE <= s <= MAX_IMAGE_SIZE for s in hw):
        raise ValueError(f"image_size must be within [{MIN_IMAGE_SIZE}, {MAX_IMAGE_SIZE}] pixels, got {image_size!r}")
    return hw


class GravityNet(nn.Module):
    """Compact CNN: 5 blocks (3x3 conv stride 2 + BatchNorm + ReLU), pooling, 3 FC layers.

    Channels ``width * (1, 2, 4, 4, 8)``; the last feature map is average-pooled to a fixed
    ``pool x pool`` grid (not a global average: where the horizon is matters) and flattened;
    FC ``-> hidden -> hidden // 2 -> 9 (mle) | 3 (regression)`` with ReLU and dropout.
    Defaults (64 x 64, width 32, hidden 256, pool 2): about 0.83 M parameters (3.3 MB float32).

    ``forward`` returns the raw outputs; :meth:`decode` turns them into ``(mu, L)`` (mle) or
    ``(unit g, None)`` (regression); :meth:`loss` is the head's training loss.
    """

    def __init__(self, image_size=64, head: str = "mle", width: int = 32, dropout: float = 0.1,
                 hidden: int = 256, pool: int = 2, nll_beta: float = 0.0, faithful: bool = False):
        super().__init__()
        if head not in HEADS:
            raise ValueError(f"head must be one of {HEADS}, got {head!r}")
        hw = _image_hw(image_size)
        for name, val, lo in (("width", width, 1), ("hidden", hidden, 2), ("pool", pool, 1)):
            if not isinstance(val, (int, np.integer)) or isinstance(val, bool) or val < lo:
                raise ValueError(f"{name} must be an int >= {lo}, got {val!r}")
        if not 0.0 <= float(dropout) < 1.0:
            raise ValueError(f"dropout must be in [0, 1), got {dropout!r}")
        if not 0.0 <= float(nll_beta) <= 1.0:
            raise ValueError(f"nll_beta must be in [0, 1], got {nll_beta!r}")
        if head != "mle" and float(nll_beta) != 0.0:
            raise ValueError(f"nll_beta applies to head='mle' only, got nll_beta={nll_beta!r} with head={head!r}")
        if not isinstance(faithful, (bool, np.bool_)):
            raise ValueError(f"faithful must be a bool, got {faithful!r}")
        if faithful and (head != "mle" or float(nll_beta) != 0.0):
            raise ValueError(f"faithful=True needs head='mle' and nll_beta=0, got head={head!r}, nll_beta={nll_beta!r}")
        self.image_size = hw
        self.head = head
        self.config = {"image_size": list(hw), "head": head, "width": int(width), "dropout": float(dropout),
                       "hidden": int(hidden), "pool": int(pool), "nll_beta": float(nll_beta),
                       "faithful": bool(faithful)}
        chans = [3] + [int(width) * m for m in (1, 2, 4, 4, 8)]
        layers = []
        for cin, cout in zip(chans[:-1], chans[1:]):
            layers += [nn.Conv2d(cin, cout, 3, stride=2, padding=1, bias=False), nn.BatchNorm2d(cout),
                       nn.ReLU(inplace=True)]
        self.features = nn.Sequential(*layers)
        self.pool = nn.AdaptiveAvgPool2d(int(pool))
        n_out = 9 if head == "mle" and not faithful else 3
        h1, h2 = int(hidden), int(hidden) // 2
        self.fc = nn.Sequential(
            nn.Flatten(), nn.Linear(chans[-1] * int(pool) ** 2, h1), nn.ReLU(inplace=True), nn.Dropout(dropout),
            nn.Linear(h1, h2), nn.ReLU(inplace=True), nn.Dropout(dropout), nn.Linear(h2, n_out))
        last = self.fc[-1]
        nn.init.normal_(last.weight, std=0.01)
        with torch.no_grad():
            last.bias.zero_()
            last.bias[2] = -1.0  # start at the level down vector (0, 0, -1)
            if n_out == 9:
                last.bias[[3, 5, 8]] = -1.0  # sigma ~ 0.37 on each diagonal
        if faithful:  # the Cholesky outputs o[3:9] get a head of their own (own gradient clipping)
            self.cov_head = nn.Linear(h2, 6)
            nn.init.normal_(self.cov_head.weight, std=0.01)
            with torch.no_grad():
                self.cov_head.bias.zero_()
                self.cov_head.bias[[0, 2, 5]] = -1.0

    def _check_input(self, x: torch.Tensor) -> None:
        if x.ndim != 4 or x.shape[1] != 3 or tuple(x.shape[2:]) != self.image_size:
            raise ValueError(f"expected input N x 3 x {self.image_size[0]} x {self.image_size[1]}, "
                             f"got shape {tuple(x.shape)}")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        self._check_input(x)
        h = self._penultimate(x)
        out = self.fc[-1](h)
        return torch.cat([out, self.cov_head(h)], dim=1) if self.config["faithful"] else out

    def _penultimate(self, x: torch.Tensor) -> torch.Tensor:
        """Features entering the last FC layer (and, with ``faithful``, the covariance head)."""
        return self.fc[:-1](self.pool(self.features(x)))

    def clip_groups(self) -> list[list[nn.Parameter]]:
        """Parameter groups whose gradients are clipped separately: all of them in one group,
        or, with ``faithful``, the covariance head apart (its NLL gradient is ~1000x the
        mean's MSE gradient, and one shared clip would starve the mean)."""
        if not self.config["faithful"]:
            return [list(self.parameters())]
        cov = {id(p) for p in self.cov_head.parameters()}
        return [[p for p in self.parameters() if id(p) not in cov], list(self.cov_head.parameters())]

    def decode(self, out: torch.Tensor):
        """Raw outputs -> ``(mu (N, 3) unit, L (N, 3, 3))`` for mle, ``(unit g, None)`` for regression."""
        if self.head == "mle":
            return mle_outputs_to_mu_tril(out)
        return F.normalize(out, dim=-1, eps=1e-12), None

    def loss(self, x: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        """Training loss of the head on a normalised batch ``x`` and unit labels ``target`` (N, 3)."""
        if self.config["faithful"]:
            return self._faithful_loss(x, target)
        out = self(x)
        if self.head == "mle":
            mu, L = mle_outputs_to_mu_tril(out)
            return mle_nll(mu, L, target, beta=self.config["nll_beta"])
        return regression_loss(out, target)

    def _faithful_loss(self, x: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        """MSE on the raw mean outputs + NLL of the covariance with mean and trunk detached."""
        self._check_input(x)
        h = self._penultimate(x)
        mean_out = self.fc[-1](h)
        cov_out = self.cov_head(h.detach())
        mu, L = mle_outputs_to_mu_tril(torch.cat([mean_out.detach(), cov_out], dim=1))
        return regression_loss(mean_out, target) + mle_nll(mu, L, target)

    def num_parameters(self) -> int:
        return sum(p.numel() for p in self.parameters())

    def weight_bytes(self) -> int:
        """Bytes of parameters and buffers (BatchNorm statistics) as stored."""
        return sum(t.numel() * t.element_size() for t in list(self.parameters()) + list(self.buffers()))


def mle_outputs_to_mu_tril(out: torch.Tensor):
    """``(N, 9)`` raw outputs -> ``mu`` (N, 3) unit and ``L`` (N, 3, 3) lower triangular, positive diagonal.

    Mapping (module docstring): ``L = [[e^l0, 0, 0], [l1, e^l2, 0], [l3, l4, e^l5]]``, ``l = out[:, 3:9]``.
    """
    if out.ndim != 2 or out.shape[1] != 9:
        raise ValueError(f"MLE outputs must have shape (N, 9), got {tuple(out.shape)}")
    mu = F.normalize(out[:, :3], dim=-1, eps=1e-12)
    raw = out[:, 3:9]
    d = torch.exp(torch.clamp(raw[:, [0, 2, 5]], LOG_DIAG_MIN, LOG_DIAG_MAX))
    z = torch.zeros_like(raw[:, 0])
    L = torch.stack([
        torch.stack([d[:, 0], z, z], dim=-1),
        torch.stack([raw[:, 1], d[:, 1], z], dim=-1),
        torch.stack([raw[:, 3], raw[:, 4], d[:, 2]], dim=-1),
    ], dim=-2)
    return mu, L


def mle_nll(mu: torch.Tensor, L: torch.Tensor, target: torch.Tensor, beta: float = 0.0) -> torch.Tensor:
    """Mean of ``-MultivariateNormal(mu, scale_tril=L).log_prob(target)``, closed form.

    ``0.5 |L^-1 (t - mu)|^2 + sum(log diag L) + 1.5 log(2 pi)``. With ``beta > 0`` each term is
    weighted by the detached ``det(S)^(beta/3) = exp(2 beta / 3 * sum(log diag L))`` (beta-NLL,
    Seitzer et al. 2022, generalised to a full covariance through its geometric-mean variance).
    """
    if not 0.0 <= float(beta) <= 1.0:
        raise ValueError(f"beta must be in [0, 1], got {beta!r}")
    if mu.shape != target.shape or mu.ndim != 2 or mu.shape[1] != 3 or L.shape != (*mu.shape, 3):
        raise ValueError(f"mle_nll expects mu, target (N, 3) and L (N, 3, 3), got {tuple(mu.shape)}, "
                         f"{tuple(target.shape)}, {tuple(L.shape)}")
    r = (target - mu).unsqueeze(-1)
    z = torch.linalg.solve_triangular(L, r, upper=False).squeeze(-1)
    logdet = torch.log(torch.diagonal(L, dim1=-2, dim2=-1)).sum(-1)
    nll = 0.5 * (z * z).sum(-1) + logdet + 1.5 * _LOG_2PI
    if beta:
        nll = torch.exp(2.0 * float(beta) / 3.0 * logdet).detach() * nll
    return nll.mean()


def regression_loss(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """MSE between raw regression outputs (N, 3) and unit labels (N, 3) (mean over all elements)."""
    if pred.shape != target.shape:
        raise ValueError(f"pred and target shapes differ: {tuple(pred.shape)} vs {tuple(target.shape)}")
    return F.mse_loss(pred, target)


def _as_numpy(a) -> np.ndarray:
    if isinstance(a, torch.Tensor):
        return a.detach().cpu().double().numpy()
    return np.asarray(a, dtype=float)


def rejection_score(L):
    """``sqrt(S00) sqrt(S11) sqrt(S22)`` with ``S = L L^T``, for ``L`` (..., 3, 3) (numpy or torch).

    ``S_ii`` is the squared norm of row ``i`` of ``L``. Returns the same kind as the input.
    """
    if not isinstance(L, torch.Tensor):
        L = np.asarray(L, dtype=float)
    if L.ndim < 2 or tuple(L.shape[-2:]) != (3, 3):
        raise ValueError(f"L must have shape (..., 3, 3), got {tuple(L.shape)}")
    if isinstance(L, torch.Tensor):
        return torch.sqrt((L * L).sum(-1)).prod(-1)
    return np.sqrt((L * L).sum(-1)).prod(-1)


def rejection_score_cov(cov):
    """The same score from a covariance ``S`` (..., 3, 3): ``sqrt(S00 S11 S22)``."""
    cov = _as_numpy(cov)
    if cov.shape[-2:] != (3, 3):
        raise ValueError(f"cov must have shape (..., 3, 3), got {cov.shape}")
    return np.sqrt(np.prod(np.diagonal(cov, axis1=-2, axis2=-1), axis=-1))


def reject(L=None, threshold: float = REJECT_THRESHOLD_OFFLINE, *, cov=None):
    """Boolean mask, True where the prediction is REJECTED (score > threshold). Give ``L`` or ``cov=``.

    Defaults to the paper's offline threshold 1e-4 (``REJECT_THRESHOLD_FLIGHT`` = 1.2e-4 in flight);
    tune it for this network (e.g. a percentile of the validation scores).
    """
    if (L is None) == (cov is None):
        raise ValueError("reject needs exactly one of L or cov")
    if not threshold > 0:
        raise ValueError(f"threshold must be > 0, got {threshold!r}")
    score = rejection_score(_as_numpy(L)) if L is not None else rejection_score_cov(cov)
    return score > threshold


def images_to_tensor(images, image_size=None) -> torch.Tensor:
    """uint8 ``(H, W, 3)`` / ``(N, H, W, 3)`` numpy, or a normalised float tensor ``(3, H, W)`` /
    ``(N, 3, H, W)`` -> float32 ``(N, 3, H, W)``; checks ``(H, W) == image_size`` when given."""
    if isinstance(images, torch.Tensor):
        x = images.unsqueeze(0) if images.ndim == 3 else images
        if x.ndim != 4 or x.shape[1] != 3 or not torch.is_floating_point(x):
            raise ValueError(f"expected a float tensor N x 3 x H x W normalised with mean = std = 0.5, "
                             f"got shape {tuple(images.shape)} dtype {images.dtype}")
        x = x.float()
    else:
        x = to_tensor(images)
    if image_size is not None and tuple(x.shape[2:]) != tuple(image_size):
        raise ValueError(f"images are {tuple(x.shape[2:])} (H, W) but the model expects {tuple(image_size)}; "
                         f"resize them first (got shape {tuple(np.shape(images))})")
    return x


@torch.no_grad()
def predict(model: GravityNet, images, batch_size: int = 256, return_tril: bool = False):
    """Predict gravity in eval mode without gradients.

    Returns ``(g, cov)``: ``g`` (N, 3) unit float64 numpy, ``cov`` (N, 3, 3) float64 numpy
    (``S = L L^T``) for the mle head, ``None`` for regression; with ``return_tril`` also ``L``.
    The model's train/eval mode is restored afterwards.
    """
    if not isinstance(model, GravityNet):
        raise ValueError(f"predict needs a GravityNet, got {type(model).__name__}")
    x = images_to_tensor(images, model.image_size)
    was_training = model.training
    model.eval()
    try:
        dev = next(model.parameters()).device
        gs, Ls = [], []
        for i in range(0, x.shape[0], batch_size):
            g, L = model.decode(model(x[i:i + batch_size].to(dev)))
            gs.append(g.double().cpu())
            if L is not None:
                Ls.append(L.double().cpu())
    finally:
        model.train(was_training)
    g = torch.cat(gs).numpy()
    g /= np.linalg.norm(g, axis=1, keepdims=True)
    if not Ls:
        return (g, None, None) if return_tril else (g, None)
    L = torch.cat(Ls).numpy()
    cov = L @ np.swapaxes(L, -1, -2)
    return (g, cov, L) if return_tril else (g, cov)


def _tangent_basis(m: np.ndarray) -> np.ndarray:
    """Orthonormal basis (N, 3, 2) of the plane orthogonal to unit vectors ``m`` (N, 3)."""
    a = np.where((np.abs(m[:, 0]) < 0.9)[:, None], np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    t1 = a - np.sum(a * m, axis=1, keepdims=True) * m
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(m, t1)
    return np.stack([t1, t2], axis=-1)


def calibrate_covariance_scale(mu, cov, target, method: str = "tangent") -> float:
    """Scalar ``s`` such that the mean NIS of ``target - mu`` under ``s * cov`` equals its expectation.

    ``s = mean(r^T C^-1 r) / k``. ``method``:

    * ``"tangent"`` (default, ``k = 2``): project the residual and the covariance onto the plane
      orthogonal to ``mu`` (``r_t = T^T r``, ``C_t = T^T C T``). ``mu`` and ``target`` are both
      unit vectors, so their difference lies (to first order) in that tangent plane: its radial
      part is ``-|r_t|^2 / 2``, second order and non-Gaussian, and the network's radial variance
      is nearly degenerate (the NLL can shrink it toward the clamp). A 3-dof NIS is then
      dominated by that one badly-conditioned direction, while the roll/pitch information the
      EKF uses (its H = dh/dx lies in the tangent plane of the unit vector h) sits in the
      tangent block -- which this method calibrates, independently of the radial variance.
    * ``"full"`` (``k = 3``): the plain 3-D NIS. If ``C`` equals ``E[r r^T]`` in all three
      directions, ``E[r^T C^-1 r] = tr(I) = 3`` for any residual distribution, so both methods
      give ``s = 1`` for a perfectly calibrated covariance; they differ when the radial
      variance is mis-scaled differently from the tangent block.

    Filter rejected predictions out (and use held-out data) before calibrating.
    """
    if method not in ("tangent", "full"):
        raise ValueError(f"method must be 'tangent' or 'full', got {method!r}")
    mu, cov, target = _as_numpy(mu), _as_numpy(cov), _as_numpy(target)
    if mu.ndim != 2 or mu.shape[1] != 3 or target.shape != mu.shape or cov.shape != (*mu.shape, 3):
        raise ValueError(f"expected mu, target (N, 3) and cov (N, 3, 3), got {mu.shape}, {target.shape}, {cov.shape}")
    if mu.shape[0] == 0:
        raise ValueError("calibrate_covariance_scale needs at least one sample")
    if not (np.all(np.isfinite(mu)) and np.all(np.isfinite(cov)) and np.all(np.isfinite(target))):
        raise ValueError("calibrate_covariance_scale got non-finite inputs")
    r = target - mu
    if method == "full":
        C, k = cov, 3
    else:
        m = mu / np.linalg.norm(mu, axis=1, keepdims=True)
        T = _tangent_basis(m)
        Tt = np.swapaxes(T, -1, -2)
        r = np.einsum("nij,nj->ni", Tt, r)
        C, k = Tt @ cov @ T, 2
    try:
        z = np.linalg.solve(C, r[..., None])[..., 0]
    except np.linalg.LinAlgError as e:
        raise ValueError(f"a covariance is singular ({method} block); cannot calibrate: {e}") from e
    q = np.sum(r * z, axis=-1)
    if np.any(q < -1e-9):
        raise ValueError("a covariance is not positive definite (negative normalised innovation)")
    return float(np.mean(q) / k)


def _check_extra(obj, where="extra"):
    if obj is None or isinstance(obj, (bool, int, float, str, torch.Tensor)):
        return
    if isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            _check_extra(v, f"{where}[{i}]")
        return
    if isinstance(obj, dict):
        for k, v in obj.items():
            if not isinstance(k, str):
                raise ValueError(f"{where} keys must be str, got {k!r}")
            _check_extra(v, f"{where}[{k!r}]")
        return
    raise ValueError(f"{where} holds a {type(obj).__name__}; only None/bool/int/float/str/tensor/list/dict "
                     f"load with torch.load(weights_only=True) (convert numpy values with .tolist())")


def save_checkpoint(path, model: GravityNet, extra: dict | None = None) -> None:
    """Save ``{"format", "version", "config", "state_dict", "extra"}`` with ``torch.save``, atomically,
    with a sha256 sidecar ``<path>.sha256`` (``navzoo.core.atomic``).

    ``extra`` (e.g. ``{"cov_scale": s, "fov_deg": 70.0, "reject_threshold": t}``) must hold plain
    Python values or tensors so that :func:`load_checkpoint` can use ``weights_only=True``.
    """
    if not isinstance(model, GravityNet):
        raise ValueError(f"save_checkpoint needs a GravityNet, got {type(model).__name__}")
    extra = {} if extra is None else extra
    if not isinstance(extra, dict):
        raise ValueError(f"extra must be a dict, got {type(extra).__name__}")
    _check_extra(extra)
    state = {k: v.detach().cpu() for k, v in model.state_dict().items()}
    ckpt = {"format": _CKPT_FORMAT, "version": _CKPT_VERSION, "config": dict(model.config),
            "state_dict": state, "extra": extra}
    atomic_save(path, lambda f: torch.save(ckpt, f), sidecar=True)


def load_checkpoint(path, map_location="cpu") -> tuple[GravityNet, dict]:
    """Load a :func:`save_checkpoint` file -> ``(model in eval mode, extra)``.

    Raises ``FileNotFoundError`` for a missing file and ``ValueError`` naming the file for a
    corrupt, truncated, tampered (its sha256 sidecar differs: ``ChecksumError``) or foreign one.
    """
    if not os.path.exists(path):
        raise FileNotFoundError(f"gravity-net checkpoint not found: {path}")
    verify_checksum(path)
    try:
        ckpt = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as e:  # torch raises RuntimeError / UnpicklingError / EOFError ... for bad files
        raise ValueError(f"cannot read gravity-net checkpoint {path} (corrupt, truncated or not a torch file): "
                         f"{type(e).__name__}: {e}") from e
    if not isinstance(ckpt, dict) or ckpt.get("format") != _CKPT_FORMAT:
        raise ValueError(f"{path} is not a navzoo gravity-net checkpoint (format tag missing or wrong)")
    if ckpt.get("version") != _CKPT_VERSION:
        raise ValueError(f"{path}: unsupported gravity-net checkpoint version {ckpt.get('version')!r}")
    try:
        model = GravityNet(**ckpt["config"])
        model.load_state_dict(ckpt["state_dict"], strict=True)
    except (KeyError, TypeError, RuntimeError, ValueError) as e:
        raise ValueError(f"gravity-net checkpoint {path} is inconsistent (config/state_dict): {e}") from e
    model.eval()
    return model, ckpt.get("extra", {})
