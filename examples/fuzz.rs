//! A fuzz target per parser: a seeded, in-process mutation loop (stable Rust, no external
//! fuzzer) over the expression parser, TOML models, scenarios and URDF. Each input is one
//! mutation of a shipped text (truncation, spans deleted, duplicated or repeated thousands of
//! times, parentheses piled up, odd tokens such as `1e999`, `0/0`, `max(1,`, quotes and
//! brackets inserted), and must satisfy, on the thread's own stack:
//!
//! - no panic (caught and reported with the input) and no stack overflow (that aborts the
//!   run: the input is the last one printed with `--verbose`);
//! - expressions: the simplified, printed-and-reparsed and compiled forms have the value of
//!   the parsed one at several points (NaN and infinities included), and a derivative within
//!   a budget compiles;
//! - models (TOML and URDF): a model that builds is written as TOML (`convert`) and that text
//!   reads back to a model with the same coordinates;
//! - scenarios: parsing and building either succeed or return an error.
//!
//! ```text
//! cargo run --release -p nullspace --example fuzz -- --target all --iterations 100000 --seed 7
//! ```
//!
//! A short fixed-seed pass of every target runs with `cargo test` (tests/hostile_input.rs).

use nullspace::expr::{EvalError, Expr};
use nullspace::rng::SplitMix64;
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The parsers with a fuzz target.
pub const TARGETS: [&str; 4] = ["expr", "toml", "scenario", "urdf"];

/// Tokens inserted at random places.
const ODD: [&str; 24] = [
    "nan", "inf", "1e999", "-1e309", "0/0", "max(1,", "min(", "(", ")", "((((", "-", "^", "\"",
    "[", "]", "{", "}", "=", "\n", "<", "/>", "é", "\0", "-0",
];

/// Formulas the expression target starts from.
const FORMULAS: [&str; 8] = [
    "q2*cos(q1) - k",
    "m*l^2/12",
    "atan2(y, x) + atan(x/y)",
    "min(x, y) * max(x^2, y)",
    "exp(-x^2/2) * cos(3*y) / sqrt(1 + y^2)",
    "(x - 1)^(-2) + y^0.5",
    "-(-(x))*sign(y) + abs(x - y)",
    "ln(2 + sin(x)) * y - log10(3 + y^2)",
];

/// One mutation of `text`.
pub fn mutate(text: &str, rng: &mut SplitMix64) -> String {
    let chars: Vec<char> = text.chars().collect();
    let n = chars.len();
    let at = rng.below(n.max(1));
    let s = |a: usize, b: usize| -> String { chars[a.min(n)..b.min(n)].iter().collect() };
    let len = 1 + rng.below(40);
    match rng.below(8) {
        0 => s(0, at),
        1 => s(0, at) + &s(at + len, n),
        2 => s(0, at + len) + &s(at, n),
        // a span repeated: long flat chains, deep nesting when it holds an opening
        3 => s(0, at) + &s(at, at + len).repeat(100 + rng.below(3000)) + &s(at, n),
        // parentheses piled around a span
        4 => {
            let k = 1 + rng.below(600);
            s(0, at) + &"(".repeat(k) + &s(at, at + len) + &")".repeat(k) + &s(at + len, n)
        }
        5 => {
            let b = rng.below(n.max(1));
            let (a, b) = (at.min(b), at.max(b));
            s(0, a) + &s(b, n) + &s(a, b)
        }
        _ => s(0, at) + ODD[rng.below(ODD.len())] + &s(at, n),
    }
}

/// The value of `e` at (x, y) with the other names at 0.7, or None when it is not finite.
fn value(e: &Expr, x: f64, y: f64) -> Result<Option<f64>, String> {
    let mut p: BTreeMap<String, f64> = e.names().into_iter().map(|n| (n, 0.7)).collect();
    p.insert("x".into(), x);
    p.insert("y".into(), y);
    match e.eval(&p) {
        Ok(v) => Ok(Some(v)),
        Err(EvalError::NotFinite) => Ok(None),
        Err(other) => Err(format!("{e}: {other}")),
    }
}

/// The expression target's checks on one input.
fn check_expression(text: &str) -> Result<(), String> {
    let Ok(e) = Expr::parse(text) else {
        return Ok(());
    };
    let names = e.names();
    let simple = e.simplified();
    let printed =
        Expr::parse(&e.to_string()).map_err(|err| format!("{e} does not reparse: {err}"))?;
    let vars: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut compiled = e.compile(&vars).map_err(|err| err.to_string())?;
    for (x, y) in [(0.0, 0.0), (1.3, -0.4), (-2.0, 3.0)] {
        let v = value(&e, x, y)?;
        for (form, other) in [("simplified", &simple), ("reprinted", &printed)] {
            if value(other, x, y)? != v {
                return Err(format!(
                    "{e}: {form} as {other} has another value at ({x}, {y})"
                ));
            }
        }
        let values: Vec<f64> = names
            .iter()
            .map(|n| match n.as_str() {
                "x" => x,
                "y" => y,
                _ => 0.7,
            })
            .collect();
        let c = compiled.eval(&values);
        if c.is_finite().then_some(c) != v {
            return Err(format!("{e}: compiled {c} at ({x}, {y}), evaluated {v:?}"));
        }
    }
    if let Some(var) = names.first() {
        if let Some(d) = e.derivative_within(var, &mut 100_000) {
            d.compile(&vars)
                .map_err(|err| format!("d/d{var} of {e}: {err}"))?;
        }
    }
    Ok(())
}

/// A model that builds is written as TOML, and that text builds the same coordinates.
fn check_model(loaded: nullspace::Result<nullspace::io::LoadedDescription>) -> Result<(), String> {
    let Ok(model) = loaded.and_then(|d| d.build()) else {
        return Ok(());
    };
    let text = nullspace::io::toml::model_to_string(&model).map_err(|e| e.to_string())?;
    let again = nullspace::io::toml::parse(&text, "converted.toml")
        .and_then(|d| d.build())
        .map_err(|e| format!("convert wrote a model that does not read back: {e}"))?;
    if again.coordinate_names() != model.coordinate_names() {
        return Err("convert changed the coordinates".into());
    }
    Ok(())
}

/// The texts a target starts from.
fn seeds(target: &str) -> Result<Vec<String>, String> {
    let texts = |names: &[&str]| -> Result<Vec<String>, String> {
        names
            .iter()
            .map(|n| {
                nullspace::builtin::text(n)
                    .map(str::to_string)
                    .map_err(|e| e.to_string())
            })
            .collect()
    };
    Ok(match target {
        "expr" => FORMULAS.iter().map(|s| s.to_string()).collect(),
        "toml" => texts(&["planar3r-absolute", "rp-line", "planar3r"])?,
        "urdf" => texts(&["panda", "ur5"])?,
        "scenario" => nullspace::builtin::SCENARIOS
            .iter()
            .map(|n| nullspace::builtin::scenario_text(n).map(str::to_string))
            .collect::<nullspace::Result<_>>()
            .map_err(|e| e.to_string())?,
        other => {
            return Err(format!(
                "unknown target '{other}' (expected {})",
                TARGETS.join(", ")
            ));
        }
    })
}

/// One input through its target's checks.
fn check(target: &str, text: &str) -> Result<(), String> {
    match target {
        "expr" => check_expression(text),
        "toml" => check_model(
            nullspace::io::toml::parse(text, "fuzz.toml").map(|description| {
                nullspace::io::LoadedDescription {
                    description,
                    notes: Vec::new(),
                }
            }),
        ),
        "urdf" => check_model(nullspace::io::urdf::parse(text, "fuzz.urdf")),
        _ => {
            if let Ok(file) = nullspace::io::scenario::parse(text, "fuzz.toml") {
                let _ = nullspace::io::scenario::build(file, "fuzz.toml", None, &[]);
            }
            Ok(())
        }
    }
}

/// Runs `iterations` mutated inputs through `target` from `seed`; the first failure (a
/// violated property or a panic) is returned with an excerpt of its input.
pub fn run(target: &str, seed: u64, iterations: usize, verbose: bool) -> Result<(), String> {
    let seeds = seeds(target)?;
    let mut rng = SplitMix64::new(seed);
    for i in 0..iterations {
        let base = &seeds[rng.below(seeds.len())];
        let mut text = mutate(base, &mut rng);
        if rng.below(3) == 0 {
            text = mutate(&text, &mut rng);
        }
        if verbose {
            eprintln!("{target} #{i}: {} bytes", text.len());
        }
        let outcome = catch_unwind(AssertUnwindSafe(|| check(target, &text)));
        let failure = match outcome {
            Ok(Ok(())) => continue,
            Ok(Err(message)) => message,
            Err(_) => "panicked".to_string(),
        };
        let excerpt: String = text.chars().take(300).collect();
        return Err(format!(
            "{target} input #{i} (seed {seed}): {failure}\n--- input (first 300 characters) ---\n{excerpt}"
        ));
    }
    Ok(())
}

/// `--target expr|toml|scenario|urdf|all --iterations N --seed S [--verbose]`.
#[allow(dead_code)]
pub fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
    };
    let target = value("--target").map_or("all", String::as_str);
    let parse = |flag: &str, default: u64| -> Result<u64, String> {
        value(flag).map_or(Ok(default), |v| {
            v.parse().map_err(|_| format!("{flag} {v}: not a number"))
        })
    };
    let (iterations, seed) = (parse("--iterations", 1000)? as usize, parse("--seed", 1)?);
    let verbose = args.iter().any(|a| a == "--verbose");
    let targets: Vec<&str> = if target == "all" {
        TARGETS.to_vec()
    } else {
        vec![target]
    };
    for t in targets {
        let start = std::time::Instant::now();
        run(t, seed, iterations, verbose)?;
        println!(
            "{t}: {iterations} inputs, no failure ({:.1} s)",
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
