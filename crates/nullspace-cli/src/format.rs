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
