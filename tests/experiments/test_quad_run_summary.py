"""experiments/quad/quad_run_summary.py: level arrivals, training success, entropy and value loss from a TB log."""

from __future__ import annotations

import pytest
from torch.utils.tensorboard import SummaryWriter

from ..zoo_helpers import load_script


def _log(tb_dir, rows):
    """rows: (step, episodes, level, success, entropy, value_loss) per logging step."""
    writer = SummaryWriter(str(tb_dir))
    for step, episodes, level, success, entropy, value_loss in rows:
        writer.add_scalar("rollout/episodes", episodes, step)
        writer.add_scalar("curriculum/level", level, step)
        writer.add_scalar("rollout/success_rate", success, step)
        writer.add_scalar("train/entropy", entropy, step)
        writer.add_scalar("train/value_loss", value_loss, step)
    writer.close()


def test_summary_of_a_hand_made_log(tmp_path):
    qs = load_script("experiments/quad/quad_run_summary.py")
    # episodes 0, 100, ..., 1000 at steps 0, 1000, ...; level 2 from episode 300, 3 from 500, 4 from 800
    rows = [(1000 * i, 100 * i, 1 if i < 3 else 2 if i < 5 else 3 if i < 8 else 4, i / 10, 2.0 - i / 10,
             1.0 if i < 8 else (5.0 if i == 10 else 0.5)) for i in range(11)]
    _log(tmp_path / "run" / "tb", rows)
    s = qs.summarise(qs.read_scalars(tmp_path / "run" / "tb"), [200, 1000, 2000])
    assert s["episodes"] == 1000
    assert s["arrivals"] == {2: 300, 3: 500, 4: 800}
    assert s["success"] == {200: pytest.approx(0.2), 1000: pytest.approx(1.0), 2000: None}  # 2000 not reached
    assert s["entropy"][200] == pytest.approx(1.8)
    assert s["value_loss"] == (pytest.approx(0.5), pytest.approx(4.55))  # level-4 updates only: 0.5, 0.5, 5.0
    out = tmp_path / "s.md"
    assert qs.main(["--runs", str(tmp_path / "run"), "--at", "200", "1000", "--out", str(out)]) == 0
    row = out.read_text().splitlines()[2]
    assert "| 1,000 | 300 / 500 / 800 | 0.20 / 1.00 | 1.80 / 1.00 | 0.50 (4.5) |" in row


def test_bad_inputs_name_the_problem(tmp_path):
    qs = load_script("experiments/quad/quad_run_summary.py")
    with pytest.raises(FileNotFoundError, match="no TensorBoard directory"):
        qs.read_scalars(tmp_path / "missing")
    writer = SummaryWriter(str(tmp_path / "other"))
    writer.add_scalar("loss", 1.0, 0)
    writer.close()
    with pytest.raises(ValueError, match="rollout/episodes"):
        qs.read_scalars(tmp_path / "other")
    with pytest.raises(SystemExit, match="--at"):
        qs.main(["--runs", str(tmp_path), "--at", "0"])
