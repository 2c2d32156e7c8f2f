//! Analytic references for the verification problems: the exact Riemann problem of an ideal gas
//! (Sod), the planar Noh implosion, and the Hugoniot state of a symmetric plate impact.

use ricochet_units::Real;

/// A primitive gas state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gas {
    pub rho: Real,
    pub u: Real,
    pub p: Real,
}

/// The exact solution of a 1-D Riemann problem for an ideal gas (Toro, Riemann Solvers and
/// Numerical Methods for Fluid Dynamics, 3rd ed., ch. 4), for states without vacuum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Riemann {
    pub left: Gas,
    pub right: Gas,
    pub gamma: Real,
    /// Star-region pressure and velocity.
    pub p_star: Real,
    pub u_star: Real,
}

fn f_k(p: Real, s: &Gas, g: Real) -> (Real, Real) {
    let c = (g * s.p / s.rho).sqrt();
    if p > s.p {
        let a = 2.0 / ((g + 1.0) * s.rho);
        let b = (g - 1.0) / (g + 1.0) * s.p;
        let q = (a / (p + b)).sqrt();
        ((p - s.p) * q, q * (1.0 - 0.5 * (p - s.p) / (b + p)))
    } else {
        let e = (g - 1.0) / (2.0 * g);
        let f = 2.0 * c / (g - 1.0) * ((p / s.p).powf(e) - 1.0);
        (f, (p / s.p).powf(-(g + 1.0) / (2.0 * g)) / (s.rho * c))
    }
}

impl Riemann {
    /// Solves for the star state by Newton's method (to 1e-14 relative).
    pub fn solve(left: Gas, right: Gas, gamma: Real) -> Self {
        let g = gamma;
        let du = right.u - left.u;
        let mut p = (0.5 * (left.p + right.p)).max(1e-12);
        for _ in 0..100 {
            let (fl, dl) = f_k(p, &left, g);
            let (fr, dr) = f_k(p, &right, g);
            let next = (p - (fl + fr + du) / (dl + dr)).max(1e-14 * p);
            let done = (next - p).abs() < 1e-14 * p;
            p = next;
            if done {
                break;
            }
        }
        let (fl, _) = f_k(p, &left, g);
        let (fr, _) = f_k(p, &right, g);
        Self {
            left,
            right,
            gamma,
            p_star: p,
            u_star: 0.5 * (left.u + right.u) + 0.5 * (fr - fl),
        }
    }

    /// Sod's problem: (rho, u, p) = (1, 0, 1) left of (0.125, 0, 0.1), gamma 1.4.
    pub fn sod() -> Self {
        Self::solve(
            Gas {
                rho: 1.0,
                u: 0.0,
                p: 1.0,
            },
            Gas {
                rho: 0.125,
                u: 0.0,
                p: 0.1,
            },
            1.4,
        )
    }

    /// Density in the star region left and right of the contact.
    pub fn star_densities(&self) -> (Real, Real) {
        let g = self.gamma;
        let side = |s: &Gas| {
            let r = self.p_star / s.p;
            if self.p_star > s.p {
                let k = (g - 1.0) / (g + 1.0);
                s.rho * (r + k) / (k * r + 1.0)
            } else {
                s.rho * r.powf(1.0 / g)
            }
        };
        (side(&self.left), side(&self.right))
    }

    /// Speed of the right-going wave (the shock in Sod's problem).
    pub fn right_shock_speed(&self) -> Real {
        let (g, r) = (self.gamma, &self.right);
        let c = (g * r.p / r.rho).sqrt();
        r.u + c * ((g + 1.0) / (2.0 * g) * self.p_star / r.p + (g - 1.0) / (2.0 * g)).sqrt()
    }

    /// The state at similarity coordinate xi = (x - x0) / t.
    pub fn sample(&self, xi: Real) -> Gas {
        let g = self.gamma;
        let (rl_star, rr_star) = self.star_densities();
        if xi <= self.u_star {
            let l = &self.left;
            let cl = (g * l.p / l.rho).sqrt();
            if self.p_star > l.p {
                let sl = l.u
                    - cl * ((g + 1.0) / (2.0 * g) * self.p_star / l.p + (g - 1.0) / (2.0 * g))
                        .sqrt();
                if xi <= sl {
                    *l
                } else {
                    Gas {
                        rho: rl_star,
                        u: self.u_star,
                        p: self.p_star,
                    }
                }
            } else {
                let head = l.u - cl;
                let c_star = cl * (self.p_star / l.p).powf((g - 1.0) / (2.0 * g));
                let tail = self.u_star - c_star;
                if xi <= head {
                    *l
                } else if xi >= tail {
                    Gas {
                        rho: rl_star,
                        u: self.u_star,
                        p: self.p_star,
                    }
                } else {
                    let k = 2.0 / (g + 1.0) + (g - 1.0) / ((g + 1.0) * cl) * (l.u - xi);
                    Gas {
                        rho: l.rho * k.powf(2.0 / (g - 1.0)),
                        u: 2.0 / (g + 1.0) * (cl + (g - 1.0) / 2.0 * l.u + xi),
                        p: l.p * k.powf(2.0 * g / (g - 1.0)),
                    }
                }
            }
        } else {
            let r = &self.right;
            let cr = (g * r.p / r.rho).sqrt();
            if self.p_star > r.p {
                if xi >= self.right_shock_speed() {
                    *r
                } else {
                    Gas {
                        rho: rr_star,
                        u: self.u_star,
                        p: self.p_star,
                    }
                }
            } else {
                let head = r.u + cr;
                let c_star = cr * (self.p_star / r.p).powf((g - 1.0) / (2.0 * g));
                let tail = self.u_star + c_star;
                if xi >= head {
                    *r
                } else if xi <= tail {
                    Gas {
                        rho: rr_star,
                        u: self.u_star,
                        p: self.p_star,
                    }
                } else {
                    let k = 2.0 / (g + 1.0) - (g - 1.0) / ((g + 1.0) * cr) * (r.u - xi);
                    Gas {
                        rho: r.rho * k.powf(2.0 / (g - 1.0)),
                        u: 2.0 / (g + 1.0) * (-cr + (g - 1.0) / 2.0 * r.u + xi),
                        p: r.p * k.powf(2.0 * g / (g - 1.0)),
                    }
                }
            }
        }
    }
}

/// The planar Noh problem: gas of density rho0 streaming at speed v0 onto a wall (or its mirror
/// image). Returns (post-shock density, pressure, shock speed).
pub fn noh_planar(gamma: Real, rho0: Real, v0: Real) -> (Real, Real, Real) {
    let rho = rho0 * (gamma + 1.0) / (gamma - 1.0);
    let e = 0.5 * v0 * v0;
    ((rho), (gamma - 1.0) * rho * e, v0 * (gamma - 1.0) / 2.0)
}

/// The shocked state of a symmetric impact at closing speed `v` on a linear U_s-u_p material:
/// (particle speed u_p, shock speed U_s, pressure, density).
pub fn symmetric_impact(rho0: Real, c0: Real, s: Real, v: Real) -> (Real, Real, Real, Real) {
    let up = 0.5 * v;
    let us = c0 + s * up;
    (up, us, rho0 * us * up, rho0 * us / (us - up))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sod (gamma 1.4, t = 0.2), exact Riemann solution (Toro 2009): p* = 0.30313, u* = 0.92745,
    /// rho*L = 0.42632, rho*R = 0.26557, shock speed 1.75216 (5 figures).
    #[test]
    fn sod_star_state() {
        let r = Riemann::sod();
        assert!((r.p_star - 0.30313).abs() < 5e-6);
        assert!((r.u_star - 0.92745).abs() < 5e-6);
        let (l, rr) = r.star_densities();
        assert!((l - 0.42632).abs() < 5e-6 && (rr - 0.26557).abs() < 5e-6);
        assert!((r.right_shock_speed() - 1.75216).abs() < 5e-6);
        // Sampling: undisturbed far away, star state between contact and shock.
        assert_eq!(r.sample(-2.0), r.left);
        assert_eq!(r.sample(2.0), r.right);
        let mid = r.sample(1.2);
        assert!((mid.p - r.p_star).abs() < 1e-12 && (mid.rho - rr).abs() < 1e-12);
        // The rarefaction is continuous at its ends.
        let cl = 1.4f64.sqrt();
        assert!((r.sample(-cl + 1e-9).rho - 1.0).abs() < 1e-6);
    }

    #[test]
    fn noh_and_impact_states() {
        let (rho, p, us) = noh_planar(5.0 / 3.0, 1.0, 1.0);
        assert!((rho - 4.0).abs() < 1e-14 && (us - 1.0 / 3.0).abs() < 1e-14);
        assert!((p - 4.0 / 3.0).abs() < 1e-14);
        // Published Al 6061 plate-impact set: P = 79.6 GPa, U_s 9.50 km/s; PySPH set (2785,
        // 5328, 1.338) rho/rho0 = 1.486.
        let (up, us, p, _) = symmetric_impact(2703.0, 5350.0, 1.34, 6200.0);
        assert!((up - 3100.0).abs() < 1e-9 && (us - 9504.0).abs() < 1e-9);
        assert!((p / 1e9 - 79.6).abs() < 0.05);
        let (_, _, _, rho) = symmetric_impact(2785.0, 5328.0, 1.338, 6200.0);
        assert!((rho / 2785.0 - 1.486).abs() < 1e-3);
    }
}
