//! The sections of the HTML report (`report`, `demo`): the kinematic section (CLIK runs
//! exact against damped, their plots with singular crossings marked and classified, the
//! animation, the singularity map), the dynamic section (a simulation) and the footer.
//!
//! Which plots are drawn is a list of kinds ([`PLOT_KINDS`], `--plot`, `[report] plots`): a
//! new plot is one entry of the builders in [`kinematic_section_with`].

use crate::artifacts::clik::ClikPair;
use crate::artifacts::singularity_map::SingularityMap;
use crate::render::features::{clik_animation, constraint_loci, marked_frames};
use crate::render::html::{Animation, Page};
use crate::render::plot::{Band, LineChart, Plot, Series};
use nullspace::io::scenario::Scenario;
use nullspace::redundancy::clik::ClikRun;
use nullspace::sim::constrained::SimResult;
use nullspace::singularity::{AnalysisSettings, Classification, SingularityKind};
use nullspace::{Data, singularity};

/// The plots a report can draw, by the name `--plot` and `[report] plots` take, with what
/// each shows (kinematic scenarios: the CLIK runs; dynamic ones: the simulation).
pub const PLOT_KINDS: &[(&str, &str)] = &[
    (
        "errors",
        "task error per priority level, |e| (m or rad), log scale",
    ),
    (
        "joints",
        "joint positions q (rad or m), with the limit bands",
    ),
    (
        "velocities",
        "joint velocities q̇ (rad/s or m/s), with the limit bands",
    ),
    (
        "sigma",
        "σ_min of each level's projected Jacobian, log scale",
    ),
    ("manipulability", "√det(J Jᵀ) of each task"),
    (
        "scales",
        "scale factors s_k (SNS) and α (exact, damped) under joint limits (1)",
    ),
    (
        "slacks",
        "level achievement of the hierarchical QP: slack ‖w_k‖ of each level",
    ),
    ("map", "the singularity map over two coordinates (rad)"),
    ("energy", "simulation: kinetic + potential energy (J)"),
    ("lambda", "simulation: constraint multipliers λ (N or N·m)"),
    (
        "residuals",
        "simulation: constraint residuals |h| (m or rad), log scale",
    ),
];

/// Which of [`PLOT_KINDS`] a report draws.
pub struct Selection(Option<Vec<&'static str>>);

impl Selection {
    /// Every plot.
    pub fn all() -> Self {
        Selection(None)
    }

    /// The plots named in `names` (`what` says where they come from, for the message);
    /// an empty list selects all.
    pub fn parse(what: &str, names: &[String]) -> anyhow::Result<Self> {
        let mut kinds = Vec::new();
        for n in names.iter().map(|n| n.trim()).filter(|n| !n.is_empty()) {
            let Some((kind, _)) = PLOT_KINDS.iter().find(|(k, _)| *k == n) else {
                let list: Vec<&str> = PLOT_KINDS.iter().map(|(k, _)| *k).collect();
                anyhow::bail!(
                    "{what}: unknown plot '{n}'; the plots are {}",
                    list.join(", ")
                );
            };
            kinds.push(*kind);
        }
        Ok(Selection((!kinds.is_empty()).then_some(kinds)))
    }

    /// Whether the plot `kind` is drawn.
    pub fn wants(&self, kind: &str) -> bool {
        self.0.as_ref().is_none_or(|k| k.contains(&kind))
    }
}

fn norm(e: &[f64]) -> f64 {
    e.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// What a classification says in a plot's marker: `near singular: level 2 (κ = 5.2e5)`.
fn mark_label(c: &Classification) -> String {
    let levels = c
        .levels
        .iter()
        .map(|l| l.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    match c.kind {
        SingularityKind::TaskSingular => format!("task singular: {}", c.tasks.join(", ")),
        SingularityKind::AlgorithmicSingular => format!("algorithmic: levels {levels}"),
        SingularityKind::NearSingular => {
            let mut what: Vec<String> = c.tasks.iter().map(|t| format!("'{t}'")).collect();
            if !levels.is_empty() {
                what.push(format!("level {levels}"));
            }
            format!(
                "near singular: {} (κ = {:.1e})",
                what.join(", "),
                c.condition_number
            )
        }
        SingularityKind::Regular => "regular".into(),
    }
}

/// The samples where a run enters a class other than regular (or changes between such
/// classes), labelled with it: the marks of the plots.
fn singular_marks(run: &ClikRun, classes: &[Classification]) -> Vec<(f64, String)> {
    let mut marks = Vec::new();
    let mut before: Option<(SingularityKind, &[usize])> = None;
    for (s, c) in run.samples.iter().zip(classes) {
        let now = (c.kind, c.levels.as_slice());
        if c.kind != SingularityKind::Regular && before != Some(now) {
            marks.push((s.t, mark_label(c)));
        }
        before = Some(now);
    }
    marks
}

/// At most about 400 of a run's samples, the last one always included.
pub fn thin<T>(samples: &[T]) -> impl Iterator<Item = &T> {
    let stride = (samples.len() / 400).max(1);
    let last = samples.len().saturating_sub(1);
    samples
        .iter()
        .enumerate()
        .filter(move |(i, _)| i % stride == 0 || *i == last)
        .map(|(_, s)| s)
}

/// The kinematic section of a page: the CLIK runs exact against damped (plots, singular
/// crossings marked and classified, the animation) and the singularity map.
pub fn kinematic_section(
    page: &mut Page,
    sc: &Scenario,
    runs: &ClikPair,
    map: Option<&SingularityMap>,
) -> anyhow::Result<()> {
    kinematic_section_with(page, sc, runs, map, &Selection::all()).map(|_| ())
}

/// [`kinematic_section`] drawing the selected plots only; returns them (for `--svg`).
pub fn kinematic_section_with(
    page: &mut Page,
    sc: &Scenario,
    runs: &ClikPair,
    map: Option<&SingularityMap>,
    sel: &Selection,
) -> anyhow::Result<Vec<Plot>> {
    let (exact, damped) = (&runs.exact, &runs.damped);
    let eps = sc.settings.damping_threshold;
    page.heading(&format!(
        "{}: closed-loop inverse kinematics, exact and damped{}",
        sc.file.name,
        runs.sns
            .as_ref()
            .map(|(r, _)| format!(" (and {}, {})", r.solver, solver_words(r)))
            .unwrap_or_default()
    ));
    page.paragraph(&format!(
        "Δt = {} s, {} s, gains {}; damping threshold ε = {eps}, λ_max = {}; rank tolerance {}; near singular above a condition number of {} (as `analyze`). Exact: {}. Damped: {}. Joint limits: exact {}; damped {}.{}",
        sc.dt,
        sc.duration,
        sc.commands.iter().map(|c| c.gain.to_string()).collect::<Vec<_>>().join(", "),
        sc.settings.max_damping,
        sc.settings.rank_tolerance,
        1.0 / AnalysisSettings::default().near_singular_ratio,
        outcome(sc, exact),
        outcome(sc, damped),
        limits_sentence(exact),
        limits_sentence(damped),
        solver_sentence(sc, runs)
    ));
    let marks = singular_marks(damped, &runs.damped_classes);
    // each plot kind is one entry: (name, builder); a builder returns None when it has
    // nothing to draw for this scenario
    type Builder<'a> = Box<dyn Fn() -> anyhow::Result<Option<String>> + 'a>;
    let builders: Vec<(&'static str, Builder)> = vec![
        (
            "errors",
            Box::new(|| Ok(Some(error_plot(sc, runs, &marks)?))),
        ),
        (
            "joints",
            Box::new(|| Ok(Some(joint_plot(sc, runs, &marks, false)))),
        ),
        (
            "velocities",
            Box::new(|| Ok(Some(joint_plot(sc, runs, &marks, true)))),
        ),
        (
            "sigma",
            Box::new(|| Ok(Some(sigma_plot(sc, runs, &marks)?))),
        ),
        (
            "manipulability",
            Box::new(|| Ok(Some(manipulability_plot(sc, runs, &marks)?))),
        ),
        ("scales", Box::new(|| Ok(scale_plot(runs, &marks)))),
        (
            "slacks",
            Box::new(|| {
                Ok(runs
                    .sns
                    .as_ref()
                    .and_then(|(r, _)| crate::artifacts::hqp::slack_plot(r, &marks)))
            }),
        ),
    ];
    let mut plots = Vec::new();
    for (kind, build) in &builders {
        if sel.wants(kind)
            && let Some(svg) = build()?
        {
            let plot = Plot::new(kind, kind, svg);
            page.plot(&plot);
            plots.push(plot);
        }
    }
    let mut animations = vec![
        clik_animation(sc, exact, "exact (eq. 4)")?,
        clik_animation(sc, damped, "damped least squares")?,
    ];
    if let Some((r, _)) = &runs.sns {
        animations.push(clik_animation(
            sc,
            r,
            &format!("{} ({})", r.solver, solver_words(r)),
        )?);
    }
    page.animation("clik", animations);
    if let Some(map) = map.filter(|_| sel.wants("map")) {
        let plot = Plot::new("map", "singularity_map", map.svg.clone());
        page.plot(&plot);
        plots.push(plot);
    }
    Ok(plots)
}

/// The indices of the exact run's series (the first `per_run`) when a run also drawn
/// stays bounded: the exact run's spikes near a singularity (or its divergence) set a
/// plot's y range only by their quantiles (see [`LineChart::to_svg_clipped`]).
fn exact_series(per_run: usize) -> Vec<usize> {
    (0..per_run).collect()
}

fn times(r: &ClikRun) -> Vec<f64> {
    r.samples.iter().map(|s| s.t).collect()
}

/// A chart against time with the singular marks.
fn time_chart(
    title: &str,
    y: &str,
    series: Vec<Series>,
    log_y: bool,
    marks: &[(f64, String)],
) -> LineChart {
    LineChart {
        title: title.into(),
        x_label: "t (s)".into(),
        y_label: y.into(),
        series,
        log_y,
        markers: marks.to_vec(),
    }
}

/// The task errors per priority level of every run, on a log scale.
fn error_plot(sc: &Scenario, runs: &ClikPair, marks: &[(f64, String)]) -> anyhow::Result<String> {
    let stack = sc.stack()?;
    let mut series = Vec::new();
    for (label, run, _) in runs.all() {
        for (k, level) in stack.levels().iter().enumerate() {
            series.push(Series {
                name: format!("level {} ({label})", k + 1),
                x: times(run),
                y: run
                    .samples
                    .iter()
                    .map(|s| {
                        norm(
                            &level
                                .iter()
                                .flat_map(|&i| s.errors[i].clone())
                                .collect::<Vec<_>>(),
                        )
                    })
                    .collect(),
            });
        }
    }
    let clip = exact_series(stack.levels().len());
    Ok(time_chart(
        "task errors per priority level",
        "|e| (m or rad, log scale)",
        series,
        true,
        marks,
    )
    .to_svg_clipped(900.0, 340.0, &[], &clip))
}

/// σ_min of each level's projected Jacobian, exact and damped, on a log scale.
fn sigma_plot(sc: &Scenario, runs: &ClikPair, marks: &[(f64, String)]) -> anyhow::Result<String> {
    let levels = sc.stack()?.levels().len();
    let mut sig = Vec::new();
    for (run, label) in [(&runs.exact, "exact"), (&runs.damped, "damped")] {
        for k in 0..levels {
            sig.push(Series {
                name: format!("level {} ({label})", k + 1),
                x: times(run),
                y: run
                    .samples
                    .iter()
                    .map(|s| s.sigma_min[k].max(1e-12))
                    .collect(),
            });
        }
    }
    let clip = exact_series(levels);
    Ok(time_chart(
        "σ_min of each level's projected Jacobian (marks: entries into a singular or near-singular class)",
        "σ_min (units of J: m/rad or 1, log scale)",
        sig,
        true,
        marks,
    )
    .to_svg_clipped(900.0, 340.0, &[], &clip))
}

/// The manipulability √det(J Jᵀ) of every task along the run the joint plots show.
fn manipulability_plot(
    sc: &Scenario,
    runs: &ClikPair,
    marks: &[(f64, String)],
) -> anyhow::Result<String> {
    let stack = sc.stack()?;
    let run = runs.shown();
    let mut data = Data::new(&sc.model);
    let mut state = stack.state(&sc.model);
    let settings = AnalysisSettings::default();
    let mut w = vec![Vec::new(); stack.tasks().len()];
    for s in &run.samples {
        stack.evaluate(&sc.model, &mut data, &mut state, &s.q, None)?;
        let a = singularity::analyze(stack, &state, &settings)?;
        for (wi, t) in w.iter_mut().zip(&a.tasks) {
            wi.push(t.manipulability);
        }
    }
    let series = stack
        .tasks()
        .iter()
        .zip(w)
        .map(|(t, y)| Series {
            name: format!("{} ({})", t.name, run.solver),
            x: times(run),
            y,
        })
        .collect();
    Ok(time_chart(
        "manipulability √det(J Jᵀ) of each task (0 at a task singularity)",
        "w (m^r for r position rows, 1 for rotations)",
        series,
        false,
        marks,
    )
    .to_svg(900.0, 300.0))
}

/// The joint positions (or velocities, `vel`) of the shown run (SNS, else damped), with the
/// limit bands of the model when the runs used them.
fn joint_plot(sc: &Scenario, runs: &ClikPair, marks: &[(f64, String)], vel: bool) -> String {
    let names = sc.model.coordinate_names();
    // nv < nq with a multi-DoF joint: q̇ is drawn per velocity
    let vnames = sc.model.velocity_names();
    let run = runs.shown();
    let label = run.solver;
    let t: Vec<f64> = run.samples.iter().map(|s| s.t).collect();
    let series = |vel: bool| -> Vec<Series> {
        let names = if vel { vnames.as_slice() } else { names };
        (0..names.len())
            .map(|i| Series {
                name: format!("{} ({label})", names[i]),
                x: t.clone(),
                y: run
                    .samples
                    .iter()
                    .map(|s| if vel { s.qdot[i] } else { s.q[i] })
                    .collect(),
            })
            .collect()
    };
    // the bands are per coordinate: on a model with a multi-DoF joint the limits are per
    // velocity (ModelLimits::from_model) and are not drawn
    let limits = (run.limits_used && sc.model.is_euclidean())
        .then(|| nullspace::redundancy::clik::clik_limits(&sc.model))
        .flatten();
    let bands = |vel: bool| -> Vec<Band> {
        limits.as_ref().map_or_else(Vec::new, |l| {
            (0..names.len())
                .map(|i| {
                    let (lo, hi) = if vel {
                        (l.v_min[i], l.v_max[i])
                    } else {
                        (l.q_min[i], l.q_max[i])
                    };
                    // shaded for a joint that reaches this limit in the run
                    let value = |s: &nullspace::redundancy::clik::ClikSample| {
                        if vel { s.qdot[i] } else { s.q[i] }
                    };
                    let near = |x: f64, limit: f64| (x - limit).abs() <= 1e-9 * (1.0 + limit.abs());
                    Band {
                        series: i,
                        lo,
                        hi,
                        shaded: (
                            run.samples
                                .iter()
                                .any(|s| value(s) <= lo || near(value(s), lo)),
                            run.samples
                                .iter()
                                .any(|s| value(s) >= hi || near(value(s), hi)),
                        ),
                    }
                })
                .filter(|b| b.lo.is_finite() || b.hi.is_finite())
                .collect()
        })
    };
    let chart = |title: &str, y: &str, series: Vec<Series>| LineChart {
        title: title.into(),
        x_label: "t (s)".into(),
        y_label: y.into(),
        series,
        log_y: false,
        markers: marks.to_vec(),
    };
    let with_limits = if limits.is_some() {
        " (dashed: the joint limits; shaded beyond a limit that the joint reaches)"
    } else {
        ""
    };
    if !vel {
        return chart(
            &format!("joint positions{with_limits}"),
            "q (rad or m)",
            series(false),
        )
        .to_svg_with_bands(900.0, 340.0, &bands(false));
    }
    let mut v = series(true);
    v.push(Series {
        name: "|q̇| exact".into(),
        x: times(&runs.exact),
        y: runs.exact.samples.iter().map(|s| s.qdot_norm()).collect(),
    });
    // the exact run's |q̇| sets the range by its quantiles only
    let clip = vec![v.len() - 1];
    chart(
        &format!("joint velocities (and |q̇| of the exact solution){with_limits}"),
        "q̇ (rad/s or m/s)",
        v,
    )
    .to_svg_clipped(900.0, 340.0, &bands(true), &clip)
}

/// The scale factors over time: s_k of the SNS run, and α (the uniform scale of q̇) of
/// the exact and damped runs when they used limits. Nothing when neither applies.
fn scale_plot(runs: &ClikPair, marks: &[(f64, String)]) -> Option<String> {
    let mut series = Vec::new();
    if let Some((r, _)) = &runs.sns {
        let levels = r.samples.first().map_or(0, |s| s.scales.len());
        for k in 0..levels {
            series.push(Series {
                name: format!("s{} ({})", k + 1, r.solver),
                x: r.samples.iter().map(|s| s.t).collect(),
                y: r.samples.iter().map(|s| s.scales[k]).collect(),
            });
        }
    }
    for r in [&runs.exact, &runs.damped] {
        if r.limits_used {
            series.push(Series {
                name: format!("α ({})", r.solver),
                x: r.samples.iter().map(|s| s.t).collect(),
                y: r.samples.iter().map(|s| s.step_scale).collect(),
            });
        }
    }
    if series.is_empty() {
        return None;
    }
    let svg = LineChart {
        title: "scale factors: s_k per level (SNS) and α of q̇ (exact, damped) — 1 when the step fits the joint limits".into(),
        x_label: "t (s)".into(),
        y_label: "scale (1)".into(),
        series,
        log_y: false,
        markers: marks.to_vec(),
    }
    .to_svg_with_bands(900.0, 300.0, &[]);
    Some(svg.replacen("<svg", r#"<svg class="scale-factors""#, 1))
}

/// Which solvers ran and whether the limits were on (with a leading space; empty for the
/// exact and damped runs of a model without limits, the exam's case, whose page is as it was).
fn solver_sentence(sc: &Scenario, runs: &ClikPair) -> String {
    let has_limits = nullspace::redundancy::clik::clik_limits(&sc.model).is_some();
    if !has_limits && runs.sns.is_none() {
        return String::new();
    }
    let limits = if runs.exact.limits_used {
        "on (the model's position and velocity limits as the velocity box over T = Δt; exact and damped steps that do not fit are scaled uniformly, direction kept)"
    } else if has_limits {
        "off (--no-limits or [clik] limits = false)"
    } else {
        "none in the model"
    };
    let mut s = format!(
        " Solver: {}; joint limits {limits}.",
        sc.solver_choice().name()
    );
    let names = sc.model.velocity_names(); // limited_joints are velocity indices
    for (label, r, _) in runs.all() {
        if r.limits_used {
            let joints: Vec<&str> = r
                .limited_joints
                .iter()
                .map(|&j| names[j].as_str())
                .collect();
            s.push_str(&format!(
                " {label}: {} of {} steps scaled by the limits{}.",
                r.steps_scaled,
                r.steps,
                if joints.is_empty() {
                    String::new()
                } else {
                    format!(", joints at a bound: {}", joints.join(", "))
                }
            ));
        }
    }
    s
}

/// What the scenario's own solver is, for headings.
fn solver_words(r: &ClikRun) -> &'static str {
    if crate::artifacts::hqp::is_hqp(r) {
        "the hierarchical QP with the inequality tasks; exact and damped run without them"
    } else {
        "saturation in the null space"
    }
}

fn outcome(sc: &Scenario, r: &ClikRun) -> String {
    format!(
        "{}, max |q̇| = {:.3} rad/s",
        crate::artifacts::runs::clik_outcome_text(sc, r),
        r.samples.iter().map(|s| s.qdot_norm()).fold(0.0, f64::max)
    )
}

fn limits_sentence(r: &ClikRun) -> String {
    if r.limits.is_empty() {
        return "within the position and velocity limits".into();
    }
    let v: Vec<String> = r.limits.iter().map(|v| v.to_string()).collect();
    format!("LEFT THE LIMITS (reported, not enforced): {}", v.join("; "))
}

/// The dynamic section of a page: the simulation's plots and its animation, with the
/// constraints drawn.
pub fn dynamic_section(page: &mut Page, sc: &Scenario, r: &SimResult) {
    dynamic_section_with(page, sc, r, &Selection::all());
}

/// The kind of a simulation plot of [`crate::artifacts::simulation::plots`], by its file name.
fn simulation_kind(file: &str) -> &'static str {
    match file {
        "q.svg" => "joints",
        "qdot.svg" => "velocities",
        "energy.svg" => "energy",
        "lambda.svg" => "lambda",
        _ => "residuals",
    }
}

/// [`dynamic_section`] drawing the selected plots only; returns them (for `--svg`).
pub fn dynamic_section_with(
    page: &mut Page,
    sc: &Scenario,
    r: &SimResult,
    sel: &Selection,
) -> Vec<Plot> {
    page.heading(&format!("{}: simulation", sc.file.name));
    page.paragraph(&format!(
        "{:?}, Δt = {} s, {} s, projection {}, Baumgarte {:?}, method {}.",
        sc.simulation.integrator,
        sc.simulation.dt,
        sc.simulation.duration,
        sc.simulation.project,
        sc.simulation.baumgarte,
        if sc.simulation.projection_method {
            "projection (exam)"
        } else {
            "KKT"
        }
    ));
    page.pre(&crate::artifacts::simulation::summary_text(r));
    let mut plots = Vec::new();
    for (file, svg) in crate::artifacts::simulation::plots(sc, r) {
        let kind = simulation_kind(file);
        if sel.wants(kind) {
            let stem = format!("simulation_{}", file.trim_end_matches(".svg"));
            let plot = Plot::new(kind, &stem, svg);
            page.plot(&plot);
            plots.push(plot);
        }
    }
    let mut anim = Animation::new(
        "simulation",
        &sc.model,
        marked_frames(sc),
        constraint_loci(sc),
    );
    for s in thin(&r.samples) {
        anim.push(&sc.model, s.t, &s.q, Vec::new());
    }
    page.animation("sim", vec![anim]);
    plots
}

/// The page footer: what produced the numbers.
pub fn footer(sources: &[&Scenario]) -> String {
    let s: Vec<String> = sources
        .iter()
        .map(|sc| {
            format!(
                "scenario {} ({}), model {}",
                sc.file.name,
                sc.source,
                sc.model.name()
            )
        })
        .collect();
    format!(
        "nullspace {} — {}; every number on this page was computed by this run.",
        env!("CARGO_PKG_VERSION"),
        s.join("; ")
    )
}
