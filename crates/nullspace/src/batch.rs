//! Batch evaluation: one kernel over N states, in parallel across cores with rayon.
//!
//! The states are the rows of row-major `N × n` slices (`q` is `N × nq`, `v`, `a`, `τ` are
//! `N × nv`); the results are the rows of a row-major output. The rows are cut into chunks
//! (a few per thread, at most [`MAX_CHUNK`] rows); each worker makes one [`Data`] for the
//! chunks it runs and reuses it, so a batch allocates one workspace per chunk split and the
//! kernels themselves never allocate. Results do not depend on the number of threads: each
//! row is the same single-state call, e.g. row i of [`rnea`] is
//! `dynamics::rnea(model, data, q_i, v_i, a_i)`.
//!
//! `threads`: `None` runs on rayon's global pool (`RAYON_NUM_THREADS` or one thread per
//! core); `Some(t)` on a pool of `t` threads made for the call.
//!
//! A failing state stops the batch: the error is the one of that state (the first one
//! found; with several threads not always the lowest row), its argument named with the row,
//! e.g. `q (state 17)[3] is not finite (NaN)`, of the same [`Error::kind`].
//!
//! # Examples
//!
//! ```
//! use nullspace::{batch, builtin, dynamics, Data};
//! let model = builtin::load("ur5").unwrap();
//! let n = 100;
//! let q: Vec<f64> = (0..n * 6).map(|i| (i as f64 * 0.37).sin()).collect();
//! let (v, a) = (vec![0.1; n * 6], vec![0.0; n * 6]);
//! let mut tau = vec![0.0; n * 6];
//! batch::rnea(&model, &q, &v, &a, &mut tau, None).unwrap();
//! // each row is the single-state call
//! let mut data = Data::new(&model);
//! let one = dynamics::rnea(&model, &mut data, &q[42 * 6..43 * 6], &v[..6], &a[..6]).unwrap();
//! assert_eq!(&tau[42 * 6..43 * 6], one);
//! ```

use rayon::prelude::*;

mod lanes;
pub use lanes::{aba_simd, rnea_simd};

use crate::model::FrameId;
use crate::redundancy::{PrioritySettings, PrioritySolver};
use crate::{Data, Error, Model, NumericError, Result, dynamics, kinematics, tasks};

/// The largest number of rows one chunk holds.
pub const MAX_CHUNK: usize = 256;

/// Runs `f(model, data, i, out_i)` for every row `i < n`, where `out_i` is row i (of
/// `width` values) of the row-major `out` (`n × width`), in parallel; see the [module
/// docs](self).
///
/// # Errors
///
/// [`Error::Dimension`] when `out` is not `n × width`, [`Error::OutOfRange`] for
/// `threads = Some(0)`, and the first error of `f`, its argument named with the row.
///
/// # Examples
///
/// ```
/// use nullspace::{batch, builtin, kinematics};
/// let model = builtin::load("planar3r").unwrap();
/// let q = [0.0, 0.0, 0.0, 0.5, 0.5, 0.5];
/// let mut x = [0.0; 2];
/// let ee = model.frame_id("ee_link").unwrap();
/// batch::map_rows(&model, 2, &mut x, 1, Some(2), |model, data, i, out| {
///     kinematics::forward_kinematics(model, data, &q[3 * i..3 * i + 3])?;
///     out[0] = kinematics::frame_placement(model, data, ee)?.translation.x;
///     Ok(())
/// })
/// .unwrap();
/// assert!(x[0] > x[1]);
/// ```
pub fn map_rows<F>(
    model: &Model,
    n: usize,
    out: &mut [f64],
    width: usize,
    threads: Option<usize>,
    f: F,
) -> Result<()>
where
    F: Fn(&Model, &mut Data, usize, &mut [f64]) -> Result<()> + Sync,
{
    check_rows("output", out, n, width)?;
    if n == 0 {
        return Ok(());
    }
    match threads {
        // one thread: the calling one, with no pool to build or hand the work to
        Some(1) => run_serial(model, n, out, width, &f),
        None => run_rows(model, n, out, width, rayon::current_num_threads(), &f),
        Some(0) => Err(Error::out_of_range(
            "threads",
            "0: give at least 1 (or none for one per core)",
        )),
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| Error::invalid_argument("threads", format!("{t}: {e}")))?
            .install(|| run_rows(model, n, out, width, t, &f)),
    }
}

/// [`map_rows`] on the current pool, with chunks sized for `workers` threads.
fn run_rows<F>(
    model: &Model,
    n: usize,
    out: &mut [f64],
    width: usize,
    workers: usize,
    f: &F,
) -> Result<()>
where
    F: Fn(&Model, &mut Data, usize, &mut [f64]) -> Result<()> + Sync,
{
    let chunk = n.div_ceil(4 * workers.max(1)).clamp(1, MAX_CHUNK);
    if width == 0 {
        // nothing to write: still evaluate every row (its errors count)
        return (0..n).into_par_iter().try_for_each_init(
            || Data::new(model),
            |data, i| f(model, data, i, &mut []).map_err(|e| at_row(e, i)),
        );
    }
    out.par_chunks_mut(chunk * width)
        .enumerate()
        .try_for_each_init(
            || Data::new(model),
            |data, (c, block)| {
                for (k, row) in block.chunks_mut(width).enumerate() {
                    let i = c * chunk + k;
                    f(model, data, i, row).map_err(|e| at_row(e, i))?;
                }
                Ok(())
            },
        )
}

/// [`map_rows`] on the calling thread, one [`Data`] for every row.
fn run_serial<F>(model: &Model, n: usize, out: &mut [f64], width: usize, f: &F) -> Result<()>
where
    F: Fn(&Model, &mut Data, usize, &mut [f64]) -> Result<()>,
{
    let mut data = Data::new(model);
    if width == 0 {
        // nothing to write: still evaluate every row (its errors count)
        return (0..n).try_for_each(|i| f(model, &mut data, i, &mut []).map_err(|e| at_row(e, i)));
    }
    for (i, row) in out.chunks_mut(width).enumerate() {
        f(model, &mut data, i, row).map_err(|e| at_row(e, i))?;
    }
    Ok(())
}

/// Inverse dynamics of every state: row i of `tau` (`N × nv`) is
/// [`dynamics::rnea`] of rows i of `q` (`N × nq`), `v` and `a` (`N × nv`).
///
/// # Errors
///
/// [`Error::Dimension`] for slices that are not `N` rows, and as [`map_rows`].
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::load("rp-line").unwrap();
/// let (q, v, a) = ([0.0, 1.0, 0.5, 2.0], [0.0; 4], [1.0, 0.0, 1.0, 0.0]);
/// let mut tau = [0.0; 4];
/// nullspace::batch::rnea(&model, &q, &v, &a, &mut tau, Some(1)).unwrap();
/// assert!(tau[2] > tau[0]); // τ1 = b11(q2) q̈1, and b11 grows with the extension q2
/// ```
pub fn rnea(
    model: &Model,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    tau: &mut [f64],
    threads: Option<usize>,
) -> Result<()> {
    let (nq, nv) = (model.nq(), model.nv());
    let n = rows_of("q", q, nq)?;
    check_rows("v", v, n, nv)?;
    check_rows("a", a, n, nv)?;
    map_rows(model, n, tau, nv, threads, |model, data, i, out| {
        let t = dynamics::rnea(model, data, row(q, i, nq), row(v, i, nv), row(a, i, nv))?;
        out.copy_from_slice(t);
        Ok(())
    })
}

/// Forward dynamics of every state: row i of `qdd` (`N × nv`) is [`dynamics::aba`] of
/// rows i of `q` (`N × nq`), `v` and `tau` (`N × nv`).
///
/// # Errors
///
/// As [`rnea`], and [`crate::NumericError`] for a state where B(q) is singular.
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::load("rp-line").unwrap();
/// let (q, v, tau) = ([0.0, 1.0, 0.5, 1.0], [0.0; 4], [0.0; 4]);
/// let mut qdd = [0.0; 4];
/// nullspace::batch::aba(&model, &q, &v, &tau, &mut qdd, None).unwrap();
/// assert!(qdd.iter().all(|x| x.is_finite()));
/// ```
pub fn aba(
    model: &Model,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
    threads: Option<usize>,
) -> Result<()> {
    let (nq, nv) = (model.nq(), model.nv());
    let n = rows_of("q", q, nq)?;
    check_rows("v", v, n, nv)?;
    check_rows("tau", tau, n, nv)?;
    map_rows(model, n, qdd, nv, threads, |model, data, i, out| {
        let r = dynamics::aba(model, data, row(q, i, nq), row(v, i, nv), row(tau, i, nv))?;
        out.copy_from_slice(r);
        Ok(())
    })
}

/// Mass matrices of every state: block i of `b` (`N × nv × nv`, each block symmetric) is
/// [`dynamics::crba`] of row i of `q` (`N × nq`).
///
/// # Errors
///
/// As [`rnea`].
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::load("rp-line").unwrap();
/// let q = [0.0, 1.0, 0.5, 2.0];
/// let mut b = [0.0; 8];
/// nullspace::batch::crba(&model, &q, &mut b, None).unwrap();
/// assert!(b[4] > b[0]); // b11 grows with the extension q2
/// ```
pub fn crba(model: &Model, q: &[f64], b: &mut [f64], threads: Option<usize>) -> Result<()> {
    let (nq, nv) = (model.nq(), model.nv());
    let n = rows_of("q", q, nq)?;
    map_rows(model, n, b, nv * nv, threads, |model, data, i, out| {
        // symmetric: its column-major storage is also its row-major one
        out.copy_from_slice(dynamics::crba(model, data, row(q, i, nq))?.as_slice());
        Ok(())
    })
}

/// Placements of `frames` for every state: for row i of `q` (`N × nq`) and frame k, the
/// 16 values `out[(i·F + k)·16 ..]` are the row-major 4×4 homogeneous matrix of
/// `world_from_frame` ([`kinematics::frame_placement`]); `out` is `N × F × 16`.
///
/// # Errors
///
/// As [`rnea`], and [`Error::InvalidArgument`] for a frame id out of range.
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::load("planar3r").unwrap();
/// let ee = model.frame_id("ee_link").unwrap();
/// let q = [0.0, 0.0, 0.0];
/// let mut x = [0.0; 16];
/// nullspace::batch::frame_placements(&model, &q, &[ee], &mut x, None).unwrap();
/// assert_eq!((x[0], x[15]), (1.0, 1.0)); // identity rotation at q = 0
/// assert!(x[3] > 0.0); // the hand is out along x
/// ```
pub fn frame_placements(
    model: &Model,
    q: &[f64],
    frames: &[FrameId],
    out: &mut [f64],
    threads: Option<usize>,
) -> Result<()> {
    let nq = model.nq();
    let n = rows_of("q", q, nq)?;
    for &f in frames {
        model.frame(f)?;
    }
    map_rows(
        model,
        n,
        out,
        16 * frames.len(),
        threads,
        |model, data, i, out| {
            kinematics::forward_kinematics(model, data, row(q, i, nq))?;
            for (&f, h) in frames.iter().zip(out.chunks_exact_mut(16)) {
                let x = kinematics::frame_placement(model, data, f)?;
                for r in 0..3 {
                    for c in 0..3 {
                        h[4 * r + c] = x.rotation[(r, c)];
                    }
                    h[4 * r + 3] = x.translation[r];
                }
                h[12..].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
            }
            Ok(())
        },
    )
}

/// Row `i` of a row-major slice of rows of `width` (callers check the length first).
fn row(values: &[f64], i: usize, width: usize) -> &[f64] {
    values.get(i * width..(i + 1) * width).unwrap_or(&[])
}

/// The number of rows of `width` in `values`.
fn rows_of(what: &str, values: &[f64], width: usize) -> Result<usize> {
    if width == 0 {
        return Ok(0);
    }
    if values.len() % width != 0 {
        return Err(Error::Dimension {
            what: format!("{what} (rows of {width})"),
            expected: (values.len() / width + 1) * width,
            got: values.len(),
        });
    }
    Ok(values.len() / width)
}

/// Checks that `values` holds `n` rows of `width`.
fn check_rows(what: &str, values: &[f64], n: usize, width: usize) -> Result<()> {
    if values.len() != n * width {
        return Err(Error::Dimension {
            what: format!("{what} ({n} rows of {width})"),
            expected: n * width,
            got: values.len(),
        });
    }
    Ok(())
}

/// `e` with its argument named with the state: `q` → `q (state 17)`.
fn at_row(e: Error, i: usize) -> Error {
    let name = |what: String| format!("{what} (state {i})");
    match e {
        Error::Dimension {
            what,
            expected,
            got,
        } => Error::Dimension {
            what: name(what),
            expected,
            got,
        },
        Error::NonFinite { what, index, value } => Error::NonFinite {
            what: name(what),
            index,
            value,
        },
        Error::OutOfRange { what, message } => Error::OutOfRange {
            what: name(what),
            message,
        },
        Error::InvalidArgument { what, message } => Error::InvalidArgument {
            what: name(what),
            message,
        },
        Error::Unsupported { what, message } => Error::Unsupported {
            what: name(what),
            message,
        },
        Error::Numeric(NumericError::SingularInertia {
            element,
            index,
            message,
        }) => Error::Numeric(NumericError::SingularInertia {
            element: name(element),
            index,
            message,
        }),
        Error::Numeric(NumericError::Overflow {
            what,
            index,
            value,
            message,
        }) => Error::Numeric(NumericError::Overflow {
            what: name(what),
            index,
            value,
            message,
        }),
        other => other,
    }
}

/// Runs `f(model, data, work, i, out_i)` for every row `i < n` as [`map_rows`] does, with a
/// workspace `work` of the caller's per worker (made by `init` once per worker and reused
/// for its rows, like the [`Data`]): for kernels that need more than a [`Data`] (a Jacobian
/// buffer, a solver).
///
/// # Errors
///
/// As [`map_rows`].
///
/// # Examples
///
/// ```
/// use nalgebra::Matrix6xX;
/// use nullspace::{batch, builtin, kinematics::{self, ReferenceFrame}};
/// let model = builtin::load("planar3r").unwrap();
/// let ee = model.frame_id("ee_link").unwrap();
/// let q = [0.0, 0.0, 0.0, 0.5, 0.5, 0.5];
/// let mut reach = [0.0; 2]; // ∂x/∂q1 per state
/// batch::map_rows_with(&model, 2, &mut reach, 1, None, || Matrix6xX::zeros(3), |model, data, j, i, out| {
///     kinematics::compute_joint_jacobians(model, data, &q[3 * i..3 * i + 3])?;
///     kinematics::frame_jacobian(model, data, ee, ReferenceFrame::LocalWorldAligned, j)?;
///     out[0] = j[(1, 0)];
///     Ok(())
/// })
/// .unwrap();
/// assert!(reach[0] > reach[1]); // stretched out, the hand moves fastest in y
/// ```
pub fn map_rows_with<W, I, F>(
    model: &Model,
    n: usize,
    out: &mut [f64],
    width: usize,
    threads: Option<usize>,
    init: I,
    f: F,
) -> Result<()>
where
    I: Fn() -> W + Sync,
    F: Fn(&Model, &mut Data, &mut W, usize, &mut [f64]) -> Result<()> + Sync,
{
    check_rows("output", out, n, width)?;
    if n == 0 {
        return Ok(());
    }
    on_pool(threads, |workers| {
        let chunk = n.div_ceil(4 * workers.max(1)).clamp(1, MAX_CHUNK);
        let init = || (Data::new(model), init());
        if width == 0 {
            return (0..n)
                .into_par_iter()
                .try_for_each_init(init, |(data, work), i| {
                    f(model, data, work, i, &mut []).map_err(|e| at_row(e, i))
                });
        }
        out.par_chunks_mut(chunk * width)
            .enumerate()
            .try_for_each_init(init, |(data, work), (c, block)| {
                for (k, row) in block.chunks_mut(width).enumerate() {
                    let i = c * chunk + k;
                    f(model, data, work, i, row).map_err(|e| at_row(e, i))?;
                }
                Ok(())
            })
    })?
}

/// `f(work, i)` for every `i < n`, in parallel, collected in the order of `i`: the generic
/// batch map, for results that are not rows of numbers (a line of text, a report) and for
/// items that may fail on their own (return a `Result` as `T`: one failing item does not stop
/// the others). Each worker makes one workspace with `init` and reuses it for its items,
/// which go to the workers in contiguous chunks (at most [`MAX_CHUNK`]).
///
/// The result does not depend on the number of threads when `f(work, i)` does not depend on
/// what the workspace held before (true of every kernel of the library: each call
/// recomputes what it reads).
///
/// # Errors
///
/// [`Error::OutOfRange`] for `threads = Some(0)`; a pool that cannot be made.
///
/// # Examples
///
/// ```
/// use nullspace::{batch, builtin, dynamics, Data};
/// let model = builtin::load("rp-line").unwrap();
/// let qs = [[0.0, 1.0], [0.0, 2.0], [f64::NAN, 0.0]];
/// let b11: Vec<nullspace::Result<f64>> = batch::map_with(3, Some(2), || Data::new(&model), |data, i| {
///     Ok(dynamics::crba(&model, data, &qs[i])?[(0, 0)])
/// })
/// .unwrap();
/// assert!(b11[1].as_ref().unwrap() > b11[0].as_ref().unwrap()); // b11 grows with q2
/// assert!(b11[2].is_err()); // the NaN state fails on its own
/// ```
pub fn map_with<W, T, I, F>(n: usize, threads: Option<usize>, init: I, f: F) -> Result<Vec<T>>
where
    T: Send,
    I: Fn() -> W + Sync,
    F: Fn(&mut W, usize) -> T + Sync,
{
    if n == 0 {
        return Ok(Vec::new());
    }
    on_pool(threads, |workers| {
        let chunk = n.div_ceil(4 * workers.max(1)).clamp(1, MAX_CHUNK);
        (0..n)
            .into_par_iter()
            .with_min_len(chunk)
            .map_init(&init, |work, i| f(work, i))
            .collect()
    })
}

/// Runs `job(workers)` on rayon's global pool (`threads = None`) or on a pool of `t` threads
/// made for the call, as [`map_rows`] does.
fn on_pool<R: Send>(threads: Option<usize>, job: impl FnOnce(usize) -> R + Send) -> Result<R> {
    match threads {
        None => Ok(job(rayon::current_num_threads())),
        Some(0) => Err(Error::out_of_range(
            "threads",
            "0: give at least 1 (or none for one per core)",
        )),
        Some(t) => Ok(rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| Error::invalid_argument("threads", format!("{t}: {e}")))?
            .install(|| job(t))),
    }
}

/// The 6×nv Jacobian of `frame` in `reference` for every state: block i of `out`
/// (`N × 6 × nv`, each block row-major, rows `[linear; angular]`) is
/// [`kinematics::frame_jacobian`] after [`kinematics::compute_joint_jacobians`] at row i of
/// `q` (`N × nq`).
///
/// # Errors
///
/// As [`rnea`], and [`Error::OutOfRange`] for a frame id out of range.
///
/// # Examples
///
/// ```
/// use nalgebra::Matrix6xX;
/// use nullspace::{batch, builtin, kinematics::{self, ReferenceFrame}, Data};
/// let model = builtin::load("ur5").unwrap();
/// let tool = model.frame_id("tool0").unwrap();
/// let q: Vec<f64> = (0..10 * 6).map(|i| (i as f64 * 0.3).cos()).collect();
/// let mut j = vec![0.0; 10 * 36];
/// batch::frame_jacobians(&model, &q, tool, ReferenceFrame::LocalWorldAligned, &mut j, Some(2)).unwrap();
/// // block 4 is the single-state call, row-major
/// let (mut data, mut one) = (Data::new(&model), Matrix6xX::zeros(6));
/// kinematics::compute_joint_jacobians(&model, &mut data, &q[24..30]).unwrap();
/// kinematics::frame_jacobian(&model, &mut data, tool, ReferenceFrame::LocalWorldAligned, &mut one).unwrap();
/// assert_eq!(j[4 * 36 + 6 + 2], one[(1, 2)]);
/// ```
pub fn frame_jacobians(
    model: &Model,
    q: &[f64],
    frame: FrameId,
    reference: kinematics::ReferenceFrame,
    out: &mut [f64],
    threads: Option<usize>,
) -> Result<()> {
    let (nq, nv) = (model.nq(), model.nv());
    let n = rows_of("q", q, nq)?;
    model.frame(frame)?;
    map_rows_with(
        model,
        n,
        out,
        6 * nv,
        threads,
        || nalgebra::Matrix6xX::zeros(nv),
        |model, data, j, i, out| {
            kinematics::compute_joint_jacobians(model, data, row(q, i, nq))?;
            kinematics::frame_jacobian(model, data, frame, reference, j)?;
            for (r, o) in out.chunks_exact_mut(nv).enumerate() {
                for (c, x) in o.iter_mut().enumerate() {
                    *x = j[(r, c)];
                }
            }
            Ok(())
        },
    )
}

/// The workspace of one [`priority_solve`] worker.
struct PriorityWork {
    state: tasks::StackState,
    solver: PrioritySolver,
    rhs: Vec<Vec<f64>>,
}

/// One CLIK step of a task stack for every (state, task reference) pair: row i of `qdot`
/// (`N × nv`) is the task-priority solution ([`PrioritySolver`] with `settings`) of the
/// levels `ẋ_k = K_k e_k` at row i of `q` (`N × nq`), where `e_k` is task k's error toward
/// its target in row i of `targets` (`N × T`; each row the tasks' targets one after the
/// other, T = Σ [`tasks::Task::target_len`], a pose as `[x, y, z, roll, pitch, yaw]`) and
/// `K_k = gains[k]`. Each worker holds one stack state and one solver.
///
/// # Errors
///
/// [`Error::Dimension`] for slices that are not `N` rows or gains not one per task, as
/// [`PrioritySolver::new`] for the settings, and the first failing state, as [`map_rows`].
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::PrioritySettings;
/// use nullspace::tasks::{Stack, Task, TaskKind};
/// let model = nullspace::builtin::load("planar3r-absolute").unwrap();
/// let ee = model.frame_id("ee").unwrap();
/// let reach = Task::new("reach", TaskKind::Position { frame: ee, point: nalgebra::Vector3::zeros(), components: vec![0, 1] });
/// let stack = Stack::sequential(&model, vec![reach]).unwrap();
/// // two states, each with its own target (x, y)
/// let q = [0.3, 1.2, -0.5, 0.1, 0.2, 0.3];
/// let targets = [2.0, 1.0, 1.0, 2.0];
/// let mut qdot = [0.0; 6];
/// nullspace::batch::priority_solve(&model, &stack, &q, &targets, &[1.0], PrioritySettings::default(), &mut qdot, None).unwrap();
/// assert!(qdot.iter().all(|x| x.is_finite()) && qdot[..3] != qdot[3..]);
/// ```
#[allow(clippy::too_many_arguments)]
pub fn priority_solve(
    model: &Model,
    stack: &tasks::Stack,
    q: &[f64],
    targets: &[f64],
    gains: &[f64],
    settings: PrioritySettings,
    qdot: &mut [f64],
    threads: Option<usize>,
) -> Result<()> {
    let (nq, nv) = (model.nq(), model.nv());
    let n = rows_of("q", q, nq)?;
    let lens: Vec<usize> = stack.tasks().iter().map(|t| t.target_len()).collect();
    let width: usize = lens.iter().sum();
    check_rows("targets", targets, n, width)?;
    crate::error::check_length("gains (one per task)", stack.tasks().len(), gains.len())?;
    if let Some((index, &value)) = gains.iter().enumerate().find(|(_, g)| !g.is_finite()) {
        return Err(Error::NonFinite {
            what: "gains".into(),
            index,
            value,
        });
    }
    // made once here, so that bad settings are refused before the batch starts
    let solver = PrioritySolver::new(nv, &stack.level_dims(), settings)?;
    let dims: Vec<usize> = stack.tasks().iter().map(|t| t.dim()).collect();
    let init = || PriorityWork {
        state: stack.state(model),
        solver: solver.clone(),
        rhs: dims.iter().map(|&m| vec![0.0; m]).collect(),
    };
    map_rows_with(
        model,
        n,
        qdot,
        nv,
        threads,
        init,
        |model, data, w, i, out| {
            let mut at = 0;
            for (k, (task, &len)) in stack.tasks().iter().zip(&lens).enumerate() {
                w.state.set_target(
                    k,
                    &task.kind,
                    targets
                        .get(i * width + at..i * width + at + len)
                        .unwrap_or(&[]),
                )?;
                at += len;
            }
            stack.evaluate(model, data, &mut w.state, row(q, i, nq), None)?;
            for ((rhs, e), g) in w.rhs.iter_mut().zip(&w.state.errors).zip(gains) {
                for (r, x) in rhs.iter_mut().zip(e) {
                    *r = g * x;
                }
            }
            w.solver.load_stack(stack, &w.state, &w.rhs)?;
            w.solver.solve(out)
        },
    )
}
