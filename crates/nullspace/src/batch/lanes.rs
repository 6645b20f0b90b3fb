//! [`rnea_simd`] and [`aba_simd`]: [`super::rnea`] and [`super::aba`] with SIMD across states.
//! On a model the lanes cover ([`crate::dynamics::lanes::LanePlan::new`]), chunks of rows (a
//! multiple of [`crate::dynamics::lanes::LANES`]) run through the lanes, each worker with one
//! lane workspace; on any other model, the scalar batch. A chunk the lanes fail on (a bad
//! input, an overflow, a singular pivot) runs again through the scalar kernel, so that the
//! error is the scalar path's, with its state named.
//!
//! The rows equal the single-state calls to round-off (1e-12 relative: FMA and another order
//! of the sums), not bit for bit as [`super::rnea`]'s do; they do not depend on the number of
//! threads (each lane computes its row with the same operations wherever it lands).

use rayon::prelude::*;

use super::{MAX_CHUNK, at_row, row};
use crate::dynamics::lanes::{self, LANES, LanePlan, LaneWorkspace};
use crate::{Data, Error, Model, Result};

/// [`super::rnea`] with SIMD across states (module docs): row i of `tau` (`N × nv`) is the
/// inverse dynamics of rows i of `q`, `v`, `a`, equal to [`crate::dynamics::rnea`] to
/// round-off.
///
/// # Errors
///
/// As [`super::rnea`] (the same errors, from the scalar path).
///
/// # Examples
///
/// ```
/// use nullspace::{batch, builtin, dynamics, Data};
/// let model = builtin::load("ur5").unwrap();
/// let n = 10;
/// let q: Vec<f64> = (0..n * 6).map(|i| (i as f64 * 0.37).sin()).collect();
/// let (v, a) = (vec![0.1; n * 6], vec![0.2; n * 6]);
/// let mut tau = vec![0.0; n * 6];
/// batch::rnea_simd(&model, &q, &v, &a, &mut tau, None).unwrap();
/// let mut data = Data::new(&model);
/// let one = dynamics::rnea(&model, &mut data, &q[42..48], &v[..6], &a[..6]).unwrap();
/// assert!(tau[42..48].iter().zip(one).all(|(x, y)| (x - y).abs() < 1e-9));
/// ```
pub fn rnea_simd(
    model: &Model,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    tau: &mut [f64],
    threads: Option<usize>,
) -> Result<()> {
    checked(model, [q, v, a], tau, ["q", "v", "a", "tau"])?;
    match try_lanes(model, Kernel::Rnea, [q, v, a], tau, threads) {
        Some(r) => r,
        None => super::rnea(model, q, v, a, tau, threads),
    }
}

/// [`super::aba`] with SIMD across states (module docs): row i of `qdd` (`N × nv`) is the
/// forward dynamics of rows i of `q`, `v`, `tau`, equal to [`crate::dynamics::aba`] to
/// round-off.
///
/// # Errors
///
/// As [`super::aba`] (the same errors, from the scalar path).
///
/// # Examples
///
/// ```
/// use nullspace::{batch, builtin};
/// let model = builtin::load("ur5").unwrap();
/// let (q, v, a) = (vec![0.3; 30], vec![0.2; 30], vec![0.5; 30]);
/// let mut tau = vec![0.0; 30];
/// batch::rnea_simd(&model, &q, &v, &a, &mut tau, Some(1)).unwrap();
/// let mut qdd = vec![0.0; 30];
/// batch::aba_simd(&model, &q, &v, &tau, &mut qdd, Some(1)).unwrap();
/// assert!(qdd.iter().all(|x| (x - 0.5).abs() < 1e-9)); // ABA inverts RNEA
/// ```
pub fn aba_simd(
    model: &Model,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
    threads: Option<usize>,
) -> Result<()> {
    checked(model, [q, v, tau], qdd, ["q", "v", "tau", "qdd"])?;
    match try_lanes(model, Kernel::Aba, [q, v, tau], qdd, threads) {
        Some(r) => r,
        None => super::aba(model, q, v, tau, qdd, threads),
    }
}

/// Checks that the three inputs and the output are `N` rows of nq (= nv on covered models)
/// and nv.
fn checked(model: &Model, inputs: [&[f64]; 3], out: &[f64], names: [&str; 4]) -> Result<()> {
    let n = super::rows_of(names[0], inputs[0], model.nq())?;
    super::check_rows(names[1], inputs[1], n, model.nv())?;
    super::check_rows(names[2], inputs[2], n, model.nv())?;
    super::check_rows(names[3], out, n, model.nv())
}

/// Which kernel.
#[derive(Clone, Copy)]
enum Kernel {
    /// `lanes::rnea` / `dynamics::rnea` of (q, v, a).
    Rnea,
    /// `lanes::aba` / `dynamics::aba` of (q, v, τ).
    Aba,
}

/// Runs `kernel` over the `n` rows of `(q, x, y)` into `out` (sizes checked by the caller)
/// when the lanes cover `model`; `None` when they do not (the caller takes the scalar path).
fn try_lanes(
    model: &Model,
    kernel: Kernel,
    inputs: [&[f64]; 3],
    out: &mut [f64],
    threads: Option<usize>,
) -> Option<Result<()>> {
    let plan = LanePlan::new(model).ok()?;
    let n = inputs[0].len().checked_div(model.nq())?;
    if n == 0 {
        return None;
    }
    let mut run = |workers: usize| run_chunks(model, &plan, kernel, inputs, out, n, workers);
    Some(match threads {
        None => run(rayon::current_num_threads()),
        Some(0) => Err(Error::out_of_range(
            "threads",
            "0: give at least 1 (or none for one per core)",
        )),
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| Error::invalid_argument("threads", format!("{t}: {e}")))
            .and_then(|pool| pool.install(|| run(t))),
    })
}

fn run_chunks(
    model: &Model,
    plan: &LanePlan,
    kernel: Kernel,
    [q, x, y]: [&[f64]; 3],
    out: &mut [f64],
    n: usize,
    workers: usize,
) -> Result<()> {
    let nq = model.nq();
    let chunk = n
        .div_ceil(4 * workers.max(1))
        .next_multiple_of(LANES)
        .clamp(LANES, MAX_CHUNK);
    out.par_chunks_mut(chunk * nq)
        .enumerate()
        .try_for_each_init(
            || (plan.workspace(), None::<Data>),
            |(ws, data), (c, block)| {
                let r = c * chunk * nq..c * chunk * nq + block.len();
                let (q, x, y) = (&q[r.clone()], &x[r.clone()], &y[r]);
                if run_lanes(plan, ws, kernel, q, x, y, block).is_ok() {
                    return Ok(());
                }
                let data = data.get_or_insert_with(|| Data::new(model));
                for (k, out) in block.chunks_mut(nq).enumerate() {
                    let (qi, xi, yi) = (row(q, k, nq), row(x, k, nq), row(y, k, nq));
                    let r = match kernel {
                        Kernel::Rnea => crate::dynamics::rnea(model, data, qi, xi, yi),
                        Kernel::Aba => crate::dynamics::aba(model, data, qi, xi, yi),
                    };
                    out.copy_from_slice(r.map_err(|e| at_row(e, c * chunk + k))?);
                }
                Ok(())
            },
        )
}

fn run_lanes(
    plan: &LanePlan,
    ws: &mut LaneWorkspace,
    kernel: Kernel,
    q: &[f64],
    x: &[f64],
    y: &[f64],
    out: &mut [f64],
) -> Result<()> {
    match kernel {
        Kernel::Rnea => lanes::rnea(plan, ws, q, x, y, out),
        Kernel::Aba => lanes::aba(plan, ws, q, x, y, out),
    }
}
