//! Singularity analysis of a task stack at one configuration.
//!
//! * **Per task**: J, its rank (singular values above `rank_tolerance`), the singular values,
//!   the manipulability `w = √det(J Jᵀ) = Π σ_i` (Yoshikawa 1985), the condition number
//!   `σ_max/σ_min` over its min(m, n) singular values, the task directions that are lost
//!   (left singular vectors of the zero singular values) and the joint motions that leave the
//!   task unchanged (a basis of the null space of J).
//! * **Per level k** (m_k rows): the stacked Jacobian J_k of its tasks, its rank, and the
//!   projected Jacobian `J_k P_{k−1}`, where `P_{k−1}` projects onto the null space of the
//!   levels above. The *freedom left* is `f_k = n − r_{k−1}` with `r_{k−1} = Σ_{j<k} rank(J_j
//!   P_{j−1})` the rank the levels above took (the rank of the stacked J_1 … J_{k−1}); the
//!   *expected rank* is `min(rank J_k, f_k)`. The level's σ_min is [`level_sigma_min`]: the
//!   smallest of the `min(m_k, f_k)` largest singular values of `J_k P_{k−1}` — the same number
//!   the priority solver reports and damps with ([`crate::redundancy::LevelReport::sigma_min`]).
//!   Its condition number is `κ_k = σ_max(J_k) / σ_min`: the level's σ_min relative to the
//!   scale of its own task.
//! * **The extended Jacobian** `J_E = [J_1; …; J_K]`: its rank and, when square, its
//!   determinant.
//! * **Classification** (the exam's eqs. (1)–(3) in general form; Siciliano & Slotine 1991,
//!   Chiaverini 1997), in this order:
//!   1. `TaskSingular` when some task's J_i loses rank: `rank J_i < min(m_i, n)` (which tasks).
//!   2. `AlgorithmicSingular` when every J_i has full rank but a level cannot be executed
//!      with the freedom the levels above leave: `rank J_k < min(m_k, n)` (its tasks conflict
//!      with each other) or `rank(J_k P_{k−1}) < min(rank J_k, f_k)` (it conflicts with the
//!      levels above; which pairs). For the exam's two tasks this is `det J_E = 0` with J1 and
//!      J2 of full rank, eq. (3). A level with more rows than freedom left (`m_k > f_k`, a
//!      joint-posture task below a pose) is *over-determined*: it is solved in the
//!      least-squares sense inside the null space, and that is not a singularity.
//!   3. `NearSingular` when the configuration is none of these but some task or level is
//!      ill-conditioned relative to its own scale: `σ_min(J_i) < ρ σ_max(J_i)` for a task, or
//!      `σ_min(J_k P_{k−1}) < ρ σ_max(J_k)` for a level with freedom left, ρ =
//!      [`AnalysisSettings::near_singular_ratio`] (default 1e-3: a condition number above
//!      1000, where the exact solution amplifies the task velocity a thousandfold relative to
//!      the task's own gain). A one-row task has κ = 1: its own near-singularity (J shrinking
//!      as a whole) is only seen through the levels below it.
//!   4. `Regular` otherwise.
//!
//! The exact classes (1, 2) use the absolute `rank_tolerance`, so the exam's exactly singular
//! configurations keep their labels; the near-singular class only refines `Regular`.
//!
//! This is analysis, not a control loop: it allocates. Singular values come from the
//! one-sided Jacobi SVD of [`crate::linalg`].
//!
//! # Examples
//!
//! The exam's exercise 1: the three kinds of configuration of the 3R robot with the stack
//! (end-effector position p; height y_a of link 2's tip).
//!
//! ```
//! use nullspace::{builtin, Data, singularity, tasks::{Stack, Task, TaskKind}};
//! use nalgebra::Vector3;
//! let model = builtin::load("planar3r-absolute").unwrap();
//! let p = Task::new("p", TaskKind::Position { frame: model.frame_id("ee").unwrap(), point: Vector3::zeros(), components: vec![0, 1] });
//! let ya = Task::new("y_a", TaskKind::Position { frame: model.frame_id("point_a").unwrap(), point: Vector3::zeros(), components: vec![1] });
//! let stack = Stack::sequential(&model, vec![p, ya]).unwrap();
//! let (mut data, mut state) = (Data::new(&model), stack.state(&model));
//! let mut at = |q: [f64; 3]| {
//!     stack.evaluate(&model, &mut data, &mut state, &q, None).unwrap();
//!     singularity::analyze(&stack, &state, &Default::default()).unwrap()
//! };
//! use singularity::SingularityKind::*;
//! let pi = std::f64::consts::PI;
//! assert_eq!(at([pi / 6.0, 2.0 * pi / 3.0, -pi / 4.0]).classification.kind, Regular);
//! assert_eq!(at([0.0, 0.0, 0.0]).classification.kind, TaskSingular); // stretched: p loses rank
//! assert_eq!(at([0.5, 2.0, pi / 2.0]).classification.kind, AlgorithmicSingular); // link 3 vertical
//! // 3.3e-6 rad from it (the README's tour example): near singular, with its condition number
//! let near = at([0.5236, 2.0944, 1.5708]).classification;
//! assert_eq!((near.kind, near.levels.clone()), (NearSingular, vec![2]));
//! assert!(near.condition_number > 1e5);
//! ```

use crate::linalg::{orthonormal_complement, svd_thin};
use crate::tasks::{Stack, StackState};
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// Settings of the analysis.
///
/// # Examples
///
/// ```
/// let s = nullspace::singularity::AnalysisSettings::default();
/// assert_eq!((s.rank_tolerance, s.near_singular_ratio), (1e-9, 1e-3));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalysisSettings {
    /// Singular values at or below this count as zero (units of J). Default 1e-9: the exam's
    /// exact singularities evaluate to ~1e-16 in double precision.
    pub rank_tolerance: f64,
    /// ρ: a regular configuration is near singular when a task's σ_min is below ρ times its
    /// σ_max, or a level's σ_min (of J_k P_{k−1}) below ρ times σ_max(J_k), i.e. when a
    /// condition number exceeds 1/ρ. Default 1e-3; the exam's 53 regular reference
    /// configurations have ratios of 1.07e-2 and above.
    pub near_singular_ratio: f64,
}

impl Default for AnalysisSettings {
    fn default() -> Self {
        AnalysisSettings {
            rank_tolerance: 1e-9,
            near_singular_ratio: 1e-3,
        }
    }
}

/// The σ_min of a priority level, defined once for the analysis, the solver and every output:
/// the smallest of the `min(rows, freedom)` largest singular values of its projected Jacobian
/// `J_k P_{k−1}` (`singular_values` descending; `freedom` = n − the rank taken by the levels
/// above). A level with more rows than freedom (a posture task below a pose) is measured on
/// the directions it can still move in; a level without freedom left (count 0) has σ_min 0.
///
/// # Examples
///
/// ```
/// use nullspace::singularity::level_sigma_min;
/// // an 8-row posture task with 2 degrees of freedom left: J P has σ = (1, 1, 0, …, 0)
/// let sv = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
/// assert_eq!(level_sigma_min(&sv, 8, 2), 1.0);
/// assert_eq!(level_sigma_min(&[2.0, 0.5], 2, 3), 0.5);
/// assert_eq!(level_sigma_min(&[2.0, 0.5], 2, 0), 0.0);
/// ```
pub fn level_sigma_min(singular_values: &[f64], rows: usize, freedom: usize) -> f64 {
    match rows.min(freedom) {
        0 => 0.0,
        count => singular_values.get(count - 1).copied().unwrap_or(0.0),
    }
}

/// One task at one configuration: `w = √det(J Jᵀ) = Π σ_i`, `κ = σ_max/σ_min`.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, Data, singularity, tasks::{Stack, Task, TaskKind}};
/// use nalgebra::Vector3;
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let p = Task::new("p", TaskKind::Position { frame: model.frame_id("ee").unwrap(), point: Vector3::zeros(), components: vec![0, 1] });
/// let ya = Task::new("y_a", TaskKind::Position { frame: model.frame_id("point_a").unwrap(), point: Vector3::zeros(), components: vec![1] });
/// let stack = Stack::sequential(&model, vec![p, ya]).unwrap();
/// let (mut data, mut state) = (Data::new(&model), stack.state(&model));
/// let mut at = |q: [f64; 3]| {
///     stack.evaluate(&model, &mut data, &mut state, &q, None).unwrap();
///     singularity::analyze(&stack, &state, &Default::default()).unwrap()
/// };
/// let stretched = at([0.0, 0.0, 0.0]);
/// let p = &stretched.tasks[0];
/// assert!(p.is_singular() && p.rank == 1 && p.name == "p");
/// assert_eq!(p.jacobian.shape(), (2, 3));
/// assert!((p.singular_values[0] - 3f64.sqrt()).abs() < 1e-12 && p.singular_values[1] < 1e-12);
/// assert_eq!((p.manipulability, p.condition_number), (0.0, f64::INFINITY));
/// // the tip cannot move along x; two joint motions leave it in place
/// assert!((p.lost_directions[0][0].abs() - 1.0).abs() < 1e-12);
/// assert_eq!(p.null_motions.len(), 2);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TaskAnalysis {
    /// Task name.
    pub name: String,
    /// m×nv Jacobian.
    pub jacobian: DMatrix<f64>,
    /// Rank.
    pub rank: usize,
    /// Singular values, descending (min(m, nv) of them).
    pub singular_values: Vec<f64>,
    /// √det(J Jᵀ) (0 when m > nv or singular).
    pub manipulability: f64,
    /// σ_max / σ_min over its min(m, nv) singular values (∞ when singular).
    pub condition_number: f64,
    /// Unit task-space directions the task cannot move in (m-vectors).
    pub lost_directions: Vec<Vec<f64>>,
    /// An orthonormal basis of the joint motions that leave the task unchanged.
    pub null_motions: Vec<Vec<f64>>,
}

impl TaskAnalysis {
    /// True when the task has lost rank (`rank < min(m, nv)`).
    ///
    /// ```
    /// use nullspace::{builtin, Data, singularity, tasks::{Stack, Task, TaskKind}};
    /// use nalgebra::Vector3;
    /// let model = builtin::load("planar3r-absolute").unwrap();
    /// let p = Task::new("p", TaskKind::Position { frame: model.frame_id("ee").unwrap(), point: Vector3::zeros(), components: vec![0, 1] });
    /// let ya = Task::new("y_a", TaskKind::Position { frame: model.frame_id("point_a").unwrap(), point: Vector3::zeros(), components: vec![1] });
    /// let stack = Stack::sequential(&model, vec![p, ya]).unwrap();
    /// let (mut data, mut state) = (Data::new(&model), stack.state(&model));
    /// let mut at = |q: [f64; 3]| {
    ///     stack.evaluate(&model, &mut data, &mut state, &q, None).unwrap();
    ///     singularity::analyze(&stack, &state, &Default::default()).unwrap()
    /// };
    /// assert!(!at([0.3, 1.2, -0.5]).tasks[0].is_singular());
    /// ```
    pub fn is_singular(&self) -> bool {
        self.rank < self.jacobian.nrows().min(self.jacobian.ncols())
    }
}

/// One priority level: J_k and the projected `J_k P_{k−1}`.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, Data, singularity, tasks::{Stack, Task, TaskKind}};
/// use nalgebra::Vector3;
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let p = Task::new("p", TaskKind::Position { frame: model.frame_id("ee").unwrap(), point: Vector3::zeros(), components: vec![0, 1] });
/// let ya = Task::new("y_a", TaskKind::Position { frame: model.frame_id("point_a").unwrap(), point: Vector3::zeros(), components: vec![1] });
/// let stack = Stack::sequential(&model, vec![p, ya]).unwrap();
/// let (mut data, mut state) = (Data::new(&model), stack.state(&model));
/// let mut at = |q: [f64; 3]| {
///     stack.evaluate(&model, &mut data, &mut state, &q, None).unwrap();
///     singularity::analyze(&stack, &state, &Default::default()).unwrap()
/// };
/// let a = at([0.5, 2.0, std::f64::consts::FRAC_PI_2]);
/// let second = &a.levels[1];
/// assert_eq!((second.tasks.clone(), second.dim, second.rank), (vec![1], 1, 1));
/// // y_a alone is fine, but nothing is left for it below p
/// assert_eq!((second.projected_rank, second.freedom, second.expected_rank), (0, 1, 1));
/// assert!(second.projected_sigma_min < 1e-9 && second.projected_singular_values.len() == 1);
/// assert_eq!(second.condition_number, f64::INFINITY);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LevelAnalysis {
    /// Indices of its tasks.
    pub tasks: Vec<usize>,
    /// Rows.
    pub dim: usize,
    /// Rank of the stacked J_k.
    pub rank: usize,
    /// Rank of J_k P_{k−1}.
    pub projected_rank: usize,
    /// Singular values of J_k P_{k−1}, descending (min(m, nv)).
    pub projected_singular_values: Vec<f64>,
    /// f_k = nv − the rank taken by the levels above.
    pub freedom: usize,
    /// min(rank J_k, f_k): the rank J_k P_{k−1} has away from algorithmic singularities.
    pub expected_rank: usize,
    /// [`level_sigma_min`]: the smallest of the min(m, f_k) largest singular values of
    /// J_k P_{k−1}.
    pub projected_sigma_min: f64,
    /// κ_k = σ_max(J_k) / σ_min (∞ when σ_min is 0; 1 for a level without freedom left).
    pub condition_number: f64,
}

impl LevelAnalysis {
    /// True when the level has more rows than freedom left (`m > f_k`): it is solved in the
    /// least-squares sense, which is not a singularity.
    ///
    /// ```
    /// use nullspace::{builtin, Data, singularity, tasks::{Stack, Task, TaskKind}};
    /// let model = builtin::load("planar3r-absolute").unwrap();
    /// let ee = model.frame_id("ee").unwrap();
    /// let p = Task::new("p", TaskKind::Position { frame: ee, point: Default::default(), components: vec![0, 1] });
    /// let posture = Task::new("posture", TaskKind::Joint { coordinates: vec![0, 1, 2] });
    /// let stack = Stack::sequential(&model, vec![p, posture]).unwrap();
    /// let (mut data, mut state) = (Data::new(&model), stack.state(&model));
    /// stack.evaluate(&model, &mut data, &mut state, &[0.3, 1.2, -0.5], None).unwrap();
    /// let a = singularity::analyze(&stack, &state, &Default::default()).unwrap();
    /// assert!(a.levels[1].is_over_determined() && a.levels[1].freedom == 1);
    /// assert_eq!(a.classification.kind, singularity::SingularityKind::Regular);
    /// ```
    pub fn is_over_determined(&self) -> bool {
        self.dim > self.freedom
    }
}

/// The whole stack: the extended Jacobian `J_E = [J_1; …; J_K]`.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, Data, singularity, tasks::{Stack, Task, TaskKind}};
/// use nalgebra::Vector3;
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let p = Task::new("p", TaskKind::Position { frame: model.frame_id("ee").unwrap(), point: Vector3::zeros(), components: vec![0, 1] });
/// let ya = Task::new("y_a", TaskKind::Position { frame: model.frame_id("point_a").unwrap(), point: Vector3::zeros(), components: vec![1] });
/// let stack = Stack::sequential(&model, vec![p, ya]).unwrap();
/// let (mut data, mut state) = (Data::new(&model), stack.state(&model));
/// let mut at = |q: [f64; 3]| {
///     stack.evaluate(&model, &mut data, &mut state, &q, None).unwrap();
///     singularity::analyze(&stack, &state, &Default::default()).unwrap()
/// };
/// let e = at([0.3, 1.2, -0.5]).extended;
/// assert_eq!((e.jacobian.shape(), e.rank, e.singular_values.len()), ((3, 3), 3, 3));
/// let product: f64 = e.singular_values.iter().product();
/// assert!((e.det.unwrap().abs() - product).abs() < 1e-12); // |det| = Π σ_i
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ExtendedAnalysis {
    /// J_E, all levels stacked.
    pub jacobian: DMatrix<f64>,
    /// Its rank.
    pub rank: usize,
    /// Singular values, descending.
    pub singular_values: Vec<f64>,
    /// det J_E when square.
    pub det: Option<f64>,
}

/// The kinds of configuration (see `docs/conventions.md`, "Ranks and singularities").
///
/// # Examples
///
/// ```
/// use nullspace::singularity::SingularityKind;
/// assert_ne!(SingularityKind::Regular, SingularityKind::TaskSingular);
/// assert_eq!(SingularityKind::AlgorithmicSingular.as_str(), "algorithmic_singular");
/// assert_eq!(SingularityKind::NearSingular.as_str(), "near_singular");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SingularityKind {
    /// Every task has full rank and every level the rank the freedom left allows, all well
    /// conditioned.
    Regular,
    /// Regular by rank, but a task or a level has a condition number above
    /// 1/[`AnalysisSettings::near_singular_ratio`].
    NearSingular,
    /// Some task's Jacobian loses rank.
    TaskSingular,
    /// Each task has full rank, but a level loses rank with the freedom the levels above
    /// leave it (or its own tasks conflict).
    AlgorithmicSingular,
}

impl SingularityKind {
    /// `regular`, `near_singular`, `task_singular`, `algorithmic_singular`.
    ///
    /// ```
    /// assert_eq!(nullspace::singularity::SingularityKind::Regular.as_str(), "regular");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            SingularityKind::Regular => "regular",
            SingularityKind::NearSingular => "near_singular",
            SingularityKind::TaskSingular => "task_singular",
            SingularityKind::AlgorithmicSingular => "algorithmic_singular",
        }
    }
}

/// The verdict.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, Data, singularity, tasks::{Stack, Task, TaskKind}};
/// use nalgebra::Vector3;
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let p = Task::new("p", TaskKind::Position { frame: model.frame_id("ee").unwrap(), point: Vector3::zeros(), components: vec![0, 1] });
/// let ya = Task::new("y_a", TaskKind::Position { frame: model.frame_id("point_a").unwrap(), point: Vector3::zeros(), components: vec![1] });
/// let stack = Stack::sequential(&model, vec![p, ya]).unwrap();
/// let (mut data, mut state) = (Data::new(&model), stack.state(&model));
/// let mut at = |q: [f64; 3]| {
///     stack.evaluate(&model, &mut data, &mut state, &q, None).unwrap();
///     singularity::analyze(&stack, &state, &Default::default()).unwrap()
/// };
/// let c = at([0.5, 2.0, std::f64::consts::FRAC_PI_2]).classification;
/// assert_eq!((c.levels.clone(), c.conflicts.clone()), (vec![1, 2], vec![(1, 2)]));
/// assert!(c.tasks.is_empty() && !c.description.is_empty());
/// assert_eq!(c.condition_number, f64::INFINITY);
/// assert_eq!(at([0.0; 3]).classification.tasks, vec!["p".to_string()]);
/// let regular = at([0.3, 1.2, -0.5]).classification;
/// assert!(regular.condition_number > 1.0 && regular.condition_number < 1e3);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Classification {
    /// Regular, near singular, task or algorithmic singularity.
    pub kind: SingularityKind,
    /// The singular tasks (task singularity), or the ill-conditioned ones (near singular).
    pub tasks: Vec<String>,
    /// The conflicting levels, 1-based (algorithmic singularity), or the ill-conditioned
    /// levels (near singular).
    pub levels: Vec<usize>,
    /// The largest condition number of the tasks and of the levels with freedom left
    /// (`σ_max(J_i)/σ_min(J_i)`, `σ_max(J_k)/σ_min(J_k P_{k−1})`); ∞ when singular.
    pub condition_number: f64,
    /// Pairs (higher, lower) of conflicting levels, 1-based; a lower level in conflict with
    /// the combination of several higher ones is paired with the highest of them that, with
    /// the levels above it, explains the loss.
    pub conflicts: Vec<(usize, usize)>,
    /// A sentence in the exam's words.
    pub description: String,
}

/// Everything about a stack at one configuration, from [`analyze`].
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, Data, singularity, tasks::{Stack, Task, TaskKind}};
/// use nalgebra::Vector3;
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let p = Task::new("p", TaskKind::Position { frame: model.frame_id("ee").unwrap(), point: Vector3::zeros(), components: vec![0, 1] });
/// let ya = Task::new("y_a", TaskKind::Position { frame: model.frame_id("point_a").unwrap(), point: Vector3::zeros(), components: vec![1] });
/// let stack = Stack::sequential(&model, vec![p, ya]).unwrap();
/// let (mut data, mut state) = (Data::new(&model), stack.state(&model));
/// let mut at = |q: [f64; 3]| {
///     stack.evaluate(&model, &mut data, &mut state, &q, None).unwrap();
///     singularity::analyze(&stack, &state, &Default::default()).unwrap()
/// };
/// let a = at([0.3, 1.2, -0.5]);
/// assert_eq!((a.tasks.len(), a.levels.len()), (2, 2));
/// assert_eq!(a.extended.rank, 3);
/// assert_eq!(a.classification.kind, singularity::SingularityKind::Regular);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StackAnalysis {
    /// Per task.
    pub tasks: Vec<TaskAnalysis>,
    /// Per level.
    pub levels: Vec<LevelAnalysis>,
    /// The extended Jacobian.
    pub extended: ExtendedAnalysis,
    /// The verdict.
    pub classification: Classification,
}

fn sorted_singular_values(m: &DMatrix<f64>) -> Vec<f64> {
    svd_thin(m).sigma
}

fn rank_of(m: &DMatrix<f64>, tol: f64) -> usize {
    if m.nrows() == 0 || m.ncols() == 0 {
        return 0;
    }
    sorted_singular_values(m)
        .iter()
        .filter(|&&s| s > tol)
        .count()
}

pub use crate::linalg::pseudo_inverse;

/// `top / bottom` as a condition number: ∞ when not of full rank or `bottom` is 0.
fn ratio(top: f64, bottom: f64, full: bool) -> f64 {
    if full && bottom > 0.0 {
        top / bottom
    } else {
        f64::INFINITY
    }
}

fn analyze_task(name: &str, j: &DMatrix<f64>, tol: f64) -> TaskAnalysis {
    let (m, n) = j.shape();
    let singular_values = sorted_singular_values(j);
    let rank = singular_values.iter().filter(|&&s| s > tol).count();
    let full = rank == m;

    let manipulability = if m <= n && full {
        singular_values.iter().product()
    } else {
        0.0
    };
    let condition_number = ratio(
        singular_values.first().copied().unwrap_or(0.0),
        singular_values
            .get(m.min(n).saturating_sub(1))
            .copied()
            .unwrap_or(0.0),
        rank == m.min(n),
    );
    let d = svd_thin(j);
    let kept = |k: usize| d.sigma[k] > tol;
    let lost_directions: Vec<Vec<f64>> = if m <= n {
        (0..m)
            .filter(|&k| !kept(k))
            .map(|k| d.u.column(k).iter().copied().collect())
            .collect()
    } else {
        let range: Vec<DVector<f64>> = (0..d.sigma.len())
            .filter(|&k| kept(k))
            .map(|k| d.u.column(k).into_owned())
            .collect();
        orthonormal_complement(&range, m)
            .into_iter()
            .map(|v| v.iter().copied().collect())
            .collect()
    };
    let row_space: Vec<DVector<f64>> = (0..d.sigma.len())
        .filter(|&k| kept(k))
        .map(|k| d.v.column(k).into_owned())
        .collect();
    let null_motions = orthonormal_complement(&row_space, n)
        .into_iter()
        .map(|v| v.iter().copied().collect())
        .collect();
    TaskAnalysis {
        name: name.to_string(),
        jacobian: j.clone(),
        rank,
        singular_values,
        manipulability,
        condition_number,
        lost_directions,
        null_motions,
    }
}

/// Analyses a stack from an evaluated state (its Jacobians); the quantities and the
/// classification are in the [module docs](self).
///
/// # Errors
///
/// [`Error::OutOfRange`] for a rank tolerance that is negative or not finite, or a
/// near-singular ratio outside (0, 1).
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, Data, singularity, tasks::{Stack, Task, TaskKind}};
/// use nalgebra::Vector3;
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let p = Task::new("p", TaskKind::Position { frame: model.frame_id("ee").unwrap(), point: Vector3::zeros(), components: vec![0, 1] });
/// let ya = Task::new("y_a", TaskKind::Position { frame: model.frame_id("point_a").unwrap(), point: Vector3::zeros(), components: vec![1] });
/// let stack = Stack::sequential(&model, vec![p, ya]).unwrap();
/// let (mut data, mut state) = (Data::new(&model), stack.state(&model));
/// // the third link vertical: an algorithmic singularity
/// let q = [0.5, 2.0, std::f64::consts::FRAC_PI_2];
/// stack.evaluate(&model, &mut data, &mut state, &q, None).unwrap();
/// let a = singularity::analyze(&stack, &state, &Default::default()).unwrap();
/// assert_eq!(a.classification.kind, singularity::SingularityKind::AlgorithmicSingular);
/// assert_eq!(a.classification.levels, vec![1, 2]);
/// ```
pub fn analyze(
    stack: &Stack,
    state: &StackState,
    settings: &AnalysisSettings,
) -> Result<StackAnalysis> {
    let tol = settings.rank_tolerance;
    if !(tol.is_finite() && tol >= 0.0) {
        return Err(Error::out_of_range(
            "rank_tolerance",
            format!("{tol}: must be a finite number ≥ 0"),
        ));
    }
    let rho = settings.near_singular_ratio;
    if !(rho > 0.0 && rho < 1.0) {
        return Err(Error::out_of_range(
            "near_singular_ratio",
            format!("{rho}: must be a number in (0, 1)"),
        ));
    }
    let n = stack.nv();
    let tasks: Vec<TaskAnalysis> = stack
        .tasks()
        .iter()
        .zip(&state.jacobians)
        .map(|(t, j)| analyze_task(&t.name, j, tol))
        .collect();
    let level_jacobian = |k: usize| -> DMatrix<f64> {
        crate::linalg::stack_rows(stack.levels()[k].iter().map(|&t| &state.jacobians[t]), n)
    };
    let level_js: Vec<DMatrix<f64>> = (0..stack.levels().len()).map(level_jacobian).collect();
    let mut levels = Vec::new();
    let mut p = DMatrix::<f64>::identity(n, n);
    let mut taken = 0;
    for (k, jk) in level_js.iter().enumerate() {
        let jbar = jk * &p;
        let sv = sorted_singular_values(&jbar);
        let m = jk.nrows();
        let rank = rank_of(jk, tol);
        let freedom = n.saturating_sub(taken);
        let projected_rank = sv.iter().filter(|&&s| s > tol).count();
        let projected_sigma_min = level_sigma_min(&sv, m, freedom);
        let scale = sorted_singular_values(jk).first().copied().unwrap_or(0.0);
        levels.push(LevelAnalysis {
            tasks: stack.levels()[k].clone(),
            dim: m,
            rank,
            projected_rank,
            projected_singular_values: sv,
            freedom,
            expected_rank: rank.min(freedom),
            projected_sigma_min,
            condition_number: if m.min(freedom) == 0 {
                1.0
            } else {
                ratio(scale, projected_sigma_min, projected_sigma_min > tol)
            },
        });
        taken += projected_rank;
        let pinv = pseudo_inverse(&jbar, tol);
        p -= &pinv * &jbar;
    }
    let total: usize = level_js.iter().map(|j| j.nrows()).sum();
    let mut je = DMatrix::zeros(total, n);
    let mut r = 0;
    for j in &level_js {
        je.view_mut((r, 0), (j.nrows(), n)).copy_from(j);
        r += j.nrows();
    }
    let extended = ExtendedAnalysis {
        rank: rank_of(&je, tol),
        singular_values: sorted_singular_values(&je),
        det: if total == n {
            Some(je.determinant())
        } else {
            None
        },
        jacobian: je,
    };
    let classification = classify(stack, &tasks, &levels, &level_js, extended.rank, settings);
    Ok(StackAnalysis {
        tasks,
        levels,
        extended,
        classification,
    })
}

fn stacked(js: &[&DMatrix<f64>]) -> DMatrix<f64> {
    crate::linalg::stack_rows(js.iter().copied(), js.first().map_or(0, |j| j.ncols()))
}

fn list(items: &[String]) -> String {
    match items.len() {
        0 => String::new(),
        1 => items[0].clone(),
        _ => format!(
            "{} and {}",
            items[..items.len() - 1].join(", "),
            items[items.len() - 1]
        ),
    }
}

/// The tasks of level `k` (1-based), quoted: `'pos' + 'ori'`.
fn level_names(stack: &Stack, k: usize) -> String {
    stack
        .levels()
        .get(k.wrapping_sub(1))
        .map(|level| {
            level
                .iter()
                .filter_map(|&t| stack.tasks().get(t))
                .map(|t| format!("'{}'", t.name))
                .collect::<Vec<_>>()
                .join(" + ")
        })
        .unwrap_or_default()
}

/// The worst condition number over the tasks and the levels.
fn worst_condition(tasks: &[TaskAnalysis], levels: &[LevelAnalysis]) -> f64 {
    tasks
        .iter()
        .map(|t| t.condition_number)
        .chain(levels.iter().map(|l| l.condition_number))
        .fold(1.0, f64::max)
}

/// Sentences on the over-determined levels (not singularities).
fn over_determined_note(stack: &Stack, levels: &[LevelAnalysis]) -> String {
    let notes: Vec<String> = levels
        .iter()
        .enumerate()
        .filter(|(_, l)| l.is_over_determined())
        .map(|(k, l)| {
            format!(
                "level {} ({}) has {} rows and {} degree(s) of freedom left: over-determined, solved in the least-squares sense in the null space of the levels above (not a singularity)",
                k + 1,
                level_names(stack, k + 1),
                l.dim,
                l.freedom
            )
        })
        .collect();
    if notes.is_empty() {
        String::new()
    } else {
        format!("; {}", notes.join("; "))
    }
}

fn task_singularity(tasks: &[TaskAnalysis]) -> Option<Classification> {
    let singular: Vec<&TaskAnalysis> = tasks.iter().filter(|t| t.is_singular()).collect();
    if singular.is_empty() {
        return None;
    }
    let names: Vec<String> = singular.iter().map(|t| t.name.clone()).collect();
    let which: Vec<String> = singular
        .iter()
        .map(|t| {
            format!(
                "J of '{}' has rank {} < {}",
                t.name,
                t.rank,
                t.jacobian.nrows().min(t.jacobian.ncols())
            )
        })
        .collect();
    let quoted: Vec<String> = names.iter().map(|s| format!("'{s}'")).collect();
    Some(Classification {
        kind: SingularityKind::TaskSingular,
        description: format!(
            "task singularity: {} ({})",
            if names.len() == 1 {
                format!("task {} is singular", quoted[0])
            } else {
                format!("tasks {} are singular", list(&quoted))
            },
            which.join("; ")
        ),
        tasks: names,
        levels: Vec::new(),
        condition_number: f64::INFINITY,
        conflicts: Vec::new(),
    })
}

/// The rank the stacked levels `js` have, and whether adding `extra` (of rank `r_extra`) to
/// them loses rank against `min(rank + r_extra, n)`.
fn loses_rank(js: &[&DMatrix<f64>], extra: &DMatrix<f64>, r_extra: usize, tol: f64) -> bool {
    let n = extra.ncols();
    let r = rank_of(&stacked(js), tol);
    let mut all: Vec<&DMatrix<f64>> = js.to_vec();
    all.push(extra);
    rank_of(&stacked(&all), tol) < (r + r_extra).min(n)
}

/// The conflicting pairs (higher, lower), 1-based, and the levels involved.
fn conflicts(
    levels: &[LevelAnalysis],
    level_js: &[DMatrix<f64>],
    n: usize,
    tol: f64,
) -> (Vec<(usize, usize)>, Vec<usize>) {
    let mut conflicts = Vec::new();
    let mut involved: Vec<usize> = Vec::new();
    // conflicts inside a level (its tasks are each regular, but not together)
    for (k, l) in levels.iter().enumerate() {
        if l.rank < l.dim.min(n) {
            conflicts.push((k + 1, k + 1));
            involved.push(k + 1);
        }
    }
    for (k, l) in levels.iter().enumerate().skip(1) {
        let lost = l.projected_rank < l.expected_rank;
        // near the tolerance the projected rank can miss what the stacked ranks see
        let prefix: Vec<&DMatrix<f64>> = level_js[..k].iter().collect();
        if !lost && !loses_rank(&prefix, &level_js[k], l.rank, tol) {
            continue;
        }
        // the pairs that explain it; else the smallest prefix of higher levels
        let mut found = false;
        for j in 0..k {
            if loses_rank(&[&level_js[j]], &level_js[k], l.rank, tol) {
                conflicts.push((j + 1, k + 1));
                involved.extend([j + 1, k + 1]);
                found = true;
            }
        }
        if !found {
            for j in 0..k {
                let above: Vec<&DMatrix<f64>> = level_js[..=j].iter().collect();
                if loses_rank(&above, &level_js[k], l.rank, tol) {
                    conflicts.push((j + 1, k + 1));
                    involved.extend((1..=j + 1).chain([k + 1]));
                    break;
                }
            }
        }
    }
    involved.sort_unstable();
    involved.dedup();
    (conflicts, involved)
}

/// The algorithmic singularity of `conflicts` (pairs, 1-based) in the exam's words.
fn algorithmic(
    stack: &Stack,
    levels: &[LevelAnalysis],
    conflicts: Vec<(usize, usize)>,
    involved: Vec<usize>,
    note: &str,
) -> Classification {
    let n = stack.nv();
    let pairs: Vec<String> = conflicts
        .iter()
        .map(|&(a, b)| {
            if a == b {
                format!("the tasks of level {a} ({})", level_names(stack, a))
            } else {
                format!(
                    "level {a} ({}) and level {b} ({})",
                    level_names(stack, a),
                    level_names(stack, b)
                )
            }
        })
        .collect();
    let mut ranks: Vec<String> = conflicts
        .iter()
        .filter_map(|&(_, b)| levels.get(b - 1).map(|l| (b, l)))
        .map(|(b, l)| {
            if l.rank < l.dim.min(n) {
                format!("rank J{b} = {} < {}", l.rank, l.dim.min(n))
            } else {
                format!(
                    "rank J{b}·P{} = {} < {} = min(rank J{b}, freedom left {})",
                    b - 1,
                    l.projected_rank,
                    l.expected_rank,
                    l.freedom
                )
            }
        })
        .collect();
    ranks.dedup();
    Classification {
        kind: SingularityKind::AlgorithmicSingular,
        description: format!(
            "algorithmic singularity: each task can be executed separately, but not all together ({}); in conflict: {}{note}",
            ranks.join(", "),
            list(&pairs)
        ),
        tasks: Vec::new(),
        levels: involved,
        condition_number: f64::INFINITY,
        conflicts,
    }
}

/// The near-singular class when a task or a level has a condition number above 1/ρ.
fn near_singular(
    stack: &Stack,
    tasks: &[TaskAnalysis],
    levels: &[LevelAnalysis],
    settings: &AnalysisSettings,
    note: &str,
) -> Option<Classification> {
    let n = stack.nv();
    let limit = 1.0 / settings.near_singular_ratio;
    let bad_tasks: Vec<&TaskAnalysis> = tasks
        .iter()
        .filter(|t| t.condition_number > limit)
        .collect();
    let bad_levels: Vec<(usize, &LevelAnalysis)> = levels
        .iter()
        .enumerate()
        .filter(|(_, l)| l.condition_number > limit)
        .map(|(k, l)| (k + 1, l))
        .collect();
    if bad_tasks.is_empty() && bad_levels.is_empty() {
        return None;
    }
    let mut what: Vec<String> = bad_tasks
        .iter()
        .map(|t| {
            let sigma = t
                .singular_values
                .get(t.jacobian.nrows().min(n).saturating_sub(1));
            format!(
                "task '{}' σ_min = {:.3e}, condition number {:.3e}",
                t.name,
                sigma.copied().unwrap_or(0.0),
                t.condition_number
            )
        })
        .collect();
    what.extend(bad_levels.iter().map(|&(k, l)| {
        format!(
            "level {k} ({}) σ_min(J{k}·P{}) = {:.3e}, condition number {:.3e}",
            level_names(stack, k),
            k - 1,
            l.projected_sigma_min,
            l.condition_number
        )
    }));
    Some(Classification {
        kind: SingularityKind::NearSingular,
        description: format!(
            "near singular: full rank, but {} > {limit} = 1/ρ (ρ = {}); exact solutions amplify the task velocities by up to that factor{note}",
            list(&what),
            settings.near_singular_ratio
        ),
        tasks: bad_tasks.iter().map(|t| t.name.clone()).collect(),
        levels: bad_levels.iter().map(|&(k, _)| k).collect(),
        condition_number: worst_condition(tasks, levels),
        conflicts: Vec::new(),
    })
}

fn classify(
    stack: &Stack,
    tasks: &[TaskAnalysis],
    levels: &[LevelAnalysis],
    level_js: &[DMatrix<f64>],
    extended_rank: usize,
    settings: &AnalysisSettings,
) -> Classification {
    if let Some(c) = task_singularity(tasks) {
        return c;
    }
    let note = over_determined_note(stack, levels);
    let (conflicts, involved) = conflicts(levels, level_js, stack.nv(), settings.rank_tolerance);
    if !conflicts.is_empty() {
        return algorithmic(stack, levels, conflicts, involved, &note);
    }
    if let Some(c) = near_singular(stack, tasks, levels, settings, &note) {
        return c;
    }
    let condition_number = worst_condition(tasks, levels);
    Classification {
        kind: SingularityKind::Regular,
        description: format!(
            "regular: every task has full rank and every level the rank the freedom left allows (rank J_E = {extended_rank}, largest condition number {condition_number:.3e}){note}"
        ),
        tasks: Vec::new(),
        levels: Vec::new(),
        condition_number,
        conflicts: Vec::new(),
    }
}
