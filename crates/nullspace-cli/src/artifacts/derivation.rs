//! A closed-form derivation as JSON (`derive --json`, the demo).

use nullspace::symbolic;
use nullspace::symbolic::{Derivation, render};
use serde_json::json;

/// The derivation's JSON: per quantity its entries in text and LaTeX and its check.
pub fn to_json(d: &Derivation) -> serde_json::Value {
    let quantities: Vec<serde_json::Value> = d
        .quantities
        .iter()
        .map(|q| {
            let m = &q.value.numerator;
            let text = |t| render::render(t, &d.symbols, render::Style::Text);
            let latex = |t| render::render(t, &d.symbols, render::Style::Latex);
            json!({
                "name": q.name,
                "title": q.title,
                "group": q.group,
                "rows": m.rows,
                "cols": m.cols,
                "labels": q.labels,
                "entries": q.entries.iter().map(text).collect::<Vec<_>>(),
                "entries_latex": q.entries.iter().map(latex).collect::<Vec<_>>(),
                "denominator": q.denominator.as_ref().map(text),
                "denominator_latex": q.denominator.as_ref().map(latex),
                "max_relative_error": q.check,
                "zero_where": symbolic::output::zero_set(d, q),
            })
        })
        .collect();
    json!({
        "coordinates": d.coordinate_names,
        "check_points": d.check_points,
        "check_tolerance": symbolic::derive::CHECK_TOLERANCE,
        "check_failure": symbolic::derive::CHECK_FAILURE,
        "elapsed_s": d.elapsed.as_secs_f64(),
        "quantities": quantities,
        "notes": d.notes,
    })
}
