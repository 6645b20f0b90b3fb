"""The output arrays of the per-call kernels are pooled in `Data` (crates/nullspace-py/src/
outputs.rs): an array is handed out again only when no Python object refers to it. These
tests hold results in every way Python can (variables, views, memoryviews, weak
references, changed shapes, dtypes and flags) and check that no held result ever changes,
and that every result is the kernel's value for its own state."""

import gc
import weakref

import numpy as np
import pytest

import nullspace as ns

RNG = np.random.default_rng(7)


def states(model, n):
    return [
        (RNG.uniform(-1.5, 1.5, model.nq), RNG.uniform(-1, 1, model.nv), RNG.uniform(-1, 1, model.nv))
        for _ in range(n)
    ]


CALLS = {
    "rnea": lambda m, d, q, v, a: ns.rnea(m, d, q, v, a),
    "aba": lambda m, d, q, v, a: ns.aba(m, d, q, v, a),
    "nle": lambda m, d, q, v, a: ns.nle(m, d, q, v),
    "gravity": lambda m, d, q, v, a: ns.gravity(m, d, q),
    "crba": lambda m, d, q, v, a: ns.crba(m, d, q),
    "minverse": lambda m, d, q, v, a: ns.minverse(m, d, q),
    "coriolis_matrix": lambda m, d, q, v, a: ns.coriolis_matrix(m, d, q, v),
    "frame_jacobian": lambda m, d, q, v, a: ns.frame_jacobian(m, d, q, "panda_hand"),
}


def expected(panda, name, state):
    """The result on a fresh Data (a fresh pool), copied."""
    return np.array(CALLS[name](panda, panda.data(), *state))


@pytest.mark.parametrize("name", sorted(CALLS))
def test_held_results_never_change(panda, name):
    data, xs = panda.data(), states(panda, 6)
    call = CALLS[name]
    held = [call(panda, data, *s) for s in xs]  # every result held: no slot is ever free
    for _ in range(3):
        call(panda, data, *xs[0])  # dropped at once: its slot is reused next call
    for r, s in zip(held, xs):
        np.testing.assert_array_equal(r, expected(panda, name, s))
    assert len({id(r) for r in held}) == len(held)


@pytest.mark.parametrize("name", sorted(CALLS))
def test_loops_give_each_state_its_result(panda, name):
    data, xs = panda.data(), states(panda, 8)
    call = CALLS[name]
    out = None
    for s in xs:  # the `tau = f(...)` loop: the previous result is held during the call
        prev, out = out, call(panda, data, *s)
        np.testing.assert_array_equal(out, expected(panda, name, s))
        if prev is not None:
            assert prev is not out
    for s in xs:  # the dropped-result loop
        np.testing.assert_array_equal(call(panda, data, *s), expected(panda, name, s))


def test_results_are_plain_writeable_arrays(panda):
    data, (s,) = panda.data(), states(panda, 1)
    tau, b, j = ns.rnea(panda, data, *s), ns.crba(panda, data, s[0]), ns.frame_jacobian(panda, data, s[0], "panda_hand")
    for x, shape in ((tau, (7,)), (b, (7, 7)), (j, (6, 7))):
        assert type(x) is np.ndarray and x.dtype == np.float64 and x.shape == shape
        assert x.flags.writeable and x.flags.owndata and x.base is None
    assert b.flags.f_contiguous and j.flags.f_contiguous


def test_views_memoryviews_and_weakrefs_keep_their_array(panda):
    data, xs = panda.data(), states(panda, 5)
    view = ns.rnea(panda, data, *xs[0])[2:5]  # the array lives on as the view's base
    mem = memoryview(ns.rnea(panda, data, *xs[1]))
    w = ns.rnea(panda, data, *xs[2])
    ref = weakref.ref(w)
    del w  # alive in the pool only, but a weak reference can still reach it
    gc.collect()
    for s in xs:
        ns.rnea(panda, data, *s)
        ns.rnea(panda, data, *s)
    np.testing.assert_array_equal(view, expected(panda, "rnea", xs[0])[2:5])
    np.testing.assert_array_equal(np.asarray(mem), expected(panda, "rnea", xs[1]))
    if ref() is not None:
        np.testing.assert_array_equal(ref(), expected(panda, "rnea", xs[2]))


def test_changed_arrays_are_not_reused(panda):
    data, xs = panda.data(), states(panda, 4)
    t = ns.rnea(panda, data, *xs[0])
    t.shape = (7, 1)
    del t
    b = ns.crba(panda, data, xs[0][0])
    b.dtype = np.int64
    del b
    j = ns.frame_jacobian(panda, data, xs[0][0], "panda_hand")
    j.flags.writeable = False
    del j
    for s in xs:
        for name in ("rnea", "crba", "frame_jacobian"):
            r = CALLS[name](panda, data, *s)
            assert r.dtype == np.float64 and r.flags.writeable
            np.testing.assert_array_equal(r, expected(panda, name, s))


def test_fast_entries_and_pyo3_functions_agree(panda):
    """rnea, crba and frame_jacobian take positional calls of the exact types directly
    (src/fastcall.rs) and hand every other call to the pyo3 function: same values, same
    errors either way."""
    data, (s,) = panda.data(), states(panda, 1)
    q, v, a = s
    tau = ns.rnea(panda, data, q, v, a)
    np.testing.assert_array_equal(ns.rnea(panda, data, q, v, a=a), tau)
    np.testing.assert_array_equal(ns.rnea(model=panda, data=data, q=q, v=v, a=a), tau)
    np.testing.assert_array_equal(ns.rnea(panda, data, list(q), v, a), tau)
    b = ns.crba(panda, data, q)
    np.testing.assert_array_equal(ns.crba(panda, data, q=q), b)
    np.testing.assert_array_equal(ns.crba(panda, data, list(q)), b)
    for ref in ("local", "world", "local_world_aligned", "LOCAL"):
        j = ns.frame_jacobian(panda, data, q, "panda_hand", ref)
        np.testing.assert_array_equal(ns.frame_jacobian(panda, data, q, "panda_hand", reference=ref), j)
        fid = panda.frame_id("panda_hand")
        np.testing.assert_array_equal(ns.frame_jacobian(panda, data, list(q), fid, ref), j)
    np.testing.assert_array_equal(
        ns.frame_jacobian(panda, data, q, "panda_hand"), ns.frame_jacobian(panda, data, q, "panda_hand", "local")
    )
    for call in (
        lambda: ns.rnea(panda, data, q, v),
        lambda: ns.rnea(panda, data, q, v, a, a),
        lambda: ns.rnea(data, data, q, v, a),
        lambda: ns.rnea(panda, panda, q, v, a),
        lambda: ns.crba(panda, data, q, nope=1),
        lambda: ns.frame_jacobian(panda, data, q, "panda_hand", 3),
        lambda: ns.frame_jacobian(panda, data, q, "panda_hand", "local", 1),
    ):
        with pytest.raises(TypeError):
            call()
    with pytest.raises(ns.ArgumentError, match="expected length"):
        ns.rnea(panda, data, q[:3], v, a)
    with pytest.raises(ns.ArgumentError, match="unknown frame"):
        ns.frame_jacobian(panda, data, q, "nope")
    with pytest.raises(ns.ArgumentError, match="reference 'up'"):
        ns.frame_jacobian(panda, data, q, "panda_hand", "up")
    for f in (ns.rnea, ns.crba, ns.frame_jacobian):
        assert f.__doc__ and f.__text_signature__.startswith("(model, data, q")
        assert f.__module__ == "nullspace._native"


def test_a_result_passed_back_as_an_input_is_not_overwritten(panda):
    """A pooled array given as an argument is referenced by the call itself, so the call
    writes its result elsewhere (panda: nq = nv, so a torque fits as a configuration)."""
    data, (s,) = panda.data(), states(panda, 1)
    q, v, a = s
    g = ns.gravity(panda, data, q)
    g_copy = g.copy()
    want = expected(panda, "rnea", (g_copy, v, a))
    del g
    np.testing.assert_array_equal(ns.rnea(panda, data, ns.gravity(panda, data, q), v, a), want)
    tau = ns.rnea(panda, data, q, v, a)
    np.testing.assert_array_equal(ns.rnea(panda, data, tau, tau, tau), expected(panda, "rnea", (tau.copy(),) * 3))
