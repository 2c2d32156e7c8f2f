//! The run's numerical options, their defaults and their ranges.

use ricochet_units::Real;

use super::ArtificialStress;
use crate::SphError;

/// The most levels of block steps: particle steps up to 2^6 = 64 times the smallest.
pub const MAX_BLOCK_LEVELS: u8 = 6;

/// Numerical parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Monaghan-Gingold artificial viscosity: alpha, beta, eta^2.
    pub av_alpha: Real,
    pub av_beta: Real,
    pub av_eta2: Real,
    /// Courant number on the signal speed, and the acceleration-limit factor.
    pub cfl: Real,
    pub accel_factor: Real,
    /// A time step below this (s) stops the run.
    pub dt_min: Real,
    /// Upper bound on the time step (s).
    pub dt_max: Real,
    /// When set to eta, smoothing lengths follow the density, h = eta (m / rho)^(1/D), at every
    /// evaluation (gas dynamics with large compressions); when `None` they stay as set.
    pub adaptive_h: Option<Real>,
    /// Gray-Monaghan artificial stress against the tensile instability (solids).
    pub artificial_stress: Option<ArtificialStress>,
    /// Linear-corrected velocity gradient in the stress rate (solids; on by default). The
    /// correction is used only there, not in the momentum equation, so conservation holds.
    pub corrected_gradient: bool,
    /// XSPH with this epsilon (<= 0.5): particles move with their velocity plus epsilon times
    /// the kernel-smoothed velocity difference of their neighbours (Monaghan 1989), which
    /// counters interpenetration. The momentum equation is unchanged.
    pub xsph: Option<Real>,
    /// Balsara switch: the viscosity of a pair scaled by the mean of
    /// f = |div v| / (|div v| + |curl v| + 1e-4 c/h), from the previous evaluation's velocity
    /// gradient, so shear flows are not damped as shocks are.
    pub balsara: bool,
    /// Reorder the particles along a Morton (Z-order) curve every this many steps, so
    /// neighbours sit close in memory as a debris cloud spreads (`None`: never).
    pub reorder_every: Option<u64>,
    /// Axisymmetric r-z run (2-D only): x[0] is the radius r >= 0, x[1] the axial z; particle
    /// masses are ring masses 2 pi r rho dA. Hoop terms after Petschek & Libersky (1993) in the
    /// area-density form of Brookshaw (2003); the axis is a mirror (ghost particles).
    pub axisymmetric: bool,
    /// Symmetry planes x_k = 0 (`mirror[k]`, k < D): the model holds the half x_k >= 0 of a
    /// scene that is mirror-symmetric about the plane, and the particles within one support of
    /// it get images (x_k, v_k and the k-shear reversed), as the axis of an r-z run does. A
    /// quarter model of a normal impact does a quarter of the work.
    pub mirror: [bool; 3],
    /// The time integrator (leapfrog by default).
    pub integrator: Integrator,
    /// Sleeping particles (see `sleep.rs`): material at rest that nothing has reached does no
    /// work (`None`: everyone is stepped).
    pub sleep: Option<super::Sleep>,
    /// Multi-rate (block) time steps (see `block.rs`): a particle steps at the smallest step
    /// times a power of two up to 2^`block_levels`, as its own limit allows (0: one step for all;
    /// leapfrog only).
    pub block_levels: u8,
    /// The pair list's Verlet skin (see `skin.rs`): chosen per build from the scene's motion
    /// (`Auto`, the default) or a fixed fraction of the support.
    pub skin: super::Skin,
}

/// How a step advances the state; both are second order and take the same time step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Predictor-corrector (Heun): two right-hand sides per step, the first at the step's
    /// start state.
    Heun,
    /// Kick-drift-kick leapfrog with predicted velocities (velocity Verlet as SPH codes use
    /// it): one right-hand side per step. The positions are the final ones,
    /// x + dt v + dt^2/2 a; the rates are evaluated there with the velocity, density, energy
    /// and deviator predicted to the step's end, and serve as the next step's first kick.
    #[default]
    Leapfrog,
}

impl Options {
    /// Every option inside its range, or an error naming the option, its value and the range.
    pub fn validate(&self) -> Result<(), SphError> {
        let check = |field: &str, v: Real, ok: bool, allowed: &str| {
            if ok {
                Ok(())
            } else {
                Err(crate::input(field, v, allowed))
            }
        };
        check(
            "options.av_alpha",
            self.av_alpha,
            self.av_alpha >= 0.0 && self.av_alpha.is_finite(),
            "[0, inf)",
        )?;
        check(
            "options.av_beta",
            self.av_beta,
            self.av_beta >= 0.0 && self.av_beta.is_finite(),
            "[0, inf)",
        )?;
        check(
            "options.av_eta2",
            self.av_eta2,
            self.av_eta2 > 0.0 && self.av_eta2 <= 1.0,
            "(0, 1]",
        )?;
        check(
            "options.cfl",
            self.cfl,
            self.cfl > 0.0 && self.cfl <= 1.0,
            "(0, 1]",
        )?;
        check(
            "options.accel_factor",
            self.accel_factor,
            self.accel_factor > 0.0 && self.accel_factor <= 1.0,
            "(0, 1]",
        )?;
        check(
            "options.dt_min",
            self.dt_min,
            self.dt_min >= 0.0 && self.dt_min.is_finite(),
            "[0, inf) s",
        )?;
        check(
            "options.dt_max",
            self.dt_max,
            self.dt_max > self.dt_min,
            "(dt_min, inf] s",
        )?;
        if let Some(eta) = self.adaptive_h {
            check(
                "options.adaptive_h",
                eta,
                eta > 0.0 && eta.is_finite(),
                "(0, inf)",
            )?;
        }
        if let Some(a) = self.artificial_stress {
            check(
                "options.artificial_stress.epsilon",
                a.epsilon,
                (0.0..=1.0).contains(&a.epsilon),
                "[0, 1]",
            )?;
            check(
                "options.artificial_stress.exponent",
                a.exponent as Real,
                (1..=16).contains(&a.exponent),
                "1..=16",
            )?;
            check(
                "options.artificial_stress.spacing",
                a.spacing,
                a.spacing > 0.0 && a.spacing.is_finite(),
                "(0, inf) m",
            )?;
        }
        if let Some(e) = self.xsph {
            check("options.xsph", e, (0.0..=1.0).contains(&e), "[0, 1]")?;
        }
        if let Some(z) = self.sleep {
            check(
                "options.sleep.quiet_speed",
                z.quiet_speed,
                z.quiet_speed >= 0.0 && z.quiet_speed.is_finite(),
                "[0, inf) m/s",
            )?;
            check(
                "options.sleep.quiet_stress",
                z.quiet_stress,
                z.quiet_stress >= 0.0 && z.quiet_stress.is_finite(),
                "[0, inf) Pa",
            )?;
        }
        if self.mirror[0] && self.axisymmetric {
            return Err(crate::input(
                "options.mirror[0]",
                "true in an axisymmetric run",
                "false: the axis r = 0 is already a mirror",
            ));
        }
        if self.block_levels > 0 {
            check(
                "options.block_levels",
                self.block_levels as Real,
                self.block_levels <= MAX_BLOCK_LEVELS,
                &format!("0..={MAX_BLOCK_LEVELS}"),
            )?;
            if self.integrator != Integrator::Leapfrog {
                return Err(crate::input(
                    "options.block_levels",
                    self.block_levels,
                    "0 with the Heun integrator: block steps are built on the leapfrog",
                ));
            }
            if self.reorder_every.is_some() {
                return Err(crate::input(
                    "options.block_levels",
                    self.block_levels,
                    "0 with reorder_every set: a reordering happens between whole steps",
                ));
            }
        }
        self.skin.validate()?;
        if let Some(k) = self.reorder_every {
            check(
                "options.reorder_every",
                k as Real,
                k >= 1,
                "1 or more steps",
            )?;
        }
        Ok(())
    }
}

impl Default for Options {
    /// alpha 1, beta 2, eta^2 0.01 (Monaghan & Gingold 1983, the usual impact values); CFL 0.25, acceleration factor 0.25.
    fn default() -> Self {
        Self {
            av_alpha: 1.0,
            av_beta: 2.0,
            av_eta2: 0.01,
            cfl: 0.25,
            accel_factor: 0.25,
            dt_min: 1e-15,
            dt_max: Real::INFINITY,
            adaptive_h: None,
            artificial_stress: None,
            corrected_gradient: true,
            xsph: None,
            balsara: false,
            reorder_every: None,
            axisymmetric: false,
            mirror: [false; 3],
            integrator: Integrator::Leapfrog,
            sleep: None,
            block_levels: 0,
            skin: super::Skin::Auto,
        }
    }
}
