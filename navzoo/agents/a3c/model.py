"""Actor-critic networks of GRU-A3C and A3C (``spec/quad_gru_a3c.md``).

depth image -> 3 conv layers -> flatten; state vector -> dense; concatenated -> GRU
(hidden 256; ``torch.nn.GRUCell`` implements the spec's z = s(W_z [h, x]),
r = s(W_r [h, x]), h~ = tanh(W [r * h, x]), h = (1 - z) h + z h~) -> Gaussian actor
(mean = tanh of a linear head, so it stays inside the [-1, 1] action box where clipping
would hide it from the gradient; learned state-independent log-std) and critic (value head). The A3C ablation
replaces the GRU by a dense layer of the same width (its "hidden state" is unused).
``separate_critic=True`` gives the critic its own conv / dense / core trunk (SB3's
``share_features_extractor=False``), so the value loss cannot reshape the actor's features.
``normalize_vector=True`` standardises the vector part with running statistics (mean and
variance over every vector seen in training, clipped to +-10: SB3's ``VecNormalize``
observation normalisation, kept as buffers of the shared model so the workers update them
in place, hogwild like the weights, and ``save`` / ``predict`` / the evaluator use them).
We keep it inside the model because VecNormalize wraps a vector env and our workers each
step one plain env. Why: the quad's entries differ in scale by 20x (the goal bearing is
/ pi, so a 7 degree miss reads 0.04), and with Adam a weight's effect grows with its
input's scale, so small entries are learned slowly.
``distribution="beta"`` replaces the Gaussian by a Beta policy on [-1, 1] (Chou, Maturana
and Scherer 2017): x = 2u - 1, u ~ Beta(alpha, beta), with alpha, beta = 1 + softplus of a
linear head, so both are state-dependent and >= 1 (unimodal). Why: a Gaussian mean near a
bound (tanh saturated, 1 - tanh^2 ~ 0.06 at the quad's collapsed -0.97) clips half its
samples to the same action, so their log-probabilities are credited for an action the env
never saw, and the saturated tanh passes on 6 % of the gradient; the Beta has
support on the box only, no clipping, and well-conditioned gradients near the bounds. The
head starts at alpha = beta = 1.1 (std 0.56 on [-1, 1], near the Gaussian's 0.61); the
deterministic action is the Beta's mean. torch's ``TransformedDistribution`` has no
entropy, hence :class:`BoxBeta`.

``depth_prediction=p`` (p > 0; needs an image part) adds an auxiliary head that predicts
the next step's depth image, min-pooled over p x p cells (the nearest surface in each
cell), from the core's output and the action taken: an MLP (core + action -> 256 -> cells,
sigmoid). The worker adds its squared error to the loss (``depth_coef``), so the conv
encoder and the GRU are trained to model how the view moves, movers included. This is the
depth-prediction auxiliary task of Mirowski et al. (2017, "Learning to Navigate in Complex
Environments", A3C with an LSTM), there predicted from RGB; our input already is depth, so
the target is the next image, which only a model of the motion can predict. Not the
paper's: its loss is the A3C loss alone.

``mover_prediction=k`` (k > 0) adds an auxiliary head that predicts the next step's state
of the first k movers along the course (relative position and velocity in the yaw frame,
the env's ``info["movers"]``: QuadDepthAvoid's ``info_movers``) from the core's output and
the action: an MLP (core + action -> 128 -> 4 k, tanh, as the targets lie in +-1). The
worker adds its squared error over the movers in range (``mover_coef``), so only the
movers, not the whole image, shape the encoder and the GRU, and a mover that has left the
view still has a target (remembering it is the GRU's job). Not the paper's; a
privileged-target auxiliary task in the line of Jaderberg et al. (2017, UNREAL) and
Lample and Chaplot (2017, "Playing FPS Games with Deep Reinforcement Learning", game
features predicted from the image). The targets are a training signal only; the policy
still sees the paper's observation. Why: a mover ends 0.18-0.27 of the best models'
level-4 episodes, most of them seen in the last 2 s and half of them hit from the side,
and the whole-image next-depth task (``depth_prediction``) stalled level 1, where this
head has no target and no gradient.

``mover_columns=p`` (p > 0; needs an image part) adds an auxiliary head that predicts, per
strip of p columns of the next depth image, the fraction of its pixels that show a mover
(the env's ``info["mover_columns"]``: QuadDepthAvoid's ``info_mover_columns``) from the
core's output and the action: an MLP (core + action -> 128 -> strips, sigmoid). The worker
adds its squared error summed over the strips (``mover_columns_coef``). Not the paper's; a
dense, image-aligned privileged target (the game-feature / segmentation auxiliaries of
Lample and Chaplot 2017 and Jaderberg et al. 2017), a training signal only. Why: the
``mover_prediction`` head hardly learned where the movers are from the image (sideways
position error 0.10-0.13 against 0.09-0.19 for the best constant, about 3 m rms, no
better than it on one seed of six; sideways velocity never better than the constant, with
4 or 8 images: ``benchmarks/quad_mover_probe.py``), and a
mover looks like a tree in one depth image: only its motion across the frames tells it
apart. This target asks for exactly that (which obstacle in view is a mover, and where it
will be), with one output per bearing, instead of three slot coordinates whose order the
head must also guess. Levels 1-3 have no movers, so the target there is all zeros.

``layer_norm=True`` puts a LayerNorm (Ba, Kiros and Hinton 2016) on each branch before its
last ReLU: on the flattened conv output and on the state layer's pre-activation. Why: a
GRU-A3C + CL run stuck on level 1 for 2,500 episodes (``_n20_f4_mreg`` seed 2, training
success ~0.25, its yaw action blind to the goal bearing: least-squares slope 0.01 against
3.38 for seed 0) had conv features 70x larger on average than a working seed's (mean
activation 0.85 against 0.012, 305 of 512 never active on level-1 frames), so the image
part of the GRU input varied 20x more than the state part (std over frames 0.91 against
0.04; 0.08 against 0.06 for seed 0): the bearing was drowned. With the norm neither branch
can outgrow the other (it does not revive units: 200 of 512 conv units of the normed seed
were still never active on level-1 frames). Growing feature norms are a known symptom of
lost plasticity in RL, which layer normalisation mitigates (Lyle et al. 2023,
"Understanding plasticity in neural networks"). Not the paper's.

``privileged_critic=k`` (ours, not the paper's) gives the critic the current state's true
mover rows (``info["movers"]``, the first k movers along the course: in range, position and
velocity in the yaw frame) on top of its GRU features: V = v(f) + u([f, m]), u an MLP
whose output starts at 0, so training starts from the plain critic. The actor never sees
them, so the policy still acts on the paper's observation and evaluation needs no
simulator state; only training reads it. This is the asymmetric actor-critic of Pinto et
al. (2018, "Asymmetric actor critic for image-based robot learning"); conditioning on the
history features as well as the state is what keeps the policy gradient unbiased in a
partially observed task (Baisero and Amato 2022, "Unbiased asymmetric reinforcement
learning under partial observability"). Why: movers end most of the best models'
failed level-4 episodes, and a critic that cannot see where a mover is going cannot say
which states are about to end in a -200 hit, so the advantages of the actions that led
there are noise; with the movers' state the critic can.

``encoder="a3c"`` (ours for this env; the network of Mnih et al. 2016, "Asynchronous methods
for deep reinforcement learning": conv 16 8x8 /4, conv 32 4x4 /2, dense 256, then the
recurrent core) replaces the default encoder's third conv layer (32 3x3 /2) by a dense layer
of 256 on the 9 x 9 x 32 grid of the second (LayerNorm, with ``layer_norm``, before its ReLU).
Why: the default encoder ends on a 4 x 4 grid, so on the 84 x 84, 90 degree image each
feature cell spans about 22 degrees before the GRU sees it, and the mover head trained on
it locates movers sideways no better than a constant on one of six seeds
(``benchmarks/quad_mover_probe.py``); the 9 x 9 grid keeps 10 degree cells, and the dense
layer learns which of them to keep.

Any env with a Box observation (a vector, or an image in channels-first layout) or a Dict
of one image and one vector, and a Box action, fits. uint8 images are scaled by 1/255.
"""

from __future__ import annotations

import numpy as np
import torch
from gymnasium import spaces
from torch import nn
from torch.distributions import Beta, Normal

__all__ = ["ActorCritic", "BoxBeta", "DISTRIBUTIONS", "ENCODERS", "ObservationLayout", "depth_target", "mover_loss",
           "mover_columns_loss",
           "observation_layout", "to_tensor"]

DISTRIBUTIONS = ("gaussian", "beta")
ENCODERS = ("conv3", "a3c")  # the image encoder: see the module docstring
A3C_ENCODER_WIDTH = 256  # the dense layer of Mnih et al. (2016)'s encoder
_BETA_START = 1.1  # alpha = beta at initialisation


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


def depth_target(image: torch.Tensor, pool: int) -> torch.Tensor:
    """The auxiliary task's target from a batch of images (B, c, h, w): the newest channel
    (the last one of a depth stack) min-pooled over ``pool`` x ``pool`` cells, flattened to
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


class BoxBeta:
    """Beta(alpha, beta) mapped affinely onto [-1, 1]: x = 2u - 1 (per action dimension).

    log p(x) = log Beta(alpha, beta).pdf((x + 1) / 2) - log 2 and H(x) = H(u) + log 2 (the
    Jacobian of the affine map); samples are kept a hair inside the box so log p stays finite.
    """

    _EPS = 1e-6

    def __init__(self, alpha: torch.Tensor, beta: torch.Tensor):
        self.base = Beta(alpha, beta)

    @property
    def mean(self) -> torch.Tensor:
        return 2.0 * self.base.mean - 1.0

    @property
    def stddev(self) -> torch.Tensor:
        return 2.0 * self.base.stddev

    def sample(self) -> torch.Tensor:
        u = self.base.sample().clamp(self._EPS, 1.0 - self._EPS)
        return 2.0 * u - 1.0

    def log_prob(self, x: torch.Tensor) -> torch.Tensor:
        u = ((x + 1.0) / 2.0).clamp(self._EPS, 1.0 - self._EPS)
        return self.base.log_prob(u) - np.log(2.0)

    def entropy(self) -> torch.Tensor:
        return self.base.entropy() + np.log(2.0)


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

    ``forward`` gives (policy parameters a, b, value, hidden): the tanh mean and the log-std
    for the Gaussian, alpha and beta for the Beta; :meth:`action_distribution` turns them
    into the distribution over [-1, 1] actions and :meth:`deterministic_action` into the
    action the deterministic policy takes (the distribution's mean).

    ``separate_critic=True`` gives the critic a trunk of its own (conv, dense and core of
    the same shapes), so the value loss no longer shapes the actor's features; the hidden
    state is then the actor's and the critic's GRU states side by side, (B, 2 hidden).
    """

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space, recurrent: bool = True,
                 hidden_size: int = 256, init_log_std: float = -0.5, separate_critic: bool = False,
                 normalize_vector: bool = False, distribution: str = "gaussian", depth_prediction: int = 0,
                 layer_norm: bool = False, mover_prediction: int = 0, mover_columns: int = 0,
                 privileged_critic: int = 0, encoder: str = "conv3"):
        super().__init__()
        if distribution not in DISTRIBUTIONS:
            raise ValueError(f"distribution={distribution!r} must be one of {list(DISTRIBUTIONS)}")
        if encoder not in ENCODERS:
            raise ValueError(f"encoder={encoder!r} must be one of {list(ENCODERS)}")
        self.encoder = encoder
        self.distribution = distribution
        if not isinstance(action_space, spaces.Box) or len(action_space.shape) != 1:
            raise ValueError(f"action space {action_space} must be a 1-D Box")
        self.layout = observation_layout(observation_space)
        self.recurrent, self.hidden_size = bool(recurrent), int(hidden_size)
        self.separate_critic = bool(separate_critic)
        self.layer_norm = bool(layer_norm)
        self.normalize_vector = bool(normalize_vector)
        if self.normalize_vector:
            if self.layout.vector_key is None:
                raise ValueError(f"normalize_vector=True needs a vector part; {observation_space} has none")
            n = self.layout.vector_size
            # SB3 RunningMeanStd's start: count epsilon, mean 0, variance 1
            self.register_buffer("vector_count", torch.tensor(1e-4, dtype=torch.float64))
            self.register_buffer("vector_mean", torch.zeros(n, dtype=torch.float64))
            self.register_buffer("vector_var", torch.ones(n, dtype=torch.float64))
        # attribute names and registration order (conv, dense, core) kept from the shared-trunk
        # model, so its checkpoints, optimiser state included, still load
        for prefix in ("", "critic_") if self.separate_critic else ("",):
            conv, dense, core = _trunk(self.layout, self.recurrent, self.hidden_size, self.layer_norm,
                                       self.encoder)
            for name, module in (("conv", conv), ("dense", dense), ("core", core)):
                if module is not None:
                    setattr(self, prefix + name, module)
        n_act = action_space.shape[0]
        if distribution == "gaussian":
            self.mean = nn.Linear(self.hidden_size, n_act)
            self.log_std = nn.Parameter(torch.full((n_act,), float(init_log_std)))
            nn.init.orthogonal_(self.mean.weight, 0.01)
            nn.init.zeros_(self.mean.bias)
        else:  # (alpha, beta) per action = 1 + softplus(head)
            self.concentration = nn.Linear(self.hidden_size, 2 * n_act)
            nn.init.orthogonal_(self.concentration.weight, 0.01)
            nn.init.constant_(self.concentration.bias, float(np.log(np.expm1(_BETA_START - 1.0))))
        self.value = nn.Linear(self.hidden_size, 1)
        nn.init.orthogonal_(self.value.weight, 1.0)
        nn.init.zeros_(self.value.bias)
        if int(depth_prediction) != depth_prediction or depth_prediction < 0:
            raise ValueError(f"depth_prediction={depth_prediction!r} must be an integer >= 0 (0: off)")
        self.depth_prediction = int(depth_prediction)
        if self.depth_prediction:  # registered last, so models without the head keep their parameter order
            if self.layout.image_key is None:
                raise ValueError(f"depth_prediction={depth_prediction} needs an image part; "
                                 f"{observation_space} has none")
            _, h, w = self.layout.image_shape
            cells = (h // self.depth_prediction) * (w // self.depth_prediction)
            if cells == 0:
                raise ValueError(f"depth_prediction={depth_prediction} is larger than the {h} x {w} image")
            self.depth_head = nn.Sequential(nn.Linear(self.hidden_size + n_act, 256), nn.ReLU(),
                                            nn.Linear(256, cells), nn.Sigmoid())
        if int(mover_prediction) != mover_prediction or mover_prediction < 0:
            raise ValueError(f"mover_prediction={mover_prediction!r} must be an integer >= 0 (0: off)")
        self.mover_prediction = int(mover_prediction)
        if self.mover_prediction:  # after the depth head, for the same reason
            self.mover_head = nn.Sequential(nn.Linear(self.hidden_size + n_act, 128), nn.ReLU(),
                                            nn.Linear(128, 4 * self.mover_prediction), nn.Tanh())
        if int(mover_columns) != mover_columns or mover_columns < 0:
            raise ValueError(f"mover_columns={mover_columns!r} must be an integer >= 0 (0: off)")
        self.mover_columns = int(mover_columns)
        if self.mover_columns:  # after the mover head, for the same reason
            if self.layout.image_key is None:
                raise ValueError(f"mover_columns={mover_columns} needs an image part; {observation_space} has none")
            width = self.layout.image_shape[-1]
            if width % self.mover_columns:
                raise ValueError(f"mover_columns={mover_columns} must divide the image width {width}")
            self.mover_columns_head = nn.Sequential(nn.Linear(self.hidden_size + n_act, 128), nn.ReLU(),
                                                    nn.Linear(128, width // self.mover_columns), nn.Sigmoid())
        if int(privileged_critic) != privileged_critic or privileged_critic < 0:
            raise ValueError(f"privileged_critic={privileged_critic!r} must be an integer >= 0 (0: off)")
        self.privileged_critic = int(privileged_critic)
        if self.privileged_critic:  # last again; its output layer starts at 0, so V starts as the plain critic's
            self.privileged_value = nn.Sequential(nn.Linear(self.hidden_size + 5 * self.privileged_critic, 128),
                                                  nn.ReLU(), nn.Linear(128, 1))
            nn.init.zeros_(self.privileged_value[2].weight)
            nn.init.zeros_(self.privileged_value[2].bias)

    @property
    def state_size(self) -> int:
        """Width of the hidden state carried between steps."""
        return self.hidden_size * (2 if self.separate_critic else 1)

    def initial_state(self, batch: int = 1) -> torch.Tensor:
        """The hidden state at an episode start (zeros)."""
        return torch.zeros(batch, self.state_size)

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

    def action_distribution(self, a: torch.Tensor, b: torch.Tensor):
        """The action distribution on [-1, 1] from ``forward``'s policy parameters."""
        return Normal(a, b.exp()) if self.distribution == "gaussian" else BoxBeta(a, b)

    def deterministic_action(self, a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
        """The deterministic policy's action: the Gaussian's (tanh) mean, or the Beta's mean."""
        return a if self.distribution == "gaussian" else BoxBeta(a, b).mean

    def forward(self, image, vector, hidden, privileged=None):
        """(policy parameters a, b, value, new hidden) for a batch: (tanh mean, log-std) or
        (alpha, beta); ``hidden`` is ignored by the dense core; ``privileged``: see
        :meth:`forward_features`."""
        return self.forward_features(image, vector, hidden, privileged)[:4]

    def privileged_input(self, movers, batch: int = 1) -> torch.Tensor:
        """The privileged critic's extra input (B, 5 k) from ``info["movers"]`` rows (k, 5) or
        (B, k, 5) of the current state; ``None`` gives zeros (no mover in range)."""
        k = self.privileged_critic
        if not k:
            raise ValueError("privileged_input needs a model built with privileged_critic > 0")
        if movers is None:
            return torch.zeros(batch, 5 * k)
        rows = torch.as_tensor(np.asarray(movers), dtype=torch.float32)
        if rows.ndim == 2:
            rows = rows.unsqueeze(0)
        if rows.ndim != 3 or rows.shape[1:] != (k, 5):
            raise ValueError(f"privileged critic input of shape {tuple(rows.shape)} does not fit "
                             f"privileged_critic={k}: expected ({k}, 5) rows (in range, x, y, vx, vy) per sample")
        return rows.flatten(1)

    def predict_next_depth(self, features: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The auxiliary head's prediction of :func:`depth_target` of the next observation,
        from the actor's core output (``forward_features``) and the action taken."""
        if not self.depth_prediction:
            raise ValueError("predict_next_depth needs a model built with depth_prediction > 0")
        return self.depth_head(torch.cat([features, action], dim=1))

    def predict_movers(self, features: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The auxiliary head's prediction (B, 4 k) of the next step's ``info["movers"]``
        entries (x, y, vx, vy per mover), from the actor's core output and the action taken."""
        if not self.mover_prediction:
            raise ValueError("predict_movers needs a model built with mover_prediction > 0")
        return self.mover_head(torch.cat([features, action], dim=1))

    def predict_mover_columns(self, features: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The auxiliary head's prediction (B, strips) of the next step's ``info["mover_columns"]``,
        from the actor's core output and the action taken."""
        if not self.mover_columns:
            raise ValueError("predict_mover_columns needs a model built with mover_columns > 0")
        return self.mover_columns_head(torch.cat([features, action], dim=1))

    def forward_features(self, image, vector, hidden, privileged=None):
        """``forward``'s (a, b, value, new hidden) and the actor's core output (B, hidden).

        With ``privileged_critic=k`` the value is V = v(f) + u([f, m]) (f the critic's core
        output, m the current state's ``info["movers"]`` rows, flattened, from
        ``privileged``; ``None``: zeros) and u a small MLP whose output layer starts at 0: an
        asymmetric critic (Pinto et al. 2018) that conditions on the history and the movers'
        true state, V(h, s), the form Baisero and Amato 2022 show keeps the policy gradient
        unbiased. The actor's outputs never depend on ``privileged``.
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
        if self.privileged_critic:
            extra = privileged if torch.is_tensor(privileged) else self.privileged_input(privileged,
                                                                                         critic_out.shape[0])
            value = value + self.privileged_value(torch.cat([critic_out, extra], dim=1)).squeeze(1)
        if self.distribution == "gaussian":
            return torch.tanh(self.mean(out)), self.log_std.expand(out.shape[0], -1), value, h, out
        alpha, beta = (1.0 + nn.functional.softplus(self.concentration(out))).chunk(2, dim=1)
        return alpha, beta, value, h, out
