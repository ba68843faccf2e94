"""Input checks of the filter layer: each bad argument raises ``ValueError`` naming that
argument (messages anchored, so the name must be exact), batch shapes broadcast as numpy's
do, and valid batched or unbatched input is accepted.

Complements ``test_bad_input.py`` (which covers the SRCKF measurement step's messages) with
the EKF step, the updates, ``cubature_points``, ``range_bearing`` and ``_checks`` itself.
"""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.estimators.filters import (
    _checks,
    cubature_points,
    ekf_measurement,
    ekf_update,
    range_bearing,
    range_bearing_jacobians,
    sqrt_kalman_update,
    srckf_measurement,
    srckf_update,
)

from .cases import MEAN, POSE, S_R, S, Z, h


def jac(x):
    return range_bearing_jacobians(POSE, x)[0]


def _b(a, batch):
    return np.broadcast_to(a, batch + np.shape(a)).copy()


def _srckf_args(**override):
    pred = srckf_measurement(h, MEAN, S, S_R, angle_dims=(1,))
    args = dict(mean=MEAN, S=S, z=Z, z_hat=pred.z_hat, S_zz=pred.S_zz, P_xz=pred.P_xz, S_R=S_R, Z_dev=pred.Z_dev)
    args.update(override)
    return args


def _ekf_args(**override):
    pred = ekf_measurement(h, jac, MEAN, S, S_R, angle_dims=(1,))
    args = dict(mean=MEAN, S=S, z=Z, z_hat=pred.z_hat, S_zz=pred.S_zz, P_xz=pred.P_xz, S_R=S_R, Z_dev=pred.Z_dev)
    args.update(override)
    return args


def _sqrt_args(batch=(), **override):
    """Arguments of ``sqrt_kalman_update`` (an EKF prediction), each broadcast to ``batch``
    unless overridden."""
    pred = ekf_measurement(h, jac, MEAN, S, S_R)
    args = dict(mean=MEAN, z=Z, z_hat=pred.z_hat, S_zz=pred.S_zz, P_xz=pred.P_xz, S_R=S_R, X_dev=S,
                Z_dev=pred.Z_dev)
    args = {k: _b(v, batch) for k, v in args.items()}
    for k, v in override.items():
        args[k] = v
    return args


# --- _checks directly -------------------------------------------------------------------------

@pytest.mark.parametrize("shapes", [
    [(), ()], [(3,), ()], [(), (3,)], [(1, 1), (2, 3)], [(2, 1), (1, 3)], [(3,), (2, 3)], [(2, 3), (3,)],
    [(4,), (2, 1, 4), (1, 3, 1)], [(1,), (5, 1)], [(2, 3, 4), (1, 1), (3, 1)], [(2, 1, 3), (2, 3)],
])
def test_batch_shape_equals_numpy_broadcast_shapes(shapes):
    assert _checks.batch_shape("x", *shapes) == np.broadcast_shapes(*shapes)


@pytest.mark.parametrize("shapes", [[(3,), (2,)], [(2,), (3,)], [(2, 3), (3, 2)], [(4, 1), (3,), (2, 1)]])
def test_batch_shape_mismatch_names_the_argument(shapes):
    with pytest.raises(ValueError, match=r"^thing: batch shapes .* do not broadcast$"):
        _checks.batch_shape("thing", *shapes)


def test_lower_factor_without_a_size_names_the_square_shape():
    with pytest.raises(ValueError, match=r"^L must have shape \(\.\.\., n, n\), got \(2, 3\)$"):
        _checks.lower_factor(np.zeros((2, 3)), "L")
    with pytest.raises(ValueError, match=r"^L must have shape \(\.\.\., 2, 2\), got \(2, 3\)$"):
        _checks.lower_factor(np.zeros((2, 3)), "L", 2)
    with pytest.raises(ValueError, match=r"^L must have at least 2 axes, got shape \(2,\)$"):
        _checks.lower_factor(np.ones(2), "L")
    with pytest.raises(ValueError, match=r"^L must have at least 2 axes"):
        _checks.lower_factor(1.0, "L")


def test_lower_factor_accepts_two_batch_axes_and_one_by_one_factors():
    L = _b(S, (4, 3))
    assert _checks.lower_factor(L, "L", 2).shape == (4, 3, 2, 2)
    assert _checks.lower_factor(L, "L").shape == (4, 3, 2, 2)
    assert _checks.lower_factor(np.full((5, 1, 1), 2.0), "L", 1, positive=True).shape == (5, 1, 1)


def test_angle_dims_accepts_lists_and_tuples_alike():
    assert _checks.angle_dims([1], 2, "d") == (1,)
    assert _checks.angle_dims([-1, 0], 3, "d") == (2, 0)
    assert _checks.angle_dims((-1, 0), 3, "d") == (2, 0)
    assert _checks.angle_dims(np.array([0, 2]), 3, "d") == (0, 2)
    with pytest.raises(ValueError, match=r"^d=\[3\] holds an index outside \[0, 3\)$"):
        _checks.angle_dims([3], 3, "d")
    with pytest.raises(ValueError, match=r"^d=\(3,\) holds an index outside \[0, 3\)$"):
        _checks.angle_dims((3,), 3, "d")


def test_a_list_of_angle_dims_works_like_a_tuple_in_the_filters():
    a = srckf_measurement(h, MEAN, S, S_R, angle_dims=[1])
    b = srckf_measurement(h, MEAN, S, S_R, angle_dims=(1,))
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    u = sqrt_kalman_update(**_sqrt_args(), angle_dims=[1], state_angle_dims=[1])
    v = sqrt_kalman_update(**_sqrt_args(), angle_dims=(1,), state_angle_dims=(1,))
    for x, y in zip(u, v):
        np.testing.assert_array_equal(x, y)


# --- cubature_points ---------------------------------------------------------------------------

def test_cubature_points_messages_name_mean_and_s():
    with pytest.raises(ValueError, match=r"^mean holds NaN or inf$"):
        cubature_points(np.array([np.nan, 1.0]), S)
    with pytest.raises(ValueError, match=r"^S must have shape \(\.\.\., 2, 2\), got \(3, 3\)$"):
        cubature_points(MEAN, np.eye(3))


def test_cubature_points_of_one_state_and_of_two_batch_axes():
    pts = cubature_points(MEAN, S)
    expected = np.concatenate([MEAN + np.sqrt(2) * S.T, MEAN - np.sqrt(2) * S.T])
    np.testing.assert_allclose(pts, expected, rtol=0, atol=1e-15)
    rng = np.random.default_rng(1)
    means = rng.normal(size=(2, 3, 2))
    Ss = _b(S, (2, 3)) * rng.uniform(0.5, 2.0, size=(2, 3, 1, 1))
    out = cubature_points(means, Ss)
    assert out.shape == (2, 3, 4, 2)
    for i in range(2):
        for j in range(3):
            np.testing.assert_allclose(out[i, j], cubature_points(means[i, j], Ss[i, j]), rtol=0, atol=1e-14)


# --- srckf_measurement / srckf_update ----------------------------------------------------------

def test_srckf_measurement_batch_mismatches_name_s_and_s_r():
    with pytest.raises(ValueError, match=r"^S: batch shapes"):
        srckf_measurement(h, np.zeros((4, 2)) + MEAN, _b(S, (3,)), S_R)
    with pytest.raises(ValueError, match=r"^S_R: batch shapes"):
        srckf_measurement(h, _b(MEAN, (4,)), _b(S, (4,)), _b(S_R, (3,)))


def test_srckf_measurement_broadcasts_a_batched_noise_factor_and_two_batch_axes():
    S_Rs = S_R * np.array([1.0, 2.0, 3.0])[:, None, None]
    pred = srckf_measurement(h, MEAN, S, S_Rs, angle_dims=(1,))
    assert pred.S_zz.shape == (3, 2, 2)
    for i in range(3):
        one = srckf_measurement(h, MEAN, S, S_Rs[i], angle_dims=(1,))
        np.testing.assert_allclose(pred.S_zz[i], one.S_zz, rtol=1e-13, atol=1e-15)
    means = _b(MEAN, (2, 3)) + np.arange(6.0).reshape(2, 3, 1)
    pred2 = srckf_measurement(h, means, _b(S, (2, 3)), S_R, angle_dims=(1,))
    assert pred2.z_hat.shape == (2, 3, 2) and pred2.S_zz.shape == (2, 3, 2, 2)
    np.testing.assert_allclose(pred2.z_hat[1, 2], srckf_measurement(h, means[1, 2], S, S_R, (1,)).z_hat)


def test_srckf_measurement_model_errors_are_named():
    with pytest.raises(ValueError, match=r"^h failed on points of shape \(4, 2\): "):
        srckf_measurement(lambda X: np.full(X.shape, "a"), MEAN, S, S_R)
    with pytest.raises(ValueError, match=r"^h returned NaN or inf$"):
        srckf_measurement(lambda X: np.where(X > 10.5, np.nan, X), MEAN, S, S_R)


def test_srckf_update_messages_name_the_argument():
    with pytest.raises(ValueError, match=r"^mean holds NaN or inf$"):
        srckf_update(**_srckf_args(mean=np.array([np.nan, 2.0])))
    with pytest.raises(ValueError, match=r"^angle_dims=\(2,\) holds an index outside"):
        srckf_update(**_srckf_args(), angle_dims=(2,))
    with pytest.raises(ValueError, match=r"^state_angle_dims=\(5,\) holds an index outside"):
        srckf_update(**_srckf_args(), state_angle_dims=(5,))


@pytest.mark.parametrize("name, value, message", [
    ("P_xz", np.full((2, 2), np.nan), r"^P_xz holds NaN or inf$"),
    ("P_xz", np.zeros(2), r"^P_xz must have at least 2 axes"),
    ("X_dev", np.zeros(2), r"^X_dev must have at least 2 axes"),
    ("Z_dev", np.zeros(2), r"^Z_dev must have at least 2 axes"),
    ("S_zz", np.eye(3), r"^S_zz must have shape \(\.\.\., 2, 2\)"),
    ("S_R", np.eye(3), r"^S_R must have shape \(\.\.\., 2, 2\)"),
    ("mean", np.array([np.inf, 0.0]), r"^mean holds NaN or inf$"),
])
def test_sqrt_kalman_update_messages_name_the_argument(name, value, message):
    with pytest.raises(ValueError, match=message):
        sqrt_kalman_update(**_sqrt_args(**{name: value}))


# every argument batched (4,) but one (3,): the z-group check names z, the deviation check X_dev
@pytest.mark.parametrize("odd, message", [
    ("z", "^z: batch shapes"), ("z_hat", "^z: batch shapes"), ("mean", "^z: batch shapes"),
    ("S_zz", "^z: batch shapes"), ("P_xz", "^z: batch shapes"),
    ("X_dev", "^X_dev: batch shapes"), ("Z_dev", "^X_dev: batch shapes"), ("S_R", "^X_dev: batch shapes"),
])
def test_sqrt_kalman_update_names_the_mismatched_batch(odd, message):
    args = _sqrt_args((4,))
    args[odd] = args[odd][:3]
    with pytest.raises(ValueError, match=message):
        sqrt_kalman_update(**args)


@pytest.mark.parametrize("odd", ["P_xz", "S_zz"])
def test_the_deviation_batch_check_includes_p_xz_and_s_zz(odd):
    """P_xz or S_zz batched (3,) against an X_dev batched (4,), all else unbatched."""
    args = _sqrt_args()
    args[odd] = _b(args[odd], (3,))
    args["X_dev"] = _b(args["X_dev"], (4,))
    with pytest.raises(ValueError, match="^X_dev: batch shapes"):
        sqrt_kalman_update(**args)


def test_sqrt_kalman_update_with_two_batch_axes_matches_the_unbatched_update():
    one = sqrt_kalman_update(**_sqrt_args())
    many = sqrt_kalman_update(**_sqrt_args((2, 3)))
    for a, b in zip(one, many):
        assert b.shape == (2, 3) + a.shape
        np.testing.assert_allclose(b, np.broadcast_to(a, b.shape), rtol=1e-13, atol=1e-15)


def test_sqrt_kalman_update_equals_srckf_update_from_the_same_deviations():
    args = _srckf_args()
    X_dev = np.concatenate([S, -S], axis=-1) / np.sqrt(2.0)
    a = srckf_update(**args, angle_dims=(1,), state_angle_dims=(1,))
    b = sqrt_kalman_update(args["mean"], args["z"], args["z_hat"], args["S_zz"], args["P_xz"], S_R, X_dev,
                           args["Z_dev"], angle_dims=(1,), state_angle_dims=(1,))
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, rtol=1e-14, atol=1e-15)


# --- ekf_measurement / ekf_update --------------------------------------------------------------

@pytest.mark.parametrize("name, value, message", [
    ("mean", np.array([np.nan, 2.0]), r"^mean holds NaN or inf$"),
    ("S", np.eye(3), r"^S must have shape \(\.\.\., 2, 2\), got \(3, 3\)$"),
    ("S", np.array([[0.5, 0.1], [0.0, 0.4]]), r"^S must be lower-triangular"),
    ("S_R", np.eye(3), r"^S_R must have shape \(\.\.\., 2, 2\), got \(3, 3\)$"),
    ("S_R", np.diag([0.3, 0.0]), r"^S_R must have a positive diagonal"),
    ("S_R", np.array([[0.3, 0.1], [0.0, 0.2]]), r"^S_R must be lower-triangular"),
    ("angle_dims", (2,), r"^angle_dims=\(2,\) holds an index outside"),
])
def test_ekf_measurement_rejects(name, value, message):
    args = dict(h=h, jacobian=jac, mean=MEAN, S=S, S_R=S_R, angle_dims=(1,))
    args[name] = value
    with pytest.raises(ValueError, match=message):
        ekf_measurement(**args)


def test_ekf_measurement_model_errors_are_named():
    with pytest.raises(ValueError, match=r"^h failed on a state of shape \(2,\): "):
        ekf_measurement(lambda x: np.full(x.shape, "a"), jac, MEAN, S, S_R)
    with pytest.raises(ValueError, match=r"^jacobian failed on a state of shape \(2,\): "):
        ekf_measurement(h, lambda x: [["a", "b"], ["c", "d"]], MEAN, S, S_R)
    with pytest.raises(ValueError, match=r"^h must return at least 1 axes, got shape \(\)$"):
        ekf_measurement(lambda x: 1.0, jac, MEAN, S, S_R)
    with pytest.raises(ValueError, match=r"^h returned NaN or inf$"):
        ekf_measurement(lambda x: np.full(2, np.nan), jac, MEAN, S, S_R)


def test_ekf_measurement_names_s_on_a_state_batch_mismatch():
    with pytest.raises(ValueError, match=r"^S: batch shapes"):
        ekf_measurement(h, jac, _b(MEAN, (4,)), _b(S, (3,)), S_R)


def _poses(k):
    return _b(POSE, (k,)) + np.array([0.1, 0.0, 0.0]) * np.arange(k)[:, None]


@pytest.mark.parametrize("case", ["z_hat", "H", "S", "all"])
def test_ekf_measurement_names_s_r_when_any_batch_disagrees_with_it(case):
    """One of h's output, the Jacobian or S batched (3,) (or all of them), S_R batched (4,)."""
    hh, jj, SS = h, jac, S
    if case in ("z_hat", "all"):
        hh = lambda x: range_bearing(_poses(3), x)  # noqa: E731
    if case in ("H", "all"):
        jj = lambda x: range_bearing_jacobians(_poses(3), x)[0]  # noqa: E731
    if case in ("S", "all"):
        SS = _b(S, (3,))
    with pytest.raises(ValueError, match=r"^S_R: batch shapes"):
        ekf_measurement(hh, jj, MEAN, SS, _b(S_R, (4,)))


def test_ekf_measurement_with_two_batch_axes_matches_the_unbatched_one():
    means = _b(MEAN, (2, 3)) + np.arange(6.0).reshape(2, 3, 1)
    pred = ekf_measurement(h, jac, means, _b(S, (2, 3)), S_R, angle_dims=(1,))
    assert pred.z_hat.shape == (2, 3, 2) and pred.S_zz.shape == (2, 3, 2, 2) and pred.P_xz.shape == (2, 3, 2, 2)
    one = ekf_measurement(h, jac, means[1, 2], S, S_R, angle_dims=(1,))
    for a, b in zip(pred, one):
        np.testing.assert_allclose(a[1, 2], b, rtol=1e-14, atol=1e-15)


def test_ekf_measurement_wraps_the_predicted_bearing():
    """z_hat's angle_dims are wrapped to [-pi, pi) even when h does not wrap them."""
    pred = ekf_measurement(lambda x: np.array([x[0], x[1] + 3.0]), lambda x: np.eye(2), np.array([1.0, 0.5]),
                           S, S_R, angle_dims=(1,))
    np.testing.assert_allclose(pred.z_hat, [1.0, 3.5 - 2 * np.pi], rtol=0, atol=1e-15)
    raw = ekf_measurement(lambda x: np.array([x[0], x[1] + 3.0]), lambda x: np.eye(2), np.array([1.0, 0.5]),
                          S, S_R)
    np.testing.assert_allclose(raw.z_hat, [1.0, 3.5], rtol=0, atol=1e-15)


@pytest.mark.parametrize("name, value, message", [
    ("mean", np.array([np.nan, 2.0]), r"^mean holds NaN or inf$"),
    ("S", np.eye(3), r"^S must have shape \(\.\.\., 2, 2\), got \(3, 3\)$"),
    ("S", np.array([[-0.5, 0.0], [0.1, 0.4]]), r"^S must have a non-negative diagonal$"),
])
def test_ekf_update_rejects(name, value, message):
    with pytest.raises(ValueError, match=message):
        ekf_update(**_ekf_args(**{name: value}), angle_dims=(1,))


# --- range_bearing -----------------------------------------------------------------------------

def test_range_bearing_messages():
    with pytest.raises(ValueError, match=r"^landmark must have shape \(\.\.\., 2\), got \(3,\)$"):
        range_bearing(POSE, np.zeros(3))
    with pytest.raises(ValueError, match=r"^landmark must have shape \(\.\.\., 2\)"):
        range_bearing_jacobians(POSE, np.zeros((4, 1)))
    with pytest.raises(ValueError, match=r"^landmark coincides with pose: the range-bearing Jacobian is "
                                         r"undefined at range 0$"):
        range_bearing_jacobians(POSE, POSE[:2])


def test_range_bearing_with_two_batch_axes_and_jacobian_shapes():
    rng = np.random.default_rng(3)
    poses = rng.normal(size=(2, 3, 3))
    lms = rng.normal(size=(2, 3, 2)) + 5.0
    z = range_bearing(poses, lms)
    J_l, J_p = range_bearing_jacobians(poses, lms)
    assert z.shape == (2, 3, 2) and J_l.shape == (2, 3, 2, 2) and J_p.shape == (2, 3, 2, 3)
    np.testing.assert_allclose(z[1, 2], range_bearing(poses[1, 2], lms[1, 2]), rtol=0, atol=0)
    J_l1, J_p1 = range_bearing_jacobians(POSE, np.array([3.0, 4.0]))
    np.testing.assert_allclose(J_p1, [[-0.6, -0.8, 0.0], [0.16, -0.12, -1.0]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(J_l1, [[0.6, 0.8], [-0.16, 0.12]], rtol=0, atol=1e-15)
