"""`ik` from Python as `nullspace ik` runs it: converged, not reachable (with the joints at
a limit or the closest point), the residuals and q* inside the limits."""

import numpy as np
import pytest

import nullspace as ns


def ur5():
    return ns.Model.builtin("ur5")


def test_reachable_position_converges():
    model = ur5()
    r = ns.ik(model, "tool0", [0.4, 0.2, 0.3], q0=[0.0, -1.0, 1.0, 0.0, 1.0, 0.0])
    assert r.converged and r.status == "converged" and r.reason == ""
    assert r.residuals[0]["position"] <= 1e-6
    p = ns.frame_placement(model, model.data(), r.q, "tool0")
    assert np.allclose(p[:3, 3], [0.4, 0.2, 0.3], atol=1e-6)


def test_unreachable_target_is_not_reachable():
    model = ur5()
    r = ns.ik(model, "tool0", [3.0, 0.0, 0.3], q0=[0.0, -1.0, 1.0, 0.0, 1.0, 0.0])
    assert not r.converged and r.status == "not reachable", r
    assert r.reason
    # the closest point: the arm stretched toward the target, about 1 m of reach short of it
    assert 1.5 < r.residuals[0]["position"] < 3.0
    assert "IkResult(status='not reachable'" in repr(r)


def test_stack_ik_with_a_posture():
    model = ns.Model.builtin("panda", lock={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    hand = ns.Task.position("hand", "panda_hand", target=[0.4, 0.1, 0.5])
    posture = ns.Task.joint("posture", list(range(7)), target=[0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    r = ns.ik_stack(ns.Stack(model, [hand, posture]))
    assert r.converged, r
    assert [x["name"] for x in r.residuals] == ["hand", "posture"]
    assert r.residuals[0]["position"] <= 1e-6


def test_bad_targets():
    with pytest.raises(ns.ArgumentError, match="3 values"):
        ns.ik(ur5(), "tool0", [0.1, 0.2])
    with pytest.raises(ns.ArgumentError, match="nope"):
        ns.ik(ur5(), "nope", [0.1, 0.2, 0.3])
