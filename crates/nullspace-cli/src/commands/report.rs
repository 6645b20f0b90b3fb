//! `nullspace report SCENARIO [--out DIR]`: a self-contained `index.html` (inline SVG plots,
//! an animated drawing of the robot, no network) and the CSVs its plots come from.
//!
//! * Kinematic scenarios (with tasks): a CLIK run by the exact and by the damped solver, side
//!   by side — task errors, joint positions and velocities, σ_min per level with every entry
//!   into a singular band marked and classified — and the singularity map.
//! * Dynamic scenarios (with constraints or an input): the simulation — q, q̇, λ, |h| on a log
//!   scale and the energy.

use super::{simulate, singularities};
use crate::html::{Animation, Page, chain_points};
use crate::plot::{LineChart, Series};
use crate::scenario_args::ScenarioArgs;
use crate::{Failure, Outcome};
use anyhow::Context;
use nullspace::Data;
use nullspace::io::scenario::Scenario;
use nullspace::redundancy::clik::{self, ClikRun};
use nullspace::redundancy::{Method, PrioritySettings};
use nullspace::singularity::{self, AnalysisSettings};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `report`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Output folder.
    #[arg(long, default_value = "nullspace-report")]
    out: PathBuf,
}

fn norm(e: &[f64]) -> f64 {
    e.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The entries of each level into σ_min < ε along a run, classified at that sample.
fn singular_marks(sc: &Scenario, run: &ClikRun, eps: f64) -> anyhow::Result<Vec<(f64, String)>> {
    let stack = sc.stack()?;
    let mut data = Data::new(&sc.model);
    let mut state = stack.state(&sc.model);
    let mut marks = Vec::new();
    let mut inside = vec![false; stack.levels().len()];
    for s in &run.samples {
        for (k, sigma) in s.sigma_min.iter().enumerate() {
            let now = *sigma < eps;
            if now && !inside[k] {
                stack.evaluate(&sc.model, &mut data, &mut state, &s.q, None)?;
                let a = singularity::analyze(
                    stack,
                    &state,
                    &AnalysisSettings {
                        rank_tolerance: eps,
                    },
                )?;
                let c = &a.classification;
                let what = match c.kind {
                    singularity::SingularityKind::TaskSingular => {
                        format!("task singular: {}", c.tasks.join(", "))
                    }
                    singularity::SingularityKind::AlgorithmicSingular => {
                        format!(
                            "algorithmic: levels {}",
                            c.levels
                                .iter()
                                .map(|l| l.to_string())
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    }
                    singularity::SingularityKind::Regular => {
                        format!("level {} near-singular", k + 1)
                    }
                };
                marks.push((s.t, what));
            }
            inside[k] = now;
        }
    }
    Ok(marks)
}

fn clik_animation(sc: &Scenario, run: &ClikRun, name: &str) -> Animation {
    let mut data = Data::new(&sc.model);
    let stride = (run.samples.len() / 400).max(1);
    let picked: Vec<_> = run.samples.iter().step_by(stride).collect();
    Animation {
        name: name.to_string(),
        t: picked.iter().map(|s| s.t).collect(),
        points: picked
            .iter()
            .map(|s| chain_points(&sc.model, &mut data, &s.q))
            .collect(),
        marks: picked.iter().map(|_| Vec::new()).collect(),
    }
}

/// The kinematic section: CLIK exact vs damped, plots, marks, animation, map.
pub fn kinematic_section(
    page: &mut Page,
    sc: &Scenario,
    out: &Path,
    files: &mut Vec<PathBuf>,
) -> anyhow::Result<()> {
    let stack = sc.stack()?;
    let exact = clik::run(
        sc,
        &PrioritySettings {
            method: Method::Exact,
            ..sc.settings.clone()
        },
    )?;
    let damped = clik::run(
        sc,
        &PrioritySettings {
            method: Method::Damped,
            ..sc.settings.clone()
        },
    )?;
    let eps = sc.settings.damping_threshold;
    let marks = singular_marks(sc, &damped, eps)?;
    page.heading(&format!(
        "{}: closed-loop inverse kinematics, exact and damped",
        sc.file.name
    ));
    page.paragraph(&format!(
        "Δt = {} s, {} s, gains {}; damping threshold ε = {eps}, λ_max = {}; rank tolerance {}. Exact: {}. Damped: {}.",
        sc.dt,
        sc.duration,
        sc.commands.iter().map(|c| c.gain.to_string()).collect::<Vec<_>>().join(", "),
        sc.settings.max_damping,
        sc.settings.rank_tolerance,
        outcome(&exact),
        outcome(&damped)
    ));
    let names = sc.model.coordinate_names();
    let t = |r: &ClikRun| r.samples.iter().map(|s| s.t).collect::<Vec<_>>();
    let mut series = Vec::new();
    for (run, label) in [(&exact, "exact"), (&damped, "damped")] {
        for (k, level) in stack.levels().iter().enumerate() {
            series.push(Series {
                name: format!("level {} ({label})", k + 1),
                x: t(run),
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
    let chart = |title: &str, y: &str, series: Vec<Series>, log_y: bool| {
        LineChart {
            title: title.into(),
            x_label: "t (s)".into(),
            y_label: y.into(),
            series,
            log_y,
            markers: marks.clone(),
        }
        .to_svg(900.0, 340.0)
    };
    page.svg(&chart(
        "task errors per priority level",
        "|e|",
        series,
        false,
    ));
    let joint_series = |run: &ClikRun, label: &str, vel: bool| -> Vec<Series> {
        (0..names.len())
            .map(|i| Series {
                name: format!("{} ({label})", names[i]),
                x: t(run),
                y: run
                    .samples
                    .iter()
                    .map(|s| if vel { s.qdot[i] } else { s.q[i] })
                    .collect(),
            })
            .collect()
    };
    page.svg(&chart(
        "joint positions",
        "q (rad or m)",
        joint_series(&damped, "damped", false),
        false,
    ));
    let mut vel = joint_series(&damped, "damped", true);
    vel.push(Series {
        name: "|q̇| exact".into(),
        x: t(&exact),
        y: exact.samples.iter().map(|s| s.qdot_norm()).collect(),
    });
    page.svg(&chart(
        "joint velocities (and |q̇| of the exact solution)",
        "q̇ (rad/s or m/s)",
        vel,
        false,
    ));
    let mut sig = Vec::new();
    for (run, label) in [(&exact, "exact"), (&damped, "damped")] {
        for k in 0..stack.levels().len() {
            sig.push(Series {
                name: format!("level {} ({label})", k + 1),
                x: t(run),
                y: run
                    .samples
                    .iter()
                    .map(|s| s.sigma_min[k].max(1e-12))
                    .collect(),
            });
        }
    }
    page.svg(&chart(
        "σ_min of each level's projected Jacobian (marks: entries below ε, classified)",
        "σ_min",
        sig,
        true,
    ));
    page.animation(
        "clik",
        vec![
            clik_animation(sc, &exact, "exact (eq. 4)"),
            clik_animation(sc, &damped, "damped least squares"),
        ],
    );
    if sc.model.nq() >= 2 {
        let sw = singularities::sweep(
            sc,
            [0, 1],
            &sc.initial_q,
            (-std::f64::consts::PI, std::f64::consts::PI),
            61,
            eps,
            false,
        )?;
        let fixed: Vec<String> = (2..sc.model.nq())
            .map(|i| format!("{} = {:.3}", names[i], sc.initial_q[i]))
            .collect();
        page.svg(&sw.svg(sc, &fixed.join(", ")));
        let p = out.join("singularities.csv");
        crate::write_file(&p, &sw.csv(sc, stack))?;
        files.push(p);
    }
    for (name, run) in [("clik_exact.csv", &exact), ("clik_damped.csv", &damped)] {
        let p = out.join(name);
        crate::write_file(&p, &super::demo_priority::clik_csv(sc, stack, run))?;
        files.push(p);
    }
    Ok(())
}

fn outcome(r: &ClikRun) -> String {
    match r.outcome {
        clik::ClikOutcome::Completed => format!(
            "completed, max |q̇| = {:.3} rad/s",
            r.samples.iter().map(|s| s.qdot_norm()).fold(0.0, f64::max)
        ),
        clik::ClikOutcome::Diverged { t, joint_speed } => {
            format!("diverged at t = {t:.3} s (joint speed {joint_speed:.1})")
        }
    }
}

/// The dynamic section: the simulation's plots and animation.
pub fn dynamic_section(
    page: &mut Page,
    sc: &Scenario,
    out: &Path,
    files: &mut Vec<PathBuf>,
) -> anyhow::Result<()> {
    let r = nullspace::sim::constrained::simulate(sc, &mut |_| {})?;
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
    page.pre(&simulate::summary_text(&r));
    for (_, svg) in simulate::plots(sc, &r) {
        page.svg(&svg);
    }
    let mut data = Data::new(&sc.model);
    let stride = (r.samples.len() / 400).max(1);
    let picked: Vec<_> = r.samples.iter().step_by(stride).collect();
    page.animation(
        "sim",
        vec![Animation {
            name: "simulation".into(),
            t: picked.iter().map(|s| s.t).collect(),
            points: picked
                .iter()
                .map(|s| chain_points(&sc.model, &mut data, &s.q))
                .collect(),
            marks: picked.iter().map(|_| Vec::new()).collect(),
        }],
    );
    files.extend(simulate::write_outputs(sc, &r, out)?);
    Ok(())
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

pub fn run(args: Args) -> Outcome {
    let result = (|| -> anyhow::Result<Vec<PathBuf>> {
        let sc = args.scenario.load()?;
        std::fs::create_dir_all(&args.out)
            .with_context(|| format!("--out {}", args.out.display()))?;
        let mut page = Page::new(&format!("nullspace report: {}", sc.file.name));
        if let Some(d) = &sc.file.description {
            page.paragraph(d);
        }
        let mut files = Vec::new();
        if sc.stack.is_some() {
            kinematic_section(&mut page, &sc, &args.out, &mut files)?;
        }
        if !sc.constraints.is_empty() || sc.file.input.is_some() {
            dynamic_section(&mut page, &sc, &args.out, &mut files)?;
        }
        let p = args.out.join("index.html");
        crate::write_file(&p, &page.finish(&footer(&[&sc])))?;
        files.insert(0, p);
        Ok(files)
    })();
    let files = result.map_err(Failure::input)?;
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}
