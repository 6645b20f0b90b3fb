//! `nullspace dynamics MODEL --q Q [--v V] [--a A | --tau TAU] [--json]`: the dynamic model at
//! one state, in the model's generalized coordinates q.
//!
//! Always: the inertia matrix B(q), gravity g(q) and the potential energy. With `--v`: the
//! velocity terms c(q, q̇) = C q̇, the Coriolis matrix C(q, q̇) (Christoffel symbols), the
//! kinetic energy and the viscous friction τ_f. With `--a`: the inverse dynamics
//! τ = B q̈ + c + g. With `--tau`: the forward dynamics q̈ = B⁻¹(τ − c − g) (friction not
//! included, as in `rnea`). `--v` defaults to zero when `--a` or `--tau` is given.
//!
//! `--json` prints one object with the fields of `eval` (see its documentation):
//! `crba`, `gravity`, `minverse`, `potential_energy`, then `nle`, `coriolis_matrix`,
//! `kinetic_energy`, `friction`, `rnea`, `aba` as the inputs allow.

use crate::model_args::ModelArgs;
use crate::render::format::{WIDTH, fit, json_rows, matrix_rows, num, tuple};
use crate::{Failure, Outcome, emit};
use nalgebra::DMatrix;
use nullspace::{Data, Model, dynamics};
use serde_json::{Map, Value, json};
use std::fmt::Write;

/// Arguments of `dynamics`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  nullspace dynamics builtin:rp-line --q 0.3,1 --v 0.7,-0.4 --tau 1,2\n  nullspace dynamics builtin:ur5 --q 0,-1,1,0,0,0 --v 0.1,0,0,0,0,0 --a 0,0,0,0,0,0 --json"
)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Generalized coordinates q (rad, m), comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        value_parser = crate::scenario_args::number_arg,
        allow_hyphen_values = true,
        required = true
    )]
    q: Vec<f64>,
    /// Generalized velocities q̇, comma-separated.
    #[arg(long, value_delimiter = ',',
        value_parser = crate::scenario_args::number_arg, allow_hyphen_values = true)]
    v: Vec<f64>,
    /// Generalized accelerations q̈: report the inverse dynamics τ.
    #[arg(
        long,
        value_delimiter = ',',
        value_parser = crate::scenario_args::number_arg,
        allow_hyphen_values = true,
        conflicts_with = "tau"
    )]
    a: Vec<f64>,
    /// Generalized forces τ (N·m, N): report the forward dynamics q̈.
    #[arg(long, value_delimiter = ',',
        value_parser = crate::scenario_args::number_arg, allow_hyphen_values = true)]
    tau: Vec<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// The dynamics of one state, every quantity the inputs allow.
pub struct Report {
    /// B(q).
    pub b: DMatrix<f64>,
    /// B(q)⁻¹.
    pub binv: DMatrix<f64>,
    /// g(q).
    pub g: Vec<f64>,
    /// Potential energy, J.
    pub potential: f64,
    /// With v: n = c + g, C, the kinetic energy and the friction torque.
    pub velocity: Option<VelocityTerms>,
    /// With a: τ.
    pub rnea: Option<Vec<f64>>,
    /// With τ: q̈.
    pub aba: Option<Vec<f64>>,
}

/// The terms that need a velocity.
pub struct VelocityTerms {
    /// n = c + g.
    pub nle: Vec<f64>,
    /// C(q, q̇).
    pub coriolis: DMatrix<f64>,
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Viscous friction τ_f = Tᵀ (d ⊙ θ̇).
    pub friction: Vec<f64>,
}

impl Report {
    /// Computes what `v`, `a`, `tau` allow (a and tau need v).
    pub fn compute(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        v: Option<&[f64]>,
        a: Option<&[f64]>,
        tau: Option<&[f64]>,
    ) -> nullspace::Result<Report> {
        let b = dynamics::crba(model, data, q)?.clone();
        let binv = dynamics::minverse(model, data, q)?.clone();
        let g = dynamics::gravity_torque(model, data, q)?.to_vec();
        let potential = dynamics::potential_energy(model, data, q)?;
        let velocity = match v {
            None => None,
            Some(v) => Some(VelocityTerms {
                nle: dynamics::nonlinear_effects(model, data, q, v)?.to_vec(),
                coriolis: dynamics::coriolis_matrix(model, data, q, v)?.clone(),
                kinetic: dynamics::kinetic_energy(model, data, q, v)?,
                friction: dynamics::friction_torque(model, data, v)?.to_vec(),
            }),
        };
        let rnea = match (v, a) {
            (Some(v), Some(a)) => Some(dynamics::rnea(model, data, q, v, a)?.to_vec()),
            _ => None,
        };
        let aba = match (v, tau) {
            (Some(v), Some(t)) => Some(dynamics::aba(model, data, q, v, t)?.to_vec()),
            _ => None,
        };
        Ok(Report {
            b,
            binv,
            g,
            potential,
            velocity,
            rnea,
            aba,
        })
    }

    /// The fields of `eval` / `dynamics --json`.
    pub fn json_fields(&self, out: &mut Map<String, Value>) {
        out.insert("crba".into(), json_rows(&self.b));
        out.insert("gravity".into(), json!(self.g));
        out.insert("minverse".into(), json_rows(&self.binv));
        out.insert("potential_energy".into(), json!(self.potential));
        if let Some(t) = &self.velocity {
            out.insert("nle".into(), json!(t.nle));
            out.insert("coriolis_matrix".into(), json_rows(&t.coriolis));
            out.insert("kinetic_energy".into(), json!(t.kinetic));
            out.insert("friction".into(), json!(t.friction));
        }
        if let Some(r) = &self.rnea {
            out.insert("rnea".into(), json!(r));
        }
        if let Some(r) = &self.aba {
            out.insert("aba".into(), json!(r));
        }
    }
}

fn opt(v: &[f64]) -> Option<&[f64]> {
    if v.is_empty() { None } else { Some(v) }
}

pub fn run(args: Args) -> Outcome {
    let model = args.model.load().map_err(Failure::input)?;
    dynamics::check_mass_distribution(&model)?;
    for (option, values) in [
        ("--q", &args.q),
        ("--v", &args.v),
        ("--a", &args.a),
        ("--tau", &args.tau),
    ] {
        if option == "--q" || !values.is_empty() {
            crate::model_args::check_length(option, values, &model).map_err(Failure::input)?;
        }
    }
    let mut data = Data::new(&model);
    let zeros = vec![0.0; model.nv()];
    let (a, tau) = (opt(&args.a), opt(&args.tau));
    let v = match opt(&args.v) {
        Some(v) => Some(v),
        None if a.is_some() || tau.is_some() => Some(zeros.as_slice()),
        None => None,
    };
    let r = Report::compute(&model, &mut data, &args.q, v, a, tau)?;
    if args.json {
        let mut m = Map::new();
        m.insert("model".into(), json!(model.name()));
        m.insert("coordinates".into(), json!(model.coordinate_names()));
        m.insert("q".into(), json!(args.q));
        if let Some(v) = v {
            m.insert("v".into(), json!(v));
        }
        r.json_fields(&mut m);
        let mut text = serde_json::to_string_pretty(&Value::Object(m)).map_err(Failure::output)?;
        text.push('\n');
        return emit(&text);
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "dynamics of {} ({} coordinates: {}; gravity {} m/s²)",
        model.name(),
        model.coordinates().kind,
        model.coordinate_names().join(", "),
        tuple(model.gravity().as_slice(), 3)
    );
    let _ = writeln!(s, "  q  = {}", tuple(&args.q, 6));
    if let Some(v) = v {
        let _ = writeln!(s, "  q̇  = {}", tuple(v, 6));
    }
    matrix_block(&mut s, "B(q), inertia matrix", &r.b);
    let _ = writeln!(s, "  g(q), gravity           = {}", tuple(&r.g, 6));
    if let Some(t) = &r.velocity {
        let c: Vec<f64> = t.nle.iter().zip(&r.g).map(|(n, g)| n - g).collect();
        let _ = writeln!(s, "  c(q, q̇) = C q̇           = {}", tuple(&c, 6));
        matrix_block(
            &mut s,
            "C(q, q̇), Coriolis matrix (Christoffel)",
            &t.coriolis,
        );
        if t.friction.iter().any(|x| *x != 0.0) {
            let _ = writeln!(
                s,
                "  τ_f, viscous friction   = {} (not in τ or q̈ below)",
                tuple(&t.friction, 6)
            );
        }
    }
    if let Some(tau) = &r.rnea {
        let _ = writeln!(s, "  q̈  = {}", tuple(&args.a, 6));
        let _ = writeln!(s, "  τ = B q̈ + c + g         = {}", tuple(tau, 6));
    }
    if let Some(qdd) = &r.aba {
        let _ = writeln!(s, "  τ  = {}", tuple(&args.tau, 6));
        let _ = writeln!(s, "  q̈ = B⁻¹ (τ − c − g)     = {}", tuple(qdd, 6));
    }
    if let Some(t) = &r.velocity {
        let _ = writeln!(s, "  kinetic energy T        = {} J", num(t.kinetic, 0, 6));
    }
    let _ = writeln!(
        s,
        "  potential energy U      = {} J",
        num(r.potential, 0, 6)
    );
    emit(&fit(&s, WIDTH))
}

fn matrix_block(s: &mut String, title: &str, m: &DMatrix<f64>) {
    let _ = writeln!(s, "  {title} =");
    for row in matrix_rows(m, 12, 6) {
        let _ = writeln!(s, "      {row}");
    }
}
