//! The derivation's typed input (`symbolic::DerivationInput`), built in code without a
//! scenario file: the exam's exercise 2 (the RP robot with its end effector on the line
//! x = k) gives the exam's closed forms with k kept as a name, the same as the scenario
//! `builtin:ex2`, and the reference fixture's A_B#.

use nullspace::constraints::{Constraint, ConstraintKind};
use nullspace::model::description::Scalar;
use nullspace::symbolic::render::{Style, render};
use nullspace::symbolic::{
    Derivation, DerivationConstraint, DerivationInput, Options, SymbolicTerms, What,
};
use nullspace::tasks::{Stack, Task, TaskKind};

/// The RP robot of `builtin:ex2` (whose model has the parameter k), with `x_ee = value` and,
/// when given, its expression.
fn rp_on_line(value: f64, expression: Option<&str>) -> DerivationInput {
    let model = nullspace::builtin::load("rp-line").unwrap();
    let line = ConstraintKind::PointCoordinate {
        frame: "ee".into(),
        point: nalgebra::Vector3::zeros(),
        component: 0,
        value,
    };
    let terms = SymbolicTerms {
        value: expression.map(Scalar::from),
        ..SymbolicTerms::default()
    };
    DerivationInput::new(model)
        .with_parameter("a", value)
        .with_constraint(DerivationConstraint::new(Constraint::new("line", line)).with_terms(terms))
}

/// The model's k.
fn k() -> f64 {
    nullspace::builtin::load("rp-line").unwrap().parameters()["k"]
}

fn entries(d: &Derivation, name: &str) -> Vec<String> {
    let q = d.quantity(name).unwrap_or_else(|| panic!("no {name}"));
    q.entries
        .iter()
        .map(|t| render(t, &d.symbols, Style::Text))
        .collect()
}

fn constraints_only() -> Options {
    Options {
        what: What::parse("dynamics,constraints").unwrap(),
        ..Options::default()
    }
}

#[test]
fn the_rp_arm_on_x_equals_k_built_in_code_gives_the_exams_forms() {
    let d = Derivation::new(&rp_on_line(k(), Some("k")), &constraints_only()).unwrap();
    // k stays a name: h = q2 cos q1 − k, not q2 cos q1 − 1
    assert_eq!(entries(&d, "h"), ["q2 c1 - k"]);
    assert_eq!(entries(&d, "A"), ["-q2 s1", "c1"]);
    assert_eq!(entries(&d, "Ȧ"), ["-(q̇2 s1 + q2 q̇1 c1)", "-q̇1 s1"]);
    assert_eq!(entries(&d, "B"), ["I1 + I2 + m2 (q2 - d)²", "0", "0", "m2"]);
    assert_eq!(
        entries(&d, "A_B#"),
        ["-m2 q2 s1", "c1 (I1 + I2 + m2 (q2 - d)²)"]
    );
    assert!(d.notes.is_empty(), "{:?}", d.notes);
    assert!(
        d.quantities
            .iter()
            .all(|q| q.check.is_none_or(|e| e <= 1e-12))
    );
}

#[test]
fn without_its_expression_the_constraint_value_is_a_number() {
    let d = Derivation::new(&rp_on_line(1.25, None), &constraints_only()).unwrap();
    assert_eq!(entries(&d, "h"), ["q2 c1 - 5/4"]);
    // A does not see the value
    assert_eq!(entries(&d, "A"), ["-q2 s1", "c1"]);
}

#[test]
fn a_parameter_of_the_input_stays_a_name() {
    // a = 0.6 is the input's own parameter (not the model's)
    let d = Derivation::new(&rp_on_line(0.6, Some("a")), &constraints_only()).unwrap();
    assert_eq!(entries(&d, "h"), ["q2 c1 - a"]);
    let i = d.symbols.parameter("a").unwrap();
    assert_eq!(d.symbols.parameter_values[i], 0.6);
    // a model parameter of the same name wins over the input's
    let model_k = k();
    let input = rp_on_line(model_k, Some("k")).with_parameter("k", 5.0);
    let d = Derivation::new(&input, &constraints_only()).unwrap();
    let i = d.symbols.parameter("k").unwrap();
    assert_eq!(d.symbols.parameter_values[i], model_k);
}

#[test]
fn the_input_built_in_code_derives_what_the_scenario_does() {
    let from_code = Derivation::new(&rp_on_line(k(), Some("k")), &Options::default()).unwrap();
    let ex2 = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
    let input = nullspace::io::derive_input::from_scenario(&ex2);
    assert_eq!(input.constraints[0].terms.value, Some(Scalar::from("k")));
    let from_file = Derivation::new(&input, &Options::default()).unwrap();
    let names =
        |d: &Derivation| -> Vec<String> { d.quantities.iter().map(|q| q.name.clone()).collect() };
    assert_eq!(names(&from_code), names(&from_file));
    for q in &from_file.quantities {
        assert_eq!(
            entries(&from_code, &q.name),
            entries(&from_file, &q.name),
            "{}",
            q.name
        );
        let a = from_code.quantity(&q.name).unwrap();
        assert_eq!(a.value, q.value, "{}", q.name);
    }
}

#[test]
fn the_code_built_input_matches_the_reference_fixture() {
    let d = Derivation::new(&rp_on_line(k(), Some("k")), &constraints_only()).unwrap();
    crate::symbolic::assert_matches_the_ex2_fixture(&d);
}

#[test]
fn an_expression_that_disagrees_with_its_number_is_refused() {
    // k = 0.8 but the constraint holds 2: the closed form and the numeric check would read
    // two different constraints
    let mut input = rp_on_line(k(), Some("k"));
    input.constraints[0].constraint.kind = ConstraintKind::PointCoordinate {
        frame: "ee".into(),
        point: nalgebra::Vector3::zeros(),
        component: 0,
        value: 2.0,
    };
    let err = Derivation::new(&input, &constraints_only())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("constraint 'line' value") && err.contains("is 0.8") && err.contains("is 2"),
        "{err}"
    );
}

#[test]
fn a_task_point_written_with_a_parameter_stays_symbolic() {
    // the exam's exercise 1: the tip of link 3, l3 along its x axis
    let model = nullspace::builtin::load("planar3r-absolute").unwrap();
    let l3 = model.parameters()["l3"];
    let frame = model.frame_id("link3").unwrap();
    let tip = Task::new(
        "tip",
        TaskKind::Position {
            frame,
            point: nalgebra::Vector3::new(l3, 0.0, 0.0),
            components: vec![0, 1],
        },
    );
    let stack = Stack::sequential(&model, vec![tip]).unwrap();
    let terms = SymbolicTerms {
        point: Some([Scalar::from("l3"), Scalar::from(0.0), Scalar::from(0.0)]),
        ..SymbolicTerms::default()
    };
    let options = Options {
        what: What::parse("jacobians").unwrap(),
        ..Options::default()
    };
    let symbolic = DerivationInput::new(model.clone()).with_stack(stack.clone(), vec![terms]);
    let d = Derivation::new(&symbolic, &options).unwrap();
    let numeric = Derivation::new(
        &DerivationInput::new(model).with_stack(stack, Vec::new()),
        &options,
    )
    .unwrap();
    let f = entries(&d, "f1");
    assert!(f.iter().any(|e| e.contains("l3")), "{f:?}");
    let g = entries(&numeric, "f1");
    assert!(g.iter().all(|e| !e.contains("l3")), "{g:?}");
}

#[test]
fn the_symbolic_crate_does_not_depend_on_the_file_formats() {
    let manifest = include_str!("../../nullspace-symbolic/Cargo.toml");
    let deps = manifest
        .split("[dependencies]")
        .nth(1)
        .and_then(|s| s.split("\n[").next())
        .unwrap();
    assert!(deps.contains("nullspace-core"), "{deps}");
    assert!(!deps.contains("nullspace-io"), "{deps}");
}

#[test]
fn the_prelude_has_the_derivation_input() {
    use nullspace::prelude::*;
    let model = builtin::load("rp-line").unwrap();
    let k = model.parameters()["k"];
    let line = ConstraintKind::PointCoordinate {
        frame: "ee".into(),
        point: nalgebra::Vector3::zeros(),
        component: 0,
        value: k,
    };
    let terms = SymbolicTerms {
        value: Some("k".into()),
        ..SymbolicTerms::default()
    };
    let input = DerivationInput::new(model).with_constraint(
        DerivationConstraint::new(Constraint::new("line", line)).with_terms(terms),
    );
    let d = Derivation::new(&input, &nullspace::symbolic::Options::default()).unwrap();
    assert_eq!(entries(&d, "h"), ["q2 c1 - k"]);
}

#[test]
fn the_derivation_errors_say_what_kind_they_are() {
    use nullspace::{Error, ErrorKind};
    // an unknown group lists the known ones
    let err = What::parse("inverse").unwrap_err();
    assert!(matches!(err, Error::UnknownName { .. }), "{err:?}");
    let text = err.to_string();
    assert!(
        text.contains("unknown group 'inverse'") && text.contains("jacobians"),
        "{text}"
    );
    // a budget spent is a limit reached
    let no_time = Options {
        budget: std::time::Duration::ZERO,
        ..Options::default()
    };
    let err = Derivation::new(&rp_on_line(k(), Some("k")), &no_time).unwrap_err();
    assert!(matches!(err, Error::OutOfRange { .. }), "{err:?}");
    assert!(err.to_string().contains("time budget"), "{err}");
    // a weld has no polynomial closed form: unsupported, not a bad argument
    let mut input = rp_on_line(k(), None);
    input.constraints[0].constraint.kind = ConstraintKind::Weld {
        frame_a: "ee".into(),
        frame_b: "base".into(),
        offset: Default::default(),
    };
    let err = Derivation::new(&input, &constraints_only()).unwrap_err();
    assert!(matches!(err, Error::Unsupported { .. }), "{err:?}");
    assert_eq!(err.kind(), ErrorKind::Model);
    assert!(
        err.to_string().contains("constraint 'line'") && err.to_string().contains("weld"),
        "{err}"
    );
    // the number and its expression disagreeing is an inconsistent combination
    let mut input = rp_on_line(k(), Some("k"));
    input.constraints[0].constraint.kind = ConstraintKind::JointValue {
        coordinate: 0,
        value: 3.0,
    };
    let err = Derivation::new(&input, &constraints_only()).unwrap_err();
    assert!(matches!(err, Error::InvalidArgument { .. }), "{err:?}");
}
