//! Issue 12 §3 (scenario side): `[solver] method = "hqp"` in CLIK with inequality tasks
//! (`position` with bounds, `plane`, `distance`, `joint_limits`).

use nullspace::io::scenario;
use nullspace::redundancy::clik::ClikRun;
use nullspace::redundancy::hqp_tasks::InequalityState;
use nullspace::{Data, kinematics};

/// The panda's hand driven down to z = 0.2 m (pose target) with a posture task below; the
/// elbow (origin of panda_link4) must stay above the plane z ≥ ELBOW_Z.
static PANDA: std::sync::LazyLock<String> = std::sync::LazyLock::new(|| {
    include_str!("data/scenarios/panda_elbow_plane.toml")
        .replace("method = \"hqp\"", "method = \"METHOD\"")
        .replace("duration = 1.0", "duration = 2.0")
});

fn panda(method: &str, zmin: f64) -> scenario::Scenario {
    let text = PANDA
        .replace("METHOD", method)
        .replace("zmin = 0.5", &format!("zmin = {zmin}"));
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
            kinematics::frame_placement(&sc.model, &data, f)
                .unwrap()
                .translation[2]
        })
        .collect()
}

fn min(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

fn all_finite(run: &ClikRun) -> bool {
    run.samples.iter().all(|s| {
        s.q.iter()
            .chain(&s.qdot)
            .chain(&s.slacks)
            .all(|x| x.is_finite())
    })
}

/// The plane keeps the elbow up along the whole run, while the exact solver without it
/// takes the elbow far below (so the inequality changes the run).
#[test]
fn plane_keeps_the_elbow_up_along_a_run() {
    let sc = panda("hqp", 0.6);
    assert_eq!(sc.solver_choice().name(), "hqp");
    let run = nullspace::io::run::clik_scenario(&sc).unwrap();
    assert_eq!(run.solver, "hqp");
    assert!(all_finite(&run));
    let z = elbow_heights(&sc, &run);
    assert!(z[0] > 0.6, "starts above the plane: {}", z[0]);
    assert!(min(&z) >= 0.6 - 1e-4, "elbow went down to {}", min(&z));
    // the elbow row binds at some point, and the samples say so
    assert!(
        run.samples
            .iter()
            .any(|s| s.inequalities == vec![InequalityState::Active])
    );
    assert!(
        run.samples
            .iter()
            .all(|s| s.slacks.len() == 3 && s.slacks[0] < 1e-9)
    );
    // without the plane the hand's motion takes the elbow below 0.5 m
    let mut f = scenario::parse(&PANDA.replace("METHOD", "exact"), "p").unwrap();
    f.tasks.remove(1);
    f.stack = None;
    let free = scenario::build(f, "p", None, &[]).unwrap();
    let free_run = nullspace::io::run::clik_scenario(&free).unwrap();
    assert!(min(&elbow_heights(&free, &free_run)) < 0.5);
}

/// With only equality tasks and no limits, `hqp` gives the exact solver's run to 1e-9.
#[test]
fn equality_only_hqp_equals_exact() {
    for source in ["panda", "builtin:ex1"] {
        let text = if source == "panda" {
            let mut f = scenario::parse(&PANDA.replace("METHOD", "exact"), "p").unwrap();
            f.tasks.remove(1);
            f.stack = None;
            f.clik.as_mut().unwrap().duration = Some(0.5);
            toml::to_string(&f).unwrap()
        } else {
            // the exam's run passes σ₂ ≈ 0.008 at t ≈ 0.62 s, where |q̇| ≈ 50 rad/s amplifies
            // rounding (both solvers agree there to 5e-11 relative, then the runs part):
            // compare the well-conditioned first half second
            let mut f =
                scenario::parse(nullspace::builtin::scenario_text("ex1").unwrap(), "e").unwrap();
            f.clik.get_or_insert_with(Default::default).duration = Some(0.5);
            toml::to_string(&f).unwrap()
        };
        let mut runs = Vec::new();
        for method in ["exact", "hqp"] {
            let mut f = scenario::parse(&text, "s").unwrap();
            f.solver.get_or_insert_with(Default::default).method = Some(method.into());
            f.clik.get_or_insert_with(Default::default).limits = Some(false);
            let sc = scenario::build(f, "s", None, &[]).unwrap();
            runs.push(nullspace::io::run::clik_scenario(&sc).unwrap());
        }
        let (ex, hq) = (&runs[0], &runs[1]);
        assert_eq!((ex.solver, hq.solver), ("exact", "hqp"));
        assert_eq!(ex.samples.len(), hq.samples.len());
        let mut worst = 0.0f64;
        for (a, b) in ex.samples.iter().zip(&hq.samples) {
            for (x, y) in a.q.iter().zip(&b.q).chain(a.qdot.iter().zip(&b.qdot)) {
                worst = worst.max((x - y).abs());
            }
        }
        assert!(
            worst < 1e-9,
            "{source}: hqp differs from exact by {worst:e}"
        );
        assert!(
            hq.samples
                .iter()
                .all(|s| s.inequalities.is_empty() && !s.slacks.is_empty())
        );
    }
}

/// A plane the elbow cannot reach: the HQP moves it up as fast as the row asks, reports the
/// violation and a positive slack, and never gives NaN.
#[test]
fn infeasible_plane_least_violation_reported() {
    // x ≥ 2 m for the elbow: beyond the panda's reach
    let text = PANDA
        .replace("METHOD", "hqp")
        .replace("normal = [0, 0, 1]", "normal = [1, 0, 0]")
        .replace("zmin = 0.5", "zmin = 2.0");
    let sc = scenario::build(scenario::parse(&text, "p").unwrap(), "p", None, &[]).unwrap();
    let run = nullspace::io::run::clik_scenario(&sc).unwrap();
    assert!(all_finite(&run));
    let f = sc.model.frame_id("panda_link4").unwrap();
    let mut data = Data::new(&sc.model);
    let x: Vec<f64> = run
        .samples
        .iter()
        .map(|s| {
            kinematics::forward_kinematics(&sc.model, &mut data, &s.q).unwrap();
            kinematics::frame_placement(&sc.model, &data, f)
                .unwrap()
                .translation[0]
        })
        .collect();
    let (x0, x1) = (x[0], *x.last().unwrap());
    assert!(
        x1 > x0 + 0.1,
        "the elbow went towards the plane: {x0} -> {x1}"
    );
    let last = run.samples.last().unwrap();
    assert_eq!(last.inequalities, vec![InequalityState::Violated]);
    assert!(last.slacks[0] > 1e-3, "{:?}", &last.slacks);
    // the slack is at most the violation of q̇ = 0: K (x_min − x)
    let wanted = 20.0 * (2.0 - x1);
    assert!(
        last.slacks[0] <= wanted + 1e-9,
        "{} > {wanted}",
        last.slacks[0]
    );
}

/// Position bounds, distance and joint_limits tasks parse into their kinds and hold along a
/// run; fields that do not apply are refused naming the task and the field.
#[test]
fn other_inequality_kinds_run_and_hold() {
    let text = PANDA.replace("METHOD", "hqp").replace(
        "[stack]\nlevels = [[\"elbow\"], [\"hand\"], [\"posture\"]]",
        include_str!("data/scenarios/panda_inequality_tasks.toml"),
    );
    let file = scenario::parse(&text, "p").unwrap();
    let sc = scenario::build(file, "p", None, &[]).unwrap();
    let layout = sc.hqp.clone().unwrap();
    let kinds: Vec<&str> = layout
        .inequalities
        .iter()
        .map(|t| t.kind.type_name())
        .collect();
    assert_eq!(kinds, ["plane", "position", "distance", "joint_limits"]);
    assert_eq!(layout.levels.len(), 4);
    let run = nullspace::io::run::clik_scenario(&sc).unwrap();
    assert!(all_finite(&run));
    let tcp = sc.model.frame_id("panda_hand_tcp").unwrap();
    let mut data = Data::new(&sc.model);
    let l = nullspace::redundancy::bounds::ModelLimits::from_model(&sc.model);
    for s in &run.samples {
        kinematics::forward_kinematics(&sc.model, &mut data, &s.q).unwrap();
        let z = kinematics::frame_placement(&sc.model, &data, tcp)
            .unwrap()
            .translation[2];
        assert!(z >= 0.3 - 1e-4, "hand at z = {z} at t = {}", s.t);
        for (j, q) in s.q.iter().enumerate() {
            assert!(*q >= l.q_min[j] + 0.05 - 1e-4 && *q <= l.q_max[j] - 0.05 + 1e-4);
        }
        assert_eq!(s.inequalities.len(), 4);
    }
    // the hand is held at the box's floor at the end
    assert_eq!(
        run.samples.last().unwrap().inequalities[1],
        InequalityState::Active
    );
}

/// The error of reading (a key refused by the typed schema) or building the scenario.
fn build_err(text: &str) -> String {
    scenario::parse(text, "p")
        .and_then(|file| scenario::build(file, "p", None, &[]))
        .unwrap_err()
        .to_string()
}

#[test]
fn inequality_tasks_need_hqp_and_their_own_fields() {
    let e = build_err(&PANDA.replace("METHOD", "osns"));
    assert!(
        e.contains("task 'elbow'") && e.contains("hqp") && e.contains("osns"),
        "{e}"
    );
    let e = build_err(
        &PANDA
            .replace("METHOD", "hqp")
            .replace("offset = \"zmin\"", "target = [1.0]"),
    );
    assert!(
        e.contains("task 'elbow' target") && e.contains("no target"),
        "{e}"
    );
    let e = build_err(
        &PANDA
            .replace("METHOD", "hqp")
            .replace("normal = [0, 0, 1]", "center = [0, 0, 1]"),
    );
    assert!(e.contains("task 'elbow' center"), "{e}");
    let e = build_err(&PANDA.replace("METHOD", "hqp").replace("gain = 20.0", ""));
    assert!(
        e.contains("task 'elbow' gain") && e.contains("required"),
        "{e}"
    );
    let e = build_err(
        &PANDA
            .replace("METHOD", "hqp")
            .replace("gain = 1.0", "gain = 1.0\nmargin = 0.1"),
    );
    assert!(e.contains("task 'posture' margin"), "{e}");
    let e = build_err(
        &PANDA
            .replace("METHOD", "hqp")
            .replace("type = \"plane\"", "type = \"distance\""),
    );
    assert!(e.contains("task 'elbow' normal"), "{e}");
    let e = build_err(
        &PANDA
            .replace("METHOD", "hqp")
            .replace("[[\"elbow\"], ", "["),
    );
    assert!(
        e.contains("inequality task 'elbow' must be in exactly one level"),
        "{e}"
    );
    let e = build_err(
        &PANDA
            .replace("METHOD", "hqp")
            .replace("offset = \"zmin\"", "offset = \"zmin + t\""),
    );
    assert!(
        e.contains("task 'elbow' offset: may not depend on t"),
        "{e}"
    );
}

/// An infeasible inequality under the box, with joints its row does not move (a panda
/// Jacobian row has such zeros): once the box pins the row's joints the projected slack
/// objective is pure rounding; the solver used to take it as a full-rank step (a Cholesky
/// factor of a 1×1 "G" of 1e-34) and answered q̇ the wrong way with a slack of 1e16.
#[test]
fn infeasible_row_with_idle_joints_gets_the_least_slack() {
    use nullspace::redundancy::hqp::{HqpSolver, HqpStatus};
    for a in [
        vec![0.0, 0.3, 0.0, -0.2, 0.0, 0.1, 0.0],
        vec![1e-17, 0.3, 1e-17, -0.2, 1e-17, 0.1, 1e-18],
    ] {
        let mut h = HqpSolver::new(7, 1, 1).unwrap();
        h.set_bounds(&[-1.0; 7], &[1.0; 7]).unwrap();
        h.push_level(&a, &[40.0], &[f64::INFINITY]).unwrap();
        let q = h.solve().unwrap().to_vec();
        let r = h.reports()[0];
        assert_eq!(r.status, HqpStatus::Infeasible);
        assert!(
            (r.slack_norm - 39.4).abs() < 1e-9,
            "{a:?}: slack {}",
            r.slack_norm
        );
        for (j, want) in [(1, 1.0), (3, -1.0), (5, 1.0)] {
            assert!((q[j] - want).abs() < 1e-12, "{a:?}: q̇ = {q:?}");
        }
    }
}
