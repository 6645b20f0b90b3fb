//! Random problems for the benchmarks (`nullspace bench --suite sns|ik`, `benches/sns.rs`,
//! `benches/ik.rs`, `examples/ik_bench.rs`) and the comparisons with other libraries, drawn
//! the same way everywhere from a seed.
//!
//! * [`random_sns_stack`]: a stack of n = 7 joints and levels of 6, 3, 1 rows drawn as the
//!   sns_ik harness draws its problems (after sns_ik's unit tests): bounds `q̇_max,j ∈ U(0.5,
//!   5)`, `q̇_min = −q̇_max`, `J ∈ U(−2, 2)`; the targets `ẋ ∈ U(−a, a)` with `a` chosen by
//!   the caller (0.05: the unconstrained solution is inside the box, no joint saturates; 20:
//!   far outside, the levels saturate and scale). For the acceleration level the first level
//!   gets a drift `J̇q̇ ∈ U(−1, 1)` and the bounds `q̈_max ∈ U(1, 3)`.
//! * [`random_pose_problems`]: reachable poses of a frame, the FK of a configuration drawn
//!   uniformly within the position limits, each with a seed q0 drawn the same way
//!   (±π for a joint without limits).
//!
//! # Examples
//!
//! ```
//! use nullspace::redundancy::problems::{random_pose_problems, random_sns_stack};
//! use nullspace::redundancy::sns::SnsVariant;
//! let mut sns = random_sns_stack(&mut nullspace::rng::SplitMix64::new(1), 3, 20.0, false).unwrap();
//! sns.solve(SnsVariant::Optimal).unwrap();
//! assert!(sns.reports()[0].scale < 1.0); // saturating
//! let ur5 = nullspace::builtin::load("ur5").unwrap();
//! let p = random_pose_problems(&ur5, "tool0", 3, 7).unwrap();
//! assert_eq!((p.len(), p[0].q0.len()), (3, 6));
//! ```

use super::bounds::ModelLimits;
use super::sns::SnsSolver;
use crate::kinematics::{forward_kinematics, frame_placement, update_frame_placements};
use crate::rng::SplitMix64;
use crate::spatial::rpy_from_rotation;
use crate::{Data, Model, Result};

/// The row counts of the levels of [`random_sns_stack`].
///
/// ```
/// assert_eq!(nullspace::redundancy::problems::SNS_LEVEL_ROWS, [6, 3, 1]);
/// ```
pub const SNS_LEVEL_ROWS: [usize; 3] = [6, 3, 1];

/// A solver loaded with a random 7-joint stack of `levels` (1..=3) levels of
/// [`SNS_LEVEL_ROWS`] rows, targets in `U(−amplitude, amplitude)`; with `acceleration` the
/// acceleration-level bounds and a drift on the first level (see the [module docs](self)).
///
/// # Errors
///
/// `levels` outside 1..=3, or a non-finite or negative `amplitude`.
///
/// ```
/// use nullspace::redundancy::problems::random_sns_stack;
/// let mut rng = nullspace::rng::SplitMix64::new(2);
/// let mut sns = random_sns_stack(&mut rng, 1, 0.05, true).unwrap();
/// sns.solve(nullspace::redundancy::sns::SnsVariant::Optimal).unwrap();
/// assert_eq!(sns.levels(), 1);
/// assert!(random_sns_stack(&mut rng, 4, 0.05, false).is_err());
/// ```
pub fn random_sns_stack(
    rng: &mut SplitMix64,
    levels: usize,
    amplitude: f64,
    acceleration: bool,
) -> Result<SnsSolver> {
    if !((1..=3).contains(&levels) && amplitude >= 0.0 && amplitude.is_finite()) {
        return Err(crate::Error::OutOfRange {
            what: "random SNS stack".into(),
            message: format!(
                "levels must be 1..=3 and the amplitude finite ≥ 0, got {levels}, {amplitude}"
            ),
        });
    }
    let n = 7;
    let mut sns = SnsSolver::new(n, 6, levels)?;
    let (a, b) = if acceleration { (1.0, 3.0) } else { (0.5, 5.0) };
    let hi: Vec<f64> = (0..n).map(|_| rng.uniform(a, b)).collect();
    let lo: Vec<f64> = hi.iter().map(|h| -h).collect();
    sns.set_bounds(&lo, &hi)?;
    for (k, &m) in SNS_LEVEL_ROWS.iter().take(levels).enumerate() {
        let j: Vec<f64> = (0..m * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let dx: Vec<f64> = (0..m).map(|_| rng.uniform(-amplitude, amplitude)).collect();
        if acceleration && k == 0 {
            let drift: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect();
            sns.push_level_with_drift(&j, &dx, &drift)?;
        } else {
            sns.push_level(&j, &dx)?;
        }
    }
    Ok(sns)
}

/// One IK problem of [`random_pose_problems`].
///
/// ```
/// let ur5 = nullspace::builtin::load("ur5").unwrap();
/// let p = &nullspace::redundancy::problems::random_pose_problems(&ur5, "tool0", 1, 1).unwrap()[0];
/// assert_eq!((p.q_target.len(), p.target.len()), (6, 6));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PoseProblem {
    /// The configuration the target was made from.
    pub q_target: Vec<f64>,
    /// The frame's pose at `q_target`: x, y, z (m), roll, pitch, yaw (rad; R = Rz Ry Rx).
    pub target: [f64; 6],
    /// The seed of the solve.
    pub q0: Vec<f64>,
}

/// `n` reachable poses of `frame`: per problem a configuration uniform within the position
/// limits (±π for unlimited coordinates), its FK, and a seed drawn the same way, from `seed`.
///
/// # Errors
///
/// An unknown frame; a numerical failure of the kinematics.
///
/// ```
/// let panda = nullspace::builtin::description("panda").unwrap().description
///     .lock("panda_finger_joint1", 0.0).build().unwrap();
/// let p = nullspace::redundancy::problems::random_pose_problems(&panda, "panda_hand", 20, 3).unwrap();
/// let (lo, hi) = (-3.0718, -0.0698); // panda_joint4
/// assert!(p.iter().all(|p| p.q_target[3] >= lo && p.q_target[3] <= hi && p.q0[3] >= lo));
/// assert!(nullspace::redundancy::problems::random_pose_problems(&panda, "nope", 1, 3).is_err());
/// ```
pub fn random_pose_problems(
    model: &Model,
    frame: &str,
    n: usize,
    seed: u64,
) -> Result<Vec<PoseProblem>> {
    let f = model.frame_id(frame)?;
    let limits = ModelLimits::from_model(model);
    let mut rng = SplitMix64::new(seed);
    let draw = |rng: &mut SplitMix64| -> Vec<f64> {
        limits
            .q_min
            .iter()
            .zip(&limits.q_max)
            .map(|(&a, &b)| {
                if a.is_finite() && b.is_finite() {
                    rng.uniform(a, b)
                } else {
                    rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)
                }
            })
            .collect()
    };
    let mut data = Data::new(model);
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let q_target = draw(&mut rng);
        let q0 = draw(&mut rng);
        forward_kinematics(model, &mut data, &q_target)?;
        update_frame_placements(model, &mut data)?;
        let x = frame_placement(model, &data, f)?;
        let rpy = rpy_from_rotation(&x.rotation);
        let t = &x.translation;
        out.push(PoseProblem {
            q_target,
            target: [t.x, t.y, t.z, rpy[0], rpy[1], rpy[2]],
            q0,
        });
    }
    Ok(out)
}
