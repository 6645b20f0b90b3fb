//! `nullspace report SCENARIO [--out DIR]`: a self-contained `index.html` (inline SVG plots,
//! an animated drawing of the robot, no network) and the CSVs its plots come from.
//!
//! * Kinematic scenarios (with tasks): a CLIK run by the exact and by the damped solver, side
//!   by side — task errors, joint positions and velocities, σ_min per level with every entry
//!   into a singular band marked and classified — and the singularity map. With `[solver]
//!   method = "sns"` or `"osns"` the SNS run is added (its joints are the ones plotted), with
//!   `"hqp"` the hierarchical QP's run with the inequality tasks (and a plot of its slack per
//!   level, `crate::hqp_out`). The
//!   runs use the model's joint limits unless `--no-limits`: the joint plots then draw them
//!   (dashed, shaded beyond a limit the joint reaches), a plot shows the scale factors over
//!   time (s_k of SNS, α of exact and damped), and the CSVs gain their columns.
//! * Dynamic scenarios (with constraints or an input): the simulation — q, q̇, λ, |h| on a log
//!   scale and the energy.
//!
//! Which plots are drawn is a list of kinds ([`PLOT_KINDS`], `--plot`, `[report] plots`): a
//! new plot is one entry of the builders in [`kinematic_section_with`]. `--svg DIR` and
//! `--png DIR` write each drawn plot as a file, and the robot at `--snapshot-times`
//! ([`crate::snapshot`], rasterised by [`crate::images`]).

use super::{simulate, singularities};
use crate::html::{Animation, Locus, MarkedFrame, Page};
use crate::plot::{Band, LineChart, Plot, Series};
use crate::scenario_args::{ScenarioArgs, SimulationArgs};
use crate::{Failure, Outcome};
use anyhow::Context;
use nalgebra::Vector3;
use nullspace::feature::draw::ConstraintLocus;
use nullspace::io::scenario::Scenario;
use nullspace::io::scenario::coordinate_index;
use nullspace::redundancy::clik::{self, ClikRun};
use nullspace::redundancy::{Method, PrioritySettings};
use nullspace::sim::constrained::SimResult;
use nullspace::singularity::{self, AnalysisSettings, Classification, SingularityKind};
use nullspace::{Data, Model};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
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
            let png = crate::images::png_of_svg(svg, name)?;
            out.push((dir.join(format!("{name}.png")), png));
        }
    }
    Ok(out)
}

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

/// The library's classification ([`singularity::analyze`], the scenario's rank tolerance and
/// the default near-singular ratio, as `analyze`) at every recorded sample of a run.
pub fn classify_samples(sc: &Scenario, run: &ClikRun) -> anyhow::Result<Vec<Classification>> {
    let stack = sc.stack()?;
    let mut data = Data::new(&sc.model);
    let mut state = stack.state(&sc.model);
    let settings = AnalysisSettings {
        rank_tolerance: sc.settings.rank_tolerance,
        ..Default::default()
    };
    run.samples
        .iter()
        .map(|s| {
            stack.evaluate(&sc.model, &mut data, &mut state, &s.q, None)?;
            Ok(singularity::analyze(stack, &state, &settings)?.classification)
        })
        .collect()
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

/// The frames an animation marks with axis triads: the frames (and points) of the position,
/// orientation and pose tasks and of the point constraints; without any, the model's
/// operational frames; without those, the farthest frame of the last body (the tip).
fn marked_frames(sc: &Scenario) -> Vec<MarkedFrame> {
    let model = &sc.model;
    let mut marked: Vec<MarkedFrame> = Vec::new();
    let mark = |marked: &mut Vec<MarkedFrame>, frame, point: Vector3<f64>| {
        if let Ok(f) = model.frame(frame)
            && !marked
                .iter()
                .any(|m| m.frame == frame && (m.point - point).norm() < 1e-12)
        {
            marked.push(MarkedFrame {
                name: f.name.clone(),
                frame,
                point,
            });
        }
    };
    let tasks = sc.stack.iter().flat_map(|s| s.tasks());
    let points = tasks
        .flat_map(|t| t.attached_points(model))
        .chain(sc.constraints.iter().flat_map(|c| c.attached_points(model)));
    for (frame, point) in points {
        mark(&mut marked, frame, point);
    }
    if marked.is_empty() {
        for (i, f) in model.frames().iter().enumerate() {
            if f.kind == nullspace::model::FrameKind::Operational {
                mark(&mut marked, nullspace::FrameId(i), Vector3::zeros());
            }
        }
    }
    if marked.is_empty()
        && let Some(i) = tip_frame(model)
    {
        mark(&mut marked, nullspace::FrameId(i), Vector3::zeros());
    }
    marked
}

/// The frame of the last body farthest from its origin.
fn tip_frame(model: &Model) -> Option<usize> {
    let last = model.n_bodies() - 1;
    let reach = |f: &nullspace::model::Frame| f.body_from_frame.translation.norm();
    model
        .frames()
        .iter()
        .enumerate()
        .filter(|(_, f)| f.body == last)
        .max_by(|a, b| reach(a.1).total_cmp(&reach(b.1)))
        .map(|(i, _)| i)
}

/// The constraints that can be drawn: points on lines, planes and positions, and a point's
/// coordinate held (a plane normal to that axis: the exam's line x = k in the x–y view).
fn constraint_loci(sc: &Scenario) -> Vec<Locus> {
    sc.constraints
        .iter()
        .filter_map(|c| match c.locus()? {
            ConstraintLocus::Fixing(coords) => Locus::fixing(coords, &c.name),
            ConstraintLocus::Line { point, direction } => {
                Some(Locus::new("line", point, direction, &c.name))
            }
            ConstraintLocus::Plane { point, normal } => {
                Some(Locus::new("plane", point, normal, &c.name))
            }
            ConstraintLocus::Point(p) => Some(Locus::new("point", p, Vector3::zeros(), &c.name)),
        })
        .collect()
}

/// At most about 400 of a run's samples, the last one always included.
fn thin<T>(samples: &[T]) -> impl Iterator<Item = &T> {
    let stride = (samples.len() / 400).max(1);
    let last = samples.len().saturating_sub(1);
    samples
        .iter()
        .enumerate()
        .filter(move |(i, _)| i % stride == 0 || *i == last)
        .map(|(_, s)| s)
}

/// A CLIK run drawn: the robot, its task frames, and at each sample the targets of its
/// position, pose and centre-of-mass tasks (f(q) + e: the target, or the reference of a
/// task without target).
fn clik_animation(sc: &Scenario, run: &ClikRun, name: &str) -> anyhow::Result<Animation> {
    let stack = sc.stack()?;
    let mut data = Data::new(&sc.model);
    let mut state = stack.state(&sc.model);
    let mut anim = Animation::new(name, &sc.model, marked_frames(sc), constraint_loci(sc));
    for s in thin(&run.samples) {
        stack.evaluate(&sc.model, &mut data, &mut state, &s.q, None)?;
        let targets = stack
            .tasks()
            .iter()
            .enumerate()
            .filter_map(|(i, task)| {
                let desired = |r: usize| state.values[i][r] + s.errors[i][r];
                let mut coords = [None; 3];
                for (r, c) in task
                    .world_rows()
                    .unwrap_or_default()
                    .into_iter()
                    .enumerate()
                {
                    if let Some(x) = coords.get_mut(c) {
                        *x = Some(desired(r));
                    }
                }
                Locus::fixing(coords, &task.name)
            })
            .collect();
        anim.push(&sc.model, s.t, &s.q, targets);
    }
    Ok(anim)
}

/// The CLIK runs of a kinematic scenario: by the exact and by the damped solver, and by the
/// scenario's SNS solver when its method is `sns` or `osns`.
pub struct ClikPair {
    /// Exact pseudoinverses (the exam's eq. (4)).
    pub exact: ClikRun,
    /// Damped least squares.
    pub damped: ClikRun,
    /// The classification at each sample of `exact`.
    pub exact_classes: Vec<Classification>,
    /// The classification at each sample of `damped`.
    pub damped_classes: Vec<Classification>,
    /// The SNS run (`[solver] method = "sns"` or `"osns"`) and its classifications.
    pub sns: Option<(ClikRun, Vec<Classification>)>,
}

impl ClikPair {
    /// The run the joint plots show: the SNS run when there is one, else the damped one.
    pub fn shown(&self) -> &ClikRun {
        self.sns.as_ref().map_or(&self.damped, |(r, _)| r)
    }

    /// Every run with its label and classifications: exact, damped, then the SNS run.
    pub fn all(&self) -> Vec<(&'static str, &ClikRun, &[Classification])> {
        let mut v: Vec<(&'static str, &ClikRun, &[Classification])> = vec![
            ("exact", &self.exact, &self.exact_classes),
            ("damped", &self.damped, &self.damped_classes),
        ];
        if let Some((r, c)) = &self.sns {
            v.push((r.solver, r, c));
        }
        v
    }
}

impl ClikPair {
    /// Runs the scenario's CLIK with both solvers and its other settings.
    pub fn run(sc: &Scenario) -> anyhow::Result<Self> {
        let with = |method| PrioritySettings {
            method,
            ..sc.settings.clone()
        };
        let exact = clik::run(sc, &with(Method::Exact))?;
        let damped = clik::run(sc, &with(Method::Damped))?;
        let sns = if sc.sns.is_some() || sc.hqp.is_some() {
            let r = clik::run_scenario(sc)?;
            let c = classify_samples(sc, &r)?;
            Some((r, c))
        } else {
            None
        };
        Ok(ClikPair {
            exact_classes: classify_samples(sc, &exact)?,
            damped_classes: classify_samples(sc, &damped)?,
            exact,
            damped,
            sns,
        })
    }
}

/// A singularity map of a scenario, as the page shows it (SVG) and as data (CSV).
pub struct SingularityMap {
    /// The plot.
    pub svg: String,
    /// The data.
    pub csv: String,
}

impl SingularityMap {
    /// The map of a sweep; `fixed` names the coordinates held and their values.
    pub fn new(sc: &Scenario, sweep: &singularities::Sweep, fixed: &str) -> anyhow::Result<Self> {
        Ok(SingularityMap {
            svg: sweep.svg(sc, fixed),
            csv: sweep.csv(sc, sc.stack()?),
        })
    }

    /// The report's map (61 × 61): the coordinates `axes` (names, default the first two)
    /// over `ranges` (`NAME=LO:HI`; default each one's joint limits when finite, else
    /// [−π, π]), the others at the initial configuration; `None` for a robot with one
    /// coordinate.
    pub fn of_report(
        sc: &Scenario,
        axes: &[String],
        ranges: &BTreeMap<String, [f64; 2]>,
    ) -> anyhow::Result<Option<Self>> {
        if sc.model.nq() < 2 {
            return Ok(None);
        }
        let axes = match axes {
            [] => [0, 1],
            [a, b] => [
                coordinate_index(&sc.model, a)?,
                coordinate_index(&sc.model, b)?,
            ],
            _ => anyhow::bail!(
                "--map '{}': give two coordinates, e.g. q2,q3",
                axes.join(",")
            ),
        };
        if axes[0] == axes[1] {
            anyhow::bail!("--map: the two coordinates must differ");
        }
        let limits = nullspace::redundancy::bounds::ModelLimits::from_model(&sc.model);
        let mut range = [(0.0, 0.0); 2];
        for (r, &i) in range.iter_mut().zip(&axes) {
            let lo = limits.q_min.get(i).copied().unwrap_or(f64::NEG_INFINITY);
            let hi = limits.q_max.get(i).copied().unwrap_or(f64::INFINITY);
            *r = (
                if lo.is_finite() {
                    lo
                } else {
                    -std::f64::consts::PI
                },
                if hi.is_finite() {
                    hi
                } else {
                    std::f64::consts::PI
                },
            );
        }
        for (name, [lo, hi]) in ranges {
            let i = coordinate_index(&sc.model, name)?;
            let Some(k) = axes.iter().position(|&a| a == i) else {
                anyhow::bail!("--map-range {name}: not one of the map's two coordinates");
            };
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                anyhow::bail!("--map-range {name}={lo}:{hi}: expected LO:HI with LO < HI");
            }
            range[k] = (*lo, *hi);
        }
        let sw = singularities::sweep(
            sc,
            axes,
            &sc.initial_q,
            range,
            61,
            singularities::MAP_RATIO,
            false,
        )?;
        let names = sc.model.coordinate_names();
        let fixed: Vec<String> = (0..sc.model.nq())
            .filter(|i| !axes.contains(i))
            .map(|i| format!("{} = {:.3}", names[i], sc.initial_q[i]))
            .collect();
        Ok(Some(Self::new(sc, &sw, &fixed.join(", "))?))
    }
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

/// Writes the CSVs of the kinematic section: `clik_exact.csv`, `clik_damped.csv` and, with
/// a map, `singularities.csv`.
pub fn kinematic_files(
    sc: &Scenario,
    runs: &ClikPair,
    map: Option<&SingularityMap>,
    out: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    let stack = sc.stack()?;
    let mut files = Vec::new();
    for (label, run, classes) in runs.all() {
        let p = out.join(format!("clik_{label}.csv"));
        crate::write_file(&p, &super::demo_priority::clik_csv(sc, stack, run, classes))?;
        files.push(p);
    }
    if let Some(map) = map {
        let p = out.join("singularities.csv");
        crate::write_file(&p, &map.csv)?;
        files.push(p);
    }
    Ok(files)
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
                    .and_then(|(r, _)| crate::hqp_out::slack_plot(r, &marks)))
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
    if crate::hqp_out::is_hqp(r) {
        "the hierarchical QP with the inequality tasks; exact and damped run without them"
    } else {
        "saturation in the null space"
    }
}

fn outcome(sc: &Scenario, r: &ClikRun) -> String {
    format!(
        "{}, max |q̇| = {:.3} rad/s",
        crate::runs::clik_outcome_text(sc, r),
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

/// The kind of a simulation plot of [`simulate::plots`], by its file name.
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
    page.pre(&simulate::summary_text(r));
    let mut plots = Vec::new();
    for (file, svg) in simulate::plots(sc, r) {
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

/// What a report's runs did: text for the terminal, JSON, and whether they all ended as asked.
#[derive(Default)]
struct RunSummary {
    text: String,
    json: serde_json::Map<String, serde_json::Value>,
    ok: bool,
}

pub fn run(args: Args) -> Outcome {
    let mut summary = RunSummary {
        ok: true,
        ..Default::default()
    };
    let result = (|| -> anyhow::Result<Vec<PathBuf>> {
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
            simulate::bound_run_time(&mut sc)?;
        }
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
            for (label, r, _) in runs.all() {
                summary.ok &= r.converged(sc.tolerance);
                summary.text.push_str(&format!(
                    "CLIK {label}: {}\n{}",
                    crate::runs::clik_outcome_text(&sc, r),
                    crate::runs::limits_text(&r.limits)
                ));
                summary.text.push_str(&crate::runs::enforced_text(&sc, r));
                summary.text.push_str(&crate::hqp_out::summary_text(&sc, r));
                let mut json = crate::runs::clik_outcome_json(&sc, r);
                if crate::hqp_out::is_hqp(r) {
                    json["hqp"] = crate::hqp_out::json(&sc, r);
                }
                summary.json.insert(format!("clik_{label}"), json);
            }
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
            let r = nullspace::sim::constrained::simulate(&sc, &mut |_| {})?;
            summary.ok &= r.summary.outcome == nullspace::sim::constrained::SimOutcome::Completed;
            summary.text.push_str("simulation:\n");
            summary.text.push_str(&simulate::summary_text(&r));
            summary
                .json
                .insert("simulation".into(), simulate::summary_json(&sc, &r));
            plots.extend(dynamic_section_with(&mut page, &sc, &r, &choices.plots));
            files.extend(simulate::write_outputs(&sc, &r, &args.out)?);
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
        let mut text = crate::format::fit(&summary.text, crate::format::WIDTH);
        for f in names {
            text.push_str(&format!("wrote {f}\n"));
        }
        crate::emit(&text)?;
    }
    Ok(if summary.ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(crate::runs::EXIT_NOT_CONVERGED)
    })
}
