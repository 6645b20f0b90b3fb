//! `nullspace bench --suite control` (issue 16 §2): the panda's control step of
//! [`nullspace::control_example::panda`] — the hand pose (6 rows), the elbow position (3), the
//! joint posture (7), under the acceleration box at 1 kHz by the optimal SNS, then rnea — on
//! `--samples` random states (q uniform in the position limits, q̇ in [−1, 1], seeded), timed
//! as the kinematics suite times (calibrated batches of `--batch-ms`, interleaved, median of
//! `--batches`), with its breakdown:
//!
//! | line | one call |
//! |---|---|
//! | `control_step` | [`ControlStep::step`]: all of the below |
//! | `control_fk` | `forward_kinematics` alone (part of `control_tasks`) |
//! | `control_tasks` | [`ControlStep::evaluate_tasks`]: FK, joint Jacobians, velocities and drifts in one pass, then every task's value, error, Jacobian, drift and PD command |
//! | `control_solve` | [`ControlStep::solve`]: the acceleration box and the 3-level SNS |
//! | `control_rnea` | [`ControlStep::inverse_dynamics`]: rnea of the commanded q̈ |
//!
//! Lines `panda_arm7 7 <case> <median_ns>`; a comment gives the breakdown in shares of the step.

use super::{Args, Case, build_flags, measure, sorted_median};
use crate::render::format::{WIDTH, fit};
use crate::{Failure, Outcome};
use anyhow::anyhow;
use nullspace::control::ControlStep;
use nullspace::control_example::panda;
use nullspace::kinematics::forward_kinematics;
use nullspace::rng::SplitMix64;
use nullspace::{Data, Model};
use serde_json::json;
use std::hint::black_box;
use std::time::Instant;

/// The cases, in the order printed.
const CASES: [&str; 5] = [
    "control_step",
    "control_fk",
    "control_tasks",
    "control_solve",
    "control_rnea",
];

/// A case that cycles over `steps` (one control step per sample, evaluated at its state).
fn cycling<'a, F: FnMut(&mut ControlStep, &[f64], &[f64]) + 'a>(
    name: &'static str,
    steps: &'a mut [ControlStep],
    states: &'a [(Vec<f64>, Vec<f64>)],
    mut f: F,
) -> Case<'a> {
    let mut k = 0;
    let run = move |n: u64| {
        let t0 = Instant::now();
        for _ in 0..n {
            if let (Some(s), Some((q, v))) = (steps.get_mut(k), states.get(k)) {
                f(s, black_box(q), black_box(v));
            }
            k = if k + 1 >= steps.len() { 0 } else { k + 1 };
        }
        t0.elapsed().as_secs_f64()
    };
    Case {
        name,
        run: Box::new(run),
        calls: 1,
        per_call_ns: Vec::new(),
    }
}

pub fn control(args: &Args) -> Outcome {
    if args.model.is_some() {
        return Err(Failure::input(anyhow!(
            "bench --suite control takes no MODEL (it runs the panda's control step; \
             see nullspace::control_example)"
        )));
    }
    let (model, step) = panda()?;
    let m: &Model = &model;
    let mut rng = SplitMix64::new(args.seed);
    let states: Vec<(Vec<f64>, Vec<f64>)> = (0..args.samples)
        .map(|_| {
            let q = m.random_configuration(&mut rng);
            let v = (0..m.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
            (q, v)
        })
        .collect();
    // one step per sample for each case, evaluated (and solved) at its state
    let make = || -> Result<Vec<ControlStep>, Failure> {
        let mut set = Vec::with_capacity(states.len());
        for (q, v) in &states {
            let mut s = step.clone();
            s.step(m, q, v)?;
            set.push(s);
        }
        Ok(set)
    };
    let (mut all, mut fk, mut tasks, mut solve, mut rnea) =
        (make()?, make()?, make()?, make()?, make()?);
    let infeasible = all
        .iter()
        .filter(|s| s.reports().iter().any(|r| r.infeasible))
        .count();
    let collapsed = all.iter().filter(|s| s.collapsed() > 0).count();
    let mut data = Data::new(m);
    let cases = &mut [
        cycling("control_step", &mut all, &states, |s, q, v| {
            let _ = black_box(s.step(m, q, v).map(|t| t.first().copied()));
        }),
        cycling("control_fk", &mut fk, &states, move |_, q, _| {
            let _ = forward_kinematics(m, &mut data, q);
            black_box(&data);
        }),
        cycling("control_tasks", &mut tasks, &states, |s, q, v| {
            let _ = black_box(s.evaluate_tasks(m, q, v));
        }),
        cycling("control_solve", &mut solve, &states, |s, _, _| {
            let _ = black_box(s.solve().map(|x| x.first().copied()));
        }),
        cycling("control_rnea", &mut rnea, &states, |s, _, _| {
            let _ = black_box(s.inverse_dynamics(m).map(|x| x.first().copied()));
        }),
    ];
    let head = format!(
        "# suite control: panda (fingers locked), hand pose 6 + elbow 3 + posture 7 rows, acceleration box (15 rad/s², T = 1 ms), optimal SNS, rnea\n# {} random states ({} with a collapsed box, {} with an infeasible level), {} batches of ~{} ms\n# build: nullspace {}, {}\n",
        args.samples,
        collapsed,
        infeasible,
        args.batches,
        args.batch_ms,
        env!("CARGO_PKG_VERSION"),
        build_flags()
    );
    measure(cases, args.samples, args.batches, args.batch_ms);
    report(args, &head, cases)
}

fn report(args: &Args, head: &str, cases: &mut [Case]) -> Outcome {
    let mut out = String::new();
    let mut results = Vec::new();
    let mut medians = Vec::new();
    for c in cases.iter_mut() {
        let (median, p) = sorted_median(&mut c.per_call_ns);
        medians.push(median);
        out += &format!("panda_arm7 7 {} {median:.1}\n", c.name);
        results.push(json!({
            "algorithm": c.name, "median_ns": median, "min_ns": p.first(), "max_ns": p.last(),
            "calls_per_batch": c.calls,
        }));
    }
    if let [step, fk, tasks, solve, rnea] = medians[..] {
        out += &format!(
            "# breakdown of control_step ({step:.0} ns): FK {fk:.0} ns, Jacobians + drifts + task errors {:.0} ns, solve {solve:.0} ns, rnea {rnea:.0} ns ({:.0} / {:.0} / {:.0} / {:.0} %)\n",
            tasks - fk,
            100.0 * fk / step,
            100.0 * (tasks - fk) / step,
            100.0 * solve / step,
            100.0 * rnea / step,
        );
    }
    if args.json {
        let v = json!({
            "suite": "control", "model": "panda_arm7", "dof": 7, "samples": args.samples,
            "batches": args.batches, "batch_ms": args.batch_ms, "build": build_flags(),
            "cases": CASES, "results": results,
        });
        return crate::emit(&(serde_json::to_string_pretty(&v).map_err(Failure::output)? + "\n"));
    }
    let text: String = (head.to_string() + &out)
        .split_inclusive('\n')
        .map(|l| {
            if l.starts_with('#') {
                fit(l, WIDTH)
            } else {
                l.to_string()
            }
        })
        .collect();
    crate::emit(&text)
}
