//! Projections of a feature: chosen rows, or directions through an origin.
//!
//! With the inner feature's value `g`, Jacobian `G` and drift `γ`:
//!
//! ```text
//! Rows(c1 … cm):              f_r = g_cr                 J_r = G_cr              J̇q̇_r = γ_cr
//! Directions(d1 … dm; o):     f_r = d_r · (g − o)        J_r = d_rᵀ G            J̇q̇_r = d_r · γ
//! ```
//!
//! `Rows` gives "components x, z of a point" or "one coordinate of the centre of mass";
//! `Directions` (inner of dimension 3) gives "a point on a line" (two unit normals of the
//! line, `o` a point of it), "a point on a plane" (its unit normal) and "a point's
//! coordinate equals a value" (`d = e_c`, `o = value e_c`). The workspace for `g`, `G` and
//! `γ` is sized when the projection is built; evaluation does not allocate.

use super::{Feature, FeatureKind, Needs};
use crate::Result;
use crate::data::Data;
use crate::model::Model;
use nalgebra::{DMatrix, DMatrixViewMut, Vector3};

/// How a [`Projected`] feature selects its rows.
///
/// ```
/// use nullspace::feature::projected::Selection;
/// let s = Selection::Rows(vec![0, 2]);
/// assert_eq!(s.len(), 2);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum Selection {
    /// Rows of the inner feature, each at most once.
    Rows(Vec<usize>),
    /// `d_r · (g − origin)` for an inner feature of dimension 3.
    Directions {
        /// The directions (unit vectors for distances).
        directions: Vec<Vector3<f64>>,
        /// The origin subtracted from the inner value.
        origin: Vector3<f64>,
    },
}

impl Selection {
    /// The number of rows it selects.
    ///
    /// ```
    /// use nullspace::feature::projected::Selection;
    /// let s = Selection::Directions { directions: vec![nalgebra::Vector3::z()], origin: nalgebra::Vector3::zeros() };
    /// assert_eq!(s.len(), 1);
    /// ```
    pub fn len(&self) -> usize {
        match self {
            Selection::Rows(r) => r.len(),
            Selection::Directions { directions, .. } => directions.len(),
        }
    }

    /// True when it selects no row.
    ///
    /// ```
    /// assert!(nullspace::feature::projected::Selection::Rows(vec![]).is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A feature seen through a [`Selection`] (see the [module docs](self)).
///
/// ```
/// use nullspace::feature::{Feature, FeatureKind, point::Point, projected::{Projected, Selection}};
/// let model = nullspace::builtin::load("planar3r-absolute").unwrap();
/// let p = FeatureKind::Point(Point::new(&model, model.frame_id("ee").unwrap(), nalgebra::Vector3::zeros()));
/// let xy = Projected::new(&model, p, Selection::Rows(vec![0, 1]));
/// assert_eq!(xy.dim(), 2);
/// ```
#[derive(Debug, Clone)]
pub struct Projected {
    /// The inner feature.
    pub inner: Box<FeatureKind>,
    /// Its rows.
    pub selection: Selection,
    value: Vec<f64>,
    jacobian: DMatrix<f64>,
}

impl Projected {
    /// `inner` through `selection`, with the inner workspace sized for `model`.
    ///
    /// ```
    /// use nullspace::feature::{Feature, FeatureKind, com::CenterOfMass, projected::{Projected, Selection}};
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let z = Projected::new(&model, FeatureKind::CenterOfMass(CenterOfMass::new(&model)), Selection::Rows(vec![2]));
    /// assert_eq!(z.dim(), 1);
    /// ```
    pub fn new(model: &Model, inner: FeatureKind, selection: Selection) -> Self {
        let m = inner.dim();
        Projected {
            inner: Box::new(inner),
            selection,
            value: vec![0.0; m],
            jacobian: DMatrix::zeros(m, model.nv()),
        }
    }

    /// The inner point when its direction rows are written from the joint axes
    /// ([`super::point`]'s fast path): a point seen along directions, on a model of
    /// one-degree-of-freedom joints with q = θ.
    fn point_on_axes(&self, model: &Model) -> Option<&super::point::Point> {
        match (&*self.inner, &self.selection) {
            (FeatureKind::Point(p), Selection::Directions { .. })
                if super::point::Point::reads_joint_axes(model) =>
            {
                Some(p)
            }
            _ => None,
        }
    }

    /// True when its Jacobian reads the joint Jacobian columns of
    /// [`crate::kinematics::compute_joint_jacobians`] (false for a point along directions
    /// on the fast path, which reads the joint axes of the forward kinematics only).
    pub(crate) fn needs_joint_columns(&self, model: &Model) -> bool {
        self.inner.needs().kinematics && self.point_on_axes(model).is_none()
    }

    fn project(&self, g: &[f64], subtract_origin: bool, out: &mut [f64]) {
        match &self.selection {
            Selection::Rows(rows) => {
                for (o, &c) in out.iter_mut().zip(rows) {
                    *o = g.get(c).copied().unwrap_or(0.0);
                }
            }
            Selection::Directions { directions, origin } => {
                let mut v = Vector3::zeros();
                for (k, x) in v.iter_mut().enumerate() {
                    *x = g.get(k).copied().unwrap_or(0.0)
                        - if subtract_origin { origin[k] } else { 0.0 };
                }
                for (o, d) in out.iter_mut().zip(directions) {
                    *o = d.dot(&v);
                }
            }
        }
    }

    fn project_matrix(&self, out: DMatrixViewMut<'_, f64>) {
        let g = &self.jacobian;
        project_rows(&self.selection, |r, k| g[(r, k)], out);
    }
}

/// The selected rows of a matrix `G` (its entries `g(r, k)`) into `out`: rows `c_r` of `G`,
/// or `d_rᵀ G` over its first three rows.
fn project_rows(
    selection: &Selection,
    g: impl Fn(usize, usize) -> f64,
    mut out: DMatrixViewMut<'_, f64>,
) {
    match selection {
        Selection::Rows(rows) => {
            for (r, &c) in rows.iter().enumerate() {
                for k in 0..out.ncols() {
                    out[(r, k)] = g(c, k);
                }
            }
        }
        Selection::Directions { directions, .. } => {
            for (r, d) in directions.iter().enumerate() {
                for k in 0..out.ncols() {
                    out[(r, k)] = d.x * g(0, k) + d.y * g(1, k) + d.z * g(2, k);
                }
            }
        }
    }
}

impl Feature for Projected {
    fn dim(&self) -> usize {
        self.selection.len()
    }
    fn needs(&self) -> Needs {
        self.inner.needs()
    }
    fn value(&mut self, model: &Model, data: &Data, q: &[f64], out: &mut [f64]) -> Result<()> {
        self.inner.value(model, data, q, &mut self.value)?;
        self.project(&self.value, true, out);
        Ok(())
    }
    fn jacobian(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        if let (Some(point), Selection::Directions { directions, .. }) =
            (self.point_on_axes(model), &self.selection)
        {
            let mut out = out;
            return point.axis_rows(model, data, directions, &mut out);
        }
        if let FeatureKind::Point(p) = &mut *self.inner {
            // a point's rows straight from its 6×nv Jacobian, without the copy
            let j = p.full_jacobian(model, data)?;
            project_rows(&self.selection, |r, k| j[(r, k)], out);
            return Ok(());
        }
        let shape = self.jacobian.shape();
        self.inner
            .jacobian(model, data, q, self.jacobian.view_mut((0, 0), shape))?;
        self.project_matrix(out);
        Ok(())
    }
    fn drift(
        &mut self,
        model: &Model,
        data: &Data,
        q: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        self.inner.drift(model, data, q, v, &mut self.value)?;
        self.project(&self.value, false, out);
        Ok(())
    }
    fn jacobian_rate(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        v: &[f64],
        out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        if let FeatureKind::Point(p) = &mut *self.inner {
            let j = p.full_jacobian_rate(model, data)?;
            project_rows(&self.selection, |r, k| j[(r, k)], out);
            return Ok(());
        }
        let shape = self.jacobian.shape();
        self.inner
            .jacobian_rate(model, data, q, v, self.jacobian.view_mut((0, 0), shape))?;
        self.project_matrix(out);
        Ok(())
    }
}
