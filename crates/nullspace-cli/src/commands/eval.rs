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

use crate::format::json_rows;
use crate::model_args::ModelArgs;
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
    after_help = "Examples:\n  echo '{\"q\":[0.1,0.2,0.3],\"frames\":[\"ee\"]}' | nullspace eval builtin:planar3r-absolute --states -"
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
    let mut ws = Workspace {
        data: Data::new(&model),
        j: Matrix6xX::zeros(model.nv()),
    };
    let all_frames: Vec<FrameId> = (0..model.frames().len()).map(FrameId).collect();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut failed = false; // a bad line, or a line with "errors"
    for (n, line) in reader.lines().enumerate() {
        let line = line.map_err(|e| {
            Failure::input(anyhow!("--states {}: line {}: {e}", args.states, n + 1))
        })?;
        if line.trim().is_empty() {
            continue;
        }
        let value = match eval_line(&model, &mut ws, &line, &all_frames) {
            Ok(v) => {
                failed |= v.get("errors").is_some();
                v
            }
            Err(e) => {
                failed = true;
                json!({ "error": format!("line {}: {e:#}", n + 1) })
            }
        };
        serde_json::to_writer(&mut out, &value).map_err(Failure::output)?;
        out.write_all(b"\n").map_err(Failure::output)?;
    }
    out.flush().map_err(Failure::output)?;
    Ok(if failed {
        ExitCode::from(2)
    } else {
        ExitCode::SUCCESS
    })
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
        if !["q", "v", "a", "tau", "frames"].contains(&key.as_str()) {
            return Err(anyhow!(
                "unknown key \"{key}\" (known: q, v, a, tau, frames)"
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
    kinematics::compute_joint_jacobians(model, &mut ws.data, &q)?;
    let mut out = Map::new();
    for &f in &frames {
        let m = kinematics::frame_placement(model, &ws.data, f)?;
        let r = m.rotation;
        let mut block = Map::new();
        block.insert("translation".into(), json!(m.translation.as_slice()));
        block.insert(
            "rotation".into(),
            json!(
                (0..3)
                    .map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]])
                    .collect::<Vec<_>>()
            ),
        );
        for (key, rf) in [
            ("jacobian", ReferenceFrame::LocalWorldAligned),
            ("jacobian_world", ReferenceFrame::World),
            ("jacobian_local", ReferenceFrame::Local),
        ] {
            kinematics::frame_jacobian(model, &mut ws.data, f, rf, &mut ws.j)?;
            block.insert(key.into(), rows(&ws.j));
        }
        out.insert(model.frames()[f.0].name.clone(), Value::Object(block));
    }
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
    if let Some(v) = &v {
        dynamics_fields(
            model,
            &mut ws.data,
            (&q, v),
            a.as_deref(),
            tau.as_deref(),
            &mut result,
            &mut errors,
        );
    }
    if let Some(v) = v {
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
    line.insert("frames".into(), Value::Object(out));
    line.append(&mut result);
    if !errors.is_empty() {
        line.insert("errors".into(), Value::Object(errors));
    }
    Ok(Value::Object(line))
}

/// The dynamics fields of one line, each on its own: a field that is undefined at this
/// state (B⁻¹ and `aba` when B(q) is singular) goes to `errors` with the reason, and the
/// others are still answered.
fn dynamics_fields(
    model: &Model,
    data: &mut Data,
    (q, v): (&[f64], &[f64]),
    a: Option<&[f64]>,
    tau: Option<&[f64]>,
    out: &mut Map<String, Value>,
    errors: &mut Map<String, Value>,
) {
    let mut put = |key: &str, r: nullspace::Result<Value>| {
        match r {
            Ok(value) => out.insert(key.into(), value),
            Err(e) => errors.insert(key.into(), json!(e.to_string())),
        };
    };
    put("crba", dynamics::crba(model, data, q).map(json_rows));
    put(
        "gravity",
        dynamics::gravity_torque(model, data, q).map(|g| json!(g)),
    );
    put(
        "minverse",
        dynamics::minverse(model, data, q).map(json_rows),
    );
    put(
        "potential_energy",
        dynamics::potential_energy(model, data, q).map(|e| json!(e)),
    );
    put(
        "nle",
        dynamics::nonlinear_effects(model, data, q, v).map(|n| json!(n)),
    );
    put(
        "coriolis_matrix",
        dynamics::coriolis_matrix(model, data, q, v).map(json_rows),
    );
    put(
        "kinetic_energy",
        dynamics::kinetic_energy(model, data, q, v).map(|e| json!(e)),
    );
    put(
        "friction",
        dynamics::friction_torque(model, data, v).map(|f| json!(f)),
    );
    if let Some(a) = a {
        put(
            "rnea",
            dynamics::rnea(model, data, q, v, a).map(|t| json!(t)),
        );
    }
    if let Some(tau) = tau {
        put(
            "aba",
            dynamics::aba(model, data, q, v, tau).map(|t| json!(t)),
        );
    }
}
