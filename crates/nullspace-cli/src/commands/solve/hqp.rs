//! `nullspace solve` lines with `"solver": "hqp"`: the hierarchical QP of
//! [`nullspace::redundancy::hqp`].
//!
//! Input: either HQP levels
//!
//! ```text
//! {"solver": "hqp", "levels": [[{"J": [n numbers], "eq": b}, {"J": [...], "lo": l, "hi": h}], ...],
//!  "qdot_min": [n], "qdot_max": [n]}
//! ```
//!
//! (a row with `eq` is an equality, one with `lo` and/or `hi` an inequality, a missing side
//! unbounded; the box is optional, `qdot_min` defaults to `−qdot_max`), or an sns_ik-style
//! line (`tasks` with `J`/`dx`, `dq_cs`, the box; at the acceleration level `qddot_*`, with
//! `dJdq` moved to the right-hand side `ẍ − J̇q̇`) whose tasks become equality levels.
//!
//! Output: `dq` (`ddq` at the acceleration level), `status` (`ok`, `infeasible` when a
//! level cannot be met — its slack is then the least one —, or `iteration_limit`),
//! `slacks` (‖w_k‖ per level), `level_status`, `active` (inequality constraints in each
//! level's final working set), `iterations` (per level, then the final minimum-norm
//! problem), `rows` (per level, each row's state: `equality`, `inactive`, `lower`, `upper`,
//! `below`, `above`), `at_lower` / `at_upper` (0-based joints at a bound of the box), and
//! with `--time` `median_ns` / `median_wall_ns` (cold solves: every solve from scratch) and
//! `median_warm_ns` (warm-started from the previous identical solve).

use super::{Args, levels, median_ns, numbers};
use anyhow::{Context, anyhow, bail};
use nullspace::redundancy::hqp::{HqpSolver, HqpStatus};
use serde_json::{Map, Value, json};

/// A level as row-major J with per-row bounds.
struct Level {
    j: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

fn bound(row: &Map<String, Value>, key: &str, what: &str, default: f64) -> anyhow::Result<f64> {
    match row.get(key) {
        None | Some(Value::Null) => Ok(default),
        Some(v) => v
            .as_f64()
            .ok_or_else(|| anyhow!("`{what}.{key}` is not a number: {v}")),
    }
}

/// The `levels` field: rows `{"J", "eq"}` or `{"J", "lo", "hi"}`; n from the first row
/// when `n_hint` is None.
fn hqp_levels(p: &Map<String, Value>, n_hint: Option<usize>) -> anyhow::Result<Vec<Level>> {
    let levels = p
        .get("levels")
        .and_then(Value::as_array)
        .filter(|l| !l.is_empty())
        .ok_or_else(|| anyhow!("`levels` must be a non-empty array of arrays of rows"))?;
    let mut n = n_hint;
    let mut out = Vec::with_capacity(levels.len());
    for (k, level) in levels.iter().enumerate() {
        let rows = level
            .as_array()
            .filter(|r| !r.is_empty())
            .ok_or_else(|| anyhow!("`levels[{k}]` must be a non-empty array of rows"))?;
        let mut l = Level {
            j: Vec::new(),
            lo: Vec::new(),
            hi: Vec::new(),
        };
        for (i, row) in rows.iter().enumerate() {
            let what = format!("levels[{k}][{i}]");
            let row = row.as_object().ok_or_else(|| {
                anyhow!("`{what}` must be an object {{\"J\", \"eq\" or \"lo\"/\"hi\"}}")
            })?;
            let a = numbers(row.get("J"), &format!("{what}.J"))?;
            let n = *n.get_or_insert(a.len());
            if a.len() != n || n == 0 {
                bail!("`{what}.J` has {} entries, expected {n}", a.len());
            }
            let (lo, hi) = if row.contains_key("eq") {
                if row.contains_key("lo") || row.contains_key("hi") {
                    bail!("`{what}` has both `eq` and `lo`/`hi`");
                }
                let b = bound(row, "eq", &what, f64::NAN)?;
                (b, b)
            } else if row.contains_key("lo") || row.contains_key("hi") {
                (
                    bound(row, "lo", &what, f64::NEG_INFINITY)?,
                    bound(row, "hi", &what, f64::INFINITY)?,
                )
            } else {
                bail!("`{what}` needs `eq` (equality) or `lo`/`hi` (inequality)");
            };
            if !(lo <= hi) {
                bail!("`{what}`: need lo ≤ hi, got [{lo}, {hi}]");
            }
            l.j.extend(a);
            l.lo.push(lo);
            l.hi.push(hi);
        }
        out.push(l);
    }
    Ok(out)
}

/// The box of a line (`qdot_*`, or `qddot_*` at the acceleration level), if any.
fn joint_box(p: &Map<String, Value>, acc: bool) -> anyhow::Result<Option<(Vec<f64>, Vec<f64>)>> {
    let (max_name, min_name) = if acc {
        ("qddot_max", "qddot_min")
    } else {
        ("qdot_max", "qdot_min")
    };
    let Some(max) = p.get(max_name) else {
        if p.contains_key(min_name) {
            bail!("`{min_name}` without `{max_name}`");
        }
        return Ok(None);
    };
    let hi = numbers(Some(max), max_name)?;
    let lo = match p.get(min_name) {
        Some(m) => numbers(Some(m), min_name)?,
        None => hi.iter().map(|h| -h).collect(),
    };
    if lo.len() != hi.len() {
        bail!(
            "`{min_name}` has {} entries, `{max_name}` {}",
            lo.len(),
            hi.len()
        );
    }
    Ok(Some((lo, hi)))
}

/// Solves one `hqp` line (see the module docs).
pub fn solve_line(
    args: &Args,
    p: &Map<String, Value>,
    given: &str,
    line: usize,
) -> anyhow::Result<Value> {
    let acc = p.contains_key("qddot_max");
    let bx = joint_box(p, acc)?;
    let declared = p.get("n").and_then(Value::as_u64).map(|n| n as usize);
    let n_box = bx.as_ref().map(|b| b.1.len());
    if let (Some(d), Some(b)) = (declared, n_box)
        && d != b
    {
        bail!("`n` = {d} but the bounds have {b} entries");
    }
    let lv = if p.contains_key("levels") {
        if p.contains_key("tasks") {
            bail!("a line has `levels` (HQP rows) or `tasks` (sns_ik form), not both");
        }
        hqp_levels(p, n_box.or(declared))?
    } else {
        let n = n_box.ok_or_else(|| anyhow!("`tasks` lines need `qdot_max` (or `qddot_max`)"))?;
        levels(p, n, acc)?
            .into_iter()
            .map(|(j, dx, drift)| {
                let b: Vec<f64> = match drift {
                    Some(d) => dx.iter().zip(&d).map(|(x, d)| x - d).collect(),
                    None => dx,
                };
                Level {
                    j,
                    lo: b.clone(),
                    hi: b,
                }
            })
            .collect()
    };
    let n = lv.first().map(|l| l.j.len() / l.lo.len()).unwrap_or(0);
    let rows: usize = lv.iter().map(|l| l.lo.len()).sum();
    let mut hqp = HqpSolver::new(n, rows, lv.len())?;
    if let Some((lo, hi)) = &bx {
        hqp.set_bounds(lo, hi).context("the joint box")?;
    }
    for (k, l) in lv.iter().enumerate() {
        hqp.push_level(&l.j, &l.lo, &l.hi)
            .with_context(|| format!("level {k}"))?;
    }
    hqp.warm_start = false;
    let dq = hqp.solve()?.to_vec();
    let mut o = Map::new();
    o.insert("id".into(), p.get("id").cloned().unwrap_or(json!(line)));
    o.insert("line".into(), json!(line));
    o.insert("solver".into(), json!(given));
    o.insert("method".into(), json!("hqp"));
    if let Some(c) = p.get("class") {
        o.insert("class".into(), c.clone());
    }
    o.insert(
        "level".into(),
        json!(if acc { "acceleration" } else { "velocity" }),
    );
    report(&hqp, &lv, &mut o);
    o.insert(if acc { "ddq" } else { "dq" }.into(), json!(dq));
    if args.time {
        let (cpu, wall) = median_ns(
            &mut || {
                let _ = std::hint::black_box(hqp.solve());
            },
            args.batches,
            args.batch_ms,
        );
        o.insert("median_ns".into(), json!(cpu));
        o.insert("median_wall_ns".into(), json!(wall));
        hqp.warm_start = true;
        let (warm, _) = median_ns(
            &mut || {
                let _ = std::hint::black_box(hqp.solve());
            },
            args.batches,
            args.batch_ms,
        );
        o.insert("median_warm_ns".into(), json!(warm));
    }
    Ok(Value::Object(o))
}

/// Status, slacks, active sets and iterations of the last solve into `o`.
fn report(hqp: &HqpSolver, lv: &[Level], o: &mut Map<String, Value>) {
    let reps = hqp.reports();
    let status = if reps.iter().any(|r| r.status == HqpStatus::IterationLimit)
        || hqp.regularisation().status == HqpStatus::IterationLimit
    {
        "iteration_limit"
    } else if reps.iter().any(|r| r.status == HqpStatus::Infeasible) {
        "infeasible"
    } else {
        "ok"
    };
    o.insert("status".into(), json!(status));
    o.insert(
        "slacks".into(),
        json!(reps.iter().map(|r| r.slack_norm).collect::<Vec<_>>()),
    );
    o.insert(
        "level_status".into(),
        json!(reps.iter().map(|r| r.status.as_str()).collect::<Vec<_>>()),
    );
    o.insert(
        "active".into(),
        json!(reps.iter().map(|r| r.active).collect::<Vec<_>>()),
    );
    let mut its: Vec<usize> = reps.iter().map(|r| r.iterations).collect();
    its.push(hqp.regularisation().iterations);
    o.insert("iterations".into(), json!(its));
    let states = hqp.row_states();
    let mut start = 0;
    let mut rows = Vec::with_capacity(lv.len());
    for l in lv {
        let m = l.lo.len();
        let s: Vec<&str> = states
            .get(start..start + m)
            .unwrap_or_default()
            .iter()
            .map(|s| s.as_str())
            .collect();
        rows.push(s);
        start += m;
    }
    o.insert("rows".into(), json!(rows));
    let at = |want: nullspace::redundancy::hqp::RowState| -> Vec<usize> {
        hqp.box_states()
            .iter()
            .enumerate()
            .filter(|(_, s)| **s == want)
            .map(|(j, _)| j)
            .collect()
    };
    use nullspace::redundancy::hqp::RowState;
    o.insert("at_lower".into(), json!(at(RowState::AtLower)));
    o.insert("at_upper".into(), json!(at(RowState::AtUpper)));
}
