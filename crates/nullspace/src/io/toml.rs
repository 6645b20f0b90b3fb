//! Our native model format, TOML, version 1 (`docs/model-format.md`). The schema is
//! [`ModelDescription`]; unknown keys are errors, so a typo never passes silently.

use crate::error::Location;
use crate::model::{Model, ModelDescription};
use crate::{Error, Result};

/// Parses a model file. `source` names it in error messages.
pub fn parse(text: &str, source: &str) -> Result<ModelDescription> {
    let mut d: ModelDescription = from_str(text, source)?;
    d.source = source.to_string();
    Ok(d)
}

/// Writes a description as TOML.
pub fn to_string(description: &ModelDescription) -> Result<String> {
    ::toml::to_string(description).map_err(|e| Error::InvalidArgument {
        what: "model".into(),
        message: format!("cannot be written as TOML: {e}"),
    })
}

/// Writes a model as TOML: its description with every override applied, so that reading it
/// back builds the same model.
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
        Error::Parse {
            location: Location {
                source: source.to_string(),
                line,
                column,
            },
            message: e.message().to_string(),
        }
    })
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
