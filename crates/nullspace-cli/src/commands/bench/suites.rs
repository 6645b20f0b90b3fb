//! `nullspace bench --suite sns` and `--suite ik` (issue 12 §5).
//!
//! **sns**: one SNS step (`SnsSolver::solve`) on random 7-joint stacks of 1, 2 and 3 levels of
//! 6, 3, 1 rows, drawn as the sns_ik harness draws its problems
//! ([`nullspace::redundancy::problems::random_sns_stack`]): `free` (targets in U(−0.05, 0.05):
//! the unconstrained solution is inside the box) and `saturating` (U(−20, 20): joints saturate
//! and the levels scale), for the basic and the optimal variant, and the acceleration level
//! (a drift on the first level, the acceleration bounds of the harness). `--samples` problems
//! per case are cycled (default 1000) and timed as the kinematics suite times (calibrated
//! batches of `--batch-ms`, interleaved, median of `--batches`): 15 cases, about
//! 15 × batches × batch-ms (11 s with the defaults). Lines `sns 7 <case> <median_ns>`.
//!
//! **ik**: `IkSolver` on `--samples` reachable poses of a frame (FK of a configuration uniform
//! within the position limits; the seed q0 drawn the same way:
//! [`nullspace::redundancy::problems::random_pose_problems`]), with up to `--restarts`
//! random restarts (default 10): the success rate (converged, checked again by FK: position
//! and orientation within the tolerance and q* inside the limits), on the first run and with
//! the restarts, the median iterations and the median and p90 time per solve. Without a MODEL,
//! builtin:panda (fingers locked, `panda_hand`) and builtin:ur5 (`tool0`); with one, it and
//! `--frame`. Lines `<model> <dof> ik_pose <median_ns>`. `--write-problems FILE` writes, per
//! pose, the target, the seed, the limits and our result as JSON Lines, the input of
//! `scripts/python-ik-baseline.py`.

use super::{Args, Case, build_flags, measure, sorted_median};
use crate::render::format::{WIDTH, fit};
use crate::{Failure, Outcome};
use anyhow::anyhow;
use nullspace::kinematics::{forward_kinematics, frame_placement, update_frame_placements};
use nullspace::redundancy::ik::{IkSettings, IkSolver, IkStatus};
use nullspace::redundancy::problems::{random_pose_problems, random_sns_stack};
use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use nullspace::rng::SplitMix64;
use nullspace::spatial::{log_rotation, rotation_from_rpy};
use nullspace::tasks::{Stack, Task, TaskKind};
use nullspace::{Data, Model};
use serde_json::json;
use std::hint::black_box;
use std::io::Write;
use std::time::Instant;

/// Writes `text` with every comment line cut to the terminal width (result lines stay whole,
/// for the scripts that read them).
fn emit(text: &str) -> Outcome {
    let t: String = text
        .split_inclusive('\n')
        .map(|l| {
            if l.starts_with('#') {
                fit(l, WIDTH)
            } else {
                l.to_string()
            }
        })
        .collect();
    crate::emit(&t)
}

/// (name, levels, target amplitude, variant, acceleration level)
const SNS_CASES: [(&str, usize, f64, SnsVariant, bool); 15] = [
    ("sns_1level_free", 1, 0.05, SnsVariant::Basic, false),
    ("sns_1level_saturating", 1, 20.0, SnsVariant::Basic, false),
    ("osns_1level_free", 1, 0.05, SnsVariant::Optimal, false),
    (
        "osns_1level_saturating",
        1,
        20.0,
        SnsVariant::Optimal,
        false,
    ),
    ("sns_2levels_free", 2, 0.05, SnsVariant::Basic, false),
    ("sns_2levels_saturating", 2, 20.0, SnsVariant::Basic, false),
    ("osns_2levels_free", 2, 0.05, SnsVariant::Optimal, false),
    (
        "osns_2levels_saturating",
        2,
        20.0,
        SnsVariant::Optimal,
        false,
    ),
    ("sns_3levels_free", 3, 0.05, SnsVariant::Basic, false),
    ("sns_3levels_saturating", 3, 20.0, SnsVariant::Basic, false),
    ("osns_3levels_free", 3, 0.05, SnsVariant::Optimal, false),
    (
        "osns_3levels_saturating",
        3,
        20.0,
        SnsVariant::Optimal,
        false,
    ),
    ("acc_osns_1level_free", 1, 0.05, SnsVariant::Optimal, true),
    (
        "acc_osns_1level_saturating",
        1,
        20.0,
        SnsVariant::Optimal,
        true,
    ),
    (
        "acc_osns_2levels_saturating",
        2,
        20.0,
        SnsVariant::Optimal,
        true,
    ),
];

/// Share of problems with a joint saturated on the first level, and the mean first scale.
fn saturation(problems: &mut [SnsSolver], variant: SnsVariant) -> Result<(f64, f64), Failure> {
    let (mut sat, mut scale) = (0usize, 0.0);
    for p in problems.iter_mut() {
        p.solve(variant)?;
        if p.saturated(0).iter().any(|&s| s) {
            sat += 1;
        }
        scale += p.reports().first().map_or(0.0, |r| r.scale);
    }
    let n = problems.len().max(1) as f64;
    Ok((sat as f64 / n, scale / n))
}

pub fn sns(args: &Args) -> Outcome {
    if args.model.is_some() {
        return Err(Failure::input(anyhow!(
            "bench --suite sns takes no MODEL (its stacks are random 7-joint ones)"
        )));
    }
    let mut sets = Vec::new();
    let mut stats = Vec::new();
    for &(name, levels, amplitude, variant, acc) in &SNS_CASES {
        // the basic and the optimal variant of a case see the same problems
        let set = 100 * u64::from(acc) + 10 * levels as u64 + u64::from(amplitude > 1.0);
        let mut rng = SplitMix64::new(args.seed.wrapping_add(set));
        let mut problems = (0..args.samples)
            .map(|_| random_sns_stack(&mut rng, levels, amplitude, acc))
            .collect::<Result<Vec<_>, _>>()?;
        let (sat, scale) = saturation(&mut problems, variant)?;
        sets.push((name, variant, problems));
        stats.push((sat, scale));
    }
    let mut cases: Vec<Case> = Vec::new();
    for (name, variant, problems) in sets.iter_mut() {
        let variant = *variant;
        let mut k = 0;
        let run = move |n: u64| {
            let t0 = Instant::now();
            for _ in 0..n {
                if let Some(p) = problems.get_mut(k) {
                    let _ = black_box(p.solve(variant).map(|q| q.first().copied()));
                }
                k = if k + 1 >= problems.len() { 0 } else { k + 1 };
            }
            t0.elapsed().as_secs_f64()
        };
        cases.push(Case {
            name,
            run: Box::new(run),
            calls: 1,
            per_call_ns: Vec::new(),
        });
    }
    let mut head = format!(
        "# suite sns: {} cases × {} random 7-joint stacks (levels of 6, 3, 1 rows),\n#   {} batches of ~{} ms: about {:.0} s\n",
        SNS_CASES.len(),
        args.samples,
        args.batches,
        args.batch_ms,
        SNS_CASES.len() as f64 * args.batches as f64 * args.batch_ms * 1e-3 * 1.3
    );
    head += &format!(
        "# build: nullspace {}, {}\n",
        env!("CARGO_PKG_VERSION"),
        build_flags()
    );
    if !args.json {
        emit(&head)?;
    }
    measure(&mut cases, args.samples, args.batches, args.batch_ms);
    let mut out = String::new();
    let mut results = Vec::new();
    for (c, (sat, scale)) in cases.iter_mut().zip(&stats) {
        let (median, p) = sorted_median(&mut c.per_call_ns);
        out += &format!("sns 7 {} {median:.1}\n", c.name);
        out += &format!(
            "#   {}: {:.0} % saturate on level 1, mean s1 {scale:.3}; min {:.1} max {:.1} ns\n",
            c.name,
            100.0 * sat,
            p.first().copied().unwrap_or(0.0),
            p.last().copied().unwrap_or(0.0)
        );
        results.push(json!({
            "algorithm": c.name, "median_ns": median, "saturating_share": sat, "mean_scale": scale,
            "min_ns": p.first(), "max_ns": p.last(), "calls_per_batch": c.calls,
        }));
    }
    if args.json {
        let v = json!({
            "suite": "sns", "dof": 7, "samples": args.samples, "batches": args.batches,
            "batch_ms": args.batch_ms, "build": build_flags(), "results": results,
        });
        return emit(&(serde_json::to_string_pretty(&v).map_err(Failure::output)? + "\n"));
    }
    emit(&out)
}

/// One robot of the ik suite: the name printed, the MODEL, the frame, and locks.
struct Robot {
    name: String,
    model: Model,
    spec: String,
    frame: String,
}

fn robots(args: &Args) -> Result<Vec<Robot>, Failure> {
    let list: Vec<(Option<&str>, String, Vec<String>)> = match &args.model {
        Some(_) => {
            let frame = args.frame.clone().ok_or_else(|| {
                Failure::input(anyhow!("bench --suite ik MODEL: --frame F is needed"))
            })?;
            vec![(None, frame, Vec::new())]
        }
        None => vec![
            (
                Some("builtin:panda"),
                "panda_hand".into(),
                vec!["panda_finger_joint1".into()],
            ),
            (Some("builtin:ur5"), "tool0".into(), Vec::new()),
        ],
    };
    let mut out = Vec::new();
    for (spec, frame, locks) in list {
        let mut ma = args.model_args(spec)?;
        ma.options.lock.extend(locks);
        let model = ma.load().map_err(Failure::input)?;
        model
            .frame_id(&frame)
            .map_err(|e| Failure::input(anyhow!(e).context("--frame")))?;
        let name = match (spec, &args.name) {
            (None, Some(n)) => n.clone(),
            _ => ma.short_name(),
        };
        out.push(Robot {
            name,
            model,
            spec: ma.model.clone(),
            frame,
        });
    }
    Ok(out)
}

/// Position and angle error of `frame` at q against a pose target.
fn pose_error(
    model: &Model,
    data: &mut Data,
    frame: &str,
    q: &[f64],
    t: &[f64; 6],
) -> Result<(f64, f64), Failure> {
    forward_kinematics(model, data, q)?;
    update_frame_placements(model, data)?;
    let x = frame_placement(model, data, model.frame_id(frame)?)?;
    let dp = (x.translation - nalgebra::Vector3::new(t[0], t[1], t[2])).norm();
    let r = rotation_from_rpy(t[3], t[4], t[5]);
    Ok((dp, log_rotation(&(r * x.rotation.transpose())).norm()))
}

pub fn ik(args: &Args) -> Outcome {
    let robots = robots(args)?;
    let settings = IkSettings {
        restarts: args.restarts,
        seed: args.seed,
        max_iterations: args.max_iterations,
        ..IkSettings::default()
    };
    settings.validate()?;
    let mut writer = match &args.write_problems {
        Some(path) => Some(std::io::BufWriter::new(
            std::fs::File::create(path).map_err(|e| {
                Failure::input(anyhow!(e).context(format!("--write-problems {}", path.display())))
            })?,
        )),
        None => None,
    };
    let head = format!(
        "# suite ik: {} robot(s) × {} random reachable poses (FK of q uniform within the limits),\n#   seeds within the limits, up to {} restarts, tolerance {} m / rad\n# build: nullspace {}, {}\n",
        robots.len(),
        args.samples,
        args.restarts,
        settings.tolerance,
        env!("CARGO_PKG_VERSION"),
        build_flags()
    );
    if !args.json {
        emit(&head)?;
    }
    let mut results = Vec::new();
    let mut out = String::new();
    for robot in &robots {
        let r = ik_robot(robot, args, settings, writer.as_mut())?;
        out += &format!(
            "{} {} ik_pose {:.1}\n",
            robot.name,
            robot.model.nv(),
            r["median_ns"].as_f64().unwrap_or(0.0)
        );
        out += &format!(
            "#   ik_pose ({}, {}): converged {}/{} ({:.1} %; first run {:.1} %)\n#   median iterations {} (all runs), mean runs {:.2}, median {:.3} ms, p90 {:.3} ms\n",
            robot.spec,
            robot.frame,
            r["converged"],
            args.samples,
            100.0 * r["success_rate"].as_f64().unwrap_or(0.0),
            100.0 * r["first_run_success_rate"].as_f64().unwrap_or(0.0),
            r["median_iterations"],
            r["mean_runs"].as_f64().unwrap_or(0.0),
            r["median_ns"].as_f64().unwrap_or(0.0) * 1e-6,
            r["p90_ns"].as_f64().unwrap_or(0.0) * 1e-6,
        );
        results.push(r);
    }
    if let Some(w) = writer.as_mut() {
        w.flush().map_err(Failure::output)?;
    }
    if args.json {
        let v = json!({
            "suite": "ik", "samples": args.samples, "restarts": args.restarts, "seed": args.seed,
            "tolerance": settings.tolerance, "build": build_flags(), "results": results,
        });
        return emit(&(serde_json::to_string_pretty(&v).map_err(Failure::output)? + "\n"));
    }
    emit(&out)
}

/// Solves every pose of one robot; returns its summary (and writes the problem lines).
fn ik_robot(
    robot: &Robot,
    args: &Args,
    settings: IkSettings,
    mut writer: Option<&mut std::io::BufWriter<std::fs::File>>,
) -> Result<serde_json::Value, Failure> {
    let model = &robot.model;
    let f = model.frame_id(&robot.frame)?;
    let pose = Task::new("pose", TaskKind::Pose { frame: f }).with_target(vec![0.0; 6]);
    let stack = Stack::sequential(model, vec![pose])?;
    let mut ik = IkSolver::new(model, stack, settings, true)?;
    let problems = random_pose_problems(model, &robot.frame, args.samples, args.seed)?;
    let (lo, hi) = {
        let (a, b) = ik.position_limits();
        (a.to_vec(), b.to_vec())
    };
    let mut data = Data::new(model);
    let (mut ok, mut first, mut runs) = (0usize, 0usize, 0usize);
    let (mut iters, mut times) = (Vec::new(), Vec::new());
    let tol = settings.tolerance;
    for p in &problems {
        ik.set_target(0, &p.target)?;
        let r = ik.solve(&p.q0)?;
        let (dp, da) = pose_error(model, &mut data, &robot.frame, ik.q(), &p.target)?;
        let inside = ik
            .q()
            .iter()
            .enumerate()
            .all(|(j, q)| *q >= lo[j] && *q <= hi[j]);
        let converged = r.status == IkStatus::Converged && dp <= tol && da <= tol && inside;
        ok += usize::from(converged);
        first += usize::from(converged && r.best_run == 0);
        runs += r.runs;
        iters.push(r.total_iterations as f64);
        times.push(r.seconds * 1e9);
        if let Some(w) = writer.as_mut() {
            let finite = |v: &[f64]| {
                v.iter()
                    .map(|x| if x.is_finite() { json!(x) } else { json!(null) })
                    .collect::<Vec<_>>()
            };
            let line = json!({
                "robot": robot.name, "model": robot.spec, "frame": robot.frame,
                "locked": model.description().locked.keys().collect::<Vec<_>>(),
                "coordinates": model.coordinate_names(),
                "q_target": p.q_target, "target": p.target, "q0": p.q0,
                "q_min": finite(&lo), "q_max": finite(&hi), "tolerance": tol,
                "ours": {"status": r.status.as_str(), "converged": converged, "q": ik.q(),
                         "position_error": dp, "orientation_error": da,
                         "iterations": r.total_iterations, "runs": r.runs, "seconds": r.seconds},
            });
            writeln!(w, "{line}").map_err(Failure::output)?;
        }
    }
    let n = problems.len().max(1) as f64;
    let (median_iter, _) = sorted_median(&mut iters);
    let (median, sorted) = sorted_median(&mut times);
    let p90 = sorted.get(sorted.len() * 9 / 10).copied().unwrap_or(median);
    Ok(json!({
        "model": robot.name, "source": robot.spec, "frame": robot.frame, "dof": model.nv(),
        "poses": problems.len(), "converged": ok, "success_rate": ok as f64 / n,
        "first_run_success_rate": first as f64 / n, "median_iterations": median_iter,
        "mean_runs": runs as f64 / n, "median_ns": median, "p90_ns": p90,
    }))
}
