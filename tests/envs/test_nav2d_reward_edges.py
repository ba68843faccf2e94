"""R_htg at its two boundaries (reward.py): an unchanged heading error outside the cone earns nothing
(it must decrease), and an error exactly at the cone's edge counts as aligned (within the cone).
"""

from __future__ import annotations

import numpy as np

from navzoo.envs.nav2d.config import NavConfig
from navzoo.envs.nav2d.reward import reward_terms

CFG = NavConfig()


def htg(err, prev_err):
    one = lambda x: np.array([x], float)  # noqa: E731
    terms = reward_terms(CFG, one(3.0), one(3.0), one(err), one(prev_err), one(0.3), np.array([[0.3, 0.0]]),
                         np.array([[0.3, 0.0]]), np.array([False]), np.array([False]))
    return float(terms["htg"][0])


def test_heading_term_needs_a_strict_decrease_or_the_cone():
    assert htg(0.5, 0.5) == 0.0 and htg(-0.5, 0.5) == 0.0  # unchanged |error| outside the cone
    assert htg(0.49, 0.5) == CFG.htg_reward
    assert htg(CFG.htg_cone, CFG.htg_cone - 0.01) == CFG.htg_reward  # on the cone's edge: aligned
    assert htg(-CFG.htg_cone, -CFG.htg_cone) == CFG.htg_reward
    assert htg(CFG.htg_cone + 1e-9, CFG.htg_cone) == 0.0
