//! `nullspace bench MODEL`: the kinematics and dynamics kernels timed the way the Pinocchio harness
//! (`shared/bench/pinocchio`) times them, so that the two print comparable lines:
//!
//! `<model> <dof> <algorithm> <median_ns>`
//!
//! Method (the harness's): `--samples` random configurations (seeded) are cycled; every case
//! is calibrated to a batch of about `--batch-ms`; then batch b of every case runs before
//! batch b+1 of any case (interleaved, so that a slow phase of a shared machine spoils a
//! batch of every case rather than every batch of one), and the median over `--batches`
//! batches of (batch time / calls) is printed. Lines starting with `#` are comments.
//!
//! The kernels and what one call of each does are listed once, in [`kernels::KERNELS`] (the
//! order of the lines; printed by `bench --help`).
//!
//! The dynamics lines draw, per sample, v and a uniformly in [−1, 1] and τ in [−10, 10], as
//! the harness does.

mod control;
mod kernels;
mod lanes;
mod suites;

use crate::model_args::{ModelArgs, ModelOptionArgs};
use crate::render::format::{WIDTH, fit};
use crate::{Failure, Outcome, emit};
use anyhow::anyhow;
use nalgebra::Matrix6xX;
use nullspace::constrained::ConstrainedSolver;
use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
use nullspace::dynamics;
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::redundancy::{PrioritySettings, PrioritySolver};
use nullspace::rng::SplitMix64;
use nullspace::{Data, FrameId, Model};
use std::hint::black_box;
use std::time::Instant;

/// The examples of `bench --help`.
const EXAMPLES: &str = "Examples:\n  nullspace bench builtin:ur5 --frame tool0\n  nullspace bench builtin:planar3r --only fk,rnea --json\n  nullspace bench --suite sns --json\n  nullspace bench --suite ik --restarts 2 --write-problems poses.jsonl\n  nullspace bench --suite control";

/// Arguments of `bench`.
#[derive(clap::Args)]
#[command(after_help = EXAMPLES, after_long_help = kernels::long_help(EXAMPLES))]
pub struct Args {
    /// A URDF file, a nullspace TOML file, or builtin:NAME (required by the kinematics suite;
    /// the ik suite defaults to builtin:panda and builtin:ur5; the sns suite takes none).
    #[arg(value_name = "MODEL")]
    pub(crate) model: Option<String>,
    /// Set a model parameter (see `nullspace info`). Repeat for several.
    #[arg(long, value_name = "NAME=VALUE", allow_hyphen_values = true)]
    param: Vec<String>,
    #[command(flatten)]
    options: ModelOptionArgs,
    /// The root joint: fixed (the default), free-flyer or planar (as `nullspace info --root`).
    #[arg(long, value_name = "fixed|free-flyer|planar")]
    root: Option<String>,
    /// What to time: `kinematics` (the kernels below, the default), `sns` (SNS steps on
    /// random 7-joint stacks; see `bench_suites`), `ik` (IK on random reachable poses) or
    /// `control` (the panda's control step and its breakdown; no MODEL).
    #[arg(
        long,
        default_value = "kinematics",
        value_name = "kinematics|sns|ik|control"
    )]
    pub(crate) suite: String,
    /// ik suite: write every pose, seed and our result as JSON Lines to this file (the
    /// input of scripts/python-ik-baseline.py).
    #[arg(long, value_name = "FILE")]
    pub(crate) write_problems: Option<std::path::PathBuf>,
    /// ik suite: random restarts after the first run from the seed (with 100 iterations per
    /// run: 31 searches of at most 100 iterations, against the Robotics Toolbox's ik_LM at
    /// up to 100 searches of 30).
    #[arg(long, default_value_t = 30)]
    pub(crate) restarts: usize,
    /// ik suite: iterations per run (the first and each restart).
    #[arg(long, default_value_t = 100)]
    pub(crate) max_iterations: usize,
    /// The frame of `frame_jacobian` (default: the last frame of the model).
    #[arg(long)]
    pub(crate) frame: Option<String>,
    /// Name printed in the first column (default: the file stem or built-in name).
    #[arg(long)]
    pub(crate) name: Option<String>,
    /// Random configurations cycled through.
    #[arg(long, default_value_t = 1000)]
    pub(crate) samples: usize,
    /// Batches per algorithm (the median is printed).
    #[arg(long, default_value_t = 11)]
    pub(crate) batches: usize,
    /// Target wall time of one batch, ms.
    #[arg(long, default_value_t = 50.0)]
    pub(crate) batch_ms: f64,
    /// Only these algorithms (comma-separated; the kernels are listed under `--help`).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Seed of the random configurations.
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Print JSON (the settings, the build, and per algorithm the median, min and max ns)
    /// instead of the harness's lines.
    #[arg(long)]
    pub(crate) json: bool,
    /// Time nothing: make exactly N calls of each selected kernel (cycling the samples) and
    /// exit, for instruction counts under `valgrind --tool=callgrind` (run with N and 2N and
    /// take the difference: the set-up cancels; `scripts/callgrind-compare.sh` does).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub(crate) calls: Option<u64>,
}

pub(crate) struct Case<'a> {
    pub(crate) name: &'static str,
    pub(crate) run: Box<dyn FnMut(u64) -> f64 + 'a>,
    pub(crate) calls: u64,
    pub(crate) per_call_ns: Vec<f64>,
}

fn case<'a, F: FnMut(&[f64]) + 'a>(name: &'static str, qs: &'a [Vec<f64>], mut f: F) -> Case<'a> {
    let run = move |n: u64| {
        let mut k = 0;
        let t0 = Instant::now();
        for _ in 0..n {
            f(black_box(&qs[k]));
            k += 1;
            if k == qs.len() {
                k = 0;
            }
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

impl Args {
    /// The MODEL with its options (`spec` in place of the positional one when given).
    pub(crate) fn model_args(&self, spec: Option<&str>) -> Result<ModelArgs, Failure> {
        let model = spec
            .map(str::to_string)
            .or_else(|| self.model.clone())
            .ok_or_else(|| {
                Failure::input(anyhow!(
                    "bench --suite {}: a MODEL is needed (e.g. builtin:ur5)",
                    self.suite
                ))
            })?;
        Ok(ModelArgs {
            model,
            param: self.param.clone(),
            options: self.options.clone(),
            root: self.root.clone(),
        })
    }
}

pub fn run(args: Args) -> Outcome {
    if args.samples == 0 || args.batches == 0 || !(args.batch_ms > 0.0 && args.batch_ms.is_finite())
    {
        return Err(Failure::input(anyhow!(
            "--samples and --batches must be positive, --batch-ms a positive number"
        )));
    }
    match args.suite.as_str() {
        "kinematics" => {}
        "sns" => return suites::sns(&args),
        "ik" => return suites::ik(&args),
        "control" => return control::control(&args),
        other => {
            return Err(Failure::input(anyhow!(
                "--suite '{other}': expected kinematics, sns, ik or control"
            )));
        }
    }
    let model_args = args.model_args(None)?;
    let model = model_args.load().map_err(Failure::input)?;
    if let Some(bad) = args.only.iter().find(|a| kernels::position(a).is_none()) {
        return Err(Failure::input(anyhow!(
            "--only: unknown algorithm '{bad}' (known: {})",
            kernels::names()
        )));
    }
    let frame = match &args.frame {
        Some(name) => model.frame_id(name)?,
        None => FrameId(model.frames().len() - 1),
    };
    let mut rng = SplitMix64::new(args.seed);
    let qs: Vec<Vec<f64>> = (0..args.samples)
        .map(|_| model.random_configuration(&mut rng))
        .collect();
    // states for the dynamics lines: [q, v, a, τ] concatenated
    let nv = model.nv();
    let states: Vec<Vec<f64>> = qs
        .iter()
        .map(|q| {
            let mut x = q.clone();
            x.extend((0..2 * nv).map(|_| rng.uniform(-1.0, 1.0)));
            x.extend((0..nv).map(|_| rng.uniform(-10.0, 10.0)));
            x
        })
        .collect();
    let selected = |a: &str| args.only.is_empty() || args.only.iter().any(|o| o == a);

    let m: &Model = &model;
    let problems = priority_problems(m, frame, &qs, &mut rng)?;
    let mut cases: Vec<Case> = Vec::new();
    kinematics_cases(m, frame, &qs, &selected, &mut cases);
    dynamics_cases(m, &states, &selected, &mut cases);
    lanes::lanes_cases(m, &states, &selected, &mut cases);
    constrained_case(m, frame, &states, &selected, &mut cases)?;
    priority_cases(m, &qs, &problems, &selected, &mut cases)?;
    // the order printed is the list's (a case missing from it would come last)
    cases.sort_by_key(|c| kernels::position(c.name).unwrap_or(usize::MAX));
    if let Some(n) = args.calls {
        return fixed_calls(&mut cases, n);
    }

    measure(&mut cases, args.samples, args.batches, args.batch_ms);
    report(&args, &model_args, m, frame, &mut cases)
}

/// The kinematics lines: `fk`, `fk_frames`, `jacobians`, `frame_jacobian`.
fn kinematics_cases<'a>(
    m: &'a Model,
    frame: FrameId,
    qs: &'a [Vec<f64>],
    selected: &dyn Fn(&str) -> bool,
    cases: &mut Vec<Case<'a>>,
) {
    if selected("fk") {
        let mut d = Data::new(m);
        cases.push(case("fk", qs, move |q| {
            let _ = kinematics::forward_kinematics(m, &mut d, q);
            black_box(&d);
        }));
    }
    if selected("fk_frames") {
        let mut d = Data::new(m);
        cases.push(case("fk_frames", qs, move |q| {
            let _ = kinematics::forward_kinematics(m, &mut d, q);
            let _ = kinematics::update_frame_placements(m, &mut d);
            black_box(&d);
        }));
    }
    if selected("jacobians") {
        let mut d = Data::new(m);
        cases.push(case("jacobians", qs, move |q| {
            let _ = kinematics::compute_joint_jacobians(m, &mut d, q);
            black_box(&d);
        }));
    }
    if selected("frame_jacobian") {
        let mut d = Data::new(m);
        let mut j = Matrix6xX::zeros(m.nv());
        cases.push(case("frame_jacobian", qs, move |q| {
            let _ = kinematics::compute_joint_jacobians(m, &mut d, q);
            let _ = kinematics::frame_jacobian(
                m,
                &mut d,
                frame,
                ReferenceFrame::LocalWorldAligned,
                &mut j,
            );
            black_box(&j);
        }));
    }
}

/// The `constrained_fd_full` line (any root: fixed, free-flyer, planar).
fn constrained_case<'a>(
    m: &'a Model,
    frame: FrameId,
    states: &'a [Vec<f64>],
    selected: &dyn Fn(&str) -> bool,
    cases: &mut Vec<Case<'a>>,
) -> Result<(), Failure> {
    if selected("constrained_fd_full") {
        // the frame's 3-D position held: q̈ and λ from (q, q̇, τ) in the one call
        // (ConstrainedSolver::forward_dynamics: A, Ȧq̇ and the solve by the articulated-body path)
        let held = Constraint::new(
            "held",
            ConstraintKind::PointAtPosition {
                frame: m.frames()[frame.0].name.clone(),
                point: nalgebra::Vector3::zeros(),
                position: nalgebra::Vector3::zeros(),
            },
        );
        let mut set = ConstraintSet::new(m, vec![held])?;
        let mut solver = ConstrainedSolver::for_model(m, set.dim());
        let mut d = Data::new(m);
        // [q (nq), v, a, τ (nv each)]: nq = nv + 1 on a free-flyer
        let (nq, n) = (m.nq(), m.nv());
        let mut step = move |x: &[f64]| -> nullspace::Result<()> {
            let (q, v, tau) = (&x[..nq], &x[nq..nq + n], &x[nq + 2 * n..nq + 3 * n]);
            black_box(solver.forward_dynamics(m, &mut d, &mut set, q, v, tau)?);
            black_box(solver.qdd());
            Ok(())
        };
        // a state the solve refuses would time an early return: say so instead
        if let Some(x) = states.first() {
            step(x).map_err(|e| {
                Failure::input(anyhow!("constrained_fd_full on the first state: {e}"))
            })?;
        }
        cases.push(case("constrained_fd_full", states, move |x| {
            let _ = step(x);
        }));
    }

    Ok(())
}

/// The task-priority lines, `priority_2task` and `priority_3task`.
fn priority_cases<'a>(
    m: &'a Model,
    qs: &'a [Vec<f64>],
    problems: &'a [Problem],
    selected: &dyn Fn(&str) -> bool,
    cases: &mut Vec<Case<'a>>,
) -> Result<(), Failure> {
    for (name, levels) in [("priority_2task", 2usize), ("priority_3task", 3)] {
        if !selected(name) {
            continue;
        }
        let dims = &[3, 1, m.nv()][..levels];
        let mut solver = PrioritySolver::new(m.nv(), dims, PrioritySettings::default())?;
        let mut qd = vec![0.0; m.nv()];
        let mut k = 0;
        let probs = problems;
        cases.push(case(name, qs, move |_| {
            let p = &probs[k];
            k = if k + 1 == probs.len() { 0 } else { k + 1 };
            for (l, (j, v)) in p.iter().take(levels).enumerate() {
                if let Ok((jj, bb)) = solver.level_mut(l) {
                    jj.copy_from_slice(j);
                    bb.copy_from_slice(v);
                }
            }
            let _ = solver.solve(&mut qd);
            black_box(&qd);
        }));
    }

    Ok(())
}

/// Prints the measured cases: the harness's lines (with `#` comments) or JSON.
fn report(
    args: &Args,
    model_args: &ModelArgs,
    model: &Model,
    frame: FrameId,
    cases: &mut [Case],
) -> Outcome {
    let name = args.name.clone().unwrap_or_else(|| model_args.short_name());
    let mut out = String::new();
    out.push_str(&format!(
        "# model {name}: {} (nq {}, {} joints, {} frames), frame_jacobian frame '{}', {} samples, {} batches of ~{} ms\n",
        model_args.model,
        model.nq(),
        model.n_joints(),
        model.frames().len(),
        model.frames()[frame.0].name,
        args.samples,
        args.batches,
        args.batch_ms
    ));
    out.push_str(&format!(
        "# build: nullspace {}, {}\n",
        env!("CARGO_PKG_VERSION"),
        build_flags()
    ));
    let mut results = Vec::new();
    for c in cases.iter_mut() {
        let (median, p) = sorted_median(&mut c.per_call_ns);
        results.push(serde_json::json!({
            "algorithm": c.name,
            "median_ns": median,
            "min_ns": p[0],
            "max_ns": p[p.len() - 1],
            "calls_per_batch": c.calls,
        }));
        out.push_str(&format!("{name} {} {} {median:.1}\n", model.nv(), c.name));
        out.push_str(&format!(
            "#   {}: min {:.1} max {:.1} ns, {} calls/batch\n",
            c.name,
            p[0],
            p[p.len() - 1],
            c.calls
        ));
    }
    if args.json {
        let v = serde_json::json!({
            "model": name,
            "source": model_args.model,
            "dof": model.nv(),
            "frame_jacobian_frame": model.frames()[frame.0].name,
            "samples": args.samples,
            "batches": args.batches,
            "batch_ms": args.batch_ms,
            "nullspace_version": env!("CARGO_PKG_VERSION"),
            "build": build_flags(),
            "results": results,
        });
        let text = serde_json::to_string_pretty(&v).map_err(Failure::output)?;
        return emit(&(text + "\n"));
    }
    // the comments fit the terminal; a result line stays whole, for the scripts that read it
    let text: String = out
        .split_inclusive('\n')
        .map(|l| {
            if l.starts_with('#') {
                fit(l, WIDTH)
            } else {
                l.to_string()
            }
        })
        .collect();
    emit(&text)
}

/// `--calls N`: exactly `n` calls of each case, nothing timed; one comment line says what ran.
fn fixed_calls(cases: &mut [Case], n: u64) -> Outcome {
    let mut names = Vec::with_capacity(cases.len());
    for c in cases.iter_mut() {
        black_box((c.run)(n));
        names.push(c.name);
    }
    emit(&format!(
        "# --calls {n}: {n} calls of each of {}\n",
        names.join(", ")
    ))
}

/// Calibrates every case to a batch of about `batch_ms` (at least `samples` calls and 20 ms
/// first), then runs `batches` interleaved batches, pushing each batch's ns per call.
pub(crate) fn measure(cases: &mut [Case], samples: usize, batches: usize, batch_ms: f64) {
    let target = batch_ms * 1e-3;
    for c in cases.iter_mut() {
        let mut n = samples as u64;
        let mut t = (c.run)(n);
        while t < 0.02 {
            n *= 2;
            t = (c.run)(n);
        }
        c.calls = ((n as f64 * target / t) as u64).max(1);
    }
    for _ in 0..batches {
        for c in cases.iter_mut() {
            let t = (c.run)(c.calls);
            c.per_call_ns.push(t / c.calls as f64 * 1e9);
        }
    }
}

/// Sorts `p` (not empty) and returns its median with it.
pub(crate) fn sorted_median(p: &mut [f64]) -> (f64, &[f64]) {
    p.sort_by(|a, b| a.total_cmp(b));
    let mid = p.len() / 2;
    let median = if p.len() % 2 == 1 {
        p[mid]
    } else {
        0.5 * (p[mid - 1] + p[mid])
    };
    (median, p)
}

/// Per sample: (J, v) of the three levels of the priority benchmarks, J row-major.
type Problem = Vec<(Vec<f64>, Vec<f64>)>;

fn priority_problems(
    m: &Model,
    frame: FrameId,
    qs: &[Vec<f64>],
    rng: &mut SplitMix64,
) -> Result<Vec<Problem>, Failure> {
    let nv = m.nv();
    let elbow = m
        .frames()
        .iter()
        .position(|f| f.body == m.n_bodies() / 2)
        .map(FrameId)
        .unwrap_or(frame);
    let mut d = Data::new(m);
    let mut j = Matrix6xX::zeros(nv);
    let mut out = Vec::with_capacity(qs.len());
    for q in qs {
        kinematics::compute_joint_jacobians(m, &mut d, q)?;
        kinematics::frame_jacobian(m, &mut d, frame, ReferenceFrame::LocalWorldAligned, &mut j)?;
        let j1: Vec<f64> = (0..3)
            .flat_map(|r| (0..nv).map(move |c| (r, c)))
            .map(|(r, c)| j[(r, c)])
            .collect();
        kinematics::frame_jacobian(m, &mut d, elbow, ReferenceFrame::LocalWorldAligned, &mut j)?;
        let j2: Vec<f64> = (0..nv).map(|c| j[(2, c)]).collect();
        let j3: Vec<f64> = (0..nv * nv)
            .map(|i| if i / nv == i % nv { 1.0 } else { 0.0 })
            .collect();
        let mut v = |n: usize| -> Vec<f64> { (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect() };
        out.push(vec![(j1, v(3)), (j2, v(1)), (j3, v(nv))]);
    }
    Ok(out)
}

/// The dynamics lines; `states` holds `[q, v, a, τ]` per sample.
fn dynamics_cases<'a>(
    m: &'a Model,
    states: &'a [Vec<f64>],
    selected: &dyn Fn(&str) -> bool,
    cases: &mut Vec<Case<'a>>,
) {
    // [q (nq), v, a, τ (nv each)]: nq > nv with a spherical joint
    let (nq, n) = (m.nq(), m.nv());
    let split = move |x: &[f64]| -> [std::ops::Range<usize>; 4] {
        debug_assert_eq!(x.len(), nq + 3 * n);
        [
            0..nq,
            nq..nq + n,
            nq + n..nq + 2 * n,
            nq + 2 * n..nq + 3 * n,
        ]
    };
    type Kernel = fn(&Model, &mut Data, &[f64], &[f64], &[f64], &[f64]);
    let kernels: [(&'static str, Kernel); 7] = [
        ("rnea", |m, d, q, v, a, _| {
            let _ = black_box(dynamics::rnea(m, d, q, v, a));
        }),
        ("crba", |m, d, q, _, _, _| {
            let _ = black_box(dynamics::crba(m, d, q));
        }),
        ("nle", |m, d, q, v, _, _| {
            let _ = black_box(dynamics::nonlinear_effects(m, d, q, v));
        }),
        ("gravity", |m, d, q, _, _, _| {
            let _ = black_box(dynamics::gravity_torque(m, d, q));
        }),
        ("aba", |m, d, q, v, _, t| {
            let _ = black_box(dynamics::aba(m, d, q, v, t));
        }),
        ("minv", |m, d, q, _, _, _| {
            let _ = black_box(dynamics::minverse(m, d, q));
        }),
        ("coriolis_matrix", |m, d, q, v, _, _| {
            let _ = black_box(dynamics::coriolis_matrix(m, d, q, v));
        }),
    ];
    for (name, kernel) in kernels {
        if !selected(name) {
            continue;
        }
        let mut d = Data::new(m);
        cases.push(case(name, states, move |x| {
            let [q, v, a, t] = split(x);
            kernel(m, &mut d, &x[q], &x[v], &x[a], &x[t]);
            black_box(&d);
        }));
    }
}

pub(crate) fn build_flags() -> String {
    let mut f = Vec::new();
    if cfg!(debug_assertions) {
        f.push("DEBUG build (use --release for timings)");
    }
    if cfg!(target_feature = "avx512f") {
        f.push("avx512f");
    } else if cfg!(target_feature = "avx2") {
        f.push("avx2");
    } else {
        f.push("portable x86-64 (no target-cpu=native)");
    }
    if cfg!(target_feature = "fma") {
        f.push("fma");
    }
    f.join(", ")
}
