//! Real robot descriptions load (issue 11 §3): non-physical inertias are warnings (kept as
//! given, as Pinocchio keeps them), `Strict` refuses naming every link, `Project` projects;
//! round-off is below an absolute floor; massless coordinates are warned; mimic chains lock
//! as a whole; `<limit>` without bounds reads as urdfdom reads it; xacro is named.

use crate::common::*;
use nalgebra::{Matrix3, Vector3};
use nullspace::io::LoadedDescription;
use nullspace::kinematics;
use nullspace::model::WarningKind;
use nullspace::model::description::InertiaPolicy;
use nullspace::rng::SplitMix64;
use nullspace::spatial::SpatialInertia;
use nullspace::{Data, Model, dynamics, io};

fn fixture_path(name: &str) -> String {
    data_path(&format!("vendor_loading/{name}"))
        .to_string_lossy()
        .into_owned()
}

fn load(name: &str) -> LoadedDescription {
    io::load_description(&fixture_path(name)).unwrap()
}

fn with_policy(name: &str, policy: InertiaPolicy) -> nullspace::Result<Model> {
    let mut d = load(name);
    d.description.inertia_policy = policy;
    d.build()
}

#[test]
fn non_physical_inertias_are_warnings_listing_every_link_with_line_and_moments() {
    let model = load("nonphysical.urdf").build().unwrap();
    let w: Vec<_> = model
        .warnings()
        .iter()
        .filter(|w| w.kind == WarningKind::NonPhysicalInertia)
        .collect();
    let names: Vec<&str> = w.iter().map(|w| w.element.as_str()).collect();
    // every bad link at once, in file order; the icub round-off link is not among them
    assert_eq!(
        names,
        [
            "link 'base'",
            "link 'upper_arm'",
            "link 'forearm'",
            "link 'foot'"
        ],
        "{:#?}",
        model.warnings()
    );
    let lines: Vec<Option<usize>> = w.iter().map(|w| w.line).collect();
    assert_eq!(lines, [Some(6), Some(21), Some(29), Some(37)]);
    // principal moments as given: the PR2 sensor mount is (1e-3, 1e-3, 1e-2)
    let m = w[1].principal_moments.unwrap();
    assert_close("upper_arm moments", &m, &[1e-3, 1e-3, 1e-2], 1e-15);
    assert!(w[1].message.contains("triangle inequality"), "{}", w[1]);
    assert!(w[2].message.contains("positive semi-definite"), "{}", w[2]);
    assert!(w[3].message.contains("zero mass"), "{}", w[3]);
    // the root's dummy inertia cannot matter, and the warning says so; the others can
    assert!(w[0].message.contains("fixed base"), "{}", w[0]);
    assert!(!w[1].message.contains("fixed base"), "{}", w[1]);
    // kept as given: body 2 is upper_arm alone, with its URDF inertia unchanged
    let i = &model.bodies()[2].inertia;
    assert_eq!(model.bodies()[2].links, ["upper_arm"]);
    assert_eq!(
        i.inertia_com,
        Matrix3::from_diagonal(&Vector3::new(1e-3, 1e-3, 1e-2))
    );
}

#[test]
fn non_physical_inertias_kept_as_given_match_pinocchio() {
    let model = load("nonphysical.urdf").build().unwrap();
    let oracle = fixture("vendor_loading/nonphysical_pinocchio.json");
    let mut data = Data::new(&model);
    for s in oracle["states"].as_array().unwrap() {
        let (q, v, a) = (vecf(&s["q"]), vecf(&s["v"]), vecf(&s["a"]));
        let b = dynamics::crba(&model, &mut data, &q).unwrap().clone();
        assert_mat_close("crba", &b, &matf(&s["crba"]), 1e-12);
        let tau = dynamics::rnea(&model, &mut data, &q, &v, &a)
            .unwrap()
            .to_vec();
        assert_close("rnea", &tau, &vecf(&s["rnea"]), 1e-12);
        let nle = dynamics::nonlinear_effects(&model, &mut data, &q, &v)
            .unwrap()
            .to_vec();
        assert_close("nle", &nle, &vecf(&s["nle"]), 1e-12);
    }
}

#[test]
fn strict_refuses_naming_every_bad_link() {
    let e = with_policy("nonphysical.urdf", InertiaPolicy::Strict)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("link 'base' (line 6): invalid inertia"),
        "{e}"
    );
    for other in [
        "'upper_arm' (line 21)",
        "'forearm' (line 29)",
        "'foot' (line 37)",
    ] {
        assert!(e.contains(other), "{other} missing: {e}");
    }
    assert!(!e.contains("shoulder"), "round-off is not an error: {e}");
}

#[test]
fn project_replaces_each_bad_inertia_by_a_physical_one_and_converts_losslessly() {
    let kept = load("nonphysical.urdf").build().unwrap();
    let model = with_policy("nonphysical.urdf", InertiaPolicy::Project).unwrap();
    let projected: Vec<_> = model
        .warnings()
        .iter()
        .filter(|w| w.kind == WarningKind::ProjectedInertia)
        .collect();
    assert_eq!(projected.len(), 4, "{:#?}", model.warnings());
    for b in model.bodies() {
        assert!(b.inertia.validate().is_ok(), "{:?}", b);
    }
    // the good link (hand, body 5) and the masses are untouched
    assert_eq!(model.bodies()[5].inertia, kept.bodies()[5].inertia);
    for (a, b) in model.bodies().iter().zip(kept.bodies()) {
        assert_eq!(a.inertia.mass, b.inertia.mass);
    }
    // PR2's (1e-3, 1e-3, 1e-2): Σ = diag(5e-3, 5e-3, −4e-3) clamps to diag(5e-3, 5e-3, 0)
    let m = model.bodies()[2].inertia.principal_moments();
    assert_close("projected moments", &m, &[5e-3, 5e-3, 1e-2], 1e-15);
    // the massless foot keeps no rotational inertia
    assert_eq!(model.bodies()[4].inertia.inertia_com, Matrix3::zeros());
    // written as TOML, the projected model reads back the same and without warnings
    let text = io::toml::model_to_string(&model).unwrap();
    let again = io::toml::parse(&text, "p.toml").unwrap().build().unwrap();
    assert!(
        again
            .warnings()
            .iter()
            .all(|w| w.kind != WarningKind::NonPhysicalInertia)
    );
    for (a, b) in again.bodies().iter().zip(model.bodies()) {
        assert!((a.inertia.inertia_com - b.inertia.inertia_com).amax() < 1e-15);
    }
}

#[test]
fn nearest_physical_leaves_physical_inertias_alone_and_is_idempotent() {
    let mut rng = SplitMix64::new(17);
    for k in 0..200 {
        // a random physical inertia: Σ = Σ m r rᵀ of a few point masses, I = tr Σ − Σ
        let mut sigma = Matrix3::zeros();
        for _ in 0..3 {
            let r = Vector3::new(
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
            );
            sigma += r * r.transpose() * rng.uniform(0.0, 2.0);
        }
        let good = SpatialInertia {
            mass: 1.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::identity() * sigma.trace() - sigma,
        };
        assert!(good.validate().is_ok(), "{k}");
        let p = good.nearest_physical();
        assert!((p.inertia_com - good.inertia_com).amax() < 1e-12, "{k}");
        // a random perturbation, possibly non-physical, projects to a physical one, once
        let noise = Matrix3::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let bad = SpatialInertia {
            inertia_com: good.inertia_com + (noise + noise.transpose()),
            ..good
        };
        let p = bad.nearest_physical();
        assert!(
            p.validate().is_ok(),
            "{k}: {:?} → {:?}",
            bad.principal_moments(),
            p.principal_moments()
        );
        assert!(
            (p.nearest_physical().inertia_com - p.inertia_com).amax() < 1e-12,
            "{k}"
        );
    }
}

#[test]
fn round_off_inertias_are_below_the_absolute_floor() {
    // iCub's head: ixz = 2.4e-35 on a zero inertia was "not positive semi-definite"
    let dust = SpatialInertia::from_urdf(
        1.33687,
        &nullspace::spatial::Transform::identity(),
        [0.0, 0.0, 2.40741e-35, 0.0, 0.0, 0.0],
    );
    assert!(dust.validate().is_ok());
    // a zero-mass link with round-off inertia is massless, not an error
    let ghost = SpatialInertia::from_urdf(
        0.0,
        &nullspace::spatial::Transform::identity(),
        [1e-20, 0.0, 0.0, 1e-20, 0.0, 1e-20],
    );
    assert!(ghost.validate().is_ok());
    // but a defect above the floor is still seen, however small the link
    let tiny = SpatialInertia::from_urdf(
        1e-6,
        &nullspace::spatial::Transform::identity(),
        [1e-9, 0.0, 0.0, 1e-9, 0.0, 3e-9],
    );
    assert!(tiny.validate().is_err());
    let model = load("nonphysical.urdf").build().unwrap();
    assert!(
        model
            .warnings()
            .iter()
            .all(|w| !w.element.contains("shoulder"))
    );
}

#[test]
fn massless_moving_bodies_are_warned_per_coordinate() {
    let model = load("massless_fingers.urdf").build().unwrap();
    let w: Vec<_> = model
        .warnings()
        .iter()
        .filter(|w| w.kind == WarningKind::MasslessBody)
        .collect();
    let names: Vec<&str> = w.iter().map(|w| w.element.as_str()).collect();
    assert_eq!(
        names,
        ["coordinate 'finger_a_joint'", "coordinate 'finger_b_joint'"]
    );
    assert!(
        w[0].message.contains("finger_a") && w[0].message.contains("singular"),
        "{}",
        w[0]
    );
    // the arm coordinates move mass: no warning for them, and none on a model with mass
    assert!(builtin_warnings("panda").is_empty());
    // a mimic follower sharing its leader's coordinate: warned once, on the coordinate
    let mut d = load("massless_fingers.urdf");
    let follower = d
        .description
        .joints
        .iter_mut()
        .find(|j| j.name == "finger_b_joint")
        .unwrap();
    follower.mimic = Some(nullspace::model::description::MimicDescription {
        joint: "finger_a_joint".into(),
        multiplier: None,
        offset: None,
    });
    let model = d.build().unwrap();
    let w: Vec<_> = model
        .warnings()
        .iter()
        .filter(|w| w.kind == WarningKind::MasslessBody)
        .collect();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].message.contains("finger_a, finger_b"), "{}", w[0]);
}

fn builtin_warnings(name: &str) -> Vec<nullspace::model::ModelWarning> {
    nullspace::builtin::load(name).unwrap().warnings().to_vec()
}

/// The placement of `frame` in `model` at q, as (translation, rotation).
fn placement(model: &Model, q: &[f64], frame: &str) -> (Vector3<f64>, Matrix3<f64>) {
    let mut data = Data::new(model);
    kinematics::forward_kinematics(model, &mut data, q).unwrap();
    let m = kinematics::frame_placement(model, &data, model.frame_id(frame).unwrap()).unwrap();
    (m.translation, m.rotation)
}

#[test]
fn locking_any_joint_of_a_mimic_chain_locks_the_whole_chain() {
    // c = −3 b + 0.2, b = 2 a + 0.1
    let free = load("mimic_chain.urdf").build().unwrap();
    assert_eq!(free.coordinate_names(), ["a", "w"]);
    let a = 0.3;
    let b = 2.0 * a + 0.1;
    let c = -3.0 * b + 0.2;
    for (joint, value) in [("a", a), ("b", b), ("c", c)] {
        let mut d = load("mimic_chain.urdf");
        d.description.locked.insert(joint.into(), value);
        let locked = d.build().unwrap_or_else(|e| panic!("--lock {joint}: {e}"));
        assert_eq!(locked.coordinate_names(), ["w"], "--lock {joint}");
        for w in [-0.4, 0.7] {
            for frame in ["la", "lb", "lc", "lw"] {
                let (p0, r0) = placement(&free, &[a, w], frame);
                let (p1, r1) = placement(&locked, &[w], frame);
                assert!(
                    (p0 - p1).amax() < 1e-12 && (r0 - r1).amax() < 1e-12,
                    "--lock {joint}: {frame}"
                );
            }
        }
        let notes = locked.notes().join("\n");
        for other in ["a", "b", "c"].iter().filter(|o| **o != joint) {
            assert!(
                notes.contains(&format!("'{other}' at")),
                "--lock {joint}: {notes}"
            );
        }
    }
    // two locks that contradict the coupling are refused, naming the joint
    let mut d = load("mimic_chain.urdf");
    d.description.locked.insert("a".into(), a);
    d.description.locked.insert("c".into(), c + 0.5);
    let e = d.build().unwrap_err().to_string();
    assert!(e.contains("joint 'c'") && e.contains("mimics 'b'"), "{e}");
    // consistent ones are fine
    let mut d = load("mimic_chain.urdf");
    d.description.locked.insert("a".into(), a);
    d.description.locked.insert("c".into(), c);
    assert_eq!(d.build().unwrap().nq(), 1);
}

#[test]
fn limit_without_lower_or_upper_reads_zero_as_urdfdom() {
    let model = load("limit_without_bounds.urdf").build().unwrap();
    let j = |n: &str| model.joints()[model.joint_index(n).unwrap()].limits;
    // revolute: [0, 0], as urdfdom and Pinocchio (Pinocchio 4.1 reads lower = upper = 0)
    assert_eq!((j("wheel_joint").lower, j("wheel_joint").upper), (0.0, 0.0));
    assert_eq!(j("wheel_joint").velocity, 20.0);
    // continuous: no position limits at all
    assert!(j("caster_joint").lower.is_infinite() && j("caster_joint").upper.is_infinite());
    // prismatic with only upper: lower 0
    assert_eq!(
        (j("slider_joint").lower, j("slider_joint").upper),
        (0.0, 0.3)
    );
    let notes = model.notes().join("\n");
    assert!(
        notes.contains("joint 'wheel_joint' (line 9): <limit> has no lower and upper"),
        "{notes}"
    );
    assert!(
        notes.contains("joint 'slider_joint' (line 11): <limit> has no lower"),
        "{notes}"
    );
    assert!(!notes.contains("caster_joint"), "{notes}");
}

#[test]
fn xacro_input_is_named_as_xacro() {
    let expect = |text: &str, source: &str| {
        let e = io::urdf::parse(text, source)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("this is a xacro file: run xacro first"),
            "{source}: {e}"
        );
        e
    };
    // the fixture: declared namespace, <xacro:property> on line 4
    let text = std::fs::read_to_string(fixture_path("arm.urdf.xacro")).unwrap();
    let e = expect(&text, "arm.urdf.xacro");
    assert!(e.contains(":4:") && e.contains("<xacro:property>"), "{e}");
    let e = io::load_model(&fixture_path("arm.urdf.xacro"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("run xacro first"), "{e}");
    // undeclared prefix: malformed XML, still named
    expect(
        "<robot name=\"r\">\n<xacro:include filename=\"a.xacro\"/>\n</robot>",
        "r.urdf",
    );
    // a substitution in an attribute, in a file that is otherwise a URDF
    let e = expect(
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><origin xyz=\"${l} 0 0\"/></joint></robot>",
        "r.urdf",
    );
    assert!(e.contains("${l} 0 0") && e.contains(":2:"), "{e}");
    // a generated URDF keeps xmlns:xacro and xacro comments: it loads
    let ok = "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\"><!-- <xacro:macro name=\"x\"/> --><link name=\"a\"/></robot>";
    assert!(io::urdf::parse(ok, "r.urdf").unwrap().build().is_ok());
}
