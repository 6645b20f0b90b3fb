//! Drives the real `nullspace` binary: what every command shares: bad input exits 2 with a one-line message, examples that run, output that fits 100 columns (split by topic from the former
//! `tests/cli.rs`; the tests keep their names).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod cli_support;
mod common;
use cli_support::{assert_input_error, temp_dir, temp_file};
use common::{bin, run, stderr, stdout};
use serde_json::Value;
use std::io::Write;
use std::process::Stdio;

#[test]
fn bad_input_exits_2_with_a_clear_message() {
    assert_input_error(
        &run(&["info", "/no/such/model.urdf"]),
        "/no/such/model.urdf",
    );
    let f = temp_file(
        "broken.urdf",
        "<robot name=\"r\">\n<link name=\"a\">\n</robot>\n",
    );
    assert_input_error(&run(&["info", &f]), "broken.urdf:3:");
    let f = temp_file(
        "broken.toml",
        "format = \"nullspace-model\"\nversion = 1\nname = \"x\"\n[[links]\n",
    );
    assert_input_error(&run(&["info", &f]), "broken.toml:4:");
    let f = temp_file(
        "orphan.urdf",
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent link=\"ghost\"/><child link=\"b\"/></joint></robot>",
    );
    assert_input_error(&run(&["info", &f]), "parent link 'ghost' does not exist");
    let f = temp_file(
        "heavy.urdf",
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"><inertial><mass value=\"-2\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\"/></inertial></link>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>",
    );
    assert_input_error(&run(&["info", &f]), "link 'b'");
    assert_input_error(
        &run(&["info", "builtin:rp-line", "--param", "zz=1"]),
        "unknown parameter 'zz'",
    );
    assert_input_error(
        &run(&["info", "builtin:rp-line", "--param", "d=abc"]),
        "'abc' is not a number",
    );
    assert_input_error(
        &run(&["info", "builtin:rp-line", "--gravity", "0,1"]),
        "--gravity",
    );
    assert_input_error(
        &run(&["info", "builtin:rp-line", "--lock", "elbow=0"]),
        "unknown joint 'elbow'",
    );
    assert_input_error(
        &run(&["info", "builtin:ur5", "--coordinates", "absolute"]),
        "parallel revolute axes",
    );
    assert_input_error(
        &run(&["info", "builtin:nope"]),
        "unknown built-in model 'nope'",
    );
    assert_input_error(
        &run(&[
            "eval",
            "builtin:rp-line",
            "--states",
            "/no/such/states.jsonl",
        ]),
        "states.jsonl",
    );
    // clap errors are exit code 2 as well
    assert_eq!(run(&["info"]).status.code(), Some(2));
}

/// The subcommands `nullspace --help` lists, but `help`.
fn subcommands() -> Vec<String> {
    let help = stdout(&run(&["--help"]));
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        // a wrapped description continues further in
        .filter(|l| !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(String::from)
        .collect()
}

/// Every line of a text output within 100 terminal columns (a combining mark, as the dot
/// of q̇, takes none).
#[track_caller]
fn assert_fits_100_columns(what: &str, text: &str) {
    for line in text.lines() {
        let columns = line
            .chars()
            .filter(|c| !('\u{0300}'..='\u{036f}').contains(c))
            .count();
        assert!(
            columns <= 100,
            "{what}: a line of {columns} columns:\n{line}"
        );
    }
}

/// Issue 6 §4: `--help` of every command ends with examples; each example runs (in a
/// scratch folder), and its text output, like the help, fits 100 columns.
#[test]
fn every_command_has_examples_that_run_and_fit_100_columns() {
    let commands = subcommands();
    assert!(commands.len() >= 11, "{commands:?}");
    assert_fits_100_columns("nullspace --help", &stdout(&run(&["--help"])));
    let dir = temp_dir("examples");
    std::fs::create_dir_all(&dir).unwrap();
    for c in &commands {
        let help = stdout(&run(&[c, "--help"]));
        assert_fits_100_columns(&format!("nullspace {c} --help"), &help);
        let examples: Vec<&str> = help
            .lines()
            .skip_while(|l| l.trim() != "Examples:")
            .skip(1)
            .take_while(|l| !l.trim().is_empty())
            .map(str::trim)
            .collect();
        assert!(
            !examples.is_empty(),
            "`nullspace {c} --help` has no Examples: block:\n{help}"
        );
        for example in examples {
            let (input, line) = match example.split_once(" | ") {
                Some((echo, rest)) => (
                    Some(
                        echo.trim_start_matches("echo ")
                            .trim_matches('\'')
                            .to_string(),
                    ),
                    rest,
                ),
                None => (None, example),
            };
            let mut args: Vec<String> = line.split_whitespace().map(String::from).collect();
            assert_eq!(args.remove(0), "nullspace", "{example}");
            assert_eq!(&args[0], c, "{example}");
            if c == "bench" {
                // a quick measurement: the tests run a debug build
                args.extend(
                    ["--batches", "1", "--batch-ms", "1", "--samples", "10"].map(String::from),
                );
            }
            let mut child = bin()
                .args(&args)
                .current_dir(&dir)
                .stdin(Stdio::piped())
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            let stdin = child.stdin.take().unwrap();
            if let Some(text) = input {
                let mut stdin = stdin;
                writeln!(stdin, "{text}").unwrap();
            }
            let o = child.wait_with_output().unwrap();
            // exit code 3: a run that ended as reported but not as asked (a CLIK run of
            // `report` that did not converge), a documented outcome
            let reported = o.status.code() == Some(3) && stdout(&o).contains("NOT CONVERGED");
            assert!(
                o.status.success() || reported,
                "`{example}`: {}",
                stderr(&o)
            );
            let out = stdout(&o);
            assert!(!out.is_empty(), "`{example}` prints nothing");
            if args.iter().any(|a| a == "--json") {
                serde_json::from_str::<Value>(&out).unwrap();
            } else if c != "eval" && c != "solve" {
                // eval and solve answer in JSON Lines, one state or problem a line
                assert_fits_100_columns(example, &out);
            }
        }
    }
}

/// Text output of every built-in model and of a 7-joint robot's dynamics fits 100 columns.
#[test]
fn text_output_fits_100_columns_on_the_builtin_models() {
    for m in ["planar3r-absolute", "rp-line", "planar3r", "panda", "ur5"] {
        let model = format!("builtin:{m}");
        let o = run(&["info", &model]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_fits_100_columns(&format!("info {model}"), &stdout(&o));
    }
    let o = run(&[
        "dynamics",
        "builtin:panda",
        "--lock",
        "panda_finger_joint1,panda_finger_joint2",
        "--q",
        "0.1,-0.5,0.2,-2,0.3,1.6,0.8",
        "--v",
        "1,-1,1,-1,1,-1,1",
        "--a",
        "0.5,0.5,0.5,0.5,0.5,0.5,0.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_fits_100_columns("dynamics of the panda", &stdout(&o));
}

/// Issue 6 §4: an error is one line that names what is wrong and where.
#[test]
fn errors_are_one_line() {
    let f = temp_file(
        "broken.toml",
        "format = \"nullspace-model\"\nversion = 1\nname = \"x\"\n[[links]\n",
    );
    for args in [
        vec!["info", "/no/such/model.urdf"],
        vec!["info", f.as_str()],
        vec!["dynamics", "builtin:rp-line", "--q", "1"],
        vec!["dynamics", "builtin:rp-line", "--q", "1,2", "--v", "1"],
        vec!["constrained", "builtin:ex2", "--q", "0.3"],
        vec!["analyze", "builtin:ex2"],
        vec!["report", "builtin:nope"],
        vec!["singularities", "builtin:ex1", "--sweep", "q2,q9"],
        vec!["info", "builtin:rp-line", "--param", "d=abc"],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{args:?}: one line, got\n{err}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
        // no cause repeated
        let parts: Vec<&str> = err.trim_start_matches("error: ").split(": ").collect();
        for w in parts.windows(2) {
            assert_ne!(w[0], w[1], "{args:?}: {err}");
        }
    }
}
