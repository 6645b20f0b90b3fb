//! The library never panics on any input: every model and scenario text we ship, mutated many
//! times with a fixed seed (truncated, spliced, characters inserted, numbers replaced by
//! NaN, negatives, zeros, huge values or words), goes through parsing, building and every
//! algorithm the CLI runs on it. Each step may fail with an error, but none may panic, and a
//! step that succeeds returns finite numbers or says why not.

use nullspace::constrained::ConstrainedSolver;
use nullspace::constraints::ConstraintSet;
use nullspace::io::scenario;
use nullspace::redundancy::PrioritySolver;
use nullspace::rng::SplitMix64;
use nullspace::singularity::{self, AnalysisSettings};
use nullspace::symbolic::{Derivation, Options};
use nullspace::{Data, Model, builtin, dynamics, kinematics};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Duration;

/// Values a number token is replaced with.
const ODD_NUMBERS: [&str; 14] = [
    "nan",
    "NaN",
    "inf",
    "-inf",
    "-1",
    "0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-320",
    "x",
    "\"\"",
    "2 3",
    "99999999999999999999",
];

/// Characters inserted at random places.
const ODD_CHARS: [&str; 12] = [
    "<", ">", "\"", "=", "[", "]", "/", "\n", "#", "é", "\0", "{",
];

/// One mutation of `text`, chosen by `rng`. Cuts are made on character boundaries.
fn mutate(text: &str, rng: &mut SplitMix64) -> String {
    let chars: Vec<char> = text.chars().collect();
    let n = chars.len().max(1);
    let at = rng.below(n);
    let s = |a: usize, b: usize| -> String {
        chars[a.min(chars.len())..b.min(chars.len())]
            .iter()
            .collect()
    };
    match rng.below(6) {
        // truncation
        0 => s(0, at),
        // a span deleted
        1 => {
            let len = 1 + rng.below(40);
            s(0, at) + &s(at + len, chars.len())
        }
        // a span duplicated
        2 => {
            let len = 1 + rng.below(80);
            s(0, at + len) + &s(at, chars.len())
        }
        // an odd character inserted
        3 => s(0, at) + ODD_CHARS[rng.below(ODD_CHARS.len())] + &s(at, chars.len()),
        // numbers replaced (syntax mostly intact: the checks of values are exercised)
        _ => replace_numbers(text, rng),
    }
}

/// Replaces one to three number tokens of `text` with odd values.
fn replace_numbers(text: &str, rng: &mut SplitMix64) -> String {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit()
            && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_'));
        if starts {
            let mut j = i;
            while j < bytes.len() && (bytes[j].is_ascii_digit() || b".eE".contains(&bytes[j])) {
                j += 1;
            }
            let begin = if i > 0 && bytes[i - 1] == b'-' {
                i - 1
            } else {
                i
            };
            spans.push((begin, j));
            i = j;
        } else {
            i += 1;
        }
    }
    if spans.is_empty() {
        return text.to_string();
    }
    let mut out = text.to_string();
    let count = 1 + rng.below(3);
    let mut chosen: Vec<(usize, usize)> =
        (0..count).map(|_| spans[rng.below(spans.len())]).collect();
    chosen.sort_unstable();
    chosen.dedup();
    for (a, b) in chosen.into_iter().rev() {
        out.replace_range(a..b, ODD_NUMBERS[rng.below(ODD_NUMBERS.len())]);
    }
    out
}

/// A state for the model: finite, within ±2.
fn state(model: &Model, rng: &mut SplitMix64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut r = |n: usize| (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect::<Vec<_>>();
    (r(model.nq()), r(model.nv()), r(model.nv()))
}

fn all_finite<'a>(xs: impl IntoIterator<Item = &'a f64>) -> bool {
    xs.into_iter().all(|x| x.is_finite())
}

/// Kinematics and dynamics on a built model. Errors are fine; a success is finite.
fn exercise_model(model: &Model, rng: &mut SplitMix64) {
    let mut data = Data::new(model);
    let (q, v, a) = state(model, rng);
    if kinematics::forward_kinematics(model, &mut data, &q).is_ok() {
        for f in 0..model.frames().len() {
            if let Ok(id) = model.frame_id(&model.frames()[f].name) {
                let _ = kinematics::frame_placement(model, &data, id);
            }
        }
    }
    let _ = kinematics::compute_joint_jacobians(model, &mut data, &q);
    let _ = kinematics::compute_velocities_and_drift(model, &mut data, &q, &v);
    if let Ok(tau) = dynamics::rnea(model, &mut data, &q, &v, &a) {
        assert!(
            all_finite(tau),
            "rnea returned a non-finite torque without an error"
        );
    }
    if let Ok(b) = dynamics::crba(model, &mut data, &q) {
        assert!(
            all_finite(b.iter()),
            "crba returned a non-finite B without an error"
        );
    }
    if let Ok(qdd) = dynamics::aba(model, &mut data, &q, &v, &a) {
        assert!(
            all_finite(qdd),
            "aba returned a non-finite q̈ without an error"
        );
    }
    let _ = dynamics::minverse(model, &mut data, &q);
    let _ = dynamics::kinetic_energy(model, &mut data, &q, &v);
    let _ = dynamics::potential_energy(model, &mut data, &q);
}

/// Everything the CLI runs on a scenario: analysis and the priority solve, the constrained
/// solve, a short simulation and a small derivation.
fn exercise_scenario(sc: &scenario::Scenario, rng: &mut SplitMix64) {
    exercise_model(&sc.model, rng);
    let model = &sc.model;
    let mut data = Data::new(model);
    if let Ok(stack) = sc.stack() {
        let mut st = stack.state(model);
        if stack
            .evaluate(model, &mut data, &mut st, &sc.initial_q, None)
            .is_ok()
        {
            let _ = singularity::analyze(stack, &st, &AnalysisSettings::default());
            if let Ok(mut solver) =
                PrioritySolver::new(model.nv(), &stack.level_dims(), sc.settings.clone())
            {
                let desired: Vec<Vec<f64>> = st.errors.clone();
                if solver.load_stack(stack, &st, &desired).is_ok() {
                    let mut qdot = vec![0.0; model.nv()];
                    if solver.solve(&mut qdot).is_ok() {
                        assert!(
                            all_finite(&qdot),
                            "priority solve: non-finite q̇ without an error"
                        );
                    }
                }
            }
        }
    }
    if let Ok(mut set) =
        ConstraintSet::with_parameters(model, sc.constraints.clone(), &sc.parameters)
    {
        if set
            .evaluate(model, &mut data, &sc.initial_q, &sc.initial_v)
            .is_ok()
        {
            if let Ok((b, nle)) = dynamics::mass_matrix_and_nonlinear_effects(
                model,
                &mut data,
                &sc.initial_q,
                &sc.initial_v,
            ) {
                let (b, nle) = (b.clone(), nle.to_vec());
                let mut solver = ConstrainedSolver::new(model.nv(), set.dim());
                let u = vec![0.1; model.nv()];
                if solver
                    .solve_kkt(&b, &nle, set.jacobian(), set.adot_qdot(), &u)
                    .is_ok()
                {
                    assert!(
                        all_finite(solver.qdd()),
                        "constrained q̈ non-finite without an error"
                    );
                }
            }
        }
    }
    let mut short = sc.clone();
    short.simulation.duration = short.simulation.duration.min(0.005);
    short.duration = short.duration.min(0.005);
    let _ = nullspace::io::run::simulate(&short, &mut |_| {});
    let options = Options {
        budget: Duration::from_millis(500),
        max_terms: 2000,
        check_points: 1,
        ..Options::default()
    };
    let _ = Derivation::new(&nullspace::io::derive_input::from_scenario(sc), &options);
}

/// Runs `body` on `cases` mutations of `text`; a panic fails the test with the mutated text.
fn fuzz(label: &str, text: &str, cases: usize, seed: u64, body: &dyn Fn(&str, &mut SplitMix64)) {
    let mut rng = SplitMix64::new(seed);
    for case in 0..cases {
        let mutated = mutate(text, &mut rng);
        let mut inner = SplitMix64::new(seed ^ case as u64);
        let result = catch_unwind(AssertUnwindSafe(|| body(&mutated, &mut inner)));
        if let Err(e) = result {
            let message = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            let excerpt: String = mutated.chars().take(4000).collect();
            panic!("{label}, case {case}: panicked with '{message}' on\n{excerpt}");
        }
    }
}

fn model_body(source: &'static str) -> impl Fn(&str, &mut SplitMix64) {
    move |text: &str, rng: &mut SplitMix64| {
        let loaded = if source.ends_with(".urdf") {
            nullspace::io::urdf::parse(text, source)
        } else {
            nullspace::io::toml::parse(text, source).map(|description| {
                nullspace::io::LoadedDescription {
                    description,
                    notes: Vec::new(),
                }
            })
        };
        if let Ok(loaded) = loaded {
            if let Ok(model) = loaded.build() {
                exercise_model(&model, rng);
            }
        }
    }
}

#[test]
fn mutated_toml_models_never_panic() {
    for (name, source) in [
        ("rp-line", "rp_line.toml"),
        ("planar3r-absolute", "planar3r_absolute.toml"),
    ] {
        let text = builtin::text(name).unwrap();
        fuzz(name, text, 400, 11, &model_body(source));
    }
}

#[test]
fn mutated_urdf_models_never_panic() {
    for (name, cases) in [("planar3r", 300), ("ur5", 200), ("panda", 120)] {
        let text = builtin::text(name).unwrap();
        fuzz(name, text, cases, 23, &model_body("model.urdf"));
    }
}

#[test]
fn mutated_scenarios_never_panic() {
    for name in ["ex1", "ex2"] {
        let text = builtin::scenario_text(name).unwrap();
        fuzz(name, text, 300, 37, &|text: &str, rng: &mut SplitMix64| {
            if let Ok(file) = scenario::parse(text, "scenario.toml") {
                if let Ok(sc) = scenario::build(file, "scenario.toml", None, &[]) {
                    exercise_scenario(&sc, rng);
                }
            }
        });
    }
}

#[test]
fn mutated_formulas_never_panic() {
    let formulas = [
        "q2*cos(q1) - k",
        "l1*cos(q1) + l2*cos(q1 + q2) - 0.5*sin(q3)^2",
        "sqrt(abs(q1)) / (1 + q2^2) + atan2(q1, q2) - pi/6",
        "-(-(q1)) * exp(-q2) + min(q1, q2) - max(1, 2)",
    ];
    for (i, f) in formulas.iter().enumerate() {
        fuzz(
            "formula",
            f,
            500,
            41 + i as u64,
            &|text: &str, _rng: &mut SplitMix64| {
                if let Ok(e) = nullspace::expr::Expr::parse(text) {
                    let params = [
                        ("q1", 0.3),
                        ("q2", -1.2),
                        ("q3", 2.0),
                        ("k", 0.8),
                        ("l1", 1.0),
                        ("l2", 1.0),
                    ]
                    .into_iter()
                    .map(|(k, v)| (k.to_string(), v))
                    .collect();
                    let _ = e.eval(&params);
                    let d = e.derivative("q1");
                    let _ = d.simplified().eval(&params);
                    if let Ok(c) = e.compile(&["q1", "q2", "q3", "k", "l1", "l2"]) {
                        let _ = c;
                    }
                }
            },
        );
    }
}

/// The mutations are not idle: many mutated scenarios still parse and build, so the later
/// steps really run on odd values.
#[test]
fn mutations_reach_the_algorithms() {
    let text = builtin::scenario_text("ex2").unwrap();
    let mut rng = SplitMix64::new(37);
    let built = (0..200)
        .filter(|_| {
            let m = mutate(text, &mut rng);
            scenario::parse(&m, "s.toml")
                .and_then(|f| scenario::build(f, "s.toml", None, &[]))
                .is_ok()
        })
        .count();
    assert!(built >= 40, "only {built} of 200 mutated scenarios built");
}

/// A workspace, state or output of the wrong model or size is an error, never a panic.
#[test]
fn workspaces_of_another_model_are_errors() {
    use nalgebra::{Matrix3xX, Matrix6xX, Vector3};
    let models: Vec<Model> = ["rp-line", "planar3r-absolute", "ur5", "panda"]
        .iter()
        .map(|n| builtin::load(n).unwrap())
        .collect();
    for a in &models {
        for b in &models {
            let mut data = Data::new(a);
            let (q, v) = (vec![0.1; b.nq()], vec![0.2; b.nv()]);
            let same = std::ptr::eq(a, b);
            let outcome = catch_unwind(AssertUnwindSafe(|| {
                let f = nullspace::FrameId(b.frames().len() - 1);
                let mut j6 = Matrix6xX::zeros(b.nv());
                let mut j3 = Matrix3xX::zeros(b.nv());
                [
                    kinematics::forward_kinematics(b, &mut data, &q).is_ok(),
                    kinematics::update_frame_placements(b, &mut data).is_ok(),
                    kinematics::frame_placement(b, &data, f).is_ok(),
                    kinematics::compute_joint_jacobians(b, &mut data, &q).is_ok(),
                    kinematics::frame_jacobian(
                        b,
                        &mut data,
                        f,
                        kinematics::ReferenceFrame::World,
                        &mut j6,
                    )
                    .is_ok(),
                    kinematics::point_jacobian(
                        b,
                        &mut data,
                        f,
                        &Vector3::zeros(),
                        kinematics::ReferenceFrame::Local,
                        &mut j6,
                    )
                    .is_ok(),
                    kinematics::compute_velocities_and_drift(b, &mut data, &q, &v).is_ok(),
                    kinematics::compute_jacobians_velocities_and_drift(b, &mut data, &q, &v)
                        .is_ok(),
                    kinematics::frame_velocity(b, &data, f).is_ok(),
                    kinematics::frame_drift(b, &data, f).is_ok(),
                    kinematics::point_jacobian_time_variation(
                        b,
                        &mut data,
                        f,
                        &Vector3::zeros(),
                        &mut j6,
                    )
                    .is_ok(),
                    kinematics::center_of_mass(b, &data).is_ok(),
                    kinematics::center_of_mass_jacobian(b, &mut data, &mut j3).is_ok(),
                    kinematics::center_of_mass_drift(b, &data).is_ok(),
                    dynamics::rnea(b, &mut data, &q, &v, &v).is_ok(),
                    dynamics::nonlinear_effects(b, &mut data, &q, &v).is_ok(),
                    dynamics::gravity_torque(b, &mut data, &q).is_ok(),
                    dynamics::friction_torque(b, &mut data, &v).is_ok(),
                    dynamics::crba(b, &mut data, &q).is_ok(),
                    dynamics::mass_matrix_and_nonlinear_effects(b, &mut data, &q, &v).is_ok(),
                    dynamics::aba(b, &mut data, &q, &v, &v).is_ok(),
                    dynamics::forward_dynamics_with_friction(b, &mut data, &q, &v, &v).is_ok(),
                    dynamics::minverse(b, &mut data, &q).is_ok(),
                    dynamics::coriolis_matrix(b, &mut data, &q, &v).is_ok(),
                    dynamics::kinetic_energy(b, &mut data, &q, &v).is_ok(),
                    dynamics::potential_energy(b, &mut data, &q).is_ok(),
                ]
            }));
            let results = outcome.unwrap_or_else(|_| {
                panic!("a Data of '{}' used with '{}' panicked", a.name(), b.name())
            });
            if same {
                assert!(results.iter().all(|&ok| ok), "{}: {results:?}", a.name());
            } else {
                assert!(
                    results.iter().all(|&ok| !ok),
                    "{} with {}: {results:?}",
                    a.name(),
                    b.name()
                );
            }
        }
    }
    // outputs of the wrong size
    let ur5 = &models[2];
    let mut data = Data::new(ur5);
    kinematics::compute_joint_jacobians(ur5, &mut data, &[0.1; 6]).unwrap();
    let f = ur5.frame_id("tool0").unwrap();
    let mut small = Matrix6xX::zeros(2);
    let r = catch_unwind(AssertUnwindSafe(|| {
        kinematics::frame_jacobian(
            ur5,
            &mut data,
            f,
            kinematics::ReferenceFrame::World,
            &mut small,
        )
        .is_err()
    }));
    assert!(
        r.unwrap(),
        "a 6×2 output for a 6-coordinate model is an error"
    );
}

/// A task stack, its state, constraint sets and solvers of another model are errors.
#[test]
fn stacks_states_and_solvers_of_another_model_are_errors() {
    let ex1 = scenario::load("builtin:ex1", &[]).unwrap();
    let ex2 = scenario::load("builtin:ex2", &[]).unwrap();
    let ur5 = builtin::load("ur5").unwrap();
    let stack = ex1.stack().unwrap();
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let mut data = Data::new(&ex1.model);
        // the state of another stack (ex1's own levels, but a one-task stack's state)
        let single =
            nullspace::tasks::Stack::new(&ex1.model, vec![stack.tasks()[1].clone()], vec![vec![0]]);
        let mut results = Vec::new();
        if let Ok(single) = single {
            let mut wrong_state = single.state(&ex1.model);
            results.push(
                stack
                    .evaluate(
                        &ex1.model,
                        &mut data,
                        &mut wrong_state,
                        &ex1.initial_q,
                        None,
                    )
                    .is_err(),
            );
        }
        // the stack on another model
        let mut ur5_data = Data::new(&ur5);
        let mut state = stack.state(&ex1.model);
        results.push(
            stack
                .evaluate(&ur5, &mut ur5_data, &mut state, &[0.0; 6], None)
                .is_err(),
        );
        // a constraint set of ex2 on the ur5
        let mut set =
            ConstraintSet::with_parameters(&ex2.model, ex2.constraints.clone(), &ex2.parameters)
                .unwrap();
        results.push(
            set.evaluate(&ur5, &mut ur5_data, &[0.0; 6], &[0.0; 6])
                .is_err(),
        );
        // a priority solver of other level sizes
        let mut solver = PrioritySolver::new(3, &[1], ex1.settings.clone()).unwrap();
        let mut state = stack.state(&ex1.model);
        stack
            .evaluate(&ex1.model, &mut data, &mut state, &ex1.initial_q, None)
            .unwrap();
        results.push(
            solver
                .load_stack(stack, &state, &state.errors.clone())
                .is_err(),
        );
        results
    }));
    let results = outcome.expect("no panic");
    assert!(
        results.len() >= 3 && results.iter().all(|&e| e),
        "{results:?}"
    );
}
