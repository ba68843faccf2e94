"""Reading flat observations in the classical planners (one or a batch, validated)."""

from __future__ import annotations

import numpy as np

__all__ = ["as_batch", "require_layout"]


def as_batch(observation) -> tuple[np.ndarray, bool]:
    """(B, D) float64 view of one (D,) or a batch (B, D) of observations, and whether it was one.

    NaN or inf raises ``ValueError``.
    """
    obs = np.asarray(observation, dtype=np.float64)
    single = obs.ndim == 1
    obs = np.atleast_2d(obs)
    if not np.isfinite(obs).all():
        raise ValueError("observation contains NaN or inf")
    return obs, single


def require_layout(layout: dict, names) -> None:
    """Raise ``ValueError`` when the observation layout lacks one of ``names``."""
    for name in names:
        if name not in layout:
            raise ValueError(f"layout has no {name!r} slice; got keys {sorted(layout)}")
