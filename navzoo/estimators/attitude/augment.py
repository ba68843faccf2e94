"""Label-consistent augmentation for the gravity-from-image CNN (docs/papers/attitude.md, "Dataset").

Camera convention (``navzoo.core.pinhole``, shared with the attitude env, which renders with it)
----------------------------------------------------------------------------------------------
* The camera looks along body +x (body frame FLU: x forward, y left, z up, see
  :mod:`navzoo.core.rotations`). Image column ``u`` grows to the right (body -y), row ``v``
  grows downward (body -z).
* Pinhole, square pixels, horizontal field of view ``fov_deg`` (70 deg by default), focal
  length ``f = (W / 2) / tan(fov / 2)`` in pixels, principal point at the image centre
  ``cx = (W - 1) / 2``, ``cy = (H - 1) / 2`` (pixel ``u`` is the *centre* of column ``u``, so a
  left-right mirror ``u -> W - 1 - u`` is exact about the principal point).
* A body-frame direction ``d = (dx, dy, dz)`` with ``dx > 0`` projects to
  ``u = cx - f * dy / dx``, ``v = cy - f * dz / dx``; the ray of pixel ``(u, v)`` is
  ``d = (1, -(u - cx) / f, -(v - cy) / f)`` (:func:`pixel_rays`). In OpenCV camera coordinates
  (x right, y down, z forward) that is ``d_cam = C d`` with ``C = [[0, -1, 0], [0, 0, -1], [1, 0, 0]]``.
* Images are ``uint8`` ``H x W x 3`` arrays; the network gets float tensors ``N x 3 x H x W``
  normalised with mean = std = 0.5 per channel (:func:`to_tensor`).

Labels are the body-frame DOWN unit vector ``g`` (level = (0, 0, -1)).

Augmentations and their label updates
-------------------------------------
Each geometric augmentation is a virtual camera (= body) rotation ``Rb``: the new body frame is
the old one rotated by ``Rb`` (body-to-world ``R' = R Rb``), so a ray ``d'`` of the new image is
``d = Rb d'`` in the old frame, the new image samples the old one at pixel ``K C Rb C^T K^-1 p'``,
and the new label is ``g' = Rb^T g``.

* :func:`hflip` -- mirror left-right; this reflects the scene in the body x-z plane: ``g_y -> -g_y``.
* :func:`rotate_roll` by ``a`` deg -- ``Rb = rot_x(a)``: an extra roll by ``+a`` (right side down)
  which rotates the image content **counter-clockwise on screen** by ``a`` about the centre
  (``cv2.getRotationMatrix2D(centre, +a, 1)``); ``g' = rot_x(a)^T g = rot_x(-a) g``.
* :func:`rotate_pitch` by ``b`` deg -- ``Rb = rot_y(b)``: an extra pitch by ``+b`` (nose down),
  which moves the content **up** (the horizon rises); homography ``H = K C rot_y(b) C^T K^-1``
  (new pixel -> old pixel) applied with ``cv2.warpPerspective(..., WARP_INVERSE_MAP)``;
  ``g' = rot_y(b)^T g = rot_y(-b) g``.

Regions that come from outside the source image are filled with ``cv2.BORDER_REPLICATE`` by
default (it extends sky upward and ground downward, a plausible fill for horizon images).
The tests (tests/test_gravity_augment.py) check every augmentation against a synthetic horizon
renderer: ``augment(render(g)) == render(g_aug)`` away from the border.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from navzoo.core.pinhole import BODY_TO_CAMERA, camera_matrix, pixel_rays
from navzoo.core.rotations import rot_x, rot_y

__all__ = [
    "DEFAULT_FOV_DEG",
    "BODY_TO_CAMERA",
    "camera_matrix",
    "pixel_rays",
    "hflip",
    "rotate_roll",
    "rotate_pitch",
    "pitch_homography",
    "random_augment",
    "to_tensor",
    "IMAGE_MEAN",
    "IMAGE_STD",
]

DEFAULT_FOV_DEG = 70.0
IMAGE_MEAN = 0.5
IMAGE_STD = 0.5

# body (x forward, y left, z up) -> OpenCV camera (x right, y down, z forward)


def _check_image(image) -> np.ndarray:
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        raise ValueError(f"expected a uint8 H x W x 3 image, got shape {image.shape} dtype {image.dtype}")
    return image


def _check_label(label) -> np.ndarray:
    label = np.asarray(label, dtype=float)
    if label.shape != (3,) or not np.all(np.isfinite(label)):
        raise ValueError(f"expected a finite gravity label of shape (3,), got {label!r}")
    return label


def _unit(g: np.ndarray) -> np.ndarray:
    return g / np.linalg.norm(g)


def hflip(image, label):
    """Mirror the image left-right and negate the label's y component."""
    image, label = _check_image(image), _check_label(label)
    return np.ascontiguousarray(image[:, ::-1]), label * np.array([1.0, -1.0, 1.0])


def rotate_roll(image, label, angle_deg: float, border_mode: int = cv2.BORDER_REPLICATE):
    """Extra roll by ``+angle_deg`` (right side down): image content rotated CCW on screen by ``angle_deg``.

    The rotation is about the image centre (= principal point), so it is exact for any focal
    length. Label: ``rot_x(angle)^T @ label``.
    """
    image, label = _check_image(image), _check_label(label)
    h, w = image.shape[:2]
    a = float(angle_deg)
    if a == 0.0:
        return image.copy(), label.copy()
    M = cv2.getRotationMatrix2D(((w - 1) / 2.0, (h - 1) / 2.0), a, 1.0)
    out = cv2.warpAffine(image, M, (w, h), flags=cv2.INTER_LINEAR, borderMode=border_mode)
    return out, _unit(rot_x(math.radians(a)).T @ label)


def pitch_homography(width: int, height: int, angle_deg: float, fov_deg: float = DEFAULT_FOV_DEG) -> np.ndarray:
    """Homography mapping a pixel of the pitched (new) image to the source image: ``K C rot_y(b) C^T K^-1``."""
    K = camera_matrix(width, height, fov_deg)
    C = BODY_TO_CAMERA
    return K @ C @ rot_y(math.radians(float(angle_deg))) @ C.T @ np.linalg.inv(K)


def rotate_pitch(image, label, angle_deg: float, fov_deg: float = DEFAULT_FOV_DEG,
                 border_mode: int = cv2.BORDER_REPLICATE):
    """Extra pitch by ``+angle_deg`` (nose down, content moves up) by a rotation homography.

    Label: ``rot_y(angle)^T @ label``. ``fov_deg`` must be the horizontal FOV the image was taken with.
    """
    image, label = _check_image(image), _check_label(label)
    h, w = image.shape[:2]
    b = float(angle_deg)
    if b == 0.0:
        return image.copy(), label.copy()
    H = pitch_homography(w, h, b, fov_deg)
    out = cv2.warpPerspective(image, H, (w, h), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                              borderMode=border_mode)
    return out, _unit(rot_y(math.radians(b)).T @ label)


def random_augment(image, label, rng: np.random.Generator, flip_p: float = 0.5, max_roll_deg: float = 10.0,
                   max_pitch_deg: float = 10.0, fov_deg: float = DEFAULT_FOV_DEG,
                   border_mode: int = cv2.BORDER_REPLICATE):
    """Random flip (probability ``flip_p``), then roll ~ U(+-max_roll_deg), then pitch ~ U(+-max_pitch_deg).

    Each step's label update is relative to the previous step's (virtual) body frame, so the
    composition stays consistent. Returns ``(image uint8 H x W x 3, label (3,) unit float64)``.
    """
    image, label = _check_image(image), _check_label(label)
    if not 0.0 <= flip_p <= 1.0:
        raise ValueError(f"flip_p must be in [0, 1], got {flip_p}")
    if max_roll_deg < 0 or max_pitch_deg < 0:
        raise ValueError(f"max angles must be >= 0, got roll {max_roll_deg} pitch {max_pitch_deg}")
    label = _unit(label)
    if flip_p > 0 and rng.random() < flip_p:
        image, label = hflip(image, label)
    if max_roll_deg > 0:
        image, label = rotate_roll(image, label, rng.uniform(-max_roll_deg, max_roll_deg), border_mode)
    if max_pitch_deg > 0:
        image, label = rotate_pitch(image, label, rng.uniform(-max_pitch_deg, max_pitch_deg), fov_deg, border_mode)
    return image, label


def to_tensor(images):
    """uint8 ``H x W x 3`` or ``N x H x W x 3`` -> float32 torch tensor ``N x 3 x H x W``, (x/255 - 0.5) / 0.5."""
    import torch

    images = np.asarray(images)
    if images.ndim == 3:
        images = images[None]
    if images.ndim != 4 or images.shape[-1] != 3 or images.dtype != np.uint8:
        raise ValueError(f"expected uint8 images H x W x 3 or N x H x W x 3, got shape {images.shape} "
                         f"dtype {images.dtype}")
    x = torch.from_numpy(np.ascontiguousarray(images)).permute(0, 3, 1, 2).float()
    return (x / 255.0 - IMAGE_MEAN) / IMAGE_STD
