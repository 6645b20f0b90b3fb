//! The CLI's layout (issue 13 §4): thin commands that do not import each other, functions of
//! at most 120 lines, the report's JavaScript and CSS in asset files that the page embeds as
//! they are. These read the crate's own sources (inside the repository).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, scratch_dir, stderr};
use std::path::{Path, PathBuf};

/// The longest function allowed (lines from `fn` to its closing brace).
const MAX_FUNCTION_LINES: usize = 120;

fn src() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every `.rs` file under `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The source with comments, strings and character literals blanked (newlines kept), so that
/// braces and words inside them do not count.
fn code_only(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |out: &mut String, c: char| out.push(if c == '\n' { '\n' } else { ' ' });
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                blank(&mut out, b[i]);
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            loop {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    blank(&mut out, b[i]);
                    i += 1;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    blank(&mut out, b[i]);
                    i += 1;
                }
                blank(&mut out, b[i]);
                i += 1;
                if depth == 0 || i >= b.len() {
                    break;
                }
            }
        } else if c == 'r'
            && matches!(next, Some('"') | Some('#'))
            && !(i > 0 && (b[i - 1].is_alphanumeric() || b[i - 1] == '_'))
            && {
                let mut j = i + 1;
                while b.get(j) == Some(&'#') {
                    j += 1;
                }
                b.get(j) == Some(&'"')
            }
        {
            let mut hashes = 0;
            blank(&mut out, c);
            i += 1;
            while b[i] == '#' {
                hashes += 1;
                blank(&mut out, b[i]);
                i += 1;
            }
            blank(&mut out, b[i]);
            i += 1;
            while i < b.len() {
                if b[i] == '"' && (0..hashes).all(|k| b.get(i + 1 + k) == Some(&'#')) {
                    for _ in 0..=hashes {
                        blank(&mut out, b[i]);
                        i += 1;
                    }
                    break;
                }
                blank(&mut out, b[i]);
                i += 1;
            }
        } else if c == '"' {
            blank(&mut out, c);
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    blank(&mut out, b[i]);
                    i += 1;
                }
                blank(&mut out, b[i]);
                i += 1;
            }
            if i < b.len() {
                blank(&mut out, b[i]);
                i += 1;
            }
        } else if c == '\'' {
            // a character literal ('x', '\n', '\u{..}'), not a lifetime ('a)
            let end = if next == Some('\\') {
                (i + 3..b.len().min(i + 12)).find(|&j| b[j] == '\'')
            } else if b.get(i + 2) == Some(&'\'') {
                Some(i + 2)
            } else {
                None
            };
            match end {
                Some(e) => {
                    for &ch in &b[i..=e] {
                        blank(&mut out, ch);
                    }
                    i = e + 1;
                }
                None => {
                    out.push(c);
                    i += 1;
                }
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// (name, first line, lines) of every function with a body.
fn functions(text: &str) -> Vec<(String, usize, usize)> {
    let code: Vec<char> = code_only(text).chars().collect();
    let line_of = |k: usize| code[..k].iter().filter(|&&c| c == '\n').count() + 1;
    let mut out = Vec::new();
    let mut i = 0;
    while i + 3 < code.len() {
        let word_start = i == 0 || !(code[i - 1].is_alphanumeric() || code[i - 1] == '_');
        if !(word_start && code[i] == 'f' && code[i + 1] == 'n' && code[i + 2].is_whitespace()) {
            i += 1;
            continue;
        }
        let mut j = i + 2;
        while code[j].is_whitespace() {
            j += 1;
        }
        let name: String = code[j..]
            .iter()
            .take_while(|c| c.is_alphanumeric() || **c == '_')
            .collect();
        if name.is_empty() {
            i += 2;
            continue;
        }
        // the body opens at the first `{` outside brackets; a `;` first: no body
        let mut depth = 0i32;
        while j < code.len() {
            match code[j] {
                '(' | '[' => depth += 1,
                ')' | ']' => depth -= 1,
                '{' | ';' if depth == 0 => break,
                _ => {}
            }
            j += 1;
        }
        if j < code.len() && code[j] == '{' {
            let mut braces = 0;
            let mut k = j;
            while k < code.len() {
                match code[k] {
                    '{' => braces += 1,
                    '}' => {
                        braces -= 1;
                        if braces == 0 {
                            break;
                        }
                    }
                    _ => {}
                }
                k += 1;
            }
            let (first, last) = (line_of(i), line_of(k.min(code.len() - 1)));
            out.push((name, first, last - first + 1));
        }
        i = j.max(i + 2);
    }
    out
}

#[test]
fn the_function_scanner_counts_lines_and_skips_strings() {
    let text = "fn short() {\n    let s = \"}\";\n}\n\nfn long() {\n    let c = '{';\n    // }\n    let r = r#\"{\"#;\n    if true {\n    }\n}\nfn decl();\n";
    let f = functions(text);
    assert_eq!(
        f,
        [("short".to_string(), 1, 3), ("long".to_string(), 5, 7)],
        "{f:?}"
    );
}

#[test]
fn no_cli_function_is_over_120_lines() {
    let mut long = Vec::new();
    for path in rust_files(&src()) {
        let text = std::fs::read_to_string(&path).unwrap();
        for (name, line, n) in functions(&text) {
            if n > MAX_FUNCTION_LINES {
                long.push(format!("{}:{line} {name}: {n} lines", path.display()));
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines (split them; scripts/long-functions.py \
         lists them too):\n{}",
        long.join("\n")
    );
}

/// The command modules, from `commands/mod.rs` (`pub mod NAME;`).
fn command_modules() -> Vec<String> {
    let m = std::fs::read_to_string(src().join("commands/mod.rs")).unwrap();
    m.lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|l| l.trim_end_matches(';').to_string())
        .collect()
}

#[test]
fn no_command_module_imports_another() {
    let commands = command_modules();
    assert!(
        commands.len() >= 14 && commands.iter().any(|c| c == "report"),
        "{commands:?}"
    );
    let mut found = Vec::new();
    for path in rust_files(&src()) {
        let rel = path
            .strip_prefix(src())
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if rel == "main.rs" {
            continue; // the dispatcher: it names every command
        }
        // the command a file belongs to: commands/NAME.rs or commands/NAME/…
        let own = rel
            .strip_prefix("commands/")
            .map(|r| r.split(['/', '.']).next().unwrap().to_string());
        let code = code_only(&std::fs::read_to_string(&path).unwrap());
        for other in &commands {
            if own.as_deref() == Some(other.as_str()) {
                continue;
            }
            let mut needles = vec![format!("commands::{other}")];
            // `super::NAME` in commands/X.rs is the sibling command NAME
            if own.is_some() && !rel["commands/".len()..].contains('/') {
                needles.push(format!("super::{other}"));
            }
            for n in needles {
                for (i, _) in code.match_indices(&n) {
                    let after = code[i + n.len()..].chars().next();
                    if !after.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                        let line = code[..i].matches('\n').count() + 1;
                        found.push(format!("{rel}:{line} uses {n}"));
                    }
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "shared code goes to artifacts/, render/ or demo/, not into another command:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_report_page_embeds_its_script_and_style_assets_unchanged() {
    let assets = src().join("render/assets");
    let script = std::fs::read_to_string(assets.join("report.js")).unwrap();
    let style = std::fs::read_to_string(assets.join("report.css")).unwrap();
    assert!(script.contains("function setup(id, runs)"), "{script}");
    assert!(style.contains("font-family"), "{style}");
    // no JavaScript or CSS left in a Rust format string
    let html = std::fs::read_to_string(src().join("render/html.rs")).unwrap();
    for needle in ["function ", "{{", "ctx.", "font-family"] {
        assert!(
            !html.contains(needle),
            "render/html.rs still has '{needle}'"
        );
    }
    let dir = scratch_dir("layout-report");
    let o = run(&["report", "builtin:ex1", "--out", dir.to_str().unwrap()]);
    // 3: the exact run diverges at the algorithmic singularity, as the exam says
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let page = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(page.contains(&script), "the page embeds report.js as it is");
    assert!(page.contains(&style), "the page embeds report.css as it is");
    assert!(
        page.contains("const ANIMS = {"),
        "the data the script reads"
    );
}
