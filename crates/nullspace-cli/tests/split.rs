//! Issue 13 §2 at the command line: the typed scenario tables refuse what does not apply
//! (exit code 2, naming the table and the key), and `--limits FILE` is read by `nullspace-io`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, scratch_dir, stderr};

const HEAD: &str = "format = \"nullspace-scenario\"\nversion = 1\nname = \"t\"\nmodel = \"builtin:planar3r\"\n\
    [[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"ee_link\"\ncomponents = \"xy\"\ntarget = [1.5, 1.0]\n";

#[test]
fn scenario_keys_that_do_not_apply_are_usage_errors() {
    let dir = scratch_dir("split-keys");
    for (name, tail, expect) in [
        (
            "kind.toml",
            "[input]\nu = [0, 0, 0]\nkp = [1, 1, 1]\n",
            "input.kp",
        ),
        (
            "rk4.toml",
            "[input]\ntype = \"task\"\n[simulation]\nrtol = 1e-6\n",
            "simulation.rtol",
        ),
        (
            "clik.toml",
            "[clik]\nstepsize = 3\n",
            "in [clik]: unknown field `stepsize`",
        ),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, format!("{HEAD}{tail}")).unwrap();
        let o = run(&[
            "simulate",
            path.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{name}: {}", stderr(&o));
    }
}

#[test]
fn limits_files_are_read_through_the_io_crate() {
    let dir = scratch_dir("split-limits");
    let path = dir.join("limits.toml");
    std::fs::write(&path, "acceleration = { \"*\" = 12 }\n").unwrap();
    let o = run(&["info", "builtin:ur5", "--limits", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(&path, "jerk = 3\n").unwrap();
    let o = run(&["info", "builtin:ur5", "--limits", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("jerk"), "{}", stderr(&o));
}
