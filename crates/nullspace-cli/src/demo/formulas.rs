//! The demo's closed forms: `nullspace derive` on both exercises, each formula with its
//! value at the exercise's initial state, and the exam's printed A_B# denominator compared
//! with the derived one (the comparison is computed, not copied).

use crate::render::format::tuple;
use nullspace::io::scenario;
use nullspace::io::scenario::Scenario;
use nullspace::symbolic::poly::Point;
use nullspace::symbolic::{Derivation, Options, What, output, render};
use std::fmt::Write;

/// The exam's printed denominator of A_B# (Robotics II, 9 January 2013, exercise 2).
const EXAM_PINV_DENOMINATOR: &str = "I1 + I2 + m2*q2^2 + m2*d*(d - 2*q2)*cos(q1)^2";

fn derive(sc: &Scenario, what: &str, numeric: &[&str]) -> anyhow::Result<Derivation> {
    Ok(Derivation::new(
        &nullspace::io::derive_input::from_scenario(sc),
        &Options {
            what: What::parse(what)?,
            numeric_parameters: numeric.iter().map(|s| s.to_string()).collect(),
            ..Options::default()
        },
    )?)
}

/// Each quantity's closed form, then its value at (q, q̇).
fn with_values(d: &Derivation, q: &[f64], v: &[f64]) -> String {
    let point = Point {
        q: q.to_vec(),
        v: v.to_vec(),
        parameters: d.symbols.parameter_values.clone(),
    };
    let mut s = String::new();
    for quantity in &d.quantities {
        let check = quantity
            .check
            .map(|e| format!(" (checked: {e:.1e})"))
            .unwrap_or_default();
        let _ = writeln!(s, "  {} — {}{check}", quantity.name, quantity.title);
        s.push_str(&output::quantity_text(d, quantity, 100));
        let value = d.evaluate(quantity, &point);
        let _ = writeln!(
            s,
            "    value here: {}",
            tuple(value.transpose().as_slice(), 6)
        );
    }
    s
}

/// The closed forms of both exercises: the text, and each derivation's JSON.
pub struct Formulas {
    /// The text section.
    pub text: String,
    /// `derive --format json` of exercise 1.
    pub exercise1: serde_json::Value,
    /// `derive --format json` of exercise 2, with the comparison to the exam's printed form.
    pub exercise2: serde_json::Value,
}

/// The closed forms of both exercises.
pub fn formulas() -> anyhow::Result<Formulas> {
    let mut s = String::new();
    let ex1 = scenario::load("builtin:ex1", &[])?;
    let d1 = derive(&ex1, "jacobians,det,projected", &["l1", "l2", "l3"])?;
    let _ = writeln!(
        s,
        "\nClosed forms, exercise 1 (nullspace derive builtin:ex1 --what jacobians,det,projected --numeric l1,l2,l3),\n  at q = {} (rad):",
        tuple(&ex1.initial_q, 4)
    );
    s.push_str(&with_values(
        &d1,
        &ex1.initial_q,
        &vec![0.0; ex1.model.nq()],
    ));
    for (name, meaning) in [
        (
            "det(J1 J1ᵀ)",
            "the singularities of task 1 (the three links parallel)",
        ),
        ("det(J2 J2ᵀ)", "the singularities of task 2"),
        (
            "det J_E",
            "the singularities of the extended Jacobian, algorithmic where both tasks are regular; \
             J2P1 carries det J_E as a factor, so there task 2 is lost although J2 has full rank",
        ),
    ] {
        let zero = d1
            .quantity(name)
            .and_then(|q| output::zero_set(&d1, q))
            .ok_or_else(|| anyhow::anyhow!("the derivation of exercise 1 has no {name}"))?;
        let _ = writeln!(s, "  {name} = 0 where {zero}: {meaning}");
    }

    let ex2 = scenario::load("builtin:ex2", &[])?;
    let mut d2 = derive(&ex2, "dynamics,constraints", &[])?;
    let _ = writeln!(
        s,
        "\nClosed forms, exercise 2 (nullspace derive builtin:ex2), at q = {}, q̇ = {}:",
        tuple(&ex2.initial_q, 4),
        tuple(&ex2.initial_v, 4)
    );
    s.push_str(&with_values(&d2, &ex2.initial_q, &ex2.initial_v));
    let denominator = d2
        .quantity("A_B#")
        .map(|q| q.value.denominator.clone())
        .ok_or_else(|| anyhow::anyhow!("derive gave no A_B#"))?;
    let (diff, tree) = d2.difference(EXAM_PINV_DENOMINATOR, &denominator)?;
    let printed = "I1 + I2 + m2 q2² + m2 d (d - 2 q2) cos² q1";
    let difference = render::render(&tree, &d2.symbols, render::Style::Text);
    let mut exercise2 = crate::artifacts::derivation::to_json(&d2);
    exercise2["exam_printed_pinv_denominator"] = serde_json::json!({
        "printed": EXAM_PINV_DENOMINATOR,
        "printed_minus_derived": difference,
        "agrees": diff.is_zero(),
    });
    if diff.is_zero() {
        let _ = writeln!(
            s,
            "  the exam's printed denominator of A_B#, {printed}, agrees with D"
        );
    } else {
        let _ = writeln!(
            s,
            "  the exam's printed denominator of A_B#, {printed}, is not D:\n    printed - D = {difference} — the exam's form lacks the factor cos² q1 on I1 + I2 (a typo)"
        );
    }
    Ok(Formulas {
        text: s,
        exercise1: crate::artifacts::derivation::to_json(&d1),
        exercise2,
    })
}
