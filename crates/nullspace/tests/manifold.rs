//! Issue 13 §1: stepping on the manifold. The simulation of a model with a free-flyer (a
//! free-floating body under gravity against its analytic trajectory, with every integrator)
//! and CLIK on floating and planar bases (`q ← q ⊕ Δt q̇`: a Solo12 foot reaching its target
//! with the quaternion kept unit; a mobile ur5 reaching past its arm's range).

use crate::common::data_path;
use nullspace::io::scenario;
use nullspace::kinematics;
use nullspace::redundancy::{PrioritySettings, clik};
use nullspace::sim::constrained::SimOutcome;
use nullspace::{Data, Model};

fn build(text: &str) -> nullspace::Result<scenario::Scenario> {
    let dir = data_path("joints");
    scenario::build(scenario::parse(text, "s.toml")?, "s.toml", Some(&dir), &[])
}

fn free_fall(integrator: &str) -> String {
    format!(
        r#"format = "nullspace-scenario"
version = 1
name = "fall"
model = "free_body.toml"
[initial]
q = [0, 0, 1, 0, 0, 0, 1]
v = [1, 0, 0.5, 0, 0, 2]
[input]
type = "constant"
u = [0, 0, 0, 0, 0, 0]
[simulation]
integrator = "{integrator}"
dt = 0.001
duration = 1.0
sample_dt = 0.1
"#
    )
}

/// A body spinning about a principal axis and thrown: p(t) = p0 + ṗ0 t + ½ g t², R(t) = Rz(ω t)
/// (the body-frame linear velocity turns with the body; the integrators step q on SE(3)).
#[test]
fn a_free_floating_body_falls_with_the_analytic_trajectory() {
    for (integrator, tol) in [("rk4", 1e-10), ("rk45", 1e-7), ("symplectic_euler", 2e-2)] {
        let sc = build(&free_fall(integrator)).unwrap();
        assert!(!sc.model.is_euclidean());
        let run = nullspace::io::run::simulate(&sc, &mut |_| {}).unwrap();
        assert_eq!(run.summary.outcome, SimOutcome::Completed, "{integrator}");
        assert_eq!(run.samples.len(), 11);
        for s in &run.samples {
            let t = s.t;
            let want = [
                t,
                0.0,
                1.0 + 0.5 * t - 0.5 * 9.81 * t * t,
                0.0,
                0.0,
                t.sin(),
                t.cos(),
            ];
            let err =
                s.q.iter()
                    .zip(want)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
            assert!(
                err < tol,
                "{integrator} t = {t}: q = {:?}, want {want:?}",
                s.q
            );
            let norm = s.q[3..].iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!(
                (norm - 1.0).abs() < 1e-12,
                "{integrator}: |quaternion| = {norm}"
            );
        }
        // energy is conserved (no input, no friction)
        assert!(
            run.summary.energy_drift < tol.max(1e-9),
            "{integrator}: {}",
            run.summary.energy_drift
        );
    }
}

#[test]
fn a_pd_input_on_a_floating_model_takes_its_target_in_nq_coordinates() {
    // issue 13 §1 (floating): PD inputs now run on multi-DoF models (q_d ⊖ q by
    // Model::difference, tests/floating.rs); the target is a configuration of nq entries
    let pd = |q: &str| {
        free_fall("rk4").replace(
            "type = \"constant\"\nu = [0, 0, 0, 0, 0, 0]",
            &format!("type = \"pd\"\nkp = [1, 1, 1, 1, 1, 1]\nkd = [1, 1, 1, 1, 1, 1]\nq = [{q}]"),
        )
    };
    let err = |text: &str| match build(text) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    };
    let e = err(&pd("0, 0, 1, 0, 0, 0"));
    assert!(e.contains("input.q") && e.contains('7'), "{e}");
    let e = err(&pd("0, 0, 1, 0, 0, 0, 2"));
    assert!(e.contains("input.q") && e.contains("'root'"), "{e}");
    let sc = build(&pd("0, 0, 1, 0, 0, 0, 1")).unwrap();
    assert_eq!(
        nullspace::io::run::simulate(&sc, &mut |_| {})
            .unwrap()
            .summary
            .outcome,
        SimOutcome::Completed
    );
}

fn foot(model: &Model, q: &[f64], frame: &str) -> [f64; 3] {
    let mut data = Data::new(model);
    kinematics::forward_kinematics(model, &mut data, q).unwrap();
    let m = kinematics::frame_placement(model, &data, model.frame_id(frame).unwrap()).unwrap();
    [m.translation.x, m.translation.y, m.translation.z]
}

/// Solo12 on a free-flyer (model_options.root): CLIK moves the front-left foot by 6 cm while
/// the three other feet hold still; q is stepped on SE(3) × R¹², so the quaternion stays unit.
#[test]
fn clik_on_a_quadruped_base_reaches_the_foot_target_with_a_unit_quaternion() {
    let probe = build(
        r#"format = "nullspace-scenario"
version = 1
name = "probe"
model = "solo12.urdf"
model_options = { root = "free-flyer" }
[[tasks]]
name = "p"
type = "position"
frame = "FL_FOOT"
"#,
    )
    .unwrap();
    assert_eq!((probe.model.nq(), probe.model.nv()), (19, 18));
    // the default initial q is the neutral configuration (identity quaternion)
    assert_eq!(probe.initial_q, probe.model.neutral());
    let p0 = foot(&probe.model, &probe.initial_q, "FL_FOOT");
    let target = [p0[0] + 0.04, p0[1] - 0.03, p0[2] + 0.03];
    let hold =
        |f: &str| format!("[[tasks]]\nname = \"{f}\"\ntype = \"position\"\nframe = \"{f}\"\n");
    let text = format!(
        r#"format = "nullspace-scenario"
version = 1
name = "reach"
model = "solo12.urdf"
model_options = {{ root = "free-flyer" }}
[[tasks]]
name = "fl"
type = "position"
frame = "FL_FOOT"
target = [{}, {}, {}]
gain = 8.0
{}{}{}
[clik]
dt = 0.002
duration = 2.0
"#,
        target[0],
        target[1],
        target[2],
        hold("FR_FOOT"),
        hold("HL_FOOT"),
        hold("HR_FOOT")
    );
    let sc = build(&text).unwrap();
    let run = nullspace::io::run::clik(&sc, &PrioritySettings::default()).unwrap();
    assert_eq!(run.outcome, clik::ClikOutcome::Completed);
    let q = &run.samples.last().unwrap().q;
    let reached = foot(&sc.model, q, "FL_FOOT");
    let err = (0..3)
        .map(|i| (reached[i] - target[i]).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-5, "FL_FOOT at {reached:?}, target {target:?}");
    for s in &run.samples {
        let norm = s.q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(
            (norm - 1.0).abs() < 1e-12,
            "t = {}: |quaternion| = {norm}",
            s.t
        );
    }
    // the base moved and turned (the arm alone does not explain the motion)
    assert!(
        q[..3].iter().any(|x| x.abs() > 1e-4) && q[6] < 1.0 - 1e-9,
        "{q:?}"
    );
    for f in ["FR_FOOT", "HL_FOOT", "HR_FOOT"] {
        let (a, b) = (foot(&sc.model, &sc.initial_q, f), foot(&sc.model, q, f));
        let drift = (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max);
        assert!(drift < 1e-4, "{f} moved by {drift}");
    }
}

/// ur5 on a planar base: a target 1.6 m away (past the arm's 0.85 m reach) is reached by
/// driving the base, with (cos θ, sin θ) kept unit.
#[test]
fn clik_on_a_planar_base_drives_the_base_to_reach() {
    let text = r#"format = "nullspace-scenario"
version = 1
name = "drive"
model = "ur5_robot.urdf"
model_options = { root = "planar" }
[[tasks]]
name = "tool"
type = "position"
frame = "tool0"
target = [1.2, 1.0, 0.4]
gain = 4.0
[initial]
q = [0, 0, 1, 0, 0, -1.2, 1.2, 0, 0, 0]
[clik]
dt = 0.002
duration = 4.0
"#;
    let sc = build(text).unwrap();
    let run = nullspace::io::run::clik(&sc, &PrioritySettings::default()).unwrap();
    assert_eq!(run.outcome, clik::ClikOutcome::Completed);
    let q = &run.samples.last().unwrap().q;
    let p = foot(&sc.model, q, "tool0");
    let err = ((p[0] - 1.2).powi(2) + (p[1] - 1.0).powi(2) + (p[2] - 0.4).powi(2)).sqrt();
    assert!(err < 1e-4, "tool0 at {p:?}");
    assert!(q[0].hypot(q[1]) > 0.3, "the base did not move: {q:?}");
    for s in &run.samples {
        assert!((s.q[2].hypot(s.q[3]) - 1.0).abs() < 1e-12);
    }
}
