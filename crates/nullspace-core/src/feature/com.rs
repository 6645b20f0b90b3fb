//! The centre of mass of the moving bodies.
//!
//! ```text
//! f = c = Σ m_i c_i / M           J = J_c = Σ m_i J_ci / M         J̇ q̇ = Σ m_i a_ci / M
//! ```
//!
//! (`c_i`, `J_ci`, `a_ci` the centre of mass of body i, its linear Jacobian and its
//! acceleration at q̈ = 0; [`crate::kinematics::center_of_mass`].) The time variation of
//! `J_c` as a matrix is not computed: a centre of mass held as a constraint supports
//! `Ȧq̇` but not `Ȧ`.

use super::{Feature, Needs};
use crate::data::Data;
use crate::kinematics;
use crate::model::Model;
use crate::{Error, Result};
use nalgebra::{DMatrixViewMut, Matrix3xX};

/// The centre of mass `c` (see the [module docs](self)).
///
/// ```
/// use nullspace::feature::{Feature, com::CenterOfMass};
/// let model = nullspace::builtin::load("ur5").unwrap();
/// assert_eq!(CenterOfMass::new(&model).dim(), 3);
/// ```
#[derive(Debug, Clone)]
pub struct CenterOfMass {
    j3: Matrix3xX<f64>,
}

impl CenterOfMass {
    /// The centre of mass, with a Jacobian workspace for `model`.
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let _ = nullspace::feature::com::CenterOfMass::new(&model);
    /// ```
    pub fn new(model: &Model) -> Self {
        CenterOfMass {
            j3: Matrix3xX::zeros(model.nv()),
        }
    }
}

impl Feature for CenterOfMass {
    fn dim(&self) -> usize {
        3
    }
    fn needs(&self) -> Needs {
        Needs::KINEMATICS
    }
    fn value(&mut self, model: &Model, data: &Data, _q: &[f64], out: &mut [f64]) -> Result<()> {
        out.copy_from_slice(kinematics::center_of_mass(model, data)?.as_slice());
        Ok(())
    }
    fn jacobian(
        &mut self,
        model: &Model,
        data: &mut Data,
        _q: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        kinematics::center_of_mass_jacobian(model, data, &mut self.j3)?;
        for r in 0..3 {
            for k in 0..out.ncols() {
                out[(r, k)] = self.j3[(r, k)];
            }
        }
        Ok(())
    }
    fn drift(
        &mut self,
        model: &Model,
        data: &Data,
        _q: &[f64],
        _v: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        out.copy_from_slice(kinematics::center_of_mass_drift(model, data)?.as_slice());
        Ok(())
    }
    fn jacobian_rate(
        &mut self,
        _model: &Model,
        _data: &mut Data,
        _q: &[f64],
        _v: &[f64],
        _out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        Err(Error::InvalidArgument {
            what: "centre of mass".into(),
            message: "the time variation of its Jacobian (Ȧ) is not computed; Ȧq̇ is".into(),
        })
    }
}
