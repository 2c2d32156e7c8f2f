//! Equations of state: ideal gas (gas-dynamics verification) and Mie-Grueneisen with a Hugoniot
//! reference (metals), each returning pressure and sound speed from density and specific
//! internal energy.

use ricochet_materials::Material;
use ricochet_units::Real;

/// An equation of state (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Eos {
    /// p = (gamma - 1) rho e.
    IdealGas { gamma: Real },
    /// Mie-Grueneisen on the linear U_s-u_p Hugoniot (rho0, c0, s) with Gamma rho = Gamma0 rho0.
    /// With eta = 1 - rho0/rho: on compression p_H = rho0 c0^2 eta / (1 - s eta)^2 and
    /// e_H = p_H eta / (2 rho0), continued along its tangent past eta = 0.8 / s (3.2 TPa for
    /// Al 6061, far beyond the fit's data; it removes the pole at 1/s); on expansion the branch
    /// is linear in mu = rho/rho0 - 1 (as PySPH's `MieGruneisenEOS`), p_H = rho0 c0^2 mu, e_H = 0.
    /// Then p = p_H + Gamma0 rho0 (e - e_H) on compression (Gamma rho = Gamma0 rho0) and
    /// p = p_H + Gamma0 rho e on expansion (Gamma = Gamma0, the thermal term of PySPH's
    /// `MieGruneisenEOS` and, for vapour, of Tillotson's expanded branch); continuous at rho0;
    /// cut off below `p_min` (spall pressure, <= 0).
    MieGruneisen {
        rho0: Real,
        c0: Real,
        s: Real,
        gamma0: Real,
        p_min: Real,
    },
}

/// Where the compression branch leaves the Hugoniot for its tangent, as a fraction of 1/s.
const ETA_TANGENT: Real = 0.8;

impl Eos {
    /// Mie-Grueneisen from a material record, with a tension cut-off `p_min` (Pa, <= 0).
    pub fn mie_gruneisen(m: &Material, p_min: Real) -> Self {
        Eos::MieGruneisen {
            rho0: m.density,
            c0: m.eos.c0,
            s: m.eos.s,
            gamma0: m.eos.gamma0,
            p_min,
        }
    }

    /// The solid's reference density (kg/m3); `None` for a gas.
    pub fn reference_density(&self) -> Option<Real> {
        match *self {
            Eos::IdealGas { .. } => None,
            Eos::MieGruneisen { rho0, .. } => Some(rho0),
        }
    }

    /// Pressure (Pa) and sound speed (m/s) at density `rho` and specific internal energy `e`.
    /// The sound speed is floored (1e-4 of the reference speed for Mie-Grueneisen, zero
    /// pressure gas gives zero) so it is never imaginary.
    #[inline]
    pub fn pressure_sound(&self, rho: Real, e: Real) -> (Real, Real) {
        let (p, c2) = self.pressure_sound_squared(rho, e);
        (p, c2.sqrt())
    }

    /// Pressure (Pa) and the squared sound speed (m2/s2), floored as in
    /// [`pressure_sound`](Self::pressure_sound): the solver adds the shear term before its one
    /// square root. Three divisions (1/rho, 1/(1 - s eta), 1/rho0), not eight: the EOS runs
    /// two or three times a particle a step.
    #[inline]
    pub fn pressure_sound_squared(&self, rho: Real, e: Real) -> (Real, Real) {
        match *self {
            Eos::IdealGas { gamma } => {
                let p = (gamma - 1.0) * rho * e;
                (p, (gamma * (gamma - 1.0) * e).max(0.0))
            }
            Eos::MieGruneisen {
                rho0,
                c0,
                s,
                gamma0,
                p_min,
            } => {
                let inv_rho = 1.0 / rho;
                let inv_rho2 = inv_rho * inv_rho;
                let eta = 1.0 - rho0 * inv_rho;
                let k = rho0 * c0 * c0;
                let (p, dp_drho, dp_de) = if eta >= 0.0 {
                    // Past ETA_TANGENT / s the Hugoniot goes on along its tangent: no pole at
                    // eta = 1/s (rho = 3.9 rho0 for s = 1.34, inside the density bounds).
                    let et = ETA_TANGENT / s.max(1e-12);
                    let hug = |eta: Real| {
                        let inv_d = 1.0 / (1.0 - s * eta);
                        let k_d2 = k * inv_d * inv_d;
                        (k_d2 * eta, k_d2 * (1.0 + s * eta) * inv_d)
                    };
                    let (ph, dph) = if eta <= et {
                        hug(eta)
                    } else {
                        let (pt, dpt) = hug(et);
                        (pt + dpt * (eta - et), dpt)
                    };
                    let half_inv_rho0 = 0.5 / rho0;
                    let eh = ph * eta * half_inv_rho0;
                    let deh = (ph + eta * dph) * half_inv_rho0;
                    let g = gamma0 * rho0;
                    // d/drho = (rho0 / rho^2) d/deta.
                    (ph + g * (e - eh), (dph - g * deh) * rho0 * inv_rho2, g)
                } else {
                    // Linear in mu = rho/rho0 - 1, bounded by -rho0 c0^2 as the material
                    // expands, and thermal pressure Gamma0 rho e: with Gamma rho = Gamma0 rho0
                    // also here, hot debris at 1 % density kept the solid's thermal pressure and
                    // signalled at 1900 km/s (linear in eta, the cold branch reached -7400 GPa).
                    let mu = (rho - rho0) / rho0;
                    let g = gamma0 * rho;
                    (k * mu + g * e, c0 * c0 + gamma0 * e, g)
                };
                // c^2 = dp/drho|_e + (p / rho^2) dp/de|_rho.
                let c2 = (dp_drho + p * dp_de * inv_rho2).max((1e-4 * c0).powi(2));
                (p.max(p_min), c2)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On the Hugoniot (e = e_H = u_p^2 / 2) the pressure is rho0 U_s u_p (Rankine-Hugoniot),
    /// Al 6061-T6 at u_p = 3.1 km/s: U_s = c0 + s u_p.
    #[test]
    fn mie_gruneisen_reproduces_the_hugoniot() {
        let (rho0, c0, s) = (2703.0, 5350.0, 1.34);
        let eos = Eos::MieGruneisen {
            rho0,
            c0,
            s,
            gamma0: 2.0,
            p_min: Real::NEG_INFINITY,
        };
        let up = 3100.0;
        let us = c0 + s * up;
        let rho = rho0 * us / (us - up);
        let (p, c) = eos.pressure_sound(rho, 0.5 * up * up);
        assert!((p - rho0 * us * up).abs() / p < 1e-12, "{p}");
        assert!(c > c0 && c.is_finite());
        // At rest the sound speed is the bulk speed c0, from both branches.
        let (p0, c_rest) = eos.pressure_sound(rho0, 0.0);
        assert_eq!(p0, 0.0);
        assert!((c_rest - c0).abs() < 1e-9);
        let (_, c_exp) = eos.pressure_sound(rho0 * 0.999_999_999, 0.0);
        assert!((c_exp - c0).abs() / c0 < 1e-6);
        // Expansion is linear in mu: bounded by -rho0 c0^2, dp/drho = c0^2 at e = 0.
        let (p_half, _) = eos.pressure_sound(0.5 * rho0, 0.0);
        assert!((p_half + 0.5 * rho0 * c0 * c0).abs() < 1e-6 * rho0 * c0 * c0);
        let (p_gone, _) = eos.pressure_sound(0.01 * rho0, 0.0);
        assert!(p_gone > -rho0 * c0 * c0);
        // Compression: continuous and monotonic through the tangent point and past the pole
        // of the Hugoniot (eta = 1/s), with a finite sound speed.
        let rho_at = |eta: Real| rho0 / (1.0 - eta);
        let et = 0.8 / s;
        let (below, _) = eos.pressure_sound(rho_at(et * (1.0 - 1e-9)), 0.0);
        let (above, _) = eos.pressure_sound(rho_at(et * (1.0 + 1e-9)), 0.0);
        assert!((above - below).abs() < 1e-6 * below);
        let mut last = 0.0;
        for k in 1..=40 {
            let eta = k as Real / 40.0 * 0.9;
            let (p, c) = eos.pressure_sound(rho_at(eta), 0.0);
            assert!(p.is_finite() && c.is_finite() && c > 0.0, "eta {eta}");
            // (At e = 0 the Grueneisen term -Gamma0 rho0 e_H bends p down at large eta.)
            if eta <= et {
                assert!(p > last, "eta {eta}");
            }
            last = p;
        }
    }

    #[test]
    fn ideal_gas_and_the_cut_off() {
        let g = Eos::IdealGas { gamma: 1.4 };
        let (p, c) = g.pressure_sound(1.0, 2.5);
        assert!((p - 1.0).abs() < 1e-15 && (c - 1.4f64.sqrt()).abs() < 1e-15);
        let mg = Eos::MieGruneisen {
            rho0: 2700.0,
            c0: 5350.0,
            s: 1.34,
            gamma0: 2.0,
            p_min: -1e9,
        };
        let (p, c) = mg.pressure_sound(2000.0, 0.0);
        assert_eq!(p, -1e9);
        assert!(c > 0.0);
    }
}
