//! Singularity maps: a sweep of a 2-D slice of configuration space classified at every
//! point ([`Sweep`], `singularities`), drawn as SVG and written as CSV, and the report's
//! map ([`SingularityMap`]).

use crate::render::plot::CategoryMap;
use anyhow::anyhow;
use indicatif::{ProgressBar, ProgressStyle};
use nullspace::io::scenario::{Scenario, coordinate_index};
use nullspace::singularity::{AnalysisSettings, SingularityKind};
use nullspace::{Data, singularity};
use std::collections::BTreeMap;
use std::fmt::Write;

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
    // every point on its own, in parallel (nullspace::batch: one workspace per worker), in
    // the order of the grid
    let points: anyhow::Result<Vec<_>> = nullspace::batch::map_with(
        grid * grid,
        None,
        || (Data::new(&sc.model), stack.state(&sc.model)),
        |(data, state), idx| -> anyhow::Result<_> {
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
            let level_sigma: Vec<f64> = a.levels.iter().map(|l| l.projected_sigma_min).collect();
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
    )?
    .into_iter()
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

/// A singularity map of a scenario, as the page shows it (SVG) and as data (CSV).
pub struct SingularityMap {
    /// The plot.
    pub svg: String,
    /// The data.
    pub csv: String,
}

impl SingularityMap {
    /// The map of a sweep; `fixed` names the coordinates held and their values.
    pub fn new(
        sc: &Scenario,
        sweep: &crate::artifacts::singularity_map::Sweep,
        fixed: &str,
    ) -> anyhow::Result<Self> {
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
        let sw = crate::artifacts::singularity_map::sweep(
            sc,
            axes,
            &sc.initial_q,
            range,
            61,
            crate::artifacts::singularity_map::MAP_RATIO,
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
