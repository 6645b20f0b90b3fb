"""Values against Pinocchio (the `pin` package) on the same URDFs, same states. Skipped when
pinocchio is not installed (CI's venv does not have it; /work/venv-pin-style venvs do)."""

import numpy as np
import pytest

import nullspace as ns
from conftest import FINGERS, URDF

pin = pytest.importorskip("pinocchio")

TOL = dict(rtol=1e-9, atol=1e-9)


def pin_model(name):
    model = pin.buildModelFromUrdf(str(URDF / name))
    if name == "panda.urdf":
        ids = [model.getJointId(j) for j in FINGERS]
        model = pin.buildReducedModel(model, ids, pin.neutral(model))
    return model


@pytest.mark.parametrize("urdf,frame", [("panda.urdf", "panda_hand"), ("ur5_robot.urdf", "tool0")])
def test_dynamics_and_kinematics_match_pinocchio(urdf, frame):
    lock = FINGERS if urdf == "panda.urdf" else None
    model = ns.Model.from_urdf(URDF / urdf, lock=lock)
    pm = pin_model(urdf)
    pd = pm.createData()
    data = model.data()
    assert (model.nq, model.nv) == (pm.nq, pm.nv)
    assert model.names == [pm.names[i] for i in range(1, pm.njoints)]
    rng = np.random.default_rng(7)
    fid = pm.getFrameId(frame)
    for _ in range(5):
        q = rng.uniform(-1.5, 1.5, model.nq)
        v = rng.uniform(-1, 1, model.nv)
        a = rng.uniform(-1, 1, model.nv)
        tau = rng.uniform(-5, 5, model.nv)
        np.testing.assert_allclose(ns.rnea(model, data, q, v, a), pin.rnea(pm, pd, q, v, a), **TOL)
        np.testing.assert_allclose(ns.nle(model, data, q, v), pin.nonLinearEffects(pm, pd, q, v), **TOL)
        np.testing.assert_allclose(ns.gravity(model, data, q), pin.computeGeneralizedGravity(pm, pd, q), **TOL)
        m = pin.crba(pm, pd, q)
        m = np.triu(m) + np.triu(m, 1).T
        np.testing.assert_allclose(ns.crba(model, data, q), m, **TOL)
        np.testing.assert_allclose(ns.aba(model, data, q, v, tau), pin.aba(pm, pd, q, v, tau), **TOL)
        mi = pin.computeMinverse(pm, pd, q)
        mi = np.triu(mi) + np.triu(mi, 1).T
        np.testing.assert_allclose(ns.minverse(model, data, q), mi, **TOL)
        np.testing.assert_allclose(ns.coriolis_matrix(model, data, q, v), pin.computeCoriolisMatrix(pm, pd, q, v), **TOL)
        assert ns.kinetic_energy(model, data, q, v) == pytest.approx(pin.computeKineticEnergy(pm, pd, q, v), rel=1e-9)
        assert ns.potential_energy(model, data, q) == pytest.approx(pin.computePotentialEnergy(pm, pd, q), rel=1e-9, abs=1e-9)
        np.testing.assert_allclose(ns.center_of_mass(model, data, q), pin.centerOfMass(pm, pd, q), **TOL)
        np.testing.assert_allclose(ns.center_of_mass_jacobian(model, data, q), pin.jacobianCenterOfMass(pm, pd, q), **TOL)
        for name, ref in [("local", pin.LOCAL), ("world", pin.WORLD), ("local_world_aligned", pin.LOCAL_WORLD_ALIGNED)]:
            np.testing.assert_allclose(
                ns.frame_jacobian(model, data, q, frame, reference=name), pin.computeFrameJacobian(pm, pd, q, fid, ref), **TOL
            )
        # the default is Pinocchio's: LOCAL
        np.testing.assert_allclose(ns.frame_jacobian(model, data, q, frame), pin.computeFrameJacobian(pm, pd, q, fid), **TOL)
        pin.framesForwardKinematics(pm, pd, q)
        np.testing.assert_allclose(ns.frame_placement(model, data, q, frame), pd.oMf[fid].homogeneous, **TOL)
        pin.forwardKinematics(pm, pd, q, v, np.zeros(pm.nv))
        pin.updateFramePlacements(pm, pd)
        acc = pin.getFrameClassicalAcceleration(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED).vector
        np.testing.assert_allclose(ns.frame_drift(model, data, q, v, frame), acc, **TOL)
        vel = pin.getFrameVelocity(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED).vector
        np.testing.assert_allclose(ns.frame_velocity(model, data, q, v, frame), vel, **TOL)


def test_floating_base_rnea_matches_pinocchio():
    model = ns.Model.from_urdf(URDF / "ur5_robot.urdf", root="free-flyer")
    pm = pin.buildModelFromUrdf(str(URDF / "ur5_robot.urdf"), pin.JointModelFreeFlyer())
    pd, data = pm.createData(), model.data()
    q = pin.randomConfiguration(pm, -np.ones(pm.nq), np.ones(pm.nq))
    v, a = np.linspace(-1, 1, pm.nv), np.linspace(1, -1, pm.nv)
    np.testing.assert_allclose(ns.rnea(model, data, q, v, a), pin.rnea(pm, pd, q, v, a), **TOL)
    x = ns.frame_placements_batch(model, np.stack([q, q]), ["tool0"])
    pin.framesForwardKinematics(pm, pd, q)
    np.testing.assert_allclose(x[1, 0], pd.oMf[pm.getFrameId("tool0")].homogeneous, **TOL)
