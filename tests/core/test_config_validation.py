"""core.config, core.seeding and core.pinhole on their own (before: only exercised through the envs).

Written against mutmut's survivors in navzoo/core (experiments/mutation/): each case pins a
message, a boundary or a conversion that a flipped comparison or a dropped branch changes.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from navzoo.core import seeding
from navzoo.core.config import (
    bounded,
    build_config,
    check_ordered,
    check_render_mode,
    choice,
    describe,
    flag,
    validate_fields,
)
from navzoo.core.pinhole import BODY_TO_CAMERA, camera_matrix, focal_length, pixel_rays, project


@dataclasses.dataclass(frozen=True)
class Cfg:
    n: int = bounded(3, 1, 10, "a count")
    x: float = bounded(0.5, 0.0, 1.0, "a fraction")
    pair: tuple = bounded((0.2, 0.4), 0.0, 2.0, "a range")
    ipair: tuple = bounded((1, 2), 0, 5, "an int range")
    mode: str = choice("a", ("a", "b"), "a mode")
    on: bool = flag(False, "a switch")
    free: str = "untouched"

    def __post_init__(self):
        validate_fields(self)


def test_defaults_and_conversions():
    c = build_config(Cfg)
    assert (c.n, c.x, c.pair, c.mode, c.on) == (3, 0.5, (0.2, 0.4), "a", False)
    c = build_config(Cfg, {"n": 4.0, "x": 1, "pair": [0, 2], "ipair": (0.0, 5.0), "on": np.bool_(True)})
    assert c.n == 4 and type(c.n) is int
    assert c.x == 1.0 and type(c.x) is float
    assert c.pair == (0.0, 2.0) and all(type(v) is float for v in c.pair)
    assert c.ipair == (0, 5) and all(type(v) is int for v in c.ipair)
    assert c.on is True
    assert build_config(Cfg, None) == Cfg()
    # the bounds are inclusive
    assert build_config(Cfg, {"n": 1, "x": 0.0}).n == 1 and build_config(Cfg, {"n": 10, "x": 1.0}).n == 10


@pytest.mark.parametrize("kwargs, message", [
    ({"n": 0}, r"n=0 is out of range; allowed range is \[1, 10\]"),
    ({"n": 11}, r"n=11 is out of range; allowed range is \[1, 10\]"),
    ({"n": 2.5}, r"n=2.5 must be an integer in \[1, 10\]"),
    ({"n": True}, r"n=True must be a number in \[1, 10\]"),
    ({"n": "3"}, r"n='3' must be a number in \[1, 10\]"),
    ({"x": -0.1}, r"x=-0.1 is out of range; allowed range is \[0.0, 1.0\]"),
    ({"x": math.nan}, r"x=nan is out of range"),
    ({"x": math.inf}, r"x=inf is out of range"),
    ({"pair": (0.1,)}, r"pair=\(0.1,\) must be a sequence of 2 numbers in \[0.0, 2.0\]"),
    ({"pair": "ab"}, r"pair='ab' must be a sequence of 2 numbers"),
    ({"pair": 0.3}, r"pair=0.3 must be a sequence of 2 numbers"),
    ({"pair": (0.1, 3.0)}, r"pair=3.0 is out of range; allowed range is \[0.0, 2.0\]"),
    ({"ipair": (1, 2.5)}, r"ipair=2.5 must be an integer in \[0, 5\]"),
    ({"mode": "c"}, r"mode='c' is not one of \['a', 'b'\]"),
    ({"on": 1}, r"on=1 must be True or False"),
    ({"on": np.array([1])}, r"must be True or False"),
])
def test_bad_values_name_the_key_and_the_allowed_values(kwargs, message):
    with pytest.raises(ValueError, match=message):
        build_config(Cfg, kwargs)


def test_unknown_keys_are_listed_with_the_allowed_ones():
    with pytest.raises(ValueError) as e:
        build_config(Cfg, {"zz": 1, "aa": 2, "n": 3})
    msg = str(e.value)
    assert msg.startswith("unknown config key(s) ['aa', 'zz'] for Cfg; allowed keys: n, x, pair, ipair, mode, on, free")


def test_check_ordered_and_render_mode():
    check_ordered(Cfg(), "pair", "ipair")
    check_ordered(Cfg(pair=(0.3, 0.3)), "pair")  # equal is fine
    with pytest.raises(ValueError, match=r"pair=\(0.5, 0.4\) must be \(low, high\) with low <= high"):
        check_ordered(Cfg(pair=(0.5, 0.4)), "ipair", "pair")
    meta = {"render_modes": ["rgb_array"]}
    check_render_mode(None, meta)
    check_render_mode("rgb_array", meta)
    with pytest.raises(ValueError, match=r"render_mode='human' is not one of \['rgb_array'\]"):
        check_render_mode("human", meta)


def test_describe_lists_every_field():
    rows = describe(Cfg).splitlines()
    assert rows[:2] == ["| key | default | allowed | meaning |", "|---|---|---|---|"]
    assert rows[2] == "| `n` | `3` | [1, 10] | a count |"
    assert rows[4] == "| `pair` | `(0.2, 0.4)` | [0.0, 2.0] | a range |"
    assert rows[6] == "| `mode` | `'a'` | a, b | a mode |"
    assert rows[7] == "| `on` | `False` | True, False | a switch |"
    assert rows[8] == "| `free` | `'untouched'` | True, False |  |"
    assert len(rows) == 2 + len(dataclasses.fields(Cfg))


def test_seed_blocks_are_disjoint_and_final_seeds_follow_the_offset():
    assert seeding.final_eval_seeds(5_000_000, 3) == [5_100_000, 5_100_001, 5_100_002]
    assert seeding.final_eval_seeds("7", 2.0) == [100_007, 100_008]
    assert seeding.final_eval_seeds(0, 0) == []
    top_suite = seeding.SUITE_SEED_BASE + 100 * seeding.SUITE_CELL_SEEDS
    assert seeding.TUNING_SEED_BASE >= top_suite
    assert seeding.TRAINING_EVAL_SEED_BASE > seeding.TUNING_SEED_BASE
    assert (seeding.CURRICULUM_SEED_STRIDE, seeding.SUITE_SEED_BASE, seeding.SUITE_CELL_SEEDS) == (1_000, 1_000_000,
                                                                                                   10_000)
    assert (seeding.TUNING_SEED_BASE, seeding.TRAINING_EVAL_SEED_BASE, seeding.FINAL_EVAL_SEED_OFFSET) == (
        2_000_000, 5_000_000, 100_000)


def test_pinhole_intrinsics_hand_computed():
    assert focal_length(64, 90.0) == pytest.approx(32.0)
    assert focal_length(100, 60.0) == pytest.approx(50.0 / math.tan(math.radians(30.0)))
    K = camera_matrix(64, 48, 90.0)
    np.testing.assert_allclose(K, [[32.0, 0.0, 31.5], [0.0, 32.0, 23.5], [0.0, 0.0, 1.0]])
    for bad in (0.0, 180.0, -5.0):
        with pytest.raises(ValueError, match="fov_deg must be in"):
            focal_length(64, bad)
    assert focal_length(64, 179.0) > 0 and focal_length(64, 0.5) > 0
    with pytest.raises(ValueError, match="image size must be positive, got width=0 height=4"):
        camera_matrix(0, 4, 90.0)
    with pytest.raises(ValueError, match="image size must be positive"):
        camera_matrix(4, 0, 90.0)
    camera_matrix(1, 1, 90.0)


def test_pixel_rays_and_projection_hand_computed():
    rays = pixel_rays(48, 64, 90.0)
    assert rays.shape == (48, 64, 3)
    np.testing.assert_allclose(rays[0, 0], [1.0, 31.5 / 32.0, 23.5 / 32.0])  # top left: left (+y) and up (+z)
    np.testing.assert_allclose(rays[47, 63], [1.0, -31.5 / 32.0, -23.5 / 32.0])
    uv = project(np.array([[1.0, 0.5, -0.25], [2.0, 0.0, 0.0]]), 64, 48, 90.0)
    np.testing.assert_allclose(uv, [[31.5 - 16.0, 23.5 + 8.0], [31.5, 23.5]])
    np.testing.assert_allclose(project(rays, 64, 48, 90.0)[5, 7], [7.0, 5.0], atol=1e-12)
    np.testing.assert_allclose(BODY_TO_CAMERA @ [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0])  # body left = camera -x
    np.testing.assert_allclose(BODY_TO_CAMERA @ [0.0, 0.0, 1.0], [0.0, -1.0, 0.0])  # body up = camera -y
    np.testing.assert_allclose(BODY_TO_CAMERA @ [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
