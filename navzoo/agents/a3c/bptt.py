"""Truncated back-propagation through time beyond the rollout (``bptt_window``; ours).

A3C truncates back-propagation through time at the rollout boundary (Mnih et al. 2016): the
GRU state is detached there, so with n-step rollouts a step's loss reaches the GRU's inputs
0 to n - 1 steps back. With a window of k steps the worker keeps the inputs of the last k
steps of the current episode before the next rollout and the (detached) state before the
first of them, and re-runs the model over them, with gradient, to get the rollout's start
state: the truncated BPTT with overlapping windows of Williams and Peng 1990 / R2D2's
stored-state replay, here on-policy (the stored inputs were seen under slightly older
weights, and the re-run state replaces the carried one). The loss is still the rollout's
only. The window is cleared at episode starts.
"""

from __future__ import annotations

import torch

__all__ = ["BPTTWindow"]


class BPTTWindow:
    """The inputs of the last ``steps`` steps of the current episode before the next rollout,
    and the (detached) GRU state before the first of them: with it, ``run_update``
    back-propagates through up to ``steps`` steps before its rollout, not only through the
    rollout itself."""

    def __init__(self, steps: int):
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
            raise ValueError(f"bptt_window={steps!r} must be an int >= 0 (0: back-propagate through the rollout only)")
        self.steps = steps
        self.steps_seen: list[tuple] = []  # (image, vector, detached state before the step), oldest first

    def clear(self) -> None:
        """Forget the window (an episode start)."""
        self.steps_seen = []

    def replay(self, local, hidden: torch.Tensor) -> torch.Tensor:
        """The GRU state before the rollout: re-run over the window with gradient, or ``hidden`` detached."""
        if not self.steps_seen:
            return hidden.detach()
        h = self.steps_seen[0][2]
        for image, vector, _ in self.steps_seen:
            h = local(image, vector, h)[3]
        return h

    def extend(self, steps: list[tuple]) -> None:
        """Add a rollout's ``(image, vector, state before)`` steps, keeping the last ``self.steps``."""
        if self.steps:
            self.steps_seen = (self.steps_seen + [(i, v, h.detach()) for i, v, h in steps])[-self.steps:]
