//! `nullspace ik MODEL --frame F --target x,y,z[,roll,pitch,yaw]` and `nullspace ik SCENARIO`:
//! position-level IK that returns q* inside the joint limits ([`nullspace::redundancy::ik`]).
//! A SCENARIO (a file with `format = "nullspace-scenario"`, or `builtin:ex1`) is solved for its
//! whole stack, every task at its target at `--at T` (default the end of its `[clik]` run;
//! [`nullspace::io::run::ik_stack`]) from its initial q. Exit code 0 when
//! converged, 3 when not reachable or stalled, 2 for bad input.

use crate::model_args::{ModelArgs, check_length};
use crate::scenario_args::{ScenarioArgs, parse_list, parse_list_with};
use crate::{Failure, Outcome, emit};
use anyhow::anyhow;
use nullspace::redundancy::ik::{IkReport, IkSettings, IkSolver, IkStatus, TaskResidual};
use nullspace::tasks::{Stack, Task, TaskKind};
use nullspace::{FrameId, Model};
use serde_json::json;
use std::io::Write;
use std::process::ExitCode;

/// Arguments of `ik`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
    nullspace ik builtin:ex1 --at 1\n  \
    nullspace ik builtin:ex1 --restarts 5 --json\n  \
    nullspace ik builtin:ur5 --frame tool0 --target 0.4,0.2,0.3 --json\n  \
    nullspace ik builtin:ur5 --frame tool0 --target 0.4,0.2,0.3,3.14,0,0 --restarts 5 --seed 1\n  \
    nullspace ik builtin:panda --lock panda_finger_joint1 --frame panda_hand --target 0.5,0,0.5")]
pub struct Args {
    /// MODEL (a URDF or nullspace TOML model, builtin:NAME) with --frame and --target, or a
    /// SCENARIO (a scenario file, builtin:ex1) whose whole stack is solved.
    #[command(flatten)]
    model: ModelArgs,
    /// The frame to place (MODEL form).
    #[arg(long, value_name = "F")]
    frame: Option<String>,
    /// Target position x,y,z (m, world), or pose x,y,z,roll,pitch,yaw (rad, as in URDF:
    /// R = Rz(yaw) Ry(pitch) Rx(roll)).
    /// (MODEL form.)
    #[arg(long, value_name = "X,Y,Z[,R,P,Y]", allow_hyphen_values = true)]
    target: Option<String>,
    /// SCENARIO form: the time of the targets, s (default the scenario's `[clik] duration`):
    /// a target `target(t)` is taken at T, a task with only a velocity at `x(q0) + ∫₀ᵀ ẋ_d`.
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    at: Option<f64>,
    /// Initial configuration, one value per coordinate (default: a scenario's initial q, or
    /// for a MODEL the middle of the limits, 0 for unlimited joints).
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    q0: Option<String>,
    /// Residual tolerance, m and rad.
    #[arg(long, default_value_t = 1e-6)]
    tolerance: f64,
    /// Iterations per run (at most 100000).
    #[arg(long, default_value_t = 500)]
    max_iterations: usize,
    /// Random restarts within the limits after the first run (at most 10000).
    #[arg(long, default_value_t = 0)]
    restarts: usize,
    /// Seed of the restarts.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Ignore the model's joint position and velocity limits.
    #[arg(long)]
    no_limits: bool,
    /// JSON output.
    #[arg(long)]
    json: bool,
}

/// Whether `spec` names a scenario: a built-in scenario, or a file that declares
/// `format = "nullspace-scenario"`.
fn is_scenario(spec: &str) -> bool {
    match spec.strip_prefix("builtin:") {
        Some(name) => nullspace::builtin::scenario_text(name).is_ok(),
        None => std::fs::read_to_string(spec).is_ok_and(|t| {
            t.lines().any(|l| {
                let l = l.trim_start();
                l.starts_with("format") && l.contains(nullspace::io::scenario::FORMAT)
            })
        }),
    }
}

/// The initial q of a MODEL's IK: `--q0`, or the middle of each joint's finite limits (0
/// where a limit is infinite).
fn initial_q(args: &Args, model: &Model, ik: &IkSolver) -> Result<Vec<f64>, Failure> {
    Ok(match &args.q0 {
        Some(text) => {
            let q = parse_list("--q0", text).map_err(Failure::input)?;
            check_length("--q0", &q, model).map_err(Failure::input)?;
            q
        }
        None => ik.default_start(),
    })
}

/// The frame's reached pose at q: position and roll, pitch, yaw.
fn reached_pose(model: &Model, q: &[f64], frame: FrameId) -> Result<[f64; 6], Failure> {
    let mut data = nullspace::Data::new(model);
    nullspace::kinematics::forward_kinematics(model, &mut data, q)?;
    nullspace::kinematics::update_frame_placements(model, &mut data)?;
    let x = nullspace::kinematics::frame_placement(model, &data, frame)?;
    let rpy = nullspace::spatial::rpy_from_rotation(&x.rotation);
    Ok([
        x.translation.x,
        x.translation.y,
        x.translation.z,
        rpy[0],
        rpy[1],
        rpy[2],
    ])
}

pub fn run(args: Args) -> Outcome {
    if is_scenario(&args.model.model) {
        return run_scenario(args);
    }
    if args.at.is_some() {
        return Err(Failure::input(anyhow!(
            "--at: only for a SCENARIO ({} is a model)",
            args.model.model
        )));
    }
    let model = args.model.load().map_err(Failure::input)?;
    let (Some(frame_name), Some(target_text)) = (args.frame.clone(), args.target.clone()) else {
        return Err(Failure::input(anyhow!(
            "{}: a MODEL needs --frame F and --target x,y,z[,roll,pitch,yaw] (or give a SCENARIO \
             file, format = \"nullspace-scenario\", to solve its stack)",
            args.model.model
        )));
    };
    let frame = model
        .frame_id(&frame_name)
        .map_err(|e| Failure::input(anyhow!(e).context("--frame")))?;
    let target = parse_list("--target", &target_text).map_err(Failure::input)?;
    let kind = match target.len() {
        3 => TaskKind::Position {
            frame,
            point: nalgebra::Vector3::zeros(),
            components: vec![0, 1, 2],
        },
        6 => TaskKind::Pose { frame },
        n => {
            return Err(Failure::input(anyhow!(
                "--target: expected 3 values (x,y,z) or 6 (x,y,z,roll,pitch,yaw), got {n}"
            )));
        }
    };
    let settings = settings(&args);
    let task = Task::new(frame_name.clone(), kind).with_target(target.clone());
    let stack = Stack::sequential(&model, vec![task])?;
    let mut ik = IkSolver::new(&model, stack, settings, !args.no_limits)?;
    let q0 = initial_q(&args, &model, &ik)?;
    let report = ik.solve(&q0)?;
    let names = model.coordinate_names();
    let velocities = model.velocity_names(); // at_limit is per velocity
    let limited = limited_names(&ik, &velocities);
    let reached = reached_pose(&model, ik.q(), frame)?;
    let reached = &reached[..target.len()];
    let residual = ik.residuals().first().copied().unwrap_or_default();
    let reason = report.reason(&limited);
    let text = if args.json {
        let v = json!({
            "status": report.status.as_str(),
            "reason": reason,
            "q": ik.q(),
            "coordinates": names,
            "reached": reached,
            "residual": {"position": residual.position, "orientation": residual.orientation},
            "at_limit": limited,
            "singular": report.singular,
            "iterations": report.iterations,
            "total_iterations": report.total_iterations,
            "runs": report.runs,
            "best_run": report.best_run,
            "seconds": report.seconds,
            "limits": !args.no_limits,
        });
        serde_json::to_string_pretty(&v).map_err(Failure::output)? + "\n"
    } else {
        let mut t = String::new();
        let status = match report.status {
            IkStatus::Converged => "converged".to_string(),
            s => format!("NOT CONVERGED: {} ({reason})", s.as_str()),
        };
        t += &format!("{status}\n");
        for (name, q) in names.iter().zip(ik.q()) {
            t += &format!("  {name:<24} {q:>12.6}\n");
        }
        let point: Vec<String> = reached.iter().map(|v| format!("{v:.6}")).collect();
        t += &format!("{frame_name} reached: {}\n", point.join(","));
        t += &format!("residual: position {:.3e} m", residual.position);
        if target.len() == 6 {
            t += &format!(", orientation {:.3e} rad", residual.orientation);
        }
        t += "\n";
        t += &iterations_line(&report, args.no_limits);
        t
    };
    std::io::stdout()
        .write_all(text.as_bytes())
        .map_err(Failure::output)?;
    Ok(if report.status == IkStatus::Converged {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

fn settings(args: &Args) -> IkSettings {
    IkSettings {
        tolerance: args.tolerance,
        max_iterations: args.max_iterations,
        restarts: args.restarts,
        seed: args.seed,
        ..IkSettings::default()
    }
}

/// Names of the coordinates held at a position limit that the step wanted to cross.
fn limited_names<'a>(ik: &IkSolver, names: &'a [String]) -> Vec<&'a str> {
    (0..names.len())
        .filter(|&j| ik.at_limit().get(j).copied().unwrap_or(false))
        .filter_map(|j| names.get(j).map(String::as_str))
        .collect()
}

/// `ik SCENARIO`: the scenario's whole stack, every task at its target at `--at T`.
fn run_scenario(args: Args) -> Outcome {
    if args.frame.is_some() || args.target.is_some() {
        return Err(Failure::input(anyhow!(
            "--frame/--target are for the MODEL form; {} is a scenario: its [[tasks]] and their \
             targets are solved (edit them, or --param)",
            args.model.model
        )));
    }
    let sa = ScenarioArgs {
        scenario: args.model.model.clone(),
        param: args.model.param.clone(),
        options: args.model.options.clone(),
    };
    let sc = sa.load().map_err(Failure::input)?;
    let t = args.at.unwrap_or(sc.duration);
    sc.stack()
        .map_err(|e| Failure::input(anyhow!(e).context(format!("scenario {}", sa.scenario))))?;
    let (stack, targets) = nullspace::io::run::ik_stack(&sc, t)
        .map_err(|e| Failure::input(anyhow!(e).context(format!("--at {t}"))))?;
    let model = &sc.model;
    let mut ik = IkSolver::new(model, stack.clone(), settings(&args), !args.no_limits)
        .map_err(|e| Failure::input(anyhow!(e).context(format!("scenario {}", sa.scenario))))?;
    let q0 = match &args.q0 {
        Some(text) => {
            let q = parse_list_with("--q0", text, &sc.parameters).map_err(Failure::input)?;
            check_length("--q0", &q, model).map_err(Failure::input)?;
            q
        }
        None => sc.initial_q.clone(),
    };
    let report = ik.solve(&q0)?;
    let names = model.coordinate_names();
    let velocities = model.velocity_names(); // at_limit is per velocity
    let limited = limited_names(&ik, &velocities);
    let reason = report.reason(&limited);
    let tol = args.tolerance;
    let mut rows = Vec::new();
    for (k, level) in stack.levels().iter().enumerate() {
        for &i in level {
            let (Some(task), Some(r)) = (stack.tasks().get(i), ik.residuals().get(i)) else {
                continue;
            };
            let met = r.position <= tol && r.orientation <= tol;
            rows.push((k + 1, task, r, met, targets.get(i)));
        }
    }
    let text = if args.json {
        let tasks: Vec<_> = rows
            .iter()
            .map(|(level, task, r, met, target)| {
                json!({
                    "name": task.name,
                    "level": level,
                    "target": target,
                    "residual": {"position": r.position, "orientation": r.orientation},
                    "met": met,
                })
            })
            .collect();
        let v = json!({
            "scenario": sa.scenario,
            "status": report.status.as_str(),
            "reason": reason,
            "at": t,
            "q": ik.q(),
            "coordinates": names,
            "tasks": tasks,
            "at_limit": limited,
            "singular": report.singular,
            "iterations": report.iterations,
            "total_iterations": report.total_iterations,
            "runs": report.runs,
            "best_run": report.best_run,
            "seconds": report.seconds,
            "limits": !args.no_limits,
        });
        serde_json::to_string_pretty(&v).map_err(Failure::output)? + "\n"
    } else {
        let head = format!(
            "\nscenario {}: {} tasks in {} levels, targets at t = {t} s\n",
            sc.file.name,
            stack.tasks().len(),
            stack.levels().len()
        );
        let coords: Vec<(&String, f64)> = names.iter().zip(ik.q().iter().copied()).collect();
        scenario_text(
            &report,
            &reason,
            &head,
            &coords,
            &rows,
            &limited,
            args.no_limits,
        )
    };
    emit(&text)?;
    Ok(if report.status == IkStatus::Converged {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

/// One row of the scenario report: level (1-based), task, residual, met, target.
type Row<'a> = (
    usize,
    &'a Task,
    &'a TaskResidual,
    bool,
    Option<&'a Vec<f64>>,
);

/// The text report of `ik SCENARIO`.
fn scenario_text(
    report: &IkReport,
    reason: &str,
    head: &str,
    coords: &[(&String, f64)],
    rows: &[Row],
    limited: &[&str],
    no_limits: bool,
) -> String {
    let mut s = match report.status {
        IkStatus::Converged => "converged (level 1 within the tolerance)".to_string(),
        st => format!("NOT CONVERGED: {} ({reason})", st.as_str()),
    };
    s += head;
    for (name, q) in coords {
        s += &format!("  {name:<24} {q:>12.6}\n");
    }
    s += "task                     level  residual (m or task unit; rad)\n";
    for &(level, task, r, met, _) in rows {
        let note = match (met, level) {
            (true, _) => "met".to_string(),
            (false, 1) => "NOT met".to_string(),
            (false, _) => format!("not met: the best within levels 1..{}", level - 1),
        };
        let o = if r.orientation > 0.0 {
            format!(", orientation {:.3e}", r.orientation)
        } else {
            String::new()
        };
        s += &format!(
            "  {:<22} {level:>5}  {:.3e}{o}  {note}\n",
            task.name, r.position
        );
    }
    if !limited.is_empty() {
        s += &format!("at a position limit: {}\n", limited.join(", "));
    }
    s += &iterations_line(report, no_limits);
    s
}

fn iterations_line(report: &IkReport, no_limits: bool) -> String {
    format!(
        "iterations {} (run {} of {}, {} in all), time {:.3} ms{}\n",
        report.iterations,
        report.best_run + 1,
        report.runs,
        report.total_iterations,
        1e3 * report.seconds,
        if no_limits { ", limits ignored" } else { "" }
    )
}
