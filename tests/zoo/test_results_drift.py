"""Results drift: the shipped checkpoints, re-evaluated now, must reproduce the committed result files.

For each checkpoint under ``checkpoints/`` the result file it produced is named below (its
``agent.path`` points at the copy the evaluation read, ``benchmarks/checkpoints/...`` or a run
folder; the blobs are the same, and the experiment names are ``navzoo.zoo.results.LEGACY_NAMES``'
research names). Episodes are re-run in this process with ``navzoo.zoo.episodes.run_episodes``
(what ``navzoo evaluate`` runs in its workers) on the first seeds of a cell, and every field of
each episode record must equal the committed one *exactly*: the files are written with
``json.dumps``, whose float repr round-trips, so a record that reproduces compares equal bit for
bit. Any change of an env's dynamics, observation or reward, of a wrapper, or of how a policy is
loaded or acts, breaks this.

The attitude rows are not episode records but means over the 1,000-frame static test split
(dataset seed 2), so that split is rendered once (~13 s) and the three gravity nets' MAE compared.

Findings (xfail, strict, so a fix or a regeneration of the file shows up):
* ``quad/gru_a3c_cl``'s records (written 2026-12-15) do not reproduce, on v0 or v1, not even with
  the code of the commit that landed them (774425a, checked with ``git archive``): outcome, steps
  and min_depth agree, the return differs by 6e-6 to 1e-5. The checkpoint blob is the one that
  commit shipped; the same code reproduces the 2026-12-18 mpred file exactly, so the 12-15 file
  was most likely evaluated in another build of the stack than the one pinned now.
* ``quad/gru_a3c_cl_no_movers``'s file of 2026-12-22 said ``env_id: QuadDepthAvoid-v0`` but
  reproduced on v1 only (it was written after the image fixes that became v1). It was regenerated
  on 2026-12-23 with ``navzoo evaluate --run checkpoints/quad/gru_a3c_cl_no_movers --suite
  quad_levels_static --experiment quad_gru_a3c_cl_n20_f4_mreg_n10_ln_static --seed 4``: all 400
  episode records are equal to the old file's, which now names v1 and carries provenance.
* The attitude MAEs reproduce to ~1e-7 relative, not bit for bit (float32 nets; the committed
  values were computed when each run finished training).
"""

from __future__ import annotations

import json
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]

# (case id, checkpoint, result file, [cells], episodes per cell, env id to run (None: the file's))
NAV = [
    ("nav_risk/td3", "checkpoints/nav_risk/td3/final_model.zip", "results/nav_paper/nav_td3__seed0.json",
     ["low_n4", "high_n14"], 2),
    ("nav_risk/td3_risk", "checkpoints/nav_risk/td3_risk/final_model.zip",
     "results/nav_paper/nav_td3_risk__seed0.json", ["low_n8", "high_n6"], 2),
]
QUAD_FILE = {
    "quad/gru_a3c_cl": ("checkpoints/quad/gru_a3c_cl/final_model.pt",
                        "results/quad_levels/quad_gru_a3c_cl_n20_f4_mreg_n10_ln__seed1.json"),
    "quad/gru_a3c_cl_mpred": ("checkpoints/quad/gru_a3c_cl_mpred/final_model.pt",
                              "results/quad_levels/quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred__seed1.json"),
    "quad/gru_a3c_cl_no_movers": ("checkpoints/quad/gru_a3c_cl_no_movers/final_model.pt",
                                  "results/quad_levels_static/quad_gru_a3c_cl_n20_f4_mreg_n10_ln_static__seed4.json"),
}
GRU_A3C_CL_DRIFT = ("written 2026-12-15; returns differ by 6e-6..1e-5 on v0 and v1, also with the code of the "
                    "commit that landed it (774425a): evaluated in another build of the stack (see module docstring)")
QUAD = [  # (case, env id or None for the file's, cell, marks)
    pytest.param("quad/gru_a3c_cl", None, "level_1", marks=pytest.mark.xfail(strict=True, reason=GRU_A3C_CL_DRIFT)),
    pytest.param("quad/gru_a3c_cl_mpred", None, "level_2"),
    pytest.param("quad/gru_a3c_cl_no_movers", None, "level_3"),
]


def load(path):
    return json.loads((ROOT / path).read_text())


def cell_kwargs(result, cell):
    """The env keywords of a cell: recorded since cell_env_kwargs exists; before, env_kwargs + the level."""
    if "cell_env_kwargs" in result:
        return result["cell_env_kwargs"][cell]
    assert result["suite"].startswith("quad_levels") and cell.startswith("level_")
    return {**result["env_kwargs"], "level": int(cell.removeprefix("level_"))}


def rerun(result, checkpoint, cell, n, env_id=None):
    from navzoo.zoo.episodes import run_episodes

    committed = result["cells"][cell]["raw"][:n]
    spec = {**result["agent"], "path": str(ROOT / checkpoint)}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # QuadDepthAvoid-v0 is out of date (gymnasium says so)
        records = run_episodes(env_id or result["env_id"], cell_kwargs(result, cell), spec,
                               [r["seed"] for r in committed])
    return records, committed


@pytest.mark.parametrize("case, checkpoint, path, cells, n", NAV, ids=[c[0] for c in NAV])
def test_nav_checkpoint_reproduces_its_records(case, checkpoint, path, cells, n):
    result = load(path)
    assert result["episodes_per_cell"] == 100 and result["env_id"] == "DynamicObstacleNav-v0"
    for cell in cells:
        records, committed = rerun(result, checkpoint, cell, n)
        assert records == committed, f"{case} {cell}: {records} != {committed}"


@pytest.mark.parametrize("case, env_id, cell", QUAD)
def test_quad_checkpoint_reproduces_its_records(case, env_id, cell):
    checkpoint, path = QUAD_FILE[case]
    records, committed = rerun(load(path), checkpoint, cell, 1, env_id)
    assert records == committed, f"{case} {cell}: {records} != {committed}"


# checkpoint -> (row of results/attitude_static.json, index of its seed-0 value)
ATTITUDE = {"gravity_regression": "Regression", "gravity_mle": "MLE without rejection",
            "gravity_mle_faithful": "MLE without rejection [30 epochs, faithful]"}


@pytest.fixture(scope="module")
def attitude_maes():
    """MAE (roll, pitch) of each shipped gravity net on the static test split, rendered here."""
    from navzoo.envs.gravity.dataset import load_dataset, write_dataset
    from navzoo.estimators.attitude.gravity_net import load_checkpoint, predict
    from navzoo.zoo.trainers.supervised import attitude_mae

    static = load("results/attitude_static.json")
    with tempfile.TemporaryDirectory() as tmp:
        write_dataset(tmp, 1000, 2, progress=False, image_size=64)  # the test split (size, seed: config.yaml)
        test = load_dataset(tmp)
    out = {}
    for name, row in ATTITUDE.items():
        cfg = (ROOT / f"checkpoints/attitude/{name}/config.yaml").read_text()
        assert "test: 1000" in cfg and "test: 2" in cfg and "image_size: 64" in cfg
        model, _ = load_checkpoint(ROOT / f"checkpoints/attitude/{name}/final_model.pt")
        g, _ = predict(model, test["images"])
        committed = static["rows"][row]
        i = committed["seeds"].index(0)
        out[name] = (attitude_mae(g, test["gravity"]), (committed["roll"][i], committed["pitch"][i]))
    return out


def test_attitude_checkpoints_reproduce_their_static_mae(attitude_maes):
    for name, (now, committed) in attitude_maes.items():
        # measured: relative differences <= 1e-7 (float32 nets over 1,000 frames)
        np.testing.assert_allclose(now, committed, rtol=1e-6, atol=0, err_msg=name)


@pytest.mark.xfail(strict=True, reason="the committed MAEs were computed at the end of training; the shipped nets "
                   "reproduce them to ~1e-7 relative, not bit for bit (see the rtol=1e-6 test)")
def test_attitude_checkpoints_reproduce_their_static_mae_exactly(attitude_maes):
    for name, (now, committed) in attitude_maes.items():
        assert tuple(now) == tuple(committed), name
