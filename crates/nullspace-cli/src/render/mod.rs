//! Rendering: text formatting, SVG plots and maps, the self-contained HTML page (its
//! JavaScript and CSS in `assets/`, included with `include_str!`), the 3-D view's data,
//! robot snapshots and their PNG rasterisation, and the report's sections. Renderers take
//! report data (and the scenario, to draw its tasks and constraints) and return strings.

pub mod features;
pub mod format;
pub mod html;
pub mod images;
pub mod plot;
pub mod report;
pub mod snapshot;
pub mod view3d;
