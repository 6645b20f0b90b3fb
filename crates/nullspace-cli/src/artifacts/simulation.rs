//! A simulation's files and summaries (`simulate`, `report`, the demo): `trajectory.csv`,
//! `summary.json`, the SVG plots of q, q̇, λ, |h| and the energy, the text summary, and the
//! wall-time budget of a run.

use crate::render::plot::{LineChart, Series};
use anyhow::Context;
use nullspace::io::scenario::Scenario;
use nullspace::sim::constrained::{SimOutcome, SimResult};
use serde_json::json;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The CSV names of the scale columns: `s1..sK` (SNS) or `s_uniform`.
fn scale_columns(r: &SimResult) -> Vec<String> {
    let width = r.samples.first().map_or(0, |x| x.scales.len());
    match r.task_limits.as_ref().map(|l| l.mode) {
        Some(nullspace::sim::task_limits::LimitMode::UniformScaling) => vec!["s_uniform".into()],
        Some(_) => (1..=width).map(|k| format!("s{k}")).collect(),
        None => Vec::new(),
    }
}

/// What the limits did to a task-space control run, for the terminal.
fn task_limits_text(r: &SimResult) -> String {
    let Some(l) = &r.task_limits else {
        return String::new();
    };
    let mut out = String::new();
    if l.active == 0 {
        let _ = writeln!(
            out,
            "  task-space control inside the joint limits' acceleration box ({}): never limited",
            l.mode.as_str()
        );
        return out;
    }
    let spans: Vec<String> = l
        .intervals
        .iter()
        .map(|(a, b)| format!("{a:.3}–{b:.3} s"))
        .collect();
    let more = if l.more_intervals > 0 {
        format!(" and {} more", l.more_intervals)
    } else {
        String::new()
    };
    let what = match l.mode {
        nullspace::sim::task_limits::LimitMode::UniformScaling => "q̈ scaled uniformly".to_string(),
        m => format!("{} scaled a level", m.as_str()),
    };
    let _ = writeln!(
        out,
        "  joint limits: {what} in {} of {} control evaluations, at t = {}{more}",
        l.active,
        l.evaluations,
        spans.join(", ")
    );
    let level = match l.mode {
        nullspace::sim::task_limits::LimitMode::UniformScaling => String::new(),
        _ => format!(" (level {})", l.min_scale_level + 1),
    };
    let _ = writeln!(
        out,
        "  smallest scale {:.4}{level} at t = {:.3} s",
        l.min_scale, l.min_scale_t
    );
    let mut joints: Vec<(usize, usize)> = l
        .limiting
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, c)| *c > 0)
        .collect();
    joints.sort_by_key(|j| std::cmp::Reverse(j.1));
    if !joints.is_empty() {
        let names = l.coordinates.as_slice();
        let list: Vec<String> = joints
            .iter()
            .take(4)
            .map(|(j, c)| format!("{} ({c})", names.get(*j).map_or("?", |s| s.as_str())))
            .collect();
        let _ = writeln!(out, "  limiting joints: {}", list.join(", "));
    }
    for (n, what) in [
        (
            l.clamped,
            "joint evaluations clamped (the box did not hold 0: the joint had to brake)",
        ),
        (
            l.collapsed,
            "evaluations with a joint beyond what its limits allow (hardest braking)",
        ),
        (l.infeasible, "level evaluations infeasible inside the box"),
    ] {
        if n > 0 {
            let _ = writeln!(out, "  {n} {what}");
        }
    }
    out
}

/// The trajectory as CSV.
pub fn csv(sc: &Scenario, r: &SimResult) -> String {
    let names = sc.model.coordinate_names();
    let vnames = sc.model.velocity_names(); // nv ≤ nq with a multi-DoF joint
    let mut s = String::from("t");
    for n in names {
        let _ = write!(s, ",{n}");
    }
    for n in &vnames {
        let _ = write!(s, ",{n}_dot");
    }
    for n in &vnames {
        let _ = write!(s, ",u_{n}");
    }
    for l in &r.row_labels {
        let _ = write!(s, ",lambda_{l}");
    }
    for n in &vnames {
        let _ = write!(s, ",constraint_force_{n}");
    }
    for l in &r.row_labels {
        let _ = write!(s, ",h_{l}");
    }
    for l in &r.row_labels {
        let _ = write!(s, ",A_qdot_{l}");
    }
    s.push_str(",energy");
    let scales = scale_columns(r);
    for c in &scales {
        let _ = write!(s, ",{c}");
    }
    s.push('\n');
    for x in &r.samples {
        let _ = write!(s, "{}", x.t);
        for v in
            x.q.iter()
                .chain(&x.v)
                .chain(&x.u)
                .chain(&x.lambda)
                .chain(&x.constraint_force)
                .chain(&x.h)
                .chain(&x.a_qdot)
        {
            let _ = write!(s, ",{v:e}");
        }
        let _ = write!(s, ",{:e}", x.energy);
        for v in x.scales.iter().take(scales.len()) {
            let _ = write!(s, ",{v}");
        }
        s.push('\n');
    }
    s
}

/// The summary as JSON.
pub fn summary_json(sc: &Scenario, r: &SimResult) -> serde_json::Value {
    let s = &r.summary;
    json!({
        "scenario": sc.file.name,
        "model": sc.model.name(),
        "integrator": format!("{:?}", sc.simulation.integrator),
        "dt": sc.simulation.dt,
        "duration": sc.simulation.duration,
        "projection": sc.simulation.project,
        "baumgarte": sc.simulation.baumgarte.map(|(a, b)| json!({"alpha": a, "beta": b})),
        "initial_q": r.initial_q,
        "initial_v": r.initial_v,
        "max_abs_h": s.max_h,
        "max_abs_A_qdot": s.max_a_qdot,
        "energy_start": s.energy_start,
        "energy_end": s.energy_end,
        "max_relative_energy_change": s.energy_drift,
        "steps": s.steps,
        "rejected_steps": s.rejected,
        "wall_time_s": s.wall_time,
        "outcome": match &s.outcome { SimOutcome::Completed => json!("completed"), SimOutcome::Diverged { t, reason } => json!({"diverged_at": t, "reason": reason}), SimOutcome::StepLimit { t, steps } => json!({"step_limit_at": t, "steps": steps}) },
        "samples": r.samples.len(),
        "limits": crate::artifacts::runs::limits_json(&r.limits),
        "task_limits": r.task_limits.as_ref().map(|l| json!({
            "mode": l.mode.as_str(),
            "evaluations": l.evaluations,
            "active": l.active,
            "intervals": l.intervals,
            "more_intervals": l.more_intervals,
            "min_scale": l.min_scale,
            "min_scale_t": l.min_scale_t,
            "min_scale_level": l.min_scale_level + 1,
            "limiting": l.limiting.iter().enumerate().filter(|(_, c)| **c > 0).map(|(j, c)| json!({"coordinate": sc.model.coordinate_names().get(j), "evaluations": c})).collect::<Vec<_>>(),
            "clamped": l.clamped,
            "collapsed": l.collapsed,
            "infeasible": l.infeasible,
        })),
    })
}

/// The plots: (file name, SVG).
pub fn plots(sc: &Scenario, r: &SimResult) -> Vec<(&'static str, String)> {
    let t: Vec<f64> = r.samples.iter().map(|x| x.t).collect();
    let names = sc.model.coordinate_names();
    let vnames = sc.model.velocity_names();
    let series =
        |name: String, f: &dyn Fn(&nullspace::sim::constrained::SimSample) -> f64| Series {
            name,
            x: t.clone(),
            y: r.samples.iter().map(f).collect(),
        };
    let chart = |title: &str, y_label: &str, series: Vec<Series>, log_y: bool| {
        LineChart {
            title: format!("{}: {title}", sc.file.name),
            x_label: "t (s)".into(),
            y_label: y_label.into(),
            series,
            log_y,
            markers: vec![],
        }
        .to_svg(820.0, 340.0)
    };
    let mut out = vec![
        (
            "q.svg",
            chart(
                "generalized coordinates",
                "q (rad or m)",
                (0..names.len())
                    .map(|i| series(names[i].clone(), &move |x| x.q[i]))
                    .collect(),
                false,
            ),
        ),
        (
            "qdot.svg",
            chart(
                "generalized velocities",
                "q̇ (rad/s or m/s)",
                (0..vnames.len())
                    .map(|i| series(vnames[i].clone(), &move |x| x.v[i]))
                    .collect(),
                false,
            ),
        ),
        (
            "energy.svg",
            chart(
                "energy (kinetic + potential)",
                "E (J)",
                vec![series("E".into(), &|x| x.energy)],
                false,
            ),
        ),
    ];
    if !r.row_labels.is_empty() {
        out.push((
            "lambda.svg",
            chart(
                "multipliers λ (B q̈ + c = u + Aᵀλ)",
                "λ (N or N·m)",
                (0..r.row_labels.len())
                    .map(|i| series(r.row_labels[i].clone(), &move |x| x.lambda[i]))
                    .collect(),
                false,
            ),
        ));
        out.push((
            "h.svg",
            chart(
                "constraint error |h|",
                "|h| (m or rad)",
                (0..r.row_labels.len())
                    .map(|i| series(r.row_labels[i].clone(), &move |x| x.h[i].abs().max(1e-18)))
                    .collect(),
                true,
            ),
        ));
    }
    out
}

/// Writes the CSV, the summary and the plots into `dir`; returns the files.
pub fn write_outputs(sc: &Scenario, r: &SimResult, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("--out {}", dir.display()))?;
    let mut files = Vec::new();
    let p = dir.join("trajectory.csv");
    crate::write_file(&p, &csv(sc, r))?;
    files.push(p);
    let p = dir.join("summary.json");
    crate::write_file(
        &p,
        &(serde_json::to_string_pretty(&summary_json(sc, r))? + "\n"),
    )?;
    files.push(p);
    for (name, svg) in plots(sc, r) {
        let p = dir.join(name);
        crate::write_file(&p, &svg)?;
        files.push(p);
    }
    Ok(files)
}

/// A few lines for the terminal.
pub fn summary_text(r: &SimResult) -> String {
    let s = &r.summary;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "  max |h| = {:.3e}, max |A q̇| = {:.3e}\n  energy {:.6} → {:.6} J (max |E − E0|/|E0| = {:.2e}; a drift only when no input does work)",
        s.max_h, s.max_a_qdot, s.energy_start, s.energy_end, s.energy_drift
    );
    let _ = writeln!(
        out,
        "  {} steps ({} rejected), {} samples, {:.1} ms of wall time",
        s.steps,
        s.rejected,
        r.samples.len(),
        s.wall_time * 1e3
    );
    out.push_str(&crate::artifacts::runs::limits_text(&r.limits));
    out.push_str(&task_limits_text(r));
    match &s.outcome {
        SimOutcome::Completed => {}
        SimOutcome::Diverged { t, reason } => {
            let _ = writeln!(
                out,
                "  STOPPED at t = {t:.4} s: {reason} (the trajectory up to there is written)"
            );
        }
        SimOutcome::StepLimit { t, steps } => {
            let _ = writeln!(
                out,
                "  STOPPED at t = {t:.4} s: the step limit of the run ({steps} rk45 steps, accepted + rejected) is spent; raise it with --max-steps (the trajectory up to there is written)"
            );
        }
    }
    out
}

/// The wall time a run may be estimated at without `--max-steps`, s.
pub const TIME_BUDGET: f64 = 60.0;

/// Bounds the work of `sc`'s simulation before it starts, unless its step limit was given
/// (`--max-steps`, `[simulation] max_steps`): the cost of a step is measured on the first
/// steps; a fixed-step run estimated at more than [`TIME_BUDGET`] is refused, naming the
/// estimate and the options, and rk45 gets a step limit worth [`TIME_BUDGET`].
pub fn bound_run_time(sc: &mut Scenario) -> anyhow::Result<()> {
    if sc.simulation.max_steps.is_some() {
        return Ok(());
    }
    let estimate = nullspace::io::run::estimate_run(sc)?;
    let per_step = estimate.seconds_per_step.max(1e-9);
    match estimate.seconds() {
        Some(total) if total > TIME_BUDGET => anyhow::bail!(
            "simulation: {:.3e} steps (duration / dt) at about {} per step (measured over the first {} steps) would take about {}, more than the {TIME_BUDGET} s a run may take without --max-steps: shorten --duration, raise --dt, use --integrator rk45, or pass --max-steps {:.0} to run it anyway",
            estimate.steps.unwrap_or(0.0),
            human_time(per_step),
            nullspace::sim::constrained::CALIBRATION_STEPS,
            human_time(total),
            estimate.steps.unwrap_or(0.0).ceil()
        ),
        Some(_) => {}
        None => {
            let budget = (TIME_BUDGET / per_step).clamp(1e3, sc.simulation.step_limit());
            sc.simulation.max_steps = Some(budget.floor());
        }
    }
    Ok(())
}

/// `27 µs`, `4.2 s`, `45 min`, `3.1 h`.
fn human_time(s: f64) -> String {
    if s < 1e-3 {
        format!("{:.0} µs", s * 1e6)
    } else if s < 1.0 {
        format!("{:.1} ms", s * 1e3)
    } else if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}
