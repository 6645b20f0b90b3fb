//! Issue 11 §1: `derive` prints what it checked, and checks what it prints. Every printed
//! form (text and LaTeX read back, the generated Python run, the generated Rust compiled) is
//! compared here with the numeric library (stack Jacobians, CRBA, the Christoffel Coriolis
//! matrix, RNEA's gravity, the constraint set, a Cholesky solve) at random states, on planar
//! nR chains with named and numeric lengths, a spatial elbow with products of inertia, a
//! five-bar loop, a 2R on a plane and random trees with offsets and prismatic joints.

use nalgebra::{DMatrix, DVector};
use nullspace::constraints::ConstraintSet;
use nullspace::io::scenario::{self, Scenario};
use nullspace::rng::SplitMix64;
use nullspace::symbolic::poly::Point;
use nullspace::symbolic::readback::{Locals, parse};
use nullspace::symbolic::render::Style;
use nullspace::symbolic::{Derivation, Options, What, output};
use nullspace::{Data, dynamics};
use std::collections::BTreeMap;

fn dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("nullspace-derive-trust-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, text: &str) -> String {
    let path = dir().join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

fn data(name: &str) -> String {
    format!(
        "{}/tests/data/derive_trust/{name}",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// A planar nR chain, lengths named `l1…ln` (or numbers), masses and rod inertias.
fn planar(n: usize, named: bool) -> String {
    let mut s =
        format!("format = \"nullspace-model\"\nversion = 1\nname = \"p{n}\"\n[parameters]\n");
    let length = |i: usize| 0.2 + 0.05 * i as f64;
    for i in 1..=n {
        s.push_str(&format!("l{i} = {}\n", length(i)));
    }
    for i in 1..=n {
        let l = if named {
            format!("\"l{i}\"")
        } else {
            format!("{}", length(i))
        };
        s.push_str(&format!(
            "[[planar.links]]\njoint = \"revolute\"\nlength = {l}\nmass = 1\ncom = 0.1\ninertia = 0.01\n"
        ));
    }
    s
}

fn scenario_on(tag: &str, model_path: &str, sections: &str) -> Scenario {
    let text = format!(
        "format = \"nullspace-scenario\"\nversion = 1\nname = \"{tag}\"\nmodel = {model_path:?}\n{sections}"
    );
    scenario::load(&write(&format!("{tag}.toml"), &text), &[]).unwrap()
}

fn derive(sc: &Scenario, what: &str) -> Derivation {
    let options = Options {
        what: What::parse(what).unwrap(),
        ..Options::default()
    };
    Derivation::new(&nullspace::io::derive_input::from_scenario(sc), &options)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The numeric library's value of every quantity it has an algorithm for, by code name,
/// row-major.
fn numeric(sc: &Scenario, q: &[f64], v: &[f64]) -> BTreeMap<String, Vec<f64>> {
    let model = &sc.model;
    let mut data = Data::new(model);
    let mut out = BTreeMap::new();
    let row_major = |m: &DMatrix<f64>| m.transpose().as_slice().to_vec();
    if let Some(stack) = &sc.stack {
        let mut state = stack.state(model);
        stack
            .evaluate(model, &mut data, &mut state, q, None)
            .unwrap();
        for (i, j) in state.jacobians.iter().enumerate() {
            out.insert(format!("j{}", i + 1), row_major(j));
            out.insert(format!("f{}", i + 1), state.values[i].clone());
        }
        let rows: usize = state.jacobians.iter().map(|j| j.nrows()).sum();
        if rows == model.nv() && stack.levels().len() == state.jacobians.len() {
            let mut je = DMatrix::zeros(rows, model.nv());
            let mut r = 0;
            for j in &state.jacobians {
                je.rows_mut(r, j.nrows()).copy_from(j);
                r += j.nrows();
            }
            out.insert("det_extended_jacobian".into(), vec![je.determinant()]);
        }
        if state.jacobians.len() == 2 {
            let (j1, j2) = (&state.jacobians[0], &state.jacobians[1]);
            let p = DMatrix::identity(model.nv(), model.nv())
                - j1.clone().pseudo_inverse(1e-14).unwrap() * j1;
            out.insert("j2p1".into(), row_major(&(j2 * p)));
        }
    }
    let b = dynamics::crba(model, &mut data, q).unwrap().clone();
    let cm = dynamics::coriolis_matrix(model, &mut data, q, v)
        .unwrap()
        .clone();
    out.insert("inertia_matrix".into(), row_major(&b));
    out.insert(
        "coriolis".into(),
        (cm * DVector::from_column_slice(v)).as_slice().to_vec(),
    );
    out.insert(
        "gravity".into(),
        dynamics::gravity_torque(model, &mut data, q)
            .unwrap()
            .to_vec(),
    );
    if !sc.constraints.is_empty() {
        let parameters: BTreeMap<String, f64> = model
            .parameters()
            .iter()
            .map(|(k, v)| (k.clone(), *v))
            .collect();
        let mut set =
            ConstraintSet::with_parameters(model, sc.constraints.clone(), &parameters).unwrap();
        set.evaluate_with_adot(model, &mut data, q, v).unwrap();
        let a = set.jacobian().clone();
        out.insert("constraint_h".into(), set.h().to_vec());
        out.insert("constraint_jacobian".into(), row_major(&a));
        out.insert("constraint_jacobian_dot".into(), row_major(set.adot()));
        let binv_at = b.clone().cholesky().unwrap().solve(&a.transpose());
        let m = &a * &binv_at;
        out.insert("a_binv_at".into(), row_major(&m));
        // a state where A loses rank is no test of A_B#
        if let Some(minv) = m.clone().try_inverse() {
            out.insert(
                "dynamically_consistent_pinv".into(),
                row_major(&(binv_at * minv)),
            );
        }
    }
    out
}

fn states(nq: usize, count: usize, seed: u64) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut rng = SplitMix64::new(seed);
    (0..count)
        .map(|_| {
            let q = (0..nq).map(|_| rng.uniform(-2.5, 2.5)).collect();
            let v = (0..nq).map(|_| rng.uniform(-1.0, 1.0)).collect();
            (q, v)
        })
        .collect()
}

#[track_caller]
fn assert_close(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: sizes");
    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    for (k, (a, b)) in got.iter().zip(want).enumerate() {
        assert!(
            (a - b).abs() <= 1e-9 * scale,
            "{what}[{k}]: printed {a} vs numeric {b}"
        );
    }
}

/// Text and LaTeX as printed, read back, against the numeric library; returns how many
/// quantities were compared.
fn check_text_and_latex(sc: &Scenario, d: &Derivation, seed: u64) -> usize {
    let mut compared = 0;
    for (q, v) in states(sc.model.nq(), 3, seed) {
        let want = numeric(sc, &q, &v);
        let point = Point {
            q: q.clone(),
            v: v.clone(),
            parameters: d.symbols.parameter_values.clone(),
        };
        for quantity in &d.quantities {
            let Some(w) = want.get(&output::code_name(quantity)) else {
                continue;
            };
            for style in [Style::Text, Style::Latex] {
                let parts = output::code_parts(d, quantity, style);
                let read = |s: &String| parse(s, style, &d.symbols, &Locals::default()).unwrap();
                let den = parts
                    .denominator
                    .as_ref()
                    .map_or(1.0, |t| read(t).eval(&point));
                let got: Vec<f64> = parts
                    .entries
                    .iter()
                    .map(|e| read(e).eval(&point) / den)
                    .collect();
                assert_close(&format!("{} ({style:?})", quantity.name), &got, w);
            }
            compared += 1;
        }
    }
    compared
}

/// Runs the generated Python at the states; every quantity the library computes is compared.
fn check_python(sc: &Scenario, d: &Derivation, seed: u64) -> usize {
    let points = states(sc.model.nq(), 3, seed);
    let mut src = output::python(d, "test");
    for (q, v) in &points {
        src.push_str(&format!("\nq = {q:?}\nqd = {v:?}\n"));
        for quantity in &d.quantities {
            let name = output::code_name(quantity);
            src.push_str(&format!(
                "print('{name}', ' '.join(repr(x) for row in {name}(q, qd) for x in row))\n"
            ));
        }
    }
    static RUNS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let run = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let file = dir().join(format!("check_{run}.py"));
    std::fs::write(&file, &src).unwrap();
    let out = std::process::Command::new("python3")
        .arg(&file)
        .output()
        .expect("python3");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    compare_program_output(
        sc,
        d,
        &points,
        &String::from_utf8(out.stdout).unwrap(),
        "python",
    )
}

fn compare_program_output(
    sc: &Scenario,
    d: &Derivation,
    points: &[(Vec<f64>, Vec<f64>)],
    stdout: &str,
    what: &str,
) -> usize {
    let mut lines = stdout.lines();
    let mut compared = 0;
    for (q, v) in points {
        let want = numeric(sc, q, v);
        for quantity in &d.quantities {
            let line = lines.next().unwrap();
            let (name, rest) = line.split_once(' ').unwrap_or((line, ""));
            assert_eq!(name, output::code_name(quantity));
            let got: Vec<f64> = rest
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            if let Some(w) = want.get(name) {
                assert_close(&format!("{what} {name} at q = {q:?}"), &got, w);
                compared += 1;
            }
        }
    }
    compared
}

fn check_rust(sc: &Scenario, d: &Derivation, seed: u64, tag: &str) -> usize {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let points = states(sc.model.nq(), 2, seed);
    let mut src = output::rust(d, "test");
    src.push_str("\nfn main() {\n    let p = Parameters::default();\n");
    for (q, v) in &points {
        src.push_str(&format!("    let q = {q:?};\n    let qd = {v:?};\n"));
        for quantity in &d.quantities {
            let name = output::code_name(quantity);
            src.push_str(&format!(
                "    print!(\"{name}\");\n    for row in {name}(&q, &qd, &p) {{ for x in row {{ print!(\" {{x:e}}\"); }} }}\n    println!();\n"
            ));
        }
    }
    src.push_str("}\n");
    let file = dir().join(format!("{tag}.rs"));
    std::fs::write(&file, &src).unwrap();
    let exe = dir().join(tag);
    let status = std::process::Command::new(&rustc)
        .args(["--edition", "2021", "-o"])
        .arg(&exe)
        .arg(&file)
        .status()
        .unwrap();
    assert!(status.success(), "rustc failed on {}", file.display());
    let out = std::process::Command::new(&exe).output().unwrap();
    compare_program_output(
        sc,
        d,
        &points,
        &String::from_utf8(out.stdout).unwrap(),
        "rust",
    )
}

const XY_TASK: &str = "[[tasks]]\nname = \"xy\"\ntype = \"position\"\nframe = \"ee\"\ncomponents = \"xy\"\n[stack]\nlevels = [[\"xy\"]]\n";

/// The 4R: the signs of l2 and l3 in J1[1,1] were printed wrong (a negated sum lost
/// its parentheses) while the check, which evaluated the tree, passed; f1 stopped at
/// `l4 (s2 (s1 s3 s4 - c4 s13) + …)`.
#[test]
fn planar_4r_named_lengths_print_right() {
    let model = write("p4.toml", &planar(4, true));
    let sc = scenario_on("s4", &model, XY_TASK);
    let d = derive(&sc, "jacobians");
    let j1 = output::code_parts(&d, d.quantity("J1").unwrap(), Style::Text).entries;
    assert_eq!(j1[0], "-(l1 s1 + l2 s12 + l3 s123 + l4 s1234)");
    let f1 = output::code_parts(&d, d.quantity("f1").unwrap(), Style::Text).entries;
    assert_eq!(
        f1,
        [
            "l1 c1 + l2 c12 + l3 c123 + l4 c1234",
            "l1 s1 + l2 s12 + l3 s123 + l4 s1234"
        ]
    );
    // the state: the formula gave 0.1771 where eval gives −0.8125 (with its lengths)
    assert!(check_text_and_latex(&sc, &d, 4) >= 6);
    assert!(check_python(&sc, &d, 4) >= 6);
}

/// Planar nR, n = 2…8, named and numeric lengths: the Jacobians read back and run as Python
/// agree with the stack's Jacobians, and f1 is the sum of l_k cos(q1 + … + qk).
#[test]
fn planar_chains_2_to_8_named_and_numeric() {
    // n = 7, 8 in optimized builds only (seconds in debug)
    let largest = if cfg!(debug_assertions) { 6 } else { 8 };
    for n in 2..=largest {
        for named in [true, false] {
            let tag = format!("p{n}{}", if named { "n" } else { "x" });
            let model = write(&format!("{tag}.toml"), &planar(n, named));
            let sc = scenario_on(&format!("{tag}_s"), &model, XY_TASK);
            let d = derive(&sc, "jacobians");
            let f1 = output::code_parts(&d, d.quantity("f1").unwrap(), Style::Text).entries;
            let last: String = (1..=n).map(|i| i.to_string()).collect();
            assert!(
                f1[0].contains(&format!("c{last}")),
                "{n} {named}: {}",
                f1[0]
            );
            assert!(
                !f1[0].contains('('),
                "{n} {named}: not contracted: {}",
                f1[0]
            );
            assert!(check_text_and_latex(&sc, &d, n as u64) >= 6);
            if n % 3 == 1 {
                assert!(check_python(&sc, &d, n as u64) >= 6);
            }
        }
    }
}

/// Dynamics of planar chains with named lengths (n = 2…4): B, c, g as printed.
#[test]
fn planar_dynamics_print_right() {
    for n in 2..=4 {
        let model = write(&format!("pd{n}.toml"), &planar(n, true));
        let sc = scenario_on(&format!("pd{n}_s"), &model, XY_TASK);
        let d = derive(&sc, "dynamics");
        assert!(check_text_and_latex(&sc, &d, 10 + n as u64) >= 9);
    }
}

/// The spatial 3R elbow with products of inertia: c(q, q̇) and the Christoffel
/// symbols were printed wrong (the same lost parentheses) while B and g were right.
#[test]
fn spatial_elbow_dynamics_print_right() {
    let sc = scenario_on(
        "elbow",
        &data("puma_elbow.toml"),
        "[input]\ntype = \"constant\"\nu = [0, 0, 0]\n",
    );
    let d = derive(&sc, "dynamics");
    // the state
    let q = [0.3, 0.7, -0.4];
    let v = [0.5, -0.2, 0.8];
    let want = numeric(&sc, &q, &v);
    let point = Point {
        q: q.to_vec(),
        v: v.to_vec(),
        parameters: d.symbols.parameter_values.clone(),
    };
    let c = output::code_parts(&d, d.quantity("c").unwrap(), Style::Text);
    let got: Vec<f64> = c
        .entries
        .iter()
        .map(|e| {
            parse(e, Style::Text, &d.symbols, &Locals::default())
                .unwrap()
                .eval(&point)
        })
        .collect();
    assert_close("c", &got, &want["coriolis"]);
    assert!(check_text_and_latex(&sc, &d, 21) >= 9);
    assert!(check_python(&sc, &d, 21) >= 9);
}

/// The five-bar loop and a 2R with named parameters on a plane: A B⁻¹Aᵀ and A_B# as
/// printed against `constrained`'s algorithm.
#[test]
fn constraint_group_prints_right() {
    let five = scenario_on(
        "fivebar",
        &data("fivebar.toml"),
        "[[constraints]]\nname = \"loop\"\ntype = \"point_to_point\"\nframe_a = \"ta\"\nframe_b = \"tb\"\ncomponents = \"xy\"\n",
    );
    let d = derive(&five, "constraints");
    assert!(check_text_and_latex(&five, &d, 31) >= 15);
    assert!(check_python(&five, &d, 31) >= 15);
    let r2 = scenario_on(
        "r2plane",
        &data("r2_named.toml"),
        "[[constraints]]\nname = \"plane\"\ntype = \"point_on_plane\"\nframe = \"ee\"\nthrough = [0.8, 0.1, 0]\nnormal = [1, 0.5, 0]\n",
    );
    let d = derive(&r2, "all");
    assert!(check_text_and_latex(&r2, &d, 32) >= 15);
    assert!(check_python(&r2, &d, 32) >= 15);
}

/// Random trees (offsets, general axes, prismatic and continuous joints, branches): every
/// group, text, LaTeX and Python, against the library.
#[test]
fn random_trees_every_group_prints_right() {
    for (n, seed) in [(3, 1), (4, 2)] {
        let desc = nullspace_tree(n, seed);
        let model = write(&format!("tree{n}_{seed}.toml"), &desc);
        let sc = scenario_on(
            &format!("tree{n}_{seed}_s"),
            &model,
            &format!(
                "[[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"l{n}\"\ncomponents = \"xy\"\n[[tasks]]\nname = \"j\"\ntype = \"joint\"\ncoordinates = [\"q1\"]\n[stack]\nlevels = [[\"p\"], [\"j\"]]\n[[constraints]]\nname = \"plane\"\ntype = \"point_on_plane\"\nframe = \"l{n}\"\nthrough = [0.1, 0.2, 0.3]\nnormal = [1, 2, 2]\n"
            ),
        );
        let d = derive(&sc, "all");
        assert!(check_text_and_latex(&sc, &d, seed) >= 20, "{n} {seed}");
        assert!(check_python(&sc, &d, seed) >= 20, "{n} {seed}");
    }
}

fn nullspace_tree(n: usize, seed: u64) -> String {
    nullspace::io::toml::to_string(&crate::common::random_tree(n, seed)).unwrap()
}

/// det J_E and the projected J2 P1 of a 3R with a position and a joint level, printed.
#[test]
fn det_and_projected_print_right() {
    let model = write("p3det.toml", &planar(3, true));
    let sc = scenario_on(
        "p3det_s",
        &model,
        "[[tasks]]\nname = \"xy\"\ntype = \"position\"\nframe = \"ee\"\ncomponents = \"xy\"\n[[tasks]]\nname = \"j\"\ntype = \"joint\"\ncoordinates = [\"q3\"]\n[stack]\nlevels = [[\"xy\"], [\"j\"]]\n",
    );
    let d = derive(&sc, "jacobians,det,projected");
    assert!(d.quantity("det J_E").is_some() && d.quantity("J2P1").is_some());
    assert!(check_text_and_latex(&sc, &d, 41) >= 9);
    assert!(check_python(&sc, &d, 41) >= 9);
}

/// The generated Rust, compiled, against the library: the 4R, the elbow, the 2R on a plane.
#[test]
fn generated_rust_agrees_with_the_library() {
    let model = write("p4r.toml", &planar(4, true));
    let p4 = scenario_on("p4r_s", &model, XY_TASK);
    assert!(check_rust(&p4, &derive(&p4, "jacobians,dynamics"), 51, "p4r") >= 10);
    let elbow = scenario_on(
        "elbow_r",
        &data("puma_elbow.toml"),
        "[input]\ntype = \"constant\"\nu = [0, 0, 0]\n",
    );
    assert!(check_rust(&elbow, &derive(&elbow, "dynamics"), 52, "elbow") >= 6);
    let r2 = scenario_on(
        "r2plane_r",
        &data("r2_named.toml"),
        "[[constraints]]\nname = \"plane\"\ntype = \"point_on_plane\"\nframe = \"ee\"\nthrough = [0.8, 0.1, 0]\nnormal = [1, 0.5, 0]\n",
    );
    assert!(check_rust(&r2, &derive(&r2, "all"), 53, "r2plane") >= 8);
}

/// A negated sum inside a sum keeps its parentheses in every style (the root cause).
#[test]
fn a_negated_sum_keeps_its_parentheses() {
    use nullspace::symbolic::poly::{Atom, Symbols};
    use nullspace::symbolic::render::render;
    use nullspace::symbolic::simplify::Tree;
    let symbols = Symbols::new(3, &[]);
    let q = |i: usize| Tree::Atom(Atom::Coordinate(i).id(), 1);
    let t = Tree::Sum(vec![
        q(0),
        Tree::Product(vec![Tree::Number(-1.0), Tree::Sum(vec![q(1), q(2)])]),
    ]);
    assert_eq!(render(&t, &symbols, Style::Text), "q1 - (q2 + q3)");
    assert_eq!(render(&t, &symbols, Style::Python), "q[0] - (q[1] + q[2])");
    assert_eq!(render(&t, &symbols, Style::Rust), "q[0] - (q[1] + q[2])");
    assert_eq!(
        render(&t, &symbols, Style::Latex),
        "q_{1} - (q_{2} + q_{3})"
    );
}

/// A parameter named like the notation (`s1`, sin q1) would print an ambiguous formula: the
/// derivation refuses it with a message instead of printing it.
#[test]
fn a_parameter_named_like_the_notation_is_refused() {
    let model = "format = \"nullspace-model\"\nversion = 1\nname = \"amb\"\n[parameters]\ns1 = 0.5\n[[planar.links]]\njoint = \"revolute\"\nlength = \"s1\"\nmass = 1\ncom = 0.1\ninertia = 0.01\n[[planar.links]]\njoint = \"revolute\"\nlength = 0.3\nmass = 1\ncom = 0.1\ninertia = 0.01\n";
    let path = write("amb.toml", model);
    let sc = scenario_on("amb_s", &path, XY_TASK);
    let options = Options {
        what: What::parse("jacobians").unwrap(),
        ..Options::default()
    };
    let err = Derivation::new(&nullspace::io::derive_input::from_scenario(&sc), &options)
        .unwrap_err()
        .to_string();
    assert!(err.contains("ambiguous") && err.contains("\"s1\""), "{err}");
}
