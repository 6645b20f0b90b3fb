//! Pictures of the robot without a browser: the skeleton of an animation (links from joint
//! to child joint, joints, marked frames as axis triads, task targets) at a chosen time, in
//! an orthographic view from azimuth 35°, elevation 25° with z up, as a standalone SVG
//! (`report --snapshot-times`, rasterised to PNG by [`crate::render::images`]).
//!
//! Projection: with view direction d = (cos e cos a, cos e sin a, sin e), the screen axes
//! are r = (−sin a, cos a, 0) and u = (−sin e cos a, −sin e sin a, cos e); a world point p
//! is drawn at (p·r, p·u), scaled so that every sample of the run fits the picture (the
//! framing does not move between snapshots of one run).

use crate::render::plot::xml_escape;
use std::fmt::Write;

/// What one snapshot draws (world coordinates, m).
pub struct Scene<'a> {
    /// Title (run and time).
    pub title: String,
    /// The skeleton's points at this time.
    pub points: &'a [[f64; 3]],
    /// Links: pairs of indices into `points`.
    pub links: &'a [[usize; 2]],
    /// Joint points (indices into `points`).
    pub joints: Vec<usize>,
    /// Marked frames: origin and the three axes (unit vectors).
    pub triads: &'a [[[f64; 3]; 4]],
    /// Targets (points).
    pub targets: Vec<[f64; 3]>,
    /// Every point the run ever reaches: the framing.
    pub extent: Vec<[f64; 3]>,
}

const AZ: f64 = 35.0 * std::f64::consts::PI / 180.0;
const EL: f64 = 25.0 * std::f64::consts::PI / 180.0;

fn project(p: &[f64; 3]) -> (f64, f64) {
    let (sa, ca, se, ce) = (AZ.sin(), AZ.cos(), EL.sin(), EL.cos());
    (
        -sa * p[0] + ca * p[1],
        -se * ca * p[0] - se * sa * p[1] + ce * p[2],
    )
}

impl Scene<'_> {
    /// The picture, `width × height` pixels.
    pub fn to_svg(&self, width: f64, height: f64) -> String {
        let (mut x0, mut x1, mut y0, mut y1) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for p in self.extent.iter().chain(self.points).chain(&self.targets) {
            let (x, y) = project(p);
            if x.is_finite() && y.is_finite() {
                (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
            }
        }
        let span = (x1 - x0).max(y1 - y0).max(1e-3) * 1.15;
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let scale = (width.min(height - 40.0)) / span;
        let to_px = |p: &[f64; 3]| {
            let (x, y) = project(p);
            (
                width / 2.0 + (x - cx) * scale,
                (height + 30.0) / 2.0 - (y - cy) * scale,
            )
        };
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="20" text-anchor="middle" font-size="14">{}</text>"#,
            width / 2.0,
            xml_escape(&self.title)
        );
        // ground grid: 0.1 m cells over the framing, in the plane z = 0
        let g = (span / 2.0 / 0.1).ceil().min(40.0) as i64;
        for i in -g..=g {
            let v = i as f64 * 0.1;
            let r = g as f64 * 0.1;
            for (a, b) in [([v, -r, 0.0], [v, r, 0.0]), ([-r, v, 0.0], [r, v, 0.0])] {
                let ((ax, ay), (bx, by)) = (to_px(&a), to_px(&b));
                let _ = writeln!(
                    s,
                    r##"<line x1="{ax:.1}" y1="{ay:.1}" x2="{bx:.1}" y2="{by:.1}" stroke="#e4e4e4"/>"##
                );
            }
        }
        let axis = |s: &mut String, o: &[f64; 3], d: &[f64; 3], len: f64, color: &str, w: f64| {
            let tip = [o[0] + len * d[0], o[1] + len * d[1], o[2] + len * d[2]];
            let ((ax, ay), (bx, by)) = (to_px(o), to_px(&tip));
            let _ = writeln!(
                s,
                r#"<line x1="{ax:.1}" y1="{ay:.1}" x2="{bx:.1}" y2="{by:.1}" stroke="{color}" stroke-width="{w}"/>"#
            );
        };
        const RGB: [&str; 3] = ["#d62728", "#2ca02c", "#1f77b4"];
        for (k, c) in RGB.iter().enumerate() {
            let mut d = [0.0; 3];
            d[k] = 1.0;
            axis(&mut s, &[0.0; 3], &d, 0.2 * span, c, 2.0);
        }
        for [a, b] in self.links {
            if let (Some(pa), Some(pb)) = (self.points.get(*a), self.points.get(*b)) {
                let ((ax, ay), (bx, by)) = (to_px(pa), to_px(pb));
                let _ = writeln!(
                    s,
                    r##"<line class="link" x1="{ax:.1}" y1="{ay:.1}" x2="{bx:.1}" y2="{by:.1}" stroke="#555" stroke-width="6" stroke-linecap="round"/>"##
                );
            }
        }
        for p in self.joints.iter().filter_map(|&j| self.points.get(j)) {
            let (x, y) = to_px(p);
            let _ = writeln!(
                s,
                r##"<circle cx="{x:.1}" cy="{y:.1}" r="5" fill="#ff7f0e" stroke="#333"/>"##
            );
        }
        for t in self.triads {
            for (k, c) in RGB.iter().enumerate() {
                axis(&mut s, &t[0], &t[k + 1], 0.08 * span, c, 2.5);
            }
        }
        for p in &self.targets {
            let (x, y) = to_px(p);
            let _ = writeln!(
                s,
                r##"<path d="M{:.1},{y:.1} L{:.1},{y:.1} M{x:.1},{:.1} L{x:.1},{:.1}" stroke="#9467bd" stroke-width="2.5"/>"##,
                x - 7.0,
                x + 7.0,
                y - 7.0,
                y + 7.0
            );
        }
        let _ = writeln!(
            s,
            r##"<text x="8" y="{}" font-size="10" fill="#555">grid 0.1 m; axes x red, y green, z blue; view azimuth 35°, elevation 25°</text>"##,
            height - 8.0
        );
        s.push_str("</svg>\n");
        s
    }
}
