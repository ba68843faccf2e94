"""Actor-critic network of GRU-A3C and A3C (``docs/papers/quad_gru_a3c.md``).

The paper's network, for an observation of a depth image d_t and a state vector s_t:

    x_t = [conv(d_t), ReLU(W_s s_t)]                   conv trunk + state branch (64)
    z_t = sigma(W_z [h_{t-1}, x_t])                    GRU core, 256 wide:
    r_t = sigma(W_r [h_{t-1}, x_t])                      update and reset gates,
    h~_t = tanh(W [r_t * h_{t-1}, x_t])                  candidate state,
    h_t = (1 - z_t) h_{t-1} + z_t h~_t                   new hidden state
    pi(a | h_t) = N(mu_t, sigma^2), mu_t = tanh(W_mu h_t), log sigma learned (per action)
    V(h_t) = w_v . h_t

conv is 16 8x8 /4, 32 4x4 /2, 32 3x3 /2 with ReLUs, flattened (``_trunk``); the GRU is
``torch.nn.GRUCell`` (its z is the complement of the one above, 1 - z_t, and its reset gate
multiplies W h_{t-1} rather than h_{t-1}: the cuDNN form). The tanh keeps the mean inside
the [-1, 1] action box, where clipping would hide it from the gradient; the log-std is
state-independent. h_0 = 0 at every episode start. The A3C ablation (``recurrent=False``)
replaces the GRU by a dense layer of the same width, h_t = ReLU(W x_t); its "hidden state" is
unused. ``forward`` gives the policy parameters (mu, log sigma), V and h_t.

Research options (ours, off by default; ``config.py`` documents each key):

- ``separate_critic``: the critic gets its own conv / dense / core trunk (SB3's
  ``share_features_extractor=False``); the hidden state is then [h_actor, h_critic].
- ``normalize_vector``: s_t standardised with running mean and variance over every vector
  seen in training, clipped to +-10 (SB3's ``VecNormalize`` observation normalisation, in
  the model's buffers, so the workers update it in place, hogwild like the weights, and
  ``save`` / ``predict`` / the evaluator use it; our workers each step one plain env, so a
  vector-env wrapper does not fit).
- ``distribution="beta"``: a Beta policy on the action box (``distributions.py``).
- ``layer_norm``: LayerNorm (Ba, Kiros and Hinton 2016) on each branch before its last ReLU.
- ``encoder="a3c"``: the encoder of Mnih et al. 2016 (conv 16 8x8 /4, conv 32 4x4 /2, dense
  256) in place of the third conv layer, keeping the 9 x 9 grid of the second conv to the
  dense layer.
- Auxiliary prediction heads (``depth_prediction``, ``mover_prediction``,
  ``mover_columns``) and the privileged critic (``privileged_critic``): plug-ins of
  ``heads.py``, registered after the paper's layers so a model without them keeps its
  parameters and state_dict keys.

Any env with a Box observation (a vector, or an image in channels-first layout) or a Dict
of one image and one vector, and a Box action, fits. uint8 images are scaled by 1/255.
"""

from __future__ import annotations

import numpy as np
import torch
from gymnasium import spaces
from torch import nn
from torch.distributions import Normal

from navzoo.agents.a3c.config import DISTRIBUTIONS, ENCODERS, build_model_config
from navzoo.agents.a3c.distributions import BETA_START, BoxBeta
from navzoo.agents.a3c.heads import (
    AUX_HEADS,
    aux_head,
    depth_target,
    mover_columns_loss,
    mover_loss,
    privileged_rows,
    privileged_value_head,
)

__all__ = ["ActorCritic", "BoxBeta", "DISTRIBUTIONS", "ENCODERS", "ObservationLayout", "depth_target", "mover_loss",
           "mover_columns_loss", "observation_layout", "to_tensor"]

A3C_ENCODER_WIDTH = 256  # the dense layer of Mnih et al. (2016)'s encoder


class ObservationLayout:
    """Which parts of an observation are an image and a vector (keys for a Dict, None otherwise)."""

    def __init__(self, image_key, vector_key, image_shape, vector_size, image_is_uint8, is_dict):
        self.image_key, self.vector_key = image_key, vector_key
        self.image_shape, self.vector_size = image_shape, vector_size
        self.image_is_uint8, self.is_dict = image_is_uint8, is_dict


def observation_layout(space: spaces.Space) -> ObservationLayout:
    """Split an observation space into (image, vector) parts; unsupported spaces raise ``ValueError``."""
    if isinstance(space, spaces.Box):
        if len(space.shape) == 1:
            return ObservationLayout(None, "", None, space.shape[0], False, False)
        if len(space.shape) == 3:
            return ObservationLayout("", None, space.shape, 0, space.dtype == np.uint8, False)
        raise ValueError(f"observation space {space} must be a vector (n,) or a channels-first image (c, h, w)")
    if isinstance(space, spaces.Dict):
        images = [k for k, s in space.spaces.items() if isinstance(s, spaces.Box) and len(s.shape) == 3]
        vectors = [k for k, s in space.spaces.items() if isinstance(s, spaces.Box) and len(s.shape) == 1]
        if len(images) > 1 or len(vectors) > 1 or len(images) + len(vectors) != len(space.spaces) or not space.spaces:
            raise ValueError(f"a Dict observation must hold one image (c, h, w) and/or one vector (n,); got {space}")
        image = images[0] if images else None
        vector = vectors[0] if vectors else None
        return ObservationLayout(image, vector, space[image].shape if image else None,
                                 space[vector].shape[0] if vector else 0,
                                 bool(image and space[image].dtype == np.uint8), True)
    raise ValueError(f"unsupported observation space {space}; use a Box or a Dict of one image and one vector")


def to_tensor(layout: ObservationLayout, obs, batched: bool) -> tuple[torch.Tensor | None, torch.Tensor | None]:
    """(image, vector) float tensors with a batch dimension from one or a batch of observations."""
    def part(key, ndim):
        if key is None:
            return None
        x = obs[key] if layout.is_dict else obs
        t = torch.as_tensor(np.asarray(x))
        if not batched:
            t = t.unsqueeze(0)
        if t.ndim != ndim + 1:
            raise ValueError(f"observation part {key or 'obs'!r} has shape {tuple(t.shape)}; "
                             f"expected {ndim} dims + batch")
        return t
    image = part(layout.image_key, 3)
    if image is not None:
        image = image.float() / 255.0 if layout.image_is_uint8 else image.float()
    vector = part(layout.vector_key, 1)
    return image, (vector.float() if vector is not None else None)


def _trunk(layout: ObservationLayout, recurrent: bool, hidden_size: int, layer_norm: bool = False,
           encoder: str = "conv3") -> tuple[nn.Module | None, nn.Module | None, nn.Module]:
    """(conv encoder or None, state dense layer or None, GRU cell or dense core) for ``layout``;
    ``layer_norm`` normalises each branch's output before its last ReLU; ``encoder`` picks the
    image encoder (:data:`ENCODERS`)."""
    features, conv, dense = 0, None, None
    if layout.image_key is not None:
        c, h, w = layout.image_shape
        layers = [nn.Conv2d(c, 16, 8, stride=4), nn.ReLU(), nn.Conv2d(16, 32, 4, stride=2)]
        if encoder == "conv3":
            layers += [nn.ReLU(), nn.Conv2d(32, 32, 3, stride=2)]
        with torch.no_grad():
            n_conv = nn.Sequential(*layers, nn.Flatten())(torch.zeros(1, c, h, w)).shape[1]
        if encoder == "a3c":  # Mnih et al. 2016: the conv grid flattened into a dense layer of 256
            conv = nn.Sequential(*layers, nn.ReLU(), nn.Flatten(), nn.Linear(n_conv, A3C_ENCODER_WIDTH),
                                 *([nn.LayerNorm(A3C_ENCODER_WIDTH)] if layer_norm else []), nn.ReLU())
            n_conv = A3C_ENCODER_WIDTH
        elif layer_norm:
            conv = nn.Sequential(*layers, nn.Flatten(), nn.LayerNorm(n_conv), nn.ReLU())
        else:  # the original order (ReLU, then Flatten), so old checkpoints load
            conv = nn.Sequential(*layers, nn.ReLU(), nn.Flatten())
        features += n_conv
    if layout.vector_key is not None:
        dense = nn.Sequential(nn.Linear(layout.vector_size, 64), *([nn.LayerNorm(64)] if layer_norm else []),
                              nn.ReLU())
        features += 64
    core = nn.GRUCell(features, hidden_size) if recurrent else nn.Sequential(nn.Linear(features, hidden_size),
                                                                              nn.ReLU())
    return conv, dense, core


class ActorCritic(nn.Module):
    """Conv + dense encoder, GRU (or dense) core, Gaussian (or Beta) actor and value critic.

    ``ActorCritic(observation_space, action_space, **options)`` with the options of
    :class:`~navzoo.agents.a3c.config.ModelConfig`. ``forward`` gives (policy parameters a,
    b, value, hidden): the tanh mean and the log-std for the Gaussian, alpha and beta for the
    Beta; :meth:`action_distribution` turns them into the distribution over [-1, 1] actions
    and :meth:`deterministic_action` into the action the deterministic policy takes (the
    distribution's mean).
    """

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space, **options):
        super().__init__()
        cfg = build_model_config(options)
        self.encoder, self.distribution = cfg.encoder, cfg.distribution
        if not isinstance(action_space, spaces.Box) or len(action_space.shape) != 1:
            raise ValueError(f"action space {action_space} must be a 1-D Box")
        self.layout = observation_layout(observation_space)
        self.recurrent, self.hidden_size = cfg.recurrent, cfg.hidden_size
        self.separate_critic, self.layer_norm, self.normalize_vector = \
            cfg.separate_critic, cfg.layer_norm, cfg.normalize_vector
        if self.normalize_vector:
            if self.layout.vector_key is None:
                raise ValueError(f"normalize_vector=True needs a vector part; {observation_space} has none")
            n = self.layout.vector_size
            # SB3 RunningMeanStd's start: count epsilon, mean 0, variance 1
            self.register_buffer("vector_count", torch.tensor(1e-4, dtype=torch.float64))
            self.register_buffer("vector_mean", torch.zeros(n, dtype=torch.float64))
            self.register_buffer("vector_var", torch.ones(n, dtype=torch.float64))
        # the trunk: conv (image), dense (state), core (GRU or dense); with separate_critic a
        # second one prefixed critic_, created after the actor's (attribute names and order
        # kept, so checkpoints, optimiser state included, still load)
        for prefix in ("", "critic_") if self.separate_critic else ("",):
            conv, dense, core = _trunk(self.layout, self.recurrent, self.hidden_size, self.layer_norm,
                                       self.encoder)
            for name, module in (("conv", conv), ("dense", dense), ("core", core)):
                if module is not None:
                    setattr(self, prefix + name, module)
        # the policy head
        n_act = action_space.shape[0]
        if self.distribution == "gaussian":
            self.mean = nn.Linear(self.hidden_size, n_act)
            self.log_std = nn.Parameter(torch.full((n_act,), float(cfg.init_log_std)))
            nn.init.orthogonal_(self.mean.weight, 0.01)
            nn.init.zeros_(self.mean.bias)
        else:  # (alpha, beta) per action = 1 + softplus(head)
            self.concentration = nn.Linear(self.hidden_size, 2 * n_act)
            nn.init.orthogonal_(self.concentration.weight, 0.01)
            nn.init.constant_(self.concentration.bias, float(np.log(np.expm1(BETA_START - 1.0))))
        # the value head
        self.value = nn.Linear(self.hidden_size, 1)
        nn.init.orthogonal_(self.value.weight, 1.0)
        nn.init.zeros_(self.value.bias)
        # ---- plug-ins (heads.py), created last, in registry order: the auxiliary heads, then
        # the privileged critic; self.<option> is each one's size (0: off)
        for head in AUX_HEADS:
            size = getattr(cfg, head.option)
            setattr(self, head.option, size)
            if size:
                setattr(self, head.module, head.build(size, self.layout, observation_space, self.hidden_size + n_act))
        self.privileged_critic = cfg.privileged_critic
        if self.privileged_critic:
            self.privileged_value = privileged_value_head(self.hidden_size, self.privileged_critic)

    @property
    def state_size(self) -> int:
        """Width of the hidden state carried between steps."""
        return self.hidden_size * (2 if self.separate_critic else 1)

    @property
    def aux_heads(self) -> tuple:
        """The auxiliary heads this model has (``heads.AUX_HEADS`` order)."""
        return tuple(head for head in AUX_HEADS if getattr(self, head.option))

    def initial_state(self, batch: int = 1) -> torch.Tensor:
        """The hidden state at an episode start (zeros)."""
        return torch.zeros(batch, self.state_size)

    # ------------------------------------------------------------------ the paper's forward pass
    def _features(self, prefix: str, image, vector, hidden):
        parts = []
        if image is not None:
            parts.append(getattr(self, prefix + "conv")(image))
        if vector is not None:
            parts.append(getattr(self, prefix + "dense")(vector))
        x = torch.cat(parts, dim=1) if len(parts) > 1 else parts[0]
        core = getattr(self, prefix + "core")
        if self.recurrent:
            h = core(x, hidden)
            return h, h
        return core(x), hidden

    def forward(self, image, vector, hidden, privileged=None):
        """(policy parameters a, b, value, new hidden) for a batch: (tanh mean, log-std) or
        (alpha, beta); ``hidden`` is ignored by the dense core; ``privileged``: see
        :meth:`forward_features`."""
        return self.forward_features(image, vector, hidden, privileged)[:4]

    def forward_features(self, image, vector, hidden, privileged=None):
        """``forward``'s (a, b, value, new hidden) and the actor's core output f (B, hidden).

        With ``privileged_critic=k``, V = v(f_critic) + u([f_critic, m]), m the current
        state's ``info["movers"]`` rows flattened, from ``privileged`` (rows, a tensor from
        :meth:`privileged_input`, or ``None``: zeros; ``heads.py``). The actor's outputs never
        depend on ``privileged``.
        """
        if hidden.shape[-1] != self.state_size:
            raise ValueError(f"hidden state has width {hidden.shape[-1]}; this model carries {self.state_size}")
        if vector is not None:
            vector = self.normalized_vector(vector)
        if not self.separate_critic:
            out, h = self._features("", image, vector, hidden)
            critic_out = out
        else:
            out, h_actor = self._features("", image, vector, hidden[:, :self.hidden_size])
            critic_out, h_critic = self._features("critic_", image, vector, hidden[:, self.hidden_size:])
            h = torch.cat([h_actor, h_critic], dim=1)
        value = self.value(critic_out).squeeze(1)
        if self.privileged_critic:  # ---- plug-in: the privileged critic's term u([f, m])
            extra = privileged if torch.is_tensor(privileged) else self.privileged_input(privileged,
                                                                                         critic_out.shape[0])
            value = value + self.privileged_value(torch.cat([critic_out, extra], dim=1)).squeeze(1)
        if self.distribution == "gaussian":
            return torch.tanh(self.mean(out)), self.log_std.expand(out.shape[0], -1), value, h, out
        alpha, beta = (1.0 + nn.functional.softplus(self.concentration(out))).chunk(2, dim=1)
        return alpha, beta, value, h, out

    def action_distribution(self, a: torch.Tensor, b: torch.Tensor):
        """The action distribution on [-1, 1] from ``forward``'s policy parameters."""
        return Normal(a, b.exp()) if self.distribution == "gaussian" else BoxBeta(a, b)

    def deterministic_action(self, a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
        """The deterministic policy's action: the Gaussian's (tanh) mean, or the Beta's mean."""
        return a if self.distribution == "gaussian" else BoxBeta(a, b).mean

    # ------------------------------------------------------------------ normalize_vector
    def update_vector_stats(self, vectors: torch.Tensor) -> None:
        """Fold a batch (B, n) of raw vector parts into the running mean and variance, in place
        (the parallel-variance update of Chan et al. 1979, as SB3's ``RunningMeanStd``)."""
        if not self.normalize_vector:
            raise ValueError("update_vector_stats needs a model built with normalize_vector=True")
        x = torch.as_tensor(vectors, dtype=torch.float64).reshape(-1, self.layout.vector_size)
        n_b = x.shape[0]
        if n_b == 0:
            return
        mean_b, var_b = x.mean(0), x.var(0, unbiased=False)
        n_a = self.vector_count.clone()
        delta = mean_b - self.vector_mean
        total = n_a + n_b
        m2 = self.vector_var * n_a + var_b * n_b + delta.pow(2) * n_a * n_b / total
        self.vector_mean.add_(delta * n_b / total)
        self.vector_var.copy_(m2 / total)
        self.vector_count.copy_(total)

    def normalized_vector(self, vector: torch.Tensor) -> torch.Tensor:
        """The vector part as the trunk sees it: standardised and clipped to +-10 when
        ``normalize_vector``, unchanged otherwise."""
        if not self.normalize_vector:
            return vector
        z = (vector.double() - self.vector_mean) / torch.sqrt(self.vector_var + 1e-8)
        return z.clamp(-10.0, 10.0).to(vector.dtype)

    # ------------------------------------------------------------------ plug-ins (heads.py)
    def predict_aux(self, option: str, features: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The auxiliary head ``option``'s prediction of the next step's target, from the
        actor's core output (``forward_features``) and the action taken."""
        head = aux_head(option)
        if not getattr(self, option):
            raise ValueError(f"{head.method} needs a model built with {option} > 0")
        return getattr(self, head.module)(torch.cat([features, action], dim=1))

    def predict_next_depth(self, features: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The depth head's prediction of :func:`depth_target` of the next observation."""
        return self.predict_aux("depth_prediction", features, action)

    def predict_movers(self, features: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The mover head's prediction (B, 4 k) of the next ``info["movers"]`` (x, y, vx, vy per mover)."""
        return self.predict_aux("mover_prediction", features, action)

    def predict_mover_columns(self, features: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The mover-column head's prediction (B, strips) of the next ``info["mover_columns"]``."""
        return self.predict_aux("mover_columns", features, action)

    def privileged_input(self, movers, batch: int = 1) -> torch.Tensor:
        """The privileged critic's extra input (B, 5 k) from ``info["movers"]`` rows (k, 5) or
        (B, k, 5) of the current state; ``None`` gives zeros (no mover in range)."""
        if not self.privileged_critic:
            raise ValueError("privileged_input needs a model built with privileged_critic > 0")
        return privileged_rows(movers, self.privileged_critic, batch)
