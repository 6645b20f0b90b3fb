//! Our native model format, TOML, version 1 (`docs/model-format.md`). The schema is
//! [`ModelDescription`]; unknown keys are errors, so a typo never passes silently.
//!
//! # Examples
//!
//! ```
//! let text = r#"
//! format = "nullspace-model"
//! version = 1
//! name = "two-link"
//! [parameters]
//! l = 0.5
//! [[planar.links]]
//! joint = "revolute"
//! length = "l"
//! [[planar.links]]
//! joint = "revolute"
//! length = "2*l"
//! "#;
//! let model = nullspace::io::toml::parse(text, "two-link.toml").unwrap().build().unwrap();
//! assert_eq!((model.nq(), model.parameters()["l"]), (2, 0.5));
//! ```

use crate::error::Location;
use crate::model::{Model, ModelDescription};
use crate::{Error, Result};

/// Parses a model file. `source` names it in error messages.
///
/// # Errors
///
/// [`Error::Parse`] with the line and column for a syntax error or a key the schema does not
/// know.
///
/// # Examples
///
/// ```
/// let err = nullspace::io::toml::parse("format = \"nullspace-model\"\nversion = 1\nnmae = \"x\"\n", "typo.toml").unwrap_err();
/// assert!(err.to_string().starts_with("typo.toml:3"), "{err}");
/// ```
pub fn parse(text: &str, source: &str) -> Result<ModelDescription> {
    let mut d: ModelDescription = from_str(text, source)?;
    d.source = source.to_string();
    Ok(d)
}

/// Writes a description as TOML.
///
/// # Errors
///
/// [`Error::Unsupported`] when the description cannot be written (not expected for a
/// description that was read or built with the API).
///
/// # Examples
///
/// ```
/// let d = nullspace::model::planar::planar_chain("RP", &[1.0, 0.0]).unwrap();
/// let text = nullspace::io::toml::to_string(&d).unwrap();
/// let back = nullspace::io::toml::parse(&text, "rp.toml").unwrap();
/// assert_eq!(back.planar, d.planar); // the same description (its `source` is now "rp.toml")
/// ```
pub fn to_string(description: &ModelDescription) -> Result<String> {
    ::toml::to_string(description).map_err(|e| Error::Unsupported {
        what: "model".into(),
        message: format!("cannot be written as TOML: {e}"),
    })
}

/// Writes a model as TOML: its description with every override applied, so that reading it
/// back builds the same model.
///
/// # Errors
///
/// As [`to_string`].
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::description("rp-line").unwrap().description.lock("joint2", 1.0).build().unwrap();
/// let text = nullspace::io::toml::model_to_string(&model).unwrap();
/// let again = nullspace::io::toml::parse(&text, "locked.toml").unwrap().build().unwrap();
/// assert_eq!(again.nq(), 1); // the lock was kept
/// ```
pub fn model_to_string(model: &Model) -> Result<String> {
    to_string(model.description())
}

/// Deserializes TOML into `T`; a syntax or schema error names the source, line and column.
pub(crate) fn from_str<T: serde::de::DeserializeOwned>(text: &str, source: &str) -> Result<T> {
    ::toml::from_str(text).map_err(|e| {
        let (line, column) = match e.span() {
            Some(span) => {
                let (l, c) = line_col(text, span.start);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        let message = match e.span() {
            Some(span) if e.message().starts_with("unknown field") => {
                format!("{}: {}", table_at(text, span.start), e.message())
            }
            _ => e.message().to_string(),
        };
        Error::Parse {
            location: Location {
                source: source.to_string(),
                line,
                column,
            },
            message,
        }
    })
}

/// The table a byte offset of TOML text is in, as its header (`[clik]`, `[[tasks]]`), or
/// "top level".
fn table_at(text: &str, offset: usize) -> String {
    let is_header = |l: &str| {
        let name = l.trim_start_matches('[');
        let name = name.split(']').next().unwrap_or("");
        l.starts_with('[')
            && !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_alphanumeric() || "_-.\" ".contains(c))
    };
    text.get(..offset.min(text.len()))
        .unwrap_or("")
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| is_header(l))
        .map(|l| {
            let end = l.rfind(']').map_or(l.len(), |i| i + 1);
            format!("in {}", l.get(..end).unwrap_or(l))
        })
        .unwrap_or_else(|| "at the top level".to_string())
}

/// 1-based line and column of a byte offset.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rsplit('\n')
        .next()
        .map(|s| s.chars().count())
        .unwrap_or(0)
        + 1;
    (line, column)
}
