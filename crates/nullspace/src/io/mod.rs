//! Reading and writing models: URDF ([`urdf`]), our TOML format ([`toml`]), and the
//! models built into the library ([`crate::builtin`]).

pub mod scenario;
pub mod toml;
pub mod urdf;

use crate::model::{Model, ModelDescription};
use crate::{Error, Result};

/// A description read from a file, with the notes the reader made (ignored elements, …).
#[derive(Debug, Clone)]
pub struct LoadedDescription {
    /// The description; change parameters, locks, gravity or coordinates before building.
    pub description: ModelDescription,
    /// What the reader wants the user to know.
    pub notes: Vec<String>,
}

impl LoadedDescription {
    /// Builds the model and attaches the reader's notes to it.
    pub fn build(&self) -> Result<Model> {
        let mut model = self.description.build()?;
        let mut notes = self.notes.clone();
        notes.append(&mut model.notes);
        model.notes = notes;
        Ok(model)
    }
}

/// Reads a model description from `spec`: `builtin:NAME`, a `.urdf` file or a `.toml` file
/// (other extensions: by content, `<` first means URDF).
pub fn load_description(spec: &str) -> Result<LoadedDescription> {
    if let Some(name) = spec.strip_prefix("builtin:") {
        return crate::builtin::description(name);
    }
    let text = std::fs::read_to_string(spec).map_err(|source| Error::Io {
        path: spec.to_string(),
        source,
    })?;
    let lower = spec.to_ascii_lowercase();
    let is_urdf = lower.ends_with(".urdf")
        || lower.ends_with(".xml")
        || (!lower.ends_with(".toml") && text.trim_start().starts_with('<'));
    if is_urdf {
        urdf::parse(&text, spec)
    } else {
        toml::parse(&text, spec).map(|description| LoadedDescription {
            description,
            notes: Vec::new(),
        })
    }
}

/// Reads and builds a model from `spec` (see [`load_description`]).
pub fn load_model(spec: &str) -> Result<Model> {
    load_description(spec)?.build()
}
