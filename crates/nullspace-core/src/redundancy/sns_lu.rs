//! The first SNS level of m = n − 1 rows (a 6-row task on 7 joints) in fixed-size,
//! stack-allocated arrays for n ≤ 8: the LU factorisation with partial pivoting of the
//! transpose, `P Jᵀ = L U` (L n×m unit lower trapezoidal, U m×m upper; Golub & Van Loan,
//! *Matrix Computations*, 4th ed., Alg. 3.4.1), so `J = Uᵀ Lᵀ P`. With w = P x:
//!
//! ```text
//! null vector:        Lᵀ w = 0,  w_m = 1        (back substitution), z = Pᵀw / ‖w‖
//! particular solution: Uᵀ y = e, Lᵀ w = y, w_m = 0,  x = Pᵀ w
//! minimum norm:       a = x − (zᵀx) z = J⁺ e    (J⁺ e is the solution orthogonal to z)
//! ```
//!
//! and the same for the drift's `e_fix` (b = J⁺ e_fix). One pass gives z, a and b: e (and
//! e_fix) are eliminated as two more rows that are never pivots, which is the forward
//! substitution `Uᵀ y = e` with the same operations in the same order; the pivoting swaps the
//! entries of an index permutation, not the rows (each row is reached through it), and the
//! pivot is picked by a tree of compares (the first of equal candidates, as a scan). The whole
//! level costs n − 1 divisions and one square root; `J q0` is skipped when q0 = 0 (it is +0
//! exactly). N is the joint count at compile time: every loop has a constant trip count, so
//! it unrolls and its bounds checks go.

/// Relative size (to the largest |J_ij|) below which a pivot sends the level to the
/// general path (a rank-deficient or ill-conditioned J).
pub(super) const PIVOT_FLOOR: f64 = 1e-7;

/// Rows of the working arrays: N ≤ 8 joints, the rows reached through a permutation and
/// `& 7` (no bounds check, no `% N`): the pivoting swaps indices, not rows.
const ROWS: usize = 8;

/// What [`factor_and_solve`] gives, in the first N entries: the unit null vector z of J,
/// `a = J⁺ e` and `b = J⁺ e_fix` (zero without a drift).
pub(super) struct OneFreedom {
    pub z: [f64; ROWS],
    pub a: [f64; ROWS],
    pub b: [f64; ROWS],
}

impl OneFreedom {
    /// All zero.
    pub(super) fn new() -> Self {
        OneFreedom {
            z: [0.0; ROWS],
            a: [0.0; ROWS],
            b: [0.0; ROWS],
        }
    }
}

/// The first level `J δ = s e + e_fix` with J of N − 1 rows (row-major in `jk`), `e = ẋ − J q0`
/// without a drift (`e_fix = 0`), `e = ẋ`, `e_fix = −d − J q0` with one (`D` = a drift is
/// given in `drift`), into `out`. False when a pivot is below [`PIVOT_FLOOR`] or not finite,
/// N is not in 2..=8, or a slice is too short (`out` is then not to be read).
#[inline(always)]
pub(super) fn factor_and_solve<const N: usize, const D: bool>(
    jk: &[f64],
    xk: &[f64],
    drift: &[f64],
    q0: &[f64],
    out: &mut OneFreedom,
) -> bool {
    if !(2..=ROWS).contains(&N) {
        return false;
    }
    let m = N - 1;
    let Some(q0) = q0.get(..N) else {
        return false;
    };
    // q0 = 0 (a box around 0, every sns_ik problem): J q0 = +0 exactly, skipped
    let q_zero = q0.iter().all(|&v| v == 0.0);
    // t[perm[i]] = column of joint i of J (entries 0..m), rows reached through `perm`
    let mut t = [[0.0f64; N]; ROWS];
    let (mut e, mut f) = ([0.0f64; N], [0.0f64; N]);
    let mut big = [0.0f64; N];
    for i in 0..m {
        let Some(row) = jk.get(i * N..(i + 1) * N) else {
            return false;
        };
        let (Some(&x), Some(&d)) = (xk.get(i), if D { drift.get(i) } else { Some(&0.0) }) else {
            return false;
        };
        for j in 0..N {
            t[j][i] = row[j];
            // a compare, not f64::max (finite input: no NaN to propagate)
            let v = row[j].abs();
            big[j] = if v > big[j] { v } else { big[j] };
        }
        let jq = if q_zero {
            0.0
        } else {
            let mut jq = 0.0;
            for j in 0..N {
                jq += row[j] * q0[j];
            }
            jq
        };
        if D {
            (e[i], f[i]) = (x, -d - jq);
        } else {
            e[i] = x - jq;
        }
    }
    let big = big.iter().fold(0.0f64, |b, &v| if v > b { v } else { b });
    let mut perm = [0usize; ROWS];
    for (c, p) in perm.iter_mut().enumerate() {
        *p = c;
    }
    let floor = PIVOT_FLOOR * big;
    // each step with its column k a literal, so that every loop inside has a constant trip
    // count and unrolls (the steps beyond m fold away)
    macro_rules! unrolled {
        ($k:ident => $body:expr; $($lit:literal)*) => {
            $( if $lit < m {
                let $k: usize = $lit;
                if !$body {
                    return false;
                }
            } )*
        };
    }
    // with Uᵀ y = e (and e_fix) solved alongside, in place: y = e after the last step
    unrolled!(k => eliminate::<N, D>(k, &mut t, &mut perm, [&mut e, &mut f], floor); 0 1 2 3 4 5 6 7);
    // Lᵀ w = 0 (w_m = 1) and Lᵀ w = y (w_m = 0), backward; L[i][k] = t[perm[i]][k], i > k
    let (mut wz, mut wa, mut wb) = ([0.0f64; N], [0.0f64; N], [0.0f64; N]);
    wz[m] = 1.0;
    let mut w = [&mut wz, &mut wa, &mut wb];
    unrolled!(k => backward::<N, D>(k, &t, &perm, &e, &f, &mut w); 7 6 5 4 3 2 1 0);
    for c in 0..N {
        let j = perm[c] & 7;
        (out.z[j], out.a[j]) = (wz[c], wa[c]);
        if D {
            out.b[j] = wb[c];
        }
    }
    let mut nz = 0.0;
    for v in &out.z[..N] {
        nz += v * v;
    }
    let inv = 1.0 / nz.sqrt();
    let (mut ca, mut cb) = (0.0, 0.0);
    for j in 0..N {
        out.z[j] *= inv;
        ca += out.z[j] * out.a[j];
        if D {
            cb += out.z[j] * out.b[j];
        }
    }
    for j in 0..N {
        out.a[j] -= ca * out.z[j];
        if D {
            out.b[j] -= cb * out.z[j];
        }
    }
    true
}

/// Step k of the elimination: the pivot of column k (the largest |t[perm[i]][k]|, i ≥ k, the
/// first of equals, by a tree of compares without branches), the swap of the permutation's
/// entries (the rows stay where they are and keep their multipliers, stored below the
/// diagonal as LAPACK's getrf), the multipliers and the update of the rows below. e (and
/// e_fix) are updated as two more rows that are never pivots: their multipliers are the
/// forward substitution of `Uᵀ y = e` (`y_k = (e_k − Σ_{c<k} U[c][k] y_c) / U[k][k]`, the
/// same operations in the same order as the row-by-row substitution). False when the pivot is
/// below `floor` or not finite.
#[inline(always)]
fn eliminate<const N: usize, const D: bool>(
    k: usize,
    t: &mut [[f64; N]; ROWS],
    perm: &mut [usize; ROWS],
    ef: [&mut [f64; N]; 2],
    floor: f64,
) -> bool {
    let m = N - 1;
    // candidates k..N as a tree: (value, position) pairs merged at strides 1, 2, 4
    let (mut v, mut at) = ([0.0f64; ROWS], [0usize; ROWS]);
    for i in k..N {
        (v[i], at[i]) = (t[perm[i] & 7][k].abs(), i);
    }
    for stride in [1, 2, 4] {
        let mut i = k;
        while i + stride < N {
            let j = i + stride;
            let better = v[j] > v[i];
            v[i] = if better { v[j] } else { v[i] };
            at[i] = if better { at[j] } else { at[i] };
            i += 2 * stride;
        }
    }
    let (best, pk) = (v[k], at[k]);
    if !(best > floor) || !best.is_finite() {
        return false;
    }
    perm.swap(k, pk & 7);
    let urow = t[perm[k] & 7];
    let inv = 1.0 / urow[k];
    for i in k + 1..N {
        let row = &mut t[perm[i] & 7];
        let l = row[k] * inv;
        row[k] = l;
        for c in k + 1..m {
            row[c] -= l * urow[c];
        }
    }
    for (r, row) in ef.into_iter().enumerate() {
        if r == 1 && !D {
            break;
        }
        let l = row[k] * inv;
        row[k] = l;
        for c in k + 1..m {
            row[c] -= l * urow[c];
        }
    }
    true
}

/// Row k of `Lᵀ w = 0` (w_m = 1), `Lᵀ w = y` and, with a drift, `Lᵀ w = y_f` (w_m = 0),
/// backward, into `w = [w_z, w_a, w_b]`.
#[inline(always)]
fn backward<const N: usize, const D: bool>(
    k: usize,
    t: &[[f64; N]; ROWS],
    perm: &[usize; ROWS],
    e: &[f64; N],
    f: &[f64; N],
    w: &mut [&mut [f64; N]; 3],
) -> bool {
    let m = N - 1;
    let (mut sz, mut sa, mut sb) = (-t[perm[m] & 7][k], e[k], f[k]);
    for i in k + 1..m {
        let l = t[perm[i] & 7][k];
        sz -= l * w[0][i];
        sa -= l * w[1][i];
        if D {
            sb -= l * w[2][i];
        }
    }
    (w[0][k], w[1][k], w[2][k]) = (sz, sa, sb);
    true
}
