//! Yield: the yield stress of each model (with a cheap bound for surely elastic particles) and
//! the radial return onto the yield surface.

use ricochet_units::Real;

use super::rate::von_mises;
use super::{temperature, Strength, Tensor, Yield};

impl Strength {
    /// Whether a von Mises stress `eq` (Pa) is surely below the yield stress at specific internal
    /// energy `e`, from a bound that costs no powers or logarithms (most particles of an impact
    /// stay elastic). `false` means only "evaluate the yield stress".
    pub fn surely_elastic(&self, eq: Real, e: Real) -> bool {
        match self.yield_model {
            Yield::Elastic => true,
            Yield::VonMises(y) => eq <= y,
            Yield::LinearHardening { y0, modulus } => modulus >= 0.0 && eq <= y0,
            Yield::JohnsonCook { law, specific_heat } => {
                let t = temperature(&law, specific_heat, e);
                law.flow_stress_floor(t).is_some_and(|floor| eq <= floor)
            }
        }
    }

    /// The yield stress now (Pa), `None` for an elastic material.
    pub fn yield_stress(&self, eps_p: Real, rate: Real, e: Real) -> Option<Real> {
        match self.yield_model {
            Yield::Elastic => None,
            Yield::VonMises(y) => Some(y),
            Yield::LinearHardening { y0, modulus } => Some(y0 + modulus * eps_p),
            Yield::JohnsonCook { law, specific_heat } => {
                let t = temperature(&law, specific_heat, e);
                Some(law.flow_stress(eps_p, rate, t))
            }
        }
    }
}

/// Radial return onto the yield surface: scales S to the yield stress and returns the plastic
/// strain increment (sigma_eq - Y) / (3 G).
pub fn radial_return<const D: usize>(s: &mut Tensor<D>, y: Real, g: Real) -> Real {
    let eq = von_mises(s);
    if eq <= y || eq == 0.0 {
        return 0.0;
    }
    let f = y.max(0.0) / eq;
    for row in s.iter_mut() {
        for v in row.iter_mut() {
            *v *= f;
        }
    }
    (eq - y.max(0.0)) / (3.0 * g)
}
