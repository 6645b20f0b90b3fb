//! Issue 12 §3 (scenario side): `[solver] method = "hqp"` in CLIK with inequality tasks
//! (`position` with bounds, `plane`, `distance`, `joint_limits`).

use nullspace::io::scenario;
use nullspace::redundancy::clik::{self, ClikRun};
use nullspace::redundancy::hqp_tasks::InequalityState;
use nullspace::{Data, kinematics};

/// The panda's hand driven down to z = 0.2 m (pose target) with a posture task below; the
/// elbow (origin of panda_link4) must stay above the plane z ≥ ELBOW_Z.
const PANDA: &str = r#"
format = "nullspace-scenario"
version = 1
name = "panda_elbow_plane"
model = "builtin:panda"
[model_options]
lock = { panda_finger_joint1 = 0.0 }
[parameters]
zmin = 0.5
[[tasks]]
name = "hand"
type = "pose"
frame = "panda_hand_tcp"
target = [0.75, 0.0, 0.1, 3.14159265, 0.0, 0.0]
gain = 4.0
[[tasks]]
name = "elbow"
type = "plane"
frame = "panda_link4"
normal = [0, 0, 1]
offset = "zmin"
gain = 20.0
[[tasks]]
name = "posture"
type = "joint"
target = [0, -0.3, 0, -2.0, 0, 1.8, 0.8]
gain = 1.0
[stack]
levels = [["elbow"], ["hand"], ["posture"]]
[solver]
method = "METHOD"
[initial]
q = [0, -0.3, 0, -2.0, 0, 1.8, 0.8]
[clik]
duration = 2.0
dt = 0.002
"#;

fn panda(method: &str, zmin: f64) -> scenario::Scenario {
    let text = PANDA.replace("METHOD", method).replace("zmin = 0.5", &format!("zmin = {zmin}"));
    let file = scenario::parse(&text, "panda.toml").unwrap();
    scenario::build(file, "panda.toml", None, &[]).unwrap()
}

/// z of panda_link4's origin at every recorded sample.
fn elbow_heights(sc: &scenario::Scenario, run: &ClikRun) -> Vec<f64> {
    let f = sc.model.frame_id("panda_link4").unwrap();
    let mut data = Data::new(&sc.model);
    run.samples
        .iter()
        .map(|s| {
            kinematics::forward_kinematics(&sc.model, &mut data, &s.q).unwrap();
            kinematics::frame_placement(&sc.model, &mut data, f).unwrap().translation[2]
        })
        .collect()
}

#[test]
fn probe() {
    let sc = panda("hqp", 0.6);
    let run = clik::run_scenario(&sc).unwrap();
    let z = elbow_heights(&sc, &run);
    let zmin = z.iter().cloned().fold(f64::INFINITY, f64::min);
    eprintln!("hqp: z0 {} zmin {} resid {:?} last slacks {:?} states {:?}", z[0], zmin, run.residuals(), run.samples.last().unwrap().slacks, run.samples.last().unwrap().inequalities);
    let mut f = scenario::parse(&PANDA.replace("METHOD", "exact"), "p").unwrap();
    f.tasks.remove(1);
    f.stack = None;
    let ex = scenario::build(f, "p", None, &[]).unwrap();
    let run = clik::run_scenario(&ex).unwrap();
    let z = elbow_heights(&ex, &run);
    eprintln!("exact: zmin {} resid {:?}", z.iter().cloned().fold(f64::INFINITY, f64::min), run.residuals());
    let _ = InequalityState::Active;
}
