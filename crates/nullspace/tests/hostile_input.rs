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
        let err = load_model(model_with_mass(&nested))
            .unwrap_err()
            .to_string();
        assert!(err.contains("nested more than 256 deep"), "{err}");
        assert!(
            err.len() < 1000,
            "the error echoes the whole input: {} bytes",
            err.len()
        );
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
        let text = nullspace::builtin::scenario_text("ex2").unwrap().replace(
            r#"value = "k""#,
            &format!(r#"value = "{}k""#, "-".repeat(20_000)),
        );
        let file = scenario::parse(&text, "signs.toml").unwrap();
        let err = scenario::build(file, "signs.toml", None, &[])
            .unwrap_err()
            .to_string();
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
        assert_eq!(
            format!("{e:?}").len(),
            format!("Expr {{ root: Node({text}) }}").len()
        );
        // a product and a difference chain too, then every tree dropped
        let product = Expr::parse(&vec!["x"; n].join("*")).unwrap();
        assert_eq!(product.eval(&params(&[("x", 1.0)])).unwrap(), 1.0);
        let difference = Expr::parse(&vec!["x"; n].join("-")).unwrap();
        assert_eq!(
            difference.eval(&params(&[("x", 1.0)])).unwrap(),
            2.0 - n as f64
        );
        // the model loads with a long mass expression: 20,000 terms of 2e-5 kg
        let model = load_model(model_with_mass(&vec!["m1*0.00002"; 20_000].join(" + "))).unwrap();
        let total: f64 = model.bodies().iter().map(|b| b.inertia.mass).sum();
        assert!((total - 1.4).abs() < 1e-9, "{total}");
        // a syntax error at the end of a long chain drops the partial tree
        assert!(Expr::parse(&format!("{sum} +")).is_err());
    });
}

#[test]
fn a_long_formula_is_refused_quickly_instead_of_hanging() {
    use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet, MAX_FORMULA_WORK};
    on_small_stack(|| {
        let model = nullspace::builtin::load("rp-line").unwrap();
        let set = |expression: String| {
            let c = Constraint::new("f", ConstraintKind::Formula { expression });
            ConstraintSet::new(&model, vec![c])
        };
        // 200 factors, 600 bytes: 16 s in a release build and minutes in a debug one before
        // the budget; now refused within the budget's work (2 s in a debug build)
        let start = Instant::now();
        let err = set(vec!["q1*"; 199].concat() + "q2")
            .unwrap_err()
            .to_string();
        assert!(err.contains(&MAX_FORMULA_WORK.to_string()), "{err}");
        assert!(err.contains("constraint 'f'"), "{err}");
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "{:?}",
            start.elapsed()
        );
        // a product of 40 factors is fine, and its gradient is right: f = q1^20 q2^20
        let mut s = set(vec!["q1*q2"; 20].join("*")).unwrap();
        let mut data = nullspace::Data::new(&model);
        let q = [1.1, 0.9];
        s.evaluate(&model, &mut data, &q, &[0.0, 0.0]).unwrap();
        let a = s.jacobian();
        let f = (q[0] * q[1]).powi(20);
        assert!((a[(0, 0)] - 20.0 * f / q[0]).abs() < 1e-12 * f.abs() * 20.0);
        assert!((a[(0, 1)] - 20.0 * f / q[1]).abs() < 1e-12 * f.abs() * 20.0);
    });
}

#[test]
fn nan_propagates_through_min_and_max() {
    let none = BTreeMap::new();
    for text in [
        "max(1, 0/0)",
        "min(2, ln(-1))",
        "max(0/0, 1)",
        "min(sqrt(-1), -5)",
    ] {
        let e = Expr::parse(text).unwrap();
        assert_eq!(e.eval(&none), Err(EvalError::NotFinite), "{text}");
        assert!(e.compile(&[]).unwrap().eval(&[]).is_nan(), "{text}");
        assert_eq!(
            e.simplified().eval(&none),
            Err(EvalError::NotFinite),
            "{text}"
        );
    }
    let err = load_model(model_with_mass("max(1, 0/0)"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("not finite"), "{err}");
    // the derivative of max goes through sign(a - b): NaN there too
    let d = Expr::parse("max(x, 0/0)").unwrap().derivative("x");
    assert!(d.eval(&params(&[("x", 1.0)])).is_err(), "{d}");
}

#[test]
fn non_finite_literals_are_syntax_errors() {
    for (text, column) in [("1e999", 1), ("2*1e400 + x", 3), ("-1e309", 2)] {
        let err = Expr::parse(text).unwrap_err();
        assert_eq!(err.column, column, "{text}: {err}");
        assert!(err.message.contains("out of range"), "{text}: {err}");
    }
    let err = load_model(model_with_mass("1e999"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("'1e999' is out of range"), "{err}");
    // huge but finite literals are kept and written back exactly
    let e = Expr::parse("1.7976931348623157e308 - x").unwrap();
    let back = Expr::parse(&e.to_string()).unwrap();
    assert_eq!(back, e);
    // a non-finite number built through the API is written as a quotient that parses back
    for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
        let e = Expr::parse("2*k - x").unwrap();
        let text = e
            .replace_names(|n| (n == "k").then(|| Expr::number(x)))
            .to_string();
        assert!(!text.contains("inf") && !text.contains("NaN"), "{text}");
        let back = Expr::parse(&text).unwrap();
        assert_eq!(
            back.eval(&params(&[("x", 1.0)])),
            Err(EvalError::NotFinite),
            "{text}"
        );
    }
}

/// A random expression over x and y, `depth` deep, with numbers that overflow, underflow or
/// vanish so that the simplifications meet NaN and infinities.
fn random_expression(rng: &mut SplitMix64, depth: usize) -> String {
    const ATOMS: [&str; 12] = [
        "x", "y", "0", "1", "-1", "2", "0.5", "1e300", "1e-300", "pi", "-0", "3",
    ];
    const UNARY: [&str; 12] = [
        "sin", "cos", "exp", "ln", "sqrt", "abs", "sign", "atan", "tan", "asin", "log10", "-",
    ];
    const BINARY: [&str; 5] = ["+", "-", "*", "/", "^"];
    const TWO: [&str; 3] = ["min", "max", "atan2"];
    if depth == 0 || rng.below(4) == 0 {
        return ATOMS[rng.below(ATOMS.len())].to_string();
    }
    let a = random_expression(rng, depth - 1);
    match rng.below(3) {
        0 => match UNARY[rng.below(UNARY.len())] {
            "-" => format!("-({a})"),
            f => format!("{f}({a})"),
        },
        1 => {
            let b = random_expression(rng, depth - 1);
            format!("({a}){}({b})", BINARY[rng.below(BINARY.len())])
        }
        _ => {
            let b = random_expression(rng, depth - 1);
            format!("{}({a}, {b})", TWO[rng.below(TWO.len())])
        }
    }
}

/// The value, or None when it is not finite.
fn value(e: &Expr, x: f64, y: f64) -> Option<f64> {
    match e.eval(&params(&[("x", x), ("y", y)])) {
        Ok(v) => Some(v),
        Err(EvalError::NotFinite) => None,
        Err(other) => panic!("{e}: {other}"),
    }
}

#[test]
fn simplification_and_display_never_change_a_value() {
    let mut rng = SplitMix64::new(11);
    let points = [
        (0.0, 0.0),
        (1.0, -1.0),
        (0.3, 2.5),
        (-2.0, 0.5),
        (1e-300, 1e300),
    ];
    let mut finite = 0;
    for _ in 0..4000 {
        let text = random_expression(&mut rng, 5);
        let e = Expr::parse(&text).unwrap();
        let simple = e.simplified();
        let printed = Expr::parse(&e.to_string()).unwrap();
        let printed_simple = Expr::parse(&simple.to_string()).unwrap();
        let substituted = e.replace_names(|n| (n == "y").then(|| Expr::number(0.5)));
        let mut compiled = simple.compile(&["x", "y"]).unwrap();
        for (x, y) in points {
            let v = value(&e, x, y);
            finite += usize::from(v.is_some());
            assert_eq!(
                value(&simple, x, y),
                v,
                "{text} simplified to {simple} at ({x}, {y})"
            );
            assert_eq!(
                value(&printed, x, y),
                v,
                "{text} printed as {e} at ({x}, {y})"
            );
            assert_eq!(value(&printed_simple, x, y), v, "{simple} at ({x}, {y})");
            let c = compiled.eval(&[x, y]);
            assert_eq!(
                c.is_finite().then_some(c),
                v,
                "{text} compiled at ({x}, {y})"
            );
            if y == 0.5 {
                assert_eq!(
                    value(&substituted, x, 0.0),
                    v,
                    "{text} with y = 0.5: {substituted}"
                );
            }
        }
    }
    // the campaign meets both outcomes often
    assert!(
        finite > 4000 && finite < 16_000,
        "{finite} finite values of 20,000"
    );
}

/// A model file with `extra` appended (a key the schema does not know, after the bomb).
fn toml_with(extra: &str) -> String {
    model_with_mass("1.0") + extra
}

#[test]
fn toml_depth_bombs_are_errors() {
    on_small_stack(|| {
        let n = 100_000;
        for bomb in [
            format!("bomb = {}{}\n", "[".repeat(n), "]".repeat(n)),
            format!("bomb = {}1{}\n", "{a = ".repeat(n), "}".repeat(n)),
            format!("{} = 1\n", vec!["a"; n].join(".")),
            format!("[{}]\n", vec!["a"; n].join(".")),
        ] {
            let err = load_model(toml_with(&bomb)).unwrap_err().to_string();
            assert!(
                err.starts_with("bomb.toml:"),
                "{}",
                &err[..err.len().min(300)]
            );
            let err = scenario::parse(&bomb, "bomb.toml").unwrap_err().to_string();
            assert!(
                err.starts_with("bomb.toml:"),
                "{}",
                &err[..err.len().min(300)]
            );
        }
    });
}

#[test]
fn xml_depth_bombs_are_errors() {
    on_small_stack(|| {
        let n = 100_000;
        let bomb = format!(
            "<robot name=\"r\"><link name=\"base\"/>{}{}</robot>",
            "<a>".repeat(n),
            "</a>".repeat(n)
        );
        // roxmltree parses without recursion: the unknown element is ignored, and noted
        let loaded = nullspace::io::urdf::parse(&bomb, "bomb.urdf").unwrap();
        assert!(
            loaded.notes.iter().any(|n| n.contains("<a>")),
            "{:?}",
            loaded.notes
        );
    });
}

/// A serial chain of `n` revolute links, 0.1 m apart.
fn urdf_chain(n: usize) -> String {
    let mut s = String::from("<robot name=\"long\"><link name=\"l0\"/>\n");
    for i in 1..=n {
        s += &format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link>\n<joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0.1 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n",
            i - 1
        );
    }
    s + "</robot>"
}

#[test]
fn a_chain_of_a_hundred_thousand_links_is_refused_at_once() {
    on_small_stack(|| {
        let start = Instant::now();
        let text = urdf_chain(100_000);
        let err = nullspace::io::urdf::parse(&text, "long.urdf")
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("long.urdf:2000:"), "{err}"); // the 1001st link (l1000)
        assert!(
            err.contains("100001 <link> elements, more than the 1000"),
            "{err}"
        );
        // as a TOML description: refused when built
        let chain = nullspace::model::planar::planar_chain(&"R".repeat(100_000), &[0.1; 100_000]);
        let err = chain.unwrap().build().unwrap_err().to_string();
        assert!(err.contains("MAX_LINKS"), "{err}");
        // linear work is ~15 s in a debug build on a loaded 2-core machine (56 s once at a
        // load of 8); anything quadratic in 10⁵ links would take hours
        assert!(
            start.elapsed() < Duration::from_secs(180),
            "{:?}",
            start.elapsed()
        );
        // a chain of 300 links loads, and its tree walks are fine on a small stack
        let model = nullspace::io::urdf::parse(&urdf_chain(300), "300.urdf")
            .and_then(|d| d.build())
            .unwrap();
        assert_eq!(model.nq(), 300);
        let text = nullspace::io::toml::model_to_string(&model).unwrap();
        assert_eq!(
            nullspace::io::toml::parse(&text, "300.toml")
                .unwrap()
                .build()
                .unwrap()
                .nq(),
            300
        );
    });
}

#[allow(dead_code)]
#[path = "../../../examples/fuzz.rs"]
mod fuzz;

/// The fuzz target of every parser (examples/fuzz.rs), a short fixed-seed pass: the long
/// campaigns run with `cargo run --release -p nullspace --example fuzz -- --iterations N`.
#[test]
fn every_parser_survives_a_fixed_seed_fuzz_pass() {
    on_small_stack(|| {
        for (target, iterations) in [
            ("expr", 1500),
            ("toml", 150),
            ("scenario", 100),
            ("urdf", 60),
        ] {
            if let Err(failure) = fuzz::run(target, 2026, iterations, false) {
                panic!("{failure}");
            }
        }
    });
}
