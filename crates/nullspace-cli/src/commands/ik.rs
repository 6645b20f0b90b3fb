//! `nullspace ik MODEL --frame F --target x,y,z[,roll,pitch,yaw]`: position-level IK that
//! returns q* inside the joint limits ([`nullspace::redundancy::ik`]). Exit code 0 when
//! converged, 3 when not reachable or stalled, 2 for bad input.

use crate::model_args::{ModelArgs, check_length};
use crate::scenario_args::parse_list;
use crate::{Failure, Outcome};
use anyhow::anyhow;
use nullspace::redundancy::ik::{IkSettings, IkSolver, IkStatus};
use nullspace::tasks::{Stack, Task, TaskKind};
use serde_json::json;
use std::io::Write;
use std::process::ExitCode;

/// Arguments of `ik`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
    nullspace ik builtin:ur5 --frame tool0 --target 0.4,0.2,0.3 --json\n  \
    nullspace ik builtin:ur5 --frame tool0 --target 0.4,0.2,0.3,3.14,0,0 --restarts 5 --seed 1\n  \
    nullspace ik builtin:panda --lock panda_finger_joint1 --frame panda_hand --target 0.5,0,0.5")]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// The frame to place.
    #[arg(long, value_name = "F")]
    frame: String,
    /// Target position x,y,z (m, world), or pose x,y,z,roll,pitch,yaw (rad, as in URDF:
    /// R = Rz(yaw) Ry(pitch) Rx(roll)).
    #[arg(long, value_name = "X,Y,Z[,R,P,Y]", allow_hyphen_values = true)]
    target: String,
    /// Initial configuration, one value per coordinate (default: the middle of the limits,
    /// 0 for unlimited joints).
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

pub fn run(args: Args) -> Outcome {
    let model = args.model.load().map_err(Failure::input)?;
    let frame = model
        .frame_id(&args.frame)
        .map_err(|e| Failure::input(anyhow!(e).context("--frame")))?;
    let target = parse_list("--target", &args.target).map_err(Failure::input)?;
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
    let settings = IkSettings {
        tolerance: args.tolerance,
        max_iterations: args.max_iterations,
        restarts: args.restarts,
        seed: args.seed,
        ..IkSettings::default()
    };
    let task = Task::new(args.frame.clone(), kind).with_target(target.clone());
    let stack = Stack::sequential(&model, vec![task])?;
    let mut ik = IkSolver::new(&model, stack, settings, !args.no_limits)?;
    let q0 = match &args.q0 {
        Some(text) => {
            let q = parse_list("--q0", text).map_err(Failure::input)?;
            check_length("--q0", &q, &model).map_err(Failure::input)?;
            q
        }
        None => {
            let (lo, hi) = ik.position_limits();
            lo.iter()
                .zip(hi)
                .map(|(a, b)| {
                    if a.is_finite() && b.is_finite() {
                        0.5 * (a + b)
                    } else {
                        0.0
                    }
                })
                .collect()
        }
    };
    let report = ik.solve(&q0)?;
    let names = model.coordinate_names();
    let limited: Vec<&str> = (0..model.nq())
        .filter(|&j| ik.at_limit().get(j).copied().unwrap_or(false))
        .filter_map(|j| names.get(j).map(String::as_str))
        .collect();
    let mut data = nullspace::Data::new(&model);
    nullspace::kinematics::forward_kinematics(&model, &mut data, ik.q())?;
    nullspace::kinematics::update_frame_placements(&model, &mut data)?;
    let x = nullspace::kinematics::frame_placement(&model, &data, frame)?;
    let rpy = nullspace::spatial::rpy_from_rotation(&x.rotation);
    let reached = [
        x.translation.x,
        x.translation.y,
        x.translation.z,
        rpy[0],
        rpy[1],
        rpy[2],
    ];
    let reached = &reached[..target.len()];
    let residual = ik.residuals().first().copied().unwrap_or_default();
    let reason = match report.status {
        IkStatus::Converged => String::new(),
        IkStatus::NotReachable if !limited.is_empty() => {
            format!("stopped by the position limits of {}", limited.join(", "))
        }
        IkStatus::NotReachable if report.singular => "stopped in a singular direction".into(),
        IkStatus::NotReachable => "no step reduces the error: the closest point reached".into(),
        IkStatus::Stalled => format!("{} iterations without converging", report.iterations),
    };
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
        t += &format!("{} reached: {}\n", args.frame, point.join(","));
        t += &format!("residual: position {:.3e} m", residual.position);
        if target.len() == 6 {
            t += &format!(", orientation {:.3e} rad", residual.orientation);
        }
        t += &format!(
            "\niterations {} (run {} of {}, {} in all), time {:.3} ms{}\n",
            report.iterations,
            report.best_run + 1,
            report.runs,
            report.total_iterations,
            1e3 * report.seconds,
            if args.no_limits {
                ", limits ignored"
            } else {
                ""
            }
        );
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
