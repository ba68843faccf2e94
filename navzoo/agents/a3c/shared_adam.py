"""Adam whose moments and step counts live in shared memory, for hogwild A3C workers.

torch's Adam creates its state lazily in the process that first steps, so each worker
would keep private moments; here the state is created up front and moved to shared
memory (``share_memory_``), step counts included (torch keeps them as tensors), and
every worker's ``step()`` updates the same tensors in place. ``foreach=False`` keeps the
update per-parameter so no temporary copies replace the shared tensors.
"""

from __future__ import annotations

import torch

__all__ = ["SharedAdam"]


class SharedAdam(torch.optim.Adam):
    """``torch.optim.Adam`` with eagerly created, shared-memory state."""

    def __init__(self, params, lr: float = 1e-4, betas=(0.9, 0.999), eps: float = 1e-8, weight_decay: float = 0.0):
        if not lr > 0:
            raise ValueError(f"lr={lr!r} must be positive")
        super().__init__(params, lr=lr, betas=betas, eps=eps, weight_decay=weight_decay, foreach=False)
        for group in self.param_groups:
            for p in group["params"]:
                state = self.state[p]
                state["step"] = torch.zeros((), dtype=torch.get_default_dtype())
                state["exp_avg"] = torch.zeros_like(p, memory_format=torch.preserve_format)
                state["exp_avg_sq"] = torch.zeros_like(p, memory_format=torch.preserve_format)
                for value in state.values():
                    value.share_memory_()

    def load_state_dict(self, state_dict) -> None:
        """Load a saved state into the shared tensors in place (keeps them shared)."""
        saved = state_dict["state"]
        params = [p for g in self.param_groups for p in g["params"]]
        for i, p in enumerate(params):
            if i in saved:
                for key, value in saved[i].items():
                    self.state[p][key].copy_(torch.as_tensor(value))
        for group, saved_group in zip(self.param_groups, state_dict["param_groups"]):
            for key, value in saved_group.items():
                if key != "params":
                    group[key] = value
