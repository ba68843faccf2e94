"""random_augment's draws, replayed by hand from the same generator; rotation centre, borders and label dtype."""

from __future__ import annotations

import math
import re

import cv2
import numpy as np
import pytest

from navzoo.core.rotations import gravity_from_attitude, rot_x, rot_y
from navzoo.estimators.attitude.augment import hflip, random_augment, rotate_pitch, rotate_roll

H, W = 24, 40
G = gravity_from_attitude(math.radians(12.0), math.radians(-7.0))


@pytest.fixture(scope="module")
def image():
    return np.random.default_rng(0).integers(0, 256, (H, W, 3), dtype=np.uint8)


def replay(image, label, seed, flip_p=0.5, max_roll_deg=10.0, max_pitch_deg=10.0):
    """The documented sequence: flip with probability flip_p, then roll ~ U(+-max), then pitch ~ U(+-max)."""
    rng = np.random.default_rng(seed)
    label = label / np.linalg.norm(label)
    if flip_p > 0 and rng.random() < flip_p:
        image, label = hflip(image, label)
    if max_roll_deg > 0:
        image, label = rotate_roll(image, label, rng.uniform(-max_roll_deg, max_roll_deg))
    if max_pitch_deg > 0:
        image, label = rotate_pitch(image, label, rng.uniform(-max_pitch_deg, max_pitch_deg))
    return image, label


@pytest.mark.parametrize(
    "kwargs",
    [{}, {"flip_p": 0.0}, {"flip_p": 1.0}, {"max_roll_deg": 0.0}, {"max_roll_deg": 0.5, "max_pitch_deg": 0.7},
     {"max_pitch_deg": 0.0, "flip_p": 0.3}, {"max_roll_deg": 25.0, "max_pitch_deg": 3.0}],
)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_augment_is_the_documented_sequence_of_draws(image, kwargs, seed):
    out, lab = random_augment(image, G, np.random.default_rng(seed), **kwargs)
    ref, ref_lab = replay(image, G, seed, **kwargs)
    np.testing.assert_array_equal(out, ref)
    np.testing.assert_allclose(lab, ref_lab, atol=1e-15)


def test_random_augment_label_is_normalised_first(image):
    out, lab = random_augment(image, 3.0 * G, np.random.default_rng(0), flip_p=0.0, max_roll_deg=0.0,
                              max_pitch_deg=0.0)
    np.testing.assert_array_equal(out, image)
    np.testing.assert_allclose(lab, G, atol=1e-15)


def test_flip_probability_one_always_flips(image):
    for seed in range(5):
        out, lab = random_augment(image, G, np.random.default_rng(seed), flip_p=1.0, max_roll_deg=0.0,
                                  max_pitch_deg=0.0)
        np.testing.assert_array_equal(out, image[:, ::-1])
        np.testing.assert_allclose(lab, G * [1.0, -1.0, 1.0], atol=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"flip_p": 1.5}, "flip_p must be in [0, 1], got 1.5"), ({"flip_p": -0.1}, "flip_p must be in [0, 1], got -0.1"),
     ({"max_roll_deg": -1.0}, "max angles must be >= 0, got roll -1.0 pitch 10.0"),
     ({"max_pitch_deg": -2.0}, "max angles must be >= 0, got roll 10.0 pitch -2.0")],
)
def test_bad_sampling_ranges_raise_naming_them(image, kwargs, message):
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        random_augment(image, G, np.random.default_rng(0), **kwargs)


def test_roll_by_180_deg_turns_the_image_about_its_exact_centre(image):
    out, lab = rotate_roll(image, G, 180.0)
    np.testing.assert_array_equal(out, image[::-1, ::-1])  # pixel (u, v) -> (W - 1 - u, H - 1 - v)
    np.testing.assert_allclose(lab, rot_x(math.pi).T @ G, atol=1e-12)


@pytest.mark.parametrize("angle", [1.0, -1.0, 0.5])
def test_small_nonzero_angles_rotate(image, angle):
    for fn, rot in ((rotate_roll, rot_x), (rotate_pitch, rot_y)):
        out, lab = fn(image, G, angle)
        assert not np.array_equal(out, image)
        np.testing.assert_allclose(lab, rot(math.radians(angle)).T @ G, atol=1e-12)


def test_default_border_replicates_edge_pixels():
    white = np.full((H, W, 3), 255, np.uint8)
    for fn in (rotate_roll, rotate_pitch):
        out, _ = fn(white, G, 9.0)
        assert np.all(out == 255)  # replicated border: no black corners
        constant, _ = fn(white, G, 9.0, border_mode=cv2.BORDER_CONSTANT)
        assert np.any(constant == 0)
    out, _ = random_augment(white, G, np.random.default_rng(3), max_roll_deg=10.0, max_pitch_deg=10.0)
    assert np.all(out == 255)


def test_integer_labels_come_back_as_float(image):
    for fn in (rotate_roll, rotate_pitch):
        _, lab = fn(image, [0, 0, -1], 0.0)
        assert lab.dtype == np.float64 and lab.tolist() == [0.0, 0.0, -1.0]
    _, lab = hflip(image, [0, 1, -1])
    assert lab.dtype == np.float64 and lab.tolist() == [0.0, -1.0, -1.0]


@pytest.mark.parametrize("kwargs", [{"max_pitch_deg": 0.0}, {"max_roll_deg": 0.0, "max_pitch_deg": 0.0},
                                    {"flip_p": 0.0}, {}])
def test_random_augment_draws_exactly_the_documented_numbers(image, kwargs):
    rng = np.random.default_rng(7)
    random_augment(image, G, rng, **kwargs)
    ref = np.random.default_rng(7)
    if kwargs.get("flip_p", 0.5) > 0:
        ref.random()
    if kwargs.get("max_roll_deg", 10.0) > 0:
        ref.uniform()
    if kwargs.get("max_pitch_deg", 10.0) > 0:
        ref.uniform()
    assert rng.random() == ref.random()  # the caller's generator is advanced by those draws only


def test_random_augment_passes_the_border_mode_on():
    white = np.full((H, W, 3), 255, np.uint8)
    for kwargs in ({"max_pitch_deg": 0.0}, {"max_roll_deg": 0.0}):
        out, _ = random_augment(white, G, np.random.default_rng(3), flip_p=0.0, border_mode=cv2.BORDER_CONSTANT,
                                **kwargs)
        assert np.any(out == 0)  # black corners from the constant border
