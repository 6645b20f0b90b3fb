"""`derive` from Python: the exam's closed forms (the Rust doc tests of
nullspace::symbolic::derive give the same strings), LaTeX, and the two callables (the
Rust evaluation and the generated Python source) against the numeric algorithms."""

import numpy as np
import pytest

import nullspace as ns


def test_exercise_1_closed_forms():
    d = ns.derive(ns.Scenario.builtin("ex1"), what="jacobians,det", numeric=["l1", "l2", "l3"])
    assert d["J1"].text == ["-s1", "-s2", "-s3", "c1", "c2", "c3"]
    assert d["det J_E"].text == ["-c3 sin(q2 - q1)"]
    assert d["J1"].shape == (2, 3) and d["J1"].check <= 1e-12
    assert "\\sin" in d.latex or "\\cos" in d.latex
    q = np.array([0.3, 1.1, -0.4])
    # the Rust evaluation and the numeric algorithm agree
    stack = ns.Scenario.builtin("ex1").stack
    J1 = stack.evaluate(q)[stack.task_names[0]]["jacobian"]
    assert np.allclose(d["J1"](q), J1, atol=1e-14)
    assert np.isclose(d["det J_E"](q)[0, 0], -np.cos(q[2]) * np.sin(q[1] - q[0]))


def test_exercise_2_generated_python_functions():
    sc = ns.Scenario.builtin("ex2")
    d = ns.derive(sc)
    assert "A_B#" in d.names and "B" in d.names
    assert d["A"].text == ["-q2 s1", "c1"]
    funcs = d.functions()
    q, qd = np.array([0.3, 1.0]), np.array([0.2, -0.1])
    for name in ["B", "A", "A_B#"]:
        from_python = np.array(funcs[name](list(q), list(qd)))
        assert np.allclose(from_python, d[name](q, qd), atol=1e-12), name
    r = ns.constrained_dynamics(sc.constraints, q, qd, [0.0, 0.0])
    assert np.allclose(d["A_B#"](q), r.A_B_pinv, atol=1e-12)
    assert np.allclose(d["B"](q), r.B, atol=1e-12)
    assert "def " in d.python_source


def test_derive_errors():
    sc = ns.Scenario.builtin("ex2")
    with pytest.raises(ns.ArgumentError, match="m7"):
        ns.derive(sc, numeric=["m7"])
    with pytest.raises(ns.NullspaceError, match="budget"):
        ns.derive(sc, budget=0.0)
    d = ns.derive(sc)
    with pytest.raises(ns.ArgumentError, match="closed form"):
        d["nope"]
    with pytest.raises(ns.ArgumentError):
        d["B"]([0.3])
