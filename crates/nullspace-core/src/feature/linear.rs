//! A constant linear map of the coordinates.
//!
//! ```text
//! f = A q                         J = A                         J̇ q̇ = 0
//! ```
//!
//! On a model with multi-DoF joints (nq ≠ nv), A may weigh the entries of one-DoF joints
//! only: column c of A is then column `k` of J, `k` the velocity index of `q_c`
//! ([`crate::constraints::floating`]); a map over a quaternion or planar-base entry is refused when it is
//! built.

use super::{Feature, Needs};
use crate::Result;
use crate::data::Data;
use crate::model::Model;
use nalgebra::{DMatrix, DMatrixViewMut};

/// `A q` (see the [module docs](self)).
///
/// ```
/// use nullspace::feature::{Feature, linear::Linear};
/// assert_eq!(Linear { matrix: nalgebra::DMatrix::from_element(2, 3, 1.0) }.dim(), 2);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Linear {
    /// A, m×nq.
    pub matrix: DMatrix<f64>,
}

impl Feature for Linear {
    fn dim(&self) -> usize {
        self.matrix.nrows()
    }
    fn needs(&self) -> Needs {
        Needs::NOTHING
    }
    fn value(&mut self, _model: &Model, _data: &Data, q: &[f64], out: &mut [f64]) -> Result<()> {
        let m = &self.matrix;
        for (r, o) in out.iter_mut().enumerate().take(m.nrows()) {
            *o = (0..m.ncols()).map(|k| m[(r, k)] * q[k]).sum();
        }
        Ok(())
    }
    fn jacobian(
        &mut self,
        model: &Model,
        _data: &mut Data,
        _q: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        if out.ncols() == self.matrix.ncols() {
            out.copy_from(&self.matrix);
            return Ok(());
        }
        // nq ≠ nv: column c of A goes to the velocity column of q_c (super::columns); the
        // entries of multi-DoF joints have none (a map over them is refused when built)
        out.fill(0.0);
        for c in 0..self.matrix.ncols() {
            if let Some(k) = super::columns::velocity_column(model, c).filter(|&k| k < out.ncols())
            {
                for r in 0..out.nrows() {
                    out[(r, k)] = self.matrix[(r, c)];
                }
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
}
