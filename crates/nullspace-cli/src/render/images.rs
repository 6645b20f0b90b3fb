//! Plots and snapshots as image files, without a browser: each SVG written as it is
//! (`report --svg DIR`) or rasterised to PNG (`report --png DIR`) by resvg, a pure-Rust SVG
//! renderer (its text through the system's fonts; where no font is installed, a picture
//! keeps its lines and loses its text).

use anyhow::{Context, anyhow};
use std::sync::OnceLock;

/// The renderer's options with the system fonts, loaded once.
fn options() -> &'static resvg::usvg::Options<'static> {
    static OPTIONS: OnceLock<resvg::usvg::Options<'static>> = OnceLock::new();
    OPTIONS.get_or_init(|| {
        let mut o = resvg::usvg::Options::default();
        let db = o.fontdb_mut();
        db.load_system_fonts();
        // the plots ask for the generic sans-serif: take the first of these installed
        let families: Vec<String> = db
            .faces()
            .flat_map(|f| f.families.iter().map(|(n, _)| n.clone()))
            .collect();
        let preferred = ["DejaVu Sans", "Liberation Sans", "Noto Sans", "FreeSans"]
            .iter()
            .find(|f| families.iter().any(|n| n == *f))
            .map(|f| f.to_string())
            .or_else(|| families.first().cloned());
        if let Some(f) = preferred {
            db.set_sans_serif_family(f);
        }
        o
    })
}

/// The PNG of an SVG document at its own size (`what` names it in an error).
pub fn png_of_svg(svg: &str, what: &str) -> anyhow::Result<Vec<u8>> {
    let tree = resvg::usvg::Tree::from_str(svg, options())
        .with_context(|| format!("{what}: the SVG does not parse"))?;
    let size = tree.size().to_int_size();
    let mut pixmap =
        resvg::tiny_skia::Pixmap::new(size.width(), size.height()).ok_or_else(|| {
            anyhow!(
                "{what}: empty picture ({} × {})",
                size.width(),
                size.height()
            )
        })?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .with_context(|| format!("{what}: PNG encoding"))
}
