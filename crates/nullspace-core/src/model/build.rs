//! Compiles a [`ModelDescription`] into a [`Model`]: evaluates parameter expressions,
//! checks the tree and the inertias, applies locks, merges fixed joints, orders bodies
//! depth-first, resolves mimic couplings and builds the coordinate map.

use super::description::*;
use super::*;
use crate::expr::{EvalError, Expr, excerpt};
use crate::spatial::transform::ZeroPattern;
use crate::spatial::{SpatialInertia, Transform, rotation_about_axis};
use std::collections::{BTreeMap, HashMap};

struct Ctx<'a> {
    params: &'a BTreeMap<String, f64>,
    source: &'a str,
}

fn element(kind: &str, name: &str, line: Option<usize>) -> String {
    match line {
        Some(l) => format!("{kind} '{name}' (line {l})"),
        None => format!("{kind} '{name}'"),
    }
}

impl Ctx<'_> {
    fn scalar(&self, s: &Scalar, element: &dyn Fn() -> String, field: &str) -> Result<f64> {
        let value = match s {
            Scalar::Number(x) => *x,
            Scalar::Expr(text) => {
                let e = Expr::parse(text).map_err(|err| Error::Parse {
                    location: crate::error::Location::source(self.source),
                    message: format!("{}: {field} = \"{}\": {err}", element(), excerpt(text)),
                })?;
                e.eval(self.params).map_err(|err| match err {
                    EvalError::UnknownName(n) => Error::invalid_model(
                        element(),
                        format!(
                            "{field} = \"{}\": unknown parameter '{n}' (parameters: {})",
                            excerpt(text),
                            if self.params.is_empty() {
                                "none".to_string()
                            } else {
                                self.params.keys().cloned().collect::<Vec<_>>().join(", ")
                            }
                        ),
                    ),
                    EvalError::NotFinite => Error::invalid_model(
                        element(),
                        format!("{field} = \"{}\" is not finite", excerpt(text)),
                    ),
                })?
            }
        };
        if !value.is_finite() {
            return Err(Error::invalid_model(
                element(),
                format!("{field} is not finite ({value})"),
            ));
        }
        Ok(value)
    }

    fn opt(
        &self,
        s: &Option<Scalar>,
        default: f64,
        element: &dyn Fn() -> String,
        field: &str,
    ) -> Result<f64> {
        match s {
            Some(s) => self.scalar(s, element, field),
            None => Ok(default),
        }
    }

    fn vec3(
        &self,
        v: &Option<Vec3>,
        element: &dyn Fn() -> String,
        field: &str,
    ) -> Result<[f64; 3]> {
        let mut out = [0.0; 3];
        if let Some(v) = v {
            for (i, s) in v.iter().enumerate() {
                out[i] = self.scalar(s, element, &format!("{field}[{i}]"))?;
            }
        }
        Ok(out)
    }
}

/// The links, read and checked: name → index, inertias, and what the inertia policy did.
struct Links<'a> {
    index: HashMap<&'a str, usize>,
    inertia: Vec<SpatialInertia>,
    /// (link, warning) for each non-physical inertia kept or projected.
    warnings: Vec<(usize, ModelWarning)>,
    /// (link, mass, six) of each projected inertia, in the link's inertia axes.
    projected: Vec<(usize, f64, [f64; 6])>,
}

/// Reads every link's name and inertia and applies the inertia policy; under
/// `InertiaPolicy::Strict` (and for a negative mass or a non-finite value under every
/// policy) the error names every link at fault.
fn read_links<'a>(
    ctx: &Ctx,
    policy: InertiaPolicy,
    link_descs: &'a [LinkDescription],
) -> Result<Links<'a>> {
    let mut out = Links {
        index: HashMap::new(),
        inertia: Vec::with_capacity(link_descs.len()),
        warnings: Vec::new(),
        projected: Vec::new(),
    };
    let mut refused = Vec::new();
    for (i, l) in link_descs.iter().enumerate() {
        let el = || element("link", &l.name, l.line);
        if l.name.is_empty() {
            return Err(Error::invalid_model(el(), "a link needs a name"));
        }
        if out.index.insert(l.name.as_str(), i).is_some() {
            return Err(Error::invalid_model(el(), "duplicate link name"));
        }
        let mass = ctx.opt(&l.mass, 0.0, &el, "mass")?;
        let com = ctx.vec3(&l.com, &el, "com")?;
        let rpy = ctx.vec3(&l.inertia_rpy, &el, "inertia_rpy")?;
        let mut six = [0.0; 6];
        if let Some(inertia) = &l.inertia {
            for (k, s) in inertia.iter().enumerate() {
                six[k] = ctx.scalar(s, &el, &format!("inertia[{k}]"))?;
            }
        }
        let frame = Transform::from_xyz_rpy(com, rpy);
        let given = SpatialInertia::from_urdf(mass, &frame, six);
        let Err(reason) = given.validate() else {
            out.inertia.push(given);
            continue;
        };
        // expressions and the readers refuse non-finite numbers before this point
        if given.mass < 0.0 || policy == InertiaPolicy::Strict {
            refused.push(Error::InvalidInertia {
                link: l.name.clone(),
                line: l.line,
                reason,
            });
            out.inertia.push(given);
            continue;
        }
        let (inertia, warning) = non_physical(policy, l, mass, six, &frame, reason);
        if policy == InertiaPolicy::Project {
            out.projected
                .push((i, inertia.mass, six_of(&inertia, &frame)));
        }
        out.warnings.push((i, warning));
        out.inertia.push(inertia);
    }
    refuse_inertias(refused)?;
    Ok(out)
}

struct ResolvedJoint {
    name: String,
    kind: JointType,
    parent: usize,
    child: usize,
    origin: Transform,
    axis: Vector3<f64>,
    limits: JointLimits,
    mimic: Option<(String, f64, f64)>,
    armature: f64,
    damping: f64,
    friction: f64,
    line: Option<usize>,
}

pub(super) fn build(desc: &ModelDescription) -> Result<Model> {
    let source = check_header(desc)?;
    let ctx = Ctx {
        params: &desc.parameters,
        source,
    };
    let mut notes = Vec::new();
    let (link_descs, joint_descs, frame_descs) = expand(desc)?;
    let links = read_links(&ctx, desc.inertia_policy, &link_descs)?;
    let Resolved {
        mut joints,
        names,
        parent_joint_of_link,
    } = resolve_joints(&ctx, &joint_descs, &links.index, link_descs.len())?;
    drop_bad_mimics(&mut joints, &names, &mut notes)?;
    // a locked joint becomes fixed at its value; mimic groups lock together
    apply_locks(desc, &mut joints, &names, &mut notes)?;
    let tree = topology(desc, &link_descs, &joints, &parent_joint_of_link)?;
    let bodies = merge_bodies(&tree, &link_descs, &links.inertia, &joints, &mut notes);
    let frames = place_frames(&ctx, &tree, &link_descs, &frame_descs, &links.index)?;
    let couplings = couplings(&tree, &joints, &names, &mut notes)?;
    if let Some(i) = tree.joints.iter().position(|j| !j.model.is_euclidean()) {
        refuse_coordinate_map(desc, &tree.joints, i)?;
    }
    let user = user_map(desc, &tree.joints, &couplings.independent)?;
    let coordinates = coordinates(&tree.joints, &couplings, user);
    let gravity = match &desc.gravity {
        Some(g) => {
            Vector3::from(ctx.vec3(&Some(g.clone()), &|| "gravity".to_string(), "gravity")?)
        }
        None => Vector3::new(0.0, 0.0, -9.81),
    };
    let parts = Parts {
        tree,
        bodies,
        frames,
        mimics: couplings.mimics,
        coordinates,
        gravity,
        notes,
    };
    Ok(finish(desc, source, links, parts))
}

/// What the passes made, for [`finish`].
struct Parts {
    tree: Tree,
    bodies: Vec<Body>,
    frames: Vec<Frame>,
    mimics: Vec<Option<(usize, f64, f64)>>,
    coordinates: Coordinates,
    gravity: Vector3<f64>,
    notes: Vec<String>,
}

/// The last pass: the model, its description (with projected inertias written back) and its
/// warnings.
fn finish(desc: &ModelDescription, source: &str, links: Links, parts: Parts) -> Model {
    let Parts {
        tree,
        bodies,
        frames,
        mimics,
        coordinates: c,
        gravity,
        notes,
    } = parts;
    let (projected, inertia_warnings, link_body) =
        (links.projected, links.warnings, &tree.link_body);
    let mut description = desc.clone();
    description.source = source.to_string();
    if desc.planar.is_none() {
        for (i, mass, six) in projected {
            if let Some(l) = description.links.get_mut(i) {
                l.mass = Some(Scalar::Number(mass));
                l.inertia = Some(six.map(Scalar::Number));
            }
        }
    }
    let mut warnings = Vec::with_capacity(inertia_warnings.len());
    for (l, mut w) in inertia_warnings {
        if link_body.get(l) == Some(&0) {
            w.message
                .push_str(" (the link is part of the fixed base: no effect on the dynamics)");
        }
        warnings.push(w);
    }
    let mut model = Model {
        name: desc.name.clone(),
        description,
        joints: tree.joints,
        bodies,
        frames,
        gravity,
        coordinates: c.map,
        parameters: desc.parameters.clone(),
        notes,
        warnings,
        mimics,
        nq: c.nq,
        nv: c.nv,
        nq_theta: c.nq_theta,
        nv_theta: c.nv_theta,
        first_non_euclidean: c.first_non_euclidean,
        unit_parts: Vec::new(),
    };
    model.unit_parts = Model::unit_parts_of(&model.joints);
    let massless = massless_warnings(&model);
    model.warnings.extend(massless);
    model
}

/// Pass 0: the format and version, the size limit and the parameters; the source name for
/// messages.
fn check_header(desc: &ModelDescription) -> Result<&str> {
    let source = if desc.source.is_empty() {
        desc.name.as_str()
    } else {
        desc.source.as_str()
    };
    if desc.format != FORMAT {
        return Err(Error::Parse {
            location: crate::error::Location::source(source),
            message: format!("format = \"{}\": expected \"{FORMAT}\"", desc.format),
        });
    }
    if desc.version != VERSION {
        return Err(Error::Parse {
            location: crate::error::Location::source(source),
            message: format!(
                "version = {}: this nullspace reads version {VERSION}",
                desc.version
            ),
        });
    }
    let n_links =
        desc.links.len().max(desc.joints.len()) + desc.planar.as_ref().map_or(0, |p| p.links.len());
    if n_links > super::MAX_LINKS {
        return Err(Error::invalid_model(
            "model",
            format!(
                "{n_links} links, more than the {} a model may have (nullspace::model::MAX_LINKS)",
                super::MAX_LINKS
            ),
        ));
    }
    for (k, v) in &desc.parameters {
        if !v.is_finite() {
            return Err(Error::invalid_model(
                format!("parameter '{k}'"),
                format!("value {v} is not finite"),
            ));
        }
        if Expr::parse(k)
            .map(|e| e.names() != vec![k.clone()])
            .unwrap_or(true)
        {
            return Err(Error::invalid_model(
                format!("parameter '{k}'"),
                "a parameter name must be an identifier (letters, digits, _)",
            ));
        }
    }
    Ok(source)
}
type Expanded = (
    Vec<LinkDescription>,
    Vec<JointDescription>,
    Vec<FrameDescription>,
);

/// Pass 1: the links, joints and frames of the description (the planar shorthand expanded).
fn expand(desc: &ModelDescription) -> Result<Expanded> {
    let (link_descs, joint_descs, frame_descs) = match &desc.planar {
        Some(p) => {
            if !desc.links.is_empty() || !desc.joints.is_empty() {
                return Err(Error::invalid_model(
                    "[planar]",
                    "a planar model describes its links and joints in [planar] only; remove [[links]] and [[joints]]",
                ));
            }
            let (l, j, mut f) = planar::expand(p)?;
            f.extend(desc.frames.iter().cloned());
            (l, j, f)
        }
        None => (desc.links.clone(), desc.joints.clone(), desc.frames.clone()),
    };
    if link_descs.is_empty() {
        return Err(Error::invalid_model(
            format!("model '{}'", desc.name),
            "has no links",
        ));
    }

    Ok((link_descs, joint_descs, frame_descs))
}
/// The joints, read and checked (pass 2).
struct Resolved<'a> {
    joints: Vec<ResolvedJoint>,
    /// Joint name → index in `joints`.
    names: HashMap<&'a str, usize>,
    /// The joint whose child each link is.
    parent_joint_of_link: Vec<Option<usize>>,
}

/// A joint's limits (±∞ where not given; a continuous joint has no position limits),
/// checked: lower ≤ upper, velocity and effort ≥ 0, acceleration > 0.
fn read_limits(ctx: &Ctx, j: &JointDescription, el: &dyn Fn() -> String) -> Result<JointLimits> {
    let mut limits = JointLimits::default();
    if let Some(l) = &j.limits {
        limits.lower = ctx.opt(&l.lower, f64::NEG_INFINITY, &el, "limits.lower")?;
        limits.upper = ctx.opt(&l.upper, f64::INFINITY, &el, "limits.upper")?;
        limits.velocity = ctx.opt(&l.velocity, f64::INFINITY, &el, "limits.velocity")?;
        limits.effort = ctx.opt(&l.effort, f64::INFINITY, &el, "limits.effort")?;
        limits.acceleration =
            ctx.opt(&l.acceleration, f64::INFINITY, &el, "limits.acceleration")?;
        if limits.lower > limits.upper {
            return Err(Error::invalid_model(
                el(),
                format!(
                    "lower limit {} is above upper limit {}",
                    limits.lower, limits.upper
                ),
            ));
        }
        if limits.velocity < 0.0 || limits.effort < 0.0 {
            return Err(Error::invalid_model(
                el(),
                "velocity and effort limits must not be negative",
            ));
        }
        if !(limits.acceleration > 0.0) {
            return Err(Error::invalid_model(
                el(),
                format!(
                    "acceleration limit {} must be positive",
                    limits.acceleration
                ),
            ));
        }
    }
    if j.kind == JointType::Continuous {
        limits.lower = f64::NEG_INFINITY;
        limits.upper = f64::INFINITY;
    }
    Ok(limits)
}

/// Pass 2 (resolve): every joint's links, origin, axis, limits, friction and mimic, with
/// the tree's local rules (names unique, one parent per link).
fn resolve_joints<'a>(
    ctx: &Ctx,
    joint_descs: &'a [JointDescription],
    link_index: &HashMap<&str, usize>,
    n_links: usize,
) -> Result<Resolved<'a>> {
    let mut joint_names: HashMap<&str, usize> = HashMap::new();
    let mut parent_joint_of_link: Vec<Option<usize>> = vec![None; n_links];
    let mut joints: Vec<ResolvedJoint> = Vec::with_capacity(joint_descs.len());
    for (ji, j) in joint_descs.iter().enumerate() {
        let el = || element("joint", &j.name, j.line);
        if j.name.is_empty() {
            return Err(Error::invalid_model(el(), "a joint needs a name"));
        }
        if joint_names.insert(j.name.as_str(), ji).is_some() {
            return Err(Error::invalid_model(el(), "duplicate joint name"));
        }
        let parent = *link_index.get(j.parent.as_str()).ok_or_else(|| {
            Error::invalid_model(el(), format!("parent link '{}' does not exist", j.parent))
        })?;
        let child = *link_index.get(j.child.as_str()).ok_or_else(|| {
            Error::invalid_model(el(), format!("child link '{}' does not exist", j.child))
        })?;
        if parent == child {
            return Err(Error::invalid_model(
                el(),
                format!("link '{}' is its own parent", j.parent),
            ));
        }
        if let Some(other) = parent_joint_of_link[child] {
            return Err(Error::invalid_model(
                el(),
                format!(
                    "link '{}' already has the parent joint '{}': a link has one parent in a tree (closed loops are constraints, not joints)",
                    j.child, joint_descs[other].name
                ),
            ));
        }
        parent_joint_of_link[child] = Some(ji);
        let xyz = ctx.vec3(&j.xyz, &el, "xyz")?;
        let rpy = ctx.vec3(&j.rpy, &el, "rpy")?;
        let axis = match &j.axis {
            Some(_) => Vector3::from(ctx.vec3(&j.axis, &el, "axis")?),
            None => Vector3::x(),
        };
        if j.kind.is_multi_dof() {
            refuse_spherical_fields(j, &el)?;
        }
        let norm = axis.norm();
        if j.kind != JointType::Fixed && norm < 1e-12 {
            return Err(Error::invalid_model(
                el(),
                format!("zero-length axis [{}, {}, {}]", axis.x, axis.y, axis.z),
            ));
        }
        let axis = if norm > 0.0 {
            axis / norm
        } else {
            Vector3::x()
        };
        let limits = read_limits(ctx, j, &el)?;
        let armature = ctx.opt(&j.armature, 0.0, &el, "armature")?;
        let damping = ctx.opt(&j.damping, 0.0, &el, "damping")?;
        let friction = ctx.opt(&j.friction, 0.0, &el, "friction")?;
        if armature < 0.0 || damping < 0.0 || friction < 0.0 {
            return Err(Error::invalid_model(
                el(),
                "armature, damping and friction must not be negative",
            ));
        }
        let mimic = match &j.mimic {
            Some(m) => {
                let (mult, off) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
                if !mult.is_finite() || !off.is_finite() {
                    return Err(Error::invalid_model(
                        el(),
                        "mimic multiplier and offset must be finite",
                    ));
                }
                Some((m.joint.clone(), mult, off))
            }
            None => None,
        };
        joints.push(ResolvedJoint {
            name: j.name.clone(),
            kind: j.kind,
            parent,
            child,
            origin: Transform::from_xyz_rpy(xyz, rpy),
            axis,
            limits,
            mimic,
            armature,
            damping,
            friction,
            line: j.line,
        });
    }
    Ok(Resolved {
        joints,
        names: joint_names,
        parent_joint_of_link,
    })
}
/// A mimic of a missing or fixed joint is loaded as an independent joint, with a note; a
/// mimic of a multi-DoF joint is refused.
fn drop_bad_mimics(
    joints: &mut [ResolvedJoint],
    joint_names: &HashMap<&str, usize>,
    notes: &mut Vec<String>,
) -> Result<()> {
    for ji in 0..joints.len() {
        let Some((leader, _, _)) = joints[ji].mimic.clone() else {
            continue;
        };
        let problem = match joint_names.get(leader.as_str()) {
            None => Some("does not exist"),
            Some(&li) if joints[li].kind == JointType::Fixed => Some("is fixed"),
            Some(&li) if joints[li].kind.is_multi_dof() => {
                return Err(Error::unsupported(
                    element("joint", &joints[ji].name, joints[ji].line),
                    format!(
                        "mimics the multi-DoF joint '{leader}': only one-degree-of-freedom joints can be mimicked"
                    ),
                ));
            }
            Some(&li) if li == ji => Some("is itself"),
            Some(_) => None,
        };
        if let Some(problem) = problem {
            notes.push(format!(
                "{} mimics joint '{leader}', which {problem}: loaded as an independent joint",
                element("joint", &joints[ji].name, joints[ji].line)
            ));
            joints[ji].mimic = None;
        }
    }

    Ok(())
}
/// The root link: exactly one link without a parent joint.
fn find_root(
    desc: &ModelDescription,
    link_descs: &[LinkDescription],
    parent_joint_of_link: &[Option<usize>],
) -> Result<usize> {
    let roots: Vec<usize> = (0..link_descs.len())
        .filter(|&l| parent_joint_of_link[l].is_none())
        .collect();
    match roots.as_slice() {
        [r] => Ok(*r),
        [] => Err(Error::invalid_model(
            format!("model '{}'", desc.name),
            "no root link: every link has a parent joint, so the joints form a loop",
        )),
        many => Err(Error::invalid_model(
            format!("model '{}'", desc.name),
            format!(
                "several links have no parent joint ({}): a fixed-base tree has exactly one root link",
                many.iter()
                    .map(|&l| format!("'{}'", link_descs[l].name))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )),
    }
}

/// The tree (pass 3, topology): links numbered into bodies depth-first (children in file
/// order), fixed joints merged into their parent body, the movable joints in body order.
struct Tree {
    /// Link → body.
    link_body: Vec<usize>,
    /// Each link's placement in its body's frame.
    body_from_link: Vec<Transform>,
    /// Links in depth-first order.
    link_order: Vec<usize>,
    /// The movable joints, joint `b − 1` moving body `b`.
    joints: Vec<Joint>,
    /// Each movable joint's index in the resolved joints.
    src: Vec<usize>,
}

/// Pass 3 (topology and merge of fixed joints): one root, no loops, depth-first bodies.
fn topology(
    desc: &ModelDescription,
    link_descs: &[LinkDescription],
    joints: &[ResolvedJoint],
    parent_joint_of_link: &[Option<usize>],
) -> Result<Tree> {
    let root = find_root(desc, link_descs, parent_joint_of_link)?;
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); link_descs.len()];
    for (ji, j) in joints.iter().enumerate() {
        children[j.parent].push(ji);
    }

    // depth-first, children in file order
    let mut link_body = vec![usize::MAX; link_descs.len()];
    let mut body_from_link = vec![Transform::identity(); link_descs.len()];
    let mut link_order = Vec::with_capacity(link_descs.len());
    let mut out_joints: Vec<Joint> = Vec::new();
    let mut out_joint_src: Vec<usize> = Vec::new();
    let mut stack = vec![root];
    link_body[root] = 0;
    while let Some(l) = stack.pop() {
        link_order.push(l);
        // push in reverse so that the first child (in file order) is visited first
        for &ji in children[l].iter().rev() {
            let j = &joints[ji];
            if link_body[j.child] != usize::MAX {
                return Err(Error::invalid_model(
                    element("joint", &j.name, j.line),
                    "closes a loop in the tree",
                ));
            }
            link_body[j.child] = 0;
            stack.push(j.child);
        }
    }
    // second pass in visit order to number movable joints depth-first
    link_body.iter_mut().for_each(|b| *b = usize::MAX);
    link_body[root] = 0;
    for &l in &link_order {
        if l == root {
            continue;
        }
        let ji = match parent_joint_of_link[l] {
            Some(ji) => ji,
            None => continue,
        };
        let j = &joints[ji];
        let pb = link_body[j.parent];
        if let Some(model) = j.kind.joint_model(j.axis) {
            let b = out_joints.len() + 1;
            let (idx_q, idx_v) = out_joints.last().map_or((0, 0), |p: &Joint| {
                (p.idx_q + p.model.nq(), p.idx_v + p.model.nv())
            });
            link_body[l] = b;
            body_from_link[l] = Transform::identity();
            let parent_from_joint = body_from_link[j.parent].compose(&j.origin);
            out_joints.push(Joint {
                name: j.name.clone(),
                kind: j.kind,
                model,
                idx_q,
                idx_v,
                axis: j.axis,
                parent: pb,
                parent_from_joint,
                origin_zeros: ZeroPattern::of(&parent_from_joint),
                limits: j.limits,
                armature: j.armature,
                damping: j.damping,
                friction: j.friction,
                child_link: link_descs[l].name.clone(),
            });
            out_joint_src.push(ji);
        } else {
            link_body[l] = pb;
            body_from_link[l] = body_from_link[j.parent].compose(&j.origin);
        }
    }
    if let Some(l) = (0..link_descs.len()).find(|&l| link_body[l] == usize::MAX) {
        return Err(Error::invalid_model(
            element("link", &link_descs[l].name, link_descs[l].line),
            format!(
                "is not connected to the root link '{}': its parent joints form a loop",
                link_descs[root].name
            ),
        ));
    }

    Ok(Tree {
        link_body,
        body_from_link,
        link_order,
        joints: out_joints,
        src: out_joint_src,
    })
}
/// The bodies and their merged inertias, with a note on the merged joints.
fn merge_bodies(
    tree: &Tree,
    link_descs: &[LinkDescription],
    link_inertia: &[SpatialInertia],
    joints: &[ResolvedJoint],
    notes: &mut Vec<String>,
) -> Vec<Body> {
    let (link_order, link_body, body_from_link) =
        (&tree.link_order, &tree.link_body, &tree.body_from_link);
    let mut bodies: Vec<Body> = (0..=tree.joints.len())
        .map(|_| Body {
            inertia: SpatialInertia::zero(),
            links: Vec::new(),
        })
        .collect();
    for &l in link_order {
        let b = link_body[l];
        let i = link_inertia[l].transformed(&body_from_link[l]);
        bodies[b].inertia = bodies[b].inertia.combined(&i);
        bodies[b].links.push(link_descs[l].name.clone());
    }
    let merged = joints.iter().filter(|j| j.kind == JointType::Fixed).count();
    if merged > 0 {
        notes.push(format!(
            "{merged} fixed (or locked) joint(s) merged into their parent bodies"
        ));
    }

    bodies
}
/// The frames: every link, then the named frames.
fn place_frames(
    ctx: &Ctx,
    tree: &Tree,
    link_descs: &[LinkDescription],
    frame_descs: &[FrameDescription],
    link_index: &HashMap<&str, usize>,
) -> Result<Vec<Frame>> {
    let (link_order, link_body, body_from_link) =
        (&tree.link_order, &tree.link_body, &tree.body_from_link);
    let mut frames: Vec<Frame> = Vec::with_capacity(link_descs.len() + frame_descs.len());
    let mut frame_names: HashMap<String, ()> = HashMap::new();
    for &l in link_order {
        frame_names.insert(link_descs[l].name.clone(), ());
        frames.push(Frame {
            name: link_descs[l].name.clone(),
            kind: FrameKind::Link,
            body: link_body[l],
            body_from_frame: body_from_link[l],
            zeros: ZeroPattern::of(&body_from_link[l]),
        });
    }
    for f in frame_descs {
        let el = || format!("frame '{}'", f.name);
        if frame_names.insert(f.name.clone(), ()).is_some() {
            return Err(Error::invalid_model(
                el(),
                "duplicate frame name (links are frames too)",
            ));
        }
        let l = *link_index.get(f.parent.as_str()).ok_or_else(|| {
            Error::invalid_model(el(), format!("parent link '{}' does not exist", f.parent))
        })?;
        let xyz = ctx.vec3(&f.xyz, &el, "xyz")?;
        let rpy = ctx.vec3(&f.rpy, &el, "rpy")?;
        let body_from_frame = body_from_link[l].compose(&Transform::from_xyz_rpy(xyz, rpy));
        frames.push(Frame {
            name: f.name.clone(),
            kind: FrameKind::Operational,
            body: link_body[l],
            body_from_frame,
            zeros: ZeroPattern::of(&body_from_frame),
        });
    }

    Ok(frames)
}
/// The mimic couplings θ = M φ + m0 over the independent joints φ (pass 4).
struct Couplings {
    /// `(leader, multiplier, offset)` of each joint that follows another.
    mimics: Vec<Option<(usize, f64, f64)>>,
    /// The independent joints, in order.
    independent: Vec<usize>,
    m: DMatrix<f64>,
    m0: DVector<f64>,
}

/// Pass 4 (couplings): each mimic chain followed to its independent joint.
fn couplings(
    tree: &Tree,
    joints: &[ResolvedJoint],
    joint_names: &HashMap<&str, usize>,
    notes: &mut Vec<String>,
) -> Result<Couplings> {
    let (out_joints, out_joint_src) = (&tree.joints, &tree.src);
    let n_theta = out_joints.len();
    let theta_of_src: HashMap<usize, usize> = out_joint_src
        .iter()
        .enumerate()
        .map(|(t, &s)| (s, t))
        .collect();
    let mut mimics: Vec<Option<(usize, f64, f64)>> = vec![None; n_theta];
    for (t, &src) in out_joint_src.iter().enumerate() {
        // follow the chain of leaders to an independent joint
        let (mut mult, mut off) = (1.0, 0.0);
        let mut cur = src;
        let mut steps = 0;
        while let Some((leader, m, o)) = &joints[cur].mimic {
            let li = joint_names[leader.as_str()];
            // θ_cur = m θ_leader + o
            off += mult * o;
            mult *= m;
            cur = li;
            steps += 1;
            if steps > joints.len() {
                return Err(Error::invalid_model(
                    element("joint", &joints[src].name, joints[src].line),
                    "mimic couplings form a cycle",
                ));
            }
        }
        if cur != src {
            let leader_theta = *theta_of_src.get(&cur).ok_or_else(|| {
                Error::invalid_model(
                    element("joint", &joints[src].name, joints[src].line),
                    "mimics a joint that is not movable",
                )
            })?;
            mimics[t] = Some((leader_theta, mult, off));
        }
    }
    let independent: Vec<usize> = (0..n_theta).filter(|&t| mimics[t].is_none()).collect();
    let n_phi = independent.len();
    let phi_of_theta: HashMap<usize, usize> = independent
        .iter()
        .enumerate()
        .map(|(p, &t)| (t, p))
        .collect();
    let mut m = DMatrix::zeros(n_theta, n_phi);
    let mut m0 = DVector::zeros(n_theta);
    for t in 0..n_theta {
        match mimics[t] {
            None => m[(t, phi_of_theta[&t])] = 1.0,
            Some((leader, mult, off)) => {
                m[(t, phi_of_theta[&leader])] = mult;
                m0[t] = off;
            }
        }
    }
    if mimics.iter().any(Option::is_some) {
        let names: Vec<&str> = (0..n_theta)
            .filter(|&t| mimics[t].is_some())
            .map(|t| out_joints[t].name.as_str())
            .collect();
        notes.push(format!(
            "mimic joint(s) {} follow their leaders and are not in q",
            names.join(", ")
        ));
    }

    Ok(Couplings {
        mimics,
        independent,
        m,
        m0,
    })
}

type UserMap = (&'static str, Vec<String>, DMatrix<f64>, DVector<f64>);

/// Pass 5a: the user coordinates φ = T_u q + φ0 over the independent joints (`joint`,
/// `absolute` or a map; on Euclidean models only): kind, names, T_u, φ0.
fn user_map(
    desc: &ModelDescription,
    out_joints: &[Joint],
    independent: &[usize],
) -> Result<UserMap> {
    let n_phi = independent.len();
    let phi_names: Vec<String> = independent
        .iter()
        .map(|&t| out_joints[t].name.clone())
        .collect();
    Ok(match &desc.coordinates {
        None => (
            "joint",
            phi_names,
            DMatrix::identity(n_phi, n_phi),
            DVector::zeros(n_phi),
        ),
        Some(CoordinatesDescription::Named(n)) if n == "joint" => (
            "joint",
            phi_names,
            DMatrix::identity(n_phi, n_phi),
            DVector::zeros(n_phi),
        ),
        Some(CoordinatesDescription::Named(n)) if n == "absolute" => {
            let tu = absolute_map(out_joints, independent, &bodies_world_axes(out_joints))?;
            ("absolute", phi_names, tu, DVector::zeros(n_phi))
        }
        Some(CoordinatesDescription::Named(n)) => {
            return Err(Error::invalid_model(
                "coordinates",
                format!("\"{n}\": expected \"joint\", \"absolute\" or a map table"),
            ));
        }
        Some(CoordinatesDescription::Map(map)) => custom_map(map, n_phi)?,
    })
}

/// A `[coordinates]` map table, checked against the `n_phi` independent joints.
fn custom_map(map: &CoordinateMapDescription, n_phi: usize) -> Result<UserMap> {
    let nq = map.names.len();
    if map.matrix.len() != n_phi {
        return Err(Error::Dimension {
            what: "coordinates.matrix rows (one per independent joint)".into(),
            expected: n_phi,
            got: map.matrix.len(),
        });
    }
    let mut tu = DMatrix::zeros(n_phi, nq);
    for (r, row) in map.matrix.iter().enumerate() {
        if row.len() != nq {
            return Err(Error::Dimension {
                what: format!("coordinates.matrix row {r} (one per name)"),
                expected: nq,
                got: row.len(),
            });
        }
        for (c, x) in row.iter().enumerate() {
            if !x.is_finite() {
                return Err(Error::NonFinite {
                    what: format!("coordinates.matrix[{r}]"),
                    index: c,
                    value: *x,
                });
            }
            tu[(r, c)] = *x;
        }
    }
    let phi0 = match &map.offset {
        None => DVector::zeros(n_phi),
        Some(o) if o.len() == n_phi => DVector::from_column_slice(o),
        Some(o) => {
            return Err(Error::Dimension {
                what: "coordinates.offset".into(),
                expected: n_phi,
                got: o.len(),
            });
        }
    };
    Ok(("custom", map.names.clone(), tu, phi0))
}

/// The coordinates (pass 5b): θ = T q + θ0 with T = M T_u, θ0 = M φ0 + m0 on a Euclidean
/// model, q = θ on a model with a multi-DoF joint; and nq, nv, the sizes of θ and θ̇.
struct Coordinates {
    map: CoordinateMap,
    nq: usize,
    nv: usize,
    nq_theta: usize,
    nv_theta: usize,
    first_non_euclidean: Option<usize>,
}

fn coordinates(out_joints: &[Joint], c: &Couplings, user: UserMap) -> Coordinates {
    let (kind, names, tu, phi0) = user;
    let (m, m0, n_theta) = (&c.m, &c.m0, out_joints.len());
    let matrix = m * &tu;
    let offset = m * &phi0 + m0;
    let identity = matrix.nrows() == matrix.ncols()
        && matrix == DMatrix::identity(n_theta, n_theta)
        && offset.iter().all(|x| *x == 0.0);
    let first_non_euclidean = out_joints.iter().position(|j| !j.model.is_euclidean());
    let (nq_theta, nv_theta) = out_joints
        .last()
        .map_or((0, 0), |j| (j.idx_q + j.model.nq(), j.idx_v + j.model.nv()));
    let coordinates = match first_non_euclidean {
        None => CoordinateMap {
            names,
            matrix,
            offset,
            kind,
            identity,
        },
        Some(_) => non_euclidean_coordinates(out_joints, nv_theta),
    };
    let (nq, nv) = match first_non_euclidean {
        None => (coordinates.matrix.ncols(), coordinates.matrix.ncols()),
        Some(_) => (nq_theta, nv_theta),
    };

    Coordinates {
        map: coordinates,
        nq,
        nv,
        nq_theta,
        nv_theta,
        first_non_euclidean,
    }
}

/// A warning for each generalized coordinate that moves only bodies without mass, inertia
/// or armature: B(q) is singular at every q.
fn massless_warnings(model: &Model) -> Vec<ModelWarning> {
    let bad = crate::dynamics::massless_joints(model);
    if bad.is_empty() {
        return Vec::new();
    }
    if !model.is_euclidean() {
        return bad
            .iter()
            .filter_map(|&b| model.joints.get(b - 1))
            .map(|j| ModelWarning {
                kind: WarningKind::MasslessBody,
                element: format!("joint '{}'", j.name),
                line: None,
                message: "moves only links without mass, inertia or armature: the inertia matrix B(q) is singular, so B⁻¹, forward dynamics and simulation are undefined".into(),
                principal_moments: None,
            })
            .collect();
    }
    let t = &model.coordinates.matrix;
    let mut out = Vec::new();
    for k in 0..t.ncols() {
        let moved: Vec<usize> = (0..t.nrows()).filter(|&i| t[(i, k)] != 0.0).collect();
        if moved.is_empty() || !moved.iter().all(|i| bad.contains(&(i + 1))) {
            continue;
        }
        let links: Vec<String> = moved
            .iter()
            .flat_map(|&i| crate::dynamics::subtree_links(model, i + 1))
            .collect();
        let name = model.coordinates.names.get(k).cloned().unwrap_or_default();
        let line = model
            .description
            .joints
            .iter()
            .find(|j| j.name == name)
            .and_then(|j| j.line);
        out.push(ModelWarning {
            kind: WarningKind::MasslessBody,
            element: format!("coordinate '{name}'"),
            line,
            message: format!(
                "moves only links without mass, inertia or armature ({}): the inertia matrix B(q) is singular, so B⁻¹, forward dynamics and simulation are undefined (kinematics and inverse dynamics are not affected)",
                links.join(", ")
            ),
            principal_moments: None,
        });
    }
    out
}

/// A spherical joint refuses the fields of one-degree-of-freedom joints.
fn refuse_spherical_fields(j: &JointDescription, el: &dyn Fn() -> String) -> Result<()> {
    let position_limits = j
        .limits
        .as_ref()
        .is_some_and(|l| l.lower.is_some() || l.upper.is_some());
    let field = if j.axis.is_some() {
        Some("axis")
    } else if position_limits {
        Some("limits.lower/limits.upper")
    } else if j.mimic.is_some() {
        Some("mimic")
    } else {
        None
    };
    match field {
        None => Ok(()),
        Some(f) => Err(Error::unsupported(
            el(),
            format!(
                "is {}: `{f}` applies only to one-degree-of-freedom joints (a spherical, floating or planar joint has no axis, no position limits and cannot mimic; a planar joint moves in its frame's xy-plane, orient it with `rpy`)",
                j.kind.as_str()
            ),
        )),
    }
}

/// The coordinates of a model with a multi-DoF joint: q = θ and v = θ̇ (the linear map
/// θ = T q + θ0 cannot hold a quaternion); `matrix` is the nv × nv identity of the
/// velocities. Names: a joint's name for one coordinate, `name.qx`, …, `name.qw` for a
/// spherical joint's quaternion.
fn non_euclidean_coordinates(joints: &[Joint], nv: usize) -> CoordinateMap {
    let mut names = Vec::new();
    for j in joints {
        names.extend(j.model.configuration_names(&j.name));
    }
    CoordinateMap {
        names,
        matrix: DMatrix::identity(nv, nv),
        offset: DVector::zeros(nv),
        kind: "joint",
        identity: true,
    }
}

/// A model with a multi-DoF joint (`first`) takes only `coordinates = "joint"`.
fn refuse_coordinate_map(desc: &ModelDescription, joints: &[Joint], first: usize) -> Result<()> {
    let named_joint =
        matches!(&desc.coordinates, Some(CoordinatesDescription::Named(n)) if n == "joint");
    if desc.coordinates.is_some() && !named_joint {
        let name = joints.get(first).map(|j| j.name.as_str()).unwrap_or("");
        let kind = joints.get(first).map(|j| j.kind.as_str()).unwrap_or("");
        return Err(Error::unsupported(
            "coordinates",
            format!(
                "the model has the {kind} joint '{name}': the coordinate map θ = T q + θ0 (absolute angles, a custom map) needs one-degree-of-freedom joints only; use coordinates = \"joint\""
            ),
        ));
    }
    Ok(())
}

/// World axes of the joints at θ = 0.
fn bodies_world_axes(joints: &[Joint]) -> Vec<Vector3<f64>> {
    let mut world = vec![Transform::identity(); joints.len() + 1];
    let mut axes = Vec::with_capacity(joints.len());
    for (i, j) in joints.iter().enumerate() {
        world[i + 1] = world[j.parent].compose(&j.parent_from_joint);
        axes.push(world[i + 1].rotation * j.axis);
    }
    axes
}

/// The absolute-angle map over the independent joints: for a revolute joint, its absolute
/// angle is the sum of the joint angles of the revolute joints from the base to it, so
/// θ_i = q_i − q_k with k its nearest revolute ancestor; prismatic joints keep their
/// coordinate. Needs every revolute axis parallel (same direction) at θ = 0.
fn absolute_map(
    joints: &[Joint],
    independent: &[usize],
    world_axes: &[Vector3<f64>],
) -> Result<DMatrix<f64>> {
    let n = independent.len();
    let mut t = DMatrix::identity(n, n);
    let phi_of: HashMap<usize, usize> = independent
        .iter()
        .enumerate()
        .map(|(p, &i)| (i, p))
        .collect();
    let mut reference: Option<(usize, Vector3<f64>)> = None;
    for (p, &i) in independent.iter().enumerate() {
        let j = &joints[i];
        if !j.kind.is_rotational() {
            continue;
        }
        let a = world_axes[i];
        match reference {
            None => reference = Some((i, a)),
            Some((r, ra)) => {
                if (a - ra).norm() > 1e-9 {
                    return Err(Error::unsupported(
                        "coordinates = \"absolute\"",
                        format!(
                            "absolute link angles need parallel revolute axes; joint '{}' has world axis [{:.3}, {:.3}, {:.3}] but joint '{}' has [{:.3}, {:.3}, {:.3}]",
                            j.name, a.x, a.y, a.z, joints[r].name, ra.x, ra.y, ra.z
                        ),
                    ));
                }
            }
        }
        // nearest revolute ancestor among the independent joints
        let mut b = j.parent;
        while b != 0 {
            let anc = b - 1;
            if joints[anc].kind.is_rotational() {
                match phi_of.get(&anc) {
                    Some(&pa) => {
                        t[(p, pa)] = -1.0;
                        break;
                    }
                    None => {
                        return Err(Error::invalid_model(
                            "coordinates = \"absolute\"",
                            format!(
                                "joint '{}' follows the mimic joint '{}'; absolute angles are not defined",
                                j.name, joints[anc].name
                            ),
                        ));
                    }
                }
            }
            b = joints[anc].parent;
        }
    }
    Ok(t)
}

/// The warning for a link whose inertia is not physical, and the inertia to use under
/// `policy` (`Keep`: as given; `Project`: the nearest physical one).
fn non_physical(
    policy: InertiaPolicy,
    l: &LinkDescription,
    mass: f64,
    six: [f64; 6],
    frame: &Transform,
    reason: String,
) -> (SpatialInertia, ModelWarning) {
    let given = SpatialInertia::from_urdf(mass, frame, six);
    let moments = given.principal_moments();
    let (inertia, kind, message) = if policy == InertiaPolicy::Project {
        let p = given.nearest_physical();
        let m = p.principal_moments();
        let message = format!(
            "non-physical inertia: {reason}; projected to the nearest physical inertia (principal moments {:.6e}, {:.6e}, {:.6e})",
            m[0], m[1], m[2]
        );
        (p, WarningKind::ProjectedInertia, message)
    } else {
        let message = format!("non-physical inertia: {reason}; kept as given");
        (given, WarningKind::NonPhysicalInertia, message)
    };
    let warning = ModelWarning {
        kind,
        element: format!("link '{}'", l.name),
        line: l.line,
        message,
        principal_moments: Some(moments),
    };
    (inertia, warning)
}

/// `[ixx, ixy, ixz, iyy, iyz, izz]` of `inertia` in the axes of `frame` (the inverse of
/// [`SpatialInertia::from_urdf`]), for writing a projected inertia back into a description.
fn six_of(inertia: &SpatialInertia, frame: &Transform) -> [f64; 6] {
    let r = frame.rotation;
    let i = r.transpose() * inertia.inertia_com * r;
    [
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 2)],
    ]
}

/// The first refused inertia, naming the others in its reason; `Ok` when there are none.
fn refuse_inertias(refused: Vec<Error>) -> Result<()> {
    let mut all = refused.into_iter();
    let Some(first) = all.next() else {
        return Ok(());
    };
    let others: Vec<String> = all
        .filter_map(|e| match e {
            Error::InvalidInertia { link, line, .. } => Some(match line {
                Some(l) => format!("'{link}' (line {l})"),
                None => format!("'{link}'"),
            }),
            _ => None,
        })
        .collect();
    match first {
        Error::InvalidInertia { link, line, reason } if !others.is_empty() => {
            Err(Error::InvalidInertia {
                link,
                line,
                reason: format!(
                    "{reason} (also invalid: the inertias of links {})",
                    others.join(", ")
                ),
            })
        }
        e => Err(e),
    }
}

/// The mimic root of joint `ji` and `(M, O)` with `θ_ji = M θ_root + O`, following the
/// leaders up the whole chain (c mimics b, b mimics a); `None` on a cycle (reported later).
fn mimic_root(
    joints: &[ResolvedJoint],
    names: &HashMap<&str, usize>,
    ji: usize,
) -> Option<(usize, f64, f64)> {
    let (mut cur, mut mult, mut off) = (ji, 1.0, 0.0);
    for _ in 0..=joints.len() {
        let Some((leader, m, o)) = joints.get(cur).and_then(|j| j.mimic.as_ref()) else {
            return Some((cur, mult, off));
        };
        // θ_ji = mult θ_cur + off and θ_cur = m θ_leader + o
        off += mult * o;
        mult *= m;
        cur = *names.get(leader.as_str())?;
    }
    None
}

/// Extends the explicit locks to whole mimic groups: a locked follower locks its root
/// leader (θ_root = (v − O)/M along the chain, when M ≠ 0), and every joint that follows
/// a locked joint, directly or through other followers, is locked at its coupled value.
/// Explicit locks that contradict the couplings are refused.
fn propagate_locks(
    joints: &[ResolvedJoint],
    names: &HashMap<&str, usize>,
    locks: &mut BTreeMap<usize, f64>,
    notes: &mut Vec<String>,
) -> Result<()> {
    let explicit: Vec<(usize, f64)> = locks.iter().map(|(k, v)| (*k, *v)).collect();
    let mut implied: Vec<(usize, usize)> = Vec::new(); // (implied joint, explicit joint)
    for &(ji, value) in &explicit {
        if let Some((root, mult, off)) = mimic_root(joints, names, ji) {
            if root != ji && mult != 0.0 && !locks.contains_key(&root) {
                locks.insert(root, (value - off) / mult);
                implied.push((root, ji));
            }
        }
    }
    // downwards: a joint whose leader is locked is locked; repeat to the end of every chain
    let mut changed = true;
    while changed {
        changed = false;
        for (fi, f) in joints.iter().enumerate() {
            let Some((leader, m, o)) = &f.mimic else {
                continue;
            };
            let Some(&li) = names.get(leader.as_str()) else {
                continue;
            };
            if let (Some(&lv), false) = (locks.get(&li), locks.contains_key(&fi)) {
                locks.insert(fi, m * lv + o);
                let cause = implied
                    .iter()
                    .find(|(j, _)| *j == li)
                    .map_or(li, |(_, e)| *e);
                implied.push((fi, cause));
                changed = true;
            }
        }
    }
    for &(ji, value) in &explicit {
        let Some((leader, m, o)) = &joints[ji].mimic else {
            continue;
        };
        let coupled = names
            .get(leader.as_str())
            .and_then(|li| locks.get(li))
            .map(|lv| m * lv + o);
        if let Some(c) = coupled {
            if (c - value).abs() > 1e-9 * (1.0 + value.abs()) {
                return Err(Error::invalid_model(
                    element("joint", &joints[ji].name, joints[ji].line),
                    format!(
                        "locked at {value}, but it mimics '{leader}' (θ = {m} θ_leader + {o}), whose lock makes it {c}: lock one joint of a mimic group, or consistent values"
                    ),
                ));
            }
        }
    }
    for (ji, cause) in implied {
        let value = locks.get(&ji).copied().unwrap_or(0.0);
        let (by, implied_name) = (&joints[cause].name, &joints[ji].name);
        notes.push(match &joints[ji].mimic {
            None => format!(
                "locking '{by}' also locks its mimic leader '{implied_name}' at {value} (the root of its mimic chain)"
            ),
            Some((leader, _, _)) => format!(
                "locking '{by}' also locks '{implied_name}' at {value}, which mimics '{leader}'"
            ),
        });
    }
    Ok(())
}

/// Locks: each locked joint becomes fixed at its value (one-DoF joints, `desc.locked` and
/// one-value `desc.locked_configurations`; mimic groups lock together) or at its whole
/// configuration (multi-DoF joints, `desc.locked_configurations`; Pinocchio's
/// `buildReducedModel`): its origin absorbs the joint motion `M_J(q)`.
fn apply_locks(
    desc: &ModelDescription,
    joints: &mut [ResolvedJoint],
    joint_names: &HashMap<&str, usize>,
    notes: &mut Vec<String>,
) -> Result<()> {
    let find = |name: &str| {
        joint_names
            .get(name)
            .copied()
            .ok_or_else(|| Error::UnknownName {
                kind: "joint",
                name: name.to_string(),
                known: joints
                    .iter()
                    .filter(|j| j.kind != JointType::Fixed)
                    .map(|j| j.name.clone())
                    .collect(),
            })
    };
    let mut lock_values: BTreeMap<usize, f64> = BTreeMap::new();
    let mut configurations: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    for (name, value) in &desc.locked {
        let ji = find(name)?;
        let j = &joints[ji];
        let el = || element("joint", name, j.line);
        if !value.is_finite() {
            return Err(Error::invalid_model(
                el(),
                format!("lock value {value} is not finite"),
            ));
        }
        if let Some(model) = j.kind.joint_model(j.axis).filter(|m| !m.is_euclidean()) {
            return Err(Error::invalid_model(
                el(),
                multi_dof_lock_hint(j, &model, 1),
            ));
        }
        lock_values.insert(ji, *value);
    }
    for (name, values) in &desc.locked_configurations {
        let ji = find(name)?;
        let j = &joints[ji];
        match j.kind.joint_model(j.axis) {
            Some(model) if !model.is_euclidean() => {
                configurations.insert(ji, lock_configuration(j, &model, values)?);
            }
            _ => {
                let value = match values.as_slice() {
                    [] => 0.0,
                    [v] if v.is_finite() => *v,
                    [v] => {
                        return Err(Error::invalid_model(
                            element("joint", name, j.line),
                            format!("lock value {v} is not finite"),
                        ));
                    }
                    _ => {
                        return Err(Error::invalid_model(
                            element("joint", name, j.line),
                            format!(
                                "is {}: it is locked at one value, not {} (lock = one angle or length)",
                                j.kind.as_str(),
                                values.len()
                            ),
                        ));
                    }
                };
                lock_values.insert(ji, value);
            }
        }
    }
    propagate_locks(joints, joint_names, &mut lock_values, notes)?;
    let one_dof = lock_values.iter().map(|(&ji, &v)| (ji, vec![v]));
    for (ji, q) in one_dof.chain(configurations) {
        let j = &mut joints[ji];
        let motion = match j.kind.joint_model(j.axis) {
            None => Transform::identity(),
            Some(m) if m.has_axis() && m.column_is_rotational(0) => Transform::new(
                rotation_about_axis(&j.axis, q.first().copied().unwrap_or(0.0)),
                Vector3::zeros(),
            ),
            Some(m) if m.has_axis() => Transform::new(
                Matrix3::identity(),
                j.axis * q.first().copied().unwrap_or(0.0),
            ),
            Some(m) => m.placement(&q),
        };
        j.origin = j.origin.compose(&motion);
        j.kind = JointType::Fixed;
        j.mimic = None;
    }
    Ok(())
}

/// What to write instead of `got` lock values for the multi-DoF joint `j`.
fn multi_dof_lock_hint(j: &ResolvedJoint, model: &JointModel, got: usize) -> String {
    let layout: Vec<String> = model
        .configuration_names("")
        .iter()
        .map(|n| n.trim_start_matches('.').to_string())
        .collect();
    format!(
        "is {} (nq {}): it is locked at a whole configuration, {} values ({}), or at its neutral configuration with none (`--lock {}`, `lock_configuration`), not {got}",
        j.kind.as_str(),
        model.nq(),
        model.nq(),
        layout.join(", "),
        j.name
    )
}

/// The checked configuration of the multi-DoF joint `j` locked at `values`: `nq` finite
/// values with a unit-norm quaternion or (cos θ, sin θ) pair (normalised), or none for the
/// neutral configuration.
fn lock_configuration(j: &ResolvedJoint, model: &JointModel, values: &[f64]) -> Result<Vec<f64>> {
    let el = || element("joint", &j.name, j.line);
    let mut q = vec![0.0; model.nq()];
    if values.is_empty() {
        model.neutral(&mut q);
        return Ok(q);
    }
    if values.len() != model.nq() {
        return Err(Error::invalid_model(
            el(),
            multi_dof_lock_hint(j, model, values.len()),
        ));
    }
    if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
        return Err(Error::invalid_model(
            el(),
            format!("lock value {bad} is not finite"),
        ));
    }
    q.copy_from_slice(values);
    if let Some((offset, len)) = model.unit_part() {
        let part = q.get_mut(offset..offset + len).unwrap_or(&mut []);
        let norm = part.iter().map(|x| x * x).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-6 {
            return Err(Error::invalid_model(
                el(),
                format!(
                    "locked with {} of norm {norm} instead of 1 (values {}..{} of the lock)",
                    model.unit_part_name(),
                    offset + 1,
                    offset + len
                ),
            ));
        }
        part.iter_mut().for_each(|x| *x /= norm);
    }
    Ok(q)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// base → la (a, revolute), base → lc (c, prismatic), la → lb (b, fixed), lb → ld (d,
    /// continuous, mimicking a: θ_d = 2 θ_a + 0.5), in file order a, c, b, d.
    fn description() -> ModelDescription {
        let j = |n: &str, k, p: &str, c: &str| JointDescription::new(n, k, p, c);
        let mut d = ModelDescription::new("t")
            .link(LinkDescription::new("base"))
            .link(LinkDescription::new("la").inertial(
                1.0,
                [0.0; 3],
                [1.0, 0.0, 0.0, 1.0, 0.0, 1.0],
            ))
            .link(LinkDescription::new("lc").inertial(
                1.0,
                [0.0; 3],
                [1.0, 0.0, 0.0, 1.0, 0.0, 1.0],
            ))
            .link(LinkDescription::new("lb").inertial(
                2.0,
                [0.1, 0.0, 0.0],
                [1.0, 0.0, 0.0, 1.0, 0.0, 1.0],
            ))
            .link(LinkDescription::new("ld").inertial(
                1.0,
                [0.0; 3],
                [1.0, 0.0, 0.0, 1.0, 0.0, 1.0],
            ))
            .joint(j("a", JointType::Revolute, "base", "la"))
            .joint(j("c", JointType::Prismatic, "base", "lc"))
            .joint(j("b", JointType::Fixed, "la", "lb").origin([1.0, 0.0, 0.0], [0.0; 3]))
            .joint(j("d", JointType::Continuous, "lb", "ld"));
        d.joints[3].mimic = Some(MimicDescription {
            joint: "a".into(),
            multiplier: Some(2.0),
            offset: Some(0.5),
        });
        d
    }

    fn passes(d: &ModelDescription) -> (Vec<ResolvedJoint>, Tree, Couplings) {
        let ctx = Ctx {
            params: &d.parameters,
            source: "t",
        };
        let (links, joints, _) = expand(d).unwrap();
        let read = read_links(&ctx, d.inertia_policy, &links).unwrap();
        let r = resolve_joints(&ctx, &joints, &read.index, links.len()).unwrap();
        let tree = topology(d, &links, &r.joints, &r.parent_joint_of_link).unwrap();
        let c = couplings(&tree, &r.joints, &r.names, &mut Vec::new()).unwrap();
        (r.joints, tree, c)
    }

    #[test]
    fn topology_numbers_bodies_depth_first_and_merges_fixed_joints() {
        let (_, tree, _) = passes(&description());
        let names: Vec<&str> = tree.joints.iter().map(|j| j.name.as_str()).collect();
        // depth first, children in file order: a, then (through the fixed b) d, then c
        assert_eq!(names, ["a", "d", "c"]);
        assert_eq!(tree.joints[1].parent, 1); // d hangs on a's body (b merged)
        // lb is in body 1, 1 m along x
        assert_eq!(tree.link_body[3], 1);
        assert_eq!(tree.body_from_link[3].translation.x, 1.0);
        assert_eq!(tree.src, [0, 3, 1]);
    }

    #[test]
    fn couplings_follow_mimics_to_their_leader() {
        let (_, _, c) = passes(&description());
        assert_eq!(c.independent, [0, 2]);
        assert_eq!(c.mimics[1], Some((0, 2.0, 0.5)));
        assert_eq!((c.m[(1, 0)], c.m0[1]), (2.0, 0.5));
        assert_eq!((c.m.nrows(), c.m.ncols()), (3, 2));
    }

    #[test]
    fn find_root_refuses_forests_and_loops() {
        let mut d = description();
        d.joints.remove(1); // lc has no parent: two roots
        let (links, joints, _) = expand(&d).unwrap();
        let ctx = Ctx {
            params: &d.parameters,
            source: "t",
        };
        let read = read_links(&ctx, d.inertia_policy, &links).unwrap();
        let r = resolve_joints(&ctx, &joints, &read.index, links.len()).unwrap();
        let e = find_root(&d, &links, &r.parent_joint_of_link)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("'base', 'lc'") && e.contains("exactly one root"),
            "{e}"
        );
        let e = find_root(&d, &links, &[Some(0); 5])
            .unwrap_err()
            .to_string();
        assert!(e.contains("no root link"), "{e}");
    }

    #[test]
    fn locks_fix_a_joint_at_its_configuration() {
        let mut d = description();
        d.joints[1].kind = JointType::Spherical;
        d.joints[1].axis = None;
        let s = std::f64::consts::FRAC_1_SQRT_2;
        d.locked_configurations
            .insert("c".into(), vec![0.0, 0.0, s, s]);
        let ctx = Ctx {
            params: &d.parameters,
            source: "t",
        };
        let (links, joints, _) = expand(&d).unwrap();
        let read = read_links(&ctx, d.inertia_policy, &links).unwrap();
        let mut r = resolve_joints(&ctx, &joints, &read.index, links.len()).unwrap();
        apply_locks(&d, &mut r.joints, &r.names, &mut Vec::new()).unwrap();
        assert_eq!(r.joints[1].kind, JointType::Fixed);
        // a quarter turn about z: x → y
        let rot = r.joints[1].origin.rotation;
        assert!((rot[(1, 0)] - 1.0).abs() < 1e-15, "{rot}");
    }
}
