//! Issue 11 §2: the singularity classes mean what the exam means. An over-determined level (a
//! joint posture below a pose) is not algorithmic singular; one σ_min per level, the same in
//! the analysis and the solver; a near-singular class, separate from the exact ones.

use crate::common::*;
use nalgebra::Vector3;
use nullspace::redundancy::{PrioritySettings, PrioritySolver};
use nullspace::rng::SplitMix64;
use nullspace::singularity::{self, AnalysisSettings, SingularityKind, StackAnalysis};
use nullspace::tasks::{Stack, StackState, Task, TaskKind};
use nullspace::{Data, Model, builtin};

/// The README's tour configuration, as typed there (4 digits: 3.3e-6 rad from q3 = π/2).
#[allow(clippy::approx_constant)]
const TOUR: [f64; 3] = [0.5236, 2.0944, 1.5708];

/// The panda (8 coordinates: 7 arm joints and the finger) with the hand's position, its
/// orientation, and a posture of every coordinate at the bottom.
fn panda_pos_ori_posture() -> (Model, Stack) {
    let model = builtin::load("panda").unwrap();
    let tcp = model.frame_id("panda_hand_tcp").unwrap();
    let tasks = vec![
        Task::new(
            "pos",
            TaskKind::Position {
                frame: tcp,
                point: Vector3::zeros(),
                components: vec![0, 1, 2],
            },
        ),
        Task::new("ori", TaskKind::Orientation { frame: tcp }),
        Task::new(
            "posture",
            TaskKind::Joint {
                coordinates: (0..model.nq()).collect(),
            },
        ),
    ];
    let stack = Stack::sequential(&model, tasks).unwrap();
    (model, stack)
}

fn exam() -> (Model, Stack) {
    let model = builtin::load("planar3r-absolute").unwrap();
    let position = |name: &str, frame: &str, components: Vec<usize>| {
        Task::new(
            name,
            TaskKind::Position {
                frame: model.frame_id(frame).unwrap(),
                point: Vector3::zeros(),
                components,
            },
        )
    };
    let tasks = vec![
        position("p", "ee", vec![0, 1]),
        position("y_a", "point_a", vec![1]),
    ];
    let stack = Stack::sequential(&model, tasks).unwrap();
    (model, stack)
}

fn analyze_at(model: &Model, stack: &Stack, q: &[f64]) -> (StackState, StackAnalysis) {
    let mut data = Data::new(model);
    let mut state = stack.state(model);
    stack
        .evaluate(model, &mut data, &mut state, q, None)
        .unwrap();
    let a = singularity::analyze(stack, &state, &AnalysisSettings::default()).unwrap();
    (state, a)
}

fn random_q(model: &Model, rng: &mut SplitMix64) -> Vec<f64> {
    (0..model.nq())
        .map(|_| rng.uniform(-std::f64::consts::PI, std::f64::consts::PI))
        .collect()
}

/// The bug: 14,641 of 14,641 map points were algorithmic singular, because the posture
/// level's 8 rows were compared with the 2 degrees of freedom pose leaves it.
#[test]
fn posture_below_a_pose_is_over_determined_not_singular() {
    let (model, stack) = panda_pos_ori_posture();
    let mut rng = SplitMix64::new(11);
    let mut kinds = std::collections::BTreeMap::new();
    for _ in 0..300 {
        let q = random_q(&model, &mut rng);
        let (_, a) = analyze_at(&model, &stack, &q);
        let c = &a.classification;
        assert_ne!(
            c.kind,
            SingularityKind::AlgorithmicSingular,
            "{q:?}: {}",
            c.description
        );
        assert_ne!(
            c.kind,
            SingularityKind::TaskSingular,
            "{q:?}: {}",
            c.description
        );
        let posture = &a.levels[2];
        assert_eq!((posture.dim, posture.rank), (8, 8));
        // the hand's pose takes 6 of the 8 coordinates (the finger moves neither)
        assert_eq!(
            (
                posture.freedom,
                posture.expected_rank,
                posture.projected_rank
            ),
            (2, 2, 2)
        );
        assert!(posture.is_over_determined() && !a.levels[1].is_over_determined());
        // J3 P2 = P2 has singular values (1, 1, 0, …): σ_min over the freedom left is 1
        assert!((posture.projected_sigma_min - 1.0).abs() < 1e-9, "{q:?}");
        assert!(
            c.description.contains("over-determined"),
            "{}",
            c.description
        );
        *kinds.entry(c.kind.as_str()).or_insert(0) += 1;
    }
    assert!(
        kinds.get("regular").copied().unwrap_or(0) > 250,
        "{kinds:?}"
    );
}

/// The positive cases are still found: the panda's stretched elbow (panda_joint4 = 0) is an
/// algorithmic singularity between position and orientation, and every exactly singular
/// configuration of the exam keeps its label (never near singular), every regular one stays
/// regular.
#[test]
fn exact_singularities_are_still_detected() {
    let (model, stack) = panda_pos_ori_posture();
    let (_, a) = analyze_at(&model, &stack, &[0.1, 0.0, 0.2, 0.0, 0.1, 1.4, 0.6, 0.02]);
    let c = &a.classification;
    assert_eq!(
        c.kind,
        SingularityKind::AlgorithmicSingular,
        "{}",
        c.description
    );
    assert_eq!(
        (c.levels.clone(), c.conflicts.clone()),
        (vec![1, 2], vec![(1, 2)])
    );
    assert!(
        c.description.contains("rank J2·P1 = 2 < 3"),
        "{}",
        c.description
    );

    let fx = fixture("seed_ex1_planar3r.json");
    let (model, stack) = exam();
    let mut seen = std::collections::BTreeMap::new();
    for case in fx["cases"].as_array().unwrap() {
        let (_, a) = analyze_at(&model, &stack, &vecf(&case["q"]));
        let label = case["label"].as_str().unwrap();
        let want = match label {
            "regular" => SingularityKind::Regular,
            "J1_singular" | "J2_singular" => SingularityKind::TaskSingular,
            _ => SingularityKind::AlgorithmicSingular,
        };
        assert_eq!(
            a.classification.kind, want,
            "{}: {}",
            case["id"], a.classification.description
        );
        if want == SingularityKind::AlgorithmicSingular {
            assert_eq!(a.classification.levels, vec![1, 2]);
        }
        *seen.entry(label.to_string()).or_insert(0) += 1;
    }
    assert_eq!(seen.values().sum::<usize>(), 67);
    assert_eq!(seen["regular"], 53);
}

/// One σ_min per level: the analysis and the solver (which the CLIK CSV records, after
/// `refine_sigma_min`) agree on every path — Cholesky fast path, row SVD, and the
/// over-determined level.
#[test]
fn analysis_and_solver_report_the_same_sigma_min() {
    let mut rng = SplitMix64::new(7);
    for (model, stack) in [panda_pos_ori_posture(), exam()] {
        let mut data = Data::new(&model);
        let mut state = stack.state(&model);
        let mut solver =
            PrioritySolver::new(model.nv(), &stack.level_dims(), PrioritySettings::default())
                .unwrap();
        let rhs: Vec<Vec<f64>> = stack.tasks().iter().map(|t| vec![0.1; t.dim()]).collect();
        let mut qdot = vec![0.0; model.nv()];
        let mut paths = std::collections::BTreeSet::new();
        for _ in 0..100 {
            let q = random_q(&model, &mut rng);
            stack
                .evaluate(&model, &mut data, &mut state, &q, None)
                .unwrap();
            let a = singularity::analyze(&stack, &state, &Default::default()).unwrap();
            solver.load_stack(&stack, &state, &rhs).unwrap();
            solver.solve(&mut qdot).unwrap();
            // the fast path's certified bound, then the exact value
            let bounds: Vec<f64> = solver.reports().iter().map(|r| r.sigma_min).collect();
            solver.refine_sigma_min();
            for (b, r) in bounds.iter().zip(solver.reports()) {
                assert!(
                    *b <= r.sigma_min * (1.0 + 1e-12)
                        && r.sigma_min <= b * (r.dim as f64).sqrt() * (1.0 + 1e-12)
                );
            }
            for (k, (l, r)) in a.levels.iter().zip(solver.reports()).enumerate() {
                let (x, y) = (l.projected_sigma_min, r.sigma_min);
                assert!(
                    (x - y).abs() <= 1e-10 * x.abs().max(1.0),
                    "level {} at {q:?}: analysis {x}, solver {y} ({:?})",
                    k + 1,
                    r.factorization
                );
                paths.insert(format!("{:?}", r.factorization));
            }
        }
        assert!(paths.contains("Cholesky"), "{paths:?}");
    }
}

/// The README's tour example, 3.3e-6 rad from the algorithmic locus q3 = π/2: near singular
/// with its condition number, where the exact solution is 1.4e5 rad/s; on the locus itself
/// it is algorithmic singular, and the threshold is relative (scaling the task keeps the class).
#[test]
fn near_an_algorithmic_singularity_is_near_singular() {
    let (model, stack) = exam();
    let (_, a) = analyze_at(&model, &stack, &TOUR);
    let c = &a.classification;
    assert_eq!(c.kind, SingularityKind::NearSingular, "{}", c.description);
    assert_eq!((c.levels.clone(), c.tasks.len()), (vec![2], 0));
    assert!(
        c.condition_number > 1e5 && c.condition_number < 1e6,
        "{}",
        c.condition_number
    );
    assert_eq!(c.condition_number, a.levels[1].condition_number);
    assert!(a.levels[1].projected_sigma_min < 1e-5 && a.levels[1].projected_sigma_min > 1e-9);
    assert!(
        c.description.contains("condition number"),
        "{}",
        c.description
    );
    // with ρ = 1e-6 it is regular again; on the locus it is exactly singular
    let mut data = Data::new(&model);
    let mut state = stack.state(&model);
    stack
        .evaluate(&model, &mut data, &mut state, &TOUR, None)
        .unwrap();
    let loose = AnalysisSettings {
        near_singular_ratio: 1e-6,
        ..Default::default()
    };
    let r = singularity::analyze(&stack, &state, &loose).unwrap();
    assert_eq!(r.classification.kind, SingularityKind::Regular);
    let (_, on) = analyze_at(
        &model,
        &stack,
        &[TOUR[0], TOUR[1], std::f64::consts::FRAC_PI_2],
    );
    assert_eq!(on.classification.kind, SingularityKind::AlgorithmicSingular);
    // near a task singularity (p almost stretched): near singular through the task
    let (_, stretched) = analyze_at(&model, &stack, &[0.3, 0.3 + 1e-5, 0.3 - 1e-5]);
    let c = &stretched.classification;
    assert_eq!(c.kind, SingularityKind::NearSingular, "{}", c.description);
    assert!(c.tasks.contains(&"p".to_string()), "{c:?}");
    // a ratio outside (0, 1) is refused
    let bad = AnalysisSettings {
        near_singular_ratio: 0.0,
        ..Default::default()
    };
    assert!(singularity::analyze(&stack, &state, &bad).is_err());
}
