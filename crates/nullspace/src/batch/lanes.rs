//! The SIMD dispatch of [`super::rnea`] and [`super::aba`]: on a model the lanes cover
//! ([`dynamics::lanes::LanePlan::new`]), chunks of rows (a multiple of
//! [`dynamics::lanes::LANES`]) run through the lanes, each worker with one lane workspace. A
//! chunk the lanes fail on (a bad input, an overflow, a singular pivot) runs again through
//! the scalar kernel, so that the error is the scalar path's, with its state named.

use rayon::prelude::*;

use super::{MAX_CHUNK, at_row, row};
use crate::dynamics::lanes::{self, LANES, LanePlan, LaneWorkspace};
use crate::{Data, Error, Model, Result};

/// Which kernel.
#[derive(Clone, Copy)]
pub(super) enum Kernel {
    /// `lanes::rnea` / `dynamics::rnea` of (q, v, a).
    Rnea,
    /// `lanes::aba` / `dynamics::aba` of (q, v, τ).
    Aba,
}

/// Runs `kernel` over the `n` rows of `(q, x, y)` into `out` (sizes checked by the caller)
/// when the lanes cover `model`; `None` when they do not (the caller takes the scalar path).
pub(super) fn try_lanes(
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
