"""The exam's exercise 1 from Python: the 3R arm (absolute angles) with the end-effector
position p at level 1 and the height y_a of link 2's tip at level 2. The task-priority
solution q̇ = J1⁺ v_d + (J2 P1)⁺ (ẏ_d − J2 J1⁺ v_d) (eq. 4) is compared with the reference of
crates/nullspace/tests/data/seed_ex1_planar3r.json (60-digit arithmetic), which the Rust
tests (tests/task_priority.rs) check the library against."""

import numpy as np
import pytest

import nullspace as ns
from _fixtures import fixture


def exam_stack():
    model = ns.Model.builtin("planar3r-absolute")
    p = ns.Task.position("p", "ee", components="xy")
    ya = ns.Task.position("y_a", "point_a", components="y")
    return model, ns.Stack(model, [p, ya])


def regular_cases():
    return [c for c in fixture("seed_ex1_planar3r.json")["cases"] if c["label"] == "regular"]


def test_exam_task_priority_solution_matches_the_reference():
    model, stack = exam_stack()
    cases = regular_cases()
    assert len(cases) > 40
    for case in cases:
        q = np.array(case["q"])
        dq, result = ns.solve(stack, q, [case["v_d"], [case["ydot_a_d"]]], method="exact")
        expected = case["task_priority"]["qdot"]
        assert np.allclose(dq, expected, atol=1e-9, rtol=1e-9), case["id"]
        assert result.status == "ok" and result.scales == [1.0, 1.0]
        # the primary task is met exactly
        J1 = stack.evaluate(q)["p"]["jacobian"]
        assert np.allclose(J1 @ dq, case["v_d"], atol=1e-12)
    # at an algorithmic singularity (q2 = q1) level 2 loses its rank
    _, singular = ns.solve(stack, [0.4, 0.4, 1.0], [[0.1, 0.0], [0.1]])
    assert singular.status == "rank_deficient"
    # a posture below a reach is over-determined, not rank deficient
    posture = ns.Stack(model, [ns.Task.position("p", "ee", components="xy"), ns.Task.joint("j", [0, 1, 2])])
    _, over = ns.solve(posture, [0.3, 1.0, -0.4], [[0.1, 0.0], [0.0, 0.0, 0.0]])
    assert over.status == "ok"


def test_evaluate_gives_the_exam_jacobians():
    _, stack = exam_stack()
    case = regular_cases()[0]
    out = stack.evaluate(np.array(case["q"]), v=np.zeros(3))
    assert np.allclose(out["p"]["jacobian"], case["J1"], atol=1e-14)
    assert np.allclose(out["y_a"]["jacobian"], case["J2"], atol=1e-14)
    assert np.allclose(out["p"]["value"], case["p"], atol=1e-14)
    assert np.allclose(out["p"]["drift"], 0.0)  # at rest


def test_rhs_by_name_and_damped_and_weighted():
    _, stack = exam_stack()
    q = np.array(regular_cases()[3]["q"])
    exact, _ = ns.solve(stack, q, [[0.1, 0.0], [0.05]])
    by_name, _ = ns.solve(stack, q, {"p": [0.1, 0.0], "y_a": [0.05]})
    assert np.array_equal(exact, by_name)
    damped, r = ns.solve(stack, q, [[0.1, 0.0], [0.05]], method="damped")
    assert np.allclose(damped, exact, atol=1e-9)  # well conditioned: no damping
    assert all(level["damping"] == 0.0 for level in r.levels)
    # one level of 2 rows on 3 joints: the weights pick the solution, min Σ w_i q̇_i²
    model = ns.Model.builtin("planar3r-absolute")
    one = ns.Stack(model, [ns.Task.position("p", "ee", components="xy")])
    w = np.array([1.0, 10.0, 100.0])
    plain, _ = ns.solve(one, q, [[0.1, 0.0]])
    weighted, _ = ns.solve(one, q, [[0.1, 0.0]], method="weighted", weights=w)
    J1 = one.evaluate(q)["p"]["jacobian"]
    assert np.allclose(J1 @ weighted, [0.1, 0.0], atol=1e-12)
    assert np.sum(w * weighted**2) < np.sum(w * plain**2) - 1e-6


def test_sns_keeps_the_bounds_and_scales_the_task():
    # panda, a 7-DoF arm: a fast hand velocity that cannot fit the joint box
    model = ns.Model.builtin("panda", lock={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    hand = ns.Task.position("hand", "panda_hand")
    posture = ns.Task.joint("posture", list(range(7)))
    stack = ns.Stack(model, [hand, posture])
    q = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    lo, hi = -0.3 * np.ones(7), 0.3 * np.ones(7)
    for method in ["sns", "osns", "fsns", "fosns"]:
        dq, r = ns.solve(stack, q, [[2.0, 0.0, 1.0], np.zeros(7)], method=method, bounds=(lo, hi))
        assert np.all(dq <= hi + 1e-12) and np.all(dq >= lo - 1e-12), method
        assert 0.0 < r.scales[0] < 1.0 and r.status == "scaled", (method, r)
        J = stack.evaluate(q)["hand"]["jacobian"]
        # the direction is kept: J dq = s ẋ
        assert np.allclose(J @ dq, r.scales[0] * np.array([2.0, 0.0, 1.0]), atol=1e-9), method
        assert r.saturated, method
    # the optimal scale is at least the basic one
    _, basic = ns.solve(stack, q, [[2.0, 0.0, 1.0], np.zeros(7)], method="sns", bounds=(lo, hi))
    _, optimal = ns.solve(stack, q, [[2.0, 0.0, 1.0], np.zeros(7)], method="osns", bounds=(lo, hi))
    assert optimal.scales[0] >= basic.scales[0] - 1e-12
    # from the model's limits over dt: the velocity box
    alone = ns.Stack(model, [hand])
    dq, r = ns.solve(alone, q, [[0.01, 0.0, 0.0]], method="osns", dt=0.01)
    assert r.status == "ok" and r.scales == [1.0] and not r.saturated


def test_sns_at_the_acceleration_level():
    model = ns.Model.builtin("planar3r-absolute")
    stack = ns.Stack(model, [ns.Task.position("p", "ee", components="xy")])
    q, v = np.array([0.3, 1.2, -0.5]), np.array([0.7, -0.2, 1.1])
    lo, hi = -np.ones(3), np.ones(3)
    qdd, r = ns.solve(stack, q, [[50.0, 0.0]], method="osns", v=v, level="acceleration", bounds=(lo, hi))
    assert np.all(np.abs(qdd) <= 1 + 1e-12) and r.scales[0] < 1
    e = stack.evaluate(q, v)["p"]
    # J q̈ = s (ẍ − J̇q̇)
    assert np.allclose(e["jacobian"] @ qdd, r.scales[0] * (np.array([50.0, 0.0]) - e["drift"]), atol=1e-9)


def test_hqp_with_an_inequality_above():
    model = ns.Model.builtin("planar3r-absolute")
    floor = ns.Inequality.position("floor", "ee", lower=[0.5], upper=[None], components="y", gain=1.0)
    reach = ns.Task.position("p", "ee", components="x")
    stack = ns.Stack(model, [floor, reach])
    assert stack.has_inequalities
    q = np.array([0.3, 0.2, 0.1])  # y of the tip ≈ 0.59, above the floor at 0.5
    with pytest.raises(ns.ArgumentError, match="hqp"):
        ns.solve(stack, q, [[-1.0]])
    dq, r = ns.solve(stack, q, [[-1.0]], method="hqp", bounds=(-10 * np.ones(3), 10 * np.ones(3)))
    e = stack.evaluate(q)["p"]
    y_row = ns.Stack(model, [ns.Task.position("y", "ee", components="y")]).evaluate(q)["y"]
    # ẏ ≥ K (0.5 − y): the floor's row holds; x moves as asked as far as it allows
    assert y_row["jacobian"] @ dq >= 1.0 * (0.5 - y_row["value"][0]) - 1e-9
    assert r.method == "hqp" and r.slacks[0] < 1e-9 and "floor" in r.active_set
    assert e["jacobian"] @ dq < 0


def test_bad_input_raises_argument_errors():
    _, stack = exam_stack()
    q = np.zeros(3)
    with pytest.raises(ns.ArgumentError, match="one array per task"):
        ns.solve(stack, q, [[0.1, 0.0]])
    with pytest.raises(ns.ArgumentError, match="y_a"):
        ns.solve(stack, q, [[0.1, 0.0], [0.0, 1.0]])
    with pytest.raises(ns.ArgumentError, match="method"):
        ns.solve(stack, q, [[0.1, 0.0], [0.0]], method="magic")
    with pytest.raises(ns.ArgumentError):
        ns.solve(stack, np.zeros(4), [[0.1, 0.0], [0.0]])
