"""The exploration benchmark end to end: navzoo evaluate with the explorer kinds, explore-maps, the table."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from navzoo.zoo import evaluate as evaluate_cli
from navzoo.zoo import explore_maps, suites
from navzoo.zoo.episodes import EXPLORE_KEYS
from navzoo.zoo.tables import explore as explore_table

AGENTS = ("frontier", "pomdp", "random_walk")


@pytest.fixture
def short_suite(monkeypatch):
    """explore_rooms_small with 60-step episodes (the cells' layouts and seeds unchanged)."""
    suite = suites.get_suite("explore_rooms_small")
    cells = tuple(dataclasses.replace(c, env_kwargs={**c.env_kwargs, "max_steps": 60}) for c in suite.cells)
    short = dataclasses.replace(suite, cells=cells)
    monkeypatch.setitem(suites.SUITES, "explore_rooms_small", short)
    return short


def test_explore_suites_share_maps_and_seeds_stay_off_tuning():
    big, small = suites.get_suite("explore_rooms"), suites.get_suite("explore_rooms_small")
    assert [c.name for c in big.cells] == ["rooms_10m", "rooms_15m", "office_20m"] == [c.name for c in small.cells]
    assert big.episodes == 20 and small.episodes == 5
    seeds = [s for i in range(3) for s in big.seeds(i)]
    assert len(set(seeds)) == 60 and min(seeds) >= 1_000_000 and max(seeds) < 2_000_000  # tuning uses >= 2e6
    assert small.seeds(1) == big.seeds(1)[:5]  # the small suite is the start of the full one


def test_evaluate_explorers_writes_exploration_records(short_suite, tmp_path, capsys):
    for agent in AGENTS:
        rc = evaluate_cli.main(["--agent", agent, "--suite", "explore_rooms_small", "--episodes", "1", "--workers",
                                "0", "--out-dir", str(tmp_path)])
        assert rc == 0
        data = json.loads((tmp_path / "explore_rooms_small" / f"{agent}__seed0.json").read_text())
        assert data["env_id"] == "ExploreRooms-v0"
        assert data["agent"]["env_wrappers"] == [{"_target_": "navzoo.wrappers.ExplorationMap"}]
        for cell in ("rooms_10m", "rooms_15m", "office_20m"):
            (rec,) = data["cells"][cell]["raw"]
            assert set(EXPLORE_KEYS) <= set(rec) and rec["steps"] <= 60
            assert 0.0 < rec["coverage"] < 1.0 and rec["map_accuracy"] > 0.9
            assert rec["coverage_curve"]["time"][-1] == pytest.approx(rec["time"])
            assert rec["decision_time_mean"] > 0.0 and rec["decision_time_max"] >= rec["decision_time_mean"]
    runs = explore_table.load(tmp_path, suite="explore_rooms_small")
    assert set(runs) == set(AGENTS)
    path = explore_table.write(tmp_path, runs, suite="explore_rooms_small")
    assert "never" in path.read_text()


def test_explore_maps_replays_the_evaluated_episode(short_suite, tmp_path):
    paths = explore_maps.record_final_maps("explore_rooms_small", agents=("frontier",), out_dir=tmp_path,
                                           progress=False)
    assert [p.name for p in paths] == [f"frontier__{c.name}__{s}.npz" for i, c in enumerate(short_suite.cells)
                                      for s in short_suite.seeds(i, 1)]
    result, _ = evaluate_cli.evaluate("explore_rooms_small", {"kind": "frontier", "env_wrappers": [
        {"_target_": "navzoo.wrappers.ExplorationMap"}]}, "frontier", episodes=1, workers=0, out_dir=tmp_path,
        progress=False)
    for path in paths:
        with np.load(path) as z:
            rec = result["cells"][str(z["cell"])]["raw"][0]
            assert float(z["coverage"]) == rec["coverage"]  # the same episode, replayed
            assert z["map"].shape == z["free"].shape and set(np.unique(z["map"])) <= {-1, 0, 1}
    maps = explore_table.load_maps(tmp_path, "explore_rooms_small")
    assert len(maps) == 3 and maps[0][0].startswith("frontier, rooms_10m")
