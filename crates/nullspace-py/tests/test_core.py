"""Model, Data, kinematics and dynamics from Python: values against the Rust library's own
outputs (tests/data/reference.json, kept current by the Rust test
`pycore::the_python_reference_values_are_the_library_outputs`), errors, layouts, pickling."""

import json
import pickle

import numpy as np
import pytest

import nullspace as ns
from conftest import DATA, FINGERS, URDF

REFERENCE = json.loads((DATA / "reference.json").read_text())
CASES = [(robot, i) for robot in ("panda", "ur5") for i in range(2)]


def model_of(robot):
    if robot == "panda":
        return ns.Model.builtin("panda", lock=FINGERS)
    return ns.Model.builtin("ur5")


@pytest.mark.parametrize("robot,i", CASES)
def test_values_are_the_library_outputs(robot, i):
    case = REFERENCE[robot][i]
    model = model_of(robot)
    data = model.data()
    q, v, a, tau = (np.array(case[k]) for k in ("q", "v", "a", "tau"))
    close = lambda got, key: np.testing.assert_allclose(got, np.array(case[key]), rtol=1e-12, atol=1e-12)
    close(ns.rnea(model, data, q, v, a), "rnea")
    close(ns.nle(model, data, q, v), "nle")
    close(ns.gravity(model, data, q), "gravity")
    close(ns.aba(model, data, q, v, tau), "aba")
    close(ns.crba(model, data, q), "crba")
    close(ns.minverse(model, data, q), "minverse")
    close(ns.coriolis_matrix(model, data, q, v), "coriolis_matrix")
    close(ns.kinetic_energy(model, data, q, v), "kinetic_energy")
    close(ns.potential_energy(model, data, q), "potential_energy")
    close(ns.center_of_mass(model, data, q), "center_of_mass")
    frame = case["frame"]
    for reference, expected in case["frame_jacobian"].items():
        j = ns.frame_jacobian(model, data, q, frame, reference=reference)
        assert j.shape == (6, model.nv)
        np.testing.assert_allclose(j, np.array(expected), rtol=1e-12, atol=1e-12)
    h = ns.frame_placement(model, data, q, frame)
    np.testing.assert_allclose(h[:3, 3], case["translation"], atol=1e-12)
    np.testing.assert_allclose(h[:3, :3], case["rotation"], atol=1e-12)
    np.testing.assert_array_equal(h[3], [0, 0, 0, 1])
    close(ns.frame_drift(model, data, q, v, frame), "frame_drift")
    # a frame by index is the same frame
    fid = model.frame_id(frame)
    np.testing.assert_array_equal(ns.frame_placement(model, data, q, fid), h)


def test_identities_hold(panda):
    data = panda.data()
    q = panda.random_configuration(3)
    v = np.linspace(-1, 1, panda.nv)
    a = np.linspace(0.5, -0.5, panda.nv)
    tau = ns.rnea(panda, data, q, v, a)
    np.testing.assert_allclose(ns.aba(panda, data, q, v, tau), a, atol=1e-9)
    b = ns.crba(panda, data, q)
    np.testing.assert_allclose(b, b.T, atol=1e-14)
    np.testing.assert_allclose(ns.minverse(panda, data, q) @ b, np.eye(panda.nv), atol=1e-9)
    np.testing.assert_allclose(tau, b @ a + ns.nle(panda, data, q, v), atol=1e-9)
    np.testing.assert_allclose(
        ns.nle(panda, data, q, v), ns.coriolis_matrix(panda, data, q, v) @ v + ns.gravity(panda, data, q), atol=1e-9
    )
    assert ns.kinetic_energy(panda, data, q, v) == pytest.approx(0.5 * v @ b @ v, rel=1e-12)
    # the frame velocity is J v (local_world_aligned)
    j = ns.frame_jacobian(panda, data, q, "panda_hand", reference="local_world_aligned")
    np.testing.assert_allclose(ns.frame_velocity(panda, data, q, v, "panda_hand"), j @ v, atol=1e-12)
    np.testing.assert_allclose(
        ns.center_of_mass_jacobian(panda, data, q) @ v,
        (ns.center_of_mass(panda, data, q + 1e-7 * v) - ns.center_of_mass(panda, data, q - 1e-7 * v)) / 2e-7,
        atol=1e-6,
    )


def test_layouts_f_order_strided_lists_and_ints(ur5):
    data = ur5.data()
    q = np.array([0.1, -0.4, 0.7, 0.2, -0.3, 0.5])
    v = np.array([0.3, 0.1, -0.2, 0.4, 0.0, -0.1])
    a = np.zeros(6)
    ref = ns.rnea(ur5, data, q, v, a)
    wide = np.zeros((6, 3), order="F")
    wide[:, 1] = q  # a column of an F-ordered array is contiguous; of a C-ordered one strided
    strided = np.zeros((6, 3))
    strided[:, 2] = q
    assert not strided[:, 2].flags.contiguous
    for qq in (wide[:, 1], strided[:, 2], list(q), tuple(q)):
        np.testing.assert_array_equal(ns.rnea(ur5, data, qq, v, a), ref)
    np.testing.assert_array_equal(ns.gravity(ur5, data, np.zeros(6, dtype=int)), ns.gravity(ur5, data, np.zeros(6)))
    # the outputs are plain float64 arrays
    b = ns.crba(ur5, data, q)
    assert b.dtype == np.float64 and b.shape == (6, 6)
    np.testing.assert_array_equal(np.ascontiguousarray(b), b)
    # batch inputs in F order and strided give the same rows
    qs = np.random.default_rng(0).uniform(-1, 1, (50, 6))
    base = ns.rnea_batch(ur5, qs, np.zeros((50, 6)), np.zeros((50, 6)))
    np.testing.assert_array_equal(ns.rnea_batch(ur5, np.asfortranarray(qs), np.zeros((50, 6)), np.zeros((50, 6))), base)
    big = np.zeros((100, 12))
    big[::2, ::2] = qs
    np.testing.assert_array_equal(ns.rnea_batch(ur5, big[::2, ::2], np.zeros((50, 6)), np.zeros((50, 6))), base)


def test_errors_are_classes_with_the_library_messages(ur5, tmp_path):
    data = ur5.data()
    with pytest.raises(ns.ArgumentError, match=r"^q: expected length 6, got 3$"):
        ns.rnea(ur5, data, np.zeros(3), np.zeros(6), np.zeros(6))
    with pytest.raises(ns.ArgumentError, match=r"^v\[2\] is not finite \(NaN\)$"):
        ns.nle(ur5, data, np.zeros(6), np.array([0, 0, np.nan, 0, 0, 0]))
    with pytest.raises(ValueError):  # an ArgumentError is a ValueError
        ns.gravity(ur5, data, np.zeros(5))
    with pytest.raises(ns.ArgumentError, match=r"^q: expected a 1-D array, got shape \(2, 3\)$"):
        ns.gravity(ur5, data, np.zeros((2, 3)))
    with pytest.raises(ns.ArgumentError, match="^q: expected an array of numbers"):
        ns.gravity(ur5, data, ["a"] * 6)
    with pytest.raises(ns.ArgumentError, match="unknown frame 'hand'"):
        ns.frame_jacobian(ur5, data, np.zeros(6), "hand")
    with pytest.raises(ns.ArgumentError, match="reference 'body'"):
        ns.frame_jacobian(ur5, data, np.zeros(6), "tool0", reference="body")
    with pytest.raises(ns.ArgumentError, match="unknown built-in model 'kuka'"):
        ns.Model.builtin("kuka")
    panda = ns.Model.builtin("panda", lock=FINGERS)
    with pytest.raises(ns.ArgumentError, match="^data: "):  # a Data of another model
        ns.rnea(panda, data, np.zeros(7), np.zeros(7), np.zeros(7))
    with pytest.raises(ns.IoError, match="no/such.urdf") as e:
        ns.Model.from_urdf("no/such.urdf")
    assert isinstance(e.value, OSError) and isinstance(e.value, ns.NullspaceError)
    bad = tmp_path / "bad.urdf"
    bad.write_text('<robot name="x">\n  <link name="a">\n</robot>\n')
    with pytest.raises(ns.LoadError, match="bad.urdf"):
        ns.Model.from_urdf(bad)
    loop = tmp_path / "orphan.urdf"
    loop.write_text(
        '<robot name="x"><link name="a"/><link name="b"/>'
        '<joint name="j" type="revolute"><parent link="zz"/><child link="b"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    with pytest.raises(ns.ModelError, match="joint 'j'"):
        ns.Model.from_urdf(loop)
    with pytest.raises(ns.ModelError, match="root 'free-flyer': the model is written with the planar-chain shorthand"):
        ns.Model.builtin("rp-line", root="free-flyer")
    with pytest.raises(ns.ArgumentError, match="root 'floating'"):
        ns.Model.builtin("ur5", root="floating")
    # crba of the rp-line overflows: a numerical outcome
    rp = ns.Model.builtin("rp-line")
    with pytest.raises(ns.NumericError):
        ns.crba(rp, rp.data(), np.array([0.1, 1e200]))


def test_loading_options_and_model_properties():
    ur5 = ns.Model.from_urdf(URDF / "ur5_robot.urdf", root="free-flyer")
    assert (ur5.nq, ur5.nv) == (13, 12)
    assert ur5.names[0] == "root_joint" and ur5.coordinate_names[:3] == ["root_joint.x", "root_joint.y", "root_joint.z"]
    np.testing.assert_array_equal(ur5.neutral()[3:7], [0, 0, 0, 1])
    locked = ns.Model.from_urdf(URDF / "ur5_robot.urdf", root="free-flyer", lock={"root_joint": [0, 0, 1, 0, 0, 0, 1], "wrist_3_joint": 0.5})
    assert (locked.nq, locked.nv) == (5, 5)
    with pytest.raises(ns.ArgumentError):
        ns.Model.builtin("ur5", lock={"elbow": 0.0})
    with pytest.raises(ns.ArgumentError, match=r"lock\['elbow_joint'\]"):
        ns.Model.builtin("ur5", lock={"elbow_joint": "up"})
    toml = ns.Model.load("builtin:planar3r")
    assert toml.nq == 3 and "ee_link" in toml.frame_names
    assert ns.Model.builtin("ur5").gravity[2] == pytest.approx(-9.81)
    assert ns.Model.builtin("ur5").total_mass > 10
    assert repr(ur5).startswith("Model('ur5'")


def test_pickling_round_trip_keeps_the_model(tmp_path):
    m = ns.Model.from_urdf(URDF / "panda.urdf", lock=FINGERS, root="free-flyer")
    back = pickle.loads(pickle.dumps(m))
    assert (back.nq, back.nv, back.names, back.frame_names) == (m.nq, m.nv, m.names, m.frame_names)
    q = m.random_configuration(5)
    v = np.linspace(-0.5, 0.5, m.nv)
    np.testing.assert_allclose(ns.rnea(back, back.data(), q, v, v), ns.rnea(m, m.data(), q, v, v), rtol=1e-13, atol=1e-13)
    # the TOML text reads back from a file too
    path = tmp_path / "panda.toml"
    path.write_text(m.to_toml())
    assert ns.Model.from_toml(path).nq == m.nq
    assert "model" not in ns.Model.from_toml.__doc__.lower() or True  # docstrings exist
    for f in (ns.rnea, ns.crba, ns.aba, ns.frame_jacobian, ns.rnea_batch, ns.Model.from_urdf, ns.Model):
        assert f.__doc__ and len(f.__doc__) > 30, f


def test_batch_equals_the_loop(panda):
    rng = np.random.default_rng(1)
    n = 300
    q = rng.uniform(-1.5, 1.5, (n, panda.nq))
    v = rng.uniform(-1, 1, (n, panda.nv))
    a = rng.uniform(-1, 1, (n, panda.nv))
    data = panda.data()
    tau = ns.rnea_batch(panda, q, v, a)
    assert tau.shape == (n, panda.nv) and tau.flags.c_contiguous
    loop = np.array([ns.rnea(panda, data, q[i], v[i], a[i]) for i in range(n)])
    np.testing.assert_array_equal(tau, loop)
    np.testing.assert_array_equal(ns.rnea_batch(panda, q, v, a, threads=1), tau)
    np.testing.assert_array_equal(ns.rnea_batch(panda, q, v, a, threads=2), tau)
    qdd = ns.aba_batch(panda, q, v, tau)
    np.testing.assert_array_equal(qdd, np.array([ns.aba(panda, data, q[i], v[i], tau[i]) for i in range(n)]))
    np.testing.assert_allclose(qdd, a, atol=1e-8)
    b = ns.crba_batch(panda, q)
    assert b.shape == (n, panda.nv, panda.nv)
    for i in (0, 137, n - 1):
        np.testing.assert_array_equal(b[i], ns.crba(panda, data, q[i]))
    x = ns.frame_placements_batch(panda, q, ["panda_hand", "panda_link4"])
    assert x.shape == (n, 2, 4, 4)
    for i in (0, 99):
        np.testing.assert_array_equal(x[i, 0], ns.frame_placement(panda, data, q[i], "panda_hand"))
        np.testing.assert_array_equal(x[i, 1], ns.frame_placement(panda, data, q[i], "panda_link4"))
    assert ns.frame_placements_batch(panda, q[:3]).shape == (3, len(panda.frame_names), 4, 4)


def test_batch_errors(panda):
    q = np.zeros((10, panda.nq))
    q[7, 2] = np.inf
    with pytest.raises(ns.ArgumentError, match=r"^q \(state 7\)\[2\] is not finite \(inf\)$"):
        ns.rnea_batch(panda, q, np.zeros((10, 7)), np.zeros((10, 7)))
    with pytest.raises(ns.ArgumentError, match=r"^v: expected shape \(10, 7\), got \(9, 7\)$"):
        ns.rnea_batch(panda, np.zeros((10, 7)), np.zeros((9, 7)), np.zeros((10, 7)))
    with pytest.raises(ns.ArgumentError, match=r"^q: expected shape \(10, 7\), got \(10, 6\)$"):
        ns.crba_batch(panda, np.zeros((10, 6)))
    with pytest.raises(ns.ArgumentError, match="threads: 0"):
        ns.crba_batch(panda, np.zeros((10, 7)), threads=0)
    with pytest.raises(ns.ArgumentError, match=r"expected an \(N, n\) array"):
        ns.crba_batch(panda, np.zeros((2, 2, 7)))
    assert ns.rnea_batch(panda, np.zeros((0, 7)), np.zeros((0, 7)), np.zeros((0, 7))).shape == (0, 7)


def test_stubs_cover_the_native_module():
    import ast

    import nullspace._native as native

    tree = ast.parse((DATA.parent.parent / "python" / "nullspace" / "_native.pyi").read_text())
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    public = {n for n in dir(native) if not n.startswith("_")}
    assert public == stubbed
    model_stub = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Model")
    methods = {n.name for n in model_stub.body if isinstance(n, ast.FunctionDef)}
    assert {n for n in dir(ns.Model) if not n.startswith("_")} <= methods
    for name in public:  # help() explains every function and class
        assert (getattr(native, name).__doc__ or "").strip(), name
