"""experiments/quad/quad_mover_probe.py: the mover head's error per entry against the best constant."""

from __future__ import annotations

import numpy as np
import pytest

import navzoo.envs  # noqa: F401  (registers the ids)
from navzoo.agents.a3c.agent import GRUA3C

from ..zoo_helpers import load_script

ENV_KWARGS = {"level": 4, "info_movers": 3, "max_steps": 30}


def _run_folder(root, mover_prediction: int, mover_columns: int = 0):
    """A run folder as ``navzoo train`` writes it, holding an untrained model."""
    agent = GRUA3C({"id": "QuadDepthAvoid-v0", "kwargs": ENV_KWARGS}, n_workers=1, hidden_size=16,
                   mover_prediction=mover_prediction, mover_columns=mover_columns)
    agent.save(root / "final_model.pt", include_optimizer=False)
    kwargs = "".join(f"    {k}: {v}\n" for k, v in ENV_KWARGS.items())
    (root / "config.yaml").write_text(f"name: probe\nseed: 0\nenv:\n  id: QuadDepthAvoid-v0\n  kwargs:\n{kwargs}"
                                      "agent:\n  kind: a3c\n")
    return root


def test_errors_against_the_constant_by_hand():
    probe = load_script("experiments/quad/quad_mover_probe.py")
    target = np.array([[0.0, 1.0, 0.0, 0.0], [1.0, 1.0, 2.0, 0.0]])
    predicted = np.array([[0.5, 1.0, 1.0, 0.0], [0.5, 1.0, 1.0, 0.0]])  # the means of x and vx: the constant
    head, constant = probe.errors({"predicted": predicted, "target": target})
    np.testing.assert_allclose(head, [0.25, 0.0, 1.0, 0.0])
    np.testing.assert_allclose(constant, head)  # predicting the mean is the best constant
    with pytest.raises(ValueError, match="no mover"):
        probe.errors({"predicted": np.zeros((0, 4)), "target": np.zeros((0, 4))})


def test_probe_of_a_run_folder(tmp_path):
    probe = load_script("experiments/quad/quad_mover_probe.py")
    run = _run_folder(tmp_path / "with_head", mover_prediction=3)
    out = tmp_path / "probe.md"
    assert probe.main(["--runs", str(run), "--episodes", "2", "--out", str(out)]) == 0
    row = [line for line in out.read_text().splitlines() if line.startswith(f"| {run}")][0]
    cells = [c.strip() for c in row.strip("|").split("|")]
    steps, samples = int(cells[1]), int(cells[2])
    assert 2 <= steps <= 60 and samples > 0  # level 4 has movers within 10 m of the start
    pairs = probe.probe(run, 2, progress=False)  # the same deterministic episodes again
    assert pairs["steps"] == steps and pairs["predicted"].shape == pairs["target"].shape == (samples, 4)
    assert np.abs(pairs["target"]).max() <= 1.0 and np.abs(pairs["predicted"]).max() < 1.0  # clipped / tanh
    head, constant = probe.errors(pairs)
    assert cells[3:8] == [f"{h:.3f} / {c:.3f}" for h, c in zip(head, constant)] + \
        [f"{head.sum():.3f} / {constant.sum():.3f}"]
    with pytest.raises(ValueError, match="mover_prediction=0"):
        probe.probe(_run_folder(tmp_path / "plain", mover_prediction=0), 1, progress=False)
    with pytest.raises(SystemExit, match="episodes"):
        probe.main(["--runs", str(run), "--episodes", "0"])


def test_column_errors_by_hand():
    probe = load_script("experiments/quad/quad_mover_probe.py")
    target = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.5]])  # no mover in view at the first step
    predicted = np.array([[0.5, 0.0], [0.5, 0.0], [0.5, 0.0]])
    e = probe.column_errors({"columns_predicted": predicted, "columns_target": target})
    assert e["in_view_steps"] == 2
    # all: (0.25 + 0.25 + (0.25 + 0.25)) / 3; constant: var(0, 1, 0) + var(0, 0, 0.5)
    assert e["all"] == pytest.approx((1.0 / 3, 2 / 9 + 1 / 18))
    # in view: (0.25 + 0.5) / 2; constant: var(1, 0) + var(0, 0.5)
    assert e["in_view"] == pytest.approx((0.375, 0.25 + 0.0625))
    with pytest.raises(ValueError, match="no mover was in view"):
        probe.column_errors({"columns_predicted": predicted[:1], "columns_target": target[:1]})


def test_probe_of_a_mover_columns_model(tmp_path):
    probe = load_script("experiments/quad/quad_mover_probe.py")
    run = _run_folder(tmp_path / "columns", mover_prediction=0, mover_columns=6)  # trained without the targets
    out = tmp_path / "probe.md"
    assert probe.main(["--runs", str(run), "--episodes", "2", "--out", str(out)]) == 0
    rows = [line for line in out.read_text().splitlines() if line.startswith(f"| {run}")]
    assert len(rows) == 1  # only in the mover-column table: the model has no mover_prediction head
    cells = [c.strip() for c in rows[0].strip("|").split("|")]
    pairs = probe.probe(run, 2, progress=False)
    assert len(pairs["target"]) == 0 and pairs["columns_target"].shape == (pairs["steps"], 14)
    assert pairs["columns_predicted"].shape == (pairs["steps"], 14)
    e = probe.column_errors(pairs)
    assert cells[1:] == [str(pairs["steps"]), str(e["in_view_steps"]), f"{e['all'][0]:.3f} / {e['all'][1]:.3f}",
                         f"{e['in_view'][0]:.3f} / {e['in_view'][1]:.3f}"]
    assert e["in_view"][0] > e["in_view"][1]  # an untrained head (sigmoid ~0.5) is worse than the constant
