//! Chosen generalized coordinates.
//!
//! ```text
//! f = (q_c1, …, q_cm)             J = rows c1 … cm of the identity             J̇ q̇ = 0
//! ```
//!
//! On Euclidean models only (nq = nv), where q and q̇ share their indices.

use super::{Feature, Needs};
use crate::Result;
use crate::data::Data;
use crate::model::Model;
use nalgebra::DMatrixViewMut;

/// Coordinates `q_c` (see the [module docs](self)).
///
/// ```
/// use nullspace::feature::{Feature, joint::Joint};
/// assert_eq!(Joint { coordinates: vec![0, 2] }.dim(), 2);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Indices into q.
    pub coordinates: Vec<usize>,
}

impl Feature for Joint {
    fn dim(&self) -> usize {
        self.coordinates.len()
    }
    fn needs(&self) -> Needs {
        Needs::NOTHING
    }
    fn value(&mut self, _model: &Model, _data: &Data, q: &[f64], out: &mut [f64]) -> Result<()> {
        for (o, &c) in out.iter_mut().zip(&self.coordinates) {
            *o = q[c];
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
        out.fill(0.0);
        for (r, &c) in self.coordinates.iter().enumerate() {
            // the velocity column of q_c (= c with one-DoF joints only; super::columns)
            if let Some(k) = super::columns::velocity_column(model, c) {
                out[(r, k)] = 1.0;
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
