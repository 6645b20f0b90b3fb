//! Issue 11 §1 through the binary: `derive` prints the 4R's Jacobian with the right signs
//! and contracted angle sums, and every format it prints is what it checked.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::process::Command;

fn write(name: &str, text: &str) -> std::path::PathBuf {
    let dir =
        std::env::temp_dir().join(format!("nullspace-cli-derive-trust-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn four_r() -> std::path::PathBuf {
    let mut model = String::from(
        "format = \"nullspace-model\"\nversion = 1\nname = \"p4\"\n[parameters]\nl1 = 0.4\nl2 = 0.3\nl3 = 0.3\nl4 = 0.2\n",
    );
    for i in 1..=4 {
        model.push_str(&format!(
            "[[planar.links]]\njoint = \"revolute\"\nlength = \"l{i}\"\nmass = 1\n"
        ));
    }
    write("p4.toml", &model);
    write(
        "s4.toml",
        "format = \"nullspace-scenario\"\nversion = 1\nname = \"s4\"\nmodel = \"p4.toml\"\n[[tasks]]\nname = \"xy\"\ntype = \"position\"\nframe = \"ee\"\ncomponents = \"xy\"\n[stack]\nlevels = [[\"xy\"]]\n",
    )
}

#[test]
fn the_issues_4r_prints_the_right_jacobian() {
    let s4 = four_r();
    let o = Command::new(env!("CARGO_BIN_EXE_nullspace"))
        .args(["derive", s4.to_str().unwrap(), "--what", "jacobians"])
        .output()
        .unwrap();
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for needle in [
        "J1[1,1] = -(l1 s1 + l2 s12 + l3 s123 + l4 s1234)",
        "J1[2,4] = l4 c1234",
        "[ l1 c1 + l2 c12 + l3 c123 + l4 c1234 ]",
    ] {
        assert!(text.contains(needle), "missing {needle}:\n{text}");
    }
    // every format carries the same, checked, signs
    for (format, needle) in [
        (
            "latex",
            "-(l_{1} \\, s_{1} + l_{2} \\, s_{12} + l_{3} \\, s_{123} + l_{4} \\, s_{1234})",
        ),
        (
            "python",
            "-(p[\"l1\"] * s1 + p[\"l2\"] * s12 + p[\"l3\"] * s123 + p[\"l4\"] * s1234)",
        ),
        (
            "rust",
            "-(p.l1 * s1 + p.l2 * s12 + p.l3 * s123 + p.l4 * s1234)",
        ),
        ("json", "-(l1 s1 + l2 s12 + l3 s123 + l4 s1234)"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_nullspace"))
            .args([
                "derive",
                s4.to_str().unwrap(),
                "--what",
                "jacobians",
                "--format",
                format,
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{format}");
        let out = String::from_utf8(o.stdout).unwrap();
        assert!(out.contains(needle), "{format}: missing {needle}:\n{out}");
    }
}
