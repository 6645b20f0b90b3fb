//! Spatial vectors in the WORLD convention, for the dynamics kernels: the public
//! [`crate::spatial::Motion`] and [`crate::spatial::Force`], and the world form of the one
//! inertia type [`crate::spatial::SpatialInertia`] (`WorldInertia`, in `spatial/inertia.rs`).
//!
//! Every spatial quantity here is expressed in world axes at the world origin (Featherstone,
//! *Rigid Body Dynamics Algorithms*, 2008, §2; Pinocchio's `WORLD` convention), ordered
//! `[linear; angular]`:
//!
//! * a motion `m = (v, ω)`: `v` is the velocity of the body point passing through the world
//!   origin, `ω` the angular velocity;
//! * a force `f = (n, τ)`: `n` the resultant, `τ` the moment about the world origin.
//!
//! Cross products: `m × m' = (ω × v' + v × ω', ω × ω')` and
//! `m ×* f = (ω × n, ω × τ + v × n)`; the pairing `m · f = v·n + ω·τ` is the power.
//!
//! Since the frame is fixed, a body's inertia in it changes with the configuration but
//! composite and articulated inertias are plain sums, with no transforms between bodies.

pub(crate) use crate::spatial::WorldInertia;
pub(crate) use crate::spatial::motion::fma;
pub(crate) use crate::spatial::{Force, Motion};
use nalgebra::Matrix6;

/// `M · s` for a 6×6 matrix and a motion, as a force.
#[inline(always)]
pub(crate) fn mat6_apply(m: &Matrix6<f64>, s: &Motion) -> Force {
    Force::from6(&(m * s.to6()))
}
