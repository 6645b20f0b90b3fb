//! Rendering: text formatting, SVG plots and maps, the self-contained HTML page (its
//! JavaScript and CSS in `assets/`, included with `include_str!`), the 3-D view's data,
//! robot snapshots and their PNG rasterisation. Renderers take report data and return
//! strings; nothing here runs an algorithm.

pub mod format;
pub mod html;
pub mod images;
pub mod plot;
pub mod snapshot;
pub mod view3d;
