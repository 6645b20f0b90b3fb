//! `nullspace report SCENARIO [--out DIR]`: a self-contained `index.html` (inline SVG plots,
//! an animated drawing of the robot, no network) and the CSVs its plots come from.
//!
//! * Kinematic scenarios (with tasks): a CLIK run by the exact and by the damped solver, side
//!   by side — task errors, joint positions and velocities, σ_min per level with every entry
//!   into a singular band marked and classified — and the singularity map. With `[solver]
//!   method = "sns"` or `"osns"` the SNS run is added (its joints are the ones plotted), with
//!   `"hqp"` the hierarchical QP's run with the inequality tasks (and a plot of its slack per
//!   level, `crate::artifacts::hqp`). The
//!   runs use the model's joint limits unless `--no-limits`: the joint plots then draw them
//!   (dashed, shaded beyond a limit the joint reaches), a plot shows the scale factors over
//!   time (s_k of SNS, α of exact and damped), and the CSVs gain their columns.
//! * Dynamic scenarios (with constraints or an input): the simulation — q, q̇, λ, |h| on a log
//!   scale and the energy.
//!
//! Which plots are drawn is a list of kinds ([`PLOT_KINDS`], `--plot`, `[report] plots`): a
//! new plot is one entry of the builders in [`kinematic_section_with`]. `--svg DIR` and
//! `--png DIR` write each drawn plot as a file, and the robot at `--snapshot-times`
//! ([`crate::render::snapshot`], rasterised by [`crate::render::images`]).

use crate::artifacts::clik::{ClikPair, kinematic_files};
use crate::artifacts::singularity_map::SingularityMap;
use crate::render::html::Page;
use crate::render::plot::Plot;
use crate::render::report::{Selection, dynamic_section_with, footer, kinematic_section_with};
use crate::scenario_args::{ScenarioArgs, SimulationArgs};
use crate::{Failure, Outcome};
use anyhow::Context;
use nullspace::io::scenario::Scenario;
use nullspace::sim::constrained::SimResult;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `report`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  nullspace report builtin:ex1 --out ex1-report\n  nullspace report builtin:ex2 --out ex2-report\n  nullspace report builtin:ex1 --duration 3 --dt 0.005 --out ex1-long\n  nullspace report builtin:ex1 --plot errors,sigma,map --map q2,q3 --map-range q2=-1:1\n  nullspace report builtin:ex1 --png figures --snapshot-times 0,0.5,1\n\nPlots (--plot, [report] plots): errors, joints, velocities, sigma, manipulability, scales, slacks, map;\nsimulations: joints, velocities, energy, lambda, residuals. See docs/scenario-format.md."
)]
pub struct Args {
    #[command(flatten)]
    scenario: ScenarioArgs,
    #[command(flatten)]
    simulation: SimulationArgs,
    /// Output folder.
    #[arg(long, default_value = "nullspace-report")]
    out: PathBuf,
    /// A CLIK run has converged when every task's final |e|₂ is at most this (replaces the
    /// scenario's `[clik] tolerance`, default 1e-3); otherwise the exit code is 3.
    #[arg(long, value_name = "TOL")]
    tolerance: Option<f64>,
    /// A folder where `package://pkg/path` meshes of the 3-D view are found, as DIR/pkg/path
    /// or DIR/path (repeat for several, as ROS's package path). Other mesh paths are taken
    /// next to the URDF.
    #[arg(long, value_name = "DIR")]
    package_path: Vec<PathBuf>,
    /// Print the outcomes (CLIK convergence and residuals per task, joint limits, the
    /// simulation's summary) and the files written as JSON.
    #[arg(long)]
    json: bool,
    /// Ignore the model's joint limits in the CLIK runs (used by default when it has some).
    #[arg(long = "no-limits")]
    no_limits: bool,
    /// The plots drawn, comma-separated (default all; replaces the scenario's `[report]
    /// plots`): errors, joints, velocities, sigma, manipulability, scales, slacks, map (kinematic
    /// scenarios); joints, velocities, energy, lambda, residuals (dynamic ones).
    #[arg(long, value_name = "LIST")]
    plot: Option<String>,
    /// The two coordinates of the singularity map (default the first two, or `[report] map`).
    #[arg(long, value_name = "QA,QB")]
    map: Option<String>,
    /// The range of a map coordinate, NAME=LO:HI (default its joint limits, else ±π).
    /// Repeat or separate with commas.
    #[arg(long, value_name = "NAME=LO:HI", allow_hyphen_values = true)]
    map_range: Vec<String>,
    /// Also write each plot as a standalone SVG file into this folder.
    #[arg(long, value_name = "DIR")]
    svg: Option<PathBuf>,
    /// Also write each plot as a PNG (rendered without a browser) into this folder, with the
    /// robot at the --snapshot-times.
    #[arg(long, value_name = "DIR")]
    png: Option<PathBuf>,
    /// Times (s) of the robot pictures written with --png or --svg (default 0 and the end),
    /// comma-separated.
    #[arg(long, value_name = "T1,T2,...")]
    snapshot_times: Option<String>,
}

/// What `report` draws, from its options and the scenario's `[report]` section.
struct Choices {
    plots: Selection,
    map: Vec<String>,
    map_range: BTreeMap<String, [f64; 2]>,
    snapshot_times: Option<Vec<f64>>,
}

impl Choices {
    fn of(args: &Args, sc: &Scenario) -> anyhow::Result<Self> {
        let file = sc.file.report.clone().unwrap_or_default();
        let list = |s: &str| {
            s.split(',')
                .map(|x| x.trim().to_string())
                .collect::<Vec<_>>()
        };
        let plots = match &args.plot {
            Some(p) => Selection::parse("--plot", &list(p))?,
            None => Selection::parse("[report] plots", &file.plots)?,
        };
        let map = args.map.as_deref().map_or(file.map, list);
        let mut map_range = file.map_range;
        map_range.extend(parse_map_ranges(&args.map_range)?);
        let snapshot_times = match &args.snapshot_times {
            None => None,
            Some(t) => Some(
                crate::scenario_args::parse_list("--snapshot-times", t)?
                    .into_iter()
                    .map(|x| {
                        if x.is_finite() && x >= 0.0 {
                            Ok(x)
                        } else {
                            Err(anyhow::anyhow!(
                                "--snapshot-times {x}: expected times ≥ 0 s"
                            ))
                        }
                    })
                    .collect::<anyhow::Result<Vec<f64>>>()?,
            ),
        };
        Ok(Choices {
            plots,
            map,
            map_range,
            snapshot_times,
        })
    }
}

/// The image files of `--svg` and `--png`, rendered in memory (path, bytes): the plots and
/// the robot of each animation at the snapshot times (default 0 and the end).
fn image_files(
    args: &Args,
    page: &Page,
    plots: &[Plot],
    times: Option<&[f64]>,
) -> anyhow::Result<Vec<(PathBuf, Vec<u8>)>> {
    let mut pictures: Vec<(String, String)> = plots
        .iter()
        .map(|p| (p.file.clone(), p.svg.clone()))
        .collect();
    for (id, runs) in page.animations() {
        for anim in runs {
            let end = anim.duration();
            let default = [0.0, end];
            for &t in times.unwrap_or(&default) {
                if let Some(svg) = anim.snapshot_svg(t) {
                    pictures.push((format!("robot_{id}_{}_t{t:.3}", anim.slug()), svg));
                }
            }
        }
    }
    let mut out = Vec::new();
    if let Some(dir) = &args.svg {
        for (name, svg) in &pictures {
            out.push((dir.join(format!("{name}.svg")), svg.clone().into_bytes()));
        }
    }
    if let Some(dir) = &args.png {
        for (name, svg) in &pictures {
            let png = crate::render::images::png_of_svg(svg, name)?;
            out.push((dir.join(format!("{name}.png")), png));
        }
    }
    Ok(out)
}

/// Parses `--map-range` items, `NAME=LO:HI` (repeat or separate with commas).
fn parse_map_ranges(items: &[String]) -> anyhow::Result<BTreeMap<String, [f64; 2]>> {
    let mut out = BTreeMap::new();
    for item in items
        .iter()
        .flat_map(|f| f.split(','))
        .filter(|s| !s.trim().is_empty())
    {
        let bad = || anyhow::anyhow!("--map-range '{item}': expected NAME=LO:HI, e.g. q2=-1:1");
        let (name, r) = item.split_once('=').ok_or_else(bad)?;
        let (lo, hi) = r.split_once(':').ok_or_else(bad)?;
        let num = |v: &str| v.trim().parse::<f64>().map_err(|_| bad());
        out.insert(name.trim().to_string(), [num(lo)?, num(hi)?]);
    }
    Ok(out)
}

/// What a report's runs did: text for the terminal, JSON, and whether they all ended as asked.
#[derive(Default)]
struct RunSummary {
    text: String,
    json: serde_json::Map<String, serde_json::Value>,
    ok: bool,
}

/// The scenario, checked against the options (`--package-path`, `--tolerance`) and its run
/// time bounded.
fn load(args: &Args) -> anyhow::Result<Scenario> {
    if let Some(p) = args.package_path.iter().find(|p| !p.is_dir()) {
        anyhow::bail!("--package-path {}: not a folder", p.display());
    }
    let mut sc = args.scenario.load_with(&args.simulation, true)?;
    sc.limits &= !args.no_limits;
    if let Some(t) = args.tolerance {
        if !(t.is_finite() && t >= 0.0) {
            anyhow::bail!("--tolerance {t}: expected a number ≥ 0");
        }
        if sc.stack.is_none() {
            anyhow::bail!(
                "--tolerance: scenario '{}' has no [[tasks]], so no CLIK run to judge",
                sc.file.name
            );
        }
        sc.tolerance = t;
    }
    if !sc.constraints.is_empty() || sc.file.input.is_some() {
        crate::artifacts::simulation::bound_run_time(&mut sc)?;
    }
    Ok(sc)
}

impl RunSummary {
    /// Adds the outcome of every CLIK run (text and JSON).
    fn add_clik(&mut self, sc: &Scenario, runs: &ClikPair) {
        let summary = self;
        for (label, r, _) in runs.all() {
            summary.ok &= r.converged(sc.tolerance);
            summary.text.push_str(&format!(
                "CLIK {label}: {}\n{}",
                crate::artifacts::runs::clik_outcome_text(sc, r),
                crate::artifacts::runs::limits_text(&r.limits)
            ));
            summary
                .text
                .push_str(&crate::artifacts::runs::enforced_text(sc, r));
            summary
                .text
                .push_str(&crate::artifacts::hqp::summary_text(sc, r));
            let mut json = crate::artifacts::runs::clik_outcome_json(sc, r);
            if crate::artifacts::hqp::is_hqp(r) {
                json["hqp"] = crate::artifacts::hqp::json(sc, r);
            }
            summary.json.insert(format!("clik_{label}"), json);
        }
    }

    /// Adds the outcome of a simulation (text and JSON).
    fn add_simulation(&mut self, sc: &Scenario, r: &SimResult) {
        let summary = self;
        summary.ok &= r.summary.outcome == nullspace::sim::constrained::SimOutcome::Completed;
        summary.text.push_str("simulation:\n");
        summary
            .text
            .push_str(&crate::artifacts::simulation::summary_text(r));
        summary.json.insert(
            "simulation".into(),
            crate::artifacts::simulation::summary_json(sc, r),
        );
    }
}

pub fn run(args: Args) -> Outcome {
    let mut summary = RunSummary {
        ok: true,
        ..Default::default()
    };
    let result = (|| -> anyhow::Result<Vec<PathBuf>> {
        let sc = load(&args)?;
        let choices = Choices::of(&args, &sc)?;
        // every output folder is made before anything is written into any of them
        for (flag, dir) in [
            ("--out", Some(&args.out)),
            ("--svg", args.svg.as_ref()),
            ("--png", args.png.as_ref()),
        ] {
            if let Some(dir) = dir {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("{flag} {}", dir.display()))?;
            }
        }
        let mut page = Page::new(&format!("nullspace report: {}", sc.file.name));
        page.set_package_paths(args.package_path.clone());
        if let Some(d) = &sc.file.description {
            page.paragraph(d);
        }
        let mut files = Vec::new();
        let mut plots = Vec::new();
        if sc.stack.is_some() {
            let runs = ClikPair::run(&sc)?;
            summary.add_clik(&sc, &runs);
            let map = if choices.plots.wants("map") {
                SingularityMap::of_report(&sc, &choices.map, &choices.map_range)?
            } else {
                None
            };
            plots.extend(kinematic_section_with(
                &mut page,
                &sc,
                &runs,
                map.as_ref(),
                &choices.plots,
            )?);
            files.extend(kinematic_files(&sc, &runs, map.as_ref(), &args.out)?);
        }
        if !sc.constraints.is_empty() || sc.file.input.is_some() {
            let r = nullspace::io::run::simulate(&sc, &mut |_| {})?;
            summary.add_simulation(&sc, &r);
            plots.extend(dynamic_section_with(&mut page, &sc, &r, &choices.plots));
            files.extend(crate::artifacts::simulation::write_outputs(
                &sc, &r, &args.out,
            )?);
        }
        // every image is rendered before any is written: no half-written folder
        let images = image_files(&args, &page, &plots, choices.snapshot_times.as_deref())?;
        for (path, bytes) in images {
            std::fs::write(&path, &bytes).with_context(|| format!("{}", path.display()))?;
            files.push(path);
        }
        let p = args.out.join("index.html");
        crate::write_file(&p, &page.finish(&footer(&[&sc])))?;
        files.insert(0, p);
        Ok(files)
    })();
    let files = result.map_err(Failure::input)?;
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    if args.json {
        let mut v = summary.json;
        v.insert("converged".into(), serde_json::json!(summary.ok));
        v.insert("files".into(), serde_json::json!(names));
        let text = serde_json::to_string_pretty(&v).map_err(Failure::output)?;
        crate::emit(&(text + "\n"))?;
    } else {
        let mut text = crate::render::format::fit(&summary.text, crate::render::format::WIDTH);
        for f in names {
            text.push_str(&format!("wrote {f}\n"));
        }
        crate::emit(&text)?;
    }
    Ok(if summary.ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(crate::artifacts::runs::EXIT_NOT_CONVERGED)
    })
}
