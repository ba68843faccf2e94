"""Angle wrapping shared by every env, agent and estimator.

Both helpers wrap to [-pi, pi) with the same formula, ``(a + pi) % 2 pi - pi``: numpy's
``%`` on float64 is Python's float modulo (``fmod``, then the divisor's sign), so they
agree bit for bit on float64 values.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["wrap_angle", "wrap_angle_float"]


def wrap_angle(angle):
    """Wrap angles (scalar or array, radians) to [-pi, pi); arrays keep their dtype."""
    return (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi


def wrap_angle_float(angle: float) -> float:
    """``wrap_angle`` of one Python float in plain float arithmetic (no numpy call, for per-tick loops)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi
