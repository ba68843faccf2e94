"""Env edges (issue 55, item 5): misuse gets one clear error, the same rule in every env.

Every env, raw class and ``gym.make`` (and the native nav vector env, raw and
``gym.make_vec``): ``step`` before ``reset`` raises ``ResetNeeded``; unknown, non-dict and
wrong-type reset options raise ``ValueError`` naming the option and value, before the env
changes; ``step`` / ``reset`` / ``render`` after ``close`` raise ``ClosedEnvironmentError``
(closing twice is fine); actions must have exactly the action space's shape. The pybullet
envs are slow to build, so each kind is built once per role (never reset, live, closed).
"""

from __future__ import annotations

import copy
import pickle
import re

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ClosedEnvironmentError, ResetNeeded

import navzoo  # noqa: F401
from navzoo.envs.gravity.env import GravityFromImageEnv
from navzoo.envs.nav2d.env import DynamicObstacleNavEnv
from navzoo.envs.nav2d.vector_env import DynamicObstacleNavVectorEnv
from navzoo.envs.quad.env import QuadDepthAvoidEnv
from navzoo.envs.quad.levels import generate_course

B = 3  # worlds of the vector envs

FACTORIES = {
    "nav-raw": DynamicObstacleNavEnv,
    "nav-make": lambda: gym.make("DynamicObstacleNav-v0"),
    "navvec-raw": lambda: DynamicObstacleNavVectorEnv(B),
    "navvec-make": lambda: gym.make_vec("DynamicObstacleNav-v0", num_envs=B, vectorization_mode="vector_entry_point"),
    "quad-raw": QuadDepthAvoidEnv,
    "quad-make": lambda: gym.make("QuadDepthAvoid-v1"),
    "gravity-raw": GravityFromImageEnv,
    "gravity-make": lambda: gym.make("GravityFromImage-v0"),
}
KINDS = list(FACTORIES)
#: what the error messages of the env must name: the id under gym.make, else the class
NAMES = {
    "nav-raw": "DynamicObstacleNavEnv", "nav-make": "DynamicObstacleNav-v0",
    "navvec-raw": "DynamicObstacleNavVectorEnv", "navvec-make": "DynamicObstacleNav-v0",
    "quad-raw": "QuadDepthAvoidEnv", "quad-make": "QuadDepthAvoid-v1",
    "gravity-raw": "GravityFromImageEnv", "gravity-make": "GravityFromImage-v0",
}
#: the options each env documents, with a valid value
VALID_OPTIONS = {
    "nav": [None, {}],
    "navvec": [None, {}, {"reset_mask": np.array([True, False, True])}, {"reset_mask": [False, True, False]}],
    "quad": [None, {}, {"level": 3}, {"level": np.int64(2)}],
    "gravity": [None, {}, {"pose": {"position": (30.0, 50.0, 2.5), "roll": 0.1, "pitch": np.float32(-0.2),
                                    "yaw": np.array(1.0)}}],
}


def family(kind: str) -> str:
    return kind.split("-")[0]


def _pool():
    envs = {}

    def get(kind):
        if kind not in envs:
            envs[kind] = FACTORIES[kind]()
        return envs[kind]

    yield get
    for env in envs.values():
        env.close()


@pytest.fixture(scope="module")
def pristine():
    """Envs of each kind that no test resets successfully."""
    yield from _pool()


@pytest.fixture(scope="module")
def live():
    """Envs of each kind that tests reset and step with valid input."""
    yield from _pool()


@pytest.fixture(scope="module")
def closed():
    """Envs of each kind, reset once and then closed."""
    envs = {}

    def get(kind):
        if kind not in envs:
            env = FACTORIES[kind]()
            env.reset(seed=0)
            env.close()
            envs[kind] = env
        return envs[kind]

    return get


def sample(env, rng=None):
    """A valid action of exactly the action space's shape."""
    rng = rng or np.random.default_rng(0)
    return rng.uniform(-1.0, 1.0, env.action_space.shape).astype(np.float32)


# ----------------------------------------------------------------------------- step before reset
@pytest.mark.parametrize("kind", KINDS)
def test_step_before_reset_raises(pristine, kind):
    env = pristine(kind)
    with pytest.raises(ResetNeeded, match="before calling env.reset"):
        env.step(sample(env))
    if kind.endswith("-raw") or kind == "navvec-make":  # gym.make's OrderEnforcing words it without a name
        with pytest.raises(ResetNeeded, match=NAMES[kind]):
            env.step(sample(env))


def test_vector_env_step_before_every_world_was_reset_raises():
    venv = DynamicObstacleNavVectorEnv(B)
    venv.reset(seed=0, options={"reset_mask": np.array([True, False, True])})
    with pytest.raises(ResetNeeded, match=r"worlds \[1\] were never reset"):
        venv.step(np.zeros((B, 2)))
    venv.reset(seed=0, options={"reset_mask": np.array([False, True, False])})
    venv.step(np.zeros((B, 2)))  # every world has been reset now


def test_a_copy_of_an_env_never_reset_still_needs_a_reset():
    for env in (DynamicObstacleNavEnv(), DynamicObstacleNavVectorEnv(2)):
        for twin in (pickle.loads(pickle.dumps(env)), copy.deepcopy(env)):
            with pytest.raises(ResetNeeded):
                twin.step(np.zeros(env.action_space.shape))


# ----------------------------------------------------------------------------- reset options
@pytest.mark.parametrize("kind", KINDS)
def test_unknown_option_raises_naming_it_and_changes_nothing(pristine, kind):
    env = pristine(kind)
    with pytest.raises(ValueError, match=rf"{NAMES[kind]}.*unknown reset option 'bogus'=1\b"):
        env.reset(options={"bogus": 1})
    with pytest.raises(ValueError, match=r"unknown reset options 'a'=1, 'b'='x'"):
        env.reset(seed=0, options={"a": 1, "b": "x"})
    with pytest.raises(ResetNeeded):  # the failed resets did not reset the env
        env.step(sample(env))


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("options", ["level", ["level"], ("pose", 1), 3])
def test_options_that_are_not_a_dict_raise(pristine, kind, options):
    env = pristine(kind)
    with pytest.raises(ValueError, match=rf"{NAMES[kind]}.*: reset options must be a dict or None, "
                                         rf"got {type(options).__name__}"):
        env.reset(options=options)


POSE = {"position": (30.0, 50.0, 2.5), "roll": 0.1, "pitch": -0.2, "yaw": 1.0}
BAD_VALUES = [
    ("quad", {"level": "2"}, r"'level'='2'"),
    ("quad", {"level": 2.0}, r"'level'=2.0"),
    ("quad", {"level": True}, r"'level'=True"),
    ("quad", {"level": 5}, r"'level'=5"),
    ("quad", {"course": "corridor"}, r"'course'='corridor'.*Course"),
    ("gravity", {"pose": "level"}, r"'pose'='level'.*keys"),
    ("gravity", {"pose": {k: v for k, v in POSE.items() if k != "yaw"}}, r"'pose'=.*keys"),
    ("gravity", {"pose": {**POSE, "speed": 1.0}}, r"'pose'=.*keys"),
    ("gravity", {"pose": {**POSE, "roll": "0.1"}}, r"'pose'=.*roll='0.1'"),
    ("gravity", {"pose": {**POSE, "pitch": np.nan}}, r"'pose'=.*pitch=nan"),
    ("gravity", {"pose": {**POSE, "yaw": True}}, r"'pose'=.*yaw=True"),
    ("gravity", {"pose": {**POSE, "position": (1.0, 2.0)}}, r"'pose'=.*position=\(1.0, 2.0\)"),
    ("navvec", {"reset_mask": [1, 0, 1]}, r"'reset_mask'=\[1, 0, 1\].*dtype int"),
    ("navvec", {"reset_mask": np.ones(B + 1, dtype=bool)}, r"'reset_mask'=.*shape \(4,\)"),
    ("navvec", {"reset_mask": "yes"}, r"'reset_mask'='yes'"),
]


@pytest.mark.parametrize("how", ["raw", "make"])
@pytest.mark.parametrize("fam, options, message", BAD_VALUES)
def test_wrong_option_values_raise_naming_option_and_value(pristine, how, fam, options, message):
    env = pristine(f"{fam}-{how}")
    with pytest.raises(ValueError, match=f"{NAMES[f'{fam}-{how}']}.*: reset option {message}"):
        env.reset(seed=0, options=options)
    with pytest.raises(ResetNeeded):
        env.step(sample(env))


def test_pose_option_in_flight_mode_raises():
    env = GravityFromImageEnv(mode="flight", flight_duration=2.0)
    with pytest.raises(ValueError, match=r"reset option 'pose'=.*mode='static' only"):
        env.reset(options={"pose": POSE})
    env.reset(seed=0)  # the flight itself is fine
    env.close()


def test_options_reach_the_sub_envs_of_a_sync_vector_env():
    venv = gym.make_vec("DynamicObstacleNav-v0", num_envs=2, vectorization_mode="sync")
    with pytest.raises(ValueError, match="unknown reset option 'bogus'"):
        venv.reset(options={"bogus": 1})
    venv.reset(seed=0, options={})
    venv.close()


def assert_same(expected, got):
    for x, y in zip(expected, got, strict=True):
        if isinstance(x, dict):
            assert x.keys() == y.keys()
            for k in x:
                np.testing.assert_array_equal(x[k], y[k])
        else:
            np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("kind", ["nav-raw", "quad-raw", "gravity-raw", "navvec-raw"])
def test_a_failed_reset_leaves_the_episode_and_the_random_stream_alone(live, kind):
    env = live(kind)
    a = sample(env)
    env.reset(seed=0)
    expected_step = env.step(a)[:4]
    expected_reset = env.reset()[0]  # the next episode, drawn from the continued stream
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.reset(seed=123, options={"bogus": 1})  # validated before the seed or the world change
    assert_same(expected_step, env.step(a)[:4])
    assert_same([expected_reset], [env.reset()[0]])


@pytest.mark.parametrize("kind", KINDS)
def test_documented_options_still_work(live, kind):
    env = live(kind)
    for options in VALID_OPTIONS[family(kind)]:
        env.reset(seed=1, options=options)
        env.step(sample(env))
    if family(kind) == "quad":
        _, info = env.reset(seed=1, options={"level": 3})
        assert info["level"] == 3
        course = generate_course(np.random.default_rng(0), 2, env.unwrapped.config.levels)
        env.reset(seed=1, options={"course": course})
        assert env.unwrapped.course is course
    if family(kind) == "gravity":
        _, info = env.reset(seed=1, options={"pose": POSE})
        assert (info["roll"], info["pitch"], info["yaw"]) == (0.1, -0.2, 1.0)
        np.testing.assert_array_equal(info["position"], POSE["position"])


def test_reset_mask_resets_only_the_masked_worlds(live):
    venv = live("navvec-raw")
    venv.reset(seed=0)
    venv.step(np.zeros((B, 2)))
    before = venv.engine.steps.copy()
    venv.reset(options={"reset_mask": [False, True, False]})
    np.testing.assert_array_equal(venv.engine.steps, before * np.array([1, 0, 1]))


# ----------------------------------------------------------------------------- after close
@pytest.mark.parametrize("kind", KINDS)
def test_use_after_close_raises_naming_the_env(closed, kind):
    env = closed(kind)
    pattern = rf"{NAMES[kind]}.* was closed: cannot call env.%s\(\) after env.close\(\)"
    with pytest.raises(ClosedEnvironmentError, match=pattern % "step"):
        env.step(sample(env))
    with pytest.raises(ClosedEnvironmentError, match=pattern % "reset"):
        env.reset(seed=0)
    with pytest.raises(ClosedEnvironmentError, match=pattern % "render"):
        env.render()
    env.close()  # closing twice is fine
    env.close()


@pytest.mark.parametrize("kind", ["nav-raw", "quad-raw", "gravity-raw"])
def test_a_copy_of_a_closed_env_is_closed(closed, kind):
    env = closed(kind)
    for twin in (pickle.loads(pickle.dumps(env)), copy.deepcopy(env)):
        with pytest.raises(ClosedEnvironmentError):
            twin.reset(seed=0)
        twin.close()


def test_render_mode_env_after_close_raises():
    env = gym.make("DynamicObstacleNav-v0", render_mode="rgb_array")
    env.reset(seed=0)
    assert env.render().ndim == 3
    env.close()
    with pytest.raises(ClosedEnvironmentError, match="was closed"):
        env.render()


# ----------------------------------------------------------------------------- action shapes
def action_cases(shape: tuple) -> dict:
    """Actions around ``shape`` (the action space's); the rule: exactly ``shape`` is accepted."""
    n = int(np.prod(shape))
    good = np.linspace(-0.5, 0.5, n).reshape(shape)
    return {
        "exact": good.astype(np.float32),
        "exact float64": good,
        "list": good.tolist(),
        "tuple": tuple(map(tuple, good)) if good.ndim == 2 else tuple(good),
        "outside the box (finite)": good * 5.0,
        "extra leading axis": good[None],
        "extra trailing axis": good[..., None],
        "flattened batch of two": np.concatenate([good.ravel(), good.ravel()]),
        "one too many": np.zeros(n + 1),
        "one too few": np.zeros(n - 1),
        "scalar": 0.5,
        "0-d array": np.array(0.5),
        "NaN": np.where(good == good.flat[0], np.nan, good),
        "inf": np.full(shape, np.inf),
    }


ACCEPTED = {"exact", "exact float64", "list", "tuple", "outside the box (finite)"}


def outcome(env, action) -> str:
    try:
        env.step(action)
    except ValueError as err:
        text = str(err)
        if "NaN or inf" in text:
            return "ValueError: NaN or inf"
        assert f"action has shape {np.shape(action)}; expected {env.action_space.shape}" in text, text
        return "ValueError: shape"
    return "accepted"


def test_action_shape_rule_is_the_same_in_every_env(live):
    table = {}
    for kind in KINDS:
        env = live(kind)
        env.reset(seed=0)
        table[kind] = {case: outcome(env, a) for case, a in action_cases(env.action_space.shape).items()}
        if family(kind) == "navvec":  # one world's action is not a batch of them, even for num_envs=1
            one = DynamicObstacleNavVectorEnv(1)
            one.reset(seed=0)
            assert outcome(one, np.zeros(2)) == "ValueError: shape"
            assert outcome(one, np.zeros((1, 2))) == "accepted"
    expected = {case: ("accepted" if case in ACCEPTED else
                       "ValueError: NaN or inf" if case in ("NaN", "inf") else "ValueError: shape")
                for case in action_cases((2,))}
    for kind, row in table.items():
        assert row == expected, kind


@pytest.mark.parametrize("kind", ["nav-raw", "quad-raw", "gravity-raw", "navvec-raw"])
def test_shape_errors_name_the_env_and_the_shape(live, kind):
    env = live(kind)
    env.reset(seed=0)
    wrong = np.zeros((1, *env.action_space.shape))
    with pytest.raises(ValueError, match="^" + re.escape(f"{NAMES[kind]}: action has shape {wrong.shape}; expected")):
        env.step(wrong)
