"""Pinocchio oracle for `constrained_fd_full` on free-flyer models (issue 16; read by
crates/nullspace/tests/ff_constrained.rs).

For each model (a URDF on a free-flyer root, some joints locked) and 4 random states
(q = integrate(neutral, pi U(-1, 1)^nv), v ~ U(-1, 1), tau ~ 10 U(-1, 1)), one frame's origin
is held (a CONTACT_3D constraint, LOCAL_WORLD_ALIGNED) and the constrained forward dynamics
are solved twice: by pinocchio.constraintDynamics, and by the KKT system assembled by hand
from crba, nonLinearEffects, getFrameJacobian and getFrameClassicalAcceleration,
[M  -J^T; J  0] [qdd; lambda] = [tau - nle; -gamma], i.e. M qdd + nle = tau + J^T lambda,
J qdd + gamma = 0. The two must agree (asserted); the file stores the KKT's qdd and lambda.

Run from the repository root with the pin wheel's Python:
  /work/pin-bench/venv/bin/python crates/nullspace/tests/data/ff_constrained/make_fixture.py
"""
import json
import zlib

import numpy as np
import pinocchio as pin

SEED = 20261218
SAMPLES = 4
HERE = "crates/nullspace/tests/data/ff_constrained"
MODELS = [
    # name, URDF, held frame, locked joints
    ("panda_ff", "examples/urdf/panda.urdf", "panda_hand_tcp", ["panda_finger_joint1", "panda_finger_joint2"]),
    ("talos_reduced_ff", "crates/nullspace/tests/data/joints/talos_reduced.urdf", "arm_left_7_link", []),
]


def lst(x):
    return np.asarray(x).tolist()


def build(path, locked):
    full = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    if not locked:
        return full
    ids = [full.getJointId(n) for n in locked]
    return pin.buildReducedModel(full, ids, pin.neutral(full))


def sample(model, data, fid, rng):
    q = pin.integrate(model, pin.neutral(model), np.pi * rng.uniform(-1.0, 1.0, model.nv))
    v = rng.uniform(-1.0, 1.0, model.nv)
    tau = 10.0 * rng.uniform(-1.0, 1.0, model.nv)
    # the KKT by hand
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    pin.computeJointJacobians(model, data, q)
    jac = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
    gamma = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear
    position = data.oMf[fid].translation.copy()
    m = pin.crba(model, data, q)
    m = np.triu(m) + np.triu(m, 1).T
    nle = pin.nonLinearEffects(model, data, q, v)
    n = model.nv
    kkt = np.block([[m, -jac.T], [jac, np.zeros((3, 3))]])
    sol = np.linalg.solve(kkt, np.concatenate([tau - nle, -gamma]))
    qdd, lam = sol[:n], sol[n:]
    # pinocchio.constraintDynamics with one CONTACT_3D at the frame
    frame = model.frames[fid]
    cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, frame.parentJoint, frame.placement, pin.LOCAL_WORLD_ALIGNED)
    cmodels = pin.StdVec_RigidConstraintModel()
    cmodels.append(cm)
    cdatas = pin.StdVec_RigidConstraintData()
    cdatas.append(cm.createData())
    dcd = model.createData()
    pin.initConstraintDynamics(model, dcd, cmodels, cdatas)
    prox = pin.ProximalSettings(1e-14, 0.0, 1)
    a_cd = pin.constraintDynamics(model, dcd, q, v, tau, cmodels, cdatas, prox)
    assert np.allclose(a_cd, qdd, atol=1e-8, rtol=1e-8), np.abs(a_cd - qdd).max()
    assert np.allclose(dcd.lambda_c, lam, atol=1e-7, rtol=1e-8), (dcd.lambda_c, lam)
    return {
        "q": lst(q), "v": lst(v), "tau": lst(tau), "position": lst(position),
        "constraint_jacobian": lst(jac), "adot_v": lst(gamma), "nle": lst(nle),
        "qdd": lst(qdd), "lambda": lst(lam),
        "qdd_constraint_dynamics": lst(a_cd), "lambda_constraint_dynamics": lst(dcd.lambda_c),
    }


def main():
    for name, path, frame, locked in MODELS:
        model = build(path, locked)
        data = model.createData()
        fid = model.getFrameId(frame)
        rng = np.random.default_rng([SEED, zlib.crc32(name.encode())])
        samples = [sample(model, data, fid, rng) for _ in range(SAMPLES)]
        doc = {
            "provenance": f"{HERE}/make_fixture.py, pinocchio {pin.__version__}, numpy {np.__version__}, seed [{SEED}, crc32(name)]",
            "model": name, "urdf": path, "frame": frame, "locked": locked,
            "nq": model.nq, "nv": model.nv,
            "joints": [{"name": model.names[i], "idx_q": j.idx_q, "idx_v": j.idx_v, "nq": j.nq, "nv": j.nv} for i, j in enumerate(model.joints) if i > 0],
            "samples": samples,
        }
        out = f"{HERE}/{name}.json"
        with open(out, "w") as f:
            json.dump(doc, f, indent=1)
            f.write("\n")
        print(f"{out}: nq {model.nq}, nv {model.nv}, {len(samples)} samples")


if __name__ == "__main__":
    main()
