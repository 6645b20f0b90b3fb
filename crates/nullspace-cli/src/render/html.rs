//! Self-contained HTML reports: inline SVG plots, a 3-D view of the robot from its URDF
//! shapes ([`crate::render::view3d`], WebGL) with the 2-D projections below it as a fallback
//! (plain JavaScript on a canvas, `assets/report.js`; the style in `assets/report.css`, both
//! inlined with `include_str!`), no network, and the settings that produced every number.

use crate::render::plot::xml_escape;
use nalgebra::Vector3;
use nullspace::kinematics;
use nullspace::model::FrameId;
use nullspace::{Data, Model};
use std::fmt::Write;

/// The page's style (plots, animations, footer), inlined in its `<style>`.
const STYLE: &str = include_str!("assets/report.css");

/// The 2-D animations' player (`setup(id, runs)` over the `ANIMS` data the page defines
/// before it), inlined in the page's `<script>`.
const SCRIPT: &str = include_str!("assets/report.js");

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
{style}{style3d}
</style></head>
<body>
<h1>{title}</h1>
{body}
<footer>{footer}</footer>
<script>
{data}
{script}</script>
<script>
{script3d}
</script>
</body></html>
"##,
            title = xml_escape(&self.title),
            body = self.body,
            footer = xml_escape(footer),
            data = data,
            style = STYLE,
            script = SCRIPT,
            style3d = crate::render::view3d::STYLE,
            script3d = crate::render::view3d::SCRIPT,
        )
    }
}
