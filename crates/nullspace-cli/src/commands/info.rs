//! `nullspace info MODEL [--json]`.

use crate::model_args::ModelArgs;
use crate::render::format::{WIDTH, finite_or_null, fit, json_rows};
use crate::{Failure, Outcome, emit};
use nalgebra::DMatrix;
use nullspace::Model;
use nullspace::model::{FrameKind, WarningKind};
use serde_json::json;
use std::fmt::Write;

/// Arguments of `info`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  nullspace info builtin:ur5\n  nullspace info builtin:panda --lock panda_finger_joint1=0 --json"
)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Outcome {
    let model = args.model.load().map_err(Failure::input)?;
    if args.json {
        let text = serde_json::to_string_pretty(&info_json(&model, &args.model.model))
            .map_err(Failure::output)?;
        emit(&(text + "\n"))
    } else {
        emit(&fit(&info_text(&model, &args.model.model), WIDTH))
    }
}

fn body_name(model: &Model, b: usize) -> String {
    model.bodies()[b]
        .links
        .first()
        .cloned()
        .unwrap_or_else(|| "world".into())
}

/// A joint's axis as printed: `-` for the joints that have none (spherical, free-flyer); a
/// planar joint's is the normal of its plane.
fn joint_axis_text(j: &nullspace::model::Joint) -> String {
    if !j.model.shows_axis() {
        "-".into()
    } else {
        axis_text(&j.axis)
    }
}

fn axis_text(a: &nalgebra::Vector3<f64>) -> String {
    for (v, n) in [
        (nalgebra::Vector3::x(), "x"),
        (nalgebra::Vector3::y(), "y"),
        (nalgebra::Vector3::z(), "z"),
    ] {
        if *a == v {
            return n.into();
        }
        if *a == -v {
            return format!("-{n}");
        }
    }
    format!("[{:.4}, {:.4}, {:.4}]", a.x, a.y, a.z)
}

/// `info --json`: `"joints"` lists the moving joints in tree order (a root joint first),
/// each with its type, `nq`, `nv` and the half-open ranges `"q"` and `"v"` of its entries in
/// q and v; `"coordinate_names"` names the entries of q (`root_joint.x`, …, `qw`, then one
/// per one-DoF joint).
fn info_json(model: &Model, source: &str) -> serde_json::Value {
    let c = model.coordinates();
    let joints: Vec<serde_json::Value> = model
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| {
            json!({
                "name": j.name,
                "type": j.kind.as_str(),
                "nq": j.model.nq(),
                "nv": j.model.nv(),
                "idx_q": j.idx_q,
                "idx_v": j.idx_v,
                "q": [j.idx_q, j.idx_q + j.model.nq()],
                "v": [j.idx_v, j.idx_v + j.model.nv()],
                // a spherical, free-flyer or planar joint has no axis
                "axis": j.model.has_axis().then(|| [j.axis.x, j.axis.y, j.axis.z]),
                "parent_body": body_name(model, j.parent),
                "child_link": j.child_link,
                "limits": {
                    "lower": finite_or_null(j.limits.lower),
                    "upper": finite_or_null(j.limits.upper),
                    "velocity": finite_or_null(j.limits.velocity),
                    "effort": finite_or_null(j.limits.effort),
                    "acceleration": finite_or_null(j.limits.acceleration),
                },
                "armature": j.armature,
                "damping": j.damping,
                "friction": j.friction,
                "mimic": model.mimic(i).map(|(l, m, o)| json!({"leader": model.joints()[l].name, "multiplier": m, "offset": o})),
            })
        })
        .collect();
    let frames: Vec<serde_json::Value> = model
        .frames()
        .iter()
        .map(|f| {
            json!({
                "name": f.name,
                "kind": match f.kind { FrameKind::Link => "link", FrameKind::Operational => "operational" },
                "body": body_name(model, f.body),
                "translation": f.body_from_frame.translation.as_slice(),
                "rpy": f.body_from_frame.rpy(),
            })
        })
        .collect();
    let bodies: Vec<serde_json::Value> = model
        .bodies()
        .iter()
        .map(|b| json!({"links": b.links, "mass": b.inertia.mass, "com": b.inertia.com.as_slice()}))
        .collect();
    let t = DMatrix::from_column_slice(c.matrix.nrows(), c.matrix.ncols(), c.matrix.as_slice());
    json!({
        "name": model.name(),
        "source": source,
        "nq": model.nq(),
        "nv": model.nv(),
        "joints": joints,
        "coordinate_names": model.coordinate_names(),
        "coordinates": {
            "kind": c.kind,
            "theta_from_q": json_rows(&t),
            "theta_offset": c.offset.as_slice(),
            "joint_order": model.joints().iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
        },
        "frames": frames,
        "bodies": bodies,
        "total_mass": model.total_mass(),
        "gravity": model.gravity().as_slice(),
        "parameters": model.parameters(),
        "notes": model.notes(),
        "warnings": model.warnings(),
    })
}

fn limit(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.4}")
    } else {
        "∞".into()
    }
}

fn info_text(model: &Model, source: &str) -> String {
    let mut s = String::new();
    let c = model.coordinates();
    let _ = writeln!(s, "model {} ({source})", model.name());
    let _ = writeln!(
        s,
        "  {} generalized coordinates ({}), {} velocities, {} moving joints, {} frames",
        model.nq(),
        c.kind,
        model.nv(),
        model.n_joints(),
        model.frames().len(),
    );
    let _ = writeln!(
        s,
        "  total mass {:.4} kg, gravity ({}, {}, {}) m/s²",
        model.total_mass(),
        model.gravity().x,
        model.gravity().y,
        model.gravity().z
    );
    if !c.is_identity() {
        let _ = writeln!(s, "  joint coordinates θ = T q + θ0, T =");
        for r in 0..c.matrix.nrows() {
            let row: Vec<String> = (0..c.matrix.ncols())
                .map(|k| format!("{:>6.2}", c.matrix[(r, k)]))
                .collect();
            let _ = writeln!(
                s,
                "    {:<24} [{} ]  + {:.4}",
                model.joints()[r].name,
                row.join(""),
                c.offset[r]
            );
        }
    }
    if !model.parameters().is_empty() {
        let p: Vec<String> = model
            .parameters()
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect();
        let _ = writeln!(s, "  parameters: {}", p.join(", "));
    }
    let _ = writeln!(s, "\njoints (in the order of the joint coordinates θ):");
    // columns as wide as the longest name and axis
    let nw = model
        .joints()
        .iter()
        .map(|j| j.name.chars().count())
        .fold(4, usize::max);
    let aw = model
        .joints()
        .iter()
        .map(|j| joint_axis_text(j).chars().count())
        .fold(4, usize::max);
    let tw = model
        .joints()
        .iter()
        .map(|j| j.kind.as_str().len())
        .fold(10, usize::max);
    // the acceleration column only when some joint has one (URDF has none)
    let acc = model
        .joints()
        .iter()
        .any(|j| j.limits.acceleration.is_finite());
    let acc_column = |x: String| {
        if acc {
            format!(" {x:>8}")
        } else {
            String::new()
        }
    };
    let _ = writeln!(
        s,
        "  {:<3} {:<nw$}  {:<tw$} {:<aw$} {:>10} {:>10} {:>9} {:>9}{}",
        "#",
        "name",
        "type",
        "axis",
        "lower",
        "upper",
        "vel",
        "effort",
        acc_column("acc".into())
    );
    for (i, j) in model.joints().iter().enumerate() {
        let line = format!(
            "  {:<3} {:<nw$}  {:<tw$} {:<aw$} {:>10} {:>10} {:>9} {:>9}{}",
            i,
            j.name,
            j.kind.as_str(),
            joint_axis_text(j),
            limit(j.limits.lower),
            limit(j.limits.upper),
            limit(j.limits.velocity),
            limit(j.limits.effort),
            acc_column(limit(j.limits.acceleration))
        );
        let _ = writeln!(s, "{}", line.trim_end());
        if let Some((l, m, o)) = model.mimic(i) {
            let _ = writeln!(
                s,
                "      mimics {} (θ = {m} × θ_leader + {o})",
                model.joints()[l].name
            );
        }
    }
    let _ = writeln!(s, "\ntree (bodies; fixed joints merged):");
    tree(model, 0, "", &mut s);
    frames_and_bodies_text(model, &mut s);
    s
}

/// The text of `info` after the tree: the frames, the bodies, the warnings and the notes.
fn frames_and_bodies_text(model: &Model, s: &mut String) {
    let _ = writeln!(s, "\nframes:");
    for f in model.frames() {
        let p = f.body_from_frame.translation;
        let kind = match f.kind {
            FrameKind::Link => "link",
            FrameKind::Operational => "frame",
        };
        let _ = writeln!(
            s,
            "  {:<28} {:<6} on {:<24} at ({:.4}, {:.4}, {:.4})",
            f.name,
            kind,
            body_name(model, f.body),
            p.x,
            p.y,
            p.z
        );
    }
    let _ = writeln!(s, "\nbodies:");
    for (b, body) in model.bodies().iter().enumerate() {
        let i = &body.inertia;
        let _ = writeln!(
            s,
            "  {:<3} mass {:>9.4} kg  com ({:.4}, {:.4}, {:.4})  links {}",
            b,
            i.mass,
            i.com.x,
            i.com.y,
            i.com.z,
            body.links.join(", ")
        );
    }
    if !model.warnings().is_empty() {
        let _ = writeln!(s, "\nwarnings ({}):", model.warnings().len());
        for w in model.warnings() {
            let _ = writeln!(s, "  - {w}");
        }
        if model
            .warnings()
            .iter()
            .any(|w| w.kind == WarningKind::NonPhysicalInertia)
        {
            let _ = writeln!(
                s,
                "  (non-physical inertias are kept as given, as Pinocchio does; --strict refuses them, --fix-inertias projects each to the nearest physical inertia)"
            );
        }
    }
    if !model.notes().is_empty() {
        let _ = writeln!(s, "\nnotes:");
        for n in model.notes() {
            let _ = writeln!(s, "  - {n}");
        }
    }
}

/// The kinematic tree, one line per joint, drawn from an explicit stack (a long chain
/// cannot overflow it); below [`TREE_DEPTH`] levels the indentation stops growing and the
/// line shows its depth instead (the text stays within the terminal width).
fn tree(model: &Model, root: usize, indent: &str, s: &mut String) {
    if root == 0 {
        let _ = writeln!(s, "  world [{}]", model.bodies()[0].links.join(", "));
    }
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); model.n_bodies()];
    for c in 1..model.n_bodies() {
        if let Some(list) = children.get_mut(model.parent(c)) {
            list.push(c);
        }
    }
    // (body, its indentation, whether it is its parent's last child, depth)
    let mut pending: Vec<(usize, String, bool, usize)> = Vec::new();
    let push_children = |pending: &mut Vec<_>, b: usize, indent: &str, depth: usize| {
        let list = children.get(b).map_or(&[][..], |l| l.as_slice());
        for (k, &c) in list.iter().enumerate().rev() {
            pending.push((c, indent.to_string(), k + 1 == list.len(), depth));
        }
    };
    push_children(&mut pending, root, indent, 1);
    while let Some((c, indent, last, depth)) = pending.pop() {
        let Some(j) = model.joints().get(c - 1) else {
            continue;
        };
        let deep = if depth > TREE_DEPTH {
            format!("[depth {depth}]")
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "  {indent}{}{deep} {} ({}) → [{}]",
            if last { "└─" } else { "├─" },
            j.name,
            match joint_axis_text(j).as_str() {
                "-" => j.kind.as_str().to_string(),
                axis => format!("{} {axis}", j.kind.as_str()),
            },
            model.bodies()[c].links.join(", ")
        );
        let next = if depth >= TREE_DEPTH {
            indent
        } else {
            format!("{indent}{}", if last { "   " } else { "│  " })
        };
        push_children(&mut pending, c, &next, depth + 1);
    }
}

/// The deepest level `info` indents.
const TREE_DEPTH: usize = 16;
