//! Success rate, iterations and median time of `redundancy::ik` on random reachable poses
//! (targets by FK of q uniform within the limits, seeds drawn the same way:
//! `redundancy::problems::random_pose_problems`, with up to 10 random restarts).
//! `nullspace bench --suite ik` measures the same and writes the poses for other libraries.
//! Run: `cargo run --release -p nullspace --example ik_bench [N]`.
use nullspace::Model;
use nullspace::redundancy::ik::{IkSettings, IkSolver, IkStatus};
use nullspace::redundancy::problems::random_pose_problems;
use nullspace::tasks::{Stack, Task, TaskKind};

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
    let (mut ok, mut iters, mut times, mut runs) = (0, Vec::new(), Vec::new(), 0);
    for p in random_pose_problems(model, frame, n, 42)? {
        ik.set_target(0, &p.target)?;
        let r = ik.solve(&p.q0)?;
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
        .unwrap_or(200)
        .max(1);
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
    let xarm = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/ik/xarm7.urdf");
    let xarm7 = nullspace::io::load_description(xarm)?.build()?;
    bench(
        "xarm7 (example-robot-data), pose of link_eef",
        &xarm7,
        "link_eef",
        n,
    )
}
