//! The closed forms of `nullspace::symbolic`: the exam's forms, numeric agreement on the
//! built-in and URDF robots (Derivation::new itself fails above 1e-12), the generated Rust
//! and Python, the budget and unsupported input.

use nullspace::io::scenario::{self, Scenario};
use nullspace::symbolic::{self, Derivation, Options, What, output, render};

fn load(spec: &str) -> Scenario {
    scenario::load(spec, &[]).unwrap()
}

fn write_scenario(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("nullspace-symbolic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

fn derive(sc: &Scenario, what: &str, numeric: &[&str]) -> Derivation {
    let options = Options {
        what: What::parse(what).unwrap(),
        numeric_parameters: numeric.iter().map(|s| s.to_string()).collect(),
        ..Options::default()
    };
    Derivation::new(&nullspace::io::derive_input::from_scenario(sc), &options).unwrap()
}

/// A scenario on `random_tree(n, seed)`: the tasks and constraints given as TOML (`{tip}`
/// stands for the last link, `l{n}`), written next to its model under `tag`.
fn tree_scenario(tag: &str, n: usize, seed: u64, sections: &str) -> Scenario {
    let desc = crate::common::random_tree(n, seed);
    let model_text = nullspace::io::toml::to_string(&desc).unwrap();
    let model_path = write_scenario(&format!("{tag}_{n}_{seed}.toml"), &model_text);
    let text = format!(
        "format = \"nullspace-scenario\"\nversion = 1\nname = \"tree\"\nmodel = \"{model_path}\"\n{}",
        sections.replace("{tip}", &format!("l{n}"))
    );
    load(&write_scenario(
        &format!("{tag}_{n}_{seed}_scenario.toml"),
        &text,
    ))
}

fn entries(d: &Derivation, name: &str) -> Vec<String> {
    let q = d
        .quantity(name)
        .unwrap_or_else(|| panic!("no quantity {name}"));
    q.entries
        .iter()
        .map(|t| render::render(t, &d.symbols, render::Style::Text))
        .collect()
}

#[test]
fn exercise_1_reaches_the_exams_forms() {
    let sc = load("builtin:ex1");
    let d = derive(&sc, "jacobians,det", &["l1", "l2", "l3"]);
    assert_eq!(entries(&d, "f1"), ["c1 + c2 + c3", "s1 + s2 + s3"]);
    assert_eq!(entries(&d, "J1"), ["-s1", "-s2", "-s3", "c1", "c2", "c3"]);
    assert_eq!(entries(&d, "f2"), ["s1 + s2"]);
    assert_eq!(entries(&d, "J2"), ["c1", "c2", "0"]);
    assert_eq!(entries(&d, "det J_E"), ["-c3 sin(q2 - q1)"]);
    // the task singularities, as sums of squared minors (Cauchy–Binet): task 1 is singular
    // exactly when the three links are aligned, task 2 when c1 = c2 = 0
    assert_eq!(
        entries(&d, "det(J1 J1ᵀ)"),
        ["sin(q2 - q1)² + sin(q3 - q1)² + sin(q3 - q2)²"]
    );
    assert_eq!(entries(&d, "det(J2 J2ᵀ)"), ["c1² + c2²"]);
    // with the lengths as parameters
    let d = derive(&sc, "det", &[]);
    assert_eq!(entries(&d, "det J_E"), ["-l1 l2 l3 c3 sin(q2 - q1)"]);
    assert_eq!(
        entries(&d, "det(J1 J1ᵀ)"),
        ["l1² l2² sin(q2 - q1)² + l1² l3² sin(q3 - q1)² + l2² l3² sin(q3 - q2)²"]
    );
    assert_eq!(entries(&d, "det(J2 J2ᵀ)"), ["l1² c1² + l2² c2²"]);
    // the projector's denominator det(J1 J1ᵀ) reads the same way
    let d = derive(&sc, "projected", &["l1", "l2", "l3"]);
    let q = d.quantity("J2P1").unwrap();
    let den = render::render(
        q.denominator.as_ref().unwrap(),
        &d.symbols,
        render::Style::Text,
    );
    assert_eq!(den, "sin(q2 - q1)² + sin(q3 - q1)² + sin(q3 - q2)²");
    assert!(q.check.unwrap() <= 1e-12);
    // J1 has one null direction n = (sin(q3 - q2), −sin(q3 - q1), sin(q2 - q1)), so
    // J2 P1 = (J2 n) nᵀ / |n|², and J2 n is det J_E = −c3 sin(q2 − q1): J2 P1 vanishes exactly
    // at the algorithmic singularities (J1 regular)
    assert_eq!(
        entries(&d, "J2P1"),
        [
            "-c3 sin(q2 - q1) sin(q3 - q2)",
            "c3 sin(q2 - q1) sin(q3 - q1)",
            "-c3 sin(q2 - q1)²"
        ]
    );
}

#[test]
fn relative_angles_contract_to_angle_sums() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/seed/ex1_planar3r.toml"
    ))
    .unwrap()
    .replace(
        "model = \"builtin:planar3r-absolute\"",
        "model = \"builtin:planar3r-absolute\"\n[model_options]\ncoordinates = \"joint\"",
    );
    let path = write_scenario("ex1_relative.toml", &text);
    let sc = load(&path);
    let d = derive(&sc, "jacobians", &["l1", "l2", "l3"]);
    assert_eq!(entries(&d, "f1"), ["c1 + c12 + c123", "s1 + s12 + s123"]);
}

#[test]
fn exercise_2_reaches_the_exams_forms() {
    let sc = load("builtin:ex2");
    let mut d = derive(&sc, "dynamics,constraints", &[]);
    assert_eq!(entries(&d, "B"), ["I1 + I2 + m2 (q2 - d)²", "0", "0", "m2"]);
    // c as in the exam: (2 m2 (q2 − d) q̇1 q̇2, −m2 (q2 − d) q̇1²)
    let c = d.quantity("c").unwrap().value.numerator.entries.clone();
    assert_eq!(
        entries(&d, "c"),
        ["2 m2 q̇1 q̇2 (q2 - d)", "-m2 q̇1² (q2 - d)"]
    );
    assert!(c.iter().all(|p| !p.is_zero()));
    assert_eq!(entries(&d, "h"), ["q2 c1 - k"]);
    assert_eq!(entries(&d, "A"), ["-q2 s1", "c1"]);
    assert_eq!(entries(&d, "Ȧ"), ["-(q̇2 s1 + q2 q̇1 c1)", "-q̇1 s1"]);
    // A_B# = (−m2 q2 s1, c1 (I1 + I2 + m2 (q2 − d)²)) / D
    assert_eq!(
        entries(&d, "A_B#"),
        ["-m2 q2 s1", "c1 (I1 + I2 + m2 (q2 - d)²)"]
    );
    let pinv = d.quantity("A_B#").unwrap().value.clone();
    // D is the corrected denominator of the reference; the exam's printed one misses
    // (I1 + I2) sin² q1
    let (zero, _) = d
        .difference(
            "(I1 + I2)*cos(q1)^2 + m2*q2^2 + m2*d*(d - 2*q2)*cos(q1)^2",
            &pinv.denominator,
        )
        .unwrap();
    assert!(zero.is_zero(), "{zero:?}");
    let (diff, tree) = d
        .difference(
            "I1 + I2 + m2*q2^2 + m2*d*(d - 2*q2)*cos(q1)^2",
            &pinv.denominator,
        )
        .unwrap();
    assert!(!diff.is_zero());
    assert_eq!(
        render::render(&tree, &d.symbols, render::Style::Text),
        "s1² (I1 + I2)"
    );
}

#[test]
fn exercise_2_matches_the_reference_fixture() {
    let sc = load("builtin:ex2");
    assert_matches_the_ex2_fixture(&derive(&sc, "dynamics,constraints", &[]));
}

/// The parameters and A_B# of a derivation of exercise 2 against the reference fixture
/// (also used by `symbolic_input`).
pub(crate) fn assert_matches_the_ex2_fixture(d: &Derivation) {
    let fixture = crate::common::fixture("seed_ex2_rp_constrained.json");
    let set = &fixture["parameter_sets"][0];
    for p in ["I1", "I2", "m2", "d", "k"] {
        let i = d.symbols.parameter(p).unwrap();
        assert_eq!(
            d.symbols.parameter_values[i],
            set["params"][p].as_f64().unwrap()
        );
    }
    for state in set["states"].as_array().unwrap() {
        let v = |k: &str| -> Vec<f64> {
            state[k]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        let point = symbolic::poly::Point {
            q: v("q"),
            v: v("qdot"),
            parameters: d.symbols.parameter_values.clone(),
        };
        let pinv = d.evaluate(d.quantity("A_B#").unwrap(), &point);
        for i in 0..2 {
            let expected = state["A_B_pinv"][i][0].as_f64().unwrap();
            assert!(
                (pinv[i] - expected).abs() < 1e-12 * expected.abs().max(1.0),
                "{pinv} vs {expected}"
            );
        }
    }
}

#[test]
fn urdf_arms_agree_with_the_numeric_algorithms() {
    // Derivation::new checks every expression at random states to 1e-12
    for (model, frame, kind, what) in [
        ("ur5", "tool0", "pose", "jacobians,det,dynamics"),
        ("panda", "panda_hand", "position", "jacobians"),
        (
            "planar3r",
            "ee_link",
            "position",
            "jacobians,projected,dynamics",
        ),
    ] {
        let components = if model == "planar3r" {
            "components = \"xy\"\n"
        } else {
            ""
        };
        let text = format!(
            "format = \"nullspace-scenario\"\nversion = 1\nname = \"{model}\"\nmodel = \"builtin:{model}\"\n[[tasks]]\nname = \"t\"\ntype = \"{kind}\"\nframe = \"{frame}\"\n{components}[[tasks]]\nname = \"posture\"\ntype = \"joint\"\ncoordinates = [\"q1\"]\n"
        );
        let sc = load(&write_scenario(&format!("{model}.toml"), &text));
        let d = derive(&sc, what, &[]);
        assert!(d.quantities.iter().filter(|q| q.check.is_some()).count() >= 3);
        for q in &d.quantities {
            if let Some(e) = q.check {
                assert!(e <= 1e-12, "{model} {}: {e}", q.name);
            }
        }
    }
}

#[test]
fn the_check_would_catch_a_wrong_expression() {
    let sc = load("builtin:ex2");
    let mut d = derive(&sc, "dynamics", &[]);
    let point = symbolic::poly::Point {
        q: vec![0.3, 0.9],
        v: vec![0.1, -0.2],
        parameters: d.symbols.parameter_values.clone(),
    };
    let b = d.evaluate(d.quantity("B").unwrap(), &point);
    // tamper with B11 and evaluate again: the value moves, so the comparison can fail
    let i = d.quantities.iter().position(|q| q.name == "B").unwrap();
    d.quantities[i].entries[0] = symbolic::simplify::Tree::Number(1.0);
    let tampered = d.evaluate(&d.quantities[i], &point);
    assert!((b[(0, 0)] - tampered[(0, 0)]).abs() > 1e-3);
}

#[test]
fn budgets_stop_with_a_message() {
    let text = "format = \"nullspace-scenario\"\nversion = 1\nname = \"p\"\nmodel = \"builtin:panda\"\n[[tasks]]\nname = \"j\"\ntype = \"joint\"\n";
    let sc = load(&write_scenario("panda_dyn.toml", text));
    let options = Options {
        what: What::parse("dynamics").unwrap(),
        max_terms: 50,
        ..Options::default()
    };
    let err = Derivation::new(&nullspace::io::derive_input::from_scenario(&sc), &options)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("stopped while computing") && err.contains("--max-terms"),
        "{err}"
    );
    let options = Options {
        what: What::parse("dynamics").unwrap(),
        budget: std::time::Duration::from_micros(1),
        ..Options::default()
    };
    let err = Derivation::new(&nullspace::io::derive_input::from_scenario(&sc), &options)
        .unwrap_err()
        .to_string();
    assert!(err.contains("time budget"), "{err}");
}

#[test]
fn unsupported_input_is_named() {
    let text = "format = \"nullspace-scenario\"\nversion = 1\nname = \"f\"\nmodel = \"builtin:rp-line\"\n[[constraints]]\nname = \"odd\"\ntype = \"formula\"\nexpression = \"sqrt(q2) - k\"\n";
    let sc = load(&write_scenario("formula.toml", text));
    let err = Derivation::new(
        &nullspace::io::derive_input::from_scenario(&sc),
        &Options::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("constraint 'odd'") && err.contains("not supported"),
        "{err}"
    );
    assert!(What::parse("jacobians,nope").is_err());
}

#[test]
fn a_formula_constraint_is_derived() {
    let text = "format = \"nullspace-scenario\"\nversion = 1\nname = \"f\"\nmodel = \"builtin:rp-line\"\n[[constraints]]\nname = \"line\"\ntype = \"formula\"\nexpression = \"q2*cos(q1) - k\"\n";
    let sc = load(&write_scenario("formula_ok.toml", text));
    let d = derive(&sc, "constraints", &[]);
    assert_eq!(entries(&d, "A"), ["-q2 s1", "c1"]);
}

fn values_json(d: &Derivation, q: &[f64], v: &[f64]) -> Vec<(String, Vec<f64>)> {
    let point = symbolic::poly::Point {
        q: q.to_vec(),
        v: v.to_vec(),
        parameters: d.symbols.parameter_values.clone(),
    };
    output::values_at(d, &point)
}

fn compare_printed(printed: &str, expected: &[(String, Vec<f64>)]) {
    let lines: Vec<&str> = printed.lines().collect();
    assert_eq!(lines.len(), expected.len(), "{printed}");
    for (line, (name, values)) in lines.iter().zip(expected) {
        let (n, rest) = line.split_once(' ').unwrap();
        assert_eq!(n, name);
        let got: Vec<f64> = rest
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(got.len(), values.len(), "{name}");
        for (a, b) in got.iter().zip(values) {
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                "{name}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn generated_rust_compiles_and_agrees() {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    for spec in ["builtin:ex1", "builtin:ex2"] {
        let sc = load(spec);
        let d = derive(&sc, "all", &[]);
        let n = sc.model.nq();
        let q: Vec<f64> = (0..n).map(|i| 0.3 + 0.4 * i as f64).collect();
        let v: Vec<f64> = (0..n).map(|i| 0.2 - 0.3 * i as f64).collect();
        let mut src = output::rust(&d, "test");
        src.push_str(&format!(
            "\nfn main() {{\n    let q = {q:?};\n    let qd = {v:?};\n    let p = Parameters::default();\n"
        ));
        for quantity in &d.quantities {
            let name = output::code_name(quantity);
            src.push_str(&format!(
                "    print!(\"{name}\");\n    for row in {name}(&q, &qd, &p) {{ for x in row {{ print!(\" {{x:e}}\"); }} }}\n    println!();\n"
            ));
        }
        src.push_str("}\n");
        let dir =
            std::env::temp_dir().join(format!("nullspace-codegen-{}-{}", std::process::id(), n));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("generated.rs");
        std::fs::write(&file, &src).unwrap();
        let exe = dir.join("generated");
        let status = std::process::Command::new(&rustc)
            .args(["--edition", "2021", "-O", "-o"])
            .arg(&exe)
            .arg(&file)
            .status()
            .unwrap();
        assert!(status.success(), "rustc failed on\n{src}");
        let out = std::process::Command::new(&exe).output().unwrap();
        compare_printed(
            &String::from_utf8(out.stdout).unwrap(),
            &values_json(&d, &q, &v),
        );
    }
}

#[test]
fn generated_python_runs_and_agrees() {
    if std::process::Command::new("python3")
        .arg("--version")
        .output()
        .is_err()
    {
        eprintln!("python3 not found: the generated Python is not run");
        return;
    }
    for spec in ["builtin:ex1", "builtin:ex2"] {
        let sc = load(spec);
        let d = derive(&sc, "all", &[]);
        let n = sc.model.nq();
        let q: Vec<f64> = (0..n).map(|i| -0.2 + 0.5 * i as f64).collect();
        let v: Vec<f64> = (0..n).map(|i| 0.1 + 0.3 * i as f64).collect();
        let mut src = output::python(&d, "test");
        src.push_str(&format!("\nq = {q:?}\nqd = {v:?}\n"));
        for quantity in &d.quantities {
            let name = output::code_name(quantity);
            src.push_str(&format!(
                "print('{name}', ' '.join(repr(x) for row in {name}(q, qd) for x in row))\n"
            ));
        }
        let out = std::process::Command::new("python3")
            .arg("-c")
            .arg(&src)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}\n{src}",
            String::from_utf8_lossy(&out.stderr)
        );
        compare_printed(
            &String::from_utf8(out.stdout).unwrap(),
            &values_json(&d, &q, &v),
        );
    }
}

#[test]
fn latex_has_one_aligned_block_per_quantity() {
    let sc = load("builtin:ex2");
    let d = derive(&sc, "all", &[]);
    let tex = output::latex(&d);
    assert_eq!(tex.matches("\\begin{aligned}").count(), d.quantities.len());
    assert!(
        tex.contains("\\mathbf{B} &= \\begin{pmatrix} I_{1} + I_{2} + m_{2} \\, (q_{2} - d)^{2}"),
        "{tex}"
    );
    // where a determinant vanishes: a further row of its block
    let d = derive(&load("builtin:ex1"), "det", &["l1", "l2", "l3"]);
    let tex = output::latex(&d);
    assert!(
        tex.contains("\\det \\mathbf{J}_E &= -c_{3} \\, \\sin(q_{2} - q_{1}) \\\\\n&\\quad \\text{zero where } c_{3} = 0 \\text{ or } \\sin(q_{2} - q_{1}) = 0\n\\end{aligned}"),
        "{tex}"
    );
}

#[test]
fn random_trees_agree_with_the_numeric_algorithms() {
    // mixed revolute/continuous/prismatic joints, general axes and offsets, branches;
    // Derivation::new compares every closed form with the numeric algorithms to 1e-12
    for (n, seed) in [(3, 1), (4, 2), (5, 7)] {
        let sc = tree_scenario(
            "tree",
            n,
            seed,
            "[[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"{tip}\"\ncomponents = \"xy\"\n[[tasks]]\nname = \"w\"\ntype = \"orientation\"\nframe = \"l1\"\n[[tasks]]\nname = \"com\"\ntype = \"com\"\ncomponents = \"z\"\n[[constraints]]\nname = \"plane\"\ntype = \"point_on_plane\"\nframe = \"{tip}\"\nthrough = [0.1, 0.2, 0.3]\nnormal = [1, 2, 2]\n",
        );
        let d = derive(&sc, "jacobians,dynamics,constraints", &[]);
        let checked = d.quantities.iter().filter(|q| q.check.is_some()).count();
        assert!(checked >= 8, "{n} {seed}: {checked} checked");
    }
}

#[test]
fn an_angle_that_depends_on_a_parameter_is_refused_with_its_place() {
    let model = "format = \"nullspace-model\"\nversion = 1\nname = \"tilted\"\n[parameters]\nalpha = 0.3\n[[links]]\nname = \"base\"\n[[links]]\nname = \"arm\"\nmass = 1.0\ninertia = [0.1, 0, 0, 0.1, 0, 0.1]\n[[joints]]\nname = \"j1\"\ntype = \"revolute\"\nparent = \"base\"\nchild = \"arm\"\nrpy = [\"alpha\", 0, 0]\naxis = [0, 0, 1]\n";
    let model_path = write_scenario("tilted.toml", model);
    let text = format!(
        "format = \"nullspace-scenario\"\nversion = 1\nname = \"t\"\nmodel = \"{model_path}\"\n[[tasks]]\nname = \"j\"\ntype = \"joint\"\n"
    );
    let sc = load(&write_scenario("tilted_scenario.toml", &text));
    let err = Derivation::new(
        &nullspace::io::derive_input::from_scenario(&sc),
        &Options::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("joint 'j1' rpy") && err.contains("must be a number"),
        "{err}"
    );
    // with the parameter replaced by its value it derives
    let d = derive(&sc, "dynamics", &["alpha"]);
    assert!(d.quantity("B").unwrap().check.unwrap() <= 1e-12);
}

#[test]
fn formula_errors_say_what_is_wrong() {
    let mut reached = 0;
    for (expr, needle) in [
        ("q1^17 - k", "too large"),
        ("q1/0 - k", "division by zero"),
        ("tan(q1) - k", "not supported"),
        ("q2*cos(q1*q2) - k", "non-linear argument"),
        ("zz*q1", "unknown name 'zz'"),
    ] {
        let text = format!(
            "format = \"nullspace-scenario\"\nversion = 1\nname = \"f\"\nmodel = \"builtin:rp-line\"\n[[constraints]]\nname = \"c\"\ntype = \"formula\"\nexpression = \"{expr}\"\n"
        );
        let Ok(sc) = scenario::load(&write_scenario("formula_err.toml", &text), &[]) else {
            continue; // refused when the scenario is loaded, which is fine too
        };
        let err = Derivation::new(
            &nullspace::io::derive_input::from_scenario(&sc),
            &Options::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains(needle), "{expr}: {err}");
        reached += 1;
    }
    assert!(reached >= 3, "only {reached} formulas reached derive");
}

#[test]
fn a_centre_of_mass_over_mass_parameters_is_a_fraction() {
    // M = m1 + m2 + m3 is not a number: f, J, det J_E and the projected Jacobian carry it
    let text = "format = \"nullspace-scenario\"\nversion = 1\nname = \"com\"\nmodel = \"builtin:planar3r-absolute\"\n[[tasks]]\nname = \"com\"\ntype = \"com\"\ncomponents = \"xy\"\n[[tasks]]\nname = \"y_a\"\ntype = \"position\"\nframe = \"point_a\"\ncomponents = \"y\"\n";
    let sc = load(&write_scenario("com.toml", text));
    let d = derive(&sc, "jacobians,det,projected", &["l1", "l2", "l3"]);
    let j1 = d.quantity("J1").unwrap();
    let den = j1.denominator.as_ref().unwrap();
    assert_eq!(
        render::render(den, &d.symbols, render::Style::Text),
        "m1 + m2 + m3"
    );
    for name in ["f1", "J1", "det J_E", "J2P1"] {
        let e = d.quantity(name).unwrap().check.unwrap();
        assert!(e <= 1e-12, "{name}: {e}");
    }
}

/// A group asked for by name that the scenario has nothing for says so; `all` stays quiet.
#[test]
fn an_empty_group_asked_for_says_why() {
    let ex2 = derive(&load("builtin:ex2"), "jacobians,projected,constraints", &[]);
    assert!(ex2.quantity("A").is_some());
    assert_eq!(
        ex2.notes,
        vec![
            "nothing to derive for 'jacobians': the scenario has no tasks".to_string(),
            "nothing to derive for 'projected': the stack has fewer than two priority levels"
                .to_string(),
        ]
    );
    let ex1 = derive(&load("builtin:ex1"), "constraints", &[]);
    assert!(ex1.quantities.is_empty());
    assert_eq!(ex1.notes.len(), 1, "{:?}", ex1.notes);
    assert!(ex1.notes[0].contains("no constraints"));
    assert!(derive(&load("builtin:ex2"), "all", &[]).notes.is_empty());
}

/// Parameter values print compactly and lines never break inside `name = value`.
#[test]
fn huge_parameter_values_print_and_wrap() {
    let sc = scenario::load("builtin:ex2", &[("k".to_string(), 1e308)]).unwrap();
    let text = output::text(&derive(&sc, "constraints", &[]), 100);
    assert!(text.contains("k = 1e308"), "{text}");
    assert!(text.lines().all(|l| l.chars().count() <= 100), "{text}");
    assert!(text.contains("h[line] = q2 c1 - k"), "{text}");
}

/// The UR5's pose Jacobian: det J factors into its three classic singularities, elbow
/// (s3 = 0), wrist (s5 = 0) and shoulder (the wrist point in the plane of axes 1 and 2).
#[test]
fn the_ur5_singularities_factor_out() {
    let text = "format = \"nullspace-scenario\"\nversion = 1\nname = \"ur5\"\nmodel = \"builtin:ur5\"\n[[tasks]]\nname = \"tool\"\ntype = \"pose\"\nframe = \"tool0\"\n";
    let sc = load(&write_scenario("ur5_pose.toml", text));
    let d = derive(&sc, "det", &[]);
    let det = d.quantity("det J_E").unwrap();
    assert!(det.check.unwrap() <= 1e-12);
    let zero = output::zero_set(&d, det).unwrap();
    let parts: Vec<&str> = zero.split(" or ").collect();
    assert_eq!(parts.len(), 3, "{zero}");
    assert_eq!(&parts[..2], ["s3 = 0", "s5 = 0"], "{zero}");
    // the shoulder factor: a2 a3 (a2 c2 + a3 c23 − d5 s234) with the UR5's a2 = 0.425,
    // a3 = 0.39225, d5 = 0.09465 (up to sign): 0.07085 c2 + 0.06539 c23 − 0.01578 s234
    for term in ["s234", "c2", "c23"] {
        assert!(parts[2].contains(term), "{zero}");
    }
}

/// On random trees (mixed joints, general axes, branches), the singularity measures and the
/// projected Jacobian in its cross-product form agree with the numeric algorithms (to 1e-12,
/// checked inside Derivation::new).
#[test]
fn random_trees_singularity_measures_and_projectors() {
    for (n, seed, components) in [(3, 3, "xy"), (4, 19, "xyz"), (4, 22, "xyz"), (4, 17, "xyz")] {
        let sections = format!(
            "[[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"{{tip}}\"\ncomponents = \"{components}\"\n[[tasks]]\nname = \"com\"\ntype = \"com\"\ncomponents = \"z\"\n"
        );
        let sc = tree_scenario("sing_tree", n, seed, &sections);
        let d = derive(&sc, "det,projected", &[]);
        if seed == 17 {
            // l4's position has rank 2 at every configuration of this tree, which the
            // rounding residues of the symbolic minors must not hide
            let gram = d.quantity("det(J1 J1ᵀ)").unwrap();
            assert_eq!(
                output::zero_set(&d, gram).unwrap(),
                "everywhere (identically zero)"
            );
            assert!(d.quantity("J2P1").is_none());
            assert!(
                d.notes
                    .iter()
                    .any(|n| n.contains("rank-deficient at every configuration")),
                "{:?}",
                d.notes
            );
            continue;
        }
        for name in ["det J_E", "det(J1 J1ᵀ)", "det(J2 J2ᵀ)", "J2P1"] {
            let q = d
                .quantity(name)
                .unwrap_or_else(|| panic!("{n} {seed}: no {name}"));
            assert!(q.check.unwrap() <= 1e-12, "{n} {seed} {name}");
        }
        let p = d.quantity("J2P1").unwrap();
        assert!(p.title.contains("(J2 n) nᵀ"), "{}", p.title);
        // the displayed J2P1 entries are products a · n_j: as many as the coordinates
        assert_eq!(p.entries.len(), n);
    }
}

/// Two random trees of a sweep of 90: on the first, one random state is close to a
/// constraint singularity (A B⁻¹Aᵀ nearly singular), so A_B# is checked at further states and
/// meets 1e-12; on the second, the adjugate form of J2 P1 (3 rows above, 5 coordinates) loses
/// digits to cancelling floating-point coefficients, and is kept with a note saying how far it
/// agrees.
#[test]
fn near_singular_states_and_cancelling_coefficients() {
    for (n, seed) in [(3, 116), (5, 112)] {
        let comps = if n == 3 { "xy" } else { "xyz" };
        let sections = format!(
            "[[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"{{tip}}\"\ncomponents = \"{comps}\"\n[[tasks]]\nname = \"w\"\ntype = \"orientation\"\nframe = \"l2\"\n[[tasks]]\nname = \"com\"\ntype = \"com\"\ncomponents = \"z\"\n[[constraints]]\nname = \"plane\"\ntype = \"point_on_plane\"\nframe = \"{{tip}}\"\nthrough = [0.1, 0.2, 0.3]\nnormal = [1, 2, 2]\n"
        );
        let sc = tree_scenario("sweep", n, seed, &sections);
        let d = derive(&sc, "all", &[]);
        if n == 3 {
            let pinv = d.quantity("A_B#").unwrap();
            assert!(pinv.check.unwrap() <= symbolic::derive::CHECK_TOLERANCE);
            assert!(
                d.notes
                    .iter()
                    .all(|n| !n.contains("agrees with the numeric")),
                "{:?}",
                d.notes
            );
        } else {
            let p = d.quantity("J2P1").unwrap();
            let w = p.check.unwrap();
            assert!(
                w > symbolic::derive::CHECK_TOLERANCE && w <= symbolic::derive::CHECK_FAILURE,
                "{w}"
            );
            assert!(
                d.notes
                    .iter()
                    .any(|n| n.starts_with("J2P1: agrees with the numeric algorithm to")),
                "{:?}",
                d.notes
            );
        }
    }
}
