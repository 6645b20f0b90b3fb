//! Singularity analysis of a task stack at one configuration.
//!
//! * **Per task**: J, its rank (singular values above `rank_tolerance`), the singular values,
//!   the manipulability `w = √det(J Jᵀ) = Π σ_i` (Yoshikawa 1985), the condition number
//!   `σ_max/σ_min`, the task directions that are lost (left singular vectors of the zero
//!   singular values) and the joint motions that leave the task unchanged (a basis of the
//!   null space of J).
//! * **Per level k**: the stacked Jacobian J_k of its tasks, its rank, and the projected
//!   Jacobian `J_k P_{k−1}` with its rank and σ_min, where `P_{k−1}` projects onto the null
//!   space of the levels above.
//! * **The extended Jacobian** `J_E = [J_1; …; J_K]`: its rank and, when square, its
//!   determinant.
//! * **Classification** (the exam's eqs. (1)–(3) in general form):
//!   `Regular`; `TaskSingular` when some task's J loses rank (which tasks); else
//!   `AlgorithmicSingular` when every J_k has full rank but `rank J_E < Σ rank J_k` (which
//!   levels conflict).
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
/// assert_eq!(s.rank_tolerance, 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalysisSettings {
    /// Singular values at or below this count as zero (units of J). Default 1e-9: the exam's
    /// exact singularities evaluate to ~1e-16 in double precision.
    pub rank_tolerance: f64,
}

impl Default for AnalysisSettings {
    fn default() -> Self {
        AnalysisSettings {
            rank_tolerance: 1e-9,
        }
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
    /// σ_max / σ_min over the m task directions (∞ when singular).
    pub condition_number: f64,
    /// Unit task-space directions the task cannot move in (m-vectors).
    pub lost_directions: Vec<Vec<f64>>,
    /// An orthonormal basis of the joint motions that leave the task unchanged.
    pub null_motions: Vec<Vec<f64>>,
}

impl TaskAnalysis {
    /// True when the task has lost rank (`rank < m`).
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
        self.rank < self.jacobian.nrows()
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
/// assert_eq!(second.projected_rank, 0);
/// assert!(second.projected_sigma_min < 1e-9 && second.projected_singular_values.len() == 1);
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
    /// Smallest of the m singular values of J_k P_{k−1} (0 when m > nv).
    pub projected_sigma_min: f64,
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
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SingularityKind {
    /// Every task and the whole stack have full rank.
    Regular,
    /// Some task's Jacobian loses rank.
    TaskSingular,
    /// Each level has full rank, but the levels together do not.
    AlgorithmicSingular,
}

impl SingularityKind {
    /// `regular`, `task_singular`, `algorithmic_singular`.
    ///
    /// ```
    /// assert_eq!(nullspace::singularity::SingularityKind::Regular.as_str(), "regular");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            SingularityKind::Regular => "regular",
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
/// assert_eq!(at([0.0; 3]).classification.tasks, vec!["p".to_string()]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Classification {
    /// Regular, task or algorithmic singularity.
    pub kind: SingularityKind,
    /// The singular tasks (task singularity).
    pub tasks: Vec<String>,
    /// The conflicting levels, 1-based (algorithmic singularity).
    pub levels: Vec<usize>,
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
    let condition_number = if full && m <= n {
        singular_values[0] / singular_values[m - 1]
    } else {
        f64::INFINITY
    };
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
/// [`Error::InvalidArgument`] for a rank tolerance that is negative or not finite.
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
        return Err(Error::InvalidArgument {
            what: "rank_tolerance".into(),
            message: format!("{tol}: must be a finite number ≥ 0"),
        });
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
    for (k, jk) in level_js.iter().enumerate() {
        let jbar = jk * &p;
        let sv = sorted_singular_values(&jbar);
        let m = jk.nrows();
        let projected_sigma_min = if m <= n {
            sv.get(m - 1).copied().unwrap_or(0.0)
        } else {
            0.0
        };
        levels.push(LevelAnalysis {
            tasks: stack.levels()[k].clone(),
            dim: m,
            rank: rank_of(jk, tol),
            projected_rank: sv.iter().filter(|&&s| s > tol).count(),
            projected_singular_values: sv,
            projected_sigma_min,
        });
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
    let classification = classify(stack, &tasks, &levels, &level_js, &extended, tol);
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

fn classify(
    stack: &Stack,
    tasks: &[TaskAnalysis],
    levels: &[LevelAnalysis],
    level_js: &[DMatrix<f64>],
    extended: &ExtendedAnalysis,
    tol: f64,
) -> Classification {
    let singular: Vec<String> = tasks
        .iter()
        .filter(|t| t.is_singular())
        .map(|t| t.name.clone())
        .collect();
    if !singular.is_empty() {
        let which: Vec<String> = tasks
            .iter()
            .filter(|t| t.is_singular())
            .map(|t| {
                format!(
                    "J of '{}' has rank {} < {}",
                    t.name,
                    t.rank,
                    t.jacobian.nrows()
                )
            })
            .collect();
        return Classification {
            kind: SingularityKind::TaskSingular,
            description: format!(
                "task singularity: {} ({})",
                if singular.len() == 1 {
                    format!("task '{}' is singular", singular[0])
                } else {
                    format!(
                        "tasks {} are singular",
                        list(
                            &singular
                                .iter()
                                .map(|s| format!("'{s}'"))
                                .collect::<Vec<_>>()
                        )
                    )
                },
                which.join("; ")
            ),
            tasks: singular,
            levels: Vec::new(),
            conflicts: Vec::new(),
        };
    }
    let sum_ranks: usize = levels.iter().map(|l| l.rank).sum();
    // conflicts inside a level (its tasks are each regular, but not together)
    let mut conflicts = Vec::new();
    let mut involved: Vec<usize> = Vec::new();
    for (k, l) in levels.iter().enumerate() {
        if l.rank < l.dim {
            conflicts.push((k + 1, k + 1));
            involved.push(k + 1);
        }
    }
    for (k, l) in levels.iter().enumerate().skip(1) {
        if l.projected_rank < l.rank {
            // the pairs that explain it; else the levels above together
            let mut found = false;
            for j in 0..k {
                let pair = stacked(&[&level_js[j], &level_js[k]]);
                if rank_of(&pair, tol) < levels[j].rank + levels[k].rank {
                    conflicts.push((j + 1, k + 1));
                    involved.extend([j + 1, k + 1]);
                    found = true;
                }
            }
            if !found {
                // the smallest prefix of higher levels that explains the loss
                for j in 0..k {
                    let mut js: Vec<&DMatrix<f64>> = level_js[..=j].iter().collect();
                    js.push(&level_js[k]);
                    let r_above =
                        rank_of(&stacked(&level_js[..=j].iter().collect::<Vec<_>>()), tol);
                    if rank_of(&stacked(&js), tol) < r_above + levels[k].rank {
                        conflicts.push((j + 1, k + 1));
                        involved.extend((1..=j + 1).chain([k + 1]));
                        break;
                    }
                }
            }
        }
    }
    if conflicts.is_empty() && extended.rank < sum_ranks {
        // near the tolerance the projected ranks can miss what the stacked rank sees: take the
        // first level whose rows add less rank to the levels above than its own rank
        let mut above = 0;
        for k in 0..levels.len() {
            let prefix = rank_of(&stacked(&level_js[..=k].iter().collect::<Vec<_>>()), tol);
            if k > 0 && prefix < above + levels[k].rank {
                conflicts.push((k, k + 1));
                involved.extend(1..=k + 1);
                break;
            }
            above = prefix;
        }
    }
    involved.sort_unstable();
    involved.dedup();
    if extended.rank < sum_ranks || !conflicts.is_empty() {
        let names: Vec<String> = involved.iter().map(|&k| format!("{}", k)).collect();
        let task_names = |k: usize| {
            stack.levels()[k - 1]
                .iter()
                .map(|&t| format!("'{}'", stack.tasks()[t].name))
                .collect::<Vec<_>>()
                .join(" + ")
        };
        let pairs: Vec<String> = conflicts
            .iter()
            .map(|&(a, b)| {
                if a == b {
                    format!("the tasks of level {a} ({})", task_names(a))
                } else {
                    format!(
                        "level {a} ({}) and level {b} ({})",
                        task_names(a),
                        task_names(b)
                    )
                }
            })
            .collect();
        return Classification {
            kind: SingularityKind::AlgorithmicSingular,
            description: format!(
                "algorithmic singularity: each task can be executed separately, but not all together (rank J_E = {} < {} = Σ rank J_k); in conflict: {}",
                extended.rank,
                sum_ranks,
                if pairs.is_empty() {
                    format!("levels {}", names.join(", "))
                } else {
                    list(&pairs)
                }
            ),
            tasks: Vec::new(),
            levels: involved,
            conflicts,
        };
    }
    Classification {
        kind: SingularityKind::Regular,
        description: format!(
            "regular: every task has full rank and so does the whole stack (rank J_E = {})",
            extended.rank
        ),
        tasks: Vec::new(),
        levels: Vec::new(),
        conflicts: Vec::new(),
    }
}
