"""`Scenario` from Python: loading TOML files and running their CLIK, simulation and IK as
the command line does."""

import pathlib

import numpy as np
import pytest

import nullspace as ns

EXAMPLES = pathlib.Path(__file__).resolve().parents[3] / "examples"


def test_ex1_clik_exact_and_damped():
    sc = ns.Scenario.from_toml(EXAMPLES / "seed" / "ex1_planar3r.toml")
    assert sc.name and sc.model.nq == 3 and sc.stack is not None
    exact = sc.clik(method="exact")
    damped = sc.clik(method="damped")
    n = len(exact.t)
    assert exact.q.shape == (n, 3) and set(exact.errors) == set(sc.stack.task_names)
    # the damped run stays bounded through the algorithmic singularity
    assert np.max(np.abs(damped.qdot)) < np.max(np.abs(exact.qdot))
    own = sc.clik()
    assert own.solver in ("exact", "damped", "sns", "osns", "hqp")


def test_ex2_simulation_and_params():
    sc = ns.Scenario.builtin("ex2", params=[("k", 0.9)])
    assert sc.parameters["k"] == 0.9
    r = sc.simulate(duration=0.2)
    assert r.summary["outcome"] == "completed"
    assert np.max(np.abs(r.q[:, 1] * np.cos(r.q[:, 0]) - 0.9)) < 1e-6


def test_scenario_ik():
    sc = ns.Scenario.builtin("ex1")
    r = sc.ik(at=0.5)
    assert r.status in ("converged", "not reachable", "stalled")
    assert r.q.shape == (3,)


def test_malformed_scenario_names_the_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('format = "nullspace-scenario"\nversion = 1\nname = "x"\nmodel = "builtin:rp-line"\n[clik]\ndtt = 0.1\n')
    with pytest.raises(ns.NullspaceError, match="dtt"):
        ns.Scenario.from_toml(bad)
    with pytest.raises(ns.IoError):
        ns.Scenario.from_toml(tmp_path / "missing.toml")
