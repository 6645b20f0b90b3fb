//! The closed forms of the features ([`crate::feature::FeatureSpec`]): their value `f(q)`
//! as polynomials in `sin q`, `cos q`, `q` and the parameters, from the symbolic chain
//! ([`super::chain`]). The Jacobian and its time variation follow from `f` by
//! differentiation ([`Chain::jacobian`], [`Symbols::time_derivative`]), so each feature is
//! written here once, for tasks and constraints alike. One exhaustive match.

use super::chain::{Chain, vec3};
use super::convert::formula;
use super::poly::{Atom, Poly, Symbols};
use crate::feature::FeatureSpec;
use crate::{Error, Result};

/// `f(q)` of a feature, with the denominator of its rows (1 but for a centre of mass whose
/// total mass depends on parameters). `what` names it in messages (`task 'hands'`).
///
/// # Errors
///
/// Orientation and pose (a rotation log has no polynomial closed form), an unknown frame, a
/// formula that does not convert, a massless robot.
pub(crate) fn feature_rows(
    spec: &FeatureSpec,
    chain: &Chain,
    symbols: &mut Symbols,
    coordinate_names: &[String],
    what: &str,
) -> Result<(Vec<Poly>, Poly)> {
    let invalid = |message: String| Error::InvalidArgument {
        what: what.to_string(),
        message,
    };
    let unsupported = |message: &str| Error::Unsupported {
        what: what.to_string(),
        message: message.to_string(),
    };
    let comps = |c: &Option<String>| {
        crate::tasks::parse_components(c.as_deref().unwrap_or("xyz"))
            .map_err(|e| invalid(e.to_string()))
    };
    let one = Poly::constant(1.0);
    Ok(match spec {
        FeatureSpec::Point(s) => {
            let pt = vec3(&s.point, symbols, &|| format!("{what} point"))?;
            let p = chain.point(&s.frame, &pt)?;
            (
                comps(&s.components)?
                    .iter()
                    .map(|&c| p[c].clone())
                    .collect(),
                one,
            )
        }
        FeatureSpec::RelativePosition(s) => {
            let pa = vec3(&s.point, symbols, &|| format!("{what} point"))?;
            let pb = vec3(&s.relative_point, symbols, &|| {
                format!("{what} relative_point")
            })?;
            let a = chain.point(&s.frame, &pa)?;
            let b = chain.point(&s.relative_to, &pb)?;
            let rows = comps(&s.components)?
                .iter()
                .map(|&c| a[c].sub(&b[c]))
                .collect();
            (rows, one)
        }
        FeatureSpec::Orientation(_) | FeatureSpec::Pose(_) => {
            return Err(unsupported(
                "an orientation (a rotation log) has no polynomial closed form; derive supports the point, relative position, coordinates, centre of mass, linear and formula features",
            ));
        }
        FeatureSpec::Coordinates(s) => (
            s.coordinates
                .iter()
                .map(|&i| Poly::atom(Atom::Coordinate(i)))
                .collect(),
            one,
        ),
        FeatureSpec::CenterOfMass(s) => {
            let (moment, total) = chain.center_of_mass(symbols)?;
            let c = comps(&s.components)?;
            match total.as_constant() {
                Some(m) if m > 0.0 => (c.iter().map(|&k| moment[k].scale(1.0 / m)).collect(), one),
                Some(_) => {
                    return Err(unsupported(
                        "the robot has no mass: its centre of mass is undefined",
                    ));
                }
                None => (c.iter().map(|&k| moment[k].clone()).collect(), total),
            }
        }
        FeatureSpec::Linear(s) => {
            let rows = s
                .matrix
                .iter()
                .map(|row| {
                    row.iter().enumerate().fold(Poly::zero(), |acc, (k, a)| {
                        acc.add(&Poly::atom(Atom::Coordinate(k)).scale(*a))
                    })
                })
                .collect();
            (rows, one)
        }
        FeatureSpec::Formula(s) => {
            let f = formula(&s.expression, symbols, coordinate_names)
                .map_err(|m| invalid(format!("\"{}\": {m}", s.expression)))?;
            (vec![f], one)
        }
    })
}
