//! `nullspace singularities SCENARIO --sweep q1,q2`: samples a 2-D slice of configuration
//! space and computes, at every point, σ_min of every task, of every projected level
//! `J_k P_{k−1}`, and of the extended Jacobian J_E, and classifies it with the library's
//! [`singularity::analyze`] (the classes of `analyze`): regular, task or algorithmic singular,
//! or near singular — a condition number above 1/ρ (ρ = `--threshold`, default
//! [`MAP_RATIO`]), near a task singularity (a task, or level 1) or near an algorithmic one (a
//! lower level). Writes `singularities.csv` and a map, `singularities.svg`, of these
//! neighbourhoods. Runs in parallel.

use crate::render::plot::CategoryMap;
use crate::scenario_args::{ScenarioArgs, parse_list};
use crate::{Failure, Outcome};
use anyhow::{Context, anyhow};
use indicatif::{ProgressBar, ProgressStyle};
use nullspace::Data;
use nullspace::io::scenario::{Scenario, coordinate_index};
use nullspace::singularity::{self, AnalysisSettings, SingularityKind};
use rayon::prelude::*;
use std::fmt::Write;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `singularities`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  nullspace singularities builtin:ex1 --sweep q2,q3 --fix q1=0.3\n  nullspace singularities builtin:ex1 --sweep q1,q2 --grid 61 --out map"
)]
pub struct Args {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// The two swept coordinates (names, or q1, q2, … 1-based).
    #[arg(long, value_name = "QA,QB")]
    sweep: String,
    /// Values of the other coordinates (default: the scenario's initial q). Repeat or separate
    /// with commas.
    #[arg(long, value_name = "NAME=VALUE", allow_hyphen_values = true)]
    fix: Vec<String>,
    /// Samples per axis.
    #[arg(long, default_value_t = 121)]
    grid: usize,
    /// Range of both swept coordinates.
    #[arg(
        long,
        value_name = "LO,HI",
        allow_hyphen_values = true,
        default_value = "-3.141592653589793,3.141592653589793"
    )]
    range: String,
    /// ρ: a point whose condition number (of a task, or σ_max(J_k)/σ_min(J_k P_{k−1}) of a
    /// level) exceeds 1/ρ is marked near singular (default 0.05: κ > 20).
    #[arg(long)]
    threshold: Option<f64>,
    /// Output folder.
    #[arg(long, default_value = "nullspace-singularities")]
    out: PathBuf,
}

/// ρ of the maps: near singular where a condition number exceeds 20, a band wide enough to
/// be seen on a grid of a few hundred points per axis (`analyze` uses the library's 1e-3).
pub const MAP_RATIO: f64 = 0.05;

/// The classification of a grid point: the library's, with a near-singular point split by
/// the locus it is near.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Near {
    Regular = 0,
    /// Near singular: a task, or level 1, ill-conditioned.
    Task = 1,
    /// Near singular: a lower level ill-conditioned.
    Algorithmic = 2,
    /// Task singular (exactly, to the rank tolerance).
    TaskSingular = 3,
    /// Algorithmic singular (exactly, to the rank tolerance).
    AlgorithmicSingular = 4,
}

impl Near {
    /// The class of a library classification.
    pub fn of(c: &singularity::Classification) -> Near {
        match c.kind {
            SingularityKind::Regular => Near::Regular,
            SingularityKind::TaskSingular => Near::TaskSingular,
            SingularityKind::AlgorithmicSingular => Near::AlgorithmicSingular,
            SingularityKind::NearSingular => {
                if !c.tasks.is_empty() || c.levels.contains(&1) {
                    Near::Task
                } else {
                    Near::Algorithmic
                }
            }
        }
    }

    /// The CSV label: `regular`, `near_task_singular`, `near_algorithmic_singular`,
    /// `task_singular`, `algorithmic_singular`.
    pub fn as_str(self) -> &'static str {
        match self {
            Near::Regular => "regular",
            Near::Task => "near_task_singular",
            Near::Algorithmic => "near_algorithmic_singular",
            Near::TaskSingular => "task_singular",
            Near::AlgorithmicSingular => "algorithmic_singular",
        }
    }
}

/// The sweep, computed.
pub struct Sweep {
    pub axes: [usize; 2],
    /// The samples of the first swept coordinate (x).
    pub values: Vec<f64>,
    /// The samples of the second swept coordinate (y).
    pub y_values: Vec<f64>,
    pub threshold: f64,
    /// Per point (ix + n·iy): σ_min per task, per level (projected), of J_E, and the class.
    pub points: Vec<(Vec<f64>, Vec<f64>, f64, Near)>,
    /// Per point: the largest condition number (∞ when singular).
    pub condition: Vec<f64>,
}

/// Samples the slice (in parallel; with a progress bar on a terminal when `progress`).
pub fn sweep(
    sc: &Scenario,
    axes: [usize; 2],
    base: &[f64],
    ranges: [(f64, f64); 2],
    grid: usize,
    threshold: f64,
    progress: bool,
) -> anyhow::Result<Sweep> {
    let samples = |range: (f64, f64)| -> Vec<f64> {
        (0..grid)
            .map(|i| range.0 + (range.1 - range.0) * i as f64 / (grid - 1) as f64)
            .collect()
    };
    let (values, y_values) = (samples(ranges[0]), samples(ranges[1]));
    let bar = if progress {
        ProgressBar::new((grid * grid) as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} points {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let tol = sc.settings.rank_tolerance;
    let stack = sc.stack()?;
    let points: anyhow::Result<Vec<_>> = (0..grid * grid)
        .into_par_iter()
        .map_init(
            || (Data::new(&sc.model), stack.state(&sc.model)),
            |(data, state), idx| {
                let mut q = base.to_vec();
                q[axes[0]] = values[idx % grid];
                q[axes[1]] = y_values[idx / grid];
                stack.evaluate(&sc.model, data, state, &q, None)?;
                let a = singularity::analyze(
                    stack,
                    state,
                    &AnalysisSettings {
                        rank_tolerance: tol,
                        near_singular_ratio: threshold,
                    },
                )?;
                let task_sigma: Vec<f64> = a
                    .tasks
                    .iter()
                    .map(|t| {
                        let m = t.jacobian.nrows().min(t.jacobian.ncols());
                        t.singular_values
                            .get(m.saturating_sub(1))
                            .copied()
                            .unwrap_or(0.0)
                    })
                    .collect();
                let level_sigma: Vec<f64> =
                    a.levels.iter().map(|l| l.projected_sigma_min).collect();
                let m = a.extended.jacobian.nrows().min(a.extended.jacobian.ncols());
                let je = a
                    .extended
                    .singular_values
                    .get(m.saturating_sub(1))
                    .copied()
                    .unwrap_or(0.0);
                let near = Near::of(&a.classification);
                bar.inc(1);
                Ok((
                    (task_sigma, level_sigma, je, near),
                    a.classification.condition_number,
                ))
            },
        )
        .collect();
    bar.finish_and_clear();
    let (points, condition) = points?.into_iter().unzip();
    Ok(Sweep {
        axes,
        values,
        y_values,
        threshold,
        points,
        condition,
    })
}

impl Sweep {
    /// The CSV: one row per point.
    pub fn csv(&self, sc: &Scenario, stack: &nullspace::tasks::Stack) -> String {
        let names = sc.model.coordinate_names();
        let mut s = format!("{},{}", names[self.axes[0]], names[self.axes[1]]);
        for t in stack.tasks() {
            let _ = write!(s, ",sigma_min_task_{}", t.name);
        }
        for k in 0..stack.levels().len() {
            let _ = write!(s, ",sigma_min_level_{}_projected", k + 1);
        }
        s.push_str(",sigma_min_extended,condition_number,class\n");
        let n = self.values.len();
        for (idx, ((ts, ls, je, near), cond)) in self.points.iter().zip(&self.condition).enumerate()
        {
            let _ = write!(s, "{},{}", self.values[idx % n], self.y_values[idx / n]);
            for v in ts.iter().chain(ls) {
                let _ = write!(s, ",{v:.6e}");
            }
            let cond = if cond.is_finite() {
                format!("{cond:.6e}")
            } else {
                "inf".into()
            };
            let _ = writeln!(s, ",{je:.6e},{cond},{}", near.as_str());
        }
        s
    }

    /// The SVG map.
    pub fn svg(&self, sc: &Scenario, fixed: &str) -> String {
        let names = sc.model.coordinate_names();
        let n = self.values.len();
        let map = CategoryMap {
            title: format!("{}: singular loci ({fixed})", sc.file.name),
            x_label: format!("{} (rad)", names[self.axes[0]]),
            y_label: format!("{} (rad)", names[self.axes[1]]),
            x_range: (self.values[0], self.values[n - 1]),
            y_range: (self.y_values[0], self.y_values[n - 1]),
            nx: n,
            ny: n,
            cells: self.points.iter().map(|p| p.3 as usize).collect(),
            categories: vec![
                ("regular".into(), "#f7f7f7".into()),
                (
                    format!("near task singular: κ(J_i) > {}", 1.0 / self.threshold),
                    "#f4a582".into(),
                ),
                (
                    format!(
                        "near algorithmic: σ_max(J_k)/σ_min(J_k P_k−1) > {}",
                        1.0 / self.threshold
                    ),
                    "#92c5de".into(),
                ),
                ("task singular (rank lost)".into(), "#b2182b".into()),
                ("algorithmic singular (rank lost)".into(), "#2166ac".into()),
            ],
        };
        map.to_svg(480.0)
    }
}

/// Parses `--fix` items into the base configuration.
pub fn base_configuration(sc: &Scenario, fix: &[String]) -> anyhow::Result<Vec<f64>> {
    let mut q = sc.initial_q.clone();
    for item in fix
        .iter()
        .flat_map(|f| f.split(','))
        .filter(|s| !s.trim().is_empty())
    {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| anyhow!("--fix '{item}': expected NAME=VALUE"))?;
        let i = coordinate_index(&sc.model, name.trim())?;
        q[i] = crate::scenario_args::parse_value(&format!("--fix {name}"), value, &sc.parameters)?;
    }
    Ok(q)
}

pub fn run(args: Args) -> Outcome {
    let result = (|| -> anyhow::Result<Vec<PathBuf>> {
        let sc = args.scenario.load()?;
        let names: Vec<&str> = args.sweep.split(',').map(str::trim).collect();
        if names.len() != 2 {
            return Err(anyhow!(
                "--sweep '{}': give two coordinates, e.g. q1,q2",
                args.sweep
            ));
        }
        let axes = [
            coordinate_index(&sc.model, names[0])?,
            coordinate_index(&sc.model, names[1])?,
        ];
        if axes[0] == axes[1] {
            return Err(anyhow!("--sweep: the two coordinates must differ"));
        }
        if args.grid < 2 || args.grid > 2000 {
            return Err(anyhow!(
                "--grid {}: between 2 and 2000 samples per axis",
                args.grid
            ));
        }
        let r = parse_list("--range", &args.range)?;
        if r.len() != 2 || r[1] <= r[0] {
            return Err(anyhow!(
                "--range '{}': expected LO,HI with LO < HI",
                args.range
            ));
        }
        let threshold = args.threshold.unwrap_or(MAP_RATIO);
        if !(threshold > 0.0 && threshold < 1.0) {
            return Err(anyhow!("--threshold {threshold}: a ratio in (0, 1)"));
        }
        let base = base_configuration(&sc, &args.fix)?;
        let s = sweep(
            &sc,
            axes,
            &base,
            [(r[0], r[1]); 2],
            args.grid,
            threshold,
            true,
        )?;
        let fixed: Vec<String> = (0..sc.model.nq())
            .filter(|i| !axes.contains(i))
            .map(|i| format!("{} = {:.4}", sc.model.coordinate_names()[i], base[i]))
            .collect();
        let csv = s.csv(&sc, sc.stack()?);
        let svg = s.svg(&sc, &fixed.join(", "));
        std::fs::create_dir_all(&args.out)
            .with_context(|| format!("--out {}", args.out.display()))?;
        let (pc, ps) = (
            args.out.join("singularities.csv"),
            args.out.join("singularities.svg"),
        );
        crate::write_file(&pc, &csv)?;
        crate::write_file(&ps, &svg)?;
        Ok(vec![pc, ps])
    })();
    let files = result.map_err(Failure::input)?;
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}
