//! Self-contained HTML reports: inline SVG plots, an animated drawing of the robot from the
//! model's geometry (plain JavaScript on a canvas, no network), and the settings that
//! produced every number.

use crate::plot::xml_escape;
use nullspace::kinematics;
use nullspace::{Data, Model};
use std::fmt::Write;

/// One animated run: the positions of the robot's body origins and frames over time.
pub struct Animation {
    /// Legend of the run.
    pub name: String,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Per sample: the polyline of the chain (world x, y, z of body origins and tips).
    pub points: Vec<Vec<[f64; 3]>>,
    /// Per sample: extra marked points (task targets, constraint lines), world.
    pub marks: Vec<Vec<[f64; 3]>>,
}

/// The polyline of a robot at q: the world origin, then for every body its origin, then the
/// tips of the frames attached to the last bodies (depth-first order, so a serial chain is
/// one line). For trees the drawing joins bodies in their depth-first order.
pub fn chain_points(model: &Model, data: &mut Data, q: &[f64]) -> Vec<[f64; 3]> {
    if kinematics::forward_kinematics(model, data, q).is_err() {
        return Vec::new();
    }
    kinematics::update_frame_placements(model, data);
    let mut pts: Vec<[f64; 3]> = data
        .body_placements()
        .iter()
        .map(|m| [m.translation.x, m.translation.y, m.translation.z])
        .collect();
    // the farthest frame of the last body (the end-effector tip)
    let last = model.n_bodies() - 1;
    let origin = data.body_placements()[last].translation;
    let tip = model
        .frames()
        .iter()
        .enumerate()
        .filter(|(_, f)| f.body == last)
        .map(|(i, _)| data.frame_placements()[i].translation)
        .max_by(|a, b| (a - origin).norm().total_cmp(&(b - origin).norm()));
    if let Some(t) = tip {
        pts.push([t.x, t.y, t.z]);
    }
    pts
}

/// A report page under construction.
pub struct Page {
    title: String,
    body: String,
    animations: Vec<(String, Vec<Animation>)>,
}

impl Page {
    /// A page with a title.
    pub fn new(title: &str) -> Self {
        Page {
            title: title.to_string(),
            body: String::new(),
            animations: Vec::new(),
        }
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

    /// An inline SVG plot.
    pub fn svg(&mut self, svg: &str) {
        let _ = writeln!(self.body, "<div class=\"plot\">{svg}</div>");
    }

    /// An animation of one or more runs side by side.
    pub fn animation(&mut self, id: &str, runs: Vec<Animation>) {
        let _ = writeln!(
            self.body,
            "<div class=\"anim\" id=\"{id}\"><canvas width=\"900\" height=\"420\"></canvas><div><button class=\"play\">play</button> <input class=\"scrub\" type=\"range\" min=\"0\" max=\"1000\" value=\"0\"> <span class=\"time\">t = 0 s</span> <label>view <select class=\"view\"><option value=\"xy\">x–y</option><option value=\"xz\">x–z</option><option value=\"yz\">y–z</option></select></label></div></div>"
        );
        self.animations.push((id.to_string(), runs));
    }

    /// The whole page.
    pub fn finish(&self, footer: &str) -> String {
        let mut data = String::from("const ANIMS = {");
        for (id, runs) in &self.animations {
            let _ = write!(data, "\"{id}\": [");
            for r in runs {
                let json = serde_json::json!({ "name": r.name, "t": r.t, "points": r.points, "marks": r.marks });
                let _ = write!(data, "{json},");
            }
            data.push_str("],");
        }
        data.push_str("};");
        format!(
            r##"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: sans-serif; max-width: 1000px; margin: 2em auto; color: #222; }}
pre {{ background: #f6f6f6; padding: 0.8em; overflow-x: auto; font-size: 12px; }}
.plot svg {{ max-width: 100%; height: auto; }}
.anim canvas {{ border: 1px solid #ccc; background: #fff; max-width: 100%; }}
footer {{ color: #666; font-size: 12px; margin-top: 3em; }}
</style></head>
<body>
<h1>{title}</h1>
{body}
<footer>{footer}</footer>
<script>
{data}
const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e"];
function setup(id, runs) {{
  const root = document.getElementById(id);
  const canvas = root.querySelector("canvas"), ctx = canvas.getContext("2d");
  const scrub = root.querySelector(".scrub"), label = root.querySelector(".time");
  const button = root.querySelector(".play"), view = root.querySelector(".view");
  const n = Math.max(...runs.map(r => r.t.length));
  let k = 0, playing = false;
  function axes() {{ const v = view.value; return [ "xyz".indexOf(v[0]), "xyz".indexOf(v[1]) ]; }}
  function bounds() {{
    const [a, b] = axes(); let lo = [1e9, 1e9], hi = [-1e9, -1e9];
    for (const r of runs) for (const f of r.points.concat(r.marks)) for (const p of f) {{
      lo = [Math.min(lo[0], p[a]), Math.min(lo[1], p[b])]; hi = [Math.max(hi[0], p[a]), Math.max(hi[1], p[b])];
    }}
    const s = Math.max(hi[0] - lo[0], hi[1] - lo[1], 1e-6) * 1.15;
    return [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, s];
  }}
  function draw() {{
    const [a, b] = axes(); const [cx, cy, s] = bounds();
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    const w = canvas.width / runs.length, h = canvas.height, scale = Math.min(w, h) / s;
    runs.forEach((r, i) => {{
      const j = Math.min(k, r.t.length - 1), ox = w * i + w / 2, oy = h / 2;
      const X = p => ox + (p[a] - cx) * scale, Y = p => oy - (p[b] - cy) * scale;
      ctx.fillStyle = "#333"; ctx.font = "13px sans-serif"; ctx.fillText(r.name, w * i + 8, 18);
      for (const p of r.marks[j] || []) {{ ctx.fillStyle = "#999"; ctx.beginPath(); ctx.arc(X(p), Y(p), 4, 0, 7); ctx.fill(); }}
      const pts = r.points[j] || [];
      ctx.strokeStyle = COLORS[i % 4]; ctx.lineWidth = 4; ctx.beginPath();
      pts.forEach((p, m) => m ? ctx.lineTo(X(p), Y(p)) : ctx.moveTo(X(p), Y(p))); ctx.stroke();
      ctx.fillStyle = "#222"; for (const p of pts) {{ ctx.beginPath(); ctx.arc(X(p), Y(p), 3.5, 0, 7); ctx.fill(); }}
    }});
    const t = runs[0].t[Math.min(k, runs[0].t.length - 1)];
    label.textContent = "t = " + t.toFixed(3) + " s"; scrub.value = Math.round(1000 * k / Math.max(n - 1, 1));
    root.dataset.frame = k;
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
</body></html>
"##,
            title = xml_escape(&self.title),
            body = self.body,
            footer = xml_escape(footer),
            data = data
        )
    }
}
