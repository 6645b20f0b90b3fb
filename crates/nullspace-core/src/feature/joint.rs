//! Chosen joint coordinates, on any joint kind.
//!
//! On a model whose joints all have one degree of freedom (nq = nv) the coordinates `c` index
//! q, which is v:
//!
//! ```text
//! f = (q_c1, …, q_cm)             J = rows c1 … cm of the identity             J̇ q̇ = 0
//! e = f_d − f
//! ```
//!
//! On a model with a multi-DoF joint (spherical, free-flyer, planar) they index **v**
//! ([`Model::velocity_names`]), and a multi-DoF joint is selected whole: all its velocities,
//! in order. Per joint, with the value and the target in *posture coordinates* (nv numbers per
//! joint):
//!
//! | joint | posture coordinates f (nv) | target configuration `q_d` | error `e` | J rows |
//! |---|---|---|---|---|
//! | 1-DoF | θ | θ | `θ_d − θ` | `e_{idx_v}ᵀ` |
//! | spherical | rotation vector `r = log R` | `exp(r_d)` | `log(q⁻¹ ⊗ q_d)` (3) | its 3 velocity columns |
//! | free-flyer | `(x, y, z, r)` | `(x_d, y_d, z_d, exp(r_d))` | `log6(M(q)⁻¹ M(q_d))` (6) | its 6 columns |
//! | planar | `(x, y, θ)` | `(x_d, y_d, cos θ_d, sin θ_d)` | `log2(M(q)⁻¹ M(q_d))` (3) | its 3 columns |
//!
//! i.e. `e = difference(q, q_d)` ([`JointModel::difference`], Pinocchio's), the velocity
//! that reaches the target in unit time, `J` the joint's velocity columns (rows of the
//! identity in v) and `J̇ q̇ = 0`, so that CLIK's `v = J⁺ K e` steps along the geodesic toward
//! `q_d`. `J` is `−∂e/∂v` exactly along that geodesic (`difference(q ⊕ t e, q_d) = (1 − t) e`)
//! and at the target; elsewhere `∂e/∂v = −J_r⁻¹(e)`, which differs from `−J` by `O(|e|)`
//! (Solà, Deray, Atchuthan 2018, §4; Pinocchio's `dDifference`).
//!
//! Held as a constraint at a posture `f_r` ([`crate::constraints`]), the residual is
//! `h = −e = difference(q_r, q)` (`log(M_r⁻¹ M)` = `−log(M⁻¹ M_r)` exactly), zero at the
//! posture, with `A = J` (`∂h/∂v = J_r⁻¹(h)`, the identity at the posture). With bounds ([`crate::tasks::inequality`]) only 1-DoF joints are accepted:
//! a box in posture coordinates is not a box in v (the free-flyer's position is in world
//! axes, its velocity in the base frame), see [`Joint::check_bounded`].
//!
//! # Examples
//!
//! ```
//! use nullspace::feature::{Feature, Target, joint::Joint};
//! use nullspace::Data;
//! let d = nullspace::builtin::description("ur5").unwrap().description;
//! let model = d.floating_root().build().unwrap(); // q: 7 + 6, v: 6 + 6
//! let base = Joint { coordinates: (0..6).collect() };
//! let q = model.neutral();
//! let (data, mut e) = (Data::new(&model), [0.0; 6]);
//! // the base at (0, 0, 1) turned by 0.3 rad about z
//! let target = Target { vector: vec![0.0, 0.0, 1.0, 0.0, 0.0, 0.3], rotation: None };
//! base.error(&model, &data, &q, &[0.0; 6], &target, &mut e).unwrap();
//! assert!((e[2] - 1.0).abs() < 1e-12 && (e[5] - 0.3).abs() < 1e-12);
//! ```

use super::{Feature, Needs, Target};
use crate::data::Data;
use crate::model::{JointModel, Model};
use crate::{Error, Result};
use nalgebra::DMatrixViewMut;

/// Coordinates `q_c` (see the [module docs](self)).
///
/// ```
/// use nullspace::feature::{Feature, joint::Joint};
/// assert_eq!(Joint { coordinates: vec![0, 2] }.dim(), 2);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Indices into q (into v on a model with a multi-DoF joint).
    pub coordinates: Vec<usize>,
}

/// The joint whose velocities hold index `c`: `(joint index, idx_q, idx_v, model)`.
fn joint_of_velocity(model: &Model, c: usize) -> Option<(usize, usize, usize, JointModel)> {
    model
        .joints()
        .iter()
        .enumerate()
        .find(|(_, j)| c >= j.idx_v && c < j.idx_v + j.model.nv())
        .map(|(i, j)| (i, j.idx_q, j.idx_v, j.model))
}

impl Joint {
    /// Checks the coordinates against `model`: not empty, in range (below nq, or nv on a
    /// model with a multi-DoF joint), none twice, and every multi-DoF joint selected whole,
    /// its velocities in order. `what` names the feature in the message.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] for an index out of range, [`Error::InvalidArgument`] for an
    /// empty list, a repeated coordinate or a multi-DoF joint selected in part.
    ///
    /// ```
    /// use nullspace::feature::joint::Joint;
    /// let d = nullspace::builtin::description("ur5").unwrap().description;
    /// let model = d.floating_root().build().unwrap();
    /// assert!(Joint { coordinates: (0..6).collect() }.check(&model, "task 'base'").is_ok());
    /// let e = Joint { coordinates: vec![3, 4] }.check(&model, "task 'base'").unwrap_err();
    /// assert!(e.to_string().contains("whole"));
    /// ```
    pub fn check(&self, model: &Model, what: &str) -> Result<()> {
        let invalid = |message: &str| Error::invalid_argument(what, message);
        if self.coordinates.is_empty() {
            return Err(invalid("the coordinate list is empty"));
        }
        if !model.is_euclidean() {
            self.check_whole(model, what)?;
        }
        if let Some(c) = self.coordinates.iter().find(|&&c| c >= model.nq()) {
            return Err(Error::out_of_range(
                what,
                format!("coordinate index {c} is out of range (nq = {})", model.nq()),
            ));
        }
        let mut seen = self.coordinates.clone();
        seen.sort_unstable();
        seen.dedup();
        if seen.len() != self.coordinates.len() {
            return Err(invalid("a coordinate appears twice"));
        }
        Ok(())
    }

    /// On a model with a multi-DoF joint: indices into v, each multi-DoF joint whole.
    fn check_whole(&self, model: &Model, what: &str) -> Result<()> {
        let coordinates = &self.coordinates;
        let mut k = 0;
        while let Some(&c) = coordinates.get(k) {
            let Some((i, _, idx_v, jm)) = joint_of_velocity(model, c) else {
                return Err(Error::out_of_range(
                    what,
                    format!(
                        "velocity index {c} is out of range (nv = {}; on a model with a \
                         multi-DoF joint the coordinates of a joint task index v)",
                        model.nv()
                    ),
                ));
            };
            let nv = jm.nv();
            if nv > 1 {
                let whole = (0..nv).all(|r| coordinates.get(k + r) == Some(&(idx_v + r)));
                if !whole {
                    let name = model.joints().get(i).map(|j| j.name.as_str()).unwrap_or("");
                    return Err(Error::invalid_argument(
                        what,
                        format!(
                            "the {} joint '{name}' must be selected whole: its {nv} velocities \
                             {idx_v}..{} in order (its posture error is difference(q, q_d), a \
                             {nv}-vector)",
                            jm.as_str(),
                            idx_v + nv
                        ),
                    ));
                }
            }
            k += nv.max(1);
        }
        Ok(())
    }

    /// Checks that the coordinates can take bounds: each of a 1-DoF joint (on any model).
    ///
    /// # Errors
    ///
    /// [`Error::Unsupported`] naming the multi-DoF joint: a box in its posture coordinates
    /// is not a box in its velocities (its rows `K (f_min − f) ≤ J v` would not be
    /// `∂f/∂v`), so it is refused rather than approximated.
    ///
    /// ```
    /// use nullspace::feature::joint::Joint;
    /// let d = nullspace::builtin::description("ur5").unwrap().description;
    /// let model = d.floating_root().build().unwrap();
    /// assert!(Joint { coordinates: vec![6, 8] }.check_bounded(&model, "limits").is_ok());
    /// assert!(Joint { coordinates: (0..6).collect() }.check_bounded(&model, "limits").is_err());
    /// ```
    pub fn check_bounded(&self, model: &Model, what: &str) -> Result<()> {
        if model.is_euclidean() {
            return Ok(());
        }
        let multi = self
            .coordinates
            .iter()
            .find_map(|&c| joint_of_velocity(model, c).filter(|(_, _, _, jm)| jm.nv() > 1));
        match multi {
            None => Ok(()),
            Some((i, _, _, jm)) => {
                let name = model.joints().get(i).map(|j| j.name.as_str()).unwrap_or("");
                Err(Error::unsupported(
                    what,
                    format!(
                        "bounds on the {} joint '{name}': a box in its posture coordinates is \
                         not a box in its velocities; bound its 1-DoF joints, or hold frames \
                         of it with bounded point or plane tasks",
                        jm.as_str()
                    ),
                ))
            }
        }
    }
}

impl Feature for Joint {
    fn dim(&self) -> usize {
        self.coordinates.len()
    }
    fn needs(&self) -> Needs {
        Needs::NOTHING
    }
    fn value(&mut self, model: &Model, _data: &Data, q: &[f64], out: &mut [f64]) -> Result<()> {
        if model.is_euclidean() {
            for (o, &c) in out.iter_mut().zip(&self.coordinates) {
                *o = q.get(c).copied().unwrap_or(0.0);
            }
            return Ok(());
        }
        for_each_joint(model, &self.coordinates, |r, idx_q, jm| {
            let qj = q.get(idx_q..idx_q + jm.nq()).unwrap_or(&[]);
            if let Some(vals) = out.get_mut(r..r + jm.nv()) {
                posture_from_configuration(jm, qj, vals);
            }
        });
        Ok(())
    }
    fn jacobian(
        &mut self,
        _model: &Model,
        _data: &mut Data,
        _q: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        // the coordinates are velocity indices on every model (q = v on Euclidean ones)
        out.fill(0.0);
        for (r, &c) in self.coordinates.iter().enumerate() {
            if let Some(x) = out.get_mut((r, c)) {
                *x = 1.0;
            }
        }
        Ok(())
    }
    fn drift(
        &mut self,
        _model: &Model,
        _data: &Data,
        _q: &[f64],
        _v: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        out.iter_mut().for_each(|o| *o = 0.0);
        Ok(())
    }
    fn jacobian_rate(
        &mut self,
        _model: &Model,
        _data: &mut Data,
        _q: &[f64],
        _v: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        out.fill(0.0);
        Ok(())
    }
    fn error(
        &self,
        model: &Model,
        _data: &Data,
        q: &[f64],
        value: &[f64],
        target: &Target,
        out: &mut [f64],
    ) -> Result<()> {
        if model.is_euclidean() {
            for ((o, t), v) in out.iter_mut().zip(&target.vector).zip(value) {
                *o = t - v;
            }
            return Ok(());
        }
        for_each_joint(model, &self.coordinates, |r, idx_q, jm| {
            let (nq, nv) = (jm.nq(), jm.nv());
            let qj = q.get(idx_q..idx_q + nq).unwrap_or(&[]);
            if let (Some(t), Some(es)) = (target.vector.get(r..r + nv), out.get_mut(r..r + nv)) {
                let mut qd = [0.0; 7];
                configuration_from_posture(jm, t, &mut qd);
                jm.difference(qj, qd.get(..nq).unwrap_or(&[]), es);
            }
        });
        Ok(())
    }
}

/// Calls `f(row, idx_q, joint)` once per joint the coordinates select (checked by
/// [`Joint::check`]: multi-DoF joints whole), `row` its first row. Does not allocate.
fn for_each_joint(
    model: &Model,
    coordinates: &[usize],
    mut f: impl FnMut(usize, usize, JointModel),
) {
    let mut r = 0;
    while let Some(&c) = coordinates.get(r) {
        let Some((_, idx_q, _, jm)) = joint_of_velocity(model, c) else {
            return;
        };
        f(r, idx_q, jm);
        r += jm.nv().max(1);
    }
}

/// `q_d` of one joint (length nq) from its posture coordinates `p` (length nv): the table
/// of the [module docs](self).
///
/// ```
/// use nullspace::model::JointModel;
/// use nullspace::feature::joint::configuration_from_posture;
/// let mut q = [0.0; 4];
/// configuration_from_posture(JointModel::Planar, &[1.0, 2.0, std::f64::consts::FRAC_PI_2], &mut q);
/// assert!((q[0] - 1.0).abs() < 1e-15 && q[2].abs() < 1e-15 && (q[3] - 1.0).abs() < 1e-15);
/// ```
pub fn configuration_from_posture(joint: JointModel, p: &[f64], out: &mut [f64]) {
    let identity = [0.0, 0.0, 0.0, 1.0];
    let at = |i: usize| p.get(i).copied().unwrap_or(0.0);
    match joint {
        JointModel::Spherical => JointModel::Spherical.integrate(&identity, p, out),
        JointModel::FreeFlyer => {
            for (o, x) in out.iter_mut().zip(p.iter()).take(3) {
                *o = *x;
            }
            if let Some(oq) = out.get_mut(3..7) {
                JointModel::Spherical.integrate(&identity, p.get(3..).unwrap_or(&[]), oq);
            }
        }
        JointModel::Planar => {
            let (s, c) = at(2).sin_cos();
            for (o, x) in out.iter_mut().zip([at(0), at(1), c, s]) {
                *o = x;
            }
        }
        _ => {
            for (o, x) in out.iter_mut().zip(p) {
                *o = *x;
            }
        }
    }
}

/// The posture coordinates of one joint's configuration `q` (inverse of
/// [`configuration_from_posture`], rotation vectors on the shortest arc).
///
/// ```
/// use nullspace::model::JointModel;
/// use nullspace::feature::joint::{configuration_from_posture, posture_from_configuration};
/// let (mut q, mut p) = ([0.0; 7], [0.0; 6]);
/// configuration_from_posture(JointModel::FreeFlyer, &[0.1, 0.2, 0.3, 0.4, -0.5, 0.6], &mut q);
/// posture_from_configuration(JointModel::FreeFlyer, &q, &mut p);
/// assert!((p[4] + 0.5).abs() < 1e-12 && (p[2] - 0.3).abs() < 1e-15);
/// ```
pub fn posture_from_configuration(joint: JointModel, q: &[f64], out: &mut [f64]) {
    let identity = [0.0, 0.0, 0.0, 1.0];
    let at = |i: usize| q.get(i).copied().unwrap_or(0.0);
    match joint {
        JointModel::Spherical => JointModel::Spherical.difference(&identity, q, out),
        JointModel::FreeFlyer => {
            for (o, x) in out.iter_mut().zip(q.iter()).take(3) {
                *o = *x;
            }
            if let Some(or) = out.get_mut(3..6) {
                JointModel::Spherical.difference(&identity, q.get(3..).unwrap_or(&[]), or);
            }
        }
        JointModel::Planar => {
            for (o, x) in out.iter_mut().zip([at(0), at(1), at(3).atan2(at(2))]) {
                *o = x;
            }
        }
        _ => {
            for (o, x) in out.iter_mut().zip(q) {
                *o = *x;
            }
        }
    }
}

/// The velocity indices a joint feature names on a model with a multi-DoF joint: a joint's
/// name selects all its velocities, a velocity name ([`Model::velocity_names`], e.g.
/// `root_joint.wz`, or a 1-DoF joint's name) one; `None` selects every velocity.
///
/// # Errors
///
/// [`crate::Error::UnknownName`] listing the joints and velocities.
///
/// ```
/// use nullspace::feature::joint::velocity_indices;
/// let d = nullspace::builtin::description("ur5").unwrap().description;
/// let model = d.floating_root().build().unwrap();
/// let names = ["root_joint".to_string(), "elbow_joint".to_string()];
/// assert_eq!(velocity_indices(&model, Some(&names)).unwrap(), vec![0, 1, 2, 3, 4, 5, 8]);
/// assert_eq!(velocity_indices(&model, None).unwrap().len(), 12);
/// ```
pub fn velocity_indices(model: &Model, names: Option<&[String]>) -> Result<Vec<usize>> {
    let Some(names) = names else {
        return Ok((0..model.nv()).collect());
    };
    let velocities = model.velocity_names();
    let mut out = Vec::new();
    for n in names {
        if let Some(j) = model.joints().iter().find(|j| &j.name == n) {
            out.extend(j.idx_v..j.idx_v + j.model.nv());
        } else if let Some(i) = velocities.iter().position(|v| v == n) {
            out.push(i);
        } else {
            let mut known: Vec<String> = model.joints().iter().map(|j| j.name.clone()).collect();
            known.extend(velocities.iter().filter(|v| v.contains('.')).cloned());
            return Err(Error::UnknownName {
                kind: "joint or velocity",
                name: n.clone(),
                known,
            });
        }
    }
    Ok(out)
}
