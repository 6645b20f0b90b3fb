//! Models built into the library, usable everywhere as `builtin:NAME`:
//!
//! | name | model |
//! |---|---|
//! | `planar3r-absolute` | the exam's 3R planar robot, unit links, absolute link angles (exercise 1) |
//! | `rp-line` | the exam's RP robot on a horizontal plane, parameters I1, I2, m1, m2, d, k (exercise 2) |
//! | `planar3r` | the 3R planar robot of the reference URDF (relative angles, frames `ee_link`, `point_a`) |
//! | `panda` | Franka Emika Panda (example-robot-data 6.0.0, Apache-2.0), fingers included |
//! | `ur5` | Universal Robots UR5 (example-robot-data 6.0.0, BSD) |
//!
//! and the scenarios `builtin:ex1` (the exam's exercise 1, `examples/seed/ex1_planar3r.toml`)
//! and `builtin:ex2` (exercise 2, `examples/seed/ex2_rp_line.toml`).
//!
//! # Examples
//!
//! ```
//! use nullspace::builtin;
//! for name in builtin::NAMES {
//!     let model = builtin::load(name).unwrap();
//!     assert!(model.nq() >= 2, "{name}");
//! }
//! assert_eq!(builtin::load("ur5").unwrap().nq(), 6);
//! ```

use crate::io::{self, LoadedDescription};
use crate::model::Model;
use crate::{Error, Result};

const PLANAR3R_ABSOLUTE: &str = include_str!("../../../examples/seed/planar3r_absolute.toml");
const RP_LINE: &str = include_str!("../../../examples/seed/rp_line.toml");
const PLANAR3R_URDF: &str = include_str!("../../../examples/urdf/planar3r.urdf");
const PANDA_URDF: &str = include_str!("../../../examples/urdf/panda.urdf");
const UR5_URDF: &str = include_str!("../../../examples/urdf/ur5_robot.urdf");

const EX1_SCENARIO: &str = include_str!("../../../examples/seed/ex1_planar3r.toml");
const EX2_SCENARIO: &str = include_str!("../../../examples/seed/ex2_rp_line.toml");

/// The names of the built-in scenarios (`builtin:NAME` wherever a SCENARIO is taken).
///
/// # Examples
///
/// ```
/// for name in nullspace::builtin::SCENARIOS {
///     assert!(nullspace::builtin::scenario_text(name).is_ok());
/// }
/// ```
pub const SCENARIOS: [&str; 2] = ["ex1", "ex2"];

/// The text of a built-in scenario (a scenario TOML, see `docs/scenario-format.md`); `ex1`
/// and `ex2` also answer to their file names `ex1_planar3r` and `ex2_rp_line`.
///
/// # Errors
///
/// [`Error::UnknownName`] for a name not in [`SCENARIOS`].
///
/// # Examples
///
/// ```
/// use nullspace::builtin::scenario_text;
/// assert_eq!(scenario_text("ex1").unwrap(), scenario_text("ex1_planar3r").unwrap());
/// assert!(scenario_text("ex3").is_err());
/// ```
pub fn scenario_text(name: &str) -> Result<&'static str> {
    match name {
        "ex1" | "ex1_planar3r" => Ok(EX1_SCENARIO),
        "ex2" | "ex2_rp_line" => Ok(EX2_SCENARIO),
        _ => Err(Error::UnknownName {
            kind: "built-in scenario",
            name: name.to_string(),
            known: SCENARIOS.iter().map(|n| format!("builtin:{n}")).collect(),
        }),
    }
}

/// The names of the built-in models, in the order of the table above.
///
/// # Examples
///
/// ```
/// assert!(nullspace::builtin::NAMES.contains(&"panda"));
/// ```
pub const NAMES: [&str; 5] = ["planar3r-absolute", "rp-line", "planar3r", "panda", "ur5"];

/// The text of a built-in model file: our model TOML (`docs/model-format.md`) for the
/// exam's models, URDF for the others.
///
/// # Errors
///
/// [`Error::UnknownName`] for a name not in [`NAMES`].
///
/// # Examples
///
/// ```
/// use nullspace::builtin::text;
/// assert!(text("ur5").unwrap().trim_start().starts_with('<'));
/// assert!(text("kuka").is_err());
/// ```
pub fn text(name: &str) -> Result<&'static str> {
    Ok(match name {
        "planar3r-absolute" => PLANAR3R_ABSOLUTE,
        "rp-line" => RP_LINE,
        "planar3r" => PLANAR3R_URDF,
        "panda" => PANDA_URDF,
        "ur5" => UR5_URDF,
        _ => {
            return Err(Error::UnknownName {
                kind: "built-in model",
                name: name.to_string(),
                known: NAMES.iter().map(|n| format!("builtin:{n}")).collect(),
            });
        }
    })
}

/// The description of a built-in model, to change before building (with the notes the URDF
/// reader left, e.g. on elements it ignored).
///
/// # Errors
///
/// [`Error::UnknownName`] for an unknown name; a parse error cannot happen for the shipped
/// files (the tests load them all).
///
/// # Examples
///
/// ```
/// let loaded = nullspace::builtin::description("planar3r").unwrap();
/// let model = loaded.build().unwrap();
/// assert_eq!(model.nq(), 3);
/// ```
pub fn description(name: &str) -> Result<LoadedDescription> {
    let text = text(name)?;
    let source = format!("builtin:{name}");
    if text.trim_start().starts_with('<') {
        io::urdf::parse(text, &source)
    } else {
        io::toml::parse(text, &source).map(|description| LoadedDescription {
            description,
            notes: Vec::new(),
        })
    }
}

/// A built-in model with its default settings.
///
/// # Errors
///
/// [`Error::UnknownName`] for an unknown name.
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::load("rp-line").unwrap();
/// assert_eq!(model.nq(), 2);
/// ```
pub fn load(name: &str) -> Result<Model> {
    description(name)?.build()
}
