#!/usr/bin/env python3
"""Pinocchio fixtures for models with spherical, free-flyer and planar joints (tests/joints.rs,
tests/planar.rs).

Reads each nullspace TOML model given (a subset of the format: links with mass, com and
inertia about the COM in the link frame; revolute, prismatic and spherical joints listed
depth-first, and `floating` joints, Pinocchio's free-flyer; operational frames), builds the same model with Pinocchio's API (one joint per
TOML joint, no URDF), draws seeded random states and writes, per model, a JSON file with the
inputs and Pinocchio's values: frame placements, frame Jacobians (LOCAL, WORLD,
LOCAL_WORLD_ALIGNED), frame classical acceleration drift at a = 0, RNEA, CRBA, ABA, B^-1, nle,
Coriolis matrix, energies, COM and its Jacobian, integrate and difference.

Usage (pin 4.1 in /work/venv-pin):
  /work/venv-pin/bin/python scripts/joints-oracle.py \
      crates/nullspace/tests/data/joints/spherical_chain.toml \
      crates/nullspace/tests/data/joints/spherical_tree.toml
Writes <model>.json next to each TOML. A URDF is built with a free-flyer root
(buildModelFromUrdf(path, JointModelFreeFlyer()), writes <stem>.json); `planar:PATH.urdf` with
a planar root (JointModelPlanar(), writes <stem>_planar.json):
  /work/venv-pin/bin/python scripts/joints-oracle.py planar:crates/nullspace/tests/data/joints/ur5_robot.urdf
`lock:PATH.toml:JOINT=v1,...` locks one joint at a configuration (buildReducedModel), writing
<stem>_locked_<JOINT>.json:
  /work/venv-pin/bin/python scripts/joints-oracle.py \
      lock:crates/nullspace/tests/data/joints/spherical_chain.toml:ball=0.2,-0.4,0.1,0.8888194417315589
Constrained dynamics on a free-flyer root with frames held (tests/floating.rs), written to
<stem>_points.json / <stem>_welds.json:
  /work/venv-pin/bin/python scripts/joints-oracle.py \
      points:crates/nullspace/tests/data/joints/solo12.urdf:FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT \
      welds:crates/nullspace/tests/data/joints/talos_reduced.urdf:left_sole_link,right_sole_link
"""

import json
import sys
import tomllib
import zlib

import numpy as np
import pinocchio as pin

SEED = 20261217
SAMPLES = 4


def rpy_matrix(rpy):
    return pin.rpy.rpyToMatrix(np.array(rpy, dtype=float))


def placement(xyz, rpy):
    return pin.SE3(rpy_matrix(rpy), np.array(xyz, dtype=float))


def inertia_of(link):
    m = float(link.get("mass", 0.0))
    com = np.array(link.get("com", [0.0, 0.0, 0.0]), dtype=float)
    ixx, ixy, ixz, iyy, iyz, izz = link.get("inertia", [0.0] * 6)
    i = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)
    return pin.Inertia(m, com, i)


def joint_model(j):
    kind = j["type"]
    axis = np.array(j.get("axis", [1.0, 0.0, 0.0]), dtype=float)
    axis = axis / np.linalg.norm(axis)
    if kind in ("revolute", "continuous"):
        return pin.JointModelRevoluteUnaligned(axis)
    if kind == "prismatic":
        return pin.JointModelPrismaticUnaligned(axis)
    if kind == "spherical":
        return pin.JointModelSpherical()
    if kind == "floating":
        return pin.JointModelFreeFlyer()
    if kind == "planar":
        return pin.JointModelPlanar()
    if kind == "translation":
        return pin.JointModelTranslation()
    raise SystemExit(f"joint {j['name']}: type {kind} not handled by this script")


def build(desc, with_frames=False):
    """The model; `with_frames` adds a joint and a body frame per joint, as the parsers do
    (buildReducedModel needs them)."""
    model = pin.Model()
    model.name = desc["name"]
    links = {l["name"]: l for l in desc["links"]}
    joint_of_link = {}
    root = [l["name"] for l in desc["links"] if all(j["child"] != l["name"] for j in desc["joints"])]
    assert len(root) == 1, root
    joint_of_link[root[0]] = 0
    armature = []
    for j in desc["joints"]:
        parent = joint_of_link[j["parent"]]
        jid = model.addJoint(
            parent, joint_model(j), placement(j.get("xyz", [0, 0, 0]), j.get("rpy", [0, 0, 0])), j["name"]
        )
        model.appendBodyToJoint(jid, inertia_of(links[j["child"]]), pin.SE3.Identity())
        if with_frames:
            fid = model.addJointFrame(jid, -1)
            model.addBodyFrame(j["child"], jid, pin.SE3.Identity(), fid)
        joint_of_link[j["child"]] = jid
        armature += [float(j.get("armature", 0.0))] * model.joints[jid].nv
    model.armature = np.array(armature)
    frames = {}
    for f in desc.get("frames", []):
        jid = joint_of_link[f["parent"]]
        fid = model.addFrame(
            pin.Frame(f["name"], jid, placement(f.get("xyz", [0, 0, 0]), f.get("rpy", [0, 0, 0])), pin.OP_FRAME)
        )
        frames[f["name"]] = fid
    return model, frames


def random_q(model, rng):
    q = np.zeros(model.nq)
    for j in model.joints[1:]:
        if j.shortname() == "JointModelSpherical":
            x = rng.normal(size=4)
            q[j.idx_q : j.idx_q + 4] = x / np.linalg.norm(x)
        elif j.shortname() == "JointModelFreeFlyer":
            x = rng.normal(size=4)
            q[j.idx_q : j.idx_q + 3] = rng.uniform(-1.0, 1.0, 3)
            q[j.idx_q + 3 : j.idx_q + 7] = x / np.linalg.norm(x)
        elif j.shortname() == "JointModelPlanar":
            t = rng.uniform(-np.pi, np.pi)
            q[j.idx_q : j.idx_q + 4] = [*rng.uniform(-1.0, 1.0, 2), np.cos(t), np.sin(t)]
        elif j.shortname() == "JointModelTranslation":
            q[j.idx_q : j.idx_q + 3] = rng.uniform(-1.0, 1.0, 3)
        else:
            q[j.idx_q] = rng.uniform(-1.5, 1.5)
    return q


def lst(x):
    return np.asarray(x, dtype=float).tolist()


def sample(model, data, frames, rng):
    q = random_q(model, rng)
    v = rng.uniform(-1.0, 1.0, model.nv)
    a = rng.uniform(-1.0, 1.0, model.nv)
    tau = rng.uniform(-2.0, 2.0, model.nv)
    dv = rng.uniform(-0.8, 0.8, model.nv)
    out = {"q": lst(q), "v": lst(v), "a": lst(a), "tau": lst(tau), "dv": lst(dv)}
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    pin.computeJointJacobians(model, data, q)
    fr = {}
    for name, fid in frames.items():
        m = data.oMf[fid]
        jac = {}
        for key, rf in (("local", pin.LOCAL), ("world", pin.WORLD), ("local_world_aligned", pin.LOCAL_WORLD_ALIGNED)):
            jac[key] = lst(pin.getFrameJacobian(model, data, fid, rf))
        drift = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        fr[name] = {
            "rotation": lst(m.rotation),
            "translation": lst(m.translation),
            "jacobian": jac,
            "drift_linear": lst(drift.linear),
            "drift_angular": lst(drift.angular),
        }
    out["frames"] = fr
    out["rnea"] = lst(pin.rnea(model, data, q, v, a))
    m = pin.crba(model, data, q)
    out["crba"] = lst(np.triu(m) + np.triu(m, 1).T)
    out["aba"] = lst(pin.aba(model, data, q, v, tau))
    mi = pin.computeMinverse(model, data, q)
    out["minverse"] = lst(np.triu(mi) + np.triu(mi, 1).T)
    out["nle"] = lst(pin.nonLinearEffects(model, data, q, v))
    out["gravity"] = lst(pin.computeGeneralizedGravity(model, data, q))
    out["coriolis"] = lst(pin.computeCoriolisMatrix(model, data, q, v))
    # nullspace's T = ½ vᵀ B v counts the armature (B includes it, as Pinocchio's crba does).
    # Pinocchio 4.1's computeKineticEnergy with armature matches neither ½ vᵀ M v nor the
    # bodies' energy on these models (it adds the armature of some joints only), so T is the
    # bodies' energy (armature set to zero) plus ½ Σ armature v².
    bare = model.copy()
    bare.armature[:] = 0.0
    t_bodies = pin.computeKineticEnergy(bare, bare.createData(), q, v)
    out["kinetic_energy"] = float(t_bodies + 0.5 * np.dot(model.armature, v * v))
    out["potential_energy"] = float(pin.computePotentialEnergy(model, data, q))
    out["com"] = lst(pin.centerOfMass(model, data, q))
    out["com_jacobian"] = lst(pin.jacobianCenterOfMass(model, data, q))
    q1 = pin.integrate(model, q, dv)
    out["integrate"] = lst(q1)
    out["difference"] = lst(pin.difference(model, q, q1))
    return out


def urdf_free_flyer(path):
    """A URDF with a free-flyer root, as pinocchio.buildModelFromUrdf(path, JointModelFreeFlyer())."""
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    frames = {f.name: i for i, f in enumerate(model.frames) if f.name.endswith("_FOOT") or f.name == "base_link"}
    return model, frames


def urdf_planar(path):
    """A URDF with a planar root, as pinocchio.buildModelFromUrdf(path, JointModelPlanar())."""
    model = pin.buildModelFromUrdf(path, pin.JointModelPlanar())
    frames = {f.name: i for i, f in enumerate(model.frames) if f.name in ("tool0", "ee_link", "base_link")}
    return model, frames


def locked(spec):
    """`lock:PATH.toml:JOINT=v1,v2,...` (no values: the joint's neutral configuration): the
    TOML model with JOINT locked, as pinocchio.buildReducedModel(model, [joint], q_ref) with
    q_ref neutral but for JOINT's values. Writes <stem>_locked_<JOINT>.json."""
    path, lock = spec.removeprefix("lock:").rsplit(":", 1)
    name, _, values = lock.partition("=")
    with open(path, "rb") as f:
        desc = tomllib.load(f)
    full, frames = build(desc, with_frames=True)
    jid = full.getJointId(name)
    q_ref = pin.neutral(full)
    if values:
        j = full.joints[jid]
        q_ref[j.idx_q : j.idx_q + j.nq] = [float(x) for x in values.split(",")]
    model = pin.buildReducedModel(full, [jid], q_ref)
    model.name = desc["name"] + "-locked-" + name
    # buildReducedModel keeps the remaining joints' armature
    model.armature = np.concatenate([full.armature[full.joints[i].idx_v : full.joints[i].idx_v + full.joints[i].nv] for i in range(1, full.njoints) if i != jid])
    frames = {n: model.getFrameId(n) for n in frames}
    data = model.createData()
    rng = np.random.default_rng([SEED, zlib.crc32(model.name.encode())])
    samples = [sample(model, data, frames, rng) for _ in range(SAMPLES)]
    doc_how = f"{desc['name']} with joint {name} locked at {values or 'neutral'} (buildReducedModel)"
    write(path.rsplit(".", 1)[0] + f"_locked_{name}.toml", model, samples, doc_how)


def contact_sample(model, data, frames, weld, rng):
    """One state of a floating-base model with `frames` held (points: their origins at fixed
    world positions, 3 rows each, LOCAL_WORLD_ALIGNED; welds: their placements fixed, 6 rows
    each, linear then angular, world axes) and its constrained dynamics by the KKT system
    assembled from crba, nle, getFrameJacobian and getFrameClassicalAcceleration:
    [M  -A^T; A  0] [a; lambda] = [tau - nle; -gamma], i.e. M a + nle = tau + A^T lambda.
    For welds v is projected onto A v = 0 (the feet at rest), where the spatial and the
    classical accelerations agree; points take any v (classical acceleration drift)."""
    q = random_q(model, rng)
    v = rng.uniform(-1.0, 1.0, model.nv)
    tau = rng.uniform(-2.0, 2.0, model.nv)

    def rows(q, v):
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.updateFramePlacements(model, data)
        pin.computeJointJacobians(model, data, q)
        a_rows, g_rows = [], []
        for fid in frames.values():
            jac = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            if weld:
                a_rows.append(jac)
                g_rows.append(np.concatenate([acc.linear, acc.angular]))
            else:
                a_rows.append(jac[:3])
                g_rows.append(acc.linear)
        return np.vstack(a_rows), np.concatenate(g_rows)

    a_mat, _ = rows(q, v)
    if weld:
        v = v - np.linalg.pinv(a_mat) @ (a_mat @ v)
    a_mat, gamma = rows(q, v)
    placements = {name: {"translation": lst(data.oMf[fid].translation), "rotation": lst(data.oMf[fid].rotation)} for name, fid in frames.items()}
    m = pin.crba(model, data, q)
    m = np.triu(m) + np.triu(m, 1).T
    nle = pin.nonLinearEffects(model, data, q, v)
    n, k = model.nv, a_mat.shape[0]
    kkt = np.block([[m, -a_mat.T], [a_mat, np.zeros((k, k))]])
    sol = np.linalg.solve(kkt, np.concatenate([tau - nle, -gamma]))
    qdd, lam = sol[:n], sol[n:]
    # the same by the projection: lambda = (A M^-1 A^T)^-1 (-gamma - A M^-1 (tau - nle))
    mi = np.linalg.inv(m)
    lam_p = np.linalg.solve(a_mat @ mi @ a_mat.T, -gamma - a_mat @ mi @ (tau - nle))
    assert np.allclose(lam, lam_p, atol=1e-9), "KKT and projection disagree"
    return {
        "q": lst(q), "v": lst(v), "tau": lst(tau), "frames": placements,
        "constraint_jacobian": lst(a_mat), "adot_v": lst(gamma), "nle": lst(nle),
        "qdd": lst(qdd), "lambda": lst(lam), "constraint_force": lst(a_mat.T @ lam),
    }


def contacts(spec):
    """`points:PATH.urdf:F1,F2,...` or `welds:PATH.urdf:F1,...`: a free-flyer root, frames held."""
    kind, path, names = spec.split(":")
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    data = model.createData()
    frames = {name: model.getFrameId(name) for name in names.split(",")}
    rng = np.random.default_rng([SEED, zlib.crc32((model.name + "-" + kind).encode())])
    samples = [contact_sample(model, data, frames, kind == "welds", rng) for _ in range(SAMPLES)]
    doc = {
        "provenance": f"scripts/joints-oracle.py {kind}:..., pinocchio {pin.__version__}, numpy {np.__version__}, seed [{SEED}, crc32(name-{kind})], free-flyer root (buildModelFromUrdf(path, JointModelFreeFlyer())), KKT from crba/nle/getFrameJacobian/getFrameClassicalAcceleration (LOCAL_WORLD_ALIGNED)",
        "model": model.name, "nq": model.nq, "nv": model.nv, "kind": kind[:-1],
        "frames": list(frames),
        "joints": [{"name": model.names[i], "idx_q": j.idx_q, "idx_v": j.idx_v, "nq": j.nq, "nv": j.nv} for i, j in enumerate(model.joints) if i > 0],
        "samples": samples,
    }
    out = path.rsplit(".", 1)[0] + f"_{kind}.json"
    with open(out, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(f"{out}: nq {model.nq}, nv {model.nv}, {len(frames)} {kind}, {len(samples)} samples")


def main():
    for path in sys.argv[1:]:
        if path.startswith("lock:"):
            locked(path)
            continue
        if path.startswith(("points:", "welds:")):
            contacts(path)
            continue
        if path.startswith("planar:"):
            path = path.removeprefix("planar:")
            model, frames = urdf_planar(path)
            data = model.createData()
            rng = np.random.default_rng([SEED, zlib.crc32((model.name + "-planar").encode())])
            samples = [sample(model, data, frames, rng) for _ in range(SAMPLES)]
            write(path.rsplit(".", 1)[0] + "_planar.urdf", model, samples, "planar root (buildModelFromUrdf(path, JointModelPlanar()))")
            continue
        if path.endswith(".urdf"):
            model, frames = urdf_free_flyer(path)
            data = model.createData()
            rng = np.random.default_rng([SEED, zlib.crc32(model.name.encode())])
            samples = [sample(model, data, frames, rng) for _ in range(SAMPLES)]
            write(path, model, samples, "free-flyer root (buildModelFromUrdf(path, JointModelFreeFlyer()))")
            continue
        with open(path, "rb") as f:
            desc = tomllib.load(f)
        # one stream per model, so that a file's samples do not depend on the others given
        rng = np.random.default_rng([SEED, zlib.crc32(desc["name"].encode())])
        model, frames = build(desc)
        model.name = desc["name"]
        data = model.createData()
        samples = [sample(model, data, frames, rng) for _ in range(SAMPLES)]
        write(path, model, samples, "built joint by joint from the TOML")


def write(path, model, samples, how):
    doc = {
        "provenance": f"scripts/joints-oracle.py, pinocchio {pin.__version__}, numpy {np.__version__}, seed [{SEED}, crc32(name)], {how}",
        "model": model.name,
        "nq": model.nq,
        "nv": model.nv,
        "joints": [{"name": model.names[i], "idx_q": j.idx_q, "idx_v": j.idx_v, "nq": j.nq, "nv": j.nv} for i, j in enumerate(model.joints) if i > 0],
        "samples": samples,
    }
    out = path.rsplit(".", 1)[0] + ".json"
    with open(out, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(f"{out}: nq {model.nq}, nv {model.nv}, {len(samples)} samples")


if __name__ == "__main__":
    main()
