//! The predictor-corrector (Heun) step: time-step selection, predictor, corrector, plasticity
//! and the soundness checks around them.

use rayon::prelude::*;
use ricochet_units::Real;

use super::rates::Rates;
use super::{par_copy, Integrator, Simulation};
use crate::math::{dot, sub, Tensor};
use crate::SphError;

/// Buffers a step reuses, so that a warm run allocates nothing per step.
#[derive(Debug, Clone, Default)]
pub(crate) struct StepBuffers<const D: usize> {
    pub(super) x0: Vec<[Real; D]>,
    pub(super) v0: Vec<[Real; D]>,
    pub(super) rho0: Vec<Real>,
    pub(super) e0: Vec<Real>,
    pub(super) s0: Vec<Tensor<D>>,
    pub(super) x1: Vec<[Real; D]>,
    pub(super) v1: Vec<[Real; D]>,
    pub(super) rho1: Vec<Real>,
    pub(super) e1: Vec<Real>,
    pub(super) s1: Vec<Tensor<D>>,
    pub(super) rate: Vec<Real>,
    /// The particles reflected at a mirror in the last step, with their axes.
    pub(super) reflected: Vec<(u32, u8)>,
    pub(super) r0: Rates<D>,
    pub(super) r1: Rates<D>,
    /// Leapfrog: the fingerprint of the state that `r0` serves as the first kick of (the end
    /// state of the last step); `None` when `r0` must be evaluated afresh.
    pub(crate) r0_for: Option<u64>,
}

impl<const D: usize> StepBuffers<D> {
    /// The leapfrog's cached rates, for a checkpoint: acceleration, density and energy rates,
    /// viscous signal and neighbour count, XSPH sums, deviator rates and strain rates.
    pub(crate) fn cached(&self) -> Option<&Rates<D>> {
        self.r0_for.map(|_| &self.r0)
    }

    pub(crate) fn cached_mut(&mut self) -> &mut Rates<D> {
        &mut self.r0
    }

    pub(crate) fn set_cached(&mut self, r: Rates<D>, fingerprint: u64) {
        self.r0 = r;
        self.r0_for = Some(fingerprint);
    }
}

/// An order-sensitive fingerprint of the state a step starts from: a leapfrog step reuses the
/// last step's rates only for the very state they were evaluated for, so a caller that changed
/// a particle gets a fresh evaluation instead of stale rates (a reordering permutes them along).
///
/// Per particle a sum of each word times its own odd constant (independent multiplies that
/// pipeline, not a serial chain: half the cost, measured), then mixed with the index. A change
/// of one word always changes the sum (an odd factor is invertible modulo 2^64) and so the
/// fingerprint (the mix is a bijection); two particles' states swapped change it through the
/// index.
pub(crate) fn fingerprint<const D: usize>(p: &super::Particles<D>) -> u64 {
    const K: u64 = 0x9e37_79b9_7f4a_7c15;
    // Odd constants, one per word of a particle.
    const W: [u64; 8] = [
        0xd6e8_feb8_6659_fd93,
        0xa076_1d64_78bd_642f,
        0xe703_7ed1_a0b4_28db,
        0x8ebc_6af0_9c88_c6e3,
        0x5899_65cc_7537_4cc3,
        0x1d8e_4e27_c47d_124f,
        0xc2b2_ae3d_27d4_eb4f,
        0x1656_67b1_9e37_79f9,
    ];
    let word = |k: usize| W[k % 8].wrapping_add(2 * (k / 8) as u64);
    let one = |i: usize| -> u64 {
        let mut sum = (p.id[i] as u64).wrapping_mul(word(0));
        let mut k = 1;
        let mut add = |v: Real| {
            sum = sum.wrapping_add(v.to_bits().wrapping_mul(word(k)));
            k += 1;
        };
        for c in 0..D {
            add(p.x[i][c]);
            add(p.v[i][c]);
            for d in 0..D {
                add(p.s[i][c][d]);
            }
        }
        for v in [p.rho[i], p.e[i], p.h[i], p.mass[i], p.damage[i], p.eps_p[i]] {
            add(v);
        }
        let flags = p.fixed[i] as u64 | (p.material[i] as u64) << 1;
        sum = sum.wrapping_add(flags.wrapping_mul(word(k)));
        ((sum ^ (i as u64).wrapping_mul(K)).wrapping_mul(K)).rotate_left(29)
    };
    const BLOCK: usize = 4096;
    let n = p.len();
    (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|b| (b * BLOCK..((b + 1) * BLOCK).min(n)).fold(0u64, |h, i| h.wrapping_add(one(i))))
        .reduce(|| 0, u64::wrapping_add)
}

/// The velocity a particle moves with: its own, plus the XSPH correction when on.
#[inline]
pub(super) fn drift<const D: usize>(r: &Rates<D>, v: &[[Real; D]], i: usize, k: usize) -> Real {
    v[i][k] + r.xsph_eps * r.sums.xsph.get(i).map_or(0.0, |x| x[k])
}

/// Positions, velocities, densities and energies to write.
pub(super) type StateMut<'a, const D: usize> = (
    &'a mut [[Real; D]],
    &'a mut [[Real; D]],
    &'a mut [Real],
    &'a mut [Real],
);

/// A step's start state and rates, as the predictor and the corrector read them.
pub(super) struct Start<'a, const D: usize> {
    pub(super) x0: &'a [[Real; D]],
    pub(super) v0: &'a [[Real; D]],
    pub(super) rho0: &'a [Real],
    pub(super) e0: &'a [Real],
    pub(super) s0: &'a [Tensor<D>],
    pub(super) r0: &'a Rates<D>,
}

/// The [`Start`] of step buffers `b`, borrowing only its start fields (a macro, so the
/// caller may write the others meanwhile).
macro_rules! start_of {
    ($b:expr) => {
        $crate::sim::step::Start {
            x0: &$b.x0,
            v0: &$b.v0,
            rho0: &$b.rho0,
            e0: &$b.e0,
            s0: &$b.s0,
            r0: &$b.r0,
        }
    };
}
pub(super) use start_of;

impl<const D: usize> Start<'_, D> {
    /// Every particle's predicted position, velocity, density and energy into the arrays,
    /// `t(i)` the time since particle i's start.
    pub(super) fn predict_all(
        &self,
        (x, v, rho, e): StateMut<'_, D>,
        t: impl Fn(usize) -> Real + Sync,
        kick: bool,
    ) {
        x.par_iter_mut()
            .zip(v.par_iter_mut())
            .zip(rho.par_iter_mut())
            .zip(e.par_iter_mut())
            .enumerate()
            .for_each(|(i, (((x, v), rho), e))| {
                (*x, *v, *rho, *e) = self.predicted(i, t(i), kick);
            });
    }

    /// Every particle's predicted deviator (before the radial return) into `s`.
    pub(super) fn predict_deviators(&self, s: &mut [Tensor<D>], t: impl Fn(usize) -> Real + Sync) {
        s.par_iter_mut()
            .enumerate()
            .for_each(|(i, s)| *s = self.predicted_deviator(i, t(i)));
    }

    /// Particle i's position, velocity, density and energy a time t after the start by the
    /// start's rates (the leapfrog's positions with the half kick: `kick`).
    #[inline]
    pub(super) fn predicted(
        &self,
        i: usize,
        t: Real,
        kick: bool,
    ) -> ([Real; D], [Real; D], Real, Real) {
        let acc = &self.r0.sums.acc[i];
        let (mut x, mut v) = ([0.0; D], [0.0; D]);
        for k in 0..D {
            let half = if kick { 0.5 * t * acc.a[k] } else { 0.0 };
            x[k] = self.x0[i][k] + t * (drift(self.r0, self.v0, i, k) + half);
            v[k] = self.v0[i][k] + t * acc.a[k];
        }
        (x, v, self.rho0[i] + t * acc.drho, self.e0[i] + t * acc.de)
    }

    /// Particle i's deviator a time t after the start (before the radial return).
    #[inline]
    pub(super) fn predicted_deviator(&self, i: usize, t: Real) -> Tensor<D> {
        let mut s = [[0.0; D]; D];
        for a in 0..D {
            for c in 0..D {
                s[a][c] = self.s0[i][a][c] + t * self.r0.ds[i][a][c];
            }
        }
        s
    }

    /// The trapezoidal corrector over `dt` with the rates `r1` at the end: velocity, density
    /// and energy.
    #[inline]
    pub(super) fn corrected(&self, r1: &Rates<D>, i: usize, dt: Real) -> ([Real; D], Real, Real) {
        let (a0, a1) = (&self.r0.sums.acc[i], &r1.sums.acc[i]);
        let mut v = [0.0; D];
        for k in 0..D {
            v[k] = self.v0[i][k] + 0.5 * dt * (a0.a[k] + a1.a[k]);
        }
        (
            v,
            self.rho0[i] + 0.5 * dt * (a0.drho + a1.drho),
            self.e0[i] + 0.5 * dt * (a0.de + a1.de),
        )
    }

    /// The corrected deviator (before the radial return).
    #[inline]
    pub(super) fn corrected_deviator(&self, r1: &Rates<D>, i: usize, dt: Real) -> Tensor<D> {
        let mut s = [[0.0; D]; D];
        for a in 0..D {
            for c in 0..D {
                s[a][c] = self.s0[i][a][c] + 0.5 * dt * (self.r0.ds[i][a][c] + r1.ds[i][a][c]);
            }
        }
        s
    }
}

/// Each particle's own stable step (s): CFL on the signal speed (sound speed plus the AV term)
/// and the acceleration limit; a free particle's on its speed relative to the centre of mass.
pub(super) struct Limits<'a, const D: usize> {
    pub(super) o: super::Options,
    pub(super) h: &'a [Real],
    pub(super) c: &'a [Real],
    pub(super) v: &'a [[Real; D]],
    pub(super) v_cm: [Real; D],
    pub(super) sleepers: &'a [bool],
    pub(super) r: &'a Rates<D>,
}

impl<const D: usize> Limits<'_, D> {
    pub(super) fn of(&self, i: usize) -> Real {
        let (o, h, c, v, v_cm) = (&self.o, self.h, self.c, self.v, &self.v_cm);
        if super::sleep::asleep(self.sleepers, i) {
            // A sleeper at rest: its own limit with neighbours and no approach, as if awake.
            let signal = c[i] * (1.0 + 1.2 * o.av_alpha);
            return if signal > 0.0 {
                o.cfl * h[i] / signal
            } else {
                Real::INFINITY
            };
        }
        let acc = &self.r.sums.acc[i];
        if acc.neighbours == 0 {
            let rel = dot(&sub(&v[i], v_cm), &sub(&v[i], v_cm)).sqrt();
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
    }
}

impl<const D: usize> Simulation<D> {
    /// The centre-of-mass velocity: free particles (no neighbours: debris in flight) feel no
    /// force, but must not cross a plate in one step, so they move at most a CFL fraction of h
    /// per step relative to it (a frame-independent speed).
    pub(super) fn v_cm(&self) -> [Real; D] {
        let (v, m) = (&self.particles.v, &self.particles.mass);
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
        v_cm
    }

    /// The per-particle step limits for rates `r` at the current state.
    pub(super) fn limits<'a>(&'a self, r: &'a Rates<D>, v_cm: [Real; D]) -> Limits<'a, D> {
        Limits {
            o: self.options,
            h: &self.particles.h,
            c: &self.c,
            v: &self.particles.v,
            v_cm,
            sleepers: self.sleep.mask(),
            r,
        }
    }

    /// The stable time step for the current rates: CFL on the signal speed (sound speed plus
    /// the AV term) and the acceleration limit, over particles that have neighbours.
    pub(super) fn time_step(&self, r: &Rates<D>) -> (Real, usize) {
        let o = self.options;
        let limits = self.limits(r, self.v_cm());
        let limit = |i: usize| limits.of(i);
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

    pub(super) fn step_with(&mut self, b: &mut StepBuffers<D>) -> Result<Real, SphError> {
        // The state as handed in (a caller may have changed it) must be sound first, so a bad
        // value is reported at its particle, before the forces spread it to the neighbours.
        {
            let p = &self.particles;
            self.check(&p.rho, &p.e, &p.x, &p.v)?;
        }
        let p = &self.particles;
        par_copy(&mut b.x0, &p.x);
        par_copy(&mut b.v0, &p.v);
        par_copy(&mut b.rho0, &p.rho);
        par_copy(&mut b.e0, &p.e);
        par_copy(&mut b.s0, &p.s);
        let leapfrog = self.options.integrator == Integrator::Leapfrog;
        let n = b.x0.len();
        let cached = leapfrog
            && b.r0.sums.acc.len() == n
            && b.r0_for.is_some_and(|f| f == fingerprint(&self.particles));
        b.r0_for = None;
        if !cached {
            self.update_eos(&b.rho0, &b.e0);
        }
        // Sleepers near hot material wake before anything is evaluated (their cached rates
        // are zero, as are those of the quiet state they wake in).
        self.wake();
        if !cached {
            self.rates(&b.x0, &b.v0, &b.rho0, &b.s0, &mut b.r0);
        }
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
        if leapfrog && self.options.block_levels > 0 {
            if let Some(taken) = self.block_cycle(b, dt)? {
                return Ok(taken);
            }
        }
        self.single_step(b, dt)
    }

    /// The rest of one step of `dt` from the start state in `b` (rates `b.r0` current).
    fn single_step(&mut self, b: &mut StepBuffers<D>, dt: Real) -> Result<Real, SphError> {
        let leapfrog = self.options.integrator == Integrator::Leapfrog;
        let n = b.x0.len();
        // Predictor: state 1 = state 0 + dt rates 0, written in one pass; the leapfrog's
        // positions are already the step's final ones.
        b.x1.resize(n, [0.0; D]);
        b.v1.resize(n, [0.0; D]);
        b.rho1.resize(n, 0.0);
        b.e1.resize(n, 0.0);
        let strength = !b.r0.ds.is_empty();
        let st = start_of!(b);
        st.predict_all(
            (&mut b.x1, &mut b.v1, &mut b.rho1, &mut b.e1),
            |_| dt,
            leapfrog,
        );
        if strength {
            b.s1.resize(n, [[0.0; D]; D]);
            st.predict_deviators(&mut b.s1, |_| dt);
            // The predicted deviator is returned to the yield surface too (no strain recorded).
            self.plasticity(&mut b.s1, &b.e1, &b.r0.strain_rate, false);
        } else {
            b.s1.clone_from(&b.s0);
        }
        self.hold_failed(&mut b.rho1);
        self.check(&b.rho1, &b.e1, &b.x1, &b.v1)?;
        self.update_eos(&b.rho1, &b.e1);
        self.rates(&b.x1, &b.v1, &b.rho1, &b.s1, &mut b.r1);
        // Corrector: the trapezoidal average of the two rates.
        let st = start_of!(b);
        let (r0, r1) = (&b.r0, &b.r1);
        let p = &mut self.particles;
        let (x0, x1, v0, v1) = (&b.x0, &b.x1, &b.v0, &b.v1);
        p.x.par_iter_mut()
            .zip(p.v.par_iter_mut())
            .zip(p.rho.par_iter_mut())
            .zip(p.e.par_iter_mut())
            .enumerate()
            .for_each(|(i, (((x, v), rho), e))| {
                for k in 0..D {
                    x[k] = if leapfrog {
                        x1[i][k]
                    } else {
                        x0[i][k] + 0.5 * dt * (drift(r0, v0, i, k) + drift(r1, v1, i, k))
                    };
                }
                (*v, *rho, *e) = st.corrected(r1, i, dt);
            });
        if strength {
            p.s.par_iter_mut()
                .enumerate()
                .for_each(|(i, s)| *s = st.corrected_deviator(r1, i, dt));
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
        // A particle that crossed a mirror comes back reflected (with its deviator); its
        // rates for the next step's first kick are its image's (`Rates::reflect`).
        let axes = self.mirror_axes();
        if axes != 0 {
            let p = &mut self.particles;
            super::axi::reflect(axes, &mut p.x, &mut p.v, &mut p.s, &mut b.reflected);
            if leapfrog {
                for &(i, f) in &b.reflected {
                    b.r1.reflect(i as usize, f);
                }
            }
        }
        self.time += dt;
        self.steps += 1;
        self.slept += self.sleep.sleepers as u64;
        self.dt_range = (self.dt_range.0.min(dt), self.dt_range.1.max(dt));
        {
            let mut rho = std::mem::take(&mut self.particles.rho);
            self.hold_failed(&mut rho);
            self.particles.rho = rho;
        }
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
        if leapfrog {
            // The second evaluation's rates are the next step's first kick.
            std::mem::swap(&mut b.r0, &mut b.r1);
            b.r0_for = Some(fingerprint(&self.particles));
        }
        Ok(dt)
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

#[cfg(test)]
mod tests {
    use super::super::{Options, Particles, Simulation};
    use crate::fixtures::block;
    use crate::{BodyId, MaterialId, ParticleInit};

    /// A 2-D elastic-plastic block against the mirror x = 0, its first column 0.02 dx from it and
    /// moving into it (so it crosses in the first step); `whole`: with its mirror image instead of
    /// the mirror.
    fn against_mirror(whole: bool) -> Simulation<2> {
        let src = block::<2>(12, true).unwrap();
        let dx = 1.0 / 12.0;
        let mut p = Particles::<2>::default();
        for i in 0..src.particles.len() {
            let [x, y] = src.particles.x[i];
            let x = x - 0.48 * dx;
            let v = if x < dx {
                [-0.5, 0.02 * y]
            } else {
                [-0.1 * x, 0.01 * y]
            };
            for s in if whole { vec![1.0, -1.0] } else { vec![1.0] } {
                p.add(ParticleInit {
                    x: [s * x, y],
                    v: [s * v[0], v[1]],
                    mass: src.particles.mass[i],
                    rho: 1.0,
                    e: 0.0,
                    h: 1.3 * dx,
                    body: BodyId(0),
                    material: MaterialId(0),
                });
            }
        }
        let o = Options {
            mirror: [!whole, false, false],
            ..src.options
        };
        Simulation::new(p, src.materials.clone(), o).unwrap()
    }

    /// Particles that cross a mirror in a leapfrog step come back reflected, deviator included,
    /// and keep their rates (reflected) as the next step's first kick: the mirrored run follows
    /// the whole one to round-off and spends no extra evaluation. (Dropping the rates, as the
    /// r-z axis did before, re-evaluates them at the corrected state: off by 1e-4 here.)
    #[test]
    fn reflected_particles_keep_their_rates() {
        let (mut half, mut whole) = (against_mirror(false), against_mirror(true));
        let mut crossed = 0;
        for _ in 0..4 {
            half.step().unwrap();
            whole.step().unwrap();
            crossed += half.step_buf.reflected.len();
        }
        assert!(crossed > 0, "no particle crossed the mirror");
        assert_eq!(half.evaluations, whole.evaluations);
        assert_eq!(half.evaluations, half.steps + 1);
        // The whole run's half x > 0 against the mirrored run, matched by position.
        let key = |x: &[f64; 2]| ((x[0] * 1e6).round() as i64, (x[1] * 1e6).round() as i64);
        let pick = |s: &Simulation<2>, right: bool| {
            let p = &s.particles;
            let mut v: Vec<usize> = (0..p.len())
                .filter(|&i| !right || p.x[i][0] > 0.0)
                .collect();
            v.sort_by_key(|&i| key(&p.x[i]));
            v
        };
        let (a, b) = (pick(&half, false), pick(&whole, true));
        assert_eq!(a.len(), b.len());
        let (ph, pw) = (&half.particles, &whole.particles);
        let mut worst = 0.0f64;
        for (&i, &k) in a.iter().zip(&b) {
            for c in 0..2 {
                worst = worst.max((ph.x[i][c] - pw.x[k][c]).abs() * 12.0);
                worst = worst.max((ph.v[i][c] - pw.v[k][c]).abs() / 0.5);
                for d in 0..2 {
                    worst = worst.max((ph.s[i][c][d] - pw.s[k][c][d]).abs() / 0.01);
                }
            }
        }
        assert!(worst < 1e-9, "{worst:e} ({crossed} reflections)");
    }
}
