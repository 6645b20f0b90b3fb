//! Reading and writing models: URDF ([`urdf`]), our TOML format ([`toml`]), the meshes a
//! viewer draws ([`mesh`]), and the
//! models built into the library ([`crate::builtin`]).
//!
//! # Examples
//!
//! ```
//! use nullspace::io;
//! let ur5 = io::load_model("builtin:ur5").unwrap();
//! // a model written as TOML reads back as the same model
//! let text = io::toml::model_to_string(&ur5).unwrap();
//! let again = io::toml::parse(&text, "ur5.toml").unwrap().build().unwrap();
//! assert_eq!((again.nq(), again.frames().len()), (ur5.nq(), ur5.frames().len()));
//! ```

pub mod derive_input;
pub mod limits;
pub mod mesh;
pub mod run;
pub mod scenario;
pub mod scenario_features;
pub mod scenario_hqp;
pub mod scenario_schema;
pub mod scenario_tables;
pub mod toml;
pub mod urdf;

use crate::model::{Model, ModelDescription};
use crate::{Error, Result};

/// A description read from a file, with the notes the reader made (ignored elements, …).
///
/// # Examples
///
/// ```
/// let urdf = r#"<robot name="slider">
///   <link name="base"/>
///   <link name="cart"><inertial><mass value="2"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
///     <visual><geometry><box size="1 1 1"/></geometry></visual></link>
///   <joint name="rail" type="prismatic"><parent link="base"/><child link="cart"/><axis xyz="1 0 0"/>
///     <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
/// </robot>"#;
/// let loaded = nullspace::io::urdf::parse(urdf, "slider.urdf").unwrap();
/// assert_eq!(loaded.description.joints.len(), 1);
/// assert!(loaded.notes.iter().any(|n| n.contains("visual")));
/// let model = loaded.build().unwrap();
/// assert_eq!((model.nq(), model.total_mass()), (1, 2.0));
/// ```
#[derive(Debug, Clone)]
pub struct LoadedDescription {
    /// The description; change parameters, locks, gravity or coordinates before building.
    pub description: ModelDescription,
    /// What the reader wants the user to know.
    pub notes: Vec<String>,
}

impl LoadedDescription {
    /// Builds the model and attaches the reader's notes to it (before those of the build).
    ///
    /// # Errors
    ///
    /// As [`ModelDescription::build`].
    ///
    /// ```
    /// let urdf = r#"<robot name="slider">
    ///   <link name="base"/>
    ///   <link name="cart"><inertial><mass value="2"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
    ///     <visual><geometry><box size="1 1 1"/></geometry></visual></link>
    ///   <joint name="rail" type="prismatic"><parent link="base"/><child link="cart"/><axis xyz="1 0 0"/>
    ///     <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
    /// </robot>"#;
    /// let model = nullspace::io::urdf::parse(urdf, "slider.urdf").unwrap().build().unwrap();
    /// assert!(!model.notes().is_empty());
    /// ```
    pub fn build(&self) -> Result<Model> {
        let mut model = self.description.build()?;
        let mut notes = self.notes.clone();
        notes.append(model.notes_mut());
        *model.notes_mut() = notes;
        Ok(model)
    }
}

/// Reads a model description from `spec`: `builtin:NAME`, a `.urdf` file or a `.toml` file
/// (other extensions: by content, `<` first means URDF).
///
/// # Errors
///
/// [`Error::Io`] for a file that cannot be read, [`Error::Parse`] for malformed text,
/// [`Error::UnknownName`] for an unknown built-in name.
///
/// # Examples
///
/// ```
/// let path = std::env::temp_dir().join(format!("nullspace-doc-{}.toml", std::process::id()));
/// std::fs::write(&path, nullspace::builtin::text("rp-line").unwrap()).unwrap();
/// let loaded = nullspace::io::load_description(path.to_str().unwrap()).unwrap();
/// assert_eq!(loaded.description.name, "rp-line");
/// std::fs::remove_file(&path).unwrap();
/// assert!(nullspace::io::load_description("no/such/file.urdf").is_err());
/// ```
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
///
/// # Errors
///
/// As [`load_description`] and [`ModelDescription::build`].
///
/// # Examples
///
/// ```
/// let panda = nullspace::io::load_model("builtin:panda").unwrap();
/// assert_eq!(panda.name(), "panda");
/// ```
pub fn load_model(spec: &str) -> Result<Model> {
    load_description(spec)?.build()
}
