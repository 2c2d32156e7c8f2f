//! Johnson-Cook damage: the failure strain with its rate and temperature terms.

use ricochet_units::Real;

use super::{temperature, Strength, Yield};

impl Strength {
    /// The Johnson-Cook failure strain eps_f = (D1 + D2 exp(D3 sigma*)) (1 + D4 ln rate*)
    /// (1 + D5 T*), floored at 1e-6 (the 6061-T6 set goes negative above sigma* of about 1.35,
    /// where it means immediate failure). The rate and temperature terms use the Johnson-Cook
    /// strength law's reference rate, room and melt temperatures and T = T_room + e / c_v; with
    /// another yield model they are 1. `None` without damage.
    pub fn failure_strain(&self, sigma_star: Real, rate: Real, e: Real) -> Option<Real> {
        let d = self.damage?;
        let mut ef = d.failure_strain_reference(sigma_star);
        if let Yield::JohnsonCook { law, specific_heat } = self.yield_model {
            let rate_star = (rate / law.ref_strain_rate).max(1.0);
            let t_star = law.homologous(temperature(&law, specific_heat, e));
            ef *= (1.0 + d.d4 * rate_star.ln()) * (1.0 + d.d5 * t_star);
        }
        Some(ef.max(1e-6))
    }
}
