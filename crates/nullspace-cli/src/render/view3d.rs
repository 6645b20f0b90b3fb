//! The report's 3-D view: the robot drawn from its URDF shapes with a small hand-written
//! WebGL renderer (`assets/view3d.js`, `assets/view3d.css`, embedded in every page with
//! `include_str!`, so the page stays self-contained and offline).
//!
//! Why hand-written rather than three.js: what the view needs (flat-shaded triangles, lines,
//! translucent planes, an orbit camera) is about 500 lines of JavaScript, 25 kB in the page;
//! three.js is 600 kB minified, would have to be vendored with its licence and pinned, and
//! would dominate the size of every report.
//!
//! Geometry, per body, in the body frame: every link merged into the body contributes its
//! `<visual>` shapes placed by `body_from_link · link_from_visual` (boxes, cylinders,
//! spheres, and STL/OBJ/COLLADA meshes). A mesh is resolved with [`nullspace::io::mesh::resolve`]
//! (`--package-path`, then next to the URDF); when it cannot be read (missing, another
//! format, bad file) the link's `<collision>` shapes are drawn instead, and when those cannot be drawn
//! either, the body is drawn as skeleton capsules, from its joint to its children's joints
//! and frames (the segments of the 2-D drawing, so that a prismatic joint's segment
//! stretches) — with a note on the page and a warning on stderr, never an error. A model
//! without any shapes (the exam's robots) is drawn entirely as capsules.
//!
//! Each mesh is decimated to at most [`MESH_TRIANGLES`] triangles ([`TOTAL_TRIANGLES`] for
//! the whole robot, shared evenly) and stored as base64 of quantized `u16` coordinates over
//! its bounding box (6 bytes a vertex) and `u16` indices. The motion is stored once per run:
//! per sample, every body's world placement as seven `u16` (position over the run's bounding
//! box, unit quaternion x y z w over [−1, 1]), base64.

use nalgebra::{Matrix3, UnitQuaternion};
use nullspace::Model;
use nullspace::io::mesh::{self, Mesh};
use nullspace::model::FrameKind;
use nullspace::model::visual::{Geometry, Visual};
use nullspace::spatial::Transform;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The most triangles one mesh keeps in the page.
pub const MESH_TRIANGLES: usize = 2000;
/// The most triangles all the meshes of a robot keep in the page.
pub const TOTAL_TRIANGLES: usize = 24_000;

/// The renderer and its style, embedded in every page.
pub const SCRIPT: &str = include_str!("assets/view3d.js");
/// The 3-D view's style sheet.
pub const STYLE: &str = include_str!("assets/view3d.css");

/// Base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn round(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// A placement as 12 numbers: the rotation by columns, then the translation.
fn placement_json(t: &Transform) -> Vec<f64> {
    let r = &t.rotation;
    let mut v: Vec<f64> = (0..3)
        .flat_map(|c| (0..3).map(move |row| r[(row, c)]))
        .collect();
    v.extend(t.translation.iter());
    v.into_iter().map(round).collect()
}

/// A mesh, decimated and encoded for the page.
fn mesh_json(m: &Mesh) -> Option<serde_json::Value> {
    let (lo, hi) = m.bounds()?;
    if m.vertices.len() > usize::from(u16::MAX) {
        return None;
    }
    let mut v = Vec::with_capacity(m.vertices.len() * 6);
    for p in &m.vertices {
        for k in 0..3 {
            let span = (hi[k] - lo[k]).max(1e-30);
            let q = ((p[k] - lo[k]) / span * 65535.0)
                .round()
                .clamp(0.0, 65535.0) as u16;
            v.extend(q.to_le_bytes());
        }
    }
    let mut i = Vec::with_capacity(m.triangles.len() * 6);
    for t in &m.triangles {
        for &k in t {
            i.extend((k as u16).to_le_bytes());
        }
    }
    Some(serde_json::json!({ "lo": lo, "hi": hi, "v": base64(&v), "i": base64(&i) }))
}

/// What the view draws of a model: shapes per body, the encoded meshes, and the notes on
/// what could not be drawn as the file asks.
pub struct Geometry3d {
    parts: Vec<serde_json::Value>,
    /// The bodies drawn as skeleton capsules.
    pub skeleton: Vec<usize>,
    meshes: Vec<serde_json::Value>,
    /// One line per link drawn otherwise than its file asks (and why).
    pub notes: Vec<String>,
    /// Triangles of all meshes kept.
    pub triangles: usize,
}

/// Why a shape cannot be drawn: a kind shared by many links (`meshes not found`), and the
/// first file's details.
#[derive(Clone)]
struct Unusable {
    kind: String,
    detail: String,
}

impl Unusable {
    fn new(kind: &str, detail: String) -> Self {
        Unusable {
            kind: kind.to_string(),
            detail,
        }
    }
}

/// A mesh read once per file: its index in the page, or why it could not be read.
type MeshCache = HashMap<PathBuf, Result<usize, Unusable>>;

struct Builder<'a> {
    model_dir: Option<PathBuf>,
    package_paths: &'a [PathBuf],
    budget: usize,
    cache: MeshCache,
    geometry: Geometry3d,
}

impl Builder<'_> {
    /// The part of one shape on body `body`, or why it cannot be drawn.
    fn part(
        &mut self,
        body: usize,
        at: &Transform,
        v: &Visual,
    ) -> Result<serde_json::Value, Unusable> {
        let t = at.compose(&Transform::from_xyz_rpy(v.xyz, v.rpy));
        let mut part =
            serde_json::json!({ "body": body, "T": placement_json(&t), "color": v.color });
        let shape = match &v.geometry {
            Geometry::Box { size } => serde_json::json!({ "kind": "box", "size": size }),
            Geometry::Cylinder { radius, length } => {
                serde_json::json!({ "kind": "cylinder", "r": radius, "l": length })
            }
            Geometry::Sphere { radius } => serde_json::json!({ "kind": "sphere", "r": radius }),
            Geometry::Mesh { filename, scale } => {
                let path = mesh::resolve(filename, self.model_dir.as_deref(), self.package_paths)
                    .map_err(|e| Unusable::new("meshes not found", e.to_string()))?;
                let index = self.mesh(&path)?;
                serde_json::json!({ "kind": "mesh", "mesh": index, "scale": scale })
            }
        };
        if let (Some(p), Some(s)) = (part.as_object_mut(), shape.as_object()) {
            p.extend(s.clone());
        }
        Ok(part)
    }

    /// Reads, decimates and stores a mesh file once.
    fn mesh(&mut self, path: &Path) -> Result<usize, Unusable> {
        if let Some(r) = self.cache.get(path) {
            return r.clone();
        }
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        let r = if mesh::READ_FORMATS.contains(&ext.as_str()) {
            mesh::read(path).map_err(|e| Unusable::new("meshes unreadable", e.to_string()))
        } else {
            Err(Unusable::new(
                &format!("'.{ext}' meshes are not read (STL, OBJ and COLLADA .dae are)"),
                path.display().to_string(),
            ))
        };
        let r = r.and_then(|m| {
            let small = m.decimate(self.budget);
            let json = mesh_json(&small).ok_or_else(|| {
                Unusable::new("meshes without triangles", path.display().to_string())
            })?;
            self.geometry.meshes.push(json);
            self.geometry.triangles += small.triangles.len();
            Ok(self.geometry.meshes.len() - 1)
        });
        self.cache.insert(path.to_path_buf(), r.clone());
        r
    }

    /// The parts of a list of shapes, or the first reason one cannot be drawn.
    fn parts(
        &mut self,
        body: usize,
        at: &Transform,
        shapes: &[Visual],
    ) -> Result<Vec<serde_json::Value>, Unusable> {
        shapes.iter().map(|v| self.part(body, at, v)).collect()
    }
}

impl Geometry3d {
    /// The shapes of `model` (see the module docs); `package_paths` resolve `package://`.
    pub fn of(model: &Model, package_paths: &[PathBuf]) -> Self {
        let d = model.description();
        let links: HashMap<&str, &nullspace::model::description::LinkDescription> =
            d.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let n_meshes = d
            .links
            .iter()
            .flat_map(|l| &l.visuals)
            .filter(|v| v.geometry.kind() == "mesh")
            .count()
            .max(1);
        let source = Path::new(&d.source);
        let mut b = Builder {
            model_dir: (!d.source.starts_with("builtin:"))
                .then(|| source.parent().map(Path::to_path_buf))
                .flatten(),
            package_paths,
            budget: MESH_TRIANGLES.min(TOTAL_TRIANGLES / n_meshes).max(200),
            cache: HashMap::new(),
            geometry: Geometry3d {
                parts: Vec::new(),
                skeleton: Vec::new(),
                meshes: Vec::new(),
                notes: Vec::new(),
                triangles: 0,
            },
        };
        let any_shapes = d.links.iter().any(|l| !l.visuals.is_empty());
        let mut drawn = vec![false; model.n_bodies()];
        let mut failed = vec![false; model.n_bodies()];
        // (why, what was drawn instead) → the links, and the first file's details
        let mut grouped: Vec<((String, &str), Vec<String>, String)> = Vec::new();
        let mut note = |why: Unusable, instead: &'static str, link: &str| match grouped
            .iter_mut()
            .find(|(k, _, _)| k.0 == why.kind && k.1 == instead)
        {
            Some((_, links, _)) => links.push(link.to_string()),
            None => grouped.push(((why.kind, instead), vec![link.to_string()], why.detail)),
        };
        for f in model.frames().iter().filter(|f| f.kind == FrameKind::Link) {
            let Some(link) = links.get(f.name.as_str()) else {
                continue;
            };
            if link.visuals.is_empty() {
                continue;
            }
            let body = f.body;
            match b.parts(body, &f.body_from_frame, &link.visuals) {
                Ok(parts) => {
                    b.geometry.parts.extend(parts);
                    drawn[body] = true;
                }
                Err(why) => {
                    let instead = if link.collisions.is_empty() {
                        Err(why.clone())
                    } else {
                        b.parts(body, &f.body_from_frame, &link.collisions)
                    };
                    match instead {
                        Ok(parts) => {
                            b.geometry.parts.extend(parts);
                            drawn[body] = true;
                            note(why, "drawn from their <collision> shapes", &f.name);
                        }
                        Err(_) => {
                            failed[body] = true;
                            note(why, "drawn as skeleton capsules", &f.name);
                        }
                    }
                }
            }
        }
        b.geometry.notes = grouped
            .into_iter()
            .map(|((kind, instead), links, detail)| {
                format!(
                    "{kind} for {} link(s) ({}; first: {detail}): {instead}",
                    links.len(),
                    links.join(", ")
                )
            })
            .collect();
        b.geometry.skeleton = (0..model.n_bodies())
            .filter(|&body| !drawn[body] && (!any_shapes || failed[body]))
            .collect();
        b.geometry
    }

    /// The geometry as the page's script reads it.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({ "parts": self.parts, "skeleton": self.skeleton, "meshes": self.meshes })
    }
}

/// Every body's world placement at one instant as seven numbers: position, then the unit
/// quaternion (x, y, z, w).
pub fn push_poses(out: &mut Vec<f32>, bodies: &[Transform]) {
    for t in bodies {
        let q = UnitQuaternion::from_matrix(&Matrix3::from(t.rotation));
        let v = [
            t.translation.x,
            t.translation.y,
            t.translation.z,
            q.i,
            q.j,
            q.k,
            q.w,
        ];
        out.extend(v.map(|x| x as f32));
    }
}

/// Poses (seven numbers each, see [`push_poses`]) quantized to `u16`: positions over their
/// bounding box `lo`–`hi` (a step of 1/65535 of it: 0.03 mm over 2 m), quaternion
/// components over [−1, 1]; base64.
pub fn encode_poses(poses: &[f32]) -> serde_json::Value {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in poses.chunks_exact(7) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if poses.is_empty() {
        (lo, hi) = ([0.0; 3], [0.0; 3]);
    }
    let q = |x: f32, a: f32, b: f32| -> [u8; 2] {
        let s = ((x - a) / (b - a).max(1e-30) * 65535.0)
            .round()
            .clamp(0.0, 65535.0);
        (s as u16).to_le_bytes()
    };
    let mut bytes = Vec::with_capacity(poses.len() * 2);
    for p in poses.chunks_exact(7) {
        for (k, &x) in p.iter().enumerate() {
            bytes.extend(if k < 3 {
                q(x, lo[k], hi[k])
            } else {
                q(x, -1.0, 1.0)
            });
        }
    }
    serde_json::json!({ "lo": lo, "hi": hi, "data": base64(&bytes) })
}

/// The bodies whose joint is within `fraction` of its range of a finite position limit (or
/// beyond it), at joint positions `theta`.
pub fn near_limits(model: &Model, theta: &[f64], fraction: f64) -> Vec<usize> {
    model
        .joints()
        .iter()
        .zip(theta)
        .enumerate()
        .filter(|(_, (j, x))| {
            let (x, lo, hi) = (**x, j.limits.lower, j.limits.upper);
            lo.is_finite() && hi.is_finite() && hi > lo && {
                let margin = fraction * (hi - lo);
                x < lo + margin || x > hi - margin
            }
        })
        .map(|(i, _)| i + 1)
        .collect()
}

/// The HTML of a 3-D view (`id` the animation's id): the canvas, the labels layer and the
/// controls.
pub fn html(id: &str) -> String {
    format!(
        r#"<div class="v3d" id="v3d-{id}" data-anim="{id}"><div class="v3d-stage"><canvas width="900" height="500"></canvas><div class="v3d-labels"></div><div class="v3d-help">drag: orbit · shift/right drag: pan · wheel: zoom</div></div>
<div class="v3d-bar"><button class="v3d-play">play</button> <input class="v3d-scrub" type="range" min="0" max="1000" value="0"> <span class="v3d-time">t = 0 s</span>
<label>speed <select class="v3d-speed"><option value="0.1">0.1×</option><option value="0.25">0.25×</option><option value="0.5">0.5×</option><option value="1" selected>1× (real time)</option><option value="2">2×</option><option value="4">4×</option></select></label>
<span class="v3d-views"><button data-view="front">front</button><button data-view="side">side</button><button data-view="top">top</button><button data-view="iso">iso</button></span>
<label class="v3d-layout-label">runs <select class="v3d-layout"><option value="overlay">overlaid</option><option value="side">side by side</option></select></label></div>
<p class="v3d-legend"></p></div>"#
    )
}
