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
use crate::{Data, Error, Model, NumericError, Result, dynamics, kinematics};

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
