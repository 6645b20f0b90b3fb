//! Planar chains in the xy-plane (nR/nP robots), the common case of textbooks and exams.
//!
//! Link i starts at joint i and extends `length_i` along its own x axis; joint i+1 sits at
//! its tip. A revolute joint rotates about z; a prismatic joint slides along the x axis of
//! the previous link. With relative (joint) coordinates θ the tip of an nR chain is
//! `Σ l_i (cos, sin)(θ1 + … + θi)`; with absolute coordinates `q_i = θ1 + … + θi` it is
//! `Σ l_i (cos q_i, sin q_i)`, the form of the exam's exercise 1.
//!
//! # Examples
//!
//! ```
//! use nullspace::{kinematics, model::planar::planar_chain, Data};
//! let model = planar_chain("RR", &[1.0, 0.5]).unwrap().build().unwrap();
//! let mut data = Data::new(&model);
//! kinematics::forward_kinematics(&model, &mut data, &[0.0, std::f64::consts::FRAC_PI_2]).unwrap();
//! let tip = kinematics::frame_placement(&model, &data, model.frame_id("ee").unwrap()).unwrap();
//! assert!((tip.translation.x - 1.0).abs() < 1e-12 && (tip.translation.y - 0.5).abs() < 1e-12);
//! ```

use super::description::*;
use crate::{Error, Result};

/// A planar chain description from joint kinds (`"RRR"`, `"RP"`, …) and link lengths (m).
/// Choose absolute angles with
/// [`ModelDescription::coordinates`]`(CoordinatesDescription::absolute())`.
///
/// # Errors
///
/// [`Error::Dimension`] when there are not as many lengths as joints.
///
/// # Examples
///
/// ```
/// use nullspace::model::planar::planar_chain;
/// use nullspace::model::description::CoordinatesDescription;
/// let model = planar_chain("RRR", &[1.0, 1.0, 1.0]).unwrap()
///     .coordinates(CoordinatesDescription::absolute())
///     .build().unwrap();
/// assert_eq!(model.nq(), 3);
/// ```
pub fn planar_chain(joints: &str, lengths: &[f64]) -> Result<ModelDescription> {
    let kinds: Vec<char> = joints.chars().collect();
    if kinds.len() != lengths.len() {
        return Err(Error::Dimension {
            what: format!("link lengths of the planar chain '{joints}'"),
            expected: kinds.len(),
            got: lengths.len(),
        });
    }
    let links = kinds
        .iter()
        .zip(lengths)
        .map(|(k, l)| PlanarLinkDescription::new(&k.to_string(), *l))
        .collect();
    let mut d = ModelDescription::new(format!("planar_{}", joints.to_lowercase()));
    d.planar = Some(PlanarDescription { links });
    Ok(d)
}

fn half(s: &Scalar) -> Scalar {
    match s {
        Scalar::Number(x) => Scalar::Number(x / 2.0),
        Scalar::Expr(e) => Scalar::Expr(format!("({e})/2")),
    }
}

/// Expands a planar description into links, joints and frames.
#[doc(hidden)]
pub fn expand(
    p: &PlanarDescription,
) -> Result<(
    Vec<LinkDescription>,
    Vec<JointDescription>,
    Vec<FrameDescription>,
)> {
    if p.links.is_empty() {
        return Err(Error::InvalidModel {
            element: "[planar]".into(),
            message: "needs at least one link".into(),
        });
    }
    let zero = Scalar::Number(0.0);
    let mut links = vec![LinkDescription::new("base")];
    let mut joints = Vec::new();
    let mut frames = Vec::new();
    let mut previous_length = zero.clone();
    for (i, l) in p.links.iter().enumerate() {
        let n = i + 1;
        let kind = match l.joint.as_str() {
            "R" | "r" | "revolute" => JointType::Revolute,
            "P" | "p" | "prismatic" => JointType::Prismatic,
            other => {
                return Err(Error::InvalidModel {
                    element: format!("[planar] link {n}"),
                    message: format!(
                        "joint = \"{other}\": expected \"revolute\" (R) or \"prismatic\" (P)"
                    ),
                });
            }
        };
        let parent = if i == 0 {
            "base".to_string()
        } else {
            format!("link{i}")
        };
        let mut j = JointDescription::new(format!("joint{n}"), kind, parent, format!("link{n}"));
        j.xyz = Some([previous_length.clone(), zero.clone(), zero.clone()]);
        j.axis = Some(if kind == JointType::Revolute {
            vec3([0.0, 0.0, 1.0])
        } else {
            vec3([1.0, 0.0, 0.0])
        });
        j.limits = l.limits.clone();
        joints.push(j);
        let izz = l.inertia.clone().unwrap_or(zero.clone());
        links.push(LinkDescription {
            name: format!("link{n}"),
            mass: l.mass.clone(),
            com: Some([
                l.com.clone().unwrap_or(zero.clone()),
                zero.clone(),
                zero.clone(),
            ]),
            inertia_rpy: None,
            inertia: Some([
                half(&izz),
                zero.clone(),
                zero.clone(),
                half(&izz),
                zero.clone(),
                izz,
            ]),
            line: None,
            ..Default::default()
        });
        let length = l.length.clone().unwrap_or(zero.clone());
        frames.push(FrameDescription {
            name: format!("link{n}_tip"),
            parent: format!("link{n}"),
            xyz: Some([length.clone(), zero.clone(), zero.clone()]),
            rpy: None,
        });
        previous_length = length;
    }
    let n = p.links.len();
    frames.push(FrameDescription {
        name: "ee".into(),
        parent: format!("link{n}"),
        xyz: Some([previous_length, zero.clone(), zero]),
        rpy: None,
    });
    Ok((links, joints, frames))
}
