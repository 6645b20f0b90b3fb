//! A fixed-count driver for instruction counting of the SNS solvers on sns_ik harness problem
//! lines: reads FILE (JSON Lines as `nullspace solve --problems` reads them: `tasks` with
//! `J`/`dx`, `qdot_min`/`qdot_max` or `qddot_min`/`qddot_max` with `dJdq`, `solver`), keeps the
//! lines whose solver is SOLVER, and runs `SnsSolver::solve` CALLS times cycling through them,
//! so that `valgrind --tool=callgrind` gives deterministic counts (`nullspace solve --time`
//! calibrates its batches by wall time). Run it with CALLS and 2·CALLS and divide the
//! difference by CALLS: the set-up cancels.
//!
//! Run: `cargo run --release -p nullspace --example callgrind_sns FILE SOLVER CALLS`, SOLVER
//! one of sns_ik's names (`sns_base`, `sns`, `fsns`, `osns`, `fosns`, `acc`; sns, fsns and
//! sns_base run our basic SNS, the others the optimal one) or `all`.
//!
//! With a fourth argument ROUNDS (a latency probe for A/B runs of two builds, interleaved and
//! pinned, e.g. `taskset -c 1`): each round times CALLS solves with `std::time::Instant`,
//! and the smallest time per solve over the rounds is printed in ns.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use serde_json::Value;
use std::hint::black_box;

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn problem(p: &Value) -> (SnsSolver, SnsVariant) {
    let name = p["solver"].as_str().expect("solver");
    let variant = match name {
        "sns" | "fsns" | "sns_base" => SnsVariant::Basic,
        _ => SnsVariant::Optimal,
    };
    let acc = p.get("qddot_max").is_some();
    let (max, min) = if acc {
        ("qddot_max", "qddot_min")
    } else {
        ("qdot_max", "qdot_min")
    };
    let hi = numbers(&p[max]);
    let lo = p
        .get(min)
        .map(numbers)
        .unwrap_or_else(|| hi.iter().map(|h| -h).collect());
    let n = hi.len();
    let mut levels: Vec<(Vec<f64>, Vec<f64>)> = p["tasks"]
        .as_array()
        .expect("tasks")
        .iter()
        .map(|t| {
            let j: Vec<f64> = t["J"]
                .as_array()
                .expect("J")
                .iter()
                .flat_map(numbers)
                .collect();
            (j, numbers(&t["dx"]))
        })
        .collect();
    if let Some(cs) = p.get(if acc { "ddq_cs" } else { "dq_cs" }) {
        let mut eye = vec![0.0; n * n];
        (0..n).for_each(|i| eye[i * n + i] = 1.0);
        levels.push((eye, numbers(cs)));
    }
    let rows = levels.iter().map(|l| l.1.len()).max().unwrap_or(1);
    let mut sns = SnsSolver::new(n, rows, levels.len()).unwrap();
    sns.set_bounds(&lo, &hi).unwrap();
    for (k, (j, dx)) in levels.iter().enumerate() {
        match p.get("dJdq") {
            Some(d) if acc && k == 0 => sns.push_level_with_drift(j, dx, &numbers(d)),
            _ => sns.push_level(j, dx),
        }
        .unwrap();
    }
    (sns, variant)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (file, solver, calls, rounds) = match args.as_slice() {
        [_, f, s, c] => (f, s, c, None),
        [_, f, s, c, r] => (f, s, c, Some(r.parse::<usize>().expect("ROUNDS"))),
        _ => {
            eprintln!("usage: callgrind_sns FILE SOLVER CALLS [ROUNDS]");
            std::process::exit(2);
        }
    };
    let calls: usize = calls.parse().expect("CALLS");
    let text = std::fs::read_to_string(file).expect("FILE");
    let mut problems: Vec<(SnsSolver, SnsVariant)> = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| serde_json::from_str::<Value>(l).expect("JSON"))
        .filter(|p| solver == "all" || p["solver"].as_str() == Some(solver.as_str()))
        .map(|p| problem(&p))
        .collect();
    assert!(!problems.is_empty(), "no line with solver {solver}");
    let k = problems.len();
    let mut sum = 0.0;
    if let Some(rounds) = rounds {
        let mut best = f64::INFINITY;
        for _ in 0..rounds {
            let t0 = std::time::Instant::now();
            for c in 0..calls {
                let (sns, variant) = &mut problems[c % k];
                sum += black_box(sns.solve(*variant).unwrap()[0]);
            }
            best = best.min(t0.elapsed().as_secs_f64() * 1e9 / calls as f64);
        }
        println!("{best:.1} ns/solve ({k} problems, {rounds} x {calls} calls, {sum})");
        return;
    }
    for c in 0..calls {
        let (sns, variant) = &mut problems[c % k];
        sum += black_box(sns.solve(*variant).unwrap()[0]);
    }
    println!("{} problems, {calls} calls, {sum}", k);
}
