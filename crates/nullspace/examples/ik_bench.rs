//! Success rate, iterations and median time of `redundancy::ik` on random reachable poses
//! (targets by FK from random q within the limits, solved from the middle of the limits with
//! up to 10 random restarts). Run: `cargo run --release -p nullspace --example ik_bench [N]`.
use nullspace::kinematics::{forward_kinematics, frame_placement, update_frame_placements};
use nullspace::redundancy::ik::{IkSettings, IkSolver, IkStatus};
use nullspace::rng::SplitMix64;
use nullspace::spatial::rpy_from_rotation;
use nullspace::tasks::{Stack, Task, TaskKind};
use nullspace::{Data, Model};

fn bench(name: &str, model: &Model, frame: &str, n: usize) -> nullspace::Result<()> {
    let f = model.frame_id(frame)?;
    let pose = Task::new("pose", TaskKind::Pose { frame: f }).with_target(vec![0.0; 6]);
    let stack = Stack::sequential(model, vec![pose])?;
    let settings = IkSettings {
        restarts: 10,
        seed: 1,
        ..IkSettings::default()
    };
    let mut ik = IkSolver::new(model, stack, settings, true)?;
    let (lo, hi) = ik.position_limits();
    let q0: Vec<f64> = lo.iter().zip(hi).map(|(a, b)| 0.5 * (a + b)).collect();
    let mut data = Data::new(model);
    let mut rng = SplitMix64::new(42);
    let (mut ok, mut iters, mut times, mut runs) = (0, Vec::new(), Vec::new(), 0);
    for _ in 0..n {
        let q = model.random_configuration(&mut rng);
        forward_kinematics(model, &mut data, &q)?;
        update_frame_placements(model, &mut data)?;
        let x = frame_placement(model, &data, f)?;
        let rpy = rpy_from_rotation(&x.rotation);
        let t = [
            x.translation.x,
            x.translation.y,
            x.translation.z,
            rpy[0],
            rpy[1],
            rpy[2],
        ];
        ik.set_target(0, &t)?;
        let r = ik.solve(&q0)?;
        if r.status == IkStatus::Converged {
            ok += 1;
        }
        iters.push(r.total_iterations);
        times.push(r.seconds);
        runs += r.runs;
    }
    iters.sort_unstable();
    times.sort_by(f64::total_cmp);
    println!(
        "{name}: {ok}/{n} converged ({:.1} %), median iterations {} (all runs), mean runs {:.2}, median time {:.3} ms, p90 {:.3} ms",
        100.0 * ok as f64 / n as f64,
        iters[n / 2],
        runs as f64 / n as f64,
        1e3 * times[n / 2],
        1e3 * times[n * 9 / 10]
    );
    Ok(())
}

fn main() -> nullspace::Result<()> {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200);
    let panda = nullspace::builtin::description("panda")?
        .description
        .lock("panda_finger_joint1", 0.0)
        .build()?;
    bench(
        "panda (fingers locked), pose of panda_hand",
        &panda,
        "panda_hand",
        n,
    )?;
    let ur5 = nullspace::builtin::load("ur5")?;
    bench("ur5, pose of tool0", &ur5, "tool0", n)?;
    Ok(())
}
