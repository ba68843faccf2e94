"""The exploration table (``navzoo.zoo.tables.explore``) on synthetic result files."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from navzoo.zoo.results import result_path
from navzoo.zoo.tables import explore

CELLS = ("rooms_10m", "rooms_15m", "office_20m")
# per agent: (coverage time constant range in s, time limit in s); coverage(t) = 1 - exp(-t / tau)
AGENT_MODEL = {"frontier": ((40.0, 70.0), 600.0), "pomdp": ((35.0, 65.0), 600.0),
               "random_walk": ((250.0, 400.0), 300.0)}


def _record(rng: np.random.Generator, seed: int, tau: float, limit: float) -> dict:
    """A plausible episode: coverage 1 - exp(-t / tau) sampled every 2 s, ending at 95 % (success) or the limit."""
    speed = float(rng.uniform(0.3, 0.6))
    t95 = tau * math.log(20)
    end = min(t95, limit)
    times = [*np.arange(0.0, end, 2.0).tolist(), end]
    cov = [1 - math.exp(-t / tau) for t in times]
    time_to = {lv: (tau * math.log(1 / (1 - int(lv) / 100)) if int(lv) < 95 or end == t95 else None)
               for lv in explore.LEVELS}
    time_to = {lv: (v if v is not None and v <= end + 1e-9 else None) for lv, v in time_to.items()}
    area = float(rng.uniform(60, 300))
    return {"seed": seed, "outcome": "success" if end == t95 else "timeout", "steps": int(end / 0.1),
            "time": end, "path_length": speed * end, "coverage": cov[-1], "explorable_area": area,
            "explored_area": area * cov[-1], "time_to": time_to,
            "path_to": {lv: None if v is None else speed * v for lv, v in time_to.items()},
            "coverage_curve": {"time": times, "path": [speed * t for t in times], "coverage": cov},
            "map_accuracy": float(rng.uniform(0.985, 0.999)), "map_coverage": cov[-1],
            "decision_time_mean": float(rng.uniform(0.001, 0.02)), "decision_time_max": float(rng.uniform(0.03, 0.1))}


def _result(agent: str, n: int, suite: str = "explore_rooms") -> dict:
    (lo, hi), limit = AGENT_MODEL[agent]
    cells = {}
    for j, cell in enumerate(CELLS):
        raw = []
        for i in range(n):
            rng = np.random.default_rng([list(AGENT_MODEL).index(agent), j, i])
            raw.append(_record(rng, 1000 + i, float(rng.uniform(lo, hi)) * (1 + 0.5 * j), limit))
        cells[cell] = {"raw": raw, "success_rate": float(np.mean([r["outcome"] == "success" for r in raw]))}
    return {"suite": suite, "env_id": "ExploreRooms-v0", "experiment": agent, "cells": cells,
            "provenance": {"git_commit": "0123456789abcdef", "git_dirty": agent == "pomdp",
                           "env_id": "ExploreRooms-v0"}}


def _write(root, agent: str, data: dict, suite: str = "explore_rooms"):
    path = result_path(root, suite, agent, 0)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data))
    return path


@pytest.fixture
def results(tmp_path):
    for agent in explore.AGENTS:
        _write(tmp_path, agent, _result(agent, 20))
    return tmp_path


def _row(text: str, cell: str, agent: str) -> list[str]:
    line = next(r for r in text.splitlines() if r.startswith(f"| {cell} | {agent} |"))
    return [c.strip() for c in line.strip("|").split("|")]


def test_missing_file_is_none_and_a_bad_file_names_itself_and_the_key(results):
    path = result_path(results, "explore_rooms", "random_walk", 0)
    data = json.loads(path.read_text())
    del data["cells"]["rooms_15m"]["raw"][3]["path_to"]
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"random_walk__seed0\.json: cell 'rooms_15m' episode 3 lacks key 'path_to'"):
        explore.load(results)
    seen = []
    assert explore.load(results, on_error=lambda p, msg: seen.append((p, msg))) is None
    assert seen[0][0] == path
    data["cells"]["rooms_15m"]["raw"][3]["path_to"] = {"50": 1.0, "95": None}  # no "90"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="'path_to' must map each of"):
        explore.load(results)
    data["cells"]["rooms_15m"]["raw"][3]["path_to"] = {"50": 1.0, "90": 2.0, "95": None}  # time_to: 90 never
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="'time_to' and 'path_to' disagree"):
        explore.load(results)
    data["cells"]["rooms_15m"]["raw"][3]["outcome"] = "crash"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="episode 3: key 'outcome' is 'crash'"):
        explore.load(results)
    del data["cells"]["rooms_15m"]["raw"]
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="cell 'rooms_15m'.*missing key 'raw'"):
        explore.load(results)
    path.write_text(json.dumps({"suite": "explore_rooms"}))
    with pytest.raises(ValueError, match="missing key 'cells'"):
        explore.load(results)
    path.unlink()
    assert explore.load(results) is None and explore.write(results) is None


def test_medians_and_iqr_equal_numpy_and_never_reached_is_counted(results):
    path = result_path(results, "explore_rooms", "frontier", 0)
    data = json.loads(path.read_text())
    raw = data["cells"]["rooms_10m"]["raw"]
    values = [3.0, 7.5, 1.25, 10.0, 4.0, 8.0, 2.0, 6.5, 9.0, 5.5, 12.0, 0.5, 11.0, 3.5, 7.0, 14.0, 2.5]
    for r, v in zip(raw, [*values, None, None, None]):
        r["path_to"]["95"] = v
        r["time_to"]["95"] = None if v is None else r["time_to"]["95"]
    for r, lv in ((raw[0], "50"), (raw[5], "90"), (raw[6], "90")):
        r["time_to"][lv] = r["path_to"][lv] = None
    path.write_text(json.dumps(data))
    runs = explore.load(results)
    med, q1, q3 = np.percentile(values, [50, 25, 75])
    assert explore.quartiles([*values, None, math.nan]) == (med, q1, q3, 17)
    row = _row(explore.table(runs), "rooms_10m", "frontier")
    assert row[2] == "20" and row[5] == "1 / 2 / 3"  # never reached 50 / 90 / 95 %
    assert row[11] == f"{med:.1f} ({q1:.1f}–{q3:.1f})"  # path to 95 %
    cov = [r["coverage"] for r in raw]
    m, a, b = np.percentile(cov, [50, 25, 75])
    assert row[12] == f"{m:.3f} ({a:.3f}–{b:.3f})"
    assert row[13] == f"{np.mean([r['map_accuracy'] for r in raw]):.3f}"
    rw = _row(explore.table(runs), "rooms_10m", "random walk")
    assert rw[3] == "0/0/20" and rw[4] == "0.00 (0/20)" and rw[5] == "0 / 20 / 20"


def _set_path90(results, agent: str, fn):
    path = result_path(results, "explore_rooms", agent, 0)
    data = json.loads(path.read_text())
    for cell in data["cells"].values():
        for r in cell["raw"]:
            r["path_to"]["90"] = fn(r)
            if r["path_to"]["90"] is None:
                r["time_to"]["90"] = None
    path.write_text(json.dumps(data))


def test_paired_interval_is_exact_for_a_constant_difference_and_covers_a_noisy_one(results):
    frontier = {}

    def integral(r):  # exact in binary floating point, so pomdp - frontier is exactly -3
        frontier[r["seed"]] = 10.0 + r["seed"] % 17
        return frontier[r["seed"]]

    _set_path90(results, "frontier", integral)
    _set_path90(results, "pomdp", lambda r: frontier[r["seed"]] - 3.0)
    p = explore.pairs(explore.load(results))
    d = explore.paired_difference(p["pomdp"], p["frontier"], "path", "90")
    assert d["both"] == (-3.0, -3.0, -3.0, 60) and d["dropped"] == (0, 0, 0)

    rng = np.random.default_rng(7)
    _set_path90(results, "pomdp", lambda r: frontier[r["seed"]] - 3.0 + float(rng.normal(0, 2.0)))
    runs = explore.load(results)
    p = explore.pairs(runs)
    mean, low, high, n = explore.paired_difference(p["pomdp"], p["frontier"], "path", "90")["both"]
    assert n == 60 and low < -3.0 < high and high - low < 2.5
    assert explore.paired_bootstrap([1.0, 2.0, 3.0]) == explore.paired_bootstrap([1.0, 2.0, 3.0])  # fixed seed

    # never reached: the pair is dropped from the primary figure and counted; censored uses the total path
    first = p["pomdp"][0]["seed"]
    _set_path90(results, "pomdp", lambda r: None if r["seed"] == first else frontier[r["seed"]] - 3.0)
    p = explore.pairs(explore.load(results))
    d = explore.paired_difference(p["pomdp"], p["frontier"], "path", "90")
    assert d["dropped"] == (3, 0, 0) and d["both"][0] == -3.0 and d["both"][3] == 57 and d["censored"][3] == 60
    gone = [(a, b) for a, b in zip(p["pomdp"], p["frontier"]) if a["seed"] == first]
    expected = np.mean([-3.0] * 57 + [a["path_length"] - b["path_to"]["90"] for a, b in gone])
    assert d["censored"][0] == pytest.approx(expected)


def test_outcome_paragraph_states_the_checks(results):
    runs = explore.load(results)
    text = explore.outcome(runs)
    assert "frontier reaches 95 % coverage in >= 90% of episodes: **yes** (60/60 = 100%)" in text
    assert "both planners beat random walk on the path to 50 % (paired interval below 0): **yes**" in text
    assert "map accuracy >= 0.98 for every agent (mean over episodes): **yes**" in text
    assert "POMDP minus frontier path to 90 %" in text

    path = result_path(results, "explore_rooms", "frontier", 0)
    data = json.loads(path.read_text())
    for cell in data["cells"].values():  # 17 of 20 successes in every cell: 51/60 = 85 %
        for r in cell["raw"][17:]:
            r["outcome"] = "collision"
    for r in data["cells"]["rooms_10m"]["raw"]:
        r["map_accuracy"] = 0.9
    path.write_text(json.dumps(data))
    text = explore.outcome(explore.load(results))
    assert "of episodes: **no** (51/60 = 85%)" in text and "for every agent (mean over episodes): **no**" in text
    row = _row(explore.table(explore.load(results)), "rooms_10m", "frontier")
    assert row[3] == "17/3/0" and row[4] == "0.85 (17/20)"


def test_resampled_curve_holds_its_last_value():
    grid = np.linspace(0, 10, 11)
    y = explore.resample_curve([0.0, 2.0, 2.0, 4.0], [0.1, 0.3, 0.4, 0.6], grid)
    assert y[0] == pytest.approx(0.1) and y[2] == pytest.approx(0.4)  # the robot stood still at x=2: last value
    assert y[3] == pytest.approx(0.5) and np.all(y[4:] == 0.6)


def test_write_makes_the_table_and_figure_deterministically(results):
    out = explore.write(results)
    assert out == results / "tables" / "explore_rooms.md"
    first = out.read_text()
    assert (results / "figures" / explore.FIGURE).stat().st_size > 5000
    assert "**all cells**" in first and "../figures/explore_coverage.png" in first
    assert "POMDP `0123456789` (\u2020 uncommitted changes)" in first and "frontier `0123456789` (clean)" in first
    assert explore.write(results).read_text() == first
    line = explore.headline_line(explore.load(results))
    assert line.startswith("frontier reaches 95 % coverage in 60/60 episodes; POMDP minus frontier path to 90 %")
    block = explore.headline(explore.load(results)).splitlines()
    assert block[0] == line + "." and len(block) == 2 + 2 + 3


def test_small_suite_and_the_map_figure(tmp_path):
    for agent in explore.AGENTS:
        _write(tmp_path, agent, _result(agent, 5, "explore_rooms_small"), "explore_rooms_small")
    assert explore.load(tmp_path) is None
    runs = explore.load(tmp_path, suite="explore_rooms_small")
    assert [len(v) for v in explore.pairs(runs).values()] == [15, 15, 15]
    out = explore.write(tmp_path, runs)
    assert out.name == "explore_rooms_small.md"
    assert (tmp_path / "figures" / "explore_rooms_small_coverage.png").is_file()

    truth = np.zeros((20, 30), bool)
    truth[0, :] = truth[:, 0] = True
    tri = np.where(truth, 1, 0)
    tri[10:, 15:] = -1
    tri[5, 5] = 1
    png = explore.plot_maps([("rooms_10m seed 3", truth, tri), ("office", truth, np.full_like(tri, -1))],
                            tmp_path / "maps.png", resolution=0.05)
    assert png.stat().st_size > 2000
    with pytest.raises(ValueError, match="same 2-D shape"):
        explore.plot_maps([("bad", truth, tri[:, :5])], tmp_path / "bad.png")


def test_censored_interval_decides_only_where_it_is_a_one_sided_bound(results):
    path = result_path(results, "explore_rooms", "random_walk", 0)
    data = json.loads(path.read_text())
    for cell in data["cells"].values():  # random walk never reaches 50 %: no complete pair at all
        for r in cell["raw"]:
            r["time_to"]["50"] = r["path_to"]["50"] = None
    path.write_text(json.dumps(data))
    runs = explore.load(results)
    p = explore.pairs(runs)
    d = explore.paired_difference(p["frontier"], p["random_walk"], "path", "50")
    assert d["both"][3] == 0 and d["dropped"] == (0, 60, 0)
    assert explore.decide(d) == ("below 0", "censored bound")
    text = explore.outcome(runs)
    assert "both planners beat random walk on the path to 50 % (paired interval below 0): **yes**" in text
    assert "a one-sided bound here (only random walk failed), so it decides" in text
    # the first agent failing too: the censored difference is no bound either way, no verdict from it
    p["frontier"][0] = {**p["frontier"][0], "path_to": {**p["frontier"][0]["path_to"], "50": None}}
    d = explore.paired_difference(p["frontier"], p["random_walk"], "path", "50")
    assert d["dropped"] == (0, 59, 1) and explore.decide(d) == ("too few pairs", "pairs both reached")
