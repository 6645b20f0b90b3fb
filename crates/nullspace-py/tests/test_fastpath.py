"""Session 6: the per-call input path (a contiguous float64 array is read from its fields,
anything else converted) and the batch thread pools (kept per count, one thread on the
caller)."""

import numpy as np
import pytest

import nullspace as ns


def state(model):
    rng = np.random.default_rng(3)
    return rng.uniform(-1, 1, model.nq), rng.uniform(-1, 1, model.nv), rng.uniform(-1, 1, model.nv)


def test_inputs_that_are_not_native_contiguous_float64_are_converted(ur5):
    data = ur5.data()
    q, v, a = state(ur5)
    ref = ns.rnea(ur5, data, q, v, a)
    big_endian = q.astype(">f8")
    assert big_endian.dtype.byteorder == ">"
    raw = np.zeros(6 * 8 + 1, dtype=np.uint8)
    unaligned = raw[1:].view(np.float64)  # a float64 view at an odd address
    unaligned[:] = q
    assert not unaligned.flags.aligned
    read_only = q.copy()
    read_only.flags.writeable = False

    class Sub(np.ndarray):
        pass

    for qq in (big_endian, unaligned, read_only, q.view(Sub)):
        np.testing.assert_array_equal(ns.rnea(ur5, data, qq, v, a), ref)
    np.testing.assert_allclose(ns.rnea(ur5, data, q.astype(np.float32), v, a), ref, rtol=1e-5, atol=1e-5)
    # the caller's arrays are never written
    before = q.copy()
    ns.aba(ur5, data, q, v, a)
    np.testing.assert_array_equal(q, before)


def test_wrong_shapes_and_types_name_the_argument(ur5):
    data = ur5.data()
    q, v, a = state(ur5)
    with pytest.raises(ns.ArgumentError, match=r"^a: expected a 1-D array, got shape \(2, 3\)$"):
        ns.rnea(ur5, data, q, v, a.reshape(2, 3))
    with pytest.raises(ns.ArgumentError, match=r"^v: expected a 1-D array, got shape \(\)$"):
        ns.rnea(ur5, data, q, np.float64(1.0), a)
    with pytest.raises(ns.ArgumentError, match=r"^q: expected an array of numbers, got str"):
        ns.crba(ur5, data, "abc")
    with pytest.raises(ns.ArgumentError, match=r"^tau: expected length 6, got 5$"):
        ns.aba(ur5, data, q, v, a[:5])
    with pytest.raises(ns.ArgumentError, match=r"^q: expected length 6, got 0$"):
        ns.gravity(ur5, data, np.zeros(0))


def test_the_probes_read_the_arguments_as_rnea_does(ur5):
    data = ur5.data()
    q, v, a = state(ur5)
    assert ns._native._probe_parse(ur5, data, q, v, a) is None
    out = ns._native._probe_output(ur5, data, q, v, a)
    np.testing.assert_array_equal(out, v)
    assert out is not v and out.dtype == np.float64
    with pytest.raises(ns.ArgumentError, match=r"^a: expected a 1-D array"):
        ns._native._probe_parse(ur5, data, q, v, np.zeros((2, 3)))


def test_kept_pools_give_the_same_rows_call_after_call(panda):
    rng = np.random.default_rng(5)
    n = 257  # more than one chunk
    q, v, a = (rng.uniform(-1, 1, (n, panda.nv)) for _ in range(3))
    ref = ns.rnea_batch(panda, q, v, a, threads=1)
    for t in (2, 3, 2, 3, None, 1):
        np.testing.assert_array_equal(ns.rnea_batch(panda, q, v, a, threads=t), ref)
        np.testing.assert_array_equal(ns.crba_batch(panda, q[:5], threads=t), ns.crba_batch(panda, q[:5]))
    bad = q.copy()
    bad[200, 1] = np.nan
    for t in (1, 3):
        with pytest.raises(ns.ArgumentError, match=r"^q \(state 200\)\[1\] is not finite \(NaN\)$"):
            ns.rnea_batch(panda, bad, v, a, threads=t)


def test_a_data_of_another_model_says_how_to_make_one_in_python(panda, ur5):
    with pytest.raises(ns.ArgumentError, match=r"this workspace was made for another model .*: make one with model\.data\(\)$"):
        ns.rnea(panda, ur5.data(), np.zeros(7), np.zeros(7), np.zeros(7))
