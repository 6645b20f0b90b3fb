//! Issue 13 §2: the algorithms take typed inputs (no scenario file), time expressions are
//! compiled once, and the scenario schema refuses what does not apply, table by table.

use nalgebra::Vector3;
use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
use nullspace::io::scenario;
use nullspace::redundancy::PrioritySettings;
use nullspace::redundancy::clik::{
    ClikInputs, ClikOutcome, ClikSettings, StackSolverChoice, run_with,
};
use nullspace::reference::{TaskCommand, TimeExpr};
use nullspace::sim::constrained::{SimOutcome, simulate};
use nullspace::sim::{Input, Integrator, Simulation, SimulationSettings, TaskSpaceControl};
use nullspace::tasks::{Stack, Task, TaskKind};
use std::collections::BTreeMap;

/// ex2 written as typed values gives the trajectory of the scenario file, sample for sample.
#[test]
fn a_typed_simulation_is_the_scenario_run() {
    let model = nullspace::builtin::load("rp-line").unwrap();
    let line = ConstraintKind::PointCoordinate {
        frame: "ee".into(),
        point: Vector3::zeros(),
        component: 0,
        value: 0.8,
    };
    let constraints = ConstraintSet::new(&model, vec![Constraint::new("line", line)]).unwrap();
    let (q1, w1) = (0.3f64, 0.2f64);
    let settings = SimulationSettings {
        duration: 0.2,
        projection_method: true,
        ..Default::default()
    };
    let sim = Simulation::new(
        model,
        constraints,
        Input::Constant(vec![0.05, -0.3]),
        settings,
    )
    .with_initial_state(
        vec![q1, 0.8 / q1.cos()],
        vec![w1, 0.8 / q1.cos() * q1.tan() * w1],
    );
    let typed = simulate(&sim, &mut |_| {}).unwrap();
    let mut ex2 = scenario::load("builtin:ex2", &[]).unwrap();
    ex2.simulation.duration = 0.2;
    let from_file = nullspace::io::run::simulate(&ex2, &mut |_| {}).unwrap();
    assert_eq!(typed.summary.outcome, SimOutcome::Completed);
    assert_eq!(typed.samples.len(), from_file.samples.len());
    for (a, b) in typed.samples.iter().zip(&from_file.samples) {
        for (x, y) in a.q.iter().chain(&a.v).zip(b.q.iter().chain(&b.v)) {
            assert!((x - y).abs() < 1e-12, "t = {}: {x} vs {y}", a.t);
        }
    }
    assert!(typed.summary.max_h < 1e-9);
}

fn reach_stack(model: &nullspace::Model) -> Stack {
    let ee = model.frame_id("ee_link").unwrap();
    let p = TaskKind::Position {
        frame: ee,
        point: Vector3::zeros(),
        components: vec![0, 1],
    };
    Stack::new(model, vec![Task::new("p", p)], vec![vec![0]]).unwrap()
}

/// A CLIK run from typed inputs: a circle written as time expressions with a parameter,
/// tracked to its end without any scenario.
#[test]
fn a_typed_clik_run_tracks_a_time_expression() {
    let model = nullspace::builtin::load("planar3r").unwrap();
    let stack = reach_stack(&model);
    let params = BTreeMap::from([("r".to_string(), 0.2), ("w".to_string(), 1.5)]);
    let e = |text: &str| TimeExpr::parse(text, &params).unwrap();
    let command = TaskCommand {
        velocity: vec![e("-r*w*sin(w*t)"), e("r*w*cos(w*t)")],
        target: Some(vec![e("1.6 + r*cos(w*t)"), e("1.0 + r*sin(w*t)")]),
        gain: 10.0,
    };
    let q0 = [0.2, 0.6, 0.6];
    let inputs = ClikInputs {
        model: &model,
        stack: &stack,
        commands: std::slice::from_ref(&command),
        initial_q: &q0,
    };
    let settings = ClikSettings {
        duration: 2.0,
        ..Default::default()
    };
    let run = run_with(
        &inputs,
        &settings,
        &StackSolverChoice::Priority(PrioritySettings::default()),
    )
    .unwrap();
    assert_eq!(run.outcome, ClikOutcome::Completed);
    let last = run.samples.last().unwrap();
    let (x, y) = (1.6 + 0.2 * 3.0f64.cos(), 1.0 + 0.2 * 3.0f64.sin());
    let mut data = nullspace::Data::new(&model);
    nullspace::kinematics::forward_kinematics(&model, &mut data, &last.q).unwrap();
    nullspace::kinematics::update_frame_placements(&model, &mut data).unwrap();
    let p = data.frame_placements()[model.frame_id("ee_link").unwrap().0].translation;
    assert!(
        (p.x - x).hypot(p.y - y) < 1e-4,
        "ends at {p:?}, target ({x}, {y})"
    );
    assert!(run.converged(1e-3), "residuals {:?}", run.residuals());
}

/// Task-space control from typed inputs: the stack drives the simulation to the target.
#[test]
fn a_typed_task_space_simulation_reaches_its_target() {
    let model = nullspace::builtin::load("planar3r").unwrap();
    let reach = reach_stack(&model).tasks()[0]
        .clone()
        .with_target(vec![1.5, 1.0]);
    let stack = Stack::new(&model, vec![reach], vec![vec![0]]).unwrap();
    let command = TaskCommand {
        velocity: vec![TimeExpr::constant(0.0); 2],
        target: Some(vec![TimeExpr::constant(1.5), TimeExpr::constant(1.0)]),
        gain: 6.0,
    };
    let control = TaskSpaceControl::new(stack, vec![command]).unwrap();
    let free = ConstraintSet::new(&model, vec![]).unwrap();
    let settings = SimulationSettings {
        duration: 3.0,
        dt: 2e-3,
        limits: false,
        ..Default::default()
    };
    let sim = Simulation::new(model.clone(), free, Input::Constant(vec![0.0; 3]), settings)
        .with_initial_state(vec![0.1, 0.5, 0.5], vec![0.0; 3])
        .with_task_control(control);
    let run = simulate(&sim, &mut |_| {}).unwrap();
    assert_eq!(run.summary.outcome, SimOutcome::Completed);
    let q = &run.samples.last().unwrap().q;
    let mut data = nullspace::Data::new(&model);
    nullspace::kinematics::forward_kinematics(&model, &mut data, q).unwrap();
    nullspace::kinematics::update_frame_placements(&model, &mut data).unwrap();
    let p = data.frame_placements()[model.frame_id("ee_link").unwrap().0].translation;
    assert!((p.x - 1.5).hypot(p.y - 1.0) < 1e-3, "ends at {p:?}");
    // a task-space input without its control is an error, not a silent zero input
    let bare = Simulation {
        task_control: None,
        ..sim
    };
    let err = simulate(&bare, &mut |_| {}).unwrap_err().to_string();
    assert!(err.contains("task stack"), "{err}");
}

/// Commands that do not fit the stack are refused when the control is made.
#[test]
fn task_control_refuses_mismatched_commands() {
    let model = nullspace::builtin::load("planar3r").unwrap();
    let stack = reach_stack(&model);
    let short = TaskCommand {
        velocity: vec![TimeExpr::constant(0.0)],
        target: None,
        gain: 1.0,
    };
    let err = TaskSpaceControl::new(stack, vec![short])
        .unwrap_err()
        .to_string();
    assert!(err.contains("task `p`") && err.contains("needs 2"), "{err}");
}

/// A time expression binds its parameters when compiled: later changes to the map do not
/// leak in, `with_parameters` recompiles, and the values are those of the tree evaluator.
#[test]
fn time_expressions_are_compiled_with_their_parameters() {
    let params = BTreeMap::from([("a".to_string(), 0.5), ("b".to_string(), -2.0)]);
    let text = "a*sin(b*t) + t^2/(1 + a) - atan2(b, t + 1)";
    let e = TimeExpr::parse(text, &params).unwrap();
    let tree = nullspace::expr::Expr::parse(text).unwrap();
    for t in [0.0, 0.3, 1.7, 12.5] {
        let mut p = params.clone();
        p.insert("t".into(), t);
        assert_eq!(e.at(t).unwrap(), tree.eval(&p).unwrap(), "t = {t}");
    }
    let other = e
        .with_parameters(&BTreeMap::from([
            ("a".to_string(), 1.0),
            ("b".to_string(), 0.0),
        ]))
        .unwrap();
    assert!((other.at(2.0).unwrap() - (4.0 / 2.0 - 0.0f64.atan2(3.0))).abs() < 1e-15);
    assert!(TimeExpr::parse("a*c", &params).is_err());
    let e = TimeExpr::parse("sqrt(t - 1)", &params).unwrap();
    assert!(e.at(0.0).unwrap_err().to_string().contains("not finite"));
}

/// The scenario's integrator becomes the typed `Integrator`.
#[test]
fn the_simulation_table_builds_typed_settings() {
    let ex2 = scenario::load("builtin:ex2", &[]).unwrap();
    assert_eq!(ex2.simulation.integrator, Integrator::Rk4);
    let sim = nullspace::io::run::simulation(&ex2).unwrap();
    assert_eq!(sim.settings, ex2.simulation);
    assert_eq!(sim.constraints.dim(), 1);
}

const HEAD: &str = "format = \"nullspace-scenario\"\nversion = 1\nname = \"t\"\nmodel = \"builtin:planar3r\"\n\
    [[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"ee_link\"\ncomponents = \"xy\"\ntarget = [1.5, 1.0]\n";

fn refusal(tail: &str) -> String {
    let text = format!("{HEAD}{tail}");
    match scenario::parse(&text, "t.toml").and_then(|f| scenario::build(f, "t.toml", None, &[])) {
        Ok(_) => panic!("accepted:\n{tail}"),
        Err(e) => e.to_string(),
    }
}

/// Each non-task table refuses a key it does not know, naming the table and the key.
#[test]
fn unknown_keys_are_refused_naming_their_table() {
    for (table, tail) in [
        ("[clik]", "[clik]\ndt = 0.01\nstepsize = 3\n"),
        ("[solver]", "[solver]\nmethod = \"exact\"\nstepsize = 3\n"),
        (
            "[simulation]",
            "[input]\ntype = \"task\"\n[simulation]\nstepsize = 3\n",
        ),
        ("[input]", "[input]\ntype = \"task\"\nstepsize = 3\n"),
        ("[initial]", "[initial]\nstepsize = 3\n"),
        ("[stack]", "[stack]\nstepsize = 3\n"),
    ] {
        let err = refusal(tail);
        assert!(
            err.contains(table) && err.contains("unknown field `stepsize`"),
            "{table}: {err}"
        );
    }
    let text = format!("stepsize = 3\n{HEAD}");
    let err = scenario::parse(&text, "t.toml").unwrap_err().to_string();
    assert!(
        err.contains("at the top level: unknown field `stepsize`"),
        "{err}"
    );
}

/// A key of another input kind or integrator is refused, naming the table, the key and the
/// kind (before: silently ignored).
#[test]
fn keys_of_another_kind_are_refused() {
    for (key, kind, tail) in [
        (
            "input.kp",
            "constant",
            "[input]\nu = [0, 0, 0]\nkp = [1, 1, 1]\n",
        ),
        (
            "input.u",
            "pd",
            "[input]\ntype = \"pd\"\nkp = [1, 1, 1]\nkd = [1, 1, 1]\nq = [0, 0, 0]\nu = [0, 0, 0]\n",
        ),
        (
            "input.u",
            "task",
            "[input]\ntype = \"task\"\nu = [0, 0, 0]\n",
        ),
        (
            "input.file",
            "piecewise",
            "[input]\ntype = \"piecewise\"\nfile = \"u.csv\"\nsteps = [{ t = 0.0, u = [0, 0, 0] }]\n",
        ),
        (
            "input.gravity_compensation",
            "csv",
            "[input]\ntype = \"csv\"\nfile = \"u.csv\"\ngravity_compensation = true\n",
        ),
        (
            "simulation.rtol",
            "rk4",
            "[input]\ntype = \"task\"\n[simulation]\nintegrator = \"rk4\"\nrtol = 1e-6\n",
        ),
        (
            "simulation.atol",
            "symplectic_euler",
            "[input]\ntype = \"task\"\n[simulation]\nintegrator = \"symplectic_euler\"\natol = 1e-6\n",
        ),
    ] {
        let err = refusal(tail);
        assert!(
            err.contains(key)
                && err.contains(&format!("\"{kind}\""))
                && err.contains("does not apply"),
            "{key}: {err}"
        );
    }
    // and what applies is still read
    let text = format!(
        "{HEAD}[input]\ntype = \"pd\"\nkp = [1, 1, 1]\nkd = [1, 1, 1]\nq = [0, 0, 0]\n[simulation]\nintegrator = \"rk45\"\nrtol = 1e-6\n"
    );
    let sc = scenario::build(scenario::parse(&text, "t").unwrap(), "t", None, &[]).unwrap();
    assert!(matches!(sc.input, Input::Pd { .. }));
    assert_eq!(
        sc.simulation.integrator,
        Integrator::Rk45 {
            rtol: 1e-6,
            atol: 1e-10
        }
    );
}

/// The constrained system owns its values (no lifetime): it outlives the model, input and
/// settings it was made from, as a Python object holding it would.
#[test]
fn the_constrained_system_owns_its_inputs() {
    use nullspace::sim::OdeSystem;
    use nullspace::sim::constrained::ConstrainedSystem;
    fn make() -> ConstrainedSystem {
        let model = nullspace::builtin::load("rp-line").unwrap();
        let line = ConstraintKind::Formula {
            expression: "q2*cos(q1) - k".into(),
        };
        let set = ConstraintSet::new(&model, vec![Constraint::new("line", line)]).unwrap();
        let input = Input::Constant(vec![0.05, -0.3]);
        ConstrainedSystem::new(&model, set, &input, &SimulationSettings::default())
    }
    let mut system = make();
    assert_eq!(system.dim(), 4);
    let qdd = system
        .accelerations(0.0, &[0.3, 0.8 / 0.3f64.cos()], &[0.0, 0.0])
        .unwrap()
        .to_vec();
    assert!(qdd.iter().all(|x| x.is_finite()));
    assert_eq!(system.input_value(), &[0.05, -0.3]);
}
