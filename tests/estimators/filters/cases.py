"""The small range-bearing case the input-check tests share: a landmark estimate, its factor,
the sensor noise factor, the pose and one measurement."""

from __future__ import annotations

import numpy as np

from navzoo.estimators.filters import range_bearing

MEAN = np.array([10.0, 2.0])
S = np.array([[0.5, 0.0], [0.1, 0.4]])
S_R = np.diag([0.3, 0.02])
POSE = np.array([0.0, 0.0, 0.1])
Z = np.array([10.1, 0.1])


def h(X):
    return range_bearing(POSE, X)
