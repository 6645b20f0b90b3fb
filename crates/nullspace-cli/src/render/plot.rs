//! Self-contained SVG plots (no fonts, no dependencies): line charts with axes, ticks, a
//! legend and labelled markers, and category maps for singularity sweeps.

use std::fmt::Write;

const PALETTE: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

/// Escapes text for XML.
pub fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The opening `<svg>` tag, a white background and the title centred at `title_x`.
fn svg_header(s: &mut String, width: f64, height: f64, title: &str, title_x: f64) {
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    // never clipped: centred on the plot area when it fits there, else on the whole width,
    // the font shrunk until the title (≈0.6 em per character) fits in it
    let chars = title.chars().count() as f64;
    let size = (14.0f64)
        .min((width - 16.0) / (0.6 * chars.max(1.0)))
        .max(6.0);
    let half = 0.3 * size * chars;
    let x = if title_x - half >= 8.0 && title_x + half <= width - 8.0 {
        title_x
    } else {
        width / 2.0
    };
    let _ = writeln!(
        s,
        r#"<text x="{x:.1}" y="20" text-anchor="middle" font-size="{size:.1}">{}</text>"#,
        xml_escape(title)
    );
}

/// The width of a text in pixels at font size 12 (≈0.6 em per character, sans-serif).
fn text_width(text: &str) -> f64 {
    7.2 * text.chars().count() as f64
}

/// The x label under the plot area and the y label rotated along its left side; `area` is
/// (left, top, width, height) of the plot area.
fn axis_labels(
    s: &mut String,
    x_label: &str,
    y_label: &str,
    area: (f64, f64, f64, f64),
    height: f64,
) {
    let (ml, mt, pw, ph) = area;
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        ml + pw / 2.0,
        height - 10.0,
        xml_escape(x_label)
    );
    let _ = writeln!(
        s,
        r#"<text x="16" y="{}" text-anchor="middle" transform="rotate(-90 16 {})">{}</text>"#,
        mt + ph / 2.0,
        mt + ph / 2.0,
        xml_escape(y_label)
    );
}

/// One line of a chart.
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates (non-finite points are skipped).
    pub y: Vec<f64>,
}

/// A line chart.
pub struct LineChart {
    /// Title.
    pub title: String,
    /// Label of the x axis (with unit).
    pub x_label: String,
    /// Label of the y axis (with unit).
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Logarithmic y axis (non-positive values are skipped).
    pub log_y: bool,
    /// Vertical markers: (x, label).
    pub markers: Vec<(f64, String)>,
}

fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

fn ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(hi > lo) {
        return vec![lo];
    }
    let step = nice_step(hi - lo, target);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * step {
        out.push(if t.abs() < 1e-12 * step { 0.0 } else { t });
        t += step;
    }
    out
}

fn fmt_tick(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e4).contains(&a) {
        format!("{x:.0e}")
    } else if a >= 100.0 {
        format!("{x:.0}")
    } else {
        let s = format!("{x:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// A horizontal band of a chart: the limits `[lo, hi]` of one series (a joint's position or
/// velocity limits), drawn as dashed lines in the series' colour, with the region beyond
/// the region beyond a limit shaded when `shaded` says so. Infinite sides are not drawn.
pub struct Band {
    /// Index of the series the band belongs to (its colour).
    pub series: usize,
    /// Lower limit.
    pub lo: f64,
    /// Upper limit.
    pub hi: f64,
    /// Shade the region beyond the lower and the upper limit (for a series that reaches it).
    pub shaded: (bool, bool),
}

impl LineChart {
    /// Renders the chart (width × height pixels).
    pub fn to_svg(&self, width: f64, height: f64) -> String {
        self.to_svg_with_bands(width, height, &[])
    }

    /// Renders the chart with limit bands (the y range includes their finite limits).
    pub fn to_svg_with_bands(&self, width: f64, height: f64, bands: &[Band]) -> String {
        self.to_svg_clipped(width, height, bands, &[])
    }

    /// Renders the chart with limit bands, the y range taken from the series not in
    /// `unbounded` (a diverging run): where one of those leaves the axis it is drawn along
    /// the edge, marked with a triangle at its exit, and a note under the title names it
    /// and its extreme value (`class="clipped"`).
    pub fn to_svg_clipped(
        &self,
        width: f64,
        height: f64,
        bands: &[Band],
        unbounded: &[usize],
    ) -> String {
        let longest = self
            .series
            .iter()
            .map(|s| text_width(&s.name))
            .fold(0.0, f64::max);
        let (ml, mr, mt, mb) = (70.0, (longest + 46.0).clamp(120.0, 320.0), 36.0, 48.0);
        let (pw, ph) = (width - ml - mr, height - mt - mb);
        let (x0, x1, y0, y1) = self.data_range(bands, unbounded);
        let f = Frame {
            ml,
            mt,
            pw,
            ph,
            x0,
            x1,
            y0,
            y1,
        };
        let mut s = String::new();
        svg_header(&mut s, width, height, &self.title, ml + pw / 2.0);
        self.draw_grid(&mut s, &f, height);
        self.draw_bands(&mut s, &f, bands);
        let notes = self.draw_series(&mut s, &f);
        if !notes.is_empty() {
            let _ = writeln!(
                s,
                r##"<text class="clipped" x="{ml}" y="{}" font-size="10" fill="#a00">▲▼ off the axis (the y range takes only the 2–98 % quantiles of these curves): {}</text>"##,
                mt - 4.0,
                xml_escape(&notes.join(", "))
            );
        }
        s.push_str("</svg>\n");
        s
    }

    /// A y value on the chart's axis (its log10 on a log scale); `None` where it cannot be
    /// drawn (not finite, or not positive on a log scale).
    fn axis_value(&self, y: f64) -> Option<f64> {
        if self.log_y {
            if y > 0.0 { Some(y.log10()) } else { None }
        } else if y.is_finite() {
            Some(y)
        } else {
            None
        }
    }

    /// The axes' range (x0, x1, y0, y1), in axis values: every finite sample, the bands on a
    /// linear scale, the series in `unbounded` by their 2 %–98 % quantiles; padded by 5 %
    /// (whole decades on a log scale).
    fn data_range(&self, bands: &[Band], unbounded: &[usize]) -> (f64, f64, f64, f64) {
        let tr = |y: f64| self.axis_value(y);
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        let all_unbounded = (0..self.series.len()).all(|j| unbounded.contains(&j));
        for (i, s) in self.series.iter().enumerate() {
            let mut ys: Vec<f64> = Vec::new();
            for (x, y) in s.x.iter().zip(&s.y) {
                if x.is_finite() {
                    // the time axis spans every sample, also those a log scale skips (0)
                    x0 = x0.min(*x);
                    x1 = x1.max(*x);
                    if let Some(ty) = tr(*y) {
                        ys.push(ty);
                    }
                }
            }
            if ys.is_empty() {
                continue;
            }
            ys.sort_by(f64::total_cmp);
            // a series in `unbounded` sets the range by its 2 %–98 % quantiles only: its
            // spikes (a diverging run) are clipped instead of flattening the others
            let (lo, hi) = if unbounded.contains(&i) && !all_unbounded {
                let q = |f: f64| ys[((ys.len() - 1) as f64 * f).round() as usize];
                (q(0.02), q(0.98))
            } else {
                (ys[0], ys[ys.len() - 1])
            };
            y0 = y0.min(lo);
            y1 = y1.max(hi);
        }
        if !y0.is_finite() {
            (y0, y1) = (0.0, 1.0);
        }
        if !x0.is_finite() {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if !self.log_y {
            for b in bands {
                for v in [b.lo, b.hi] {
                    if v.is_finite() {
                        y0 = y0.min(v);
                        y1 = y1.max(v);
                    }
                }
            }
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        if y1 <= y0 {
            let d = if y0 == 0.0 { 1.0 } else { y0.abs() * 0.1 };
            y0 -= d;
            y1 += d;
        }
        let pad = (y1 - y0) * 0.05;
        let (y0, y1) = if self.log_y {
            (y0.floor(), y1.ceil())
        } else {
            (y0 - pad, y1 + pad)
        };
        (x0, x1, y0, y1)
    }

    /// The frame, the grid with its tick labels, the axis labels and the markers.
    fn draw_grid(&self, s: &mut String, f: &Frame, height: f64) {
        let Frame {
            ml,
            mt,
            pw,
            ph,
            x0,
            x1,
            y0,
            y1,
        } = *f;
        let sx = |x: f64| f.sx(x);
        let sy = |y: f64| f.sy(y);
        let _ = writeln!(
            s,
            r##"<rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" fill="none" stroke="#444"/>"##
        );
        for t in ticks(x0, x1, 6) {
            let x = sx(t);
            let _ = writeln!(
                s,
                r##"<line x1="{x:.1}" y1="{}" x2="{x:.1}" y2="{}" stroke="#ddd"/><text x="{x:.1}" y="{}" text-anchor="middle">{}</text>"##,
                mt,
                mt + ph,
                mt + ph + 16.0,
                fmt_tick(t)
            );
        }
        let yt: Vec<f64> = if self.log_y {
            (y0 as i64..=y1 as i64).map(|e| e as f64).collect()
        } else {
            ticks(y0, y1, 5)
        };
        for t in yt {
            let y = sy(t);
            let label = if self.log_y {
                format!("1e{}", t as i64)
            } else {
                fmt_tick(t)
            };
            let _ = writeln!(
                s,
                r##"<line x1="{ml}" y1="{y:.1}" x2="{}" y2="{y:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" text-anchor="end">{label}</text>"##,
                ml + pw,
                ml - 6.0,
                y + 4.0
            );
        }
        axis_labels(s, &self.x_label, &self.y_label, (ml, mt, pw, ph), height);
        for (x, label) in &self.markers {
            if *x >= x0 && *x <= x1 {
                let px = sx(*x);
                // labels near the right edge go to the left of their line
                let (lx, anchor) = if px > ml + 0.7 * pw {
                    (px - 3.0, "end")
                } else {
                    (px + 3.0, "start")
                };
                let _ = writeln!(
                    s,
                    r##"<line x1="{px:.1}" y1="{mt}" x2="{px:.1}" y2="{}" stroke="#999" stroke-dasharray="4 3"/><text x="{lx:.1}" y="{}" font-size="10" fill="#555" text-anchor="{anchor}">{}</text>"##,
                    mt + ph,
                    mt + ph - 6.0,
                    xml_escape(label)
                );
            }
        }
    }

    /// The limit bands (linear scale only): dashed lines, shaded beyond where asked.
    fn draw_bands(&self, s: &mut String, f: &Frame, bands: &[Band]) {
        let Frame { ml, pw, y0, y1, .. } = *f;
        let sy = |y: f64| f.sy(y);
        for b in bands.iter().filter(|_| !self.log_y) {
            let color = PALETTE[b.series % PALETTE.len()];
            let name = self.series.get(b.series).map_or("", |s| s.name.as_str());
            let _ = write!(
                s,
                r#"<g class="limit-band" data-series="{}" data-lo="{}" data-hi="{}">"#,
                xml_escape(name),
                b.lo,
                b.hi
            );
            for (v, beyond, shaded) in [(b.hi, y1, b.shaded.1), (b.lo, y0, b.shaded.0)] {
                if v.is_finite() && v >= y0 && v <= y1 {
                    let (py, pe) = (sy(v), sy(beyond));
                    if shaded {
                        let _ = write!(
                            s,
                            r#"<rect x="{ml}" y="{:.1}" width="{pw}" height="{:.1}" fill="{color}" fill-opacity="0.12"/>"#,
                            py.min(pe),
                            (py - pe).abs(),
                        );
                    }
                    let _ = write!(
                        s,
                        r#"<line x1="{ml}" y1="{py:.1}" x2="{}" y2="{py:.1}" stroke="{color}" stroke-dasharray="6 3" stroke-opacity="0.8"/>"#,
                        ml + pw
                    );
                }
            }
            s.push_str("</g>\n");
        }
    }

    /// The curves (clipped to the range, with a triangle where one leaves it) and the
    /// legend; returns the notes naming the clipped curves and their extreme values.
    fn draw_series(&self, s: &mut String, f: &Frame) -> Vec<String> {
        let tr = |y: f64| self.axis_value(y);
        let Frame {
            ml, mt, pw, y0, y1, ..
        } = *f;
        let sx = |x: f64| f.sx(x);
        let sy = |y: f64| f.sy(y);
        let mut notes = Vec::new();
        for (i, series) in self.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let mut d = String::new();
            let mut pen_down = false;
            let mut exit: Option<(f64, f64, f64)> = None;
            for (x, y) in series.x.iter().zip(&series.y) {
                match tr(*y) {
                    Some(ty) if x.is_finite() => {
                        if !(y0..=y1).contains(&ty) {
                            let far = exit.map_or(ty, |(_, _, e)| {
                                if (ty - y1).abs().max((y0 - ty).abs())
                                    > (e - y1).abs().max((y0 - e).abs())
                                {
                                    ty
                                } else {
                                    e
                                }
                            });
                            exit = Some(exit.map_or((*x, ty, far), |(ex, ey, _)| (ex, ey, far)));
                        }
                        let _ = write!(
                            d,
                            "{}{:.2},{:.2} ",
                            if pen_down { "L" } else { "M" },
                            sx(*x),
                            sy(ty.clamp(y0, y1))
                        );
                        pen_down = true;
                    }
                    _ => pen_down = false,
                }
            }
            let _ = writeln!(
                s,
                r#"<path d="{}" fill="none" stroke="{color}" stroke-width="1.6"/>"#,
                d.trim_end()
            );
            if let Some((ex, ey, far)) = exit {
                let (px, py) = (sx(ex), sy(ey.clamp(y0, y1)));
                let dy = if ey > y1 { -7.0 } else { 7.0 };
                let _ = writeln!(
                    s,
                    r#"<path class="clip-mark" d="M{:.1},{:.1} L{:.1},{:.1} L{:.1},{:.1} Z" fill="{color}"/>"#,
                    px - 5.0,
                    py,
                    px + 5.0,
                    py,
                    px,
                    py + dy
                );
                let value = if self.log_y { 10f64.powf(far) } else { far };
                notes.push(format!("{} (to {value:.3e})", series.name));
            }
            let ly = mt + 10.0 + 18.0 * i as f64;
            let _ = writeln!(
                s,
                r#"<line x1="{}" y1="{ly}" x2="{}" y2="{ly}" stroke="{color}" stroke-width="3"/><text x="{}" y="{}">{}</text>"#,
                ml + pw + 10.0,
                ml + pw + 30.0,
                ml + pw + 36.0,
                ly + 4.0,
                xml_escape(&series.name)
            );
        }
        notes
    }
}

/// The plot area of a chart: its margins and size (px) and the data range it shows.
#[derive(Clone, Copy)]
struct Frame {
    ml: f64,
    mt: f64,
    pw: f64,
    ph: f64,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Frame {
    /// The horizontal pixel of x.
    fn sx(&self, x: f64) -> f64 {
        self.ml + (x - self.x0) / (self.x1 - self.x0) * self.pw
    }

    /// The vertical pixel of an axis value y.
    fn sy(&self, y: f64) -> f64 {
        self.mt + self.ph - (y - self.y0) / (self.y1 - self.y0) * self.ph
    }
}

/// A map of categories over a 2-D grid (one cell per sample).
pub struct CategoryMap {
    /// Title.
    pub title: String,
    /// Axis labels.
    pub x_label: String,
    /// Axis labels.
    pub y_label: String,
    /// Range of x (cell centres span it).
    pub x_range: (f64, f64),
    /// Range of y.
    pub y_range: (f64, f64),
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Category of cell (ix, iy) at `ix + nx·iy`.
    pub cells: Vec<usize>,
    /// (legend text, fill colour) per category.
    pub categories: Vec<(String, String)>,
}

impl CategoryMap {
    /// Renders the map.
    pub fn to_svg(&self, size: f64) -> String {
        // the legend's longest entry sets the right margin: nothing is clipped
        let longest = self
            .categories
            .iter()
            .map(|(n, _)| text_width(n))
            .fold(0.0, f64::max);
        let (ml, mr, mt, mb) = (64.0, (longest + 44.0).max(120.0), 36.0, 48.0);
        let (pw, ph) = (size, size);
        let (width, height) = (ml + pw + mr, mt + ph + mb);
        let cw = pw / self.nx as f64;
        let ch = ph / self.ny as f64;
        let mut s = String::new();
        svg_header(&mut s, width, height, &self.title, ml + pw / 2.0);
        // runs of equal cells per row keep the file small
        for iy in 0..self.ny {
            let y = mt + ph - (iy + 1) as f64 * ch;
            let mut ix = 0;
            while ix < self.nx {
                let c = self.cells[ix + self.nx * iy];
                let mut end = ix + 1;
                while end < self.nx && self.cells[end + self.nx * iy] == c {
                    end += 1;
                }
                let _ = writeln!(
                    s,
                    r#"<rect x="{:.2}" y="{y:.2}" width="{:.2}" height="{:.2}" fill="{}"/>"#,
                    ml + ix as f64 * cw,
                    (end - ix) as f64 * cw + 0.3,
                    ch + 0.3,
                    self.categories[c].1
                );
                ix = end;
            }
        }
        let _ = writeln!(
            s,
            r##"<rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" fill="none" stroke="#444"/>"##
        );
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        for t in ticks(x0, x1, 6) {
            let x = ml + (t - x0) / (x1 - x0) * pw;
            let _ = writeln!(
                s,
                r##"<line x1="{x:.1}" y1="{}" x2="{x:.1}" y2="{}" stroke="#444"/><text x="{x:.1}" y="{}" text-anchor="middle">{}</text>"##,
                mt + ph,
                mt + ph + 5.0,
                mt + ph + 18.0,
                fmt_tick(t)
            );
        }
        for t in ticks(y0, y1, 6) {
            let y = mt + ph - (t - y0) / (y1 - y0) * ph;
            let _ = writeln!(
                s,
                r##"<line x1="{}" y1="{y:.1}" x2="{ml}" y2="{y:.1}" stroke="#444"/><text x="{}" y="{:.1}" text-anchor="end">{}</text>"##,
                ml - 5.0,
                ml - 8.0,
                y + 4.0,
                fmt_tick(t)
            );
        }
        axis_labels(
            &mut s,
            &self.x_label,
            &self.y_label,
            (ml, mt, pw, ph),
            height,
        );
        for (i, (name, color)) in self.categories.iter().enumerate() {
            let ly = mt + 10.0 + 20.0 * i as f64;
            let _ = writeln!(
                s,
                r##"<rect x="{}" y="{}" width="14" height="14" fill="{color}" stroke="#444"/><text x="{}" y="{}">{}</text>"##,
                ml + pw + 12.0,
                ly - 7.0,
                ml + pw + 32.0,
                ly + 4.0,
                xml_escape(name)
            );
        }
        s.push_str("</svg>\n");
        s
    }
}

/// One plot of a report: its kind (the `--plot` name), a file stem for `--svg`/`--png`,
/// and the standalone SVG document.
pub struct Plot {
    /// The kind (`joints`, `sigma`, …).
    pub kind: &'static str,
    /// File name without extension.
    pub file: String,
    /// The SVG.
    pub svg: String,
}

impl Plot {
    /// A plot.
    pub fn new(kind: &'static str, file: &str, svg: String) -> Self {
        Plot {
            kind,
            file: file.to_string(),
            svg,
        }
    }
}
