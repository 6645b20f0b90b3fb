//! The planar joint's configuration space SE(2), as `(x, y, cos θ, sin θ)` with the velocity
//! `(vx, vy, ω)` the child's twist in its own frame (Pinocchio's `JointModelPlanar` and
//! `SpecialEuclideanOperationTpl<2>`): the child moves in the joint frame's xy-plane and
//! turns about its z axis, `M_J(q) = (Rz(θ), (x, y, 0))`.
//!
//! ```text
//! integrate(q, v)    = M(q) · exp(v)          exp(vx, vy, ω) = (Rz(ω), V(ω) (vx, vy))
//! difference(q0, q1) = log(M(q0)⁻¹ · M(q1))    log(Rz(θ), p) = (V(θ)⁻¹ p, θ)
//! V(θ) = [[sin θ/θ, −(1 − cos θ)/θ], [(1 − cos θ)/θ, sin θ/θ]]
//! V(θ)⁻¹ = [[a, θ/2], [−θ/2, a]],  a = (θ/2) cot(θ/2)
//! ```
//!
//! (Solà, Deray, Atchuthan 2018, §9 and appendix C). Slices are read with missing entries as
//! 0, so nothing here panics.

use nalgebra::Matrix3;

/// Below this angle (rad), `V` and `V⁻¹` use their Taylor series.
const SMALL: f64 = 1e-4;

#[inline(always)]
fn get(x: &[f64], i: usize) -> f64 {
    x.get(i).copied().unwrap_or(0.0)
}

/// `(cos θ, sin θ)` of a configuration, normalised (`(1, 0)` for a zero pair).
#[inline(always)]
pub(crate) fn cos_sin(q: &[f64]) -> (f64, f64) {
    let (c, s) = (get(q, 2), get(q, 3));
    let n = (c * c + s * s).sqrt();
    if n > 0.0 { (c / n, s / n) } else { (1.0, 0.0) }
}

/// The rotation `Rz(θ)` of a configuration.
#[inline(always)]
pub(crate) fn rotation(q: &[f64]) -> Matrix3<f64> {
    let (c, s) = cos_sin(q);
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// `V(θ) (x, y)`.
fn v_times(t: f64, x: f64, y: f64) -> (f64, f64) {
    let (a, b) = if t.abs() < SMALL {
        (1.0 - t * t / 6.0, t / 2.0 - t * t * t / 24.0)
    } else {
        (t.sin() / t, (1.0 - t.cos()) / t)
    };
    (a * x - b * y, b * x + a * y)
}

/// `V(θ)⁻¹ (x, y)`.
fn v_inverse_times(t: f64, x: f64, y: f64) -> (f64, f64) {
    let h = 0.5 * t;
    let a = if t.abs() < SMALL {
        1.0 - t * t / 12.0
    } else {
        h / h.tan()
    };
    (a * x + h * y, -h * x + a * y)
}

/// `out = q ⊕ v` on SE(2).
pub(crate) fn integrate(q: &[f64], v: &[f64], out: &mut [f64]) {
    let (c0, s0) = cos_sin(q);
    let w = get(v, 2);
    let (dx, dy) = v_times(w, get(v, 0), get(v, 1));
    let (sw, cw) = w.sin_cos();
    let (c1, s1) = (c0 * cw - s0 * sw, s0 * cw + c0 * sw);
    let n = (c1 * c1 + s1 * s1).sqrt();
    let values = [
        get(q, 0) + c0 * dx - s0 * dy,
        get(q, 1) + s0 * dx + c0 * dy,
        c1 / n,
        s1 / n,
    ];
    for (o, x) in out.iter_mut().zip(values) {
        *o = x;
    }
}

/// `out = q1 ⊖ q0` on SE(2) (the angle on the shortest arc, within [−π, π]).
pub(crate) fn difference(q0: &[f64], q1: &[f64], out: &mut [f64]) {
    let (c0, s0) = cos_sin(q0);
    let (c1, s1) = cos_sin(q1);
    let t = (c0 * s1 - s0 * c1).atan2(c0 * c1 + s0 * s1);
    let (px, py) = (get(q1, 0) - get(q0, 0), get(q1, 1) - get(q0, 1));
    // R0ᵀ (p1 − p0)
    let (lx, ly) = (c0 * px + s0 * py, -s0 * px + c0 * py);
    let (vx, vy) = v_inverse_times(t, lx, ly);
    for (o, x) in out.iter_mut().zip([vx, vy, t]) {
        *o = x;
    }
}

/// A random configuration: x and y uniformly in `[lower, upper]`, θ uniformly in [−π, π].
pub(crate) fn random(rng: &mut crate::rng::SplitMix64, lower: f64, upper: f64, out: &mut [f64]) {
    for o in out.iter_mut().take(2) {
        *o = if upper > lower {
            rng.uniform(lower, upper)
        } else {
            lower
        };
    }
    let (s, c) = rng
        .uniform(-std::f64::consts::PI, std::f64::consts::PI)
        .sin_cos();
    if let Some(o) = out.get_mut(2..4) {
        o.copy_from_slice(&[c, s]);
    }
}

/// The planar joint (URDF `planar`; Pinocchio's `JointModelPlanar`):
/// `M_J(q) = (Rz(θ), (x, y, 0))`, `S = [e_x e_y 0; 0 0 e_z]` in the child frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Planar;

impl super::Kind for Planar {
    const NAME: &'static str = "planar";
    const NQ: usize = 4;
    const NV: usize = 3;
    const Q_NAMES: &'static [&'static str] = &["x", "y", "cos", "sin"];
    const V_NAMES: &'static [&'static str] = &["vx", "vy", "w"];
    const UNIT_PART: Option<(usize, usize, &'static str)> = Some((2, 2, "the pair (cos θ, sin θ)"));
    const RIGID_MOTION: bool = true;
    const AXIS_SHOWN: bool = true;

    #[inline(always)]
    fn column_is_rotational(&self, k: usize) -> bool {
        k >= 2
    }

    fn motion_subspace(&self, k: usize) -> [f64; 6] {
        if k < 2 {
            super::column(super::unit(k), [0.0; 3])
        } else {
            super::column([0.0; 3], super::unit(2))
        }
    }

    #[inline(always)]
    fn apply(
        &self,
        m: &mut crate::spatial::Transform,
        q: &[f64],
        axes: &mut [nalgebra::Vector3<f64>],
    ) {
        let p = nalgebra::Vector3::new(get(q, 0), get(q, 1), 0.0);
        m.translation += crate::spatial::transform::mul_mv(&m.rotation, &p);
        let r = &mut m.rotation;
        *r = crate::spatial::transform::mul_mm(r, &rotation(q));
        // S = [e_x e_y 0; 0 0 e_z] in the child frame
        super::child_axes(r, 3, axes);
    }

    fn integrate(&self, q: &[f64], v: &[f64], out: &mut [f64]) {
        integrate(q, v, out);
    }

    fn difference(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) {
        difference(q0, q1, out);
    }

    fn neutral(&self, out: &mut [f64]) {
        for (o, x) in out.iter_mut().zip([0.0, 0.0, 1.0, 0.0]) {
            *o = x;
        }
    }

    fn random(&self, rng: &mut crate::rng::SplitMix64, lower: f64, upper: f64, out: &mut [f64]) {
        random(rng, lower, upper, out);
    }

    /// `ad_δ v` on se(2): `(−φ u_y + ρ_y w, φ u_x − ρ_x w, 0)`.
    fn ad(&self, d: &[f64], v: &[f64], out: &mut [f64; 6]) {
        let (rx, ry, phi) = (get(d, 0), get(d, 1), get(d, 2));
        let (ux, uy, w) = (get(v, 0), get(v, 1), get(v, 2));
        *out = [-phi * uy + ry * w, phi * ux - rx * w, 0.0, 0.0, 0.0, 0.0];
    }
}
