//! Text formatting shared by the reports.

use nalgebra::DMatrix;

/// A number in a fixed-width column, `-0.0000` shown as `0.0000`.
pub fn num(x: f64, width: usize, decimals: usize) -> String {
    let x = if x.abs() < 0.5 * 10f64.powi(-(decimals as i32)) {
        0.0
    } else {
        x
    };
    format!("{x:>width$.decimals$}")
}

/// Rows of a matrix as `[ a  b  c ]` strings.
pub fn matrix_rows(m: &DMatrix<f64>, width: usize, decimals: usize) -> Vec<String> {
    (0..m.nrows())
        .map(|r| {
            let cells: Vec<String> = (0..m.ncols())
                .map(|c| num(m[(r, c)], width, decimals))
                .collect();
            format!("[{} ]", cells.join(""))
        })
        .collect()
}

/// A vector as `(a, b, c)`.
pub fn tuple(v: &[f64], decimals: usize) -> String {
    let cells: Vec<String> = v.iter().map(|x| num(*x, 0, decimals)).collect();
    format!("({})", cells.join(", "))
}

/// JSON for a finite number or null for ±∞.
pub fn finite_or_null(x: f64) -> serde_json::Value {
    if x.is_finite() {
        serde_json::json!(x)
    } else {
        serde_json::Value::Null
    }
}

/// A matrix as nested JSON rows.
pub fn json_rows(m: &DMatrix<f64>) -> serde_json::Value {
    serde_json::Value::Array(
        (0..m.nrows())
            .map(|r| serde_json::json!((0..m.ncols()).map(|c| m[(r, c)]).collect::<Vec<_>>()))
            .collect(),
    )
}

/// Width of a line in terminal columns: its characters without the combining marks (the dot
/// of q̇ is one column with its q).
pub fn columns(line: &str) -> usize {
    line.chars()
        .filter(|c| !('\u{0300}'..='\u{036f}').contains(c))
        .count()
}

/// Text output fitted to `width` columns: a longer line is broken at spaces, and its
/// continuation lines start under its first word, four columns in (a `#` comment or the
/// verticals of a tree stay in front).
pub fn fit(text: &str, width: usize) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        let (body, newline) = match line.strip_suffix('\n') {
            Some(b) => (b, "\n"),
            None => (line, ""),
        };
        if columns(body) <= width {
            out.push_str(line);
            continue;
        }
        let lead: String = body
            .chars()
            .take_while(|c| !c.is_alphanumeric() && *c != '(' && *c != '[')
            .map(|c| if c == '#' || c == '│' { c } else { ' ' })
            .collect();
        let indent = format!("{lead}    ");
        let start = body.len() - body.trim_start_matches(' ').len();
        let mut current = body[..start].to_string();
        let mut fresh = true;
        for word in body[start..].split(' ') {
            let fits = columns(&current) + 1 + columns(word) <= width;
            if fresh || fits {
                if !fresh {
                    current.push(' ');
                }
                current.push_str(word);
                fresh = false;
            } else {
                out.push_str(current.trim_end());
                out.push('\n');
                current = format!("{indent}{word}");
            }
        }
        out.push_str(current.trim_end());
        out.push_str(newline);
    }
    out
}

/// The width of the text reports, columns.
pub const WIDTH: usize = 100;

/// An error and its causes on one line, `what: where: why`, each cause once (a cause whose
/// text the message already holds is not repeated, nor a part that only repeats the end of
/// the one before: `model m.urdf: m.urdf: …` reads `model m.urdf: …`).
pub fn one_line(error: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        let text = text.trim();
        if text.is_empty() || line.contains(text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(text);
    }
    let line = line.lines().map(str::trim).collect::<Vec<_>>().join("; ");
    let mut parts: Vec<&str> = Vec::new();
    for part in line.split(": ") {
        let repeats = parts
            .last()
            .is_some_and(|p| *p == part || p.ends_with(&format!(" {part}")));
        if !repeats {
            parts.push(part);
        }
    }
    parts.join(": ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_breaks_long_lines_at_spaces_under_their_first_word() {
        let line = format!("  q = ({})", vec!["0.123456"; 20].join(", "));
        let text = fit(&format!("short\n{line}\n# {line}\n"), 60);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "short");
        assert!(lines.iter().all(|l| columns(l) <= 60), "{text}");
        assert!(lines[2].starts_with("      0.123456"), "{text}");
        assert!(
            lines.iter().filter(|l| l.starts_with('#')).count() > 1,
            "{text}"
        );
        let words = |s: &str| s.split_whitespace().filter(|w| *w != "#").count();
        assert_eq!(words(&text), words(&format!("short {line} # {line}")));
        assert_eq!(columns("q̇ = 1"), 5);
    }

    #[test]
    fn one_line_says_each_thing_once() {
        let e = anyhow::anyhow!("m.urdf: No such file or directory")
            .context("model m.urdf")
            .context("model m.urdf");
        assert_eq!(one_line(&e), "model m.urdf: No such file or directory");
        let e = anyhow::anyhow!("a.toml:4:9: unclosed table\nexpected `]`").context("model a.toml");
        assert_eq!(
            one_line(&e),
            "model a.toml: a.toml:4:9: unclosed table; expected `]`"
        );
    }
}
