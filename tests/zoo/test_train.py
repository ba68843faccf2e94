"""navzoo train: a complete run folder, resume after a kill, and bad input."""

from __future__ import annotations

import json
import zipfile

import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from ..zoo_helpers import navzoo, tiny


def steps_in(model_zip) -> int:
    with zipfile.ZipFile(model_zip) as z:
        return json.loads(z.read("data"))["num_timesteps"]


def test_train_produces_a_complete_run_folder(tmp_path):
    out = navzoo("train", "experiment=nav_risk/td3", "seed=3", "curriculum=[]", *tiny(tmp_path))
    run = tmp_path / "nav_risk" / "td3" / "3"
    for name in ("config.yaml", "final_model.zip", "eval.json", "checkpoints", "tb", ".hydra"):
        assert (run / name).exists(), name
    assert steps_in(run / "final_model.zip") == 600
    ev = json.loads((run / "eval.json").read_text())
    assert ev["episodes"] == 3 and ev["success_rate"] + ev["collision_rate"] + ev["timeout_rate"] == pytest.approx(1)
    assert len(ev["raw"]) == 3 and ev["experiment"] == "nav_risk/td3" and ev["seed"] == 3
    events = [p for p in (run / "tb").rglob("events.out.tfevents*")]
    acc = EventAccumulator(str(events[0].parent))
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    # SB3 dumps its own rollout/time tags on its episode-count schedule, which tiny runs may skip
    assert {"charts/SPS", "rollout/collision_rate", "rollout/success_rate", "eval/success_rate"} <= tags, tags
    assert "final eval" in out.stdout
    again = navzoo("train", "experiment=nav_risk/td3", "seed=3", "curriculum=[]", *tiny(tmp_path))
    assert "complete" in again.stdout  # a finished run is left alone
    longer = navzoo("train", "experiment=nav_risk/td3", "seed=3", "curriculum=[]", *tiny(tmp_path, steps=800))
    assert "resuming" in longer.stdout and steps_in(run / "final_model.zip") == 800  # a larger budget continues


def test_unknown_experiment_lists_the_choices(tmp_path):
    out = navzoo("train", "experiment=no_such_thing", f"run_root={tmp_path}", check=False)
    assert out.returncode != 0
    assert "no_such_thing" in out.stderr and "demo" in out.stderr


def test_train_help_lists_the_canonical_presets(tmp_path):
    out = navzoo("train", "--help")
    groups = dict(line.split(": ", 1) for line in out.stdout.splitlines() if line.startswith("experiment/"))
    assert "td3_risk" in groups["experiment/nav_risk"] and "gru_a3c_cl_no_movers" in groups["experiment/quad"]
    assert "gravity_mle" in groups["experiment/attitude"]


def test_unknown_override_key_fails_fast(tmp_path):
    out = navzoo("train", "agent.not_a_key=1", f"run_root={tmp_path}", check=False)
    assert out.returncode != 0 and "not_a_key" in out.stderr
    assert not any(tmp_path.iterdir())


def test_bad_env_keyword_names_the_key(tmp_path):
    out = navzoo("train", "+env.kwargs.num_obstacle=3", *tiny(tmp_path), check=False)
    assert out.returncode != 0 and "num_obstacle" in out.stderr


def test_curriculum_stages_run_in_order_with_the_wrappers(tmp_path):
    out = navzoo("train", "experiment=nav_risk/td3_risk", *tiny(tmp_path, steps=600))
    stages = [line for line in out.stdout.splitlines() if line.startswith("curriculum stage")]
    assert len(stages) == 3 and "until step 60" in stages[0] and "num_obstacles" in stages[0]
    assert "static" in stages[1] and "until step 600" in stages[2]
    run = tmp_path / "nav_risk" / "td3_risk" / "0"
    assert steps_in(run / "final_model.zip") == 600
    ev = json.loads((run / "eval.json").read_text())
    assert ev["episodes"] == 3


def test_curriculum_must_increase(tmp_path):
    out = navzoo("train", "curriculum=[{until: 0.5},{until: 0.2}]", *tiny(tmp_path), check=False)
    assert out.returncode != 0 and "increase" in out.stderr
