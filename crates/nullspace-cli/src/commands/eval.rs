//! `nullspace eval MODEL --states FILE`: JSON Lines in, JSON Lines out, one output line per
//! (non-blank) input line, in order.
//!
//! Input line: `{"q": [nq], "v": [nv] (optional), "a": [nv] (optional), "tau": [nv]
//! (optional), "frames": ["name", …] (optional; default: every frame)}`. `a` and `tau` need
//! `v` (give zeros for a state at rest).
//!
//! Output line: `{"frames": {"NAME": {…}}, …}` with, per frame:
//!
//! | field | meaning |
//! |---|---|
//! | `translation` | frame origin in the world, m |
//! | `rotation` | 3×3 rows; columns are the frame axes in world coordinates |
//! | `jacobian` | 6×nv rows `[linear; angular]`, LOCAL_WORLD_ALIGNED |
//! | `jacobian_world` | 6×nv, WORLD (spatial, at the world origin) |
//! | `jacobian_local` | 6×nv, LOCAL (frame axes) |
//! | `jdot_v` | J̇q̇ (6, LOCAL_WORLD_ALIGNED, classical acceleration at q̈ = 0), when `v` is given |
//!
//! When the line has `v`, `a` or `tau`, the dynamics (see `nullspace::dynamics`; all in the
//! generalized coordinates q, gravity of the model) are added at the top level:
//!
//! | field | when | meaning |
//! |---|---|---|
//! | `crba` | always | inertia matrix B(q), full symmetric nv×nv, rows (armature included) |
//! | `gravity` | always | generalized gravity g(q), nv |
//! | `minverse` | always | B(q)⁻¹, full symmetric nv×nv, rows |
//! | `potential_energy` | always | U(q) = −Σ m gᵀ c, J |
//! | `nle` | `v` | nonlinear effects n = c(q, q̇) + g(q), nv |
//! | `coriolis_matrix` | `v` | C(q, q̇) from the Christoffel symbols (C q̇ = c, Ḃ − 2C skew), rows |
//! | `kinetic_energy` | `v` | T = ½ q̇ᵀ B q̇, J |
//! | `friction` | `v` | viscous friction τ_f = Tᵀ(d ⊙ θ̇) (URDF damping), NOT included in `rnea`/`aba` |
//! | `rnea` | `v`, `a` | inverse dynamics τ = B q̈ + c + g, nv |
//! | `aba` | `v`, `tau` | forward dynamics q̈ = B⁻¹(τ − c − g), nv |
//!
//! Every field is computed on its own: a field that is undefined at the state (`minverse`
//! and `aba` when the inertia matrix is singular, e.g. massless finger bodies) is left out
//! and listed in `"errors": {"FIELD": "reason naming the joint and its links"}`, and the
//! placements, Jacobians, drifts and the other fields are still given (the exit code is
//! then 2, as for a bad line; `nullspace info` warns about massless moving bodies).
//!
//! A bad line gives `{"error": "line N: …"}` and processing goes on; the exit code is then 2.
//!
//! `"fields": [...]` (optional) selects what a line answers, from both tables: frame fields
//! (`translation`, …, `jdot_v`) apply to every frame of `"frames"`, dynamics fields (`crba`,
//! …, `aba`) to the top level; what is not listed is neither computed nor written (no
//! `"frames"` object without a frame field). `{"q": […], "v": […], "fields": ["crba", "nle"]}`
//! gives B and n alone. An unknown name, or a field whose input is missing (`rnea` without
//! `a`), is an error naming it.

use crate::model_args::ModelArgs;
use crate::render::format::json_rows;
use crate::{Failure, Outcome};
use anyhow::anyhow;
use nalgebra::Matrix6xX;
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::{Data, FrameId, Model, dynamics};
use serde_json::{Map, Value, json};
use std::io::{BufRead, Write};
use std::process::ExitCode;

/// Arguments of `eval`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  echo '{\"q\":[0.1,0.2,0.3],\"frames\":[\"ee\"]}' | nullspace eval builtin:planar3r-absolute --states -\n  echo '{\"q\":[0.3,1],\"v\":[0.7,-0.4],\"fields\":[\"nle\"]}' | nullspace eval builtin:rp-line --states -\n\nA line: {\"q\": [...], \"v\", \"a\", \"tau\" (optional), \"frames\": [names] (default all),\n\"fields\": [names] (default all)}. Fields per frame: translation, rotation, jacobian,\njacobian_world, jacobian_local, jdot_v (needs v). At the top level: crba, gravity, minverse,\npotential_energy, nle, coriolis_matrix, kinetic_energy, friction (need v), rnea (needs a),\naba (needs tau). Without \"fields\", every frame field, and the dynamics when the line has v."
)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// JSON Lines file of states, or - for standard input.
    #[arg(long, value_name = "FILE")]
    states: String,
}

struct Workspace {
    data: Data,
    j: Matrix6xX<f64>,
}

pub fn run(args: Args) -> Outcome {
    let model = args.model.load().map_err(Failure::input)?;
    let reader: Box<dyn BufRead> = if args.states == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        let f = std::fs::File::open(&args.states)
            .map_err(|e| Failure::input(anyhow!("--states {}: {e}", args.states)))?;
        Box::new(std::io::BufReader::new(f))
    };
    let all_frames: Vec<FrameId> = (0..model.frames().len()).map(FrameId).collect();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut failed = false; // a bad line, or a line with "errors"
    // blocks of lines are evaluated in parallel (nullspace::batch, one workspace per worker)
    // and written in their input order
    let mut block: Vec<(usize, String)> = Vec::with_capacity(BLOCK);
    let mut lines = reader.lines().enumerate();
    loop {
        block.clear();
        let mut read_error = None;
        for (n, line) in lines.by_ref() {
            match line {
                Ok(l) if l.trim().is_empty() => {}
                Ok(l) => block.push((n, l)),
                Err(e) => {
                    read_error = Some(Failure::input(anyhow!(
                        "--states {}: line {}: {e}",
                        args.states,
                        n + 1
                    )));
                    break;
                }
            }
            if block.len() == BLOCK {
                break;
            }
        }
        let answers = nullspace::batch::map_with(
            block.len(),
            None,
            || Workspace {
                data: Data::new(&model),
                j: Matrix6xX::zeros(model.nv()),
            },
            |ws, k| {
                let (n, line) = &block[k];
                answer(&model, ws, *n, line, &all_frames)
            },
        )?;
        for (text, bad) in answers {
            failed |= bad;
            out.write_all(text.map_err(Failure::output)?.as_bytes())
                .map_err(Failure::output)?;
            out.write_all(b"\n").map_err(Failure::output)?;
        }
        if let Some(e) = read_error {
            out.flush().map_err(Failure::output)?;
            return Err(e);
        }
        if block.len() < BLOCK {
            break;
        }
    }
    out.flush().map_err(Failure::output)?;
    Ok(if failed {
        ExitCode::from(2)
    } else {
        ExitCode::SUCCESS
    })
}

/// Lines evaluated together (in parallel) before they are written.
const BLOCK: usize = 4096;

/// The output line of input line `n` (0-based) and whether it failed (a bad line, or a line
/// with `"errors"`).
fn answer(
    model: &Model,
    ws: &mut Workspace,
    n: usize,
    line: &str,
    all_frames: &[FrameId],
) -> (serde_json::Result<String>, bool) {
    let (value, bad) = match eval_line(model, ws, line, all_frames) {
        Ok(v) => {
            let bad = v.get("errors").is_some();
            (v, bad)
        }
        Err(e) => (json!({ "error": format!("line {}: {e:#}", n + 1) }), true),
    };
    (serde_json::to_string(&value), bad)
}

fn numbers(v: &Value, key: &str) -> anyhow::Result<Vec<f64>> {
    let arr = v
        .as_array()
        .ok_or_else(|| anyhow!("\"{key}\" must be an array of numbers"))?;
    arr.iter()
        .enumerate()
        .map(|(i, x)| {
            x.as_f64()
                .ok_or_else(|| anyhow!("\"{key}\"[{i}] is not a number ({x})"))
        })
        .collect()
}

fn rows(j: &Matrix6xX<f64>) -> Value {
    Value::Array(
        (0..6)
            .map(|r| json!((0..j.ncols()).map(|c| j[(r, c)]).collect::<Vec<_>>()))
            .collect(),
    )
}

/// The per-frame fields of an output line.
const FRAME_FIELDS: [&str; 6] = [
    "translation",
    "rotation",
    "jacobian",
    "jacobian_world",
    "jacobian_local",
    "jdot_v",
];

/// The top-level (dynamics) fields and the input each needs.
const DYNAMICS_FIELDS: [(&str, Option<&str>); 10] = [
    ("crba", None),
    ("gravity", None),
    ("minverse", None),
    ("potential_energy", None),
    ("nle", Some("v")),
    ("coriolis_matrix", Some("v")),
    ("kinetic_energy", Some("v")),
    ("friction", Some("v")),
    ("rnea", Some("a")),
    ("aba", Some("tau")),
];

/// What a line asks for: `None` is everything (the default).
struct Selection(Option<Vec<String>>);

impl Selection {
    fn parse(value: Option<&Value>, given: &[(&str, bool)]) -> anyhow::Result<Self> {
        let Some(value) = value else {
            return Ok(Selection(None));
        };
        let list = value
            .as_array()
            .ok_or_else(|| anyhow!("\"fields\" must be an array of names"))?;
        let mut names = Vec::new();
        let mut unknown = Vec::new();
        for n in list {
            let name = n
                .as_str()
                .ok_or_else(|| anyhow!("\"fields\" entries must be strings ({n})"))?;
            let need = DYNAMICS_FIELDS.iter().find(|(f, _)| *f == name);
            if let Some((_, Some(input))) = need
                && !given.iter().any(|(k, g)| k == input && *g)
            {
                return Err(anyhow!("field \"{name}\" needs \"{input}\" in the line"));
            }
            if name == "jdot_v" && !given.iter().any(|(k, g)| *k == "v" && *g) {
                return Err(anyhow!("field \"jdot_v\" needs \"v\" in the line"));
            }
            if need.is_none() && !FRAME_FIELDS.contains(&name) {
                unknown.push(format!("\"{name}\""));
            }
            names.push(name.to_string());
        }
        if !unknown.is_empty() {
            return Err(anyhow!(
                "unknown field{} {} in \"fields\" (known: {}, {})",
                if unknown.len() == 1 { "" } else { "s" },
                unknown.join(", "),
                FRAME_FIELDS.join(", "),
                DYNAMICS_FIELDS.map(|(f, _)| f).join(", ")
            ));
        }
        Ok(Selection(Some(names)))
    }

    fn wants(&self, field: &str) -> bool {
        self.0.as_ref().is_none_or(|l| l.iter().any(|f| f == field))
    }

    fn any_frame_field(&self) -> bool {
        FRAME_FIELDS.iter().any(|f| self.wants(f))
    }

    /// Dynamics are computed when asked for by name, or by default when the line has `v`.
    fn dynamics(&self, has_v: bool) -> bool {
        match &self.0 {
            None => has_v,
            Some(_) => DYNAMICS_FIELDS.iter().any(|(f, _)| self.wants(f)),
        }
    }
}

/// Placements and Jacobians of `frames` (after `compute_joint_jacobians`), the selected
/// fields only.
fn frame_blocks(
    model: &Model,
    ws: &mut Workspace,
    frames: &[FrameId],
    fields: &Selection,
) -> anyhow::Result<Map<String, Value>> {
    let mut out = Map::new();
    for &f in frames {
        let m = kinematics::frame_placement(model, &ws.data, f)?;
        let r = m.rotation;
        let mut block = Map::new();
        if fields.wants("translation") {
            block.insert("translation".into(), json!(m.translation.as_slice()));
        }
        if fields.wants("rotation") {
            block.insert(
                "rotation".into(),
                json!(
                    (0..3)
                        .map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]])
                        .collect::<Vec<_>>()
                ),
            );
        }
        for (key, rf) in [
            ("jacobian", ReferenceFrame::LocalWorldAligned),
            ("jacobian_world", ReferenceFrame::World),
            ("jacobian_local", ReferenceFrame::Local),
        ] {
            if fields.wants(key) {
                kinematics::frame_jacobian(model, &mut ws.data, f, rf, &mut ws.j)?;
                block.insert(key.into(), rows(&ws.j));
            }
        }
        out.insert(model.frames()[f.0].name.clone(), Value::Object(block));
    }
    Ok(out)
}

fn eval_line(
    model: &Model,
    ws: &mut Workspace,
    line: &str,
    all_frames: &[FrameId],
) -> anyhow::Result<Value> {
    let input: Value = serde_json::from_str(line).map_err(|e| anyhow!("not valid JSON: {e}"))?;
    let obj = input
        .as_object()
        .ok_or_else(|| anyhow!("expected a JSON object like {{\"q\": [...]}}"))?;
    for key in obj.keys() {
        if !["q", "v", "a", "tau", "frames", "fields"].contains(&key.as_str()) {
            return Err(anyhow!(
                "unknown key \"{key}\" (known: q, v, a, tau, frames, fields)"
            ));
        }
    }
    let q = numbers(obj.get("q").ok_or_else(|| anyhow!("missing \"q\""))?, "q")?;
    let v = obj.get("v").map(|v| numbers(v, "v")).transpose()?;
    let a = obj.get("a").map(|v| numbers(v, "a")).transpose()?;
    let tau = obj.get("tau").map(|v| numbers(v, "tau")).transpose()?;
    if v.is_none() && (a.is_some() || tau.is_some()) {
        return Err(anyhow!(
            "\"a\" and \"tau\" need \"v\" (give zeros for a state at rest)"
        ));
    }
    let given = [
        ("v", v.is_some()),
        ("a", a.is_some()),
        ("tau", tau.is_some()),
    ];
    let fields = Selection::parse(obj.get("fields"), &given)?;
    let frames: Vec<FrameId> = match obj.get("frames") {
        None => all_frames.to_vec(),
        Some(f) => {
            let names = f
                .as_array()
                .ok_or_else(|| anyhow!("\"frames\" must be an array of names"))?;
            names
                .iter()
                .map(|n| {
                    let name = n
                        .as_str()
                        .ok_or_else(|| anyhow!("\"frames\" entries must be strings ({n})"))?;
                    Ok(model.frame_id(name)?)
                })
                .collect::<anyhow::Result<_>>()?
        }
    };
    let frames = if fields.any_frame_field() {
        frames
    } else {
        Vec::new()
    };
    kinematics::compute_joint_jacobians(model, &mut ws.data, &q)?;
    let mut out = frame_blocks(model, ws, &frames, &fields)?;
    let mut result = Map::new();
    let mut errors = Map::new();
    for (key, values) in [("v", &v), ("a", &a), ("tau", &tau)] {
        match values {
            Some(values) if values.len() != model.nv() => {
                return Err(nullspace::Error::Dimension {
                    what: key.into(),
                    expected: model.nv(),
                    got: values.len(),
                }
                .into());
            }
            _ => {}
        }
    }
    if fields.dynamics(v.is_some()) {
        let inputs = DynamicsInputs {
            q: &q,
            v: v.as_deref(),
            a: a.as_deref(),
            tau: tau.as_deref(),
        };
        dynamics_fields(
            model,
            &mut ws.data,
            &inputs,
            &fields,
            &mut result,
            &mut errors,
        );
    }
    if let Some(v) = v.filter(|_| fields.wants("jdot_v") && !frames.is_empty()) {
        kinematics::compute_velocities_and_drift(model, &mut ws.data, &q, &v)?;
        for &f in &frames {
            let (lin, ang) = kinematics::frame_drift(model, &ws.data, f)?;
            if let Some(Value::Object(block)) = out.get_mut(&model.frames()[f.0].name) {
                block.insert(
                    "jdot_v".into(),
                    json!([lin.x, lin.y, lin.z, ang.x, ang.y, ang.z]),
                );
            }
        }
    }
    let mut line = Map::new();
    if fields.any_frame_field() {
        line.insert("frames".into(), Value::Object(out));
    }
    line.append(&mut result);
    if !errors.is_empty() {
        line.insert("errors".into(), Value::Object(errors));
    }
    Ok(Value::Object(line))
}

/// The state a line gives for its dynamics fields.
struct DynamicsInputs<'a> {
    q: &'a [f64],
    v: Option<&'a [f64]>,
    a: Option<&'a [f64]>,
    tau: Option<&'a [f64]>,
}

/// The selected dynamics fields of one line, each on its own: a field that is undefined at
/// this state (B⁻¹ and `aba` when B(q) is singular) goes to `errors` with the reason, and the
/// others are still answered. A field whose input the line lacks is not computed (the
/// selection has already refused an explicit request for it).
fn dynamics_fields(
    model: &Model,
    data: &mut Data,
    inputs: &DynamicsInputs,
    fields: &Selection,
    out: &mut Map<String, Value>,
    errors: &mut Map<String, Value>,
) {
    let q = inputs.q;
    let mut put = |key: &str, compute: &mut dyn FnMut(&mut Data) -> nullspace::Result<Value>| {
        if !fields.wants(key) {
            return;
        }
        match compute(data) {
            Ok(value) => out.insert(key.into(), value),
            Err(e) => errors.insert(key.into(), json!(e.to_string())),
        };
    };
    put("crba", &mut |d| dynamics::crba(model, d, q).map(json_rows));
    put("gravity", &mut |d| {
        dynamics::gravity_torque(model, d, q).map(|g| json!(g))
    });
    put("minverse", &mut |d| {
        dynamics::minverse(model, d, q).map(json_rows)
    });
    put("potential_energy", &mut |d| {
        dynamics::potential_energy(model, d, q).map(|e| json!(e))
    });
    let Some(v) = inputs.v else {
        return;
    };
    put("nle", &mut |d| {
        dynamics::nonlinear_effects(model, d, q, v).map(|n| json!(n))
    });
    put("coriolis_matrix", &mut |d| {
        dynamics::coriolis_matrix(model, d, q, v).map(json_rows)
    });
    put("kinetic_energy", &mut |d| {
        dynamics::kinetic_energy(model, d, q, v).map(|e| json!(e))
    });
    put("friction", &mut |d| {
        dynamics::friction_torque(model, d, v).map(|f| json!(f))
    });
    if let Some(a) = inputs.a {
        put("rnea", &mut |d| {
            dynamics::rnea(model, d, q, v, a).map(|t| json!(t))
        });
    }
    if let Some(tau) = inputs.tau {
        put("aba", &mut |d| {
            dynamics::aba(model, d, q, v, tau).map(|t| json!(t))
        });
    }
}
