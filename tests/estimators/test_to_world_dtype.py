"""to_world uses the points in float64 whatever their dtype."""

from __future__ import annotations

import numpy as np

from navzoo.estimators.tracking import to_world


def test_float32_points_are_transformed_in_float64():
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(10, 2)).astype(np.float32)
    for pose in (np.array([0.3, -1.2, 0.7], dtype=np.float32), (0.3, -1.2, 0.7)):
        out = to_world(pts, pose)
        assert out.dtype == np.float64
        np.testing.assert_array_equal(out, to_world(pts.astype(np.float64), pose))
