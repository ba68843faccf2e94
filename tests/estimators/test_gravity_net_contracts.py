"""GravityNet helpers' contracts: batched shapes, dtypes, exact error messages, checkpoint safety.

References are computed here: per-element loops for the batched rejection scores, the state_dict's
byte count for ``weight_bytes``, hand-made files for the checkpoint loader.
"""

from __future__ import annotations

import hashlib
import re

import numpy as np
import pytest
import torch

from navzoo.estimators.attitude.gravity_net import (
    GravityNet,
    calibrate_covariance_scale,
    images_to_tensor,
    load_checkpoint,
    predict,
    reject,
    rejection_score,
    rejection_score_cov,
    save_checkpoint,
)

pytestmark = pytest.mark.usefixtures("one_torch_thread")  # tests/estimators/conftest.py


def exact(message):
    return "^" + re.escape(message) + "$"


@pytest.fixture(scope="module")
def small():
    torch.manual_seed(0)
    return GravityNet(image_size=16, head="mle", width=2, hidden=8)


def random_tril(shape, seed=0):
    rng = np.random.default_rng(seed)
    L = np.tril(rng.normal(size=(*shape, 3, 3)))
    idx = np.arange(3)
    L[..., idx, idx] = np.abs(L[..., idx, idx]) + 0.1
    return L


def test_rejection_scores_of_batches_and_single_matrices():
    L = random_tril((2, 4))
    S = L @ np.swapaxes(L, -1, -2)
    per = np.array([[np.sqrt(S[i, j, 0, 0] * S[i, j, 1, 1] * S[i, j, 2, 2]) for j in range(4)] for i in range(2)])
    np.testing.assert_allclose(rejection_score(L), per, rtol=1e-12)
    np.testing.assert_allclose(rejection_score(torch.as_tensor(L)).numpy(), per, rtol=1e-12)
    np.testing.assert_allclose(rejection_score_cov(S), per, rtol=1e-12)
    assert rejection_score(L[1, 2]) == pytest.approx(per[1, 2], rel=1e-12)  # a single (3, 3) factor
    assert rejection_score_cov(S[0, 3]) == pytest.approx(per[0, 3], rel=1e-12)
    np.testing.assert_array_equal(reject(L, threshold=float(np.median(per))), per > np.median(per))
    np.testing.assert_array_equal(reject(cov=S, threshold=float(np.median(per))), per > np.median(per))


def test_rejection_scores_of_float32_arrays_are_float64():
    L = random_tril((5,), seed=1)
    S = L @ np.swapaxes(L, -1, -2)
    a, b = rejection_score(L.astype(np.float32)), rejection_score_cov(S.astype(np.float32))
    assert a.dtype == np.float64 and b.dtype == np.float64
    np.testing.assert_array_equal(a, rejection_score(L.astype(np.float32).astype(np.float64)))
    np.testing.assert_array_equal(b, rejection_score_cov(S.astype(np.float32).astype(np.float64)))


@pytest.mark.parametrize("shape", [(4, 3, 2), (3,), (2, 3, 4)])
def test_rejection_score_of_a_wrong_shape_raises_naming_it(shape):
    with pytest.raises(ValueError, match=exact(f"L must have shape (..., 3, 3), got {shape}")):
        rejection_score(np.ones(shape))
    with pytest.raises(ValueError, match=exact(f"L must have shape (..., 3, 3), got {shape}")):
        rejection_score(torch.ones(shape))
    if len(shape) > 1:
        with pytest.raises(ValueError, match=exact(f"cov must have shape (..., 3, 3), got {shape}")):
            rejection_score_cov(np.ones(shape))


def test_reject_needs_exactly_one_input():
    for kwargs in ({}, {"L": np.eye(3), "cov": np.eye(3)}):
        with pytest.raises(ValueError, match=exact("reject needs exactly one of L or cov")):
            reject(**kwargs)


def test_weight_bytes_is_the_size_of_the_state_dict(small):
    assert small.weight_bytes() == sum(t.numel() * t.element_size() for t in small.state_dict().values())
    assert small.weight_bytes() > 4 * small.num_parameters()  # float32 weights plus BatchNorm statistics


def test_images_to_tensor_takes_a_single_normalised_tensor(small):
    x = torch.rand(3, 16, 16) * 2 - 1
    out = images_to_tensor(x, (16, 16))
    assert out.shape == (1, 3, 16, 16) and torch.equal(out[0], x)
    g1, c1 = predict(small, x)
    g2, c2 = predict(small, x[None])
    np.testing.assert_array_equal(g1, g2)
    np.testing.assert_array_equal(c1, c2)


@pytest.mark.parametrize("shape", [(1, 4, 16, 16), (1, 3, 3, 16, 16), (3, 16)])
def test_images_to_tensor_rejects_tensors_of_other_shapes(shape):
    with pytest.raises(ValueError, match="expected a float tensor N x 3 x H x W normalised with mean = std = 0.5"):
        images_to_tensor(torch.zeros(shape))


def test_calibration_of_exact_predictions_is_zero():
    mu = np.array([[0.0, 0.0, -1.0], [0.6, 0.0, -0.8]])
    cov = np.broadcast_to(1e-4 * np.eye(3), (2, 3, 3))
    for method in ("tangent", "full"):
        assert calibrate_covariance_scale(mu, cov, mu, method=method) == 0.0


@pytest.mark.parametrize("axis", [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 1.0],
                                  [0.9, 0.0, np.sqrt(1 - 0.81)], [-1.0, 0.0, 0.0]])
def test_tangent_calibration_is_finite_for_every_mean_direction(axis):
    # the tangent plane of any unit mean (the axes and the diagonals included) gives s = 1 for a
    # residual that is exactly one standard deviation along a tangent direction, 2-dof NIS = 2 * s
    mu = np.asarray(axis, float)[None] / np.linalg.norm(axis)
    t = np.cross(mu[0], [0.3, -0.5, 0.8])
    t /= np.linalg.norm(t)
    cov = (0.01**2 * np.eye(3))[None]
    target = mu + 0.01 * np.sqrt(2.0) * t
    assert calibrate_covariance_scale(mu, cov, target) == pytest.approx(1.0, rel=1e-9)


@pytest.mark.parametrize(
    ("shapes", "got"),
    [(((5, 4), (5, 4, 3), (5, 4)), "(5, 4), (5, 4), (5, 4, 3)"),
     (((5, 3, 1), (5, 3, 1, 3), (5, 3, 1)), "(5, 3, 1), (5, 3, 1), (5, 3, 1, 3)"),
     (((5, 3), (5, 3, 3), (4, 3)), "(5, 3), (4, 3), (5, 3, 3)")],
)
def test_calibration_shape_errors_name_the_shapes(shapes, got):
    mu, cov, target = (np.ones(s) for s in shapes)
    with pytest.raises(ValueError, match=exact(f"expected mu, target (N, 3) and cov (N, 3, 3), got {got}")):
        calibrate_covariance_scale(mu, cov, target)


def test_calibration_needs_samples_and_finite_positive_definite_inputs():
    with pytest.raises(ValueError, match=exact("calibrate_covariance_scale needs at least one sample")):
        calibrate_covariance_scale(np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros((0, 3)))
    mu, cov = np.array([[0.0, 0.0, -1.0]]), 1e-4 * np.eye(3)[None]
    target = np.array([[0.5, 0.0, -np.sqrt(0.75)]])
    for bad in range(3):
        args = [mu.copy(), cov.copy(), target.copy()]
        args[bad][0, 0] = np.nan
        with pytest.raises(ValueError, match=exact("calibrate_covariance_scale got non-finite inputs")):
            calibrate_covariance_scale(*args)
    for method in ("tangent", "full"):
        with pytest.raises(ValueError, match=exact("a covariance is not positive definite (negative normalised "
                                                   "innovation)")):
            calibrate_covariance_scale(mu, -np.eye(3)[None], target, method=method)


def test_checkpoint_extra_is_checked_recursively_with_the_path_of_the_bad_value(tmp_path, small):
    tail = ("only None/bool/int/float/str/tensor/list/dict load with torch.load(weights_only=True) (convert numpy "
            "values with .tolist())")
    cases = [({"a": [1, np.zeros(2)]}, "extra['a'][1] holds a ndarray; "),
             ({"a": {"b": (2.0, {"c": np.float32(1)})}}, "extra['a']['b'][1]['c'] holds a float32; "),
             ({"a": {"b": object()}}, "extra['a']['b'] holds a object; ")]
    for extra, head in cases:
        with pytest.raises(ValueError, match=exact(head + tail)):
            save_checkpoint(tmp_path / "x.pt", small, extra=extra)
    with pytest.raises(ValueError, match=exact("extra keys must be str, got 1")):
        save_checkpoint(tmp_path / "x.pt", small, extra={1: 2})
    with pytest.raises(ValueError, match=exact("extra['a'] keys must be str, got (1, 2)")):
        save_checkpoint(tmp_path / "x.pt", small, extra={"a": {(1, 2): 3}})
    with pytest.raises(ValueError, match=exact("save_checkpoint needs a GravityNet, got Linear")):
        save_checkpoint(tmp_path / "x.pt", torch.nn.Linear(2, 2))
    with pytest.raises(ValueError, match=exact("extra must be a dict, got list")):
        save_checkpoint(tmp_path / "x.pt", small, extra=[1])
    assert not (tmp_path / "x.pt").exists()


def test_checkpoint_has_a_sha256_sidecar_and_a_tampered_file_is_refused(tmp_path, small):
    path = tmp_path / "g.pt"
    save_checkpoint(path, small, extra={"cov_scale": 2.0})
    side = tmp_path / "g.pt.sha256"
    assert side.read_text().split()[0] == hashlib.sha256(path.read_bytes()).hexdigest()
    data = bytearray(path.read_bytes())
    data[-10] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(ValueError, match=re.escape(str(path))):
        load_checkpoint(path)


def test_load_checkpoint_errors_name_the_file(tmp_path, small):
    missing = tmp_path / "missing.pt"
    with pytest.raises(FileNotFoundError, match=exact(f"gravity-net checkpoint not found: {missing}")):
        load_checkpoint(missing)
    junk = tmp_path / "junk.pt"
    junk.write_bytes(b"not a torch file at all" * 8)
    with pytest.raises(ValueError) as err:
        load_checkpoint(junk)
    msg = str(err.value)
    assert msg.startswith(f"cannot read gravity-net checkpoint {junk} (corrupt, truncated or not a torch file): ")
    assert re.search(r"not a torch file\): [A-Z][A-Za-z]*(Error|Exception): ", msg) and "NoneType" not in msg
    good = {"format": "navzoo.gravity_net", "version": 1, "config": dict(small.config),
            "state_dict": small.state_dict(), "extra": {"k": 1}}
    for version in (2, "1"):
        path = tmp_path / f"v{version}.pt"
        torch.save({**good, "version": version}, path)
        with pytest.raises(ValueError, match=exact(f"{path}: unsupported gravity-net checkpoint version {version!r}")):
            load_checkpoint(path)
    extra_key = tmp_path / "extra_key.pt"
    torch.save({**good, "state_dict": {**small.state_dict(), "bogus": torch.zeros(1)}}, extra_key)
    with pytest.raises(ValueError, match="^" + re.escape(f"gravity-net checkpoint {extra_key} is inconsistent "
                                                         "(config/state_dict): ")):
        load_checkpoint(extra_key)
    pickled = tmp_path / "pickled.pt"
    torch.save({**good, "extra": {"k": np.zeros(2)}}, pickled)  # a numpy array needs full unpickling
    with pytest.raises(ValueError, match="^" + re.escape(f"cannot read gravity-net checkpoint {pickled}")):
        load_checkpoint(pickled)


def test_load_checkpoint_without_extra_and_with_a_map_location(tmp_path, small):
    path = tmp_path / "no_extra.pt"
    torch.save({"format": "navzoo.gravity_net", "version": 1, "config": dict(small.config),
                "state_dict": small.state_dict()}, path)
    calls = []

    def on_cpu(storage, location):
        calls.append(location)
        return storage

    model, extra = load_checkpoint(path, map_location=on_cpu)
    assert extra == {} and calls and set(calls) == {"cpu"}
    assert not model.training
    for a, b in zip(model.state_dict().values(), small.state_dict().values()):
        assert torch.equal(a, b)


def test_load_checkpoint_asks_torch_for_weights_only(tmp_path, small, monkeypatch):
    # the safe-loading contract (issue 55): torch.load(weights_only=True) whatever torch's own default is
    path = tmp_path / "g.pt"
    save_checkpoint(path, small)
    seen = []
    real = torch.load

    def spy(*args, **kwargs):
        seen.append(kwargs.get("weights_only"))
        return real(*args, **kwargs)

    monkeypatch.setattr(torch, "load", spy)
    load_checkpoint(path)
    assert seen == [True]
