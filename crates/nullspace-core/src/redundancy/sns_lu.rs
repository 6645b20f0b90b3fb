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
//! e_fix) are eliminated alongside, which is the forward substitution `Uᵀ y = e` with the
//! same operations in the same order.
//!
//! The layout is for latency (the level is a chain of n − 1 dependent steps): `t[c]` holds
//! row c of J with the joints in its 8 lanes, so a step updates whole lanes of every row of
//! J at once; no row moves: the rows of Jᵀ that are already pivots are a bit mask, and the
//! pivot (the largest |entry| of the others, the first of equals) is found by a tree of
//! compares. The back substitution subtracts the entry found last last (one product and
//! one difference per step on its chain), and the norms and projections are taken in the
//! order of the pivots (the permutation is applied once, on the way out, by gathering into
//! the joints' order: whole arrays, not scattered stores that wider loads would wait on) by
//! pairwise sums:
//! `a = w_a − (w_z·w_a / ‖w_z‖²) w_z`, `z = w_z / ‖w_z‖`, and `1/z_j = ‖w_z‖ · (1/w_zj)`
//! for the LP (its divisions start before the norm is known). The whole level costs
//! 2n + 1 divisions and one square root; `J q0` is skipped when q0 = 0 (it is +0 exactly).
//! The box of δ is tested on a as it is formed (a inside it is the LP's optimum: the caller
//! then skips the LP).
//! N is the joint count at compile time: every loop has a constant trip count, so it
//! unrolls and its bounds checks go.

/// Relative size (to the largest |J_ij|) below which a pivot sends the level to the
/// general path (a rank-deficient or ill-conditioned J).
pub(super) const PIVOT_FLOOR: f64 = 1e-7;

/// Lanes of the working arrays: N ≤ 8 joints (indices are kept in range by `& 7`).
const ROWS: usize = 8;

/// What [`factor_and_solve`] gives, in the first N entries: `a = J⁺ e`, `b = J⁺ e_fix`
/// (zero without a drift), the unit null vector z of J and `iz = 1/z` (entrywise; ±∞ where
/// z_j = 0).
pub(super) struct OneFreedom {
    pub z: [f64; ROWS],
    pub a: [f64; ROWS],
    pub b: [f64; ROWS],
    pub iz: [f64; ROWS],
}

impl OneFreedom {
    /// All zero.
    pub(super) fn new() -> Self {
        OneFreedom {
            z: [0.0; ROWS],
            a: [0.0; ROWS],
            b: [0.0; ROWS],
            iz: [0.0; ROWS],
        }
    }
}

/// The first level `J δ = s e + e_fix` with J of N − 1 rows (row-major in `jk`), `e = ẋ − J q0`
/// without a drift (`e_fix = 0`), `e = ẋ`, `e_fix = −d − J q0` with one (`D` = a drift is
/// given in `drift`), into `out`; `Some(fits)`, `fits` telling whether `lo ≤ a ≤ hi` holds for
/// every joint, `box_d = [lo, hi]` (false when `box_d` is empty: the level fits, s = 1, t = 0,
/// and the caller skips the LP). None
/// when a pivot is below [`PIVOT_FLOOR`] or not finite, N is not in 2..=8, or a slice is too
/// short (`out` is then not to be read).
#[inline(always)]
pub(super) fn factor_and_solve<const N: usize, const D: bool>(
    jk: &[f64],
    xk: &[f64],
    drift: &[f64],
    q0: &[f64],
    box_d: [&[f64]; 2],
    out: &mut OneFreedom,
) -> Option<bool> {
    if !(2..=ROWS).contains(&N) {
        return None;
    }
    let m = N - 1;
    let q0 = q0.get(..N)?;
    // q0 = 0 (a box around 0, every sns_ik problem): J q0 = +0 exactly, skipped
    let q_zero = q0.iter().all(|&v| v == 0.0);
    // t[c][j] = J[c][j]: row c of J (c < m), the joints in the lanes
    let mut t = [[0.0f64; ROWS]; ROWS];
    let (mut e, mut f) = ([0.0f64; ROWS], [0.0f64; ROWS]);
    let mut big = [0.0f64; ROWS];
    for i in 0..m {
        let row = jk.get(i * N..(i + 1) * N)?;
        let (Some(&x), Some(&d)) = (xk.get(i), if D { drift.get(i) } else { Some(&0.0) }) else {
            return None;
        };
        for j in 0..N {
            t[i][j] = row[j];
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
    let floor = PIVOT_FLOOR * big;
    // bit j set: row j of Jᵀ (joint j) is a pivot; piv[k] = the joint of step k
    let mut used = 0u32;
    let mut piv = [0usize; ROWS];
    // each step with its column k a literal, so that every loop inside has a constant trip
    // count and unrolls (the steps beyond m fold away)
    macro_rules! unrolled {
        ($k:ident => $body:expr; $($lit:literal)*) => {
            $( if $lit < m {
                let $k: usize = $lit;
                if !$body {
                    return None;
                }
            } )*
        };
    }
    // with Uᵀ y = e (and e_fix) solved alongside, in place: y = e after the last step
    let mut ef = [&mut e, &mut f];
    unrolled!(k => eliminate::<N, D>(k, &mut t, &mut used, &mut piv, &mut ef, floor); 0 1 2 3 4 5 6 7);
    // the joint never a pivot comes last
    piv[m] = ((!used) & ((1u32 << N) - 1)).trailing_zeros() as usize & 7;
    // Lᵀ w = 0 (w_m = 1) and Lᵀ w = y (w_m = 0), backward; L[i][k] = t[k][piv[i]], i > k
    let (mut wz, mut wa, mut wb) = ([0.0f64; N], [0.0f64; N], [0.0f64; N]);
    wz[m] = 1.0;
    let mut w = [&mut wz, &mut wa, &mut wb];
    unrolled!(k => backward::<N, D>(k, &t, &piv, &e, &f, &mut w); 7 6 5 4 3 2 1 0);
    // in the order of the pivots (a permutation of the joints): ‖w_z‖², w_z·w_a, w_z·w_b
    let nz = pairwise::<N>(&wz, &wz);
    let inv_nz = 1.0 / nz;
    let ga = pairwise::<N>(&wz, &wa) * inv_nz;
    let gb = if D {
        pairwise::<N>(&wz, &wb) * inv_nz
    } else {
        0.0
    };
    // into the joints' order by gathering (pos[j]: the step whose pivot is joint j): the
    // outputs are written whole, not scattered, and the box is tested on them as they are
    // formed
    let mut pos = [0usize; ROWS];
    for c in 0..N {
        pos[piv[c] & 7] = c;
    }
    let (lo, hi) = (box_d[0].get(..N), box_d[1].get(..N));
    let mut fits = lo.is_some() && hi.is_some();
    let (lo, hi) = (lo.unwrap_or(&[]), hi.unwrap_or(&[]));
    let mut kept = [0.0f64; ROWS];
    for j in 0..N {
        let c = pos[j].min(N - 1);
        let w = wz[c];
        let a = wa[c] - ga * w;
        kept[j] = w;
        out.a[j] = a;
        if let (Some(&l), Some(&h)) = (lo.get(j), hi.get(j)) {
            fits &= (l <= a) & (a <= h);
        }
        if D {
            out.b[j] = wb[c] - gb * w;
        }
    }
    // z = w_z / ‖w_z‖ and 1/z_j = ‖w_z‖ · (1/w_zj), in joint order (formed here even when a
    // fits: formed only after the caller's test, they start late on the LP's path, measured
    // slower there)
    let norm = nz.sqrt();
    let inv = 1.0 / norm;
    for j in 0..N.min(ROWS) {
        let w = kept[j];
        out.z[j] = w * inv;
        out.iz[j] = norm * (1.0 / w);
    }
    Some(fits)
}

/// `Σ x_i y_i` by pairs (a tree of depth 3 for N ≤ 8).
#[inline(always)]
fn pairwise<const N: usize>(x: &[f64; N], y: &[f64; N]) -> f64 {
    let mut p = [0.0f64; ROWS];
    for i in 0..N {
        p[i] = x[i] * y[i];
    }
    for half in [4, 2, 1] {
        for i in 0..half {
            p[i] += p[i + half];
        }
    }
    p[0]
}

/// Step k of the elimination: the pivot of column k of Jᵀ (the largest |t[k][j]| over the
/// joints j not yet pivots, the first of equals, by a tree of compares), its joint marked in
/// `used`, the multipliers `l_j = t[k][j] / pivot` stored in `t[k]` (as LAPACK's getrf keeps
/// them below the diagonal) and every later row updated, `t[c] −= l · t[c][pivot]`, for
/// all lanes at once (the lanes of the pivots are not read again). e (and e_fix) are
/// updated as one more column that is never a pivot: its multipliers are the forward
/// substitution of `Uᵀ y = e` (`y_k = (e_k − Σ_{c<k} U[c][k] y_c) / U[k][k]`, the same
/// operations in the same order as the row-by-row substitution). False when the pivot is
/// below `floor` or not finite.
#[inline(always)]
fn eliminate<const N: usize, const D: bool>(
    k: usize,
    t: &mut [[f64; ROWS]; ROWS],
    used: &mut u32,
    piv: &mut [usize; ROWS],
    ef: &mut [&mut [f64; ROWS]; 2],
    floor: f64,
) -> bool {
    let m = N - 1;
    let col = t[k];
    // candidates as a tree: (|value|, joint, value) merged at strides 4, 2, 1; the pivots
    // and the padding never win (−1)
    let (mut v, mut at, mut sv) = ([-1.0f64; ROWS], [0usize; ROWS], [0.0f64; ROWS]);
    for j in 0..ROWS {
        let free = j < N && (*used >> j) & 1 == 0;
        (v[j], at[j], sv[j]) = (if free { col[j].abs() } else { -1.0 }, j, col[j]);
    }
    for half in [4, 2, 1] {
        for i in 0..half {
            let j = i + half;
            // the later candidate only when strictly larger: the first of equals
            let better = v[j] > v[i];
            v[i] = if better { v[j] } else { v[i] };
            at[i] = if better { at[j] } else { at[i] };
            sv[i] = if better { sv[j] } else { sv[i] };
        }
    }
    let (best, pk) = (v[0], at[0] & 7);
    if !(best > floor) || !best.is_finite() {
        return false;
    }
    piv[k] = pk;
    *used |= 1 << pk;
    let inv = 1.0 / sv[0];
    let mut l = [0.0f64; ROWS];
    for j in 0..ROWS {
        l[j] = col[j] * inv;
    }
    t[k] = l;
    let mut u = [0.0f64; ROWS];
    for c in k + 1..m {
        u[c] = t[c][pk];
        for j in 0..ROWS {
            t[c][j] -= l[j] * u[c];
        }
    }
    for (r, row) in ef.iter_mut().enumerate() {
        if r == 1 && !D {
            break;
        }
        let l = row[k] * inv;
        row[k] = l;
        for c in k + 1..m {
            row[c] -= l * u[c];
        }
    }
    true
}

/// Row k of `Lᵀ w = 0` (w_m = 1), `Lᵀ w = y` and, with a drift, `Lᵀ w = y_f` (w_m = 0),
/// backward, into `w = [w_z, w_a, w_b]`; the entry found last (i = k + 1) is subtracted
/// last, so that one product and one difference follow it on the chain.
#[inline(always)]
fn backward<const N: usize, const D: bool>(
    k: usize,
    t: &[[f64; ROWS]; ROWS],
    piv: &[usize; ROWS],
    e: &[f64; ROWS],
    f: &[f64; ROWS],
    w: &mut [&mut [f64; N]; 3],
) -> bool {
    let m = N - 1;
    let (mut sz, mut sa, mut sb) = (-t[k][piv[m] & 7], e[k], f[k]);
    for i in (k + 1..m).rev() {
        let l = t[k][piv[i] & 7];
        sz -= l * w[0][i];
        sa -= l * w[1][i];
        if D {
            sb -= l * w[2][i];
        }
    }
    (w[0][k], w[1][k], w[2][k]) = (sz, sa, sb);
    true
}
