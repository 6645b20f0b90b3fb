//! Bad input cannot take the process down (issue 11 §6): inputs built to overflow the stack
//! (deeply nested or very long expressions, XML and TOML depth bombs, long chains of links),
//! to hang the symbolic derivatives of a `formula` constraint, or to slip non-finite values
//! through `min`, `max`, literals and simplification. Every bomb runs in-process on a thread
//! with a 2 MiB stack (the default of a test thread) and must come back as an error or a
//! right answer.

use nullspace::expr::{EvalError, Expr, MAX_DEPTH, MAX_NODES};
use nullspace::io::scenario;
use nullspace::rng::SplitMix64;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// Runs `f` on a thread with a 2 MiB stack and returns its result: a stack overflow aborts
/// the whole test binary, so a pass means there was none.
fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap()
}

/// The two-link model of the docs with `mass` replaced.
fn model_with_mass(mass: &str) -> String {
    format!(
        r#"format = "nullspace-model"
version = 1
name = "two-link"
[parameters]
m1 = 1.0
[[planar.links]]
joint = "revolute"
length = 0.5
mass = "{mass}"
[[planar.links]]
joint = "revolute"
length = 0.5
mass = 1.0
"#
    )
}

fn load_model(text: String) -> nullspace::Result<nullspace::Model> {
    nullspace::io::toml::parse(&text, "bomb.toml")?.build()
}

fn params(pairs: &[(&str, f64)]) -> BTreeMap<String, f64> {
    pairs.iter().map(|(k, v)| (k.to_string(), *v)).collect()
}

#[test]
fn deeply_nested_expressions_are_refused_with_their_column() {
    on_small_stack(|| {
        let nested = format!("{}m1{}", "(".repeat(10_000), ")".repeat(10_000));
        let err = Expr::parse(&nested).unwrap_err();
        assert_eq!(err.column, MAX_DEPTH + 1, "{err}");
        assert!(err.message.contains("nested more than 256 deep"), "{err}");
        let err = load_model(model_with_mass(&nested)).unwrap_err().to_string();
        assert!(err.contains("nested more than 256 deep"), "{err}");
        assert!(err.len() < 1000, "the error echoes the whole input: {} bytes", err.len());
        // prefix signs, exponents and function calls count the same way
        for bomb in [
            format!("{}1", "-".repeat(20_000)),
            format!("{}1", "+".repeat(20_000)),
            format!("{}1", "2^".repeat(20_000)),
            format!("{}1{}", "sin(".repeat(20_000), ")".repeat(20_000)),
        ] {
            let err = Expr::parse(&bomb).unwrap_err();
            assert!(err.message.contains("nested more than"), "{err}");
        }
        // just inside the limit: parses, evaluates, prints, differentiates
        let e = Expr::parse(&format!("{}x", "-".repeat(MAX_DEPTH - 1))).unwrap();
        assert_eq!(e.eval(&params(&[("x", 2.0)])).unwrap(), -2.0);
        let d = Expr::parse(&format!("{}x{}", "sin(".repeat(200), ")".repeat(200))).unwrap();
        let back = Expr::parse(&d.derivative("x").to_string()).unwrap();
        assert!(back.eval(&params(&[("x", 0.1)])).unwrap().is_finite());
    });
}

#[test]
fn a_constraint_value_of_twenty_thousand_signs_is_an_error() {
    on_small_stack(|| {
        let text = nullspace::builtin::scenario_text("ex2")
            .unwrap()
            .replace(r#"value = "k""#, &format!(r#"value = "{}k""#, "-".repeat(20_000)));
        let file = scenario::parse(&text, "signs.toml").unwrap();
        let err = scenario::build(file, "signs.toml", None, &[]).unwrap_err().to_string();
        assert!(err.contains("nested more than 256 deep"), "{err}");
    });
}

#[test]
fn long_flat_chains_are_walked_without_recursion() {
    on_small_stack(|| {
        // 10^5 terms: refused by the node count, with the column where the limit is passed
        let huge = vec!["m1"; 100_000].join("+");
        let err = Expr::parse(&huge).unwrap_err();
        assert!(err.message.contains("more than 100000"), "{err}");
        assert!(load_model(model_with_mass(&huge)).is_err());
        // just under the limit: a left-deep tree 50,000 deep, through every walker
        let n = MAX_NODES / 2;
        let sum = vec!["m1"; n].join("+");
        let e = Expr::parse(&sum).unwrap();
        let m = params(&[("m1", 0.5)]);
        assert_eq!(e.eval(&m).unwrap(), 0.5 * n as f64);
        let text = e.to_string();
        assert_eq!(Expr::parse(&text).unwrap(), e); // Display, parse, PartialEq
        let copy = e.clone();
        assert_eq!(copy, e);
        assert_eq!(e.derivative("m1").eval(&m).unwrap(), n as f64);
        let replaced = e.replace_names(|s| (s == "m1").then(|| Expr::name("q1")));
        let mut c = replaced.compile(&["q1"]).unwrap();
        assert_eq!(c.eval(&[2.0]), 2.0 * n as f64);
        assert_eq!(format!("{e:?}").len(), format!("Expr {{ root: Node({text}) }}").len());
        // a product and a difference chain too, then every tree dropped
        let product = Expr::parse(&vec!["x"; n].join("*")).unwrap();
        assert_eq!(product.eval(&params(&[("x", 1.0)])).unwrap(), 1.0);
        let difference = Expr::parse(&vec!["x"; n].join("-")).unwrap();
        assert_eq!(difference.eval(&params(&[("x", 1.0)])).unwrap(), 2.0 - n as f64);
        // the model loads with a long mass expression: 20,000 terms of 2e-5 kg
        let model = load_model(model_with_mass(&vec!["m1*0.00002"; 20_000].join(" + "))).unwrap();
        let total: f64 = model.bodies().iter().map(|b| b.inertia.mass).sum();
        assert!((total - 1.4).abs() < 1e-9, "{total}");
        // a syntax error at the end of a long chain drops the partial tree
        assert!(Expr::parse(&format!("{sum} +")).is_err());
    });
}
