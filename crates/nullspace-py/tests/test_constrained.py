"""The exam's exercise 2 from Python: the RP arm with its end-effector on the line x = k.
A, Ȧ, Ȧq̇, A B⁻¹Aᵀ, A_B#, N, q̈ and λ (B q̈ + c = u + Aᵀλ) are compared with the reference of
crates/nullspace/tests/data/seed_ex2_rp_constrained.json (60-digit arithmetic; the Rust
tests tests/constraints.rs::exam_end_effector_on_x_equals_k and tests/dynamics.rs check the
library against the same file), for every state of its three parameter sets."""

import numpy as np
import pytest

import nullspace as ns
from _fixtures import fixture


def on_line(k):
    return ns.Constraint.point_coordinate("x_k", "ee", "x", k)


def model_with(params):
    names = ["I1", "I2", "m2", "d", "k"]
    sc = ns.Scenario.builtin("ex2", params=[(n, params[n]) for n in names])
    return sc.model


@pytest.mark.parametrize("index", [0, 1, 2])
def test_exam_constrained_dynamics_match_the_reference(index):
    pset = fixture("seed_ex2_rp_constrained.json")["parameter_sets"][index]
    params = pset["params"]
    model = model_with(params)
    for constraint in [on_line(params["k"]), ns.Constraint.formula("x_k", "q2*cos(q1) - k")]:
        cs = ns.ConstraintSet(model, [constraint])
        for s in pset["states"]:
            q, v, u = s["q"], s["qdot"], s["u"]
            for method in ["kkt", "projection"]:
                r = ns.constrained_dynamics(cs, q, v, u, method=method)
                what = (s["id"], method)
                assert np.allclose(r.B, s["B"], atol=1e-12), what
                assert np.allclose(r.c, s["c"], atol=1e-12), what
                assert np.allclose(r.A, s["A"], atol=1e-12), what
                assert np.allclose(r.Adot, s["Adot"], atol=1e-12), what
                assert np.allclose(r.adot_qdot, [s["Adot_qdot"]], atol=1e-12), what
                assert np.allclose(r.S, [[s["A_Binv_AT"]]], atol=1e-12), what
                assert np.allclose(r.A_B_pinv, s["A_B_pinv"], atol=1e-11), what
                assert np.allclose(r.N, s["projection"], atol=1e-11), what
                assert np.allclose(r.qdd, s["qdd"], atol=1e-10), what
                assert np.allclose(r.lam, [s["lambda"]], atol=1e-10), what
                # the sign of λ: B q̈ + c = u + Aᵀλ
                assert np.allclose(r.B @ r.qdd + r.nle, np.asarray(u) + r.A.T @ r.lam, atol=1e-10)


def test_constraint_set_evaluate_and_labels():
    model = ns.Model.builtin("rp-line")
    cs = ns.ConstraintSet(model, [on_line(0.8)])
    assert cs.dim == 1 and len(cs.row_labels) == 1
    out = cs.evaluate([0.3, 1.0], [0.2, 0.1])
    # h = q2 cos q1 − k, A = [−q2 s1, c1]
    assert np.isclose(out["h"][0], np.cos(0.3) - 0.8)
    assert np.allclose(out["A"], [[-np.sin(0.3), np.cos(0.3)]])
    assert np.isclose(out["adot_qdot"][0], out["Adot"][0] @ np.array([0.2, 0.1]))


def test_constraint_errors_name_the_problem():
    model = ns.Model.builtin("rp-line")
    with pytest.raises(ns.ArgumentError, match="nope"):
        ns.ConstraintSet(model, [ns.Constraint.point_coordinate("c", "nope", "x", 0.0)])
    with pytest.raises(ns.ArgumentError, match="component"):
        ns.Constraint.point_coordinate("c", "ee", "w", 0.0)
    cs = ns.ConstraintSet(model, [on_line(0.8)])
    with pytest.raises(ns.ArgumentError, match="method"):
        ns.constrained_dynamics(cs, [0.3, 1.0], [0, 0], [0, 0], method="magic")


def test_weld_holds_a_closed_chain_at_its_placement():
    # the ur5's tool welded to the world at its placement at q0: h = 0 there, 6 rows
    model = ns.Model.builtin("ur5")
    q0 = np.array([0.1, -1.0, 1.2, -0.3, 1.1, 0.2])
    world = model.frame_names[0]
    offset = ns.frame_placement(model, model.data(), q0, "tool0")
    base = ns.frame_placement(model, model.data(), q0, world)
    cs = ns.ConstraintSet(model, [ns.Constraint.weld("w", world, "tool0", np.linalg.inv(base) @ offset)])
    out = cs.evaluate(q0, np.zeros(6))
    assert cs.dim == 6 and np.allclose(out["h"], 0.0, atol=1e-12)
    assert out["A"].shape == (6, 6)
    moved = cs.evaluate(q0 + 0.1, np.zeros(6))
    assert np.max(np.abs(moved["h"])) > 1e-3
    with pytest.raises(ns.ArgumentError, match="4×4"):
        ns.Constraint.weld("w", world, "tool0", np.eye(3))
