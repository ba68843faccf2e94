"""Input checks shared by the filter functions: each raises ``ValueError`` naming the argument.

The public functions check their inputs once, then call unchecked kernels; a filter that
composes them (the GM-PHD map, PHD-SLAM) pays the checks once per call, not per component.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np


def finite_array(value, name: str, min_ndim: int = 0) -> np.ndarray:
    """``value`` as a float64 array with at least ``min_ndim`` axes and only finite entries."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a real-valued array: {exc}") from None
    if arr.ndim < min_ndim:
        raise ValueError(f"{name} must have at least {min_ndim} axes, got shape {arr.shape}")
    if not np.isfinite(arr).all():  # the method, not np.all: these checks run once per filter call
        raise ValueError(f"{name} holds NaN or inf")
    return arr


def vector(value, name: str, size: int | None = None) -> np.ndarray:
    """A batch of vectors, shape (..., size)."""
    arr = finite_array(value, name, 1)
    if size is not None and arr.shape[-1] != size:
        raise ValueError(f"{name} must have shape (..., {size}), got {arr.shape}")
    return arr


def lower_factor(value, name: str, size: int | None = None, positive: bool = False) -> np.ndarray:
    """A batch of square lower-triangular factors, shape (..., size, size), diagonal >= 0
    (> 0 with ``positive``). Entries above the diagonal must be exactly zero, as ``tria``
    and ``np.linalg.cholesky`` return them."""
    arr = finite_array(value, name, 2)
    n = arr.shape[-1]
    if arr.shape[-2] != n or (size is not None and n != size):
        want = "n, n" if size is None else f"{size}, {size}"
        raise ValueError(f"{name} must have shape (..., {want}), got {arr.shape}")
    if n > 1 and arr[..., _upper_mask(n)].any():
        raise ValueError(f"{name} must be lower-triangular (exact zeros above the diagonal)")
    diag = np.diagonal(arr, axis1=-2, axis2=-1)
    if positive and (diag <= 0.0).any():
        raise ValueError(f"{name} must have a positive diagonal (a nonsingular noise factor)")
    if not positive and (diag < 0.0).any():
        raise ValueError(f"{name} must have a non-negative diagonal")
    return arr


@lru_cache(maxsize=32)
def _upper_mask(n: int) -> np.ndarray:
    return np.triu(np.ones((n, n), dtype=bool), 1)


def angle_dims(dims, size: int, name: str) -> tuple[int, ...]:
    """Distinct component indices in [0, size) (negative indices count from the end)."""
    if isinstance(dims, tuple):
        try:
            return _angle_dims(dims, size, name)
        except TypeError:  # unhashable entries: the plain check below names the problem
            pass
    return _angle_dims.__wrapped__(dims, size, name)


@lru_cache(maxsize=256)
def _angle_dims(dims, size: int, name: str) -> tuple[int, ...]:
    try:
        out = tuple(int(d) for d in dims)
    except TypeError:
        raise ValueError(f"{name} must be a sequence of component indices, got {dims!r}") from None
    if any(not -size <= d < size for d in out):
        raise ValueError(f"{name}={dims!r} holds an index outside [0, {size})")
    out = tuple(d % size for d in out)
    if len(set(out)) != len(out):
        raise ValueError(f"{name}={dims!r} repeats an index")
    return out


def batch_shape(name: str, *shapes: tuple[int, ...]) -> tuple[int, ...]:
    """The broadcast of batch shapes; a mismatch names ``name``. (Plain Python: faster than
    ``np.broadcast_shapes`` on the few short shapes of a filter call.)"""
    out: list[int] = []
    for shape in shapes:
        if len(shape) > len(out):
            out[:0] = [1] * (len(shape) - len(out))
        offset = len(out) - len(shape)
        for i, d in enumerate(shape):
            have = out[offset + i]
            if d != have and d != 1 and have != 1:
                raise ValueError(f"{name}: batch shapes {shapes} do not broadcast")
            if have == 1:
                out[offset + i] = d
    return tuple(out)
