"""experiments/quad/quad_failures.py: headings, bearings, the failure table of a checkpoint."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ..zoo_helpers import load_script

CHECKPOINT = "checkpoints/quad/gru_a3c_cl"


def test_yaw_and_bearings_by_hand():
    qf = load_script("experiments/quad/quad_failures.py")
    half = math.sqrt(0.5)
    assert qf.yaw_of([0.0, 0.0, 0.0, 1.0]) == pytest.approx(0.0)
    assert qf.yaw_of([0.0, 0.0, half, half]) == pytest.approx(math.pi / 2)  # 90 deg about z
    b = qf.bearings(np.array([[0.0, 0.0], [1.0, 1.0], [0.0, 0.0]]), np.array([0.0, math.pi / 2, math.pi]),
                    np.array([[1.0, 1.0], [1.0, 3.0], [1.0, 0.0]]))
    np.testing.assert_allclose(np.abs(b), [45.0, 0.0, 180.0], atol=1e-9)  # behind: +-180


def test_table_of_a_checkpoint(tmp_path):
    qf = load_script("experiments/quad/quad_failures.py")
    out = tmp_path / "f.md"
    assert qf.main(["--runs", CHECKPOINT, "--episodes", "3", "--out", str(out)]) == 0
    row = [line for line in out.read_text().splitlines() if line.startswith(f"| {CHECKPOINT}")][0]
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1] == "3" and len(cells) == 13
    success, collision, *hits = (float(c) for c in cells[2:8])
    assert sum(hits) <= collision + 1e-9 and 0.0 <= success <= 1.0 - collision + 1e-9  # ground hits are not split
    with pytest.raises(SystemExit, match="episodes"):
        qf.main(["--runs", CHECKPOINT, "--episodes", "0"])


def test_side_hits_are_counted_from_the_bearing_at_the_hit():
    qf = load_script("experiments/quad/quad_failures.py")
    records = [{"outcome": "collision", "hit": "mover", "in_view": 15, "hit_bearing": 70.0, "from_side": True,
                "in_image": 12, "absent_last": False},
               {"outcome": "collision", "hit": "mover", "in_view": 20, "hit_bearing": 10.0, "from_side": False,
                "in_image": 4, "absent_last": True},
               {"outcome": "success", "hit": None, "in_view": None, "hit_bearing": None, "from_side": None,
                "in_image": None, "absent_last": None}]
    cells = [c.strip() for c in qf.table_row("r", records).strip("|").split("|")]
    assert cells[8:10] == ["2 of 2", "1 of 2"]  # both seen in >= 10 of 20 steps, one struck from the side
    assert cells[10:12] == ["1 of 2", "1 of 2"]  # by pixels: one pictured in >= 10 images, one absent at the end


def test_mover_pixels_render_the_acted_on_image_again():
    import gymnasium as gym
    import pybullet as p

    from navzoo.envs.quad.world import move_movers

    qf = load_script("experiments/quad/quad_failures.py")
    env = gym.make("QuadDepthAvoid-v0", level=4, depth_dtype="float32")
    base = env.unwrapped
    obs, _ = env.reset(seed=11)
    x = float(base.course.movers[0, 0])  # put the vehicle 2 m before the first mover, facing it
    y = float(base.course.mover_positions(0.0)[0, 1])
    for _ in range(3):
        pos, orn = base._state[0], base._state[1]
        depth, seen = base.camera.depth_and_segmentation(*base.camera.pose(pos, orn))
        np.testing.assert_allclose(base.camera.encode(depth)[0], obs["depth"][-1], atol=1e-6)  # the same picture
        counts = qf.mover_pixels(base)
        assert counts.shape == (len(base.course.movers),)
        assert counts.sum() == sum(int((seen == b).sum()) for b in base._movers)
        obs, *_ = env.step(np.zeros(2))
    p.resetBasePositionAndOrientation(base.vehicle.body, [x - 2.0, y, base.config.altitude], [0, 0, 0, 1],
                                      physicsClientId=base._client)
    base._state = base.vehicle.state()
    move_movers(base._client, base.course, base._movers, 0.0)
    ahead = qf.mover_pixels(base)
    assert ahead[0] > 100  # a 0.6 m wide mover 2 m ahead fills many pixels
    env.close()


def test_forward_cap_lowers_only_the_forward_action():
    qf = load_script("experiments/quad/quad_failures.py")
    np.testing.assert_allclose(qf.capped([0.8, -0.9], 0.0), [0.0, -0.9])
    np.testing.assert_allclose(qf.capped([-0.4, 0.9], 0.0), [-0.4, 0.9])  # already below the cap
    np.testing.assert_allclose(qf.capped([[0.8, 0.3]], -0.5), [[-0.5, 0.3]])  # batched
    np.testing.assert_allclose(qf.capped([0.8, 0.3], None), [0.8, 0.3])
    with pytest.raises(ValueError, match="max_forward=1.5"):
        qf.capped([0.0, 0.0], 1.5)
    with pytest.raises(SystemExit, match="max-forward"):
        qf.main(["--runs", CHECKPOINT, "--max-forward", "-2"])


def test_capped_flights_send_the_capped_action_to_the_env(monkeypatch):
    from navzoo.envs.quad import env as quad_env

    qf = load_script("experiments/quad/quad_failures.py")
    sent, original = [], quad_env.QuadDepthAvoidEnv.step

    def record(self, action):
        sent.append(np.asarray(action, dtype=float).reshape(-1).copy())
        return original(self, action)

    monkeypatch.setattr(quad_env.QuadDepthAvoidEnv, "step", record)
    records = qf.fly(CHECKPOINT, 1, level=1, progress=False, max_forward=-0.5)
    assert len(records) == 1 and sent
    forward = np.array([a[0] for a in sent])
    assert forward.max() <= -0.5 + 1e-6
    assert np.abs(np.array([a[1] for a in sent])).max() > 0.0  # the yaw action still comes from the policy


def test_no_movers_flies_the_same_courses_without_them(monkeypatch):
    from navzoo.envs.quad import env as quad_env

    qf = load_script("experiments/quad/quad_failures.py")
    assert qf.flight_kwargs({"level": 1, "movers": True}, 4) == {"level": 4, "movers": True}
    assert qf.flight_kwargs({"level": 1}, 4, movers=False) == {"level": 4, "movers": False}
    with pytest.raises(ValueError, match="movers='no'"):
        qf.flight_kwargs({}, 4, movers="no")
    counts, original = [], quad_env.QuadDepthAvoidEnv.reset

    def record(self, *args, **kwargs):
        out = original(self, *args, **kwargs)
        counts.append(len(self._movers))
        return out

    monkeypatch.setattr(quad_env.QuadDepthAvoidEnv, "reset", record)
    with_movers = qf.fly(CHECKPOINT, 1, level=4, progress=False)
    without = qf.fly(CHECKPOINT, 1, level=4, progress=False, movers=False)
    assert counts == [3, 0] and len(with_movers) == len(without) == 1
    assert without[0]["hit"] != "mover"
