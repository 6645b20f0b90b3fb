//! The singularity analysis of a stack at one configuration (`analyze`, the demo): the
//! library's classification, σ per task and level, the task-priority joint velocity (and,
//! with joint limits, the limited step), the closed-form loci; as text and JSON.

use crate::render::format::{json_rows, matrix_rows, num, tuple};
use nullspace::io::scenario::Scenario;
use nullspace::redundancy::{Factorization, LevelReport, PrioritySettings, PrioritySolver};
use nullspace::singularity::{AnalysisSettings, StackAnalysis, TaskAnalysis};
use nullspace::tasks::Stack;
use nullspace::{Data, singularity};
use serde_json::json;
use std::fmt::Write;

/// One closed-form singular locus: the quantity, the task it belongs to (none for det J_E),
/// and where it vanishes.
pub struct Locus {
    /// The derivation's `det` quantity.
    pub quantity: String,
    /// The task it belongs to (`None` for the square stack).
    pub task: Option<String>,
    /// Its zero set.
    pub zero: String,
}

/// Where each task, and the square stack, is singular, in closed form: per `det` quantity
/// of the derivation its name and zero set; `Err` says why there are none.
pub fn closed_form_loci(sc: &Scenario) -> Result<Vec<Locus>, String> {
    let options = nullspace::symbolic::Options {
        what: nullspace::symbolic::What::parse("det").map_err(|e| e.to_string())?,
        budget: std::time::Duration::from_secs(1),
        max_terms: 5000,
        check_points: 3,
        ..Default::default()
    };
    let input = nullspace::io::derive_input::from_scenario(sc);
    let d = nullspace::symbolic::Derivation::new(&input, &options).map_err(|e| e.to_string())?;
    let loci: Vec<Locus> = d
        .quantities
        .iter()
        .filter_map(|q| {
            let zero = nullspace::symbolic::output::zero_set(&d, q)?;
            let task = q
                .task()
                .and_then(|i| sc.stack.as_ref()?.tasks().get(i))
                .map(|t| t.name.clone());
            Some(Locus {
                quantity: q.name.clone(),
                task,
                zero,
            })
        })
        .collect();
    if loci.is_empty() {
        Err("no square task or stack, and no task with fewer rows than coordinates".into())
    } else {
        Ok(loci)
    }
}

pub fn loci_text(loci: &Result<Vec<Locus>, String>) -> String {
    let mut s = String::from(
        "\nclosed-form singular loci (as by `nullspace derive SCENARIO --what det`):\n",
    );
    match loci {
        Ok(list) => {
            for l in list {
                let task = l
                    .task
                    .as_ref()
                    .map(|t| format!(" (task '{t}')"))
                    .unwrap_or_default();
                let _ = writeln!(s, "  {} = 0 where {}{task}", l.quantity, l.zero);
            }
        }
        Err(why) => {
            let _ = writeln!(s, "  none: {why}");
        }
    }
    s
}

/// Everything `analyze` computes.
pub struct Analysis {
    pub q: Vec<f64>,
    pub analysis: StackAnalysis,
    pub settings: PrioritySettings,
    /// Per task: the right-hand side ẋ_d + K e given to the solver.
    pub desired: Vec<Vec<f64>>,
    pub qdot: Vec<f64>,
    pub achieved: Vec<Vec<f64>>,
    pub levels: Vec<LevelReport>,
    /// ρ of the near-singular class.
    pub near_singular_ratio: f64,
    /// What the joint limits do to the CLIK step at q (None when no limits are used and
    /// the solver is not SNS).
    pub limits: Option<LimitsStep>,
}

/// The CLIK step at the analysed state with the limits: the velocity box over T = Δt, and
/// what the scenario's solver did inside it.
pub struct LimitsStep {
    /// `exact`, `damped`, `sns`, `osns` or `hqp`.
    pub solver: &'static str,
    /// The model's limits were used.
    pub used: bool,
    /// T of the box, s.
    pub dt: f64,
    /// The box.
    pub lo: Vec<f64>,
    /// The box.
    pub hi: Vec<f64>,
    /// q̇ inside it.
    pub qdot: Vec<f64>,
    /// SNS: s_k per level.
    pub scales: Vec<f64>,
    /// Exact / damped: the uniform scale α.
    pub step_scale: f64,
    /// Coordinates at a bound.
    pub saturated: Vec<usize>,
    /// HQP: per level the slack ‖w_k‖.
    pub slacks: Vec<f64>,
    /// HQP: per inequality task its name and state (inactive, active, violated).
    pub inequalities: Vec<(String, &'static str)>,
}

/// The CLIK step at q with the scenario's solver and limits (ẋ_d = `desired`, plus K e).
pub fn limits_step(
    sc: &Scenario,
    q: &[f64],
    desired: &[Vec<f64>],
) -> anyhow::Result<Option<LimitsStep>> {
    use nullspace::redundancy::clik::{ClikInputs, ClikStepper};
    let choice = sc.solver_choice();
    let inputs = ClikInputs {
        initial_q: q,
        ..nullspace::io::run::clik_inputs(sc)?
    };
    let mut stepper = ClikStepper::new(&inputs, &sc.clik_settings(), &choice)?;
    if !stepper.limits_used() && !choice.is_sns() && !choice.is_hqp() {
        return Ok(None);
    }
    stepper.set_time(0.0)?;
    for (i, d) in desired.iter().enumerate() {
        stepper.set_desired(i, d)?;
    }
    stepper.solve_at(q)?;
    let (lo, hi) = stepper.bounds();
    Ok(Some(LimitsStep {
        solver: choice.name(),
        used: stepper.limits_used(),
        dt: sc.dt,
        lo: lo.to_vec(),
        hi: hi.to_vec(),
        qdot: stepper.qdot().to_vec(),
        scales: if choice.is_sns() {
            stepper.scales().to_vec()
        } else {
            Vec::new()
        },
        step_scale: stepper.step_scale(),
        saturated: (0..stepper.saturated().len())
            .filter(|&j| stepper.saturated()[j])
            .collect(),
        slacks: stepper.hqp_slacks().to_vec(),
        inequalities: crate::artifacts::hqp::inequality_names(sc)
            .into_iter()
            .zip(stepper.inequality_states())
            .map(|(n, s)| (n, s.as_str()))
            .collect(),
    }))
}

/// The limits part of the text report.
fn limits_text(sc: &Scenario, l: &LimitsStep) -> String {
    let names = sc.model.velocity_names(); // the box and `saturated` are per velocity
    let mut s = String::new();
    if l.used {
        let _ = writeln!(
            s,
            "
joint limits ({}, velocity box over T = Δt = {} s): {} ≤ q̇ ≤ {}",
            l.solver,
            l.dt,
            tuple(&l.lo, 4),
            tuple(&l.hi, 4)
        );
    } else {
        let _ = writeln!(
            s,
            "
joint limits: none used ({}; the box is unbounded)",
            l.solver
        );
    }
    if !l.scales.is_empty() {
        let scales: Vec<String> = l
            .scales
            .iter()
            .enumerate()
            .map(|(k, x)| format!("s{} = {}", k + 1, num(*x, 0, 6)))
            .collect();
        let _ = writeln!(s, "  task scale factors: {}", scales.join(", "));
    } else if !l.slacks.is_empty() {
        let w: Vec<String> = l
            .slacks
            .iter()
            .enumerate()
            .map(|(k, x)| format!("|w_{}| = {}", k + 1, num(*x, 0, 6)))
            .collect();
        let _ = writeln!(
            s,
            "  hqp slack per level (0: the level is met): {}",
            w.join(", ")
        );
        for (name, state) in &l.inequalities {
            let _ = writeln!(s, "  inequality '{name}': {state}");
        }
    } else if l.step_scale < 1.0 {
        let _ = writeln!(
            s,
            "  q̇ scaled uniformly by α = {} to fit the box (direction kept)",
            num(l.step_scale, 0, 6)
        );
    } else {
        let _ = writeln!(s, "  the step fits the box: not scaled");
    }
    let sat: Vec<String> = l
        .saturated
        .iter()
        .map(|&j| {
            let at = if (l.qdot[j] - l.hi[j]).abs() <= (l.qdot[j] - l.lo[j]).abs() {
                format!("upper bound {}", num(l.hi[j], 0, 4))
            } else {
                format!("lower bound {}", num(l.lo[j], 0, 4))
            };
            format!("{} (at its {at})", names[j])
        })
        .collect();
    let _ = writeln!(
        s,
        "  saturated joints: {}",
        if sat.is_empty() {
            "none".into()
        } else {
            sat.join(", ")
        }
    );
    let _ = writeln!(s, "  q̇ ({}) = {} rad/s", l.solver, tuple(&l.qdot, 6));
    s
}

/// The limits part of the JSON report.
fn limits_json(sc: &Scenario, l: &LimitsStep) -> serde_json::Value {
    let names = sc.model.velocity_names(); // the box and `saturated` are per velocity
    let inf = |v: &[f64]| v.iter().map(|x| finite_or_null(*x)).collect::<Vec<_>>();
    json!({
        "solver": l.solver,
        "used": l.used,
        "dt": l.dt,
        "lo": inf(&l.lo),
        "hi": inf(&l.hi),
        "qdot": l.qdot,
        "scales": l.scales,
        "step_scale": l.step_scale,
        "saturated": l.saturated.iter().map(|&j| names[j].clone()).collect::<Vec<_>>(),
        "slacks": l.slacks,
        "inequalities": l.inequalities.iter().map(|(n, s)| (n.clone(), json!(s))).collect::<serde_json::Map<_, _>>(),
    })
}

/// Analysis and solve at `q` with the right-hand sides `desired` (per task).
pub fn compute(
    sc: &Scenario,
    q: &[f64],
    mut desired: Vec<Vec<f64>>,
    settings: PrioritySettings,
    near_singular_ratio: f64,
) -> anyhow::Result<Analysis> {
    let (model, stack) = (&sc.model, sc.stack()?);
    let mut data = Data::new(model);
    let mut state = stack.state(model);
    stack.evaluate(model, &mut data, &mut state, q, None)?;
    let analysis = singularity::analyze(
        stack,
        &state,
        &AnalysisSettings {
            rank_tolerance: settings.rank_tolerance,
            near_singular_ratio,
        },
    )?;
    let mut solver = PrioritySolver::new(model.nv(), &stack.level_dims(), settings.clone())?;
    let n = model.nv();
    for (t, d) in desired.iter_mut().enumerate() {
        for (i, x) in d.iter_mut().enumerate() {
            *x += sc.commands[t].gain * state.errors[t][i];
        }
    }
    solver.load_stack(stack, &state, &desired)?;
    let mut qdot = vec![0.0; n];
    solver.solve(&mut qdot)?;
    let achieved = state
        .jacobians
        .iter()
        .map(|j| {
            (j * nalgebra::DVector::from_column_slice(&qdot))
                .iter()
                .copied()
                .collect()
        })
        .collect();
    Ok(Analysis {
        q: q.to_vec(),
        analysis,
        settings,
        desired,
        qdot,
        achieved,
        levels: solver.reports().to_vec(),
        near_singular_ratio,
        limits: None,
    })
}

fn finite_or_null(x: f64) -> serde_json::Value {
    if x.is_finite() {
        json!(x)
    } else {
        serde_json::Value::Null
    }
}

/// The JSON report.
pub fn to_json(sc: &Scenario, stack: &Stack, a: &Analysis) -> serde_json::Value {
    let level_of = |t: usize| {
        stack
            .levels()
            .iter()
            .position(|l| l.contains(&t))
            .unwrap_or(0)
            + 1
    };
    let tasks: Vec<serde_json::Value> = a
        .analysis
        .tasks
        .iter()
        .enumerate()
        .map(|(i, t)| {
            json!({
                "name": t.name,
                "level": level_of(i),
                "jacobian": json_rows(&t.jacobian),
                "rank": t.rank,
                "singular_values": t.singular_values,
                "manipulability": t.manipulability,
                "condition_number": finite_or_null(t.condition_number),
                "lost_directions": t.lost_directions,
                "null_motions": t.null_motions,
            })
        })
        .collect();
    let levels: Vec<serde_json::Value> = a
        .analysis
        .levels
        .iter()
        .zip(&a.levels)
        .map(|(l, r)| {
            json!({
                "tasks": l.tasks.iter().map(|&t| stack.tasks()[t].name.clone()).collect::<Vec<_>>(),
                "dim": l.dim,
                "rank": l.rank,
                "projected_rank": l.projected_rank,
                "freedom": l.freedom,
                "expected_rank": l.expected_rank,
                "over_determined": l.is_over_determined(),
                "projected_sigma_min": l.projected_sigma_min,
                "condition_number": finite_or_null(l.condition_number),
                "projected_singular_values": l.projected_singular_values,
                "solver_rank": r.rank,
                "damping": r.damping,
                "factorization": match r.factorization { Factorization::Cholesky => "cholesky", Factorization::Svd => "svd" },
                "residual": r.residual,
            })
        })
        .collect();
    let mut extended = json!({
        "jacobian": json_rows(&a.analysis.extended.jacobian),
        "rank": a.analysis.extended.rank,
        "singular_values": a.analysis.extended.singular_values,
    });
    if let Some(d) = a.analysis.extended.det {
        extended["det"] = json!(d);
    }
    let c = &a.analysis.classification;
    json!({
        "scenario": sc.file.name,
        "model": sc.model.name(),
        "coordinates": sc.model.coordinate_names(),
        "q": a.q,
        "method": a.settings.method.as_str(),
        "rank_tolerance": a.settings.rank_tolerance,
        "tasks": tasks,
        "levels": levels,
        "extended": extended,
        "classification": {
            "kind": c.kind.as_str(),
            "tasks": c.tasks,
            "levels": c.levels,
            "conflicts": c.conflicts,
            "condition_number": finite_or_null(c.condition_number),
            "near_singular_ratio": a.near_singular_ratio,
            "description": c.description,
        },
        "desired": a.desired,
        "qdot": a.qdot,
        "achieved": a.achieved,
        "limits": a.limits.as_ref().map(|l| limits_json(sc, l)),
    })
}

/// The human report.
pub fn to_text(sc: &Scenario, stack: &Stack, a: &Analysis) -> String {
    let mut s = String::new();
    let names = sc.model.coordinate_names();
    let _ = writeln!(
        s,
        "scenario {} — model {} ({} coordinates: {})",
        sc.file.name,
        sc.model.name(),
        sc.model.nq(),
        sc.model.coordinates().kind
    );
    let _ = writeln!(s, "q = {} rad ({})", tuple(&a.q, 4), names.join(", "));
    for (i, t) in a.analysis.tasks.iter().enumerate() {
        task_text(&mut s, stack, i, t);
    }
    let _ = writeln!(s);
    for (k, (l, r)) in a.analysis.levels.iter().zip(&a.levels).enumerate() {
        let tasks: Vec<String> = l
            .tasks
            .iter()
            .map(|&t| format!("'{}'", stack.tasks()[t].name))
            .collect();
        let cond = if l.condition_number.is_finite() {
            format!("{:.4e}", l.condition_number)
        } else {
            "∞".into()
        };
        let _ = writeln!(
            s,
            "level {} ({}): rank {} of {}, {} degree(s) of freedom left{}; projected J{}·P{} rank {} of {}, σ_min {}, condition number {cond}{}",
            k + 1,
            tasks.join(" + "),
            l.rank,
            l.dim,
            l.freedom,
            if l.is_over_determined() {
                " (over-determined)"
            } else {
                ""
            },
            k + 1,
            k,
            l.projected_rank,
            l.expected_rank,
            num(l.projected_sigma_min, 0, 6),
            if r.damping > 0.0 {
                format!(", damping λ = {:.4}", r.damping)
            } else {
                String::new()
            }
        );
    }
    let e = &a.analysis.extended;
    let _ = writeln!(
        s,
        "extended Jacobian J_E ({}×{}): rank {}{}",
        e.jacobian.nrows(),
        e.jacobian.ncols(),
        e.rank,
        e.det
            .map(|d| format!(", det J_E = {}", num(d, 0, 6)))
            .unwrap_or_default()
    );
    let _ = writeln!(s, "\n{}", a.analysis.classification.description);
    let _ = writeln!(
        s,
        "\nq̇ ({}{}) = {} rad/s",
        a.settings.method.as_str(),
        if a.limits.is_some() {
            ", without the limits"
        } else {
            ""
        },
        tuple(&a.qdot, 6)
    );
    for (i, t) in stack.tasks().iter().enumerate() {
        let res: Vec<f64> = a.desired[i]
            .iter()
            .zip(&a.achieved[i])
            .map(|(d, x)| d - x)
            .collect();
        let _ = writeln!(
            s,
            "  task '{}': desired {}, achieved J q̇ = {}, difference {}",
            t.name,
            tuple(&a.desired[i], 6),
            tuple(&a.achieved[i], 6),
            tuple(&res, 6)
        );
    }
    if let Some(l) = &a.limits {
        s.push_str(&limits_text(sc, l));
    }
    s
}

/// The text of task `i` of the stack's analysis: its level, J, rank, σ, manipulability,
/// condition number, lost directions and null motions.
fn task_text(s: &mut String, stack: &Stack, i: usize, t: &TaskAnalysis) {
    let level = stack
        .levels()
        .iter()
        .position(|l| l.contains(&i))
        .unwrap_or(0)
        + 1;
    let _ = writeln!(
        s,
        "\ntask '{}' (level {level}, dimension {})",
        t.name,
        t.jacobian.nrows()
    );
    for (k, row) in matrix_rows(&t.jacobian, 9, 4).iter().enumerate() {
        let _ = writeln!(s, "  {} {row}", if k == 0 { "J =" } else { "   " });
    }
    let cond = if t.condition_number.is_finite() {
        format!("{:.4}", t.condition_number)
    } else {
        "∞".into()
    };
    let _ = writeln!(
        s,
        "  rank {} of {}, σ = {}, manipulability {:.6}, condition number {cond}",
        t.rank,
        t.jacobian.nrows(),
        tuple(&t.singular_values, 6),
        t.manipulability
    );
    if t.is_singular() {
        let _ = writeln!(
            s,
            "  SINGULAR: lost task directions {}",
            t.lost_directions
                .iter()
                .map(|d| tuple(d, 4))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let _ = writeln!(
        s,
        "  joint motions that leave it unchanged: {}",
        if t.null_motions.is_empty() {
            "none".into()
        } else {
            t.null_motions
                .iter()
                .map(|d| tuple(d, 4))
                .collect::<Vec<_>>()
                .join(", ")
        }
    );
}
