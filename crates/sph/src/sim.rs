//! Particles (structure of arrays), the right-hand side and the predictor-corrector step.
//!
//! Equations (per pair, with grad_i W_ij = dW/dr (x_i - x_j) / r):
//! - continuity: drho_i/dt = sum_j m_j (v_i - v_j) . grad_i W_ij
//! - momentum:   dv_i/dt = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) grad_i W_ij
//! - energy:     de_i/dt = 1/2 sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) (v_i - v_j) . grad_i W_ij
//!
//! The pair force is antisymmetric, so linear momentum is conserved to round-off, and the energy
//! rate is the work of the same pair force, so total energy changes only by the integrator's
//! error. Pi_ij is the Monaghan-Gingold artificial viscosity.

use rayon::prelude::*;
use ricochet_units::Real;

use crate::eos::Eos;
use crate::forces::{self, Core, Features, PassParams, StressIn, Sums};
use crate::kernel;
use crate::neighbours::CellList;
use crate::strength::{artificial_stress, jaumann_rate, radial_return, Strength, Tensor};
use crate::SphError;

/// A material of the run: equation of state, strength, and the density range it may reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphMaterial {
    pub name: &'static str,
    pub eos: Eos,
    /// Densities outside (min, max) stop the run (kg/m3).
    pub density_bounds: (Real, Real),
    /// Deviatoric strength; `None` for a fluid.
    pub strength: Option<Strength>,
}

impl SphMaterial {
    /// A fluid (no strength).
    pub fn fluid(name: &'static str, eos: Eos, density_bounds: (Real, Real)) -> Self {
        Self {
            name,
            eos,
            density_bounds,
            strength: None,
        }
    }
}

/// Gray-Monaghan artificial stress: R_ij f^n with f = W(r) / W(dp).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArtificialStress {
    /// epsilon (0.3 in Gray et al. 2001).
    pub epsilon: Real,
    /// n (4).
    pub exponent: i32,
    /// The initial particle spacing dp (m).
    pub spacing: Real,
}

impl ArtificialStress {
    /// Gray, Monaghan & Swift (2001)'s choice, epsilon 0.3 and n = 4, at spacing `dp` (m).
    pub fn gray(dp: Real) -> Self {
        Self {
            epsilon: 0.3,
            exponent: 4,
            spacing: dp,
        }
    }
}

/// The particles, structure of arrays (SI).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Particles<const D: usize> {
    pub x: Vec<[Real; D]>,
    pub v: Vec<[Real; D]>,
    pub mass: Vec<Real>,
    pub rho: Vec<Real>,
    /// Specific internal energy (J/kg).
    pub e: Vec<Real>,
    /// Smoothing length (m).
    pub h: Vec<Real>,
    /// Body index (projectile, plate, ...).
    pub body: Vec<u16>,
    /// Index into the run's materials.
    pub material: Vec<u16>,
    /// Deviatoric stress (Pa), in-plane components.
    pub s: Vec<Tensor<D>>,
    /// Equivalent plastic strain.
    pub eps_p: Vec<Real>,
    /// Johnson-Cook damage in [0, 1].
    pub damage: Vec<Real>,
    /// Particles held at their initial velocity (a clamp, a rigid wall).
    pub fixed: Vec<bool>,
    /// Identity: the index the particle was pushed with. Reordering permutes the arrays;
    /// errors and output name particles by this id.
    pub id: Vec<u32>,
}

impl<const D: usize> Particles<D> {
    pub fn len(&self) -> usize {
        self.x.len()
    }
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
    /// Appends one particle.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        x: [Real; D],
        v: [Real; D],
        mass: Real,
        rho: Real,
        e: Real,
        h: Real,
        body: u16,
        material: u16,
    ) {
        self.x.push(x);
        self.v.push(v);
        self.mass.push(mass);
        self.rho.push(rho);
        self.e.push(e);
        self.h.push(h);
        self.body.push(body);
        self.material.push(material);
        self.s.push([[0.0; D]; D]);
        self.eps_p.push(0.0);
        self.damage.push(0.0);
        self.fixed.push(false);
        self.id.push(self.id.len() as u32);
    }
}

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
    /// alpha 1, beta 2, eta^2 0.01 (sph-reference 7); CFL 0.25, acceleration factor 0.25.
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
        }
    }
}

/// Time derivatives and the per-particle signal data of one RHS evaluation.
#[derive(Debug, Clone, Default)]
struct Rates<const D: usize> {
    /// The pair pass's sums: acceleration, density and energy rates, viscous signal,
    /// neighbour counts, velocity gradient and XSPH correction.
    sums: Sums<D>,
    /// Deviatoric stress rate and equivalent strain rate (strength materials; else empty).
    ds: Vec<Tensor<D>>,
    strain_rate: Vec<Real>,
    xsph_eps: Real,
}

/// Buffers a step reuses, so that a warm run allocates nothing per step.
#[derive(Debug, Clone, Default)]
struct StepBuffers<const D: usize> {
    x0: Vec<[Real; D]>,
    v0: Vec<[Real; D]>,
    rho0: Vec<Real>,
    e0: Vec<Real>,
    s0: Vec<Tensor<D>>,
    x1: Vec<[Real; D]>,
    v1: Vec<[Real; D]>,
    rho1: Vec<Real>,
    e1: Vec<Real>,
    s1: Vec<Tensor<D>>,
    rate: Vec<Real>,
    r0: Rates<D>,
    r1: Rates<D>,
}

/// Buffers of the pair pass: the packed per-particle records and one set of sums per thread.
#[derive(Debug, Clone, Default)]
struct PassBuffers<const D: usize> {
    core: Vec<Core<D>>,
    stress: Vec<StressIn<D>>,
    pool: Vec<Sums<D>>,
}

/// Wall time spent in each part of the step since the run began (s), for the throughput
/// report: where the time goes.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Building the cell list and the half neighbour list.
    pub search: Real,
    /// Packing the per-particle pair inputs (stress / rho^2, artificial stress).
    pub pack: Real,
    /// The pair pass: forces, density and energy rates, velocity gradient.
    pub pairs: Real,
    /// Per particle after the pass: corrected gradient, Jaumann rate, Balsara factors.
    pub gradients: Real,
    /// Equation of state, integration, radial return and damage, checks, time step.
    pub update: Real,
}

impl Timings {
    pub fn total(&self) -> Real {
        self.search + self.pack + self.pairs + self.gradients + self.update
    }
}

/// Conserved totals of the particles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Totals<const D: usize> {
    pub mass: Real,
    pub momentum: [Real; D],
    pub kinetic: Real,
    pub internal: Real,
}

impl<const D: usize> Totals<D> {
    pub fn energy(&self) -> Real {
        self.kinetic + self.internal
    }
}

/// A run: particles, materials, options, clock.
#[derive(Debug, Clone)]
pub struct Simulation<const D: usize> {
    pub particles: Particles<D>,
    pub materials: Vec<SphMaterial>,
    pub options: Options,
    pub time: Real,
    pub steps: u64,
    /// Smallest and largest time step taken.
    pub dt_range: (Real, Real),
    /// Pressure and sound speed after the last RHS.
    pub p: Vec<Real>,
    pub c: Vec<Real>,
    cells: CellList<D>,
    /// The support the pair list was built with (m), including its skin.
    cells_support: Real,
    /// Positions at the last build of the list (the skin is measured from them).
    x_at_build: Vec<[Real; D]>,
    /// Lists built and right-hand sides evaluated since the run began.
    pub list_builds: u64,
    pub evaluations: u64,
    /// Balsara factors from the last evaluation (1 before the first).
    balsara: Vec<Real>,
    /// Mean neighbour count at the last RHS.
    pub mean_neighbours: Real,
    /// Where the wall time went since the run began.
    pub timings: Timings,
    step_buf: StepBuffers<D>,
    pass_buf: PassBuffers<D>,
}

#[inline]
fn sub<const D: usize>(a: &[Real; D], b: &[Real; D]) -> [Real; D] {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] - b[k];
    }
    r
}

#[inline]
fn dot<const D: usize>(a: &[Real; D], b: &[Real; D]) -> Real {
    let mut s = 0.0;
    for k in 0..D {
        s += a[k] * b[k];
    }
    s
}

/// a b for D x D tensors.
fn mat_mul<const D: usize>(a: &Tensor<D>, b: &Tensor<D>) -> Tensor<D> {
    let mut r = [[0.0; D]; D];
    for i in 0..D {
        for j in 0..D {
            for k in 0..D {
                r[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    r
}

/// The inverse of a D x D matrix, `None` when it is near singular (a particle with too few
/// neighbours to correct).
fn inverse<const D: usize>(a: &Tensor<D>) -> Option<Tensor<D>> {
    let mut r = [[0.0; D]; D];
    match D {
        1 => {
            if a[0][0].abs() < 1e-3 {
                return None;
            }
            r[0][0] = 1.0 / a[0][0];
        }
        2 => {
            let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
            if det.abs() < 1e-3 {
                return None;
            }
            r[0][0] = a[1][1] / det;
            r[1][1] = a[0][0] / det;
            r[0][1] = -a[0][1] / det;
            r[1][0] = -a[1][0] / det;
        }
        _ => {
            let c = |i: usize, j: usize| a[i % 3][j % 3];
            let mut cof = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    cof[i][j] =
                        c(i + 1, j + 1) * c(i + 2, j + 2) - c(i + 1, j + 2) * c(i + 2, j + 1);
                }
            }
            let det = a[0][0] * cof[0][0] + a[0][1] * cof[0][1] + a[0][2] * cof[0][2];
            if det.abs() < 1e-3 {
                return None;
            }
            for i in 0..3 {
                for j in 0..3 {
                    r[i][j] = cof[j][i] / det;
                }
            }
        }
    }
    Some(r)
}

/// The velocity a particle moves with: its own, plus the XSPH correction when on.
#[inline]
fn drift<const D: usize>(r: &Rates<D>, v: &[[Real; D]], i: usize, k: usize) -> Real {
    v[i][k] + r.xsph_eps * r.sums.xsph.get(i).map_or(0.0, |x| x[k])
}

/// Verlet skin of the pair list, as a fraction of the support.
const SKIN: Real = 0.1;

impl<const D: usize> Simulation<D> {
    /// A run; checks that every particle's material exists and its state is finite and positive.
    pub fn new(
        particles: Particles<D>,
        materials: Vec<SphMaterial>,
        options: Options,
    ) -> Result<Self, SphError> {
        let n = particles.len();
        if n == 0 {
            return Err(crate::input("particles", 0, "at least one particle"));
        }
        options.validate()?;
        for (k, m) in materials.iter().enumerate() {
            let (lo, hi) = m.density_bounds;
            if !(lo >= 0.0 && lo < hi) {
                return Err(crate::input(
                    &format!("materials[{k}].density_bounds"),
                    format!("({lo}, {hi})"),
                    "0 <= min < max (kg/m3)",
                ));
            }
        }
        for i in 0..n {
            let m = particles.material[i] as usize;
            if m >= materials.len() {
                return Err(crate::input(
                    &format!("particles[{i}].material"),
                    m,
                    &format!("[0, {})", materials.len()),
                ));
            }
            for (what, v) in [
                ("mass", particles.mass[i]),
                ("rho", particles.rho[i]),
                ("h", particles.h[i]),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(crate::input(
                        &format!("particles[{i}].{what}"),
                        v,
                        "(0, inf)",
                    ));
                }
            }
            let finite = particles.x[i]
                .iter()
                .chain(&particles.v[i])
                .all(|c| c.is_finite())
                && particles.e[i].is_finite();
            if !finite {
                return Err(crate::input(
                    &format!("particles[{i}]"),
                    "non-finite position, velocity or energy",
                    "finite values",
                ));
            }
        }
        Ok(Self {
            particles,
            materials,
            options,
            time: 0.0,
            steps: 0,
            dt_range: (Real::INFINITY, 0.0),
            p: vec![0.0; n],
            c: vec![0.0; n],
            cells: CellList::default(),
            cells_support: 0.0,
            x_at_build: Vec::new(),
            list_builds: 0,
            evaluations: 0,
            balsara: vec![1.0; n],
            mean_neighbours: 0.0,
            timings: Timings::default(),
            step_buf: StepBuffers::default(),
            pass_buf: PassBuffers::default(),
        })
    }

    /// Sets every density to the SPH summation sum_j m_j W_ij (self included), the estimate the
    /// continuity equation then evolves consistently. Use it for initial states with density
    /// jumps (a Riemann problem): continuity density started from a sharp step that the kernel
    /// cannot represent drifts by the difference and can turn negative at the jump.
    pub fn density_by_summation(&mut self) {
        let n = self.particles.len();
        let h_max = self.particles.h.iter().copied().fold(0.0, Real::max);
        let x = self.particles.x.clone();
        self.cells.build(&x, kernel::SUPPORT * h_max);
        let (m, h) = (&self.particles.mass, &self.particles.h);
        let mut rho: Vec<Real> = (0..n).map(|i| m[i] * kernel::w(D, 0.0, h[i])).collect();
        for (i, j) in self.cells.pairs() {
            let (i, j) = (i as usize, j as usize);
            let d = sub(&x[i], &x[j]);
            let w = kernel::w(D, dot(&d, &d).sqrt(), 0.5 * (h[i] + h[j]));
            rho[i] += m[j] * w;
            rho[j] += m[i] * w;
        }
        self.particles.rho = rho;
        // The list now has no skin: the next evaluation rebuilds it.
        self.cells_support = 0.0;
    }

    /// Permutes every particle array along a Morton curve of the particles' cells (cell size
    /// one support). Physics is unchanged; only the memory order (and so the order of sums)
    /// changes. Particles keep their `id`.
    pub fn reorder_morton(&mut self) {
        let p = &self.particles;
        let n = p.len();
        if n < 2 {
            return;
        }
        let h_max = p.h.iter().copied().fold(0.0, Real::max);
        let cell = kernel::SUPPORT * h_max;
        let mut lo = [Real::INFINITY; D];
        for x in &p.x {
            for k in 0..D {
                lo[k] = lo[k].min(x[k]);
            }
        }
        let key = |x: &[Real; D]| -> u64 {
            // Interleave the bits of the cell coordinates (21 bits each in 3-D).
            let bits = 63 / D as u32;
            let mut k = 0u64;
            let c: Vec<u64> = (0..D)
                .map(|d| (((x[d] - lo[d]) / cell) as u64).min((1u64 << bits) - 1))
                .collect();
            for b in 0..bits {
                for (d, cd) in c.iter().enumerate() {
                    k |= ((cd >> b) & 1) << (b as usize * D + d);
                }
            }
            k
        };
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&i| (key(&p.x[i]), i));
        fn permute<T: Clone>(v: &mut Vec<T>, order: &[usize]) {
            if v.len() == order.len() {
                *v = order.iter().map(|&i| v[i].clone()).collect();
            }
        }
        let p = &mut self.particles;
        permute(&mut p.x, &order);
        permute(&mut p.v, &order);
        permute(&mut p.mass, &order);
        permute(&mut p.rho, &order);
        permute(&mut p.e, &order);
        permute(&mut p.h, &order);
        permute(&mut p.body, &order);
        permute(&mut p.material, &order);
        permute(&mut p.s, &order);
        permute(&mut p.eps_p, &order);
        permute(&mut p.damage, &order);
        permute(&mut p.fixed, &order);
        permute(&mut p.id, &order);
        permute(&mut self.p, &order);
        permute(&mut self.c, &order);
        permute(&mut self.balsara, &order);
        self.cells_support = 0.0;
    }

    /// What a checkpoint needs beyond the particles for the continued run to match the
    /// uninterrupted one to the bit: the support and positions the neighbour list was built
    /// with (the list's order follows them) and the lagged Balsara factors.
    pub(crate) fn resume_state(&self) -> (Real, &[[Real; D]], &[Real]) {
        (self.cells_support, &self.x_at_build, &self.balsara)
    }

    /// Restores [`Self::resume_state`]: rebuilds the neighbour list from the same positions and
    /// support.
    pub(crate) fn set_resume_state(
        &mut self,
        support: Real,
        x_at_build: Vec<[Real; D]>,
        balsara: Vec<Real>,
    ) {
        self.balsara = balsara;
        if !x_at_build.is_empty() && support > 0.0 {
            self.cells.build(&x_at_build, support);
            self.cells_support = support;
        } else {
            self.cells_support = 0.0;
        }
        self.x_at_build = x_at_build;
    }

    /// Conserved totals now.
    pub fn totals(&self) -> Totals<D> {
        let p = &self.particles;
        let mut t = Totals {
            mass: 0.0,
            momentum: [0.0; D],
            kinetic: 0.0,
            internal: 0.0,
        };
        for i in 0..p.len() {
            t.mass += p.mass[i];
            for k in 0..D {
                t.momentum[k] += p.mass[i] * p.v[i][k];
            }
            t.kinetic += 0.5 * p.mass[i] * dot(&p.v[i], &p.v[i]);
            t.internal += p.mass[i] * p.e[i];
        }
        t
    }

    fn update_eos(&mut self, rho: &[Real], e: &[Real]) {
        let mats = &self.materials;
        let mat = &self.particles.material;
        self.p
            .par_iter_mut()
            .zip(self.c.par_iter_mut())
            .enumerate()
            .for_each(|(i, (p, c))| {
                let m = &mats[mat[i] as usize];
                let (pp, cc) = m.eos.pressure_sound(rho[i], e[i]);
                *p = pp;
                // Solids signal at the longitudinal speed: c^2 + 4G / (3 rho).
                *c = match m.strength {
                    Some(st) => (cc * cc + 4.0 * st.shear_modulus / (3.0 * rho[i])).sqrt(),
                    None => cc,
                };
            });
    }

    /// Whether any material of the run has strength.
    fn has_strength(&self) -> bool {
        self.materials.iter().any(|m| m.strength.is_some())
    }

    /// The rates at state (x, v, rho, S) into `out`; pressure and sound speed must be current.
    ///
    /// One pass over the pairs accumulates the forces, the density and energy rates and, for
    /// strength materials, the velocity gradient and its correction matrix: the stress that
    /// the forces need depends only on the current S and p, not on this evaluation's gradient.
    fn rates(
        &mut self,
        x: &[[Real; D]],
        v: &[[Real; D]],
        rho: &[Real],
        s: &[Tensor<D>],
        out: &mut Rates<D>,
    ) {
        let n = x.len();
        let clock = std::time::Instant::now();
        if let Some(eta) = self.options.adaptive_h {
            let p = &mut self.particles;
            for i in 0..n {
                p.h[i] = eta * (p.mass[i] / rho[i]).powf(1.0 / D as Real);
            }
        }
        let h_max = self.particles.h.iter().copied().fold(0.0, Real::max);
        // A Verlet skin: the list is built 10 % wider than the support and kept, over
        // evaluations and steps, while it still holds every interacting pair: while no two
        // particles have closed in by more than the skin since the build. The pair loop checks
        // the true support.
        let need = kernel::SUPPORT * h_max;
        // How far the particles moved relative to one another: every pair's separation has
        // changed by at most twice the largest distance of a displacement from the centre c of
        // the displacements' box (|d_i - d_j| <= |d_i - c| + |d_j - c|). Measured from c, not
        // from zero, so a debris cloud flying off as a whole does not force rebuilds.
        let moved = if self.x_at_build.len() == n {
            let build = &self.x_at_build;
            let (lo, hi) = build
                .par_iter()
                .zip(x.par_iter())
                .map(|(a, b)| {
                    let d = sub(b, a);
                    (d, d)
                })
                .reduce(
                    || ([Real::INFINITY; D], [Real::NEG_INFINITY; D]),
                    |(l1, h1), (l2, h2)| {
                        let (mut l, mut h) = (l1, h1);
                        for k in 0..D {
                            l[k] = l[k].min(l2[k]);
                            h[k] = h[k].max(h2[k]);
                        }
                        (l, h)
                    },
                );
            let mut c = [0.0; D];
            for k in 0..D {
                c[k] = 0.5 * (lo[k] + hi[k]);
            }
            build
                .par_iter()
                .zip(x.par_iter())
                .map(|(a, b)| {
                    let d = sub(&sub(b, a), &c);
                    dot(&d, &d)
                })
                .reduce(|| 0.0, Real::max)
                .sqrt()
        } else {
            Real::INFINITY
        };
        // Not `>=` alone: a NaN displacement must rebuild (and then fail the checks).
        let reuse = self.cells_support >= need + 2.0 * moved;
        if !reuse {
            self.cells_support = need * (1.0 + SKIN);
            self.cells.build(x, self.cells_support);
            self.x_at_build.clear();
            self.x_at_build.extend_from_slice(x);
            self.list_builds += 1;
        }
        self.evaluations += 1;
        let t_search = clock.elapsed().as_secs_f64();
        let strength = self.has_strength();
        let o = self.options;
        let features = Features {
            strength,
            // The velocity gradient serves the stress rate and the Balsara switch.
            gradient: strength || o.balsara,
            correction: strength && o.corrected_gradient,
            artificial_stress: strength && o.artificial_stress.is_some(),
            xsph: o.xsph.is_some(),
        };
        if self.balsara.len() != n {
            self.balsara = vec![1.0; n];
        }
        // Per particle, before the pair loop: the packed record, and for strength sigma/rho^2
        // with damage and the artificial stress R (from the undivided stress).
        let (m, h, p, c, bal) = (
            &self.particles.mass,
            &self.particles.h,
            &self.p,
            &self.c,
            &self.balsara,
        );
        let buf = &mut self.pass_buf;
        buf.core.resize(n, Core::default());
        buf.core.par_iter_mut().enumerate().for_each(|(i, r)| {
            *r = Core {
                x: x[i],
                v: v[i],
                m: m[i],
                rho: rho[i],
                c: c[i],
                h: h[i],
                vol: m[i] / rho[i],
                bal: if o.balsara { bal[i] } else { 1.0 },
                pr: p[i] / (rho[i] * rho[i]),
            }
        });
        if strength {
            let dmg = &self.particles.damage;
            buf.stress.resize(n, StressIn::default());
            buf.stress.par_iter_mut().enumerate().for_each(|(i, r)| {
                let d = dmg[i].clamp(0.0, 1.0);
                let pe = if p[i] < 0.0 { (1.0 - d) * p[i] } else { p[i] };
                let mut t = [[0.0; D]; D];
                for a in 0..D {
                    for b in 0..D {
                        t[a][b] = (1.0 - d) * s[i][a][b];
                    }
                    t[a][a] -= pe;
                }
                r.r = match o.artificial_stress {
                    Some(a) => artificial_stress(&t, rho[i], a.epsilon),
                    None => [[0.0; D]; D],
                };
                let r2 = rho[i] * rho[i];
                for row in t.iter_mut() {
                    for c in row.iter_mut() {
                        *c /= r2;
                    }
                }
                r.t = t;
            });
        } else {
            buf.stress.clear();
        }
        let t_pack = clock.elapsed().as_secs_f64();
        let params = PassParams {
            av_alpha: o.av_alpha,
            av_beta: o.av_beta,
            av_eta2: o.av_eta2,
            as_spacing: o.artificial_stress.map_or(0.0, |a| a.spacing),
            as_exponent: o.artificial_stress.map_or(0, |a| a.exponent),
        };
        forces::pass(
            &self.cells,
            &buf.core,
            &buf.stress,
            &params,
            features,
            &mut buf.pool,
        );
        // The result moves out of the pool; the caller's old buffers go back in its place.
        std::mem::swap(&mut out.sums, &mut buf.pool[0]);
        let t_pairs = clock.elapsed().as_secs_f64();
        out.ds.clear();
        out.strain_rate.clear();
        if strength {
            let mats = &self.materials;
            let mat = &self.particles.material;
            let grad = &out.sums.grad;
            out.ds.resize(n, [[0.0; D]; D]);
            out.strain_rate.resize(n, 0.0);
            out.ds
                .par_iter_mut()
                .zip(out.strain_rate.par_iter_mut())
                .enumerate()
                .for_each(|(i, (ds, rate))| {
                    if let Some(st) = mats[mat[i] as usize].strength {
                        let g = &grad[i];
                        // With the linear correction L M^-1, exact for linear velocity fields,
                        // also at free surfaces (sph-reference 7.6); only in the stress rate.
                        let lc = match (o.corrected_gradient, inverse(&forces::symmetric(&g.m))) {
                            (true, Some(mi)) => mat_mul(&g.l, &mi),
                            _ => g.l,
                        };
                        (*ds, *rate) = jaumann_rate(&s[i], &lc, st.shear_modulus);
                    }
                });
        }
        // Fixed particles feel no force; the neighbour count is summed in the same pass (exact in
        // any order: integers well below 2^53).
        let fixed = &self.particles.fixed;
        let neighbours: Real = out
            .sums
            .acc
            .par_iter_mut()
            .zip(fixed.par_iter())
            .map(|(a, &f)| {
                if f {
                    a.a = [0.0; D];
                }
                a.neighbours as Real
            })
            .sum();
        out.xsph_eps = o.xsph.unwrap_or(0.0);
        if o.balsara {
            let (h, c) = (&self.particles.h, &self.c);
            let grad = &out.sums.grad;
            self.balsara.iter_mut().enumerate().for_each(|(i, f)| {
                let l = &grad[i].l;
                let div: Real = (0..D).map(|k| l[k][k]).sum::<Real>().abs();
                let mut curl2 = 0.0;
                for a in 0..D {
                    for b in a + 1..D {
                        curl2 += (l[a][b] - l[b][a]).powi(2);
                    }
                }
                *f = div / (div + curl2.sqrt() + 1e-4 * c[i] / h[i]);
            });
        }
        self.mean_neighbours = neighbours / n as Real;
        let t_end = clock.elapsed().as_secs_f64();
        let t = &mut self.timings;
        t.search += t_search;
        t.pack += t_pack - t_search;
        t.pairs += t_pairs - t_pack;
        t.gradients += t_end - t_pairs;
    }

    /// The stable time step for the current rates: CFL on the signal speed (sound speed plus
    /// the AV term) and the acceleration limit, over particles that have neighbours.
    fn time_step(&self, r: &Rates<D>) -> (Real, usize) {
        let o = self.options;
        let (h, c, v, m) = (
            &self.particles.h,
            &self.c,
            &self.particles.v,
            &self.particles.mass,
        );
        // Free particles (no neighbours: debris in flight) feel no force, but must not cross a
        // plate in one step: they move at most a CFL fraction of h per step relative to the
        // centre of mass (a frame-independent speed).
        let (mv, mass) = (0..v.len())
            .into_par_iter()
            .map(|i| {
                let mut p = [0.0; D];
                for k in 0..D {
                    p[k] = m[i] * v[i][k];
                }
                (p, m[i])
            })
            .reduce(
                || ([0.0; D], 0.0),
                |(a, ma), (b, mb)| {
                    let mut p = a;
                    for k in 0..D {
                        p[k] += b[k];
                    }
                    (p, ma + mb)
                },
            );
        let mut v_cm = [0.0; D];
        for k in 0..D {
            v_cm[k] = mv[k] / mass;
        }
        let limit = |i: usize| -> Real {
            let acc = &r.sums.acc[i];
            if acc.neighbours == 0 {
                let rel = dot(&sub(&v[i], &v_cm), &sub(&v[i], &v_cm)).sqrt();
                return if rel > 0.0 {
                    o.cfl * h[i] / rel
                } else {
                    Real::INFINITY
                };
            }
            let signal = c[i] + 1.2 * (o.av_alpha * c[i] + o.av_beta * acc.mu_max);
            let mut dt = if signal > 0.0 {
                o.cfl * h[i] / signal
            } else {
                Real::INFINITY
            };
            let a = dot(&acc.a, &acc.a).sqrt();
            if a > 0.0 {
                dt = dt.min(o.accel_factor * (h[i] / a).sqrt());
            }
            dt
        };
        // The smallest, ties to the lower index, so the answer does not depend on the threads;
        // a NaN limit wins (it must stop the run, not be skipped).
        let pick = |a: (Real, usize), b: (Real, usize)| {
            let a_first = if a.0.is_nan() || b.0.is_nan() {
                a.0.is_nan() && (!b.0.is_nan() || a.1 < b.1)
            } else {
                a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
            };
            if a_first {
                a
            } else {
                b
            }
        };
        let best = (0..self.particles.len())
            .into_par_iter()
            .map(|i| (limit(i), i))
            .reduce(|| (Real::INFINITY, usize::MAX), pick);
        if best.0.is_nan() || best.0 < o.dt_max {
            best
        } else {
            (o.dt_max, usize::MAX)
        }
    }

    /// Checks every particle for non-finite values and density bounds.
    fn check(
        &self,
        rho: &[Real],
        e: &[Real],
        x: &[[Real; D]],
        v: &[[Real; D]],
    ) -> Result<(), SphError> {
        let mats = &self.materials;
        let mat = &self.particles.material;
        // Without short circuits (`&`, not `&&`): the test of a block is straight-line code.
        let sound = |i: usize| {
            let (lo, hi) = mats[mat[i] as usize].density_bounds;
            let mut ok = e[i].is_finite() & rho[i].is_finite() & (rho[i] >= lo) & (rho[i] <= hi);
            for k in 0..D {
                ok &= x[i][k].is_finite() & v[i][k].is_finite();
            }
            ok
        };
        // In parallel by blocks (a rayon item per particle costs more than its test), the
        // first unsound particle: the lowest index, whatever the threads. Then what is wrong
        // with it.
        const BLOCK: usize = 2048;
        let n = rho.len();
        let block = |b: usize| b * BLOCK..((b + 1) * BLOCK).min(n);
        let Some(b) = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .position_first(|b| !block(b).fold(true, |ok, i| ok & sound(i)))
        else {
            return Ok(());
        };
        let i = block(b)
            .find(|&i| !sound(i))
            .expect("a block that failed has an unsound particle");
        let bad = |q: &'static str, value: Real| SphError::Blowup {
            time: self.time,
            step: self.steps,
            particle: self.particles.id[i] as usize,
            body: self.particles.body[i],
            quantity: q,
            value,
        };
        if let Some(&c) = x[i].iter().find(|c| !c.is_finite()) {
            return Err(bad("position", c));
        }
        if let Some(&c) = v[i].iter().find(|c| !c.is_finite()) {
            return Err(bad("velocity", c));
        }
        if !e[i].is_finite() {
            return Err(bad("specific internal energy", e[i]));
        }
        if !rho[i].is_finite() {
            return Err(bad("density", rho[i]));
        }
        Err(SphError::DensityOutOfBounds {
            time: self.time,
            step: self.steps,
            particle: self.particles.id[i] as usize,
            body: self.particles.body[i],
            density: rho[i],
            bounds: mats[mat[i] as usize].density_bounds,
        })
    }

    /// One predictor-corrector (Heun) step; returns the time step taken.
    pub fn step(&mut self) -> Result<Real, SphError> {
        if let Some(k) = self.options.reorder_every {
            if k > 0 && self.steps.is_multiple_of(k) {
                self.reorder_morton();
            }
        }
        // The buffers move out for the step (no copy) and back in, also on an error.
        let mut buf = std::mem::take(&mut self.step_buf);
        let clock = std::time::Instant::now();
        let before = self.timings;
        // Inside the pool for the whole step: a parallel loop started from outside it is
        // handed to the pool and waited for, a round trip per loop that small runs feel.
        let r = rayon::scope(|_| self.step_with(&mut buf));
        let inner = self.timings.total() - before.total();
        self.timings.update += clock.elapsed().as_secs_f64() - inner;
        self.step_buf = buf;
        r
    }

    fn step_with(&mut self, b: &mut StepBuffers<D>) -> Result<Real, SphError> {
        // The state as handed in (a caller may have changed it) must be sound first, so a bad
        // value is reported at its particle, before the forces spread it to the neighbours.
        {
            let p = &self.particles;
            self.check(&p.rho, &p.e, &p.x, &p.v)?;
        }
        b.x0.clone_from(&self.particles.x);
        b.v0.clone_from(&self.particles.v);
        b.rho0.clone_from(&self.particles.rho);
        b.e0.clone_from(&self.particles.e);
        b.s0.clone_from(&self.particles.s);
        self.update_eos(&b.rho0, &b.e0);
        self.rates(&b.x0, &b.v0, &b.rho0, &b.s0, &mut b.r0);
        let (dt, who) = self.time_step(&b.r0);
        if dt == Real::INFINITY {
            return Err(SphError::UnboundedTimeStep {
                time: self.time,
                step: self.steps,
            });
        }
        if !(dt.is_finite() && dt >= self.options.dt_min) {
            let i = if who == usize::MAX { 0 } else { who };
            return Err(SphError::TimeStepCollapse {
                time: self.time,
                step: self.steps,
                dt,
                particle: self.particles.id[i] as usize,
                body: self.particles.body[i],
            });
        }
        let n = b.x0.len();
        // Predictor: state 1 = state 0 + dt rates 0, written in one pass.
        b.x1.resize(n, [0.0; D]);
        b.v1.resize(n, [0.0; D]);
        b.rho1.resize(n, 0.0);
        b.e1.resize(n, 0.0);
        let r0 = &b.r0;
        let strength = !r0.ds.is_empty();
        let (x0, v0, rho0, e0) = (&b.x0, &b.v0, &b.rho0, &b.e0);
        b.x1.par_iter_mut()
            .zip(b.v1.par_iter_mut())
            .zip(b.rho1.par_iter_mut())
            .zip(b.e1.par_iter_mut())
            .enumerate()
            .for_each(|(i, (((x1, v1), rho1), e1))| {
                let acc = &r0.sums.acc[i];
                for k in 0..D {
                    x1[k] = x0[i][k] + dt * drift(r0, v0, i, k);
                    v1[k] = v0[i][k] + dt * acc.a[k];
                }
                *rho1 = rho0[i] + dt * acc.drho;
                *e1 = e0[i] + dt * acc.de;
            });
        if strength {
            b.s1.resize(n, [[0.0; D]; D]);
            b.s1.par_iter_mut().enumerate().for_each(|(i, s1)| {
                for a in 0..D {
                    for c in 0..D {
                        s1[a][c] = b.s0[i][a][c] + dt * r0.ds[i][a][c];
                    }
                }
            });
            // The predicted deviator is returned to the yield surface too (no strain recorded).
            self.plasticity(&mut b.s1, &b.e1, &r0.strain_rate, false);
        } else {
            b.s1.clone_from(&b.s0);
        }
        self.check(&b.rho1, &b.e1, &b.x1, &b.v1)?;
        self.update_eos(&b.rho1, &b.e1);
        self.rates(&b.x1, &b.v1, &b.rho1, &b.s1, &mut b.r1);
        // Corrector: the trapezoidal average of the two rates.
        let (r0, r1) = (&b.r0, &b.r1);
        let p = &mut self.particles;
        let (x0, v0, v1, rho0, e0, s0) = (&b.x0, &b.v0, &b.v1, &b.rho0, &b.e0, &b.s0);
        p.x.par_iter_mut()
            .zip(p.v.par_iter_mut())
            .zip(p.rho.par_iter_mut())
            .zip(p.e.par_iter_mut())
            .enumerate()
            .for_each(|(i, (((x, v), rho), e))| {
                let (a0, a1) = (&r0.sums.acc[i], &r1.sums.acc[i]);
                for k in 0..D {
                    x[k] = x0[i][k] + 0.5 * dt * (drift(r0, v0, i, k) + drift(r1, v1, i, k));
                    v[k] = v0[i][k] + 0.5 * dt * (a0.a[k] + a1.a[k]);
                }
                *rho = rho0[i] + 0.5 * dt * (a0.drho + a1.drho);
                *e = e0[i] + 0.5 * dt * (a0.de + a1.de);
            });
        if strength {
            p.s.par_iter_mut().enumerate().for_each(|(i, s)| {
                for a in 0..D {
                    for c in 0..D {
                        s[a][c] = s0[i][a][c] + 0.5 * dt * (r0.ds[i][a][c] + r1.ds[i][a][c]);
                    }
                }
            });
        }
        if strength {
            let mut s = std::mem::take(&mut self.particles.s);
            let e = std::mem::take(&mut self.particles.e);
            b.rate.clear();
            b.rate
                .extend((0..n).map(|i| 0.5 * (r0.strain_rate[i] + r1.strain_rate[i])));
            self.plasticity(&mut s, &e, &b.rate, true);
            (self.particles.s, self.particles.e) = (s, e);
        }
        self.time += dt;
        self.steps += 1;
        self.dt_range = (self.dt_range.0.min(dt), self.dt_range.1.max(dt));
        {
            let p = &self.particles;
            self.check(&p.rho, &p.e, &p.x, &p.v)?;
        }
        // Moved out and back rather than copied: update_eos borrows self mutably.
        let (rho, e) = (
            std::mem::take(&mut self.particles.rho),
            std::mem::take(&mut self.particles.e),
        );
        self.update_eos(&rho, &e);
        (self.particles.rho, self.particles.e) = (rho, e);
        Ok(dt)
    }

    /// Radial return of every strength particle's deviator; with `record`, the plastic strain
    /// and the Johnson-Cook damage (D += d eps_p / eps_f) are accumulated.
    fn plasticity(&mut self, s: &mut [Tensor<D>], e: &[Real], rate: &[Real], record: bool) {
        let p = &mut self.particles;
        let (mats, mat, pressure) = (&self.materials, &p.material, &self.p);
        s.par_iter_mut()
            .zip(p.eps_p.par_iter_mut())
            .zip(p.damage.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((s, eps_p), damage))| {
                let Some(st) = mats[mat[i] as usize].strength else {
                    return;
                };
                let eq = crate::strength::von_mises(s);
                // Below a cheap floor of the yield stress the radial return does nothing: skip
                // the flow stress's powers and logarithms (the same result).
                if st.surely_elastic(eq, e[i]) {
                    return;
                }
                let Some(y) = st.yield_stress(*eps_p, rate[i], e[i]) else {
                    return;
                };
                let dep = radial_return(s, y, st.shear_modulus);
                if record && dep > 0.0 {
                    *eps_p += dep;
                    // Triaxiality sigma* = mean stress / von Mises = -p / sigma_eq.
                    let star = if eq > 0.0 { -pressure[i] / eq } else { 0.0 };
                    if let Some(ef) = st.failure_strain(star, rate[i], e[i]) {
                        *damage = (*damage + dep / ef).min(1.0);
                    }
                }
            });
    }

    /// One step, shortened if needed so that it does not pass `t_end`; returns the step taken.
    pub fn step_toward(&mut self, t_end: Real) -> Result<Real, SphError> {
        let saved = self.options.dt_max;
        self.options.dt_max = saved.min(t_end - self.time);
        let r = self.step();
        self.options.dt_max = saved;
        r
    }

    /// Steps until `t_end` (the last step is shortened to land on it).
    pub fn run_until(&mut self, t_end: Real) -> Result<(), SphError> {
        while self.time < t_end * (1.0 - 1e-12) {
            self.step_toward(t_end)?;
        }
        Ok(())
    }
}
