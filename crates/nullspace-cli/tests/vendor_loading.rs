//! Real robot descriptions load (issue 11 §3), through the `nullspace` binary: `info` lists
//! every non-physical inertia, `--strict` refuses, `--fix-inertias` projects; `eval` answers
//! every well-defined field on a model with a singular B; mimic chains lock as a whole;
//! `<limit>` without bounds and xacro input are explained.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, run_stdin};

use serde_json::Value;
use std::process::Output;

fn fixture(name: &str) -> String {
    format!(
        "{}/../nullspace/tests/data/vendor_loading/{name}",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn out(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn err(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

#[test]
fn info_lists_every_non_physical_inertia_in_text_and_json() {
    let f = fixture("nonphysical.urdf");
    let o = run(&["info", &f]);
    assert!(o.status.success(), "{}", err(&o));
    let text = out(&o);
    assert!(text.contains("warnings (4):"), "{text}");
    for link in [
        "link 'base' (line 6)",
        "link 'upper_arm' (line 21)",
        "link 'forearm' (line 29)",
        "link 'foot' (line 37)",
    ] {
        assert!(text.contains(link), "{link}: {text}");
    }
    let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        flat.contains("principal moments 1.000000e-3, 1.000000e-3, 1.000000e-2"),
        "{text}"
    );
    assert!(
        text.contains("--strict") && text.contains("--fix-inertias"),
        "{text}"
    );
    assert!(text.lines().all(|l| l.chars().count() <= 100), "{text}");

    let o = run(&["info", &f, "--json"]);
    assert!(o.status.success(), "{}", err(&o));
    let v: Value = serde_json::from_str(&out(&o)).unwrap();
    let w = v["warnings"].as_array().unwrap();
    assert_eq!(w.len(), 4, "{w:?}");
    assert_eq!(w[1]["kind"], "non_physical_inertia");
    assert_eq!(w[1]["element"], "link 'upper_arm'");
    assert_eq!(w[1]["line"], 21);
    let m: Vec<f64> = w[1]["principal_moments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (m[0] - 1e-3).abs() < 1e-15 && (m[2] - 1e-2).abs() < 1e-15,
        "{m:?}"
    );
}

#[test]
fn strict_refuses_and_fix_inertias_projects() {
    let f = fixture("nonphysical.urdf");
    let o = run(&["info", &f, "--strict"]);
    assert_eq!(o.status.code(), Some(2));
    let e = err(&o);
    assert!(
        e.contains("link 'base' (line 6): invalid inertia") && e.contains("'foot' (line 37)"),
        "{e}"
    );

    let o = run(&["info", &f, "--fix-inertias", "--json"]);
    assert!(o.status.success(), "{}", err(&o));
    let v: Value = serde_json::from_str(&out(&o)).unwrap();
    let kinds: Vec<&str> = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["projected_inertia"; 4]);
    // convert writes the projected numbers: reading them back gives no warning
    let o = run(&["convert", &f, "--fix-inertias"]);
    assert!(o.status.success(), "{}", err(&o));
    let dir = std::env::temp_dir().join(format!("nullspace-vendor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let toml = dir.join("projected.toml");
    std::fs::write(&toml, out(&o)).unwrap();
    let o = run(&["info", toml.to_str().unwrap(), "--strict", "--json"]);
    assert!(o.status.success(), "{}", err(&o));
    let v: Value = serde_json::from_str(&out(&o)).unwrap();
    assert_eq!(
        v["warnings"].as_array().unwrap().len(),
        0,
        "{}",
        v["warnings"]
    );
}

#[test]
fn eval_answers_every_well_defined_field_when_b_is_singular() {
    let f = fixture("massless_fingers.urdf");
    let line = "{\"q\":[0.3,0.5,0.01,0.02],\"v\":[0.1,-0.2,0.0,0.05],\"a\":[0,0,0,0],\"tau\":[1,1,0,0],\"frames\":[\"finger_a\"]}\n";
    let o = run_stdin(&["eval", &f, "--states", "-"], line);
    // answered, with "errors" for what is undefined (exit code 2, as for a bad line)
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    let v: Value = serde_json::from_str(out(&o).trim()).unwrap();
    assert!(v.get("error").is_none(), "{v}");
    let frame = &v["frames"]["finger_a"];
    for key in [
        "translation",
        "rotation",
        "jacobian",
        "jacobian_world",
        "jacobian_local",
        "jdot_v",
    ] {
        assert!(frame.get(key).is_some(), "{key} missing: {v}");
    }
    for key in [
        "crba",
        "gravity",
        "potential_energy",
        "nle",
        "coriolis_matrix",
        "kinetic_energy",
        "friction",
        "rnea",
    ] {
        assert!(v.get(key).is_some(), "{key} missing: {v}");
    }
    // the finger rows of B are zero: B⁻¹ and q̈ are not defined, and say why
    assert_eq!(v["crba"][2], serde_json::json!([0.0, 0.0, 0.0, 0.0]));
    for key in ["minverse", "aba"] {
        assert!(v.get(key).is_none(), "{key} given: {v}");
        let e = v["errors"][key].as_str().unwrap();
        assert!(
            e.contains("singular") && e.contains("carry no mass"),
            "{key}: {e}"
        );
    }
    // the finger tip is at the elbow tip plus the finger stroke along y
    let t: Vec<f64> = frame["translation"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let (c1, s1, c12, s12) = (0.3f64.cos(), 0.3f64.sin(), 0.8f64.cos(), 0.8f64.sin());
    let want = [
        0.4 * c1 + 0.3 * c12 - 0.01 * s12,
        0.4 * s1 + 0.3 * s12 + 0.01 * c12,
    ];
    assert!(
        (t[0] - want[0]).abs() < 1e-12 && (t[1] - want[1]).abs() < 1e-12,
        "{t:?} {want:?}"
    );

    // info warns about the massless moving bodies
    let o = run(&["info", &f]);
    let flat = out(&o).split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        flat.contains("coordinate 'finger_a_joint' (line 12): moves only links without mass"),
        "{flat}"
    );
    assert!(
        flat.contains("coordinate 'finger_b_joint' (line 13): moves only links without mass"),
        "{flat}"
    );
}

#[test]
fn lock_on_any_joint_of_a_mimic_chain_locks_the_chain() {
    let f = fixture("mimic_chain.urdf");
    // c = −3 b + 0.2, b = 2 a + 0.1; a = 0.3 → b = 0.7, c = −1.9
    for lock in ["a=0.3", "b=0.7", "c=-1.9"] {
        let o = run(&["info", &f, "--lock", lock, "--json"]);
        assert!(o.status.success(), "--lock {lock}: {}", err(&o));
        let v: Value = serde_json::from_str(&out(&o)).unwrap();
        assert_eq!(
            v["coordinate_names"],
            serde_json::json!(["w"]),
            "--lock {lock}"
        );
        let o = run_stdin(
            &["eval", &f, "--lock", lock, "--states", "-"],
            "{\"q\":[0.2],\"frames\":[\"lw\"]}\n",
        );
        let free = run_stdin(
            &["eval", &f, "--states", "-"],
            "{\"q\":[0.3,0.2],\"frames\":[\"lw\"]}\n",
        );
        let a: Value = serde_json::from_str(out(&o).trim()).unwrap();
        let b: Value = serde_json::from_str(out(&free).trim()).unwrap();
        let p = |v: &Value| -> Vec<f64> {
            v["frames"]["lw"]["translation"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        let (pa, pb) = (p(&a), p(&b));
        assert!(
            pa.iter().zip(&pb).all(|(x, y)| (x - y).abs() < 1e-12),
            "--lock {lock}: {pa:?} vs {pb:?}"
        );
    }
}

#[test]
fn limit_without_bounds_is_read_as_urdfdom_reads_it_and_said() {
    let o = run(&["info", &fixture("limit_without_bounds.urdf")]);
    assert!(o.status.success(), "{}", err(&o));
    let flat = out(&o).split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        flat.contains("<limit> has no lower and upper: read as 0"),
        "{flat}"
    );
    let o = run(&["info", &fixture("limit_without_bounds.urdf"), "--json"]);
    let v: Value = serde_json::from_str(&out(&o)).unwrap();
    let limits = &v["joints"][0]["limits"];
    assert_eq!(
        (limits["lower"].as_f64(), limits["upper"].as_f64()),
        (Some(0.0), Some(0.0)),
        "{limits}"
    );
    // continuous: unlimited (null)
    assert!(v["joints"][1]["limits"]["lower"].is_null());
}

#[test]
fn xacro_input_is_named_as_xacro() {
    let o = run(&["info", &fixture("arm.urdf.xacro")]);
    assert_eq!(o.status.code(), Some(2));
    let e = err(&o);
    assert!(
        e.contains("this is a xacro file: run xacro first") && !e.contains("number(s)"),
        "{e}"
    );
}

#[test]
fn scenario_commands_take_the_inertia_policy() {
    let dir = std::env::temp_dir().join(format!("nullspace-vendor-sc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = |options: &str| {
        format!(
            "format = \"nullspace-scenario\"\nversion = 1\nname = \"np\"\nmodel = {:?}\n{options}\n[[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"hand\"\n[stack]\nlevels = [[\"p\"]]\n",
            fixture("nonphysical.urdf")
        )
    };
    let keep = dir.join("keep.toml");
    std::fs::write(&keep, scenario("")).unwrap();
    let keep = keep.to_str().unwrap();
    let q = "--q=0.1,0.2,0.3,0.4,0.5";
    // kept as given by default, refused with --strict naming every link, loaded with --fix-inertias
    let o = run(&["analyze", keep, q, "--no-closed-form"]);
    assert!(o.status.success(), "{}", err(&o));
    let o = run(&["analyze", keep, q, "--strict"]);
    assert_eq!(o.status.code(), Some(2), "{}", out(&o));
    assert!(
        err(&o).contains("link 'base' (line 6)") && err(&o).contains("'foot' (line 37)"),
        "{}",
        err(&o)
    );
    let o = run(&["analyze", keep, q, "--fix-inertias", "--no-closed-form"]);
    assert!(o.status.success(), "{}", err(&o));
    // the same policy written in the scenario file, and a wrong one named
    let strict = dir.join("strict.toml");
    std::fs::write(
        &strict,
        scenario("model_options = { inertias = \"strict\" }"),
    )
    .unwrap();
    let o = run(&["analyze", strict.to_str().unwrap(), q]);
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("link 'base' (line 6)"), "{}", err(&o));
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, scenario("model_options = { inertias = \"lenient\" }")).unwrap();
    let o = run(&["analyze", bad.to_str().unwrap(), q]);
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("model_options.inertias"), "{}", err(&o));
}
