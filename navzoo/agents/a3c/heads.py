"""Research plug-ins of the A3C actor-critic: auxiliary prediction heads and a privileged critic.

None of them is the paper's (its loss is the A3C loss alone); each is off by default and
switched on by its option in :class:`~navzoo.agents.a3c.config.ModelConfig`.

**Auxiliary heads** (:data:`AUX_HEADS`). Each is an MLP g on the actor's core output f_t and
the action a_t taken (clipped to the box), predicting a target y_{t+1} of the *next* step;
the worker adds its error to the A3C loss with the head's coefficient c:

    L = L_A3C + sum_heads c * sum_t e(g([f_t, a_t]), y_{t+1})

A head is defined by its output layer (``build``, registered on the model under ``module``
after the paper's layers, in registry order, so a model without it keeps its parameters and
state_dict keys), its target (``target``: from the next observation or the ``info`` that came
with it), its error ``e`` (``error``) and the option names of its size and its coefficient.
The targets are a training signal only: the policy acts on the observation.

- ``depth_prediction=p``: y = the next depth image's newest channel min-pooled over p x p
  cells (:func:`depth_target`); g: (core + action) -> 256 -> cells, sigmoid; e = mean over
  the cells of the squared error; weight ``depth_coef``. The depth-prediction auxiliary
  task of Mirowski et al. 2017 ("Learning to Navigate in Complex Environments").
- ``mover_prediction=k``: y = the next ``info["movers"]`` rows (in range, x, y, vx, vy) of
  the first k movers; g: -> 128 -> 4 k, tanh; e = :func:`mover_loss`, the squared error over
  the movers in range; weight ``mover_coef``. A privileged-target auxiliary task in the
  line of UNREAL (Jaderberg et al. 2017) and Lample and Chaplot 2017 (game features).
- ``mover_columns=p``: y = the next ``info["mover_columns"]``, per strip of p image columns
  the fraction of its pixels showing a mover; g: -> 128 -> strips, sigmoid; e =
  :func:`mover_columns_loss`, summed over the strips; weight ``mover_columns_coef``.

**Privileged critic** (``privileged_critic=k``): the asymmetric actor-critic of Pinto et al.
2018. The critic also reads the current state's true mover rows m (``info["movers"]``):
V = v(f) + u([f, m]), u an MLP (:func:`privileged_value_head`) whose output layer starts at
0, so training starts from the plain critic; conditioning on the history features f as
well as the state keeps the policy gradient unbiased under partial observability (Baisero
and Amato 2022). The actor never sees m.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
import torch
from torch import nn

__all__ = ["AuxHead", "AUX_HEADS", "aux_head", "depth_target", "mover_loss", "mover_columns_loss", "info_target",
           "privileged_value_head", "privileged_rows"]


def info_target(info: dict, key: str, option: str, size: int):
    """``info[key]``, the target of the plug-in ``option=size`` (QuadDepthAvoid-v1: ``info_<key>``)."""
    if key not in info:
        raise ValueError(f"{option}={size} needs the env's info['{key}'] (QuadDepthAvoid-v1: info_{key}={size})")
    return info[key]


def depth_target(image: torch.Tensor, pool: int) -> torch.Tensor:
    """The depth head's target from a batch of images (B, c, h, w): the newest channel (the
    last one of a depth stack) min-pooled over ``pool`` x ``pool`` cells, flattened to
    (B, (h // pool) * (w // pool))."""
    if pool < 1:
        raise ValueError(f"pool={pool!r} must be >= 1")
    newest = image[:, -1:]
    return (-nn.functional.max_pool2d(-newest, pool)).flatten(1)


def mover_loss(predicted: torch.Tensor, target) -> torch.Tensor:
    """Squared error of a mover prediction (B, 4 k) against ``info["movers"]`` rows (k, 5) or
    (B, k, 5) of (in range, x, y, vx, vy): summed over each mover's 4 entries, counted only
    for movers in range, averaged over the k slots (0 when none is in range)."""
    target = torch.as_tensor(np.asarray(target), dtype=predicted.dtype)
    if target.ndim == 2:
        target = target.unsqueeze(0)
    k = predicted.shape[1] // 4
    if target.ndim != 3 or target.shape[1:] != (k, 5) or target.shape[0] != predicted.shape[0]:
        raise ValueError(f"mover target of shape {tuple(target.shape)} does not fit a prediction of "
                         f"{tuple(predicted.shape)}: expected ({k}, 5) rows (in range, x, y, vx, vy) per sample")
    error = (predicted.view(-1, k, 4) - target[..., 1:]).pow(2).sum(-1)
    return (error * target[..., 0]).mean(1).sum()


def mover_columns_loss(predicted: torch.Tensor, target) -> torch.Tensor:
    """Squared error of a mover-column prediction (B, S) against ``info["mover_columns"]``
    (S,) or (B, S): summed over the S strips and the batch."""
    target = torch.as_tensor(np.asarray(target), dtype=predicted.dtype)
    if target.ndim == 1:
        target = target.unsqueeze(0)
    if target.shape != predicted.shape:
        raise ValueError(f"mover-column target of shape {tuple(target.shape)} does not fit a prediction of "
                         f"{tuple(predicted.shape)}: expected one fraction per strip of the image")
    return (predicted - target).pow(2).sum()


class AuxHead(ABC):
    """An auxiliary head: ``option`` (its size; 0: off) and ``coef`` (its loss weight) name
    config fields, ``module`` the model attribute of its output layer, ``stat`` its loss in
    the worker's stats (``train/<stat>`` in TensorBoard), ``method`` the model's predict method."""

    option: str
    coef: str
    module: str
    stat: str
    method: str

    @abstractmethod
    def build(self, size: int, layout, observation_space, in_features: int) -> nn.Module:
        """The output layer on (core output, action) of width ``in_features``; raises
        ``ValueError`` naming the option where the observation cannot provide its target."""

    @abstractmethod
    def target(self, size: int, image: torch.Tensor | None, info: dict):
        """The target of the step that produced ``image`` (the next observation's) and ``info``."""

    @abstractmethod
    def error(self, predicted: torch.Tensor, target) -> torch.Tensor:
        """The step's error of the prediction against the target (a scalar)."""


class DepthPrediction(AuxHead):
    option, coef, module, stat, method = "depth_prediction", "depth_coef", "depth_head", "depth_loss", \
        "predict_next_depth"

    def build(self, size, layout, observation_space, in_features):
        if layout.image_key is None:
            raise ValueError(f"depth_prediction={size} needs an image part; {observation_space} has none")
        _, h, w = layout.image_shape
        cells = (h // size) * (w // size)
        if cells == 0:
            raise ValueError(f"depth_prediction={size} is larger than the {h} x {w} image")
        return nn.Sequential(nn.Linear(in_features, 256), nn.ReLU(), nn.Linear(256, cells), nn.Sigmoid())

    def target(self, size, image, info):
        return depth_target(image, size)

    def error(self, predicted, target):
        return (predicted - target).pow(2).mean()


class MoverPrediction(AuxHead):
    option, coef, module, stat, method = "mover_prediction", "mover_coef", "mover_head", "mover_loss", \
        "predict_movers"

    def build(self, size, layout, observation_space, in_features):
        return nn.Sequential(nn.Linear(in_features, 128), nn.ReLU(), nn.Linear(128, 4 * size), nn.Tanh())

    def target(self, size, image, info):
        return info_target(info, "movers", self.option, size)

    def error(self, predicted, target):
        return mover_loss(predicted, target)


class MoverColumns(AuxHead):
    option, coef, module, stat, method = "mover_columns", "mover_columns_coef", "mover_columns_head", \
        "mover_columns_loss", "predict_mover_columns"

    def build(self, size, layout, observation_space, in_features):
        if layout.image_key is None:
            raise ValueError(f"mover_columns={size} needs an image part; {observation_space} has none")
        width = layout.image_shape[-1]
        if width % size:
            raise ValueError(f"mover_columns={size} must divide the image width {width}")
        return nn.Sequential(nn.Linear(in_features, 128), nn.ReLU(), nn.Linear(128, width // size), nn.Sigmoid())

    def target(self, size, image, info):
        return info_target(info, "mover_columns", self.option, size)

    def error(self, predicted, target):
        return mover_columns_loss(predicted, target)


#: the registry, in the order the heads' parameters are created and their losses reported
AUX_HEADS: tuple[AuxHead, ...] = (DepthPrediction(), MoverPrediction(), MoverColumns())


def aux_head(option: str) -> AuxHead:
    """The registered head of ``option`` (e.g. ``"depth_prediction"``)."""
    for head in AUX_HEADS:
        if head.option == option:
            return head
    raise ValueError(f"no auxiliary head {option!r}; registered: {[h.option for h in AUX_HEADS]}")


def privileged_value_head(hidden_size: int, k: int) -> nn.Module:
    """u of V = v(f) + u([f, m]): an MLP on the critic's core output and k mover rows, its
    output layer at 0."""
    head = nn.Sequential(nn.Linear(hidden_size + 5 * k, 128), nn.ReLU(), nn.Linear(128, 1))
    nn.init.zeros_(head[2].weight)
    nn.init.zeros_(head[2].bias)
    return head


def privileged_rows(movers, k: int, batch: int = 1) -> torch.Tensor:
    """The privileged critic's extra input m (B, 5 k) from ``info["movers"]`` rows (k, 5) or
    (B, k, 5) of the current state; ``None`` gives zeros (no mover in range)."""
    if movers is None:
        return torch.zeros(batch, 5 * k)
    rows = torch.as_tensor(np.asarray(movers), dtype=torch.float32)
    if rows.ndim == 2:
        rows = rows.unsqueeze(0)
    if rows.ndim != 3 or rows.shape[1:] != (k, 5):
        raise ValueError(f"privileged critic input of shape {tuple(rows.shape)} does not fit "
                         f"privileged_critic={k}: expected ({k}, 5) rows (in range, x, y, vx, vy) per sample")
    return rows.flatten(1)
