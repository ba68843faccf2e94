"""Shared fixtures: every navzoo id, and a deterministic random-action sequence."""

from __future__ import annotations

import os

if os.environ.get("PYTEST_XDIST_WORKER"):
    # make test runs one pytest worker per core (-n 2): a test's own thread pools (torch intra-op,
    # OpenMP, BLAS) would only contend with the other worker's; subprocesses inherit the setting
    for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_name, "1")

import gymnasium as gym
import numpy as np
import pytest

import navzoo

NAVZOO_IDS = [env_id for env_id, spec in gym.registry.items()
              if isinstance(spec.entry_point, str) and spec.entry_point.startswith("navzoo.")]
assert set(navzoo.NAVZOO_IDS) <= set(NAVZOO_IDS)

if os.environ.get("PYTEST_XDIST_WORKER"):
    import torch

    torch.set_num_threads(1)


@pytest.fixture(params=NAVZOO_IDS)
def env_id(request):
    return request.param


def random_actions(n: int, seed: int = 0, batch: int | None = None) -> np.ndarray:
    shape = (n, 2) if batch is None else (n, batch, 2)
    return np.random.default_rng(seed).uniform(-1.0, 1.0, shape).astype(np.float32)
