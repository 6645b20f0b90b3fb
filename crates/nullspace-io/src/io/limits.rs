//! `--limits FILE|SPEC`: the TOML table form of joint-limit overrides
//! ([`crate::model::limits::LimitsTable`]) read from text or a file; the inline spec form is
//! parsed by [`LimitOverrides::parse_spec`] in the core.

use crate::model::limits::{LimitOverrides, LimitsTable};
use crate::{Error, Result};

/// Parses the table form from TOML text (`source` names it in errors).
///
/// # Errors
///
/// [`Error::Parse`] for malformed text or unknown keys; the errors of
/// [`LimitsTable::overrides`].
///
/// ```
/// let o = nullspace::io::limits::parse_toml("acceleration = { j1 = 5, \"*\" = 10 }", "l.toml").unwrap();
/// assert_eq!(o.items[0].joint, "*"); // the value for every joint first
/// assert!(nullspace::io::limits::parse_toml("jerk = 3", "l.toml").is_err());
/// ```
pub fn parse_toml(text: &str, source: &str) -> Result<LimitOverrides> {
    let table: LimitsTable = crate::io::toml::from_str(text, source)?;
    table.overrides()
}

/// `--limits FILE|SPEC`: a file that exists (or a name ending in `.toml`) is read as the
/// table form, anything else parsed as a spec.
///
/// # Errors
///
/// A file that cannot be read, and the errors of the two parsers.
///
/// ```
/// assert_eq!(nullspace::io::limits::load("*.acc=10").unwrap().items.len(), 1);
/// assert!(nullspace::io::limits::load("no/such/limits.toml").is_err());
/// ```
pub fn load(arg: &str) -> Result<LimitOverrides> {
    let path = std::path::Path::new(arg);
    if path.is_file() || arg.ends_with(".toml") {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: format!("limits file '{arg}'"),
            source: std::io::Error::new(e.kind(), format!("cannot be read ({e})")),
        })?;
        parse_toml(&text, arg)
    } else {
        LimitOverrides::parse_spec(arg)
    }
}
