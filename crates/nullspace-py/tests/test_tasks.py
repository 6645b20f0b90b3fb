"""Tasks and stacks from Python: every constructor, levels by name, shared levels and the
errors of a bad stack."""

import numpy as np
import pytest

import nullspace as ns


def test_every_kind_and_its_dimension():
    model = ns.Model.builtin("ur5")
    tasks = [
        ns.Task.position("z", "tool0", components="z"),
        ns.Task.orientation("o", "tool0"),
        ns.Task.pose("pose", "tool0", target=[0.4, 0.0, 0.3, 0.0, np.pi, 0.0]),
        ns.Task.joint("j", [0, 5], target=[0.1, 0.2]),
        ns.Task.com("com", components="xy"),
        ns.Task.linear("lin", np.ones((1, 6))),
        ns.Task.relative_position("rel", "tool0", "base_link", components="z"),
        ns.Task.formula("f", "q1 + q2"),
    ]
    stack = ns.Stack(model, tasks)
    assert stack.task_dims == [1, 3, 6, 2, 2, 1, 1, 1]
    out = stack.evaluate(np.zeros(6), v=np.zeros(6))
    assert out["j"]["error"].tolist() == [0.1, 0.2]
    assert out["lin"]["jacobian"].tolist() == [[1.0] * 6]
    assert np.allclose(out["f"]["jacobian"], [[1, 1, 0, 0, 0, 0]])
    assert "Task('pose': pose of 'tool0'" in repr(tasks[2])


def test_levels_by_name_and_shared():
    model = ns.Model.builtin("planar3r-absolute")
    a = ns.Task.position("p", "ee", components="xy")
    b = ns.Task.joint("q1", ["q1"] if "q1" in model.coordinate_names else [0])
    stack = ns.Stack(model, [a, b], levels=[["p", "q1"]])
    assert stack.level_dims == [3] and stack.levels == [[0, 1]]
    assert "level 1: p, q1" in repr(stack)


def test_bad_stacks():
    model = ns.Model.builtin("planar3r-absolute")
    a = ns.Task.position("p", "ee", components="xy")
    with pytest.raises(ns.ArgumentError, match="appears in 0 levels"):
        ns.Stack(model, [a, ns.Task.joint("j", [0])], levels=[["p"]])
    with pytest.raises(ns.ArgumentError, match="nope"):
        ns.Stack(model, [ns.Task.position("p", "nope")])
    with pytest.raises(ns.ArgumentError, match="components"):
        ns.Task.position("p", "ee", components="w")
    with pytest.raises(ns.ArgumentError, match="two tasks are named"):
        ns.Stack(model, [a, a])


def test_tasks_inequalities_and_stacks_pickle():
    import pickle

    model = ns.Model.builtin("planar3r-absolute")
    items = [
        ns.Inequality.position("floor", "ee", lower=[0.2], upper=[None], components="y"),
        ns.Task.position("p", "ee", components="xy", target=[1.5, 0.5]),
        ns.Task.joint("j", [0], target=[0.3]),
        ns.Task.formula("f", "q1 + q3"),
        ns.Inequality.bounds(ns.Task.joint("b", [2]), lower=[-1.0], upper=[1.0]),
    ]
    stack = ns.Stack(model, items, levels=[["floor", "p"], ["j", "f", "b"]])
    again = pickle.loads(pickle.dumps(stack))
    assert repr(again) == repr(stack) and again.task_names == stack.task_names
    q = np.array([0.3, 0.9, -0.2])
    a, b = stack.evaluate(q), again.evaluate(q)
    for name in stack.task_names:
        assert np.array_equal(a[name]["jacobian"], b[name]["jacobian"])
        assert np.array_equal(a[name]["error"], b[name]["error"])
    box = (-np.ones(3), np.ones(3))
    dq1, _ = ns.solve(stack, q, [[0.1, 0.0], [0.0], [0.0]], method="hqp", bounds=box)
    dq2, _ = ns.solve(again, q, [[0.1, 0.0], [0.0], [0.0]], method="hqp", bounds=box)
    assert np.array_equal(dq1, dq2)
    qs = np.random.default_rng(3).uniform(-2, 2, (50, 3))
    plain = ns.Stack(model, items[1:2] + items[2:3])
    assert np.array_equal(ns.analyze_batch(pickle.loads(pickle.dumps(plain)), qs)["det"],
                          ns.analyze_batch(plain, qs)["det"], equal_nan=True)
    with pytest.raises(ns.ArgumentError, match="pickle"):
        pickle.dumps(ns.Scenario.builtin("ex1").stack)
