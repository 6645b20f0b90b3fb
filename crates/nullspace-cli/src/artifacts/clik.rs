//! The CLIK runs of a kinematic scenario as the report and the demo show them: the exact,
//! damped (and SNS/HQP) runs with the singularity class at every sample ([`ClikPair`]),
//! and their CSVs (`clik_<solver>.csv`, `singularities.csv`).

use crate::artifacts::singularity_map::SingularityMap;
use nullspace::io::scenario::Scenario;
use nullspace::redundancy::clik::ClikRun;
use nullspace::redundancy::{Method, PrioritySettings};
use nullspace::singularity::{AnalysisSettings, Classification};
use nullspace::{Data, singularity};
use std::fmt::Write;
use std::path::{Path, PathBuf};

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
        let exact = nullspace::io::run::clik(sc, &with(Method::Exact))?;
        let damped = nullspace::io::run::clik(sc, &with(Method::Damped))?;
        let sns = if sc.sns.is_some() || sc.hqp.is_some() {
            let r = nullspace::io::run::clik_scenario(sc)?;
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
        crate::write_file(&p, &clik_csv(sc, stack, run, classes))?;
        files.push(p);
    }
    if let Some(map) = map {
        let p = out.join("singularities.csv");
        crate::write_file(&p, &map.csv)?;
        files.push(p);
    }
    Ok(files)
}

/// A CLIK run as CSV: t, q, q̇, |q̇|, the task errors, per level σ_min (the solver's,
/// [`nullspace::singularity::level_sigma_min`]) and damping, then the largest condition number
/// and the class of the library's classification at that sample (`classes`, one per sample);
/// an SNS run adds s1..sK (the scale factor of each level), an exact or damped run held in
/// the joint limits adds `step_scale` (α), and both add `saturated` (the joints at a bound).
pub fn clik_csv(
    sc: &Scenario,
    stack: &nullspace::tasks::Stack,
    run: &ClikRun,
    classes: &[nullspace::singularity::Classification],
) -> String {
    let names = sc.model.coordinate_names();
    let mut s = String::from("t");
    for n in names {
        let _ = write!(s, ",{n}");
    }
    for n in names {
        let _ = write!(s, ",{n}_dot");
    }
    s.push_str(",qdot_norm");
    for t in stack.tasks() {
        for r in 0..t.dim() {
            let _ = write!(s, ",error_{}_{r}", t.name);
        }
    }
    for k in 0..stack.levels().len() {
        let _ = write!(s, ",sigma_min_level_{},damping_level_{}", k + 1, k + 1);
    }
    s.push_str(",condition_number,class");
    // SNS runs: s1..sK; exact / damped runs with limits: α; both: the joints at a bound
    let levels = run.samples.first().map_or(0, |x| x.scales.len());
    for k in 0..levels {
        let _ = write!(s, ",s{}", k + 1);
    }
    let hqp = crate::artifacts::hqp::is_hqp(run);
    if run.limits_used && levels == 0 && !hqp {
        s.push_str(",step_scale");
    }
    if run.limits_used || levels > 0 || hqp {
        s.push_str(",saturated");
    }
    s.push_str(&crate::artifacts::hqp::csv_header(sc, run));
    s.push('\n');
    for (smp, c) in run.samples.iter().zip(classes) {
        let _ = write!(s, "{}", smp.t);
        for v in smp.q.iter().chain(&smp.qdot) {
            let _ = write!(s, ",{v}");
        }
        let _ = write!(s, ",{}", smp.qdot_norm());
        for e in smp.errors.iter().flatten() {
            let _ = write!(s, ",{e}");
        }
        for (sg, d) in smp.sigma_min.iter().zip(&smp.damping) {
            let _ = write!(s, ",{sg},{d}");
        }
        let cond = if c.condition_number.is_finite() {
            c.condition_number.to_string()
        } else {
            "inf".into()
        };
        let _ = write!(s, ",{cond},{}", c.kind.as_str());
        for x in &smp.scales {
            let _ = write!(s, ",{x}");
        }
        if run.limits_used && levels == 0 && !hqp {
            let _ = write!(s, ",{}", smp.step_scale);
        }
        if run.limits_used || levels > 0 || hqp {
            let sat: Vec<&str> = smp.saturated.iter().map(|&j| names[j].as_str()).collect();
            let _ = write!(s, ",{}", sat.join(" "));
        }
        s.push_str(&crate::artifacts::hqp::csv_cells(run, smp));
        s.push('\n');
    }
    s
}

pub fn err_norm(e: &[f64]) -> f64 {
    e.iter().map(|x| x * x).sum::<f64>().sqrt()
}
