"""Saving rendered frames as an animated GIF (headless, Pillow only)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

__all__ = ["save_gif"]


def save_gif(frames: Sequence[np.ndarray], path: str | Path, fps: float = 10.0) -> Path:
    """Write RGB ``uint8`` frames (H, W, 3) to ``path`` as a looping GIF; returns the path."""
    from PIL import Image

    if len(frames) == 0:
        raise ValueError("frames is empty; render at least one frame before saving a GIF")
    if fps <= 0:
        raise ValueError(f"fps={fps} must be > 0")
    images = []
    for k, frame in enumerate(frames):
        arr = np.asarray(frame)
        if arr.ndim != 3 or arr.shape[2] != 3 or arr.dtype != np.uint8:
            raise ValueError(f"frame {k} has shape {arr.shape} and dtype {arr.dtype}; expected (H, W, 3) uint8")
        images.append(Image.fromarray(arr))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(round(1000 / fps)), loop=0)
    return path
