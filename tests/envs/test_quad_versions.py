"""QuadDepthAvoid-v1 and v0 (Gymnasium's versioning rule): v1 is today's env; v0 is the same class
registered with ``near=0.05, mover_order="after_image"`` and reproduces the pre-change code exactly."""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
import textwrap

import gymnasium as gym
import numpy as np
import pybullet as p
import pytest

import navzoo
from navzoo.envs.quad.camera import CAMERA_OFFSET
from navzoo.envs.quad.levels import Course
from navzoo.envs.quad.world import move_movers

from ..zoo_helpers import ROOT

pytestmark = pytest.mark.filterwarnings("ignore:.*QuadDepthAvoid-v0 is out of date:DeprecationWarning")

V0_KWARGS = {"near": 0.05, "mover_order": "after_image"}
#: the last commit before the two image fixes (f5212a3) changed the env without a new id
PRE_CHANGE = "f248c6d1626a427e7133b838cbe44806ac99175c"

# a scripted flight, the same source here and in a process that imports the pre-change package
ROLLOUT = textwrap.dedent('''
    import pickle
    import gymnasium as gym
    import numpy as np
    import navzoo  # noqa: F401

    def rollout(env_id, seed=3, steps=25, pickle_at=12, **kwargs):
        env = gym.make(env_id, **kwargs)
        rng = np.random.default_rng(seed)
        obs, info = env.reset(seed=seed)
        out = [obs["depth"], obs["state"]]
        for k in range(steps):
            if k == pickle_at:
                env = pickle.loads(pickle.dumps(env))
            action = np.array([0.5 + 0.3 * rng.uniform(-1, 1), rng.uniform(-1, 1)], np.float32)
            obs, reward, terminated, truncated, info = env.step(action)
            out += [obs["depth"], obs["state"], np.array([reward, terminated, truncated, info["min_depth"]])]
            out += [info["movers"]] if "movers" in info else []
            if terminated or truncated:
                obs, info = env.reset()
                out += [obs["depth"], obs["state"]]
        env.close()
        return out
''')
CASES = [dict(level=4), dict(level=4, depth_frames=4, info_movers=3, depth_dtype="float32", seed=11)]


def _rollout(env_id, **kwargs):
    namespace: dict = {}
    exec(ROLLOUT, namespace)
    return namespace["rollout"](env_id, **kwargs)


def _drawn_movers(base) -> np.ndarray:
    return np.array([p.getBasePositionAndOrientation(b, physicsClientId=base._client)[0][:2] for b in base._movers])


def test_v1_is_current_and_v0_is_v1_with_the_legacy_keywords():
    assert "QuadDepthAvoid-v1" in navzoo.NAVZOO_IDS and "QuadDepthAvoid-v0" not in navzoo.NAVZOO_IDS
    assert navzoo.envs.LEGACY_IDS == ("QuadDepthAvoid-v0",)
    v0, v1 = gym.spec("QuadDepthAvoid-v0"), gym.spec("QuadDepthAvoid-v1")
    assert v0.entry_point == v1.entry_point and v1.kwargs == {} and v0.kwargs == V0_KWARGS
    with pytest.warns(DeprecationWarning, match="out of date.*v1"):
        env = gym.make("QuadDepthAvoid-v0")
    assert env.unwrapped.config.near == 0.05 and env.unwrapped.config.mover_order == "after_image"
    current = gym.make("QuadDepthAvoid-v1").unwrapped.config
    assert current.near == 0.01 and current.mover_order == "before_image"
    with pytest.raises(ValueError, match="mover_order"):
        gym.make("QuadDepthAvoid-v1", mover_order="late")


def test_v0_flies_like_v1_and_draws_the_movers_one_control_period_late():
    """Same seed and actions: the same flight (state, collisions); v0's bodies, and so its images,
    show the movers where they stood one control period earlier than v1's."""
    a = gym.make("QuadDepthAvoid-v0", level=4)
    b = gym.make("QuadDepthAvoid-v1", level=4, near=0.05)  # v1 with v0's near plane: only the order differs
    oa, _ = a.reset(seed=3)
    ob, _ = b.reset(seed=3)
    base_a, base_b = a.unwrapped, b.unwrapped
    course, period = base_b.course, base_b.config.control_period
    np.testing.assert_array_equal(oa["depth"], ob["depth"])  # both drawn at t = 0 after a reset
    rng = np.random.default_rng(0)
    differ = 0
    for k in range(1, 16):
        action = np.array([0.6, rng.uniform(-1, 1)], np.float32)
        oa, ra, ta, _, ia = a.step(action)
        ob, rb, tb, _, ib = b.step(action)
        np.testing.assert_array_equal(oa["state"], ob["state"])
        np.testing.assert_array_equal(ia["position"], ib["position"])
        assert (ta, ia["collision"], ia["hit"]) == (tb, ib["collision"], ib["hit"])
        np.testing.assert_allclose(_drawn_movers(base_a), course.mover_positions((k - 1) * period), atol=1e-9)
        np.testing.assert_allclose(_drawn_movers(base_b), course.mover_positions(k * period), atol=1e-9)
        differ += not np.array_equal(oa["depth"], ob["depth"])
        # v1's camera with the movers put back by one period takes v0's picture
        move_movers(base_b._client, course, base_b._movers, (k - 1) * period)
        late = base_b.camera.encode(base_b.camera.depth(*base_b.camera.pose(*base_b._state[:2])))
        np.testing.assert_array_equal(late, oa["depth"])
        move_movers(base_b._client, course, base_b._movers, k * period)
        if ta:
            break
    assert differ > 0  # the movers were in view
    a.close()
    b.close()


def test_without_movers_only_the_near_plane_differs():
    a = _rollout("QuadDepthAvoid-v0", level=4, movers=False, steps=10, pickle_at=-1)
    b = _rollout("QuadDepthAvoid-v1", level=4, movers=False, steps=10, pickle_at=-1, near=0.05)
    c = _rollout("QuadDepthAvoid-v0", level=4, movers=False, steps=10, pickle_at=-1, near=0.01)
    d = _rollout("QuadDepthAvoid-v1", level=4, movers=False, steps=10, pickle_at=-1)
    for x, y in [(a, b), (c, d)]:
        assert len(x) == len(y) and all(np.array_equal(u, v) for u, v in zip(x, y))


def test_v0_near_plane_reads_an_obstacle_just_ahead_as_open_space():
    """A box face 2 cm ahead of the camera: near on v1, beyond v0's 0.05 m near plane (max depth)."""
    face = CAMERA_OFFSET + 0.02
    course = Course(level=1, goal=np.array([200.0, 0.0]), width=200.0, start_yaw=0.0,
                    boxes=np.array([[face + 0.15, 0.0, 0.15, 2.0]]))
    seen = {}
    for env_id in ("QuadDepthAvoid-v0", "QuadDepthAvoid-v1"):
        env = gym.make(env_id, depth_dtype="float32")
        obs, info = env.reset(seed=0, options={"course": course})
        seen[env_id] = (obs["depth"][0, 38:46, 38:46] * env.unwrapped.config.max_depth, info["min_depth"])
        env.close()
    assert seen["QuadDepthAvoid-v1"][0].max() < 0.05 and seen["QuadDepthAvoid-v1"][1] < 0.05
    assert seen["QuadDepthAvoid-v0"][0].min() > 9.9 and seen["QuadDepthAvoid-v0"][1] > 0.5  # no clearance cost


def test_v0_pickles_mid_episode_and_continues_identically():
    env = gym.make("QuadDepthAvoid-v0", level=4)
    env.reset(seed=4)
    for _ in range(6):
        env.step(np.array([0.5, 0.1], np.float32))
    clone = pickle.loads(pickle.dumps(env))
    np.testing.assert_allclose(_drawn_movers(clone.unwrapped), _drawn_movers(env.unwrapped), atol=1e-9)
    for _ in range(3):
        x, y = env.step(np.array([0.5, -0.2], np.float32)), clone.step(np.array([0.5, -0.2], np.float32))
        np.testing.assert_array_equal(x[0]["depth"], y[0]["depth"])
        np.testing.assert_array_equal(x[0]["state"], y[0]["state"])


def _has_commit(commit: str) -> bool:
    try:
        return subprocess.run(["git", "-C", str(ROOT), "cat-file", "-e", f"{commit}^{{commit}}"],
                              capture_output=True).returncode == 0
    except OSError:
        return False


@pytest.mark.skipif(not _has_commit(PRE_CHANGE), reason="needs the git history (the pre-change commit)")
def test_v0_reproduces_the_pre_change_code_exactly(tmp_path):
    """The package of the last commit before the change, run in its own process on the same seeds
    and actions, gives v0's observations bit for bit (a pickle round trip included)."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", PRE_CHANGE, "navzoo"], capture_output=True,
                             check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(tmp_path)], input=archive, check=True)
    out = tmp_path / "old.npz"
    code = ROLLOUT + textwrap.dedent(f'''
        import json, navzoo
        assert navzoo.__file__.startswith({str(tmp_path)!r}), navzoo.__file__
        arrays = {{}}
        for i, kwargs in enumerate(json.loads({json.dumps(json.dumps(CASES))})):
            arrays.update({{f"{{i}}_{{j:04d}}": a for j, a in enumerate(rollout("QuadDepthAvoid-v0", **kwargs))}})
        np.savez({str(out)!r}, **arrays)
    ''')
    subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(tmp_path)},
                   check=True, capture_output=True)
    old = np.load(out)
    for i, kwargs in enumerate(CASES):
        new = _rollout("QuadDepthAvoid-v0", **kwargs)
        assert len([k for k in old.files if k.startswith(f"{i}_")]) == len(new)
        for j, a in enumerate(new):
            np.testing.assert_array_equal(old[f"{i}_{j:04d}"], a, err_msg=f"case {kwargs}, item {j}")
        current = _rollout("QuadDepthAvoid-v1", **kwargs)
        assert not all(np.array_equal(u, v) for u, v in zip(new, current))


def _first_record(result: str, cell: str, index: int) -> tuple[dict, dict, int]:
    from navzoo.zoo.suites import get_suite

    data = json.loads((ROOT / result).read_text())
    suite = get_suite(data["suite"])
    position = [c.name for c in suite.cells].index(cell)
    kwargs = {**data["env_kwargs"], **suite.cells[position].env_kwargs}
    return data["cells"][cell]["raw"][index], kwargs, suite.seeds(position, index + 1)[index]


@pytest.mark.parametrize("checkpoint,result,cell,index,made_on", [
    # trained and evaluated before the change: v0 reproduces it
    ("gru_a3c_cl_mpred", "results/quad_levels/quad_gru_a3c_cl_n20_f4_mreg_n10_ln_mpred__seed1.json", "level_4", 0,
     "QuadDepthAvoid-v0"),
    # trained and evaluated after it (its stored id corrected from v0 to v1 on 2026-12-23)
    ("gru_a3c_cl_no_movers", "results/quad_levels_static/quad_gru_a3c_cl_n20_f4_mreg_n10_ln_static__seed4.json",
     "level_4", 8, "QuadDepthAvoid-v1"),
])
def test_shipped_checkpoints_name_the_version_that_made_their_results(checkpoint, result, cell, index, made_on):
    from navzoo.agents.a3c import GRUA3C
    from navzoo.agents.a3c.worker import make_env
    from navzoo.zoo.episodes import run_episodes

    path = ROOT / "checkpoints" / "quad" / checkpoint / "final_model.pt"
    agent = GRUA3C.load(path)
    assert agent.env_spec["id"] == made_on  # loads and runs on the id it names
    env = make_env(agent.env_spec)
    legacy = (env.unwrapped.config.near, env.unwrapped.config.mover_order) == (0.05, "after_image")
    assert legacy == (made_on == "QuadDepthAvoid-v0")
    env.close()
    record, kwargs, seed = _first_record(result, cell, index)
    spec = {"kind": "a3c", "path": str(path)}
    for env_id in ("QuadDepthAvoid-v0", "QuadDepthAvoid-v1"):
        (flown,) = run_episodes(env_id, kwargs, spec, [seed])
        same = flown["steps"] == record["steps"] and flown["return"] == pytest.approx(record["return"], abs=1e-9)
        assert same == (env_id == made_on), (env_id, flown["return"], record["return"])
