//! RNEA and ABA for several states at once: SIMD across states in structure-of-arrays form
//! (issue 16 §3).
//!
//! Each scalar of the recursions becomes a vector `V` of [`LANES`] values, one per state
//! (4 × f64 with AVX2, 8 with AVX-512, chosen at compile time by `wide`; see
//! `docs/design/simd.md`), so that one instruction advances [`LANES`] states. The states are
//! the rows of row-major `N × nq` slices, as in [`crate::dynamics`]'s single-state calls; `N`
//! need not be a multiple of [`LANES`] (the last block repeats its last row in the empty lanes
//! and writes only its own rows).
//!
//! # What is covered
//!
//! Fixed-base chains and trees of one-degree-of-freedom joints (revolute, continuous,
//! prismatic; any axis) with the identity coordinate map θ = q. [`LanePlan::new`] refuses
//! anything else with [`Error::Unsupported`]; the caller runs the scalar kernels instead
//! (`nullspace::batch` does).
//!
//! # The recursions, in body coordinates
//!
//! Unlike the scalar kernels (world frame, one FK pass, inertias turned into the world per
//! state), the lanes work in each body's own frame, where inertias are constant (Featherstone
//! 2008, tables 5.1 and 7.1; Pinocchio's `rnea`/`aba`). Each body's *lane frame* is its joint
//! frame turned by a constant rotation `Q_b` with `Q_b e_z = a_b` (the joint axis), so that
//! every joint moves about or along its own z: `S = (0; e_z)` (revolute) or `(e_z; 0)`
//! (prismatic). The placement of body b in its parent's lane frame is
//!
//! ```text
//! X_b(q) = (R_t, p_t) · J_z(q),   R_t = Q_pᵀ R_pj Q_b,  p_t = Q_pᵀ t_pj   (constants, plan)
//! revolute:  E = R_t Rz(q) (columns c r0 + s r1, −s r0 + c r1, r2),  p = p_t
//! prismatic: E = R_t,  p = p_t + q r2
//! ```
//!
//! RNEA (v_0 = 0, a_0 = (−g, 0) in the world):
//!
//! ```text
//! v_b = X_b v_p + S q̇_b,   a_b = X_b a_p + S q̈_b + v_b × S q̇_b,   f_b = I_b a_b + v_b ×* I_b v_b
//! τ_b = Sᵀ f_b + I_a q̈_b,   f_p += X_bᵀ f_b
//! ```
//!
//! ABA: pass 1 `v_b`, `c_b = v_b × S q̇_b`, `I^A_b = I_b`, `p^A_b = v_b ×* I_b v_b`; pass 2 (leaves
//! first) `U = I^A S`, `D = Sᵀ U + I_a`, `u = τ − Sᵀ p^A`, `I^a = I^A − U Uᵀ/D`,
//! `I^A_p += X_bᵀ I^a X_b`, `p^A_p += X_bᵀ (p^A + I^a c + U u/D)`; pass 3 `a' = X_b a_p + c_b`,
//! `q̈_b = (u − Uᵀ a')/D`, `a_b = a' + S q̈_b`. The spatial algebra is in `algebra.rs`.
//!
//! The results equal [`crate::dynamics::rnea`] / [`crate::dynamics::aba`] to round-off
//! (FMA and the order of the sums differ; the tests compare to 1e-12 relative).
//!
//! # Examples
//!
//! ```
//! use nullspace::dynamics::{self, lanes};
//! use nullspace::{builtin, Data};
//! let model = builtin::load("ur5").unwrap();
//! let plan = lanes::LanePlan::new(&model).unwrap();
//! let mut ws = plan.workspace();
//! let n = 5; // not a multiple of the lanes
//! let q: Vec<f64> = (0..n * 6).map(|i| (i as f64 * 0.37).sin()).collect();
//! let (v, a) = (vec![0.2; n * 6], vec![0.1; n * 6]);
//! let mut tau = vec![0.0; n * 6];
//! lanes::rnea(&plan, &mut ws, &q, &v, &a, &mut tau).unwrap();
//! let mut data = Data::new(&model);
//! let one = dynamics::rnea(&model, &mut data, &q[24..30], &v[24..30], &a[24..30]).unwrap();
//! assert!(tau[24..30].iter().zip(one).all(|(x, y)| (x - y).abs() < 1e-9 * (1.0 + y.abs())));
//! ```

mod aba;
mod algebra;
mod plan;
mod rnea;

pub use aba::aba;
pub use plan::{LanePlan, LaneWorkspace};
pub use rnea::rnea;

use crate::{Error, NumericError, Result};

/// One lane vector: [`LANES`] f64, one per state.
#[cfg(target_feature = "avx512f")]
pub(crate) type V = wide::f64x8;
/// One lane vector: [`LANES`] f64, one per state.
#[cfg(not(target_feature = "avx512f"))]
pub(crate) type V = wide::f64x4;

/// The number of states one pass evaluates: 8 when compiled for AVX-512, otherwise 4 (AVX2
/// registers, or two SSE2 registers each in the portable build).
///
/// ```
/// assert!(nullspace::dynamics::lanes::LANES == 4 || nullspace::dynamics::lanes::LANES == 8);
/// ```
#[cfg(target_feature = "avx512f")]
pub const LANES: usize = 8;
/// The number of states one pass evaluates: 8 when compiled for AVX-512, otherwise 4 (AVX2
/// registers, or two SSE2 registers each in the portable build).
///
/// ```
/// assert!(nullspace::dynamics::lanes::LANES == 4 || nullspace::dynamics::lanes::LANES == 8);
/// ```
#[cfg(not(target_feature = "avx512f"))]
pub const LANES: usize = 4;

/// The number of rows of `width` in `values` (`what` names it in the error).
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

/// Loads rows `r0 .. r0 + rows` of `x` (rows of `width`) into `out[k]` lane by lane (lane `l`
/// holds row `r0 + min(l, rows − 1)`), after checking that they are finite.
#[inline]
fn load(what: &str, x: &[f64], r0: usize, rows: usize, width: usize, out: &mut [V]) -> Result<()> {
    let block = x.get(r0 * width..(r0 + rows) * width).unwrap_or(&[]);
    if let Some(k) = block.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFinite {
            what: format!("{what} (state {})", r0 + k / width),
            index: k % width,
            value: block[k],
        });
    }
    let last = rows.saturating_sub(1);
    let lane_rows: [&[f64]; LANES] = std::array::from_fn(|l| {
        let r = l.min(last);
        block.get(r * width..(r + 1) * width).unwrap_or(&[])
    });
    if lane_rows.iter().any(|r| r.len() < width) || out.len() < width {
        return Ok(());
    }
    for (i, o) in out.iter_mut().enumerate().take(width) {
        *o = V::new(std::array::from_fn(|l| lane_rows[l][i]));
    }
    Ok(())
}

/// Stores lanes `0 .. rows` of `values` into rows `r0 ..` of `out` (rows of `width`), and
/// fails when a result is not finite (an overflow).
#[inline]
fn store(
    what: &str,
    values: &[V],
    r0: usize,
    rows: usize,
    width: usize,
    out: &mut [f64],
) -> Result<()> {
    let block = out
        .get_mut(r0 * width..(r0 + rows) * width)
        .unwrap_or(&mut []);
    for (l, row) in block.chunks_exact_mut(width.max(1)).enumerate() {
        for (o, v) in row.iter_mut().zip(values) {
            *o = v.as_array()[l];
        }
    }
    match block.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(k) => Err(NumericError::Overflow {
            what: format!("{what} (state {})", r0 + k / width),
            index: k % width,
            value: block[k],
            message: format!(
                "the result is not finite at index {} ({}): the inputs are too large",
                k % width,
                block[k]
            ),
        }
        .into()),
    }
}
