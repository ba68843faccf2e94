"""Multi-run sweeps through navzoo's Ray launcher (hydra_plugins/navzoo_ray_launcher) on a local Ray cluster."""

from __future__ import annotations

import importlib.util
import re

import pytest

from ..zoo_helpers import navzoo, tiny

pytestmark = pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="ray not installed (navzoo[ray])")


def test_ray_launcher_runs_each_seed_in_a_ray_worker(tmp_path, monkeypatch):
    monkeypatch.setenv("RAY_USAGE_STATS_ENABLED", "0")
    out = navzoo("train", "-m", "experiment=demo", "seed=0,1", "hydra/launcher=navzoo_ray",
                 *tiny(tmp_path, steps=300), timeout=400)
    text = out.stdout + out.stderr
    launch = re.search(r"navzoo_ray: Ray \S+ \(driver pid=(\d+), cluster CPUs=(\d+)\) is launching 2 jobs", text)
    assert launch, text[-3000:]
    driver_pid, cluster_cpus = int(launch[1]), int(launch[2])
    assert cluster_cpus >= 1
    workers = {int(job): int(pid) for job, pid in re.findall(r"navzoo_ray: job #(\d) COMPLETED in ray worker pid=(\d+)",
                                                             text)}
    assert sorted(workers) == [0, 1], text[-3000:]
    assert driver_pid not in workers.values()  # each job ran in a Ray worker process, not in the driver
    evals = sorted(tmp_path.rglob("eval.json"))  # <run_root>/<name>/<seed>/eval.json
    assert [p.parent.name for p in evals] == ["0", "1"], evals
    for run in (p.parent for p in evals):
        assert (run / "final_model.zip").is_file()
