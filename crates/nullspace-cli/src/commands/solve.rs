//! `nullspace solve --problems FILE|-`: raw redundancy-resolution problems, JSON Lines in,
//! JSON Lines out (one output line per problem, in order), for scripting and for
//! cross-checking against other libraries.
//!
//! Input line (the problem lines of the sns_ik harness are read as they are):
//!
//! | field | required | meaning |
//! |---|---|---|
//! | `tasks` | yes | levels, highest priority first: `{"J": [[n numbers] × m], "dx": [m]}` |
//! | `qdot_max` | yes | upper joint velocity bounds, n |
//! | `qdot_min` | no | lower bounds (default `-qdot_max`) |
//! | `solver` | yes, unless `--solver` | `sns` / `basic` (basic SNS), `osns` / `optimal` (optimal SNS); the sns_ik names `fsns`, `sns_base` map to `sns` and `osns_sm`, `fosns`, `acc` to `osns`; `hqp` (the hierarchical QP: see [`hqp`] for its `levels` form and output) |
//! | `dq_cs` | no | a last level `I q̇ = dq_cs` (sns_ik's configuration-space goal) |
//! | `qddot_max`, `qddot_min` | instead of `qdot_*` | the acceleration level (sns_ik's `acc` lines): the box is on q̈, `dx` is ẍ |
//! | `dJdq` | no, acceleration level | the drift J̇q̇ of the first task (a task's own `dJdq` overrides): the level is `J q̈ = s ẍ − J̇q̇` |
//! | `ddq_cs` | no, acceleration level | a last level `I q̈ = ddq_cs` |
//! | `id`, `class` | no | copied to the output (`id` defaults to the line number) |
//!
//! Output line: `id`, `line`, `solver` (as given), `method` (ours), `class`, `level`
//! (`velocity` or `acceleration`), `status` (`ok`, or `infeasible` when a level with a drift
//! term fits for no s ∈ [0, 1]: its solution is then the least-violation point, its scale 0,
//! and `infeasible` lists per level which), `dq` (`ddq` at the acceleration level), `scales` (s_k per level), `saturated` (0-based joints at a bound after each level),
//! `iterations`, `achieved`, `residuals` (‖J_k q̇ − ẋ_k‖), for `osns` `certified` (the simplex
//! reached the optimum, not its iteration cap), and with `--time` `median_ns` and
//! `median_wall_ns`: the medians over `--batches` batches of the thread CPU time
//! (`CLOCK_THREAD_CPUTIME_ID`) and of the wall-clock time per solve, each batch about
//! `--batch-ms` long after 3 warm-up calls — the way the harness times (its `t_ns` and
//! `t_wall_ns`); the levels are loaded before the loop, only the solve is timed. A bad line gives `{"line": N, "status": "error", "error": …}`
//! and the run goes on; the exit code is then 2.

mod hqp;

use crate::{Failure, Outcome};
use anyhow::{Context, anyhow, bail};
use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use serde_json::{Map, Value, json};
use std::io::{BufRead, Write};
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `solve`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
    echo '{\"tasks\":[{\"J\":[[1,1]],\"dx\":[3]}],\"qdot_max\":[1,1]}' | nullspace solve --solver osns\n  \
    echo '{\"tasks\":[{\"J\":[[1,2]],\"dx\":[9]}],\"qdot_max\":[1,1]}' | nullspace solve --solver sns --time\n  \
    echo '{\"solver\":\"hqp\",\"levels\":[[{\"J\":[1,1],\"eq\":3}],[{\"J\":[1,0],\"hi\":1}]]}' | nullspace solve")]
pub struct Args {
    /// JSON Lines file of problems, or - for standard input.
    #[arg(long, value_name = "FILE", default_value = "-")]
    pub(crate) problems: String,
    /// Solver for every line, overriding each line's `solver`.
    #[arg(long, value_name = "NAME")]
    pub(crate) solver: Option<String>,
    /// Adds `median_ns` (thread CPU time) and `median_wall_ns` per solve.
    #[arg(long)]
    pub(crate) time: bool,
    /// Timed batches per problem (with --time).
    #[arg(long, default_value_t = 11, value_name = "N")]
    pub(crate) batches: usize,
    /// Target length of one batch in milliseconds (with --time).
    #[arg(long, default_value_t = 20.0, value_name = "MS")]
    pub(crate) batch_ms: f64,
}

/// Our variant for a solver name of ours or of sns_ik.
fn variant(name: &str) -> anyhow::Result<SnsVariant> {
    match name {
        "sns" | "basic" | "fsns" | "sns_base" => Ok(SnsVariant::Basic),
        "osns" | "optimal" | "osns_sm" | "fosns" | "acc" => Ok(SnsVariant::Optimal),
        other => bail!(
            "unknown solver `{other}` (known: sns, osns, hqp, and sns_ik's fsns, sns_base, osns_sm, fosns, acc)"
        ),
    }
}

pub fn run(args: Args) -> Outcome {
    if args.batches == 0 || !(args.batch_ms > 0.0) {
        return Err(Failure::input(anyhow!(
            "--batches must be ≥ 1 and --batch-ms > 0"
        )));
    }
    if let Some(s) = args.solver.as_ref().filter(|s| *s != "hqp") {
        variant(s).map_err(|e| Failure::input(e.context("--solver")))?;
    }
    let reader: Box<dyn BufRead> = if args.problems == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        let f = std::fs::File::open(&args.problems)
            .map_err(|e| Failure::input(anyhow!("--problems {}: {e}", args.problems)))?;
        Box::new(std::io::BufReader::new(f))
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut failed = false;
    for (n, line) in reader.lines().enumerate() {
        let line = line.map_err(|e| {
            Failure::input(anyhow!("--problems {}: line {}: {e}", args.problems, n + 1))
        })?;
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let value = solve_line(&args, trimmed, n + 1).unwrap_or_else(|e| {
            failed = true;
            json!({ "line": n + 1, "status": "error", "error": format!("line {}: {e:#}", n + 1) })
        });
        serde_json::to_writer(&mut out, &value).map_err(Failure::output)?;
        out.write_all(b"\n").map_err(Failure::output)?;
    }
    out.flush().map_err(Failure::output)?;
    Ok(if failed {
        ExitCode::from(2)
    } else {
        ExitCode::SUCCESS
    })
}

pub(crate) fn numbers(v: Option<&Value>, what: &str) -> anyhow::Result<Vec<f64>> {
    let arr = v
        .and_then(Value::as_array)
        .ok_or_else(|| anyhow!("`{what}` must be an array of numbers"))?;
    arr.iter()
        .enumerate()
        .map(|(i, x)| {
            x.as_f64()
                .ok_or_else(|| anyhow!("`{what}`[{i}] is not a number: {x}"))
        })
        .collect()
}

/// One level of a line: row-major J, the target, the drift (acceleration level).
pub(crate) type Level = (Vec<f64>, Vec<f64>, Option<Vec<f64>>);

/// The levels of a line: row-major J and the targets (and at the acceleration level the
/// drift `dJdq`), plus `dq_cs` / `ddq_cs` as a last level.
pub(crate) fn levels(p: &Map<String, Value>, n: usize, acc: bool) -> anyhow::Result<Vec<Level>> {
    let tasks = p
        .get("tasks")
        .and_then(Value::as_array)
        .filter(|t| !t.is_empty())
        .ok_or_else(|| anyhow!("`tasks` must be a non-empty array of {{\"J\", \"dx\"}}"))?;
    let mut out = Vec::with_capacity(tasks.len() + 1);
    for (k, t) in tasks.iter().enumerate() {
        let dx = numbers(t.get("dx"), &format!("tasks[{k}].dx"))?;
        let rows = t
            .get("J")
            .and_then(Value::as_array)
            .ok_or_else(|| anyhow!("`tasks[{k}].J` must be an array of rows"))?;
        if rows.len() != dx.len() {
            bail!(
                "tasks[{k}]: J has {} rows, dx {} entries",
                rows.len(),
                dx.len()
            );
        }
        let mut j = Vec::with_capacity(rows.len() * n);
        for (i, row) in rows.iter().enumerate() {
            let row = numbers(Some(row), &format!("tasks[{k}].J[{i}]"))?;
            if row.len() != n {
                bail!(
                    "tasks[{k}].J[{i}] has {} entries, the bounds {n}",
                    row.len()
                );
            }
            j.extend(row);
        }
        let drift = match (t.get("dJdq"), p.get("dJdq")) {
            (Some(d), _) => Some(numbers(Some(d), &format!("tasks[{k}].dJdq"))?),
            (None, Some(d)) if k == 0 => Some(numbers(Some(d), "dJdq")?),
            _ => None,
        };
        if let Some(d) = &drift {
            if !acc {
                bail!("tasks[{k}]: `dJdq` needs the acceleration level (`qddot_max`)");
            }
            if d.len() != dx.len() {
                bail!("tasks[{k}]: dJdq has {} entries, dx {}", d.len(), dx.len());
            }
        }
        out.push((j, dx, drift));
    }
    let cs_name = if acc { "ddq_cs" } else { "dq_cs" };
    if let Some(cs) = p.get(cs_name) {
        let cs = numbers(Some(cs), cs_name)?;
        let mut eye = vec![0.0; n * n];
        (0..n).for_each(|i| eye[i * n + i] = 1.0);
        out.push((eye, cs, None));
    }
    Ok(out)
}

/// The joint bounds of a problem line: `qdot_max` (and `qdot_min`, default −max), or the
/// acceleration ones with `acc`; checked against `n` when the line gives it.
fn bounds(p: &Map<String, Value>, acc: bool) -> anyhow::Result<(Vec<f64>, Vec<f64>)> {
    let (max_name, min_name) = if acc {
        ("qddot_max", "qddot_min")
    } else {
        ("qdot_max", "qdot_min")
    };
    let hi = numbers(p.get(max_name), max_name)?;
    let lo = match p.get(min_name) {
        Some(m) => numbers(Some(m), min_name)?,
        None => hi.iter().map(|h| -h).collect(),
    };
    let n = hi.len();
    if n == 0 {
        bail!("`{max_name}` is empty");
    }
    if let Some(declared) = p.get("n").and_then(Value::as_u64)
        && declared as usize != n
    {
        bail!("`n` = {declared} but the bounds have {n} entries");
    }
    Ok((lo, hi))
}

fn solve_line(args: &Args, text: &str, line: usize) -> anyhow::Result<Value> {
    let v: Value = serde_json::from_str(text).context("not JSON")?;
    let p = v.as_object().ok_or_else(|| anyhow!("not a JSON object"))?;
    let given = match (&args.solver, p.get("solver").and_then(Value::as_str)) {
        (Some(s), _) => s.clone(),
        (None, Some(s)) => s.to_string(),
        (None, None) => bail!("no `solver` (give one per line or --solver)"),
    };
    if given == "hqp" {
        return hqp::solve_line(args, p, &given, line);
    }
    let method = variant(&given)?;
    let acc = p.contains_key("qddot_max");
    if given == "acc" && !acc {
        bail!("solver `acc` needs `qddot_max` (the joint acceleration bounds)");
    }
    let (lo, hi) = bounds(p, acc)?;
    let n = hi.len();
    let levels = levels(p, n, acc)?;
    let max_rows = levels.iter().map(|l| l.1.len()).max().unwrap_or(1);
    if max_rows > n {
        bail!("a level has {max_rows} rows, more than the {n} joints");
    }
    let mut sns = SnsSolver::new(n, max_rows, levels.len())?;
    sns.set_bounds(&lo, &hi)?;
    for (k, (j, dx, drift)) in levels.iter().enumerate() {
        match drift {
            Some(d) => sns.push_level_with_drift(j, dx, d),
            None => sns.push_level(j, dx),
        }
        .with_context(|| format!("tasks[{k}]"))?;
    }
    let dq = sns.solve(method)?.to_vec();
    let reports = sns.reports();
    let saturated: Vec<Vec<usize>> = (0..levels.len())
        .map(|k| {
            let s = sns.saturated(k);
            (0..n).filter(|&j| s[j]).collect()
        })
        .collect();
    let mut o = Map::new();
    o.insert("id".into(), p.get("id").cloned().unwrap_or(json!(line)));
    o.insert("line".into(), json!(line));
    o.insert("solver".into(), json!(given));
    o.insert("method".into(), json!(method.as_str()));
    if let Some(c) = p.get("class") {
        o.insert("class".into(), c.clone());
    }
    o.insert(
        "level".into(),
        json!(if acc { "acceleration" } else { "velocity" }),
    );
    let infeasible: Vec<bool> = reports.iter().map(|r| r.infeasible).collect();
    let status = if infeasible.contains(&true) {
        "infeasible"
    } else {
        "ok"
    };
    o.insert("status".into(), json!(status));
    o.insert(if acc { "ddq" } else { "dq" }.into(), json!(dq));
    if status != "ok" {
        o.insert("infeasible".into(), json!(infeasible));
    }
    o.insert(
        "scales".into(),
        json!(reports.iter().map(|r| r.scale).collect::<Vec<_>>()),
    );
    o.insert("saturated".into(), json!(saturated));
    o.insert(
        "iterations".into(),
        json!(reports.iter().map(|r| r.iterations).collect::<Vec<_>>()),
    );
    o.insert(
        "achieved".into(),
        json!(reports.iter().map(|r| r.achieved).collect::<Vec<_>>()),
    );
    if method == SnsVariant::Optimal {
        o.insert(
            "certified".into(),
            json!(
                reports
                    .iter()
                    .map(|r| r.optimal_certified)
                    .collect::<Vec<_>>()
            ),
        );
    }
    o.insert(
        "residuals".into(),
        json!(reports.iter().map(|r| r.residual).collect::<Vec<_>>()),
    );
    if args.time {
        let (cpu, wall) = median_ns(
            &mut || {
                let _ = std::hint::black_box(sns.solve(method));
            },
            args.batches,
            args.batch_ms,
        );
        o.insert("median_ns".into(), json!(cpu));
        o.insert("median_wall_ns".into(), json!(wall));
    }
    Ok(Value::Object(o))
}

/// CPU time of this thread in ns, `clock_gettime(CLOCK_THREAD_CPUTIME_ID)` as the harness
/// measures it (through the `cpu-time` crate), or None when the clock is not available.
fn thread_cpu_ns() -> Option<f64> {
    cpu_time::ThreadTime::try_now()
        .ok()
        .map(|t| t.as_duration().as_secs_f64() * 1e9)
}

/// The harness's timing: 3 warm-up calls, a repetition count for batches of about
/// `batch_ms`, then the medians over `batches` batches of the thread CPU time and of the
/// wall-clock time per call (the CPU time is the wall-clock time where it cannot be read).
pub(crate) fn median_ns(call: &mut dyn FnMut(), batches: usize, batch_ms: f64) -> (f64, f64) {
    (0..3).for_each(|_| call());
    let mut reps = 1usize;
    loop {
        let t = Instant::now();
        (0..reps).for_each(|_| call());
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if ms >= batch_ms / 4.0 || reps >= 1 << 30 {
            reps = ((reps as f64) * batch_ms / ms.max(1e-6)).ceil().max(1.0) as usize;
            break;
        }
        reps *= 4;
    }
    let (mut cpu, mut wall) = (Vec::with_capacity(batches), Vec::with_capacity(batches));
    for _ in 0..batches {
        let (c0, t) = (thread_cpu_ns(), Instant::now());
        (0..reps).for_each(|_| call());
        let w = t.elapsed().as_secs_f64() * 1e9 / reps as f64;
        let c = match (c0, thread_cpu_ns()) {
            (Some(a), Some(b)) => (b - a) / reps as f64,
            _ => w,
        };
        cpu.push(c);
        wall.push(w);
    }
    (median(&mut cpu), median(&mut wall))
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}
