//! The exam's two exercises end to end on built-in scenarios (`nullspace demo`): exercise 1
//! (task priority, singularities, CLIK), exercise 2 (constrained dynamics, simulation) and
//! their closed forms.

pub mod exercise1;
pub mod exercise2;
pub mod formulas;

/// The demo's page: the text report, and the CLIK run of exercise 1 and the simulation of
/// exercise 2 that the text reports on, with plots and animations, and the closed forms.
pub fn page(
    out: &std::path::Path,
    text: &str,
    ex1: &crate::demo::exercise1::Exercise1,
    ex2: &crate::demo::exercise2::Exercise2,
    formulas: &str,
) -> anyhow::Result<std::path::PathBuf> {
    use crate::render::report::{dynamic_section, footer, kinematic_section};
    let mut page = crate::render::html::Page::new("nullspace demo: Robotics II, 9 January 2013");
    kinematic_section(&mut page, &ex1.scenario, &ex1.runs, Some(&ex1.map))?;
    dynamic_section(&mut page, &ex2.scenario, &ex2.result);
    page.heading("Closed forms (nullspace derive), with their values at the exercises' states");
    page.pre(formulas.trim_start_matches('\n'));
    page.heading("The text report");
    page.pre(text);
    let p = out.join("index.html");
    crate::write_file(&p, &page.finish(&footer(&[&ex1.scenario, &ex2.scenario])))?;
    Ok(p)
}
