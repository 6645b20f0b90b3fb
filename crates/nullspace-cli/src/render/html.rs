//! Self-contained HTML reports: inline SVG plots, a 3-D view of the robot from its URDF
//! shapes ([`crate::render::view3d`], WebGL) with the 2-D projections below it as a fallback (plain
//! JavaScript on a canvas), no network, and the settings that produced every number.

use crate::render::plot::xml_escape;
use nalgebra::Vector3;
use nullspace::kinematics;
use nullspace::model::FrameId;
use nullspace::{Data, Model};
use std::fmt::Write;

/// A place in world coordinates that the drawing marks: a task target or a constraint.
/// It is projected on the view plane: a point stays a point, a line becomes a line (or a
/// point when it is normal to the view), a plane becomes a line when it is normal to the
/// view and is not drawn otherwise.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Locus {
    /// `point`, `line` or `plane`.
    pub kind: &'static str,
    /// A point of the locus, world, m.
    pub p: [f64; 3],
    /// The line's direction or the plane's normal, world (unused for a point).
    pub d: [f64; 3],
    /// Label drawn next to it (the task or constraint name).
    pub label: String,
}

impl Locus {
    /// The set where the given world coordinates take the given values (`None`: free): a
    /// point (x, y, z fixed), a line along the one free axis, or a plane normal to the one
    /// fixed axis. `None` when no coordinate is fixed.
    pub fn fixing(coords: [Option<f64>; 3], label: &str) -> Option<Locus> {
        let fixed: Vec<usize> = (0..3).filter(|&i| coords[i].is_some()).collect();
        let p = coords.map(|c| c.unwrap_or(0.0));
        let unit = |i: usize| {
            let mut e = [0.0; 3];
            e[i] = 1.0;
            e
        };
        let (kind, d) = match fixed.as_slice() {
            [] => return None,
            [i] => ("plane", unit(*i)),
            [i, j] => ("line", unit(3 - i - j)),
            _ => ("point", [0.0; 3]),
        };
        Some(Locus {
            kind,
            p,
            d,
            label: label.to_string(),
        })
    }

    /// A locus from a point and a direction (line) or normal (plane), world.
    pub fn new(kind: &'static str, p: Vector3<f64>, d: Vector3<f64>, label: &str) -> Locus {
        Locus {
            kind,
            p: round3(&p),
            d: round3(&d),
            label: label.to_string(),
        }
    }
}

/// A frame drawn as an axis triad: a point of a frame and its axes.
#[derive(Debug, Clone)]
pub struct MarkedFrame {
    /// Legend (the frame's name).
    pub name: String,
    /// The frame.
    pub frame: FrameId,
    /// The point, in the frame's coordinates (a task's point; usually the origin).
    pub point: Vector3<f64>,
}

/// What is drawn of a model: points fixed to bodies (the body origins, which are the joints,
/// then the frames away from them), the links between them, and the marked frames.
struct Skeleton {
    /// Per drawn point: its body and its coordinates in the body frame.
    points: Vec<(usize, Vector3<f64>)>,
    /// Links: pairs of indices into `points`, one per body from its joint to each child's
    /// joint and to each of its frames.
    links: Vec<[usize; 2]>,
    /// Joints: index into `points` and kind (`r` revolute, `p` prismatic).
    joints: Vec<(usize, &'static str)>,
    marked: Vec<MarkedFrame>,
}

impl Skeleton {
    fn new(model: &Model, marked: Vec<MarkedFrame>) -> Self {
        let nb = model.n_bodies();
        let mut points: Vec<(usize, Vector3<f64>)> =
            (0..nb).map(|b| (b, Vector3::zeros())).collect();
        let mut links = Vec::new();
        let mut joints = Vec::new();
        for b in 1..nb {
            links.push([model.parent(b), b]);
            let kind = if model.joints()[b - 1].kind.is_rotational() {
                "r"
            } else {
                "p"
            };
            joints.push((b, kind));
        }
        // the frames away from their body's joint and from its children's joints
        for f in model.frames() {
            let local = f.body_from_frame.translation;
            let seen = points
                .iter()
                .any(|(b, p)| *b == f.body && (p - local).norm() < 1e-9)
                || (1..nb).any(|c| {
                    model.parent(c) == f.body
                        && (model.joints()[c - 1].parent_from_joint.translation - local).norm()
                            < 1e-9
                });
            if !seen {
                points.push((f.body, local));
                links.push([f.body, points.len() - 1]);
            }
        }
        Skeleton {
            points,
            links,
            joints,
            marked,
        }
    }
}

fn round(x: f64) -> f64 {
    (x * 1e5).round() / 1e5
}

fn round3(v: &Vector3<f64>) -> [f64; 3] {
    [round(v.x), round(v.y), round(v.z)]
}

/// One animated run: the robot's links, joints and marked frames over time, the task
/// targets at each sample and the constraints.
pub struct Animation {
    name: String,
    /// The model, for the 3-D view's geometry.
    model: Model,
    /// Per sample, every body's placement (see [`crate::render::view3d::push_poses`]).
    poses: Vec<f32>,
    /// Per sample, the bodies whose joint is near a position limit.
    near: Vec<Vec<usize>>,
    skeleton: Skeleton,
    data: Data,
    t: Vec<f64>,
    /// Per sample: world positions of the skeleton's points.
    points: Vec<Vec<[f64; 3]>>,
    /// Per sample, per marked frame: origin, then the x, y, z axes (unit, world).
    triads: Vec<Vec<[[f64; 3]; 4]>>,
    /// Per sample: the task targets.
    targets: Vec<Vec<Locus>>,
    /// The constraints (fixed in time).
    guides: Vec<Locus>,
}

impl Animation {
    /// An empty run of `model` with these frames marked and these constraints drawn.
    pub fn new(name: &str, model: &Model, marked: Vec<MarkedFrame>, guides: Vec<Locus>) -> Self {
        Animation {
            name: name.to_string(),
            model: model.clone(),
            poses: Vec::new(),
            near: Vec::new(),
            skeleton: Skeleton::new(model, marked),
            data: Data::new(model),
            t: Vec::new(),
            points: Vec::new(),
            triads: Vec::new(),
            targets: Vec::new(),
            guides,
        }
    }

    /// Adds the robot at q at time t, with the task targets of that time.
    pub fn push(&mut self, model: &Model, t: f64, q: &[f64], targets: Vec<Locus>) {
        if kinematics::forward_kinematics(model, &mut self.data, q).is_err() {
            return;
        }
        let bodies = self.data.body_placements();
        crate::render::view3d::push_poses(&mut self.poses, bodies);
        let mut theta = vec![0.0; model.n_joints()];
        let near = match model.joint_positions(q, &mut theta) {
            Ok(()) => crate::render::view3d::near_limits(model, &theta, NEAR_LIMIT),
            Err(_) => Vec::new(),
        };
        self.near.push(near);
        self.points.push(
            self.skeleton
                .points
                .iter()
                .map(|(b, p)| round3(&bodies[*b].transform_point(p)))
                .collect(),
        );
        let triads = self
            .skeleton
            .marked
            .iter()
            .filter_map(|m| {
                let f = kinematics::frame_placement(model, &self.data, m.frame).ok()?;
                let r = &f.rotation;
                let axis = |c: usize| round3(&r.column(c).into_owned());
                Some([
                    round3(&f.transform_point(&m.point)),
                    axis(0),
                    axis(1),
                    axis(2),
                ])
            })
            .collect();
        self.triads.push(triads);
        self.t.push(t);
        self.targets.push(targets);
    }

    /// A file-name word for the run: the first word of its name (`exact`, `damped`, `sns`).
    pub fn slug(&self) -> String {
        let w = self.name.split_whitespace().next().unwrap_or("run");
        w.chars().filter(|c| c.is_ascii_alphanumeric()).collect()
    }

    /// The time of the last sample (0 without samples).
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }

    /// The robot at the sample nearest `t` as a standalone SVG picture (see
    /// [`crate::render::snapshot`]); `None` for a run without samples.
    pub fn snapshot_svg(&self, t: f64) -> Option<String> {
        let k = (0..self.t.len())
            .min_by(|&a, &b| (self.t[a] - t).abs().total_cmp(&(self.t[b] - t).abs()))?;
        let scene = crate::render::snapshot::Scene {
            title: format!("{}: t = {:.3} s", self.name, self.t[k]),
            points: &self.points[k],
            links: &self.skeleton.links,
            joints: self.skeleton.joints.iter().map(|(j, _)| *j).collect(),
            triads: &self.triads[k],
            targets: self.targets[k]
                .iter()
                .filter(|l| l.kind == "point")
                .map(|l| l.p)
                .collect(),
            extent: self.points.iter().flatten().copied().collect(),
        };
        Some(scene.to_svg(640.0, 520.0))
    }

    /// What the 3-D view needs beyond [`Animation::to_json`]: the poses and the joints near
    /// a limit.
    fn to_json_3d(&self) -> serde_json::Value {
        serde_json::json!({
            "nb": self.model.n_bodies(),
            "poses": crate::render::view3d::encode_poses(&self.poses),
            "near": self.near,
        })
    }

    fn to_json(&self) -> serde_json::Value {
        let s = &self.skeleton;
        serde_json::json!({
            "name": self.name,
            "t": self.t,
            "links": s.links,
            "joints": s.joints,
            "frames": s.marked.iter().map(|m| m.name.clone()).collect::<Vec<_>>(),
            "points": self.points,
            "triads": self.triads,
            "targets": self.targets,
            "guides": self.guides,
        })
    }
}

/// A joint is drawn near its limit within this fraction of its range from it.
pub const NEAR_LIMIT: f64 = 0.05;

/// A report page under construction.
pub struct Page {
    title: String,
    body: String,
    animations: Vec<(String, Vec<Animation>)>,
    /// `--package-path` folders, for the meshes of the 3-D view.
    package_paths: Vec<std::path::PathBuf>,
    /// The 3-D geometry of each model drawn (by name and source), and the animation ids
    /// that draw it.
    geometries: Vec<(String, crate::render::view3d::Geometry3d)>,
    /// Per animation id, the index of its geometry.
    geometry_of: Vec<(String, usize)>,
}

impl Page {
    /// A page with a title.
    pub fn new(title: &str) -> Self {
        Page {
            title: title.to_string(),
            body: String::new(),
            animations: Vec::new(),
            package_paths: Vec::new(),
            geometries: Vec::new(),
            geometry_of: Vec::new(),
        }
    }

    /// Where `package://` mesh names are looked up (`--package-path`).
    pub fn set_package_paths(&mut self, paths: Vec<std::path::PathBuf>) {
        self.package_paths = paths;
    }

    /// The index of the 3-D geometry of `model`, read once per page; what could not be
    /// drawn as the file asks is noted on the page and warned about on stderr.
    fn geometry_index(&mut self, model: &Model) -> usize {
        let key = format!("{} ({})", model.name(), model.description().source);
        if let Some(i) = self.geometries.iter().position(|(k, _)| *k == key) {
            return i;
        }
        let g = crate::render::view3d::Geometry3d::of(model, &self.package_paths);
        for n in &g.notes {
            eprintln!("warning: 3-D view: {n}");
        }
        if !g.notes.is_empty() {
            let _ = writeln!(
                self.body,
                "<p class=\"v3d-notes\">3-D view of {}: {}</p>",
                xml_escape(model.name()),
                xml_escape(&g.notes.join("; "))
            );
        }
        self.geometries.push((key, g));
        self.geometries.len() - 1
    }

    /// A section heading.
    pub fn heading(&mut self, text: &str) {
        let _ = writeln!(self.body, "<h2>{}</h2>", xml_escape(text));
    }

    /// A paragraph of text.
    pub fn paragraph(&mut self, text: &str) {
        let _ = writeln!(self.body, "<p>{}</p>", xml_escape(text));
    }

    /// Preformatted text (a report).
    pub fn pre(&mut self, text: &str) {
        let _ = writeln!(self.body, "<pre>{}</pre>", xml_escape(text));
    }

    /// An inline SVG plot (one outside the report's list of plot kinds).
    #[allow(dead_code)]
    pub fn svg(&mut self, svg: &str) {
        let _ = writeln!(self.body, "<div class=\"plot\">{svg}</div>");
    }

    /// A report's plot, tagged with its kind (`<div class="plot" data-plot="joints">`).
    pub fn plot(&mut self, plot: &crate::render::plot::Plot) {
        let _ = writeln!(
            self.body,
            "<div class=\"plot\" data-plot=\"{}\">{}</div>",
            plot.kind, plot.svg
        );
    }

    /// An animation of one or more runs side by side.
    pub fn animation(&mut self, id: &str, runs: Vec<Animation>) {
        if let Some(first) = runs.first() {
            let g = self.geometry_index(&first.model.clone());
            self.geometry_of.push((id.to_string(), g));
            self.body.push_str(&crate::render::view3d::html(id));
        }
        let _ = writeln!(
            self.body,
            "<details class=\"anim2d\"><summary>2-D projections</summary><div class=\"anim\" id=\"{id}\"><canvas width=\"900\" height=\"420\"></canvas><div><button class=\"play\">play</button> <input class=\"scrub\" type=\"range\" min=\"0\" max=\"1000\" value=\"0\"> <span class=\"time\">t = 0 s</span> <label>view <select class=\"view\"><option value=\"xy\">x–y</option><option value=\"xz\">x–z</option><option value=\"yz\">y–z</option></select></label></div></div></details>"
        );
        self.animations.push((id.to_string(), runs));
    }

    /// The animations added so far: (id, runs).
    pub fn animations(&self) -> &[(String, Vec<Animation>)] {
        &self.animations
    }

    /// The whole page.
    pub fn finish(&self, footer: &str) -> String {
        let mut data = String::from("const ANIMS = {");
        for (id, runs) in &self.animations {
            let _ = write!(data, "\"{id}\": [");
            for r in runs {
                let _ = write!(data, "{},", r.to_json());
            }
            data.push_str("],");
        }
        data.push_str("};\nconst VIEW3D = ");
        let view3d = serde_json::json!({
            "geoms": self.geometries.iter().map(|(_, g)| g.to_json()).collect::<Vec<_>>(),
            "anims": self.animations.iter().map(|(id, runs)| {
                let g = self.geometry_of.iter().find(|(a, _)| a == id).map(|(_, g)| *g);
                (id.clone(), serde_json::json!({
                    "geom": g,
                    "runs": runs.iter().map(Animation::to_json_3d).collect::<Vec<_>>(),
                }))
            }).collect::<serde_json::Map<_, _>>(),
        });
        let _ = write!(data, "{view3d};");
        format!(
            r##"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: sans-serif; max-width: 1000px; margin: 2em auto; color: #222; }}
pre {{ background: #f6f6f6; padding: 0.8em; overflow-x: auto; font-size: 12px; }}
.plot svg {{ max-width: 100%; height: auto; }}
.anim canvas {{ border: 1px solid #ccc; background: #fff; max-width: 100%; }}
footer {{ color: #666; font-size: 12px; margin-top: 3em; }}
{style3d}
</style></head>
<body>
<h1>{title}</h1>
{body}
<footer>{footer}</footer>
<script>
{data}
const COLORS = ["#1f77b4", "#9467bd", "#2ca02c", "#8c564b"];
const AXES = ["#d62728", "#2ca02c", "#1f77b4"], TARGET = "#ff7f0e", GUIDE = "#555";
function setup(id, runs) {{
  const root = document.getElementById(id);
  const canvas = root.querySelector("canvas"), ctx = canvas.getContext("2d");
  const scrub = root.querySelector(".scrub"), label = root.querySelector(".time");
  const button = root.querySelector(".play"), view = root.querySelector(".view");
  // one clock for all runs: the samples of the run that lasts longest; each run shows its
  // last sample at or before that time (a run that stopped early stays where it stopped)
  const clock = runs.reduce((a, r) => (r.t[r.t.length - 1] > a.t[a.t.length - 1] ? r : a)).t;
  const n = clock.length;
  const at = (r, t) => {{ let lo = 0, hi = r.t.length - 1; while (lo < hi) {{ const m = (lo + hi + 1) >> 1; if (r.t[m] <= t + 1e-12) lo = m; else hi = m - 1; }} return lo; }};
  const boxes = {{}};
  let k = 0, playing = false;
  // the view plane: screen axes a (right) and b (up); c points out of or into the screen
  function axes() {{
    const a = "xyz".indexOf(view.value[0]), b = "xyz".indexOf(view.value[1]);
    return [a, b, 3 - a - b, (b - a + 3) % 3 === 1 ? 1 : -1];
  }}
  // does a line (direction d) or plane (normal d) fix world coordinate i?
  function fixes(l, i) {{
    const dn = Math.hypot(...l.d);
    return l.kind === "point" || (l.kind === "line" ? Math.abs(l.d[i]) < 1e-9 * dn : Math.abs(l.d[i]) > 0.999 * dn);
  }}
  function bounds() {{
    if (boxes[view.value]) return boxes[view.value];
    const [a, b] = axes(), lo = [0, 0], hi = [0, 0];
    const add = (p, ua, ub) => {{
      if (ua) {{ lo[0] = Math.min(lo[0], p[a]); hi[0] = Math.max(hi[0], p[a]); }}
      if (ub) {{ lo[1] = Math.min(lo[1], p[b]); hi[1] = Math.max(hi[1], p[b]); }}
    }};
    const locus = l => add(l.p, fixes(l, a), fixes(l, b));
    for (const r of runs) {{
      for (const f of r.points) for (const p of f) add(p, true, true);
      for (const f of r.targets) f.forEach(locus);
      r.guides.forEach(locus);
    }}
    const s = Math.max(hi[0] - lo[0], hi[1] - lo[1], 1e-6) * 1.25;
    return (boxes[view.value] = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, s]);
  }}
  function draw() {{
    const [a, b, c, out] = axes(), [cx, cy, s] = bounds();
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    const w = canvas.width / runs.length, h = canvas.height, scale = Math.min(w, h) / s, L = 0.08 * s * scale;
    const count = {{ targets: 0, guides: 0, links: 0, triads: 0 }};
    runs.forEach((r, i) => {{
      const j = at(r, clock[k]), ox = w * i + w / 2, oy = h / 2;
      const X = p => ox + (p[a] - cx) * scale, Y = p => oy - (p[b] - cy) * scale;
      ctx.save(); ctx.beginPath(); ctx.rect(w * i, 0, w, h); ctx.clip();
      ctx.font = "11px sans-serif"; ctx.lineCap = "round"; ctx.lineJoin = "round";
      // a target or a constraint, projected on the view plane (false: not drawable here)
      const locus = (l, color, dashed) => {{
        const dn = Math.hypot(...l.d) || 1, px = X(l.p), py = Y(l.p);
        let dir = null;
        if (l.kind === "line" && Math.hypot(l.d[a], l.d[b]) > 1e-9 * dn) dir = [l.d[a], l.d[b]];
        if (l.kind === "plane") {{ if (Math.abs(l.d[c]) > 1e-9 * dn) return false; dir = [-l.d[b], l.d[a]]; }}
        ctx.strokeStyle = ctx.fillStyle = color; ctx.lineWidth = 1.5; ctx.setLineDash(dashed ? [6, 4] : []);
        ctx.beginPath();
        if (dir) {{
          const m = Math.hypot(dir[0], dir[1]), R = 4 * (w + h), ux = dir[0] / m, uy = dir[1] / m;
          ctx.moveTo(px - R * ux, py + R * uy); ctx.lineTo(px + R * ux, py - R * uy);
          ctx.stroke();
        }} else {{
          ctx.setLineDash([]); ctx.lineWidth = 2;
          ctx.moveTo(px - 7, py - 7); ctx.lineTo(px + 7, py + 7); ctx.moveTo(px + 7, py - 7); ctx.lineTo(px - 7, py + 7);
          ctx.stroke(); ctx.beginPath(); ctx.arc(px, py, 10, 0, 7); ctx.stroke();
        }}
        ctx.setLineDash([]);
        const lx = Math.min(Math.max(px, w * i + 8), w * (i + 1) - 60), ly = Math.min(Math.max(py, 30), h - 24);
        if (dir) ctx.fillText(l.label, lx + 6, ly - 6);
        else ctx.fillText(l.label, lx - 14 - ctx.measureText(l.label).width, ly - 8);
        return true;
      }};
      for (const g of r.guides) if (locus(g, GUIDE, false)) count.guides++;
      // the path of the first marked frame so far
      if (r.frames.length) {{
        ctx.strokeStyle = COLORS[i % 4]; ctx.globalAlpha = 0.4; ctx.lineWidth = 1.5; ctx.beginPath();
        for (let m = 0; m <= j; m++) {{ const p = r.triads[m][0][0]; m ? ctx.lineTo(X(p), Y(p)) : ctx.moveTo(X(p), Y(p)); }}
        ctx.stroke(); ctx.globalAlpha = 1;
      }}
      // the links: one segment per body, from its joint to its children's joints and frames
      const pts = r.points[j] || [];
      for (const [u, v] of r.links) {{
        ctx.strokeStyle = u === 0 ? "#999" : COLORS[i % 4]; ctx.lineWidth = u === 0 ? 6 : 5;
        ctx.beginPath(); ctx.moveTo(X(pts[u]), Y(pts[u])); ctx.lineTo(X(pts[v]), Y(pts[v])); ctx.stroke();
        count.links++;
      }}
      // the base and the joints: circles (revolute) and squares (prismatic)
      ctx.fillStyle = "#999"; ctx.fillRect(X(pts[0]) - 9, Y(pts[0]) - 3, 18, 6);
      ctx.strokeStyle = "#222"; ctx.lineWidth = 1.5; ctx.fillStyle = "#fff";
      for (const [m, kind] of r.joints) {{
        const x = X(pts[m]), y = Y(pts[m]);
        ctx.beginPath(); if (kind === "r") ctx.arc(x, y, 5, 0, 7); else ctx.rect(x - 5, y - 5, 10, 10);
        ctx.fill(); ctx.stroke();
      }}
      // the task targets, over the robot
      for (const g of r.targets[j] || []) if (locus(g, TARGET, true)) count.targets++;
      // the marked frames: x red, y green, z blue; an axis normal to the view is ⊙ or ⊗
      r.frames.forEach((name, f) => {{
        const tr = (r.triads[j] || [])[f];
        if (!tr) return;
        const x = X(tr[0]), y = Y(tr[0]);
        for (let e = 0; e < 3; e++) {{
          const v = tr[e + 1], dx = v[a] * L, dy = -v[b] * L;
          ctx.strokeStyle = ctx.fillStyle = AXES[e]; ctx.lineWidth = 2; ctx.beginPath();
          if (Math.hypot(dx, dy) > 3) {{ ctx.moveTo(x, y); ctx.lineTo(x + dx, y + dy); ctx.stroke(); }}
          else {{
            ctx.arc(x, y, 4, 0, 7); ctx.stroke(); ctx.beginPath();
            if (v[c] * out > 0) {{ ctx.arc(x, y, 1.5, 0, 7); ctx.fill(); }}
            else {{ ctx.moveTo(x - 3, y - 3); ctx.lineTo(x + 3, y + 3); ctx.moveTo(x + 3, y - 3); ctx.lineTo(x - 3, y + 3); ctx.stroke(); }}
          }}
        }}
        ctx.fillStyle = "#333"; ctx.fillText(name, x + 8, y + 14);
        count.triads++;
      }});
      const ended = clock[k] > r.t[r.t.length - 1] + 1e-12 ? " (the run stopped here)" : "";
      ctx.fillStyle = "#333"; ctx.font = "13px sans-serif";
      ctx.fillText(r.name + ", t = " + r.t[j].toFixed(3) + " s" + ended, w * i + 8, 18);
      ctx.font = "11px sans-serif"; ctx.fillStyle = "#666";
      ctx.fillText("dashed orange: task targets; grey: constraints; axes x red, y green, z blue", w * i + 8, h - 8);
      ctx.restore();
      if (i) {{ ctx.strokeStyle = "#ccc"; ctx.lineWidth = 1; ctx.beginPath(); ctx.moveTo(w * i, 0); ctx.lineTo(w * i, h); ctx.stroke(); }}
    }});
    const t = clock[k];
    label.textContent = "t = " + t.toFixed(3) + " s"; scrub.value = Math.round(1000 * k / Math.max(n - 1, 1));
    root.dataset.frame = k;
    for (const key in count) root.dataset[key] = count[key];
  }}
  function tick() {{ if (!playing) return; k = (k + 1) % n; draw(); requestAnimationFrame(tick); }}
  button.onclick = () => {{ playing = !playing; button.textContent = playing ? "pause" : "play"; if (playing) tick(); }};
  scrub.oninput = () => {{ k = Math.round(scrub.value / 1000 * (n - 1)); draw(); }};
  view.onchange = draw;
  draw();
}}
for (const id in ANIMS) setup(id, ANIMS[id]);
// #play starts every animation (used by the browser test)
if (location.hash === "#play") document.querySelectorAll(".play").forEach(b => b.click());
</script>
<script>
{script3d}
</script>
</body></html>
"##,
            title = xml_escape(&self.title),
            body = self.body,
            footer = xml_escape(footer),
            data = data,
            style3d = crate::render::view3d::STYLE,
            script3d = crate::render::view3d::SCRIPT,
        )
    }
}
