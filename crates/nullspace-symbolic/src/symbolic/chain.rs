//! The robot in closed form: placements, Jacobians, inertia matrix, Coriolis and gravity
//! terms as polynomials in the coordinates, rates and named parameters.
//!
//! Built from the model's description (so that `l1`, `m2`, `d` stay names) and its
//! coordinate map `θ = T q + θ0` (absolute angles too). Per joint, `parent_from_child =
//! origin · motion(θ)`, with `motion` the rotation `R(u, θ) = cos θ I + sin θ [u]× +
//! (1 − cos θ) u uᵀ` about the unit axis u, or the translation `θ u`. Then
//! (Siciliano et al. 2009, §3.1 and §7.2):
//!
//! * linear Jacobian of a point `p(q)`: `Jv = ∂p/∂q`, by differentiation;
//! * angular Jacobian: `Jω = Σ_j ẑ_j T_j` over the revolute joints above the link, ẑ_j the
//!   world axis of joint j and `T_j` its row of T;
//! * `B(q) = Σ_links m Jvcᵀ Jvc + Jωᵀ R I_c Rᵀ Jω + Tᵀ diag(armature) T` (c the centre of
//!   mass, I_c the inertia about it in link axes);
//! * `c(q, q̇)ᵢ = Σⱼₖ Γᵢⱼₖ q̇ⱼ q̇ₖ`, `Γᵢⱼₖ = ½ (∂Bᵢⱼ/∂qₖ + ∂Bᵢₖ/∂qⱼ − ∂Bⱼₖ/∂qᵢ)`;
//! * `g(q) = ∂U/∂q`, `U = −Σ m g₀ᵀ p_c` (g₀ the gravity vector).
//!
//! Joint kinds: revolute, continuous, prismatic, fixed (and locked joints, fixed at their
//! value). Joint origins' `rpy` and axes must be numbers; lengths, masses, centres of mass
//! and inertias may be expressions over the parameters.
//!
//! # Examples
//!
//! ```
//! use nullspace::symbolic::chain::{Chain, christoffel};
//! use nullspace::symbolic::poly::{Atom, Poly, Symbols};
//! let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
//! let model = &input.model;
//! let parameters: Vec<(String, f64)> =
//!     model.parameters().iter().map(|(k, v)| (k.clone(), *v)).collect();
//! let mut symbols = Symbols::new(model.nq(), &parameters);
//! let chain = Chain::new(model, &mut symbols).unwrap();
//! let p = |name: &str| Poly::atom(Atom::Parameter(symbols.parameter(name).unwrap()));
//! let q2 = Poly::atom(Atom::Coordinate(1));
//! // the exam's B = diag(I1 + I2 + m2 (q2 − d)², m2)
//! let b = chain.inertia_matrix(&symbols).unwrap();
//! let b11 = p("I1").add(&p("I2")).add(&p("m2").mul(&q2.sub(&p("d")).pow(2)));
//! assert_eq!(b.entries, vec![b11, Poly::zero(), Poly::zero(), p("m2")]);
//! // c = (2 m2 (q2 − d) q̇1 q̇2, −m2 (q2 − d) q̇1²)
//! let (c, _) = christoffel(&b, &symbols).unwrap();
//! let (v1, v2) = (Poly::atom(Atom::Rate(0)), Poly::atom(Atom::Rate(1)));
//! let m2_q2_d = p("m2").mul(&q2.sub(&p("d")));
//! assert_eq!(c[0], m2_q2_d.mul(&v1).mul(&v2).scale(2.0));
//! assert_eq!(c[1], m2_q2_d.mul(&v1).mul(&v1).scale(-1.0));
//! ```

use super::convert::{Name, to_poly};
use super::matrix::Matrix;
use super::poly::{AngleVar, Atom, Poly, Symbols, snap};
use crate::expr::Expr;
use crate::model::Model;
use crate::model::description::{JointType, Scalar, Vec3};
use crate::spatial::rotation_from_rpy;
use crate::{Error, Result};
use std::collections::HashMap;

type V3 = [Poly; 3];
type M3 = [[Poly; 3]; 3];

fn zero3() -> V3 {
    [Poly::zero(), Poly::zero(), Poly::zero()]
}

fn identity3() -> M3 {
    let mut r: M3 = Default::default();
    for (i, row) in r.iter_mut().enumerate() {
        row[i] = Poly::constant(1.0);
    }
    r
}

fn mat_mul(a: &M3, b: &M3) -> M3 {
    let mut r: M3 = Default::default();
    for i in 0..3 {
        for j in 0..3 {
            let mut acc = Poly::zero();
            for k in 0..3 {
                if !a[i][k].is_zero() && !b[k][j].is_zero() {
                    acc = acc.add(&a[i][k].mul(&b[k][j]));
                }
            }
            r[i][j] = acc;
        }
    }
    r
}

fn mat_vec(a: &M3, v: &V3) -> V3 {
    let mut r = zero3();
    for i in 0..3 {
        for k in 0..3 {
            if !a[i][k].is_zero() && !v[k].is_zero() {
                r[i] = r[i].add(&a[i][k].mul(&v[k]));
            }
        }
    }
    r
}

fn numeric_m3(m: &nalgebra::Matrix3<f64>) -> M3 {
    let mut r: M3 = Default::default();
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = Poly::constant(snap(m[(i, j)]));
        }
    }
    r
}

/// A placement in closed form: `x_world = rotation · x_local + translation`, each entry a
/// polynomial.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::chain::{Chain, Placement};
/// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
/// let model = &input.model; // the RP robot: q1 an angle, q2 a length
/// let parameters: Vec<(String, f64)> =
///     model.parameters().iter().map(|(k, v)| (k.clone(), *v)).collect();
/// let mut symbols = Symbols::new(model.nq(), &parameters);
/// let chain = Chain::new(model, &mut symbols).unwrap();
/// let zero = [Poly::zero(), Poly::zero(), Poly::zero()];
/// let ee = Placement {
///     rotation: chain.rotation("ee").unwrap(),
///     translation: chain.point("ee", &zero).unwrap(),
/// };
/// let (_, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
/// assert_eq!(ee.rotation[0][0], c1);
/// assert_eq!(ee.translation[0], Poly::atom(Atom::Coordinate(1)).mul(&c1)); // x = q2 c1
/// ```
#[derive(Debug, Clone)]
pub struct Placement {
    /// World rotation.
    pub rotation: M3,
    /// World position.
    pub translation: V3,
}

/// A link in closed form.
#[derive(Debug, Clone)]
struct Link {
    name: String,
    placement: Placement,
    /// Angular Jacobian, 3 rows of nq polynomials.
    angular: [Vec<Poly>; 3],
    mass: Poly,
    com: V3,
    /// Inertia about the centre of mass, link axes.
    inertia: M3,
}

/// A named frame: a link and a placement in it.
#[derive(Debug, Clone)]
struct FrameRef {
    link: usize,
    rotation: M3,
    translation: V3,
}

/// The closed-form robot: every link's world placement and angular Jacobian, its mass,
/// centre of mass and inertia, as polynomials (see the module docs for the equations).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::chain::Chain;
/// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
/// let model = &input.model; // the RP robot: q1 an angle, q2 a length
/// let parameters: Vec<(String, f64)> =
///     model.parameters().iter().map(|(k, v)| (k.clone(), *v)).collect();
/// let mut symbols = Symbols::new(model.nq(), &parameters);
/// let chain = Chain::new(model, &mut symbols).unwrap();
/// let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
/// let q2 = Poly::atom(Atom::Coordinate(1));
/// let zero = [Poly::zero(), Poly::zero(), Poly::zero()];
/// let p = chain.point("ee", &zero).unwrap();
/// assert_eq!(p, [q2.mul(&c1), q2.mul(&s1), Poly::zero()]);
/// // the exam's constraint Jacobian A = ∂(x)/∂q = [−q2 s1, c1]
/// let a = chain.jacobian(&p[..1], &symbols);
/// assert_eq!(a.entries, vec![q2.mul(&s1).scale(-1.0), c1]);
/// ```
#[derive(Debug, Clone)]
pub struct Chain {
    links: Vec<Link>,
    frames: HashMap<String, FrameRef>,
    gravity: [f64; 3],
    /// `Tᵀ diag(armature) T` terms: (joint row of T, armature).
    armature: Vec<(Vec<f64>, Poly)>,
    nq: usize,
}

/// Converts a model scalar (a number, or an expression over the parameters of `symbols`)
/// to a polynomial; `what` names the field in an error.
///
/// # Errors
///
/// [`Error::InvalidArgument`] naming `what()`: a syntax error, an unknown name, or an
/// expression outside the symbolic path ([`super::convert::to_poly`]).
///
/// # Examples
///
/// ```
/// use nullspace::model::description::Scalar;
/// use nullspace::symbolic::chain::scalar;
/// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
/// let mut symbols = Symbols::new(1, &[("m".to_string(), 1.0), ("l".to_string(), 2.0)]);
/// let what = || "link 'link1' inertia".to_string();
/// let i = scalar(&Scalar::Expr("m*l^2/12".into()), &mut symbols, &what).unwrap();
/// let (m, l) = (Poly::atom(Atom::Parameter(0)), Poly::atom(Atom::Parameter(1)));
/// assert_eq!(i, m.mul(&l).mul(&l).scale(1.0 / 12.0));
/// assert_eq!(scalar(&Scalar::Number(0.5), &mut symbols, &what).unwrap(), Poly::constant(0.5));
/// let err = scalar(&Scalar::Expr("sqrt(m)".into()), &mut symbols, &what).unwrap_err();
/// assert!(err.to_string().contains("link 'link1' inertia"), "{err}");
/// ```
pub fn scalar(s: &Scalar, symbols: &mut Symbols, what: &dyn Fn() -> String) -> Result<Poly> {
    match s {
        Scalar::Number(x) => Ok(Poly::constant(*x)),
        Scalar::Expr(text) => {
            let e = Expr::parse(text).map_err(|err| Error::InvalidArgument {
                what: what(),
                message: format!("\"{}\": {err}", crate::expr::excerpt(text)),
            })?;
            let names: Vec<String> = symbols.parameter_names.clone();
            let resolve = |n: &str| names.iter().position(|p| p == n).map(Name::Parameter);
            to_poly(&e, symbols, &resolve).map_err(|m| Error::InvalidArgument {
                what: what(),
                message: format!("\"{}\": {m}", crate::expr::excerpt(text)),
            })
        }
    }
}

/// Three model scalars (zeros when absent).
pub(crate) fn vec3(
    v: &Option<Vec3>,
    symbols: &mut Symbols,
    what: &dyn Fn() -> String,
) -> Result<V3> {
    let mut out = zero3();
    if let Some(v) = v {
        for i in 0..3 {
            out[i] = scalar(&v[i], symbols, &|| format!("{}[{i}]", what()))?;
        }
    }
    Ok(out)
}

fn numeric3(
    v: &Option<Vec3>,
    symbols: &mut Symbols,
    what: &dyn Fn() -> String,
) -> Result<[f64; 3]> {
    let p = vec3(v, symbols, what)?;
    let mut out = [0.0; 3];
    for i in 0..3 {
        out[i] = p[i].as_constant().ok_or_else(|| Error::Unsupported {
            what: what(),
            message: "must be a number for the symbolic path (an angle or axis that depends on a parameter is not supported)".into(),
        })?;
    }
    Ok(out)
}

impl Chain {
    /// The closed form of a model, its parameters taken from `symbols` (build them with the
    /// model's [`crate::model::Model::parameters`]; new angle forms are interned there).
    ///
    /// Per joint `parent_from_child = origin · motion(θ)`, `θ = T_j q + θ0_j`, composed from
    /// the root; fixed and locked joints are constant.
    ///
    /// # Errors
    ///
    /// [`Error::Unsupported`]: a joint origin's `rpy`, an axis or an inertia's `rpy` that is
    /// not a number, or a joint other than revolute and prismatic; [`Error::InvalidArgument`]:
    /// an expression that does not convert; [`Error::InvalidModel`]: links that do not form
    /// a tree; [`Error::OutOfRange`]: the time budget of `symbols` spent.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::chain::Chain;
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// // the exam's 3R robot in absolute angles: θ1 = q1, θ2 = q2 − q1, θ3 = q3 − q2
    /// let ex1 = nullspace::io::derive_input::load("builtin:ex1", &[]).unwrap();
    /// let parameters: Vec<(String, f64)> =
    ///     ex1.model.parameters().iter().map(|(k, v)| (k.clone(), *v)).collect();
    /// let mut symbols = Symbols::new(3, &parameters);
    /// let chain = Chain::new(&ex1.model, &mut symbols).unwrap();
    /// let zero = [Poly::zero(), Poly::zero(), Poly::zero()];
    /// let x = chain.point("ee", &zero).unwrap()[0].clone();
    /// // x = l1 c1 + l2 c2 + l3 c3: the relative angles' sums collapse in the canonical form
    /// let mut expected = Poly::zero();
    /// for i in 0..3 {
    ///     let l = Poly::atom(Atom::Parameter(symbols.parameter(&format!("l{}", i + 1)).unwrap()));
    ///     let (_, c) = symbols.sin_cos(&[(2 * i as u32, 1.0)], 0.0);
    ///     expected = expected.add(&l.mul(&c));
    /// }
    /// assert_eq!(x, expected);
    /// ```
    pub fn new(model: &Model, symbols: &mut Symbols) -> Result<Self> {
        if let Some(j) = model.joints().iter().find(|j| !j.model.is_euclidean()) {
            return Err(multi_dof_refused(&j.name, j.kind));
        }
        let desc = model.description();
        let (link_descs, joint_descs, frame_descs) = match &desc.planar {
            Some(p) => {
                let (l, j, mut f) = crate::model::planar::expand(p)?;
                f.extend(desc.frames.iter().cloned());
                (l, j, f)
            }
            None => (desc.links.clone(), desc.joints.clone(), desc.frames.clone()),
        };
        let nq = model.nq();
        let map = model.coordinates();
        let joint_row: HashMap<&str, usize> = model
            .joints()
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.as_str(), i))
            .collect();
        let link_index: HashMap<&str, usize> = link_descs
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let parent_joint = parent_joints(link_descs.len(), &joint_descs, &link_index);
        let order = link_order(&link_descs, &joint_descs, &link_index, &parent_joint)?;
        let mut links: Vec<Option<Link>> = vec![None; link_descs.len()];
        let mut armature = Vec::new();
        for &li in &order {
            let l = &link_descs[li];
            let (placement, angular) = match parent_joint[li] {
                None => (
                    Placement {
                        rotation: identity3(),
                        translation: zero3(),
                    },
                    [
                        vec![Poly::zero(); nq],
                        vec![Poly::zero(); nq],
                        vec![Poly::zero(); nq],
                    ],
                ),
                Some(ji) => {
                    let j = &joint_descs[ji];
                    let jel = |f: &str| format!("joint '{}' {f}", j.name);
                    let parent = link_index
                        .get(j.parent.as_str())
                        .and_then(|&p| links[p].as_ref())
                        .ok_or_else(|| Error::InvalidModel {
                            element: jel(""),
                            message: "parent link not found".into(),
                        })?;
                    let xyz = vec3(&j.xyz, symbols, &|| jel("xyz"))?;
                    let rpy = numeric3(&j.rpy, symbols, &|| jel("rpy"))?;
                    let origin_r = numeric_m3(&rotation_from_rpy(rpy[0], rpy[1], rpy[2]));
                    let u = unit_axis(j, symbols, &jel)?;
                    let (form, offset) =
                        joint_angle(j, joint_row.get(j.name.as_str()), map, nq, desc);
                    let origin = joint_origin(&parent.placement, &origin_r, &xyz);
                    let mut angular = parent.angular.clone();
                    let (rotation, translation) =
                        joint_motion(j, desc, symbols, &u, (&form, offset), origin, &mut angular)?;
                    if let Some(a) = &j.armature {
                        let row = joint_row.get(j.name.as_str());
                        armature.extend(joint_armature(a, row, map, nq, symbols, &jel)?);
                    }
                    (
                        Placement {
                            rotation,
                            translation,
                        },
                        angular,
                    )
                }
            };
            let (mass, com, inertia) = link_inertia(l, symbols)?;
            symbols.check_time("the placements")?;
            links[li] = Some(Link {
                name: l.name.clone(),
                placement,
                angular,
                mass,
                com,
                inertia,
            });
        }
        let links: Vec<Link> = links.into_iter().flatten().collect();
        let frames = chain_frames(&links, &frame_descs, &link_descs, &link_index, symbols)?;
        let g = model.gravity();
        Ok(Chain {
            links,
            frames,
            gravity: [g.x, g.y, g.z],
            armature,
            nq,
        })
    }

    fn frame(&self, name: &str) -> Result<&FrameRef> {
        self.frames.get(name).ok_or_else(|| Error::UnknownName {
            kind: "frame",
            name: name.into(),
            known: {
                let mut k: Vec<String> = self.frames.keys().cloned().collect();
                k.sort();
                k
            },
        })
    }

    /// World position of a point given in a frame's coordinates:
    /// `p = R_link (t_frame + R_frame x) + p_link`.
    ///
    /// # Errors
    ///
    /// [`Error::UnknownName`] for a frame that is neither a link nor a named frame.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::chain::Chain;
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
    /// let model = &input.model; // the RP robot: q1 an angle, q2 a length
    /// let parameters: Vec<(String, f64)> =
    ///     model.parameters().iter().map(|(k, v)| (k.clone(), *v)).collect();
    /// let mut symbols = Symbols::new(model.nq(), &parameters);
    /// let chain = Chain::new(model, &mut symbols).unwrap();
    /// let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
    /// let q2 = Poly::atom(Atom::Coordinate(1));
    /// let d = Poly::atom(Atom::Parameter(symbols.parameter("d").unwrap()));
    /// // the centre of mass of link 2, d behind the end-effector: (q2 − d) (c1, s1)
    /// let com = chain.point("ee", &[d.scale(-1.0), Poly::zero(), Poly::zero()]).unwrap();
    /// assert_eq!(com[0], q2.sub(&d).mul(&c1));
    /// assert_eq!(com[1], q2.sub(&d).mul(&s1));
    /// assert!(chain.point("nowhere", &com).is_err());
    /// ```
    pub fn point(&self, frame: &str, point: &V3) -> Result<V3> {
        let f = self.frame(frame)?;
        let l = &self.links[f.link];
        let local = [
            f.translation[0].add(&mat_vec(&f.rotation, point)[0]),
            f.translation[1].add(&mat_vec(&f.rotation, point)[1]),
            f.translation[2].add(&mat_vec(&f.rotation, point)[2]),
        ];
        let d = mat_vec(&l.placement.rotation, &local);
        Ok([
            l.placement.translation[0].add(&d[0]),
            l.placement.translation[1].add(&d[1]),
            l.placement.translation[2].add(&d[2]),
        ])
    }

    /// World rotation of a frame, `R_link R_frame`.
    ///
    /// # Errors
    ///
    /// [`Error::UnknownName`] for an unknown frame.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::chain::Chain;
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
    /// let model = &input.model; // the RP robot: q1 an angle, q2 a length
    /// let parameters: Vec<(String, f64)> =
    ///     model.parameters().iter().map(|(k, v)| (k.clone(), *v)).collect();
    /// let mut symbols = Symbols::new(model.nq(), &parameters);
    /// let chain = Chain::new(model, &mut symbols).unwrap();
    /// let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
    /// // Rz(q1): the prismatic joint does not rotate
    /// let r = chain.rotation("ee").unwrap();
    /// assert_eq!((&r[0][0], &r[0][1], &r[1][0]), (&c1, &s1.scale(-1.0), &s1));
    /// assert_eq!(r[2][2], Poly::constant(1.0));
    /// ```
    pub fn rotation(&self, frame: &str) -> Result<M3> {
        let f = self.frame(frame)?;
        Ok(mat_mul(&self.links[f.link].placement.rotation, &f.rotation))
    }

    /// Angular Jacobian (3 × nq) of a frame, world axes: `Jω = Σ_j ẑ_j T_j` over the
    /// revolute joints above it (`ω = Jω q̇`).
    ///
    /// # Errors
    ///
    /// [`Error::UnknownName`] for an unknown frame.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::chain::Chain;
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
    /// let model = &input.model; // the RP robot: q1 an angle, q2 a length
    /// let parameters: Vec<(String, f64)> =
    ///     model.parameters().iter().map(|(k, v)| (k.clone(), *v)).collect();
    /// let mut symbols = Symbols::new(model.nq(), &parameters);
    /// let chain = Chain::new(model, &mut symbols).unwrap();
    /// // ω = q̇1 about z: only the revolute joint turns the end-effector
    /// let jw = chain.angular_jacobian("ee").unwrap();
    /// assert_eq!((jw.rows, jw.cols), (3, 2));
    /// assert_eq!(jw.at(2, 0), &Poly::constant(1.0));
    /// assert!(jw.at(2, 1).is_zero() && jw.at(0, 0).is_zero());
    /// ```
    pub fn angular_jacobian(&self, frame: &str) -> Result<Matrix> {
        let f = self.frame(frame)?;
        let mut m = Matrix::zeros(3, self.nq);
        for r in 0..3 {
            for k in 0..self.nq {
                *m.at_mut(r, k) = self.links[f.link].angular[r][k].clone();
            }
        }
        Ok(m)
    }

    /// `∂f/∂q` of a vector of polynomials (`len(f) × nq`), `Jᵣₖ = ∂fᵣ/∂qₖ`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::chain::Chain;
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
    /// let model = &input.model; // the RP robot: q1 an angle, q2 a length
    /// let parameters: Vec<(String, f64)> =
    ///     model.parameters().iter().map(|(k, v)| (k.clone(), *v)).collect();
    /// let mut symbols = Symbols::new(model.nq(), &parameters);
    /// let chain = Chain::new(model, &mut symbols).unwrap();
    /// let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
    /// let q2 = Poly::atom(Atom::Coordinate(1));
    /// let zero = [Poly::zero(), Poly::zero(), Poly::zero()];
    /// let p = chain.point("ee", &zero).unwrap();
    /// // J = [−q2 s1  c1; q2 c1  s1]
    /// let j = chain.jacobian(&p[..2], &symbols);
    /// assert_eq!(j.entries, vec![q2.mul(&s1).scale(-1.0), c1.clone(), q2.mul(&c1), s1]);
    /// ```
    pub fn jacobian(&self, f: &[Poly], symbols: &Symbols) -> Matrix {
        let mut m = Matrix::zeros(f.len(), self.nq);
        for (r, fr) in f.iter().enumerate() {
            for k in 0..self.nq {
                *m.at_mut(r, k) = symbols.derivative(fr, k);
            }
        }
        m
    }

    /// The first moment of mass of the whole robot, `Σ m p_c` (world axes), and its total
    /// mass `Σ m`: the centre of mass is their quotient.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] when a product is over the budget of `symbols`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::chain::Chain;
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
    /// let model = &input.model; // the RP robot: q1 an angle, q2 a length
    /// let parameters: Vec<(String, f64)> =
    ///     model.parameters().iter().map(|(k, v)| (k.clone(), *v)).collect();
    /// let mut symbols = Symbols::new(model.nq(), &parameters);
    /// let chain = Chain::new(model, &mut symbols).unwrap();
    /// let (_, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
    /// let p = |name: &str| Poly::atom(Atom::Parameter(symbols.parameter(name).unwrap()));
    /// let q2 = Poly::atom(Atom::Coordinate(1));
    /// // link 1's centre of mass is on the axis: the moment is m2 (q2 − d) (c1, s1)
    /// let (moment, total) = chain.center_of_mass(&symbols).unwrap();
    /// assert_eq!(total, p("m1").add(&p("m2")));
    /// assert_eq!(moment[0], p("m2").mul(&q2.sub(&p("d"))).mul(&c1));
    /// ```
    pub fn center_of_mass(&self, symbols: &Symbols) -> Result<(V3, Poly)> {
        let mut total = Poly::zero();
        let mut moment = zero3();
        for l in &self.links {
            if l.mass.is_zero() {
                continue;
            }
            let c = self.link_com(l);
            for i in 0..3 {
                moment[i] =
                    moment[i].add(&c[i].mul_checked(&l.mass, symbols, "the centre of mass")?);
            }
            total = total.add(&l.mass);
        }
        Ok((moment, total))
    }

    fn link_com(&self, l: &Link) -> V3 {
        let d = mat_vec(&l.placement.rotation, &l.com);
        [
            l.placement.translation[0].add(&d[0]),
            l.placement.translation[1].add(&d[1]),
            l.placement.translation[2].add(&d[2]),
        ]
    }

    /// The inertia matrix B(q) (nq × nq), the kinetic energy `T = ½ q̇ᵀ B q̇`:
    /// `B = Σ_links m Jvcᵀ Jvc + Jωᵀ R I_c Rᵀ Jω`, plus `Tᵀ diag(armature) T`.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] when an expression is over the budget of `symbols` or the
    /// time is spent.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::chain::Chain;
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
    /// let model = &input.model; // the RP robot: q1 an angle, q2 a length
    /// let parameters: Vec<(String, f64)> =
    ///     model.parameters().iter().map(|(k, v)| (k.clone(), *v)).collect();
    /// let mut symbols = Symbols::new(model.nq(), &parameters);
    /// let chain = Chain::new(model, &mut symbols).unwrap();
    /// let p = |name: &str| Poly::atom(Atom::Parameter(symbols.parameter(name).unwrap()));
    /// let q2 = Poly::atom(Atom::Coordinate(1));
    /// // B = diag(I1 + I2 + m2 (q2 − d)², m2)
    /// let b = chain.inertia_matrix(&symbols).unwrap();
    /// assert_eq!(b.at(0, 0), &p("I1").add(&p("I2")).add(&p("m2").mul(&q2.sub(&p("d")).pow(2))));
    /// assert_eq!(b.at(1, 1), &p("m2"));
    /// assert!(b.at(0, 1).is_zero() && b.at(1, 0).is_zero());
    /// ```
    pub fn inertia_matrix(&self, symbols: &Symbols) -> Result<Matrix> {
        let what = "B(q)";
        let n = self.nq;
        let mut b = Matrix::zeros(n, n);
        for l in &self.links {
            if l.mass.is_zero() && l.inertia.iter().flatten().all(|p| p.is_zero()) {
                continue;
            }
            let c = self.link_com(l);
            let jv = self.jacobian(&c, symbols);
            let mut jw = Matrix::zeros(3, n);
            for r in 0..3 {
                for k in 0..n {
                    *jw.at_mut(r, k) = l.angular[r][k].clone();
                }
            }
            let jvt = jv.transpose();
            let mv = jvt.mul(&jv, symbols, what)?.scale(&l.mass, symbols, what)?;
            // R I Rᵀ in world axes
            let r = &l.placement.rotation;
            let world_i = mat_mul(&mat_mul(r, &l.inertia), &transpose3(r));
            let mut wi = Matrix::zeros(3, 3);
            for a in 0..3 {
                for bb in 0..3 {
                    *wi.at_mut(a, bb) = world_i[a][bb].clone();
                }
            }
            let rot = jw
                .transpose()
                .mul(&wi, symbols, what)?
                .mul(&jw, symbols, what)?;
            b = b.add(&mv).add(&rot);
            symbols.check_time(what)?;
        }
        for (t, arm) in &self.armature {
            for i in 0..n {
                for j in 0..n {
                    let k = t[i] * t[j];
                    if k != 0.0 {
                        *b.at_mut(i, j) = b.at(i, j).add(&arm.scale(k));
                    }
                }
            }
        }
        Ok(b)
    }

    /// The gravity vector `g(q) = ∂U/∂q`, `U = −Σ m g₀ᵀ p_c` (g₀ the model's gravity).
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] when a product is over the budget of `symbols`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::chain::Chain;
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
    /// let model = &input.model; // the RP robot: q1 an angle, q2 a length
    /// let parameters: Vec<(String, f64)> =
    ///     model.parameters().iter().map(|(k, v)| (k.clone(), *v)).collect();
    /// let mut symbols = Symbols::new(model.nq(), &parameters);
    /// let chain = Chain::new(model, &mut symbols).unwrap();
    /// // the RP robot moves on a horizontal plane: gravity does no work
    /// assert!(chain.gravity_vector(&symbols).unwrap().iter().all(|g| g.is_zero()));
    /// // the same robot in a vertical plane, g₀ = (0, −9.81, 0): U = 9.81 m2 (q2 − d) s1
    /// let upright = nullspace::builtin::description("rp-line").unwrap()
    ///     .description.gravity([0.0, -9.81, 0.0]).build().unwrap();
    /// let chain = Chain::new(&upright, &mut symbols).unwrap();
    /// let g = chain.gravity_vector(&symbols).unwrap();
    /// let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
    /// let p = |name: &str| Poly::atom(Atom::Parameter(symbols.parameter(name).unwrap()));
    /// let q2 = Poly::atom(Atom::Coordinate(1));
    /// assert_eq!(g[0], p("m2").mul(&q2.sub(&p("d"))).mul(&c1).scale(9.81));
    /// assert_eq!(g[1], p("m2").mul(&s1).scale(9.81));
    /// ```
    pub fn gravity_vector(&self, symbols: &Symbols) -> Result<Vec<Poly>> {
        let mut u = Poly::zero();
        for l in &self.links {
            if l.mass.is_zero() {
                continue;
            }
            let c = self.link_com(l);
            for i in 0..3 {
                let g = snap(self.gravity[i]);
                if g != 0.0 {
                    u = u.sub(&c[i].mul_checked(&l.mass, symbols, "g(q)")?.scale(g));
                }
            }
        }
        Ok((0..self.nq).map(|i| symbols.derivative(&u, i)).collect())
    }
}

fn transpose3(a: &M3) -> M3 {
    let mut r: M3 = Default::default();
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = a[j][i].clone();
        }
    }
    r
}

/// A non-zero Christoffel symbol: (i, j, k) (0-based) and `Γᵢⱼₖ`.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::chain::{ChristoffelSymbol, christoffel};
/// use nullspace::symbolic::matrix::Matrix;
/// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
/// let symbols = Symbols::new(2, &[]);
/// let q2 = Poly::atom(Atom::Coordinate(1));
/// // B = diag(q2², 1): Γ112 = q2, Γ211 = −q2
/// let entries = vec![q2.mul(&q2), Poly::zero(), Poly::zero(), Poly::constant(1.0)];
/// let b = Matrix { rows: 2, cols: 2, entries };
/// let (_, gammas): (_, Vec<ChristoffelSymbol>) = christoffel(&b, &symbols).unwrap();
/// assert_eq!(gammas, vec![((0, 0, 1), q2.clone()), ((1, 0, 0), q2.scale(-1.0))]);
/// ```
pub type ChristoffelSymbol = ((usize, usize, usize), Poly);

/// The Christoffel symbols' Coriolis and centrifugal vector `c(q, q̇)` of B, and the
/// non-zero symbols `Γᵢⱼₖ` (j ≤ k), so that `cᵢ = Σⱼₖ Γᵢⱼₖ q̇ⱼ q̇ₖ`.
///
/// `Γᵢⱼₖ = ½ (∂Bᵢⱼ/∂qₖ + ∂Bᵢₖ/∂qⱼ − ∂Bⱼₖ/∂qᵢ)`; a symbol with `j < k` counts twice in `cᵢ`
/// (`Γᵢⱼₖ = Γᵢₖⱼ`).
///
/// # Errors
///
/// [`Error::OutOfRange`] when a product is over the budget of `symbols` or the time
/// is spent.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::chain::christoffel;
/// use nullspace::symbolic::matrix::Matrix;
/// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
/// let symbols = Symbols::new(2, &[]);
/// let q2 = Poly::atom(Atom::Coordinate(1));
/// let (v1, v2) = (Poly::atom(Atom::Rate(0)), Poly::atom(Atom::Rate(1)));
/// // B = diag(q2², 1) (a point mass on a rotating arm): c = (2 q2 q̇1 q̇2, −q2 q̇1²)
/// let entries = vec![q2.mul(&q2), Poly::zero(), Poly::zero(), Poly::constant(1.0)];
/// let b = Matrix { rows: 2, cols: 2, entries };
/// let (c, _) = christoffel(&b, &symbols).unwrap();
/// assert_eq!(c[0], q2.mul(&v1).mul(&v2).scale(2.0));
/// assert_eq!(c[1], q2.mul(&v1).mul(&v1).scale(-1.0));
/// ```
pub fn christoffel(b: &Matrix, symbols: &Symbols) -> Result<(Vec<Poly>, Vec<ChristoffelSymbol>)> {
    let n = b.rows;
    // dB[k] = ∂B/∂q_k
    let mut db: Vec<Matrix> = Vec::with_capacity(n);
    for k in 0..n {
        let mut m = Matrix::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                *m.at_mut(i, j) = symbols.derivative(b.at(i, j), k);
            }
        }
        db.push(m);
    }
    let mut c = vec![Poly::zero(); n];
    let mut symbols_list = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in j..n {
                let g = db[k]
                    .at(i, j)
                    .add(db[j].at(i, k))
                    .sub(db[i].at(j, k))
                    .scale(0.5);
                if g.is_zero() {
                    continue;
                }
                // j < k appears twice in the sum (Γᵢⱼₖ = Γᵢₖⱼ)
                let mult = if j == k { 1.0 } else { 2.0 };
                let rates = Poly::atom(Atom::Rate(j)).mul(&Poly::atom(Atom::Rate(k)));
                c[i] = c[i].add(&g.mul_checked(&rates, symbols, "c(q, q̇)")?.scale(mult));
                symbols_list.push(((i, j, k), g));
            }
        }
        symbols.check_time("c(q, q̇)")?;
    }
    Ok((c, symbols_list))
}

/// Per link, the joint whose child it is.
fn parent_joints(
    links: usize,
    joint_descs: &[crate::model::description::JointDescription],
    link_index: &HashMap<&str, usize>,
) -> Vec<Option<usize>> {
    let mut parent_joint: Vec<Option<usize>> = vec![None; links];
    for (ji, j) in joint_descs.iter().enumerate() {
        if let Some(&c) = link_index.get(j.child.as_str()) {
            parent_joint[c] = Some(ji);
        }
    }
    parent_joint
}

/// A joint's world origin: the parent's placement times the joint origin (`origin_r`,
/// `xyz`).
fn joint_origin(parent: &Placement, origin_r: &M3, xyz: &V3) -> Placement {
    let world_r0 = mat_mul(&parent.rotation, origin_r);
    let world_p0 = {
        let d = mat_vec(&parent.rotation, xyz);
        [
            parent.translation[0].add(&d[0]),
            parent.translation[1].add(&d[1]),
            parent.translation[2].add(&d[2]),
        ]
    };
    Placement {
        rotation: world_r0,
        translation: world_p0,
    }
}

/// A joint's armature with its row of T (`row`), when non-zero and the joint moves.
fn joint_armature(
    a: &Scalar,
    row: Option<&usize>,
    map: &crate::model::CoordinateMap,
    nq: usize,
    symbols: &mut Symbols,
    jel: &dyn Fn(&str) -> String,
) -> Result<Option<(Vec<f64>, Poly)>> {
    let arm = scalar(a, symbols, &|| jel("armature"))?;
    if let (false, Some(&row)) = (arm.is_zero(), row) {
        let t: Vec<f64> = (0..nq).map(|k| map.matrix[(row, k)]).collect();
        return Ok(Some((t, arm)));
    }
    Ok(None)
}

/// The links in an order where parents come first; an error when they do not form a tree.
fn link_order(
    link_descs: &[crate::model::description::LinkDescription],
    joint_descs: &[crate::model::description::JointDescription],
    link_index: &HashMap<&str, usize>,
    parent_joint: &[Option<usize>],
) -> Result<Vec<usize>> {
    // links in an order where parents come first
    let mut order: Vec<usize> = Vec::new();
    let mut placed = vec![false; link_descs.len()];
    while order.len() < link_descs.len() {
        let before = order.len();
        for i in 0..link_descs.len() {
            if placed[i] {
                continue;
            }
            let ready = match parent_joint[i] {
                None => true,
                Some(ji) => link_index
                    .get(joint_descs[ji].parent.as_str())
                    .is_some_and(|&p| placed[p]),
            };
            if ready {
                placed[i] = true;
                order.push(i);
            }
        }
        if order.len() == before {
            return Err(Error::InvalidModel {
                element: "derive".into(),
                message: "the model's links do not form a tree".into(),
            });
        }
    }
    Ok(order)
}

/// A joint's unit axis (x when none is given or it is zero).
fn unit_axis(
    j: &crate::model::description::JointDescription,
    symbols: &mut Symbols,
    jel: &dyn Fn(&str) -> String,
) -> Result<[f64; 3]> {
    let axis = match &j.axis {
        Some(_) => numeric3(&j.axis, symbols, &|| jel("axis"))?,
        None => [1.0, 0.0, 0.0],
    };
    let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    let u = if norm > 0.0 {
        [axis[0] / norm, axis[1] / norm, axis[2] / norm]
    } else {
        [1.0, 0.0, 0.0]
    };
    Ok(u)
}

/// A joint's angle θ = T_j q + θ0_j as its linear form and offset (`row` the joint's row of
/// T), or a constant when fixed or locked.
fn joint_angle(
    j: &crate::model::description::JointDescription,
    row: Option<&usize>,
    map: &crate::model::CoordinateMap,
    nq: usize,
    desc: &crate::model::ModelDescription,
) -> (Vec<(AngleVar, f64)>, f64) {
    // θ = T_j q + θ0_j, or a constant when fixed or locked
    match (j.kind, row) {
        (JointType::Fixed, _) => (Vec::new(), 0.0),
        (_, Some(&row)) => (
            (0..nq)
                .filter(|&k| map.matrix[(row, k)] != 0.0)
                .map(|k| (2 * k as u32, map.matrix[(row, k)]))
                .collect(),
            map.offset[row],
        ),
        (_, None) => (Vec::new(), desc.locked.get(&j.name).copied().unwrap_or(0.0)),
    }
}

/// A joint's child placement from its `origin` (the parent's placement times the joint's
/// origin) and its motion about the unit axis `u` by the angle `(form, offset)`; a revolute
/// joint adds its world axis to the angular Jacobian rows `angular`.
fn joint_motion(
    j: &crate::model::description::JointDescription,
    desc: &crate::model::ModelDescription,
    symbols: &mut Symbols,
    u: &[f64; 3],
    (form, offset): (&[(AngleVar, f64)], f64),
    origin: Placement,
    angular: &mut [Vec<Poly>; 3],
) -> Result<(M3, V3)> {
    let Placement {
        rotation: world_r0,
        translation: world_p0,
    } = origin;
    Ok(match j.kind {
        JointType::Fixed => (world_r0, world_p0),
        JointType::Revolute | JointType::Continuous => {
            let (s, c) = symbols.sin_cos(form, offset);
            let one_c = Poly::constant(1.0).sub(&c);
            let mut r: M3 = Default::default();
            let skew = [[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]];
            for a in 0..3 {
                for b in 0..3 {
                    let delta = if a == b { 1.0 } else { 0.0 };
                    r[a][b] = c
                        .scale(snap(delta))
                        .add(&s.scale(snap(skew[a][b])))
                        .add(&one_c.scale(snap(u[a] * u[b])));
                }
            }
            // the joint's world axis enters Jω with its row of T
            let uw = mat_vec(
                &world_r0,
                &[
                    Poly::constant(snap(u[0])),
                    Poly::constant(snap(u[1])),
                    Poly::constant(snap(u[2])),
                ],
            );
            for &(v, a) in form {
                let k = (v / 2) as usize;
                for (row, axis_row) in angular.iter_mut().zip(&uw) {
                    row[k] = row[k].add(&axis_row.scale(a));
                }
            }
            (mat_mul(&world_r0, &r), world_p0)
        }
        JointType::Spherical | JointType::Floating | JointType::Planar | JointType::Translation => {
            // a multi-DoF joint only when locked: fixed at its configuration
            let Some(m) = locked_motion(j, desc) else {
                return Err(multi_dof_refused(&j.name, j.kind));
            };
            let t = m.translation.map(|x| Poly::constant(snap(x)));
            let d = mat_vec(&world_r0, &[t.x.clone(), t.y.clone(), t.z.clone()]);
            (
                mat_mul(&world_r0, &numeric_m3(&m.rotation)),
                [
                    world_p0[0].add(&d[0]),
                    world_p0[1].add(&d[1]),
                    world_p0[2].add(&d[2]),
                ],
            )
        }
        JointType::Prismatic => {
            let mut theta = Poly::constant(offset);
            for &(v, a) in form {
                theta = theta.add(&Poly::atom(Atom::Coordinate((v / 2) as usize)).scale(a));
            }
            let d = mat_vec(
                &world_r0,
                &[
                    theta.scale(snap(u[0])),
                    theta.scale(snap(u[1])),
                    theta.scale(snap(u[2])),
                ],
            );
            (
                world_r0,
                [
                    world_p0[0].add(&d[0]),
                    world_p0[1].add(&d[1]),
                    world_p0[2].add(&d[2]),
                ],
            )
        }
    })
}

/// A link's mass, centre of mass and inertia (rotated into the link's axes).
fn link_inertia(
    l: &crate::model::description::LinkDescription,
    symbols: &mut Symbols,
) -> Result<(Poly, V3, M3)> {
    let el = |f: &str| format!("link '{}' {f}", l.name);
    let mass = match &l.mass {
        Some(m) => scalar(m, symbols, &|| el("mass"))?,
        None => Poly::zero(),
    };
    let com = vec3(&l.com, symbols, &|| el("com"))?;
    let irpy = numeric3(&l.inertia_rpy, symbols, &|| el("inertia_rpy"))?;
    let mut six: Vec<Poly> = vec![Poly::zero(); 6];
    if let Some(inertia) = &l.inertia {
        for (k, s) in inertia.iter().enumerate() {
            six[k] = scalar(s, symbols, &|| el(&format!("inertia[{k}]")))?;
        }
    }
    let local: M3 = [
        [six[0].clone(), six[1].clone(), six[2].clone()],
        [six[1].clone(), six[3].clone(), six[4].clone()],
        [six[2].clone(), six[4].clone(), six[5].clone()],
    ];
    let r = numeric_m3(&rotation_from_rpy(irpy[0], irpy[1], irpy[2]));
    let rt = transpose3(&r);
    let inertia = mat_mul(&mat_mul(&r, &local), &rt);
    Ok((mass, com, inertia))
}

/// The frames: each link's own, and the description's frames on their links.
fn chain_frames(
    links: &[Link],
    frame_descs: &[crate::model::description::FrameDescription],
    link_descs: &[crate::model::description::LinkDescription],
    link_index: &HashMap<&str, usize>,
    symbols: &mut Symbols,
) -> Result<HashMap<String, FrameRef>> {
    let mut frames = HashMap::new();
    for (i, l) in links.iter().enumerate() {
        frames.insert(
            l.name.clone(),
            FrameRef {
                link: i,
                rotation: identity3(),
                translation: zero3(),
            },
        );
    }
    for f in frame_descs {
        let Some(&li) = link_index.get(f.parent.as_str()) else {
            continue;
        };
        let li = links
            .iter()
            .position(|l| l.name == link_descs[li].name)
            .unwrap_or(0);
        let xyz = vec3(&f.xyz, symbols, &|| format!("frame '{}' xyz", f.name))?;
        let rpy = numeric3(&f.rpy, symbols, &|| format!("frame '{}' rpy", f.name))?;
        frames.insert(
            f.name.clone(),
            FrameRef {
                link: li,
                rotation: numeric_m3(&rotation_from_rpy(rpy[0], rpy[1], rpy[2])),
                translation: xyz,
            },
        );
    }
    Ok(frames)
}

/// The motion of the multi-DoF joint `j` locked in `desc` (its locked configuration, or its
/// neutral one when locked without values); `None` when it is not locked.
fn locked_motion(
    j: &crate::model::description::JointDescription,
    desc: &crate::model::ModelDescription,
) -> Option<crate::spatial::Transform> {
    let values = desc.locked_configurations.get(&j.name)?;
    let model = j.kind.joint_model(nalgebra::Vector3::x())?;
    let mut q = vec![0.0; model.nq()];
    if values.is_empty() {
        model.neutral(&mut q);
    } else {
        q.iter_mut().zip(values).for_each(|(o, v)| *o = *v);
    }
    Some(model.placement(&q))
}

/// The refusal of a multi-DoF joint that is not locked.
fn multi_dof_refused(name: &str, kind: JointType) -> Error {
    Error::Unsupported {
        what: format!("joint '{name}'"),
        message: format!(
            "is {}: the symbolic derivation supports revolute and prismatic joints only (a multi-DoF joint locked at a configuration, `ModelDescription::lock_configuration`, is derived as fixed)",
            kind.as_str()
        ),
    }
}
