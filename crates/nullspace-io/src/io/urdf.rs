//! A lean URDF reader (roxmltree): links with their `<inertial>`, joints with `<origin>`,
//! `<axis>`, `<limit>`, `<mimic>` and `<dynamics>`.
//!
//! Joint types: `revolute`, `continuous`, `prismatic`, `fixed` and `floating` (a free-flyer,
//! [`crate::model::JointModel::FreeFlyer`]; its `<axis>` and `<limit>` are ignored with a
//! note, as urdfdom does), `planar` ([`crate::model::JointModel::Planar`]: the child moves in
//! the plane normal to the joint's `<axis>`, which must be +z, the default here as in
//! Pinocchio; another axis is refused with a hint to turn the `<origin rpy>` instead; its
//! `<limit>` is ignored with a note). Mimic joints follow their leader
//! (θ = multiplier · θ_leader + offset) and are not in q.
//!
//! **Shapes, for viewers only**: each link's `<visual>` and `<collision>` (`<origin>`,
//! `<box size>`, `<cylinder radius length>`, `<sphere radius>`, `<mesh filename scale>`, and
//! the colour of its `<material>` or of a robot-level `<material>` of that name) go to
//! [`LinkDescription::visuals`] and [`LinkDescription::collisions`]. Mesh files are not read
//! here (see [`crate::io::mesh`]); a malformed shape is left out with a note, never an
//! error, since no computation depends on it.
//!
//! **Ignored** (listed in the model's notes when present): `<transmission>`, `<gazebo>`,
//! `<calibration>`, `<safety_controller>`, and any other element not named above.
//!
//! Conventions: a link without `<inertial>` is massless; on a `revolute` or `prismatic`
//! joint a `<limit>` without `lower` or `upper` reads the missing bound as 0, as urdfdom
//! and Pinocchio do (listed in the notes); a joint without `<limit>` and a `continuous`
//! joint are unlimited; absent velocity and effort limits are infinite.
//!
//! A xacro file (elements in the xacro namespace, `${…}` or `$(…)` substitutions) is
//! refused with "this is a xacro file: run xacro first".
//!
//! # Examples
//!
//! ```
//! let urdf = r#"<robot name="slider">
//!   <link name="base"/>
//!   <link name="cart"><inertial><mass value="2"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
//!     <visual><geometry><box size="1 1 1"/></geometry></visual></link>
//!   <joint name="rail" type="prismatic"><parent link="base"/><child link="cart"/><axis xyz="1 0 0"/>
//!     <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
//! </robot>"#;
//! let model = nullspace::io::urdf::parse(urdf, "slider.urdf").unwrap().build().unwrap();
//! let rail = &model.joints()[0];
//! assert_eq!((rail.kind, rail.limits.upper, rail.limits.effort), (nullspace::model::JointKind::Prismatic, 1.0, 10.0));
//! ```

use super::LoadedDescription;
use crate::error::Location;
use crate::model::description::*;
use crate::model::visual::{Geometry, Visual};
use crate::{Error, Result};
use std::collections::BTreeSet;

struct Reader<'a> {
    doc: &'a roxmltree::Document<'a>,
    source: &'a str,
}

impl<'a> Reader<'a> {
    fn line(&self, node: roxmltree::Node) -> usize {
        self.doc.text_pos_at(node.range().start).row as usize
    }

    fn error(&self, node: roxmltree::Node, message: String) -> Error {
        let pos = self.doc.text_pos_at(node.range().start);
        Error::Parse {
            location: Location {
                source: self.source.to_string(),
                line: Some(pos.row as usize),
                column: Some(pos.col as usize),
            },
            message,
        }
    }

    fn numbers<const N: usize>(
        &self,
        node: roxmltree::Node,
        attr: &str,
        what: &str,
    ) -> Result<Option<[f64; N]>> {
        let Some(text) = node.attribute(attr) else {
            return Ok(None);
        };
        let parts: Vec<&str> = text.split_whitespace().collect();
        let bad = || {
            self.error(
                node,
                format!("{what}: {attr}=\"{text}\" is not {N} number(s)"),
            )
        };
        if parts.len() != N {
            return Err(bad());
        }
        let mut out = [0.0; N];
        for (o, p) in out.iter_mut().zip(parts) {
            *o = p.parse::<f64>().map_err(|_| bad())?;
            if !o.is_finite() {
                return Err(self.error(node, format!("{what}: {attr}=\"{text}\" is not finite")));
            }
        }
        Ok(Some(out))
    }

    fn number(&self, node: roxmltree::Node, attr: &str, what: &str) -> Result<Option<f64>> {
        Ok(self.numbers::<1>(node, attr, what)?.map(|[x]| x))
    }

    fn name(&self, node: roxmltree::Node, what: &str) -> Result<String> {
        match node.attribute("name") {
            Some(n) if !n.is_empty() => Ok(n.to_string()),
            _ => Err(self.error(node, format!("<{what}> without a name"))),
        }
    }
}

fn child<'a, 'input>(
    node: roxmltree::Node<'a, 'input>,
    tag: &str,
) -> Option<roxmltree::Node<'a, 'input>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

/// Parses URDF text. `source` names it in error messages.
///
/// # Errors
///
/// [`Error::Parse`] with the line for malformed XML, a missing attribute, a bad number or a
/// planar joint whose axis is not +z.
///
/// # Examples
///
/// ```
/// let ok = nullspace::io::urdf::parse(nullspace::builtin::text("ur5").unwrap(), "ur5.urdf").unwrap();
/// assert_eq!(ok.description.name, "ur5");
/// let planar = r#"<robot name="r"><link name="a"/><link name="b"/>
///   <joint name="j" type="planar"><parent link="a"/><child link="b"/></joint></robot>"#;
/// let model = nullspace::io::urdf::parse(planar, "r.urdf").unwrap().build().unwrap();
/// assert_eq!((model.nq(), model.nv()), (4, 3));
/// let tilted = planar.replace("</joint>", r#"<axis xyz="1 0 0"/></joint>"#);
/// assert!(nullspace::io::urdf::parse(&tilted, "r.urdf").is_err());
/// let floating = planar.replace("planar", "floating");
/// let model = nullspace::io::urdf::parse(&floating, "r.urdf").unwrap().build().unwrap();
/// assert_eq!((model.nq(), model.nv()), (7, 6));
/// ```
pub fn parse(text: &str, source: &str) -> Result<LoadedDescription> {
    let xacro_hint =
        source.to_ascii_lowercase().ends_with(".xacro") || text.contains("xmlns:xacro");
    parse_urdf(text, source).map_err(|e| match e {
        Error::Parse { location, message }
            if (xacro_hint || message.contains("xacro")) && !message.starts_with(XACRO) =>
        {
            Error::Parse {
                location,
                message: format!("{XACRO} ({message})"),
            }
        }
        e => e,
    })
}

const XACRO: &str = "this is a xacro file: run xacro first (xacro robot.urdf.xacro > robot.urdf)";

/// The first xacro construct of the document: an element in the xacro namespace, or an
/// attribute with a `${…}` or `$(…)` substitution.
fn xacro_node<'a, 'input>(
    doc: &'a roxmltree::Document<'input>,
) -> Option<(roxmltree::Node<'a, 'input>, String)> {
    doc.descendants().filter(|n| n.is_element()).find_map(|n| {
        if n.tag_name()
            .namespace()
            .is_some_and(|ns| ns.contains("xacro"))
        {
            return Some((n, format!("<xacro:{}>", n.tag_name().name())));
        }
        n.attributes()
            .find(|a| a.value().contains("${") || a.value().contains("$("))
            .map(|a| (n, format!("{}=\"{}\"", a.name(), a.value())))
    })
}

fn parse_urdf(text: &str, source: &str) -> Result<LoadedDescription> {
    let opts = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    let doc = roxmltree::Document::parse_with_options(text, opts).map_err(|e| {
        let pos = e.pos();
        Error::Parse {
            location: Location {
                source: source.to_string(),
                line: Some(pos.row as usize),
                column: Some(pos.col as usize),
            },
            message: format!("malformed XML: {e}"),
        }
    })?;
    let r = Reader { doc: &doc, source };
    if let Some((node, what)) = xacro_node(&doc) {
        return Err(r.error(node, format!("{XACRO}: {what}")));
    }
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(r.error(
            robot,
            format!(
                "the root element is <{}>, expected <robot>",
                robot.tag_name().name()
            ),
        ));
    }
    // before anything that reads line numbers (each a scan from the start of the text)
    fn elements<'a, 'i>(
        robot: roxmltree::Node<'a, 'i>,
        tag: &'static str,
    ) -> impl Iterator<Item = roxmltree::Node<'a, 'i>> {
        robot
            .children()
            .filter(move |n| n.is_element() && n.tag_name().name() == tag)
    }
    for tag in ["link", "joint"] {
        if let Some(extra) = elements(robot, tag).nth(crate::model::MAX_LINKS) {
            return Err(r.error(
                extra,
                format!(
                    "{} <{tag}> elements, more than the {} a model may have (nullspace::model::MAX_LINKS)",
                    elements(robot, tag).count(),
                    crate::model::MAX_LINKS
                ),
            ));
        }
    }
    let mut d = ModelDescription::new(robot.attribute("name").unwrap_or("robot"));
    d.source = source.to_string();
    let mut ignored: BTreeSet<String> = BTreeSet::new();
    let mut notes = Vec::new();
    let mut shapes = Shapes {
        materials: materials(robot),
        notes: Vec::new(),
    };
    for node in robot.children().filter(|n| n.is_element()) {
        match node.tag_name().name() {
            "link" => d
                .links
                .push(parse_link(&r, node, &mut ignored, &mut shapes)?),
            "joint" => d
                .joints
                .push(parse_joint(&r, node, &mut ignored, &mut notes)?),
            "material" => {}
            other => {
                ignored.insert(format!("<{other}>"));
            }
        }
    }
    let (nv, nc) = d.links.iter().fold((0, 0), |(v, c), l| {
        (v + l.visuals.len(), c + l.collisions.len())
    });
    if nv + nc > 0 {
        notes.push(format!(
            "read {nv} <visual> and {nc} <collision> shapes, for the report's 3-D view only"
        ));
    }
    notes.append(&mut shapes.notes);
    if !ignored.is_empty() {
        notes.insert(
            0,
            format!(
                "ignored URDF elements: {}",
                ignored.into_iter().collect::<Vec<_>>().join(", ")
            ),
        );
    }
    Ok(LoadedDescription {
        description: d,
        notes,
    })
}

/// What the shape reader needs across links: the robot-level material colours, and the
/// notes on shapes left out.
struct Shapes {
    materials: std::collections::BTreeMap<String, [f64; 4]>,
    notes: Vec<String>,
}

/// The colour of a `<material>`: its `<color rgba>` (four numbers in [0, 1]).
fn material_color(node: roxmltree::Node) -> Option<[f64; 4]> {
    let text = child(node, "color")?.attribute("rgba")?;
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|p| p.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()?;
    match v.as_slice() {
        [r, g, b, a] => Some([*r, *g, *b, *a].map(|x| x.clamp(0.0, 1.0))),
        _ => None,
    }
}

/// The robot-level `<material name>` colours.
fn materials(robot: roxmltree::Node) -> std::collections::BTreeMap<String, [f64; 4]> {
    robot
        .children()
        .filter(|n| n.is_element() && n.tag_name().name() == "material")
        .filter_map(|m| Some((m.attribute("name")?.to_string(), material_color(m)?)))
        .collect()
}

/// One `<visual>` or `<collision>`: its origin, geometry and colour.
fn parse_shape(r: &Reader, node: roxmltree::Node, shapes: &Shapes, what: &str) -> Result<Visual> {
    let g = child(node, "geometry")
        .ok_or_else(|| r.error(node, format!("{what} has no <geometry>")))?;
    let shape = g
        .children()
        .find(|c| c.is_element())
        .ok_or_else(|| r.error(g, format!("{what}: empty <geometry>")))?;
    let positive = |x: f64, attr: &str| -> Result<f64> {
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(r.error(shape, format!("{what}: {attr} = {x} is negative")))
        }
    };
    let need = |attr: &str| -> Result<f64> {
        let x = r.number(shape, attr, what)?.ok_or_else(|| {
            r.error(
                shape,
                format!("{what}: <{}> has no {attr}", shape.tag_name().name()),
            )
        })?;
        positive(x, attr)
    };
    let geometry = match shape.tag_name().name() {
        "box" => {
            let size = r
                .numbers::<3>(shape, "size", what)?
                .ok_or_else(|| r.error(shape, format!("{what}: <box> has no size")))?;
            for x in size {
                positive(x, "size")?;
            }
            Geometry::Box { size }
        }
        "cylinder" => Geometry::Cylinder {
            radius: need("radius")?,
            length: need("length")?,
        },
        "sphere" => Geometry::Sphere {
            radius: need("radius")?,
        },
        "mesh" => Geometry::Mesh {
            filename: shape
                .attribute("filename")
                .filter(|f| !f.is_empty())
                .ok_or_else(|| r.error(shape, format!("{what}: <mesh> has no filename")))?
                .to_string(),
            scale: r.numbers::<3>(shape, "scale", what)?.unwrap_or([1.0; 3]),
        },
        other => return Err(r.error(shape, format!("{what}: unknown geometry <{other}>"))),
    };
    let mut v = Visual::new(geometry);
    if let Some(o) = child(node, "origin") {
        v.xyz = r.numbers::<3>(o, "xyz", what)?.unwrap_or([0.0; 3]);
        v.rpy = r.numbers::<3>(o, "rpy", what)?.unwrap_or([0.0; 3]);
    }
    v.color = child(node, "material").and_then(|m| {
        material_color(m).or_else(|| shapes.materials.get(m.attribute("name")?).copied())
    });
    Ok(v)
}

fn parse_link(
    r: &Reader,
    node: roxmltree::Node,
    ignored: &mut BTreeSet<String>,
    shapes: &mut Shapes,
) -> Result<LinkDescription> {
    let name = r.name(node, "link")?;
    let mut link = LinkDescription::new(&name);
    link.line = Some(r.line(node));
    for c in node.children().filter(|n| n.is_element()) {
        match c.tag_name().name() {
            "inertial" => {
                let what = format!("link '{name}' <inertial>");
                if let Some(o) = child(c, "origin") {
                    link.com = r.numbers::<3>(o, "xyz", &what)?.map(vec3);
                    link.inertia_rpy = r.numbers::<3>(o, "rpy", &what)?.map(vec3);
                }
                let mass =
                    child(c, "mass").ok_or_else(|| r.error(c, format!("{what} has no <mass>")))?;
                let m = r
                    .number(mass, "value", &what)?
                    .ok_or_else(|| r.error(mass, format!("{what}: <mass> has no value")))?;
                link.mass = Some(m.into());
                if let Some(i) = child(c, "inertia") {
                    let mut six = [0.0; 6];
                    for (k, attr) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
                        .iter()
                        .enumerate()
                    {
                        six[k] = r.number(i, attr, &what)?.unwrap_or(0.0);
                    }
                    link.inertia = Some(six.map(Scalar::Number));
                }
            }
            tag @ ("visual" | "collision") => {
                let what = format!("link '{name}' <{tag}>");
                match parse_shape(r, c, shapes, &what) {
                    Ok(v) if tag == "visual" => link.visuals.push(v),
                    Ok(v) => link.collisions.push(v),
                    Err(e) => shapes.notes.push(format!("{e}: left out of the 3-D view")),
                }
            }
            other => {
                ignored.insert(format!("<{other}>"));
            }
        }
    }
    Ok(link)
}

fn parse_joint(
    r: &Reader,
    node: roxmltree::Node,
    ignored: &mut BTreeSet<String>,
    notes: &mut Vec<String>,
) -> Result<JointDescription> {
    let name = r.name(node, "joint")?;
    let what = format!("joint '{name}'");
    let kind = match node.attribute("type") {
        Some("revolute") => JointType::Revolute,
        Some("continuous") => JointType::Continuous,
        Some("prismatic") => JointType::Prismatic,
        Some("fixed") => JointType::Fixed,
        Some("floating") => JointType::Floating,
        Some("planar") => JointType::Planar,
        Some(t) => return Err(r.error(node, format!("{what}: unknown joint type \"{t}\""))),
        None => return Err(r.error(node, format!("{what} has no type"))),
    };
    let link_of = |tag: &str| -> Result<String> {
        let c = child(node, tag).ok_or_else(|| r.error(node, format!("{what} has no <{tag}>")))?;
        c.attribute("link")
            .map(str::to_string)
            .ok_or_else(|| r.error(c, format!("{what}: <{tag}> has no link attribute")))
    };
    let mut j = JointDescription::new(&name, kind, link_of("parent")?, link_of("child")?);
    j.line = Some(r.line(node));
    for c in node.children().filter(|n| n.is_element()) {
        match c.tag_name().name() {
            "parent" | "child" => {}
            "origin" => {
                j.xyz = r.numbers::<3>(c, "xyz", &what)?.map(vec3);
                j.rpy = r.numbers::<3>(c, "rpy", &what)?.map(vec3);
            }
            "axis" => {
                let a = r.numbers::<3>(c, "xyz", &what)?.unwrap_or([1.0, 0.0, 0.0]);
                if kind != JointType::Fixed
                    && (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt() < 1e-12
                {
                    return Err(r.error(c, format!("{what}: zero-length axis")));
                }
                let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                if kind == JointType::Planar && (a[0].abs() + a[1].abs() > 1e-9 * n || a[2] < 0.0) {
                    return Err(r.error(c, format!("{what}: a planar joint moves in the plane normal to its axis, and only the axis +z is supported (got [{} {} {}]); turn the joint frame with <origin rpy> so that the plane's normal is its z axis", a[0], a[1], a[2])));
                }
                j.axis = Some(vec3(a));
            }
            "limit" => {
                let num = |attr: &str| -> Result<Option<Scalar>> {
                    Ok(r.number(c, attr, &what)?.map(Scalar::Number))
                };
                let mut l = LimitsDescription {
                    lower: num("lower")?,
                    upper: num("upper")?,
                    velocity: num("velocity")?,
                    effort: num("effort")?,
                    acceleration: None,
                };
                if kind == JointType::Continuous {
                    l.lower = None;
                    l.upper = None;
                } else if kind != JointType::Fixed && (l.lower.is_none() || l.upper.is_none()) {
                    // urdfdom (and so Pinocchio) reads an absent lower/upper as 0
                    let missing: Vec<&str> = [("lower", &l.lower), ("upper", &l.upper)]
                        .iter()
                        .filter(|(_, v)| v.is_none())
                        .map(|(n, _)| *n)
                        .collect();
                    l.lower.get_or_insert(Scalar::Number(0.0));
                    l.upper.get_or_insert(Scalar::Number(0.0));
                    notes.push(format!(
                        "joint '{name}' (line {}): <limit> has no {}: read as 0, as urdfdom and Pinocchio do (position limits [{}, {}])",
                        r.line(c),
                        missing.join(" and "),
                        r.number(c, "lower", &what)?.unwrap_or(0.0),
                        r.number(c, "upper", &what)?.unwrap_or(0.0),
                    ));
                }
                j.limits = Some(l);
            }
            "mimic" => {
                let leader = c
                    .attribute("joint")
                    .ok_or_else(|| r.error(c, format!("{what}: <mimic> has no joint attribute")))?;
                j.mimic = Some(MimicDescription {
                    joint: leader.to_string(),
                    multiplier: r.number(c, "multiplier", &what)?,
                    offset: r.number(c, "offset", &what)?,
                });
            }
            "dynamics" => {
                j.damping = r.number(c, "damping", &what)?.map(Scalar::Number);
                j.friction = r.number(c, "friction", &what)?.map(Scalar::Number);
            }
            other => {
                ignored.insert(format!("<{other}>"));
            }
        }
    }
    if kind == JointType::Floating && (j.axis.is_some() || j.limits.is_some()) {
        // urdfdom and Pinocchio ignore them on a floating joint
        notes.push(format!(
            "{what}: <axis> and <limit> of a floating joint are ignored"
        ));
        j.axis = None;
        j.limits = None;
    }
    if kind == JointType::Planar {
        if j.limits.is_some() {
            notes.push(format!("{what}: <limit> of a planar joint is ignored"));
        }
        j.axis = None; // +z, checked above
        j.limits = None;
    }
    Ok(j)
}
