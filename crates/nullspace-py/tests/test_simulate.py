"""`simulate` from Python: the exam's RP arm on the line x = k (crates/nullspace/tests/data/
seed_ex2_rp_constrained.json's first parameter set: the builtin rp-line), and the scenario's
own simulation."""

import numpy as np
import pytest

import nullspace as ns


def test_constrained_run_stays_on_the_line():
    model = ns.Model.builtin("rp-line")
    cs = ns.ConstraintSet(model, [ns.Constraint.point_coordinate("x_k", "ee", "x", 0.8)])
    q0 = np.array([0.3, 0.8 / np.cos(0.3)])
    r = ns.simulate(model, q0=q0, v0=[0.0, 0.0], u=[0.05, -0.3], constraints=cs, duration=0.5)
    assert r.summary["outcome"] == "completed"
    n = len(r.t)
    assert r.q.shape == (n, 2) and r.v.shape == (n, 2) and r.lam.shape == (n, 1)
    assert np.isclose(r.t[-1], 0.5)
    # x = q2 cos q1 stays at k
    assert np.max(np.abs(r.q[:, 1] * np.cos(r.q[:, 0]) - 0.8)) < 1e-6
    assert r.summary["max_h"] < 1e-6
    # matches the scenario of the same problem (builtin ex2)
    sc = ns.Scenario.builtin("ex2")
    s = sc.simulate(duration=0.5)
    assert np.allclose(s.q[-1], ns.simulate(model, q0=sc.initial_q, v0=sc.initial_v, u=[0.05, -0.3],
                                             constraints=sc.constraints, duration=0.5).q[-1], atol=1e-9)


def test_unconstrained_pd_and_integrators():
    model = ns.Model.builtin("rp-line")
    pd = {"kp": [20.0, 20.0], "kd": [9.0, 9.0], "q": [0.5, 1.0]}
    for integrator in ["rk4", "symplectic_euler", "rk45"]:
        r = ns.simulate(model, q0=[0.0, 0.8], pd=pd, duration=3.0, integrator=integrator)
        assert np.allclose(r.q[-1], [0.5, 1.0], atol=1e-2), integrator
    with pytest.raises(ns.ArgumentError, match="integrator"):
        ns.simulate(model, integrator="leapfrog")
    with pytest.raises(ns.ArgumentError, match="not both"):
        ns.simulate(model, u=[0, 0], pd=pd)
