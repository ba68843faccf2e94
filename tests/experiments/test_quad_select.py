"""experiments/quad/quad_select.py: a model chosen among a run's snapshots on validation courses, scored on others."""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np
import pytest
import torch

from navzoo.agents.a3c.agent import GRUA3C, snapshot_path

from ..agents.a3c_helpers import TargetActionEnv
from ..zoo_helpers import load_script

SEEDS: list[int] = []  # reset seeds seen by SeedRecordingEnv


class SeedRecordingEnv(TargetActionEnv):
    """TargetActionEnv that records its reset seeds and accepts a level."""

    def set_level(self, level: int) -> None:
        self.level = int(level)

    def reset(self, *, seed=None, options=None):
        SEEDS.append(seed)
        return super().reset(seed=seed, options=options)


def _script():
    return load_script("experiments/quad/quad_select.py")


def _candidate(episodes, averaged, success, ret):
    return {"episodes": episodes, "averaged": averaged, "validation": {"success_rate": success, "return": ret}}


def test_pick_takes_the_best_validation_success_then_return_then_later_then_shared():
    pick = _script().pick
    assert pick([_candidate(2500, False, 0.5, 0.0), _candidate(2750, True, 0.7, -9.0),
                 _candidate(3000, False, 0.6, 9.0)])["episodes"] == 2750
    assert pick([_candidate(2500, False, 0.7, 1.0), _candidate(2750, False, 0.7, 2.0)])["episodes"] == 2750
    assert pick([_candidate(2500, False, 0.7, 3.0), _candidate(2750, False, 0.7, 2.0)])["episodes"] == 2500
    assert pick([_candidate(2500, False, 0.7, 2.0), _candidate(2750, False, 0.7, 2.0)])["episodes"] == 2750
    assert pick([_candidate(2750, True, 0.7, 2.0), _candidate(2750, False, 0.7, 2.0)])["averaged"] is False
    with pytest.raises(ValueError, match="at least one candidate"):
        pick([])


def _fake_run(root: Path, targets: dict[int, float]) -> Path:
    """A run folder whose snapshots at ``targets``' episodes act with mean actions ~ the given value:
    the shared weights' action bias is set to atanh(target), the average's to atanh(-target)."""
    run = root / "quad_fake" / "3"
    run.mkdir(parents=True)
    (run / "config.yaml").write_text("name: quad_fake\nseed: 3\nenv:\n  id: QuadDepthAvoid-v0\n"
                                     "agent:\n  evaluation:\n    level: 4\n    milestones: [5000]\n")
    (run / "evaluations.json").write_text(json.dumps([{"milestone": 5000, "at_episode": 5000, "at_step": 1,
                                                       "success_rate": 0.25, "return": 0.0, "length": 1.0,
                                                       "successes": [True, False, False, False],
                                                       "averaged": {"success_rate": 0.5, "return": 0.0,
                                                                    "successes": [True, True, False, False]}}]))
    agent = GRUA3C(SeedRecordingEnv, hidden_size=4, weight_averaging=0.5)
    for episodes, target in targets.items():
        for model, value in ((agent.model, target), (agent.averaged.module, -target)):
            with torch.no_grad():
                for name, p in model.named_parameters():
                    p.zero_()
                    if name == "mean.bias":
                        p.fill_(float(np.arctanh(value)))
        agent.num_episodes = episodes
        agent.save(snapshot_path(run, episodes), include_optimizer=False)
    return run


def test_select_run_validates_every_candidate_on_its_own_seeds_and_scores_the_pick(tmp_path):
    script = _script()
    # TargetActionEnv succeeds when the action is within 0.1 of 0.9: only the shared weights at 3000 do
    run = _fake_run(tmp_path, {2000: 0.9, 2500: 0.2, 3000: 0.9, 3500: 0.5, 6000: 0.9})
    SEEDS.clear()
    result = script.select_run(run, 2500, 5000, validation=3, level=4, progress=False, env=SeedRecordingEnv)
    assert [(c["episodes"], c["averaged"]) for c in result["candidates"]] == \
        [(2500, False), (2500, True), (3000, False), (3000, True), (3500, False), (3500, True)]
    assert result["pick"]["episodes"] == 3000 and result["pick"]["averaged"] is False
    assert result["pick"]["validation"]["success_rate"] == 1.0
    assert result["selected"]["success_rate"] == 1.0 and len(result["selected"]["successes"]) == 4
    validation_seeds, eval_seeds = SEEDS[:18], SEEDS[18:]
    assert set(validation_seeds) == {8_000_000, 8_000_001, 8_000_002}
    assert eval_seeds == [5_000_000, 5_000_001, 5_000_002, 5_000_003]  # the milestones' courses, as many
    assert result["milestone"]["raw"] == 0.25 and result["milestone"]["averaged"] == 0.5


def test_main_writes_the_table_and_plot_and_reads_runs_back(tmp_path, capsys):
    script = _script()
    run = _fake_run(tmp_path, {2500: 0.9, 3000: 0.2})
    out = tmp_path / "results" / "quad_select"
    result = script.select_run(run, 2500, 5000, validation=2, level=4, progress=False, env=SeedRecordingEnv)
    out.mkdir(parents=True)
    (out / "quad_fake__seed3.json").write_text(json.dumps(result))
    md = script.main(["--runs", str(run), "--out", str(out)])  # already there: read back, not recomputed
    assert "already in" in capsys.readouterr().out
    assert "| quad_fake | 3 | 2500, shared | 1.000 | 1.00 | 0.25 | 0.50 |" in md
    assert "| quad_fake | 1 | 1.00 [0.51, 1.00] | 0.25 [0.05, 0.70] | 0.50 [0.15, 0.85] |" in md
    assert (out.parent / "quad_select.md").read_text().count("quad_fake") == 2
    assert (out.parent / "quad_select.png").stat().st_size > 0


def test_no_snapshots_in_the_window_is_a_clear_error(tmp_path):
    script = _script()
    run = _fake_run(tmp_path, {6000: 0.9})
    with pytest.raises(SystemExit, match="no snapshots between 2500 and 5000"):
        script.snapshots(run, 2500, 5000)


@pytest.mark.parametrize("argv, message", [(["--validation", "0"], "--validation=0"),
                                           (["--from", "6000"], "--from=6000")])
def test_bad_arguments_raise(tmp_path, argv, message):
    with pytest.raises(SystemExit, match=message):
        _script().main(["--runs", str(tmp_path), *argv])


def test_fly_uses_the_given_env_factory(tmp_path):
    script = _script()
    run = _fake_run(tmp_path, {2500: 0.9})
    SEEDS.clear()
    result = script.fly(snapshot_path(run, 2500), False, 2, 11, 4, env=SeedRecordingEnv)
    assert result["successes"] == [True, True] and SEEDS == [11, 12]


def test_two_workers_give_the_same_candidates_as_one(tmp_path):
    script = _script()
    run = _fake_run(tmp_path, {2500: 0.2, 3000: 0.9})
    env = functools.partial(TargetActionEnv)  # spawned workers import it from tests.agents.a3c_helpers
    one = script.select_run(run, 2500, 5000, validation=2, level=4, progress=False, env=env)
    two = script.select_run(run, 2500, 5000, validation=2, level=4, progress=False, env=env, workers=2)
    assert one["candidates"] == two["candidates"] and one["pick"] == two["pick"]
    assert two["pick"]["episodes"] == 3000 and not two["pick"]["averaged"]
    with pytest.raises(ValueError, match="workers=0"):
        script.select_run(run, 2500, 5000, validation=2, level=4, progress=False, env=env, workers=0)
