"""Label-consistent augmentation: augment(render(g)) must equal render(g_aug) for a synthetic horizon.

The renderer below follows the camera convention of navzoo/estimators/attitude/augment.py: a
pixel is ground (dark) when its body-frame ray d points below the horizon (d . g > 0, g the
body down vector) and sky (bright) otherwise, with shading that depends on d . g only (a
function of the world direction, so it is a valid image of the labelled attitude). Labels with
nonzero g_y (tilted horizon) make flips and in-plane rotations non-trivial.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from navzoo.core.rotations import gravity_from_attitude
from navzoo.estimators.attitude.augment import (
    camera_matrix,
    hflip,
    pixel_rays,
    random_augment,
    rotate_pitch,
    rotate_roll,
    to_tensor,
)

H, W = 48, 64  # non-square on purpose: catches H/W mix-ups


def render_horizon(g, height=H, width=W, fov_deg=70.0) -> np.ndarray:
    """uint8 H x W x 3 image of an infinite ground plane / sky seen with body-frame down vector ``g``."""
    d = pixel_rays(height, width, fov_deg)
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    s = d @ (np.asarray(g, float) / np.linalg.norm(g))  # sin(angle below the horizon)
    ground = 40.0 + 80.0 * np.clip(s, 0, 1)  # 40..120, darker near the horizon
    sky = 140.0 + 110.0 * np.clip(-s, 0, 1)  # 140..250, brighter toward the zenith
    img = np.where((s > 0)[..., None],
                   np.stack([ground, 0.8 * ground, 0.5 * ground], axis=-1),
                   np.stack([0.7 * sky, 0.85 * sky, sky], axis=-1))
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def is_ground(img):
    return img[..., 2] < 100  # blue: ground <= 60, sky >= 140


def valid_mask(transform, height=H, width=W, erode=2):
    """Pixels whose source lies inside the image, eroded by ``erode`` px (``transform`` maps image -> image)."""
    white = np.full((height, width, 3), 255, np.uint8)
    out = transform(white)
    m = np.all(out == 255, axis=-1).astype(np.uint8)
    if erode:
        m = cv2.erode(m, np.ones((2 * erode + 1, 2 * erode + 1), np.uint8), borderType=cv2.BORDER_CONSTANT,
                      borderValue=0)
    return m.astype(bool)


def agreement(a, b, mask):
    return float(np.mean(is_ground(a)[mask] == is_ground(b)[mask]))


def mean_abs(a, b, mask):
    return float(np.mean(np.abs(a.astype(float) - b.astype(float))[mask]))


LABELS = [gravity_from_attitude(math.radians(r), math.radians(p)) for r, p in [(15, -8), (-22, 12), (5, 3)]]
G0 = LABELS[0]


def test_camera_projection_convention():
    K = camera_matrix(W, H, 70.0)
    assert K[0, 0] == pytest.approx((W / 2) / math.tan(math.radians(35)))
    assert (K[0, 2], K[1, 2]) == ((W - 1) / 2, (H - 1) / 2)
    d = pixel_rays(H, W, 70.0)
    assert np.allclose(d[(H - 1) // 2, 0], [1, d[0, 0, 1], d[(H - 1) // 2, 0, 2]])
    assert d[0, 0, 1] > 0 and d[0, 0, 2] > 0  # top-left pixel looks left (+y) and up (+z)
    assert d[-1, -1, 1] < 0 and d[-1, -1, 2] < 0
    # u = cx - f dy/dx, v = cy - f dz/dx reproduces the pixel grid
    f, cx, cy = K[0, 0], K[0, 2], K[1, 2]
    u = cx - f * d[..., 1] / d[..., 0]
    v = cy - f * d[..., 2] / d[..., 0]
    vv, uu = np.mgrid[0:H, 0:W]
    assert np.allclose(u, uu) and np.allclose(v, vv)


def test_renderer_sanity():
    level = render_horizon([0, 0, -1.0])
    gnd = is_ground(level)
    assert gnd[-1].all() and not gnd[0].any()  # ground at the bottom, sky on top
    assert gnd[: H // 2 - 1].sum() == 0 and gnd[H // 2 + 1:].all()  # horizon through the centre
    # rolled right side down (+roll): the right half of the image sees more ground
    rolled = is_ground(render_horizon(gravity_from_attitude(math.radians(15), 0.0)))
    assert rolled[:, W // 2:].sum() > rolled[:, : W // 2].sum()


@pytest.mark.parametrize("g", LABELS)
def test_hflip_matches_render(g):
    img, lab = hflip(render_horizon(g), g)
    assert np.allclose(lab, g * np.array([1, -1, 1]))
    mask = np.ones((H, W), bool)
    assert agreement(img, render_horizon(lab), mask) >= 0.98
    assert mean_abs(img, render_horizon(lab), mask) < 3.0
    assert agreement(img, render_horizon(g), mask) < 0.98  # the unflipped label is visibly wrong


def test_hflip_negates_y_only():
    g = np.array([0.2, 0.3, -0.9])
    _, lab = hflip(render_horizon(g), g)
    assert np.array_equal(lab, [0.2, -0.3, -0.9])


@pytest.mark.parametrize("angle", [-10.0, 7.0, 10.0])
@pytest.mark.parametrize("g", LABELS[:2])
def test_roll_matches_render(g, angle):
    img, lab = rotate_roll(render_horizon(g), g, angle)
    mask = valid_mask(lambda im: rotate_roll(im, g, angle, border_mode=cv2.BORDER_CONSTANT)[0])
    assert mask.mean() > 0.6
    assert np.linalg.norm(lab) == pytest.approx(1.0)
    assert agreement(img, render_horizon(lab), mask) >= 0.98
    assert mean_abs(img, render_horizon(lab), mask) < 3.0
    # the opposite sign is detectably wrong
    _, wrong = rotate_roll(render_horizon(g), g, -angle)
    assert agreement(img, render_horizon(wrong), mask) < 0.98


@pytest.mark.parametrize("angle", [-10.0, 6.0, 10.0])
@pytest.mark.parametrize("g", LABELS[:2])
def test_pitch_matches_render(g, angle):
    img, lab = rotate_pitch(render_horizon(g), g, angle)
    mask = valid_mask(lambda im: rotate_pitch(im, g, angle, border_mode=cv2.BORDER_CONSTANT)[0])
    assert mask.mean() > 0.5
    assert np.linalg.norm(lab) == pytest.approx(1.0)
    assert agreement(img, render_horizon(lab), mask) >= 0.98
    assert mean_abs(img, render_horizon(lab), mask) < 3.0
    _, wrong = rotate_pitch(render_horizon(g), g, -angle)
    assert agreement(img, render_horizon(wrong), mask) < 0.98


def test_pitch_positive_raises_horizon():
    g = np.array([0.0, 0.0, -1.0])
    img, lab = rotate_pitch(render_horizon(g), g, 8.0)
    assert lab[0] > 0  # nose down: gravity gains +x
    assert is_ground(img).sum() > is_ground(render_horizon(g)).sum()


def test_zero_angles_are_identity():
    img = render_horizon(G0)
    for fn in (rotate_roll, rotate_pitch):
        out, lab = fn(img, G0, 0.0)
        assert np.array_equal(out, img) and np.allclose(lab, G0)
    out, lab = random_augment(img, G0, np.random.default_rng(0), flip_p=0.0, max_roll_deg=0, max_pitch_deg=0)
    assert np.array_equal(out, img) and np.allclose(lab, G0)


@pytest.mark.parametrize("seed", range(4))
def test_composed_random_augment_matches_render(seed):
    g = LABELS[seed % len(LABELS)]
    img, lab = random_augment(render_horizon(g), g, np.random.default_rng(seed), flip_p=0.5)
    assert np.linalg.norm(lab) == pytest.approx(1.0, abs=1e-12)
    mask = valid_mask(lambda im: random_augment(im, g, np.random.default_rng(seed), flip_p=0.5,
                                                border_mode=cv2.BORDER_CONSTANT)[0])
    assert mask.mean() > 0.4
    assert agreement(img, render_horizon(lab), mask) >= 0.98


def test_many_compositions_keep_unit_labels():
    rng = np.random.default_rng(1)
    img = render_horizon(G0)
    for _ in range(20):
        out, lab = random_augment(img, G0, rng)
        assert out.shape == img.shape and out.dtype == np.uint8
        assert abs(np.linalg.norm(lab) - 1.0) < 1e-12


def test_to_tensor_normalisation():
    img = np.zeros((4, 5, 3), np.uint8)
    img[0, 0] = [0, 255, 128]
    x = to_tensor(img)
    assert x.shape == (1, 3, 4, 5) and str(x.dtype) == "torch.float32"
    assert x[0, :, 0, 0].tolist() == pytest.approx([-1.0, 1.0, 128 / 255 * 2 - 1], abs=1e-6)
    assert to_tensor(np.stack([img, img])).shape == (2, 3, 4, 5)


@pytest.mark.parametrize("bad", [np.zeros((4, 5), np.uint8), np.zeros((4, 5, 4), np.uint8),
                                 np.zeros((4, 5, 3), np.float32)])
def test_bad_images_raise(bad):
    with pytest.raises(ValueError, match="shape"):
        hflip(bad, G0)
    with pytest.raises(ValueError, match="shape"):
        to_tensor(bad)


def test_bad_label_and_fov_raise():
    img = render_horizon(G0)
    with pytest.raises(ValueError, match="label"):
        rotate_roll(img, [0, 1], 5.0)
    with pytest.raises(ValueError, match="fov_deg"):
        rotate_pitch(img, G0, 5.0, fov_deg=0.0)
