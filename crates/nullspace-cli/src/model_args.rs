//! The options every command that takes a MODEL accepts, and loading the model with them.

use anyhow::{Context, anyhow};
use nullspace::Model;
use nullspace::model::description::{CoordinatesDescription, InertiaPolicy};

/// MODEL and the overrides that apply to it.
#[derive(clap::Args, Debug, Clone)]
pub struct ModelArgs {
    /// A URDF file, a nullspace TOML file, or builtin:NAME (planar3r-absolute, rp-line,
    /// planar3r, panda, ur5).
    #[arg(value_name = "MODEL")]
    pub model: String,
    /// Set a model parameter (see `nullspace info`). Repeat for several.
    #[arg(long, value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub param: Vec<String>,
    #[command(flatten)]
    pub options: ModelOptionArgs,
    /// The root joint: fixed (the root link is the world, the default) or free-flyer (a
    /// floating joint from the world to the root link, first in q: x, y, z, qx, qy, qz, qw;
    /// first in v: the base twist in the base frame, linear first; Pinocchio's
    /// buildModelFromUrdf(path, JointModelFreeFlyer())) or planar (a mobile base: x, y in
    /// the world's xy-plane and θ about z, first in q: x, y, cos θ, sin θ; first in v: vx, vy,
    /// ω in the base frame; JointModelPlanar()).
    #[arg(long, value_name = "fixed|free-flyer|planar")]
    pub root: Option<String>,
}

/// The model options shared by the commands that take a MODEL and those that take a
/// SCENARIO (where each replaces or adds to the scenario's `model_options`).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct ModelOptionArgs {
    /// Gravity in the world frame, m/s² (default 0,0,-9.81, or a scenario's
    /// model_options.gravity).
    #[arg(long, value_name = "GX,GY,GZ", allow_hyphen_values = true)]
    pub gravity: Option<String>,
    /// Freeze a joint at a value (rad or m) so that it leaves q; NAME alone locks at 0.
    /// Repeat, or separate with commas (added to a scenario's model_options.lock). A
    /// multi-DoF joint takes its whole configuration, `base=x,y,z,qx,qy,qz,qw` (NAME alone:
    /// its neutral configuration).
    #[arg(long, value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub lock: Vec<String>,
    /// Generalized coordinates: joint (the joints' own angles) or absolute (absolute link
    /// angles; chains with parallel revolute axes).
    #[arg(long, value_name = "joint|absolute")]
    pub coordinates: Option<String>,
    /// Refuse a model with a non-physical inertia (by default it is kept as given, as
    /// Pinocchio does, and `info` lists a warning).
    #[arg(long, conflicts_with = "fix_inertias")]
    pub strict: bool,
    /// Replace each non-physical inertia by the nearest physical one (same mass and COM).
    #[arg(long)]
    pub fix_inertias: bool,
    /// Override joint limits: a spec `JOINT.FIELD=VALUE,…` (FIELD pos=LO:HI, vel, acc; JOINT
    /// a name or * for all), e.g. 'panda_joint1.pos=-1:1,*.acc=10', or a TOML file
    /// (`acceleration = 10`, `velocity = { j1 = 2 }`, `position = { j1 = [-1, 1] }`).
    /// Repeat for several; applied after a scenario's [limits].
    #[arg(long, value_name = "FILE|SPEC", allow_hyphen_values = true)]
    pub limits: Vec<String>,
}

/// Parses every `--limits` argument, in order.
pub fn parse_limits(
    items: &[String],
) -> anyhow::Result<Vec<nullspace::model::limits::LimitOverride>> {
    let mut out = Vec::new();
    for item in items {
        let o = nullspace::io::limits::load(item).context("--limits")?;
        out.extend(o.items);
    }
    Ok(out)
}

/// A number of the command line, or an expression of constants (`pi/4`).
fn parse_number(what: &str, text: &str) -> anyhow::Result<f64> {
    crate::scenario_args::parse_value(what, text, &Default::default())
}

fn name_value<'a>(option: &str, item: &'a str) -> anyhow::Result<(&'a str, &'a str)> {
    item.split_once('=')
        .ok_or_else(|| anyhow!("{option} '{item}': expected NAME=VALUE"))
}

/// Parses `--lock` items into a scenario's `model_options.lock` values: `NAME=VALUE`,
/// `NAME=V1,V2,…` (a multi-DoF joint's configuration) or `NAME` (0, or the neutral
/// configuration).
pub fn parse_locks(
    items: &[String],
) -> anyhow::Result<Vec<(String, nullspace::io::scenario::LockValue)>> {
    use nullspace::io::scenario::LockValue;
    Ok(parse_lock_configurations(items)?
        .into_iter()
        .map(|(name, values)| {
            let lock = match values.as_slice() {
                [] => LockValue::Neutral,
                [v] => LockValue::Value(*v),
                _ => LockValue::Configuration(values),
            };
            (name, lock)
        })
        .collect())
}

/// Parses `--lock` items with whole configurations: `NAME=V1,V2,…` (the numbers after `=`
/// up to the next name belong to NAME: `--lock base=0,0,1,0,0,0,1,j2=0.3`) or `NAME` alone
/// (no values: 0, or a multi-DoF joint's neutral configuration).
pub fn parse_lock_configurations(items: &[String]) -> anyhow::Result<Vec<(String, Vec<f64>)>> {
    let mut out: Vec<(String, Vec<f64>)> = Vec::new();
    for item in items.iter().flat_map(|l| l.split(',')) {
        let item = item.trim();
        if item.is_empty() {
            continue;
        }
        let value = |n: &str, v: &str| {
            crate::scenario_args::parse_value(&format!("--lock {n}"), v, &Default::default())
        };
        match item.split_once('=') {
            Some((n, v)) => out.push((n.trim().to_string(), vec![value(n.trim(), v)?])),
            None => match out.last_mut() {
                // a number after NAME=V continues NAME's configuration
                Some((n, vs)) if !vs.is_empty() && value(n, item).is_ok() => {
                    let v = value(n, item)?;
                    vs.push(v);
                }
                _ => out.push((item.to_string(), Vec::new())),
            },
        }
    }
    Ok(out)
}

/// Parses `--gravity GX,GY,GZ`.
pub fn parse_gravity(g: &str) -> anyhow::Result<[f64; 3]> {
    let parts: Vec<&str> = g.split(',').collect();
    if parts.len() != 3 {
        return Err(anyhow!("--gravity '{g}': expected three numbers GX,GY,GZ"));
    }
    let mut v = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        v[i] = parse_number("--gravity", p)?;
    }
    Ok(v)
}

impl ModelArgs {
    /// Loads the model and applies every override.
    pub fn load(&self) -> anyhow::Result<Model> {
        let mut loaded = nullspace::io::load_description(&self.model)
            .with_context(|| format!("model {}", self.model))?;
        let d = &mut loaded.description;
        for p in &self.param {
            let (name, value) = name_value("--param", p)?;
            d.set_parameter(
                name.trim(),
                parse_number(&format!("--param {name}"), value)?,
            )
            .context("--param")?;
        }
        let limits = nullspace::model::limits::LimitOverrides {
            items: parse_limits(&self.options.limits)?,
        };
        limits.apply(d).context("--limits")?;
        if let Some(g) = &self.options.gravity {
            *d = d.clone().gravity(parse_gravity(g)?);
        }
        d.inertia_policy = if self.options.strict {
            InertiaPolicy::Strict
        } else if self.options.fix_inertias {
            InertiaPolicy::Project
        } else {
            InertiaPolicy::Keep
        };
        match self.options.coordinates.as_deref() {
            None => {}
            Some("joint") => d.coordinates = Some(CoordinatesDescription::joint()),
            Some("absolute") => d.coordinates = Some(CoordinatesDescription::absolute()),
            Some(other) => {
                return Err(anyhow!(
                    "--coordinates '{other}': expected joint or absolute"
                ));
            }
        }
        if let (Some(kind @ ("free-flyer" | "planar")), Some(why)) =
            (self.root.as_deref(), d.root_joint_problem())
        {
            return Err(anyhow!("--root {kind}: {why}"));
        }
        match self.root.as_deref() {
            None | Some("fixed") => {}
            Some("free-flyer") => *d = d.clone().floating_root(),
            Some("planar") => *d = d.clone().planar_root(),
            Some(other) => {
                return Err(anyhow!(
                    "--root '{other}': expected fixed, free-flyer or planar"
                ));
            }
        }
        // after --root, so that the root joint can be locked too
        for (name, values) in parse_lock_configurations(&self.options.lock)? {
            *d = d.clone().lock_configuration(name, values);
        }
        crate::artifacts::runs::warn_locks(d);
        loaded
            .build()
            .with_context(|| format!("model {}", self.model))
    }

    /// A short name for reports: the file stem, or the built-in name.
    pub fn short_name(&self) -> String {
        if let Some(n) = self.model.strip_prefix("builtin:") {
            return n.to_string();
        }
        std::path::Path::new(&self.model)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| self.model.clone())
    }
}

/// Checks that a vector given on the command line has one value per generalized coordinate
/// (`--q`, `--q0`: nq) or per velocity (the others: nv, which differs on a model with a
/// spherical joint); the error names the option and the coordinates.
pub fn check_length(option: &str, values: &[f64], model: &nullspace::Model) -> anyhow::Result<()> {
    let is_q = option == "--q" || option == "--q0";
    if !is_q && model.nv() != model.nq() && values.len() != model.nv() {
        anyhow::bail!(
            "{option}: expected {} values (one per velocity: nv = {}, nq = {}), got {}",
            model.nv(),
            model.nv(),
            model.nq(),
            values.len()
        );
    }
    if (is_q || model.nv() == model.nq()) && values.len() != model.nq() {
        anyhow::bail!(
            "{option}: expected {} values (one per coordinate: {}), got {}",
            model.nq(),
            model.coordinate_names().join(", "),
            values.len()
        );
    }
    Ok(())
}
