//! Multi-rate (block) time steps: each particle steps at the smallest step times its own power
//! of two, as GADGET and SWIFT do, so material with a long stable step is not evaluated at the
//! rate of the finest (`Options::block_levels`).
//!
//! The scheme (the leapfrog of `step.rs`, per particle):
//! - A *cycle* starts with every particle synchronised and its rates current. The smallest
//!   limit is the substep delta; particle i gets bin b_i = floor(log2(limit_i / delta)), at most
//!   `block_levels`, and steps 2^b_i delta. Bins of neighbours differ by at most one
//!   (smoothed over the pairs in support, so a fine region is bordered by a graded one), and a
//!   particle within 2.2 supports of a mirror or the r-z axis takes bin 0.
//! - At every substep j every particle is predicted from the start of its own step, as the
//!   leapfrog's predictor does: x = x0 + t (v0 + t a0 / 2), v, rho, e and S by Euler, t the time
//!   since that start. Only the particles whose step ends at j are evaluated (pairs of two
//!   others are left out of the pass). They take the leapfrog's corrector over their own step
//!   and start their next one with the rates just evaluated.
//! - After its corrector a particle whose fresh limit is below its step moves to the bin that
//!   fits (a smaller bin always ends on the same substeps). When even the substep is more than
//!   1 / `SYNC_MARGIN` of its limit, every particle is brought to the present substep (its
//!   corrector over the part of its step it has gone, with rates evaluated there) and the cycle
//!   ends; the next one starts with a new substep.
//! - A cycle never passes the run's end time or its next output (`horizon`), and ends with
//!   everyone synchronised: what a checkpoint, a history row or a frame sees is the state of
//!   the single-rate scheme's kind.
//!
//! What it costs: a pair of an evaluated and a predicted particle gives the force to the
//! evaluated one only, so momentum is exchanged at each particle's own substeps and is
//! conserved to the integrator's error, not to round-off (measured in `tests/block.rs`).

use rayon::prelude::*;
use ricochet_units::Real;

use super::sleep::{asleep, filter_pairs};
use super::step::{start_of, StepBuffers};
use super::{par_copy, Simulation};
use crate::math::Tensor;
use crate::neighbours::CellList;
use crate::SphError;

/// A particle's substep may exceed its fresh limit by up to this factor (1 / 0.8) until the
/// cycle ends; beyond it the cycle ends at once.
const SYNC_MARGIN: Real = 0.8;

/// What a run's block steps did (for the report): cycles, substeps, forced synchronisations and
/// particle evaluations, against the evaluations the single-rate scheme would have made
/// (awake particles times substeps).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BlockStats {
    pub cycles: u64,
    pub substeps: u64,
    pub syncs: u64,
    pub evaluated: u64,
    pub single_rate: u64,
}

impl BlockStats {
    /// Evaluated particle-substeps over those of one step for all (1 without block steps).
    pub fn work_fraction(&self) -> Real {
        if self.single_rate == 0 {
            1.0
        } else {
            self.evaluated as Real / self.single_rate as Real
        }
    }
}

/// The block-step bookkeeping of a run.
#[derive(Debug, Clone, Default)]
pub(crate) struct BlockState<const D: usize> {
    /// During a partial evaluation: per particle, whether it is not evaluated (asleep, or
    /// between the ends of its own steps); empty otherwise.
    pub(crate) passive: Vec<bool>,
    /// The level of the partial evaluation (`None`: a full one), whose list the pass runs on.
    pub(crate) level: Option<usize>,
    /// Per level: the pairs with at least one particle of a bin up to the level, and the
    /// (list build, generation) they were filtered for.
    pub(crate) lists: Vec<(CellList<D>, Option<(u64, u64)>)>,
    /// Bumped when the bins or the sleepers change, so the level lists are refiltered.
    generation: u64,
    bin: Vec<u8>,
    /// The bins the level lists were filtered for.
    listed_bin: Vec<u8>,
    /// The substep each particle's current step started at.
    j0: Vec<u32>,
    due: Vec<bool>,
    was_asleep: Vec<bool>,
    /// Cycles do not pass this time (s): the run's next output.
    pub(crate) horizon: Real,
    pub(crate) stats: BlockStats,
}

impl<const D: usize> Simulation<D> {
    /// What the block steps did since the run began.
    pub fn block_stats(&self) -> BlockStats {
        self.block.stats
    }

    /// A cycle of block steps shall not pass `t` (s): the next history row, frame or
    /// checkpoint, so those see synchronised states near their times.
    pub fn set_block_horizon(&mut self, t: Real) {
        self.block.horizon = t;
    }

    /// The pair list of the current partial evaluation, filtered if stale (after a list build,
    /// a wake or new bins).
    pub(super) fn refresh_block_list(&mut self) {
        let Some(level) = self.block.level else {
            return;
        };
        let key = (self.list_builds, self.block.generation);
        let bs = &mut self.block;
        if bs.lists.len() <= level {
            bs.lists.resize_with(level + 1, Default::default);
        }
        let (list, from) = &mut bs.lists[level];
        if *from != Some(key) {
            filter_pairs(
                &self.cells,
                &self.ghosts,
                self.particles.len(),
                &bs.passive,
                list,
            );
            *from = Some(key);
        }
    }

    /// One cycle of block steps from the start state in `b` (rates `b.r0` current, `delta`
    /// the smallest limit); `None` when every particle would take `delta` (a single step then).
    pub(super) fn block_cycle(
        &mut self,
        b: &mut StepBuffers<D>,
        delta: Real,
    ) -> Result<Option<Real>, SphError> {
        let n = self.particles.len();
        // The longest step: not past the end time (dt_max here) or the next output.
        let room = {
            let to_output = self.block.horizon - self.time;
            let mut r = self.options.dt_max;
            if to_output > 0.0 {
                r = r.min(to_output.max(delta));
            }
            r
        };
        let mut levels = self.options.block_levels;
        while levels > 0 && delta * (1u64 << levels) as Real > room * (1.0 + 1e-12) {
            levels -= 1;
        }
        if levels == 0 {
            return Ok(None);
        }
        let top = self.bins(&b.r0, delta, levels);
        if top == 0 {
            return Ok(None);
        }
        self.new_generation_if_changed();
        let nsub = 1u32 << top;
        let bs = &mut self.block;
        bs.j0.clear();
        bs.j0.resize(n, 0);
        bs.stats.cycles += 1;
        let strength = !b.r0.ds.is_empty();
        b.rate.resize(n, 0.0);
        let mut end = nsub;
        let (t0, steps0) = (self.time, self.steps);
        for j in 1..=nsub {
            // The clock of the substep under way, so an error names its time and step.
            self.time = t0 + (j - 1) as Real * delta;
            self.steps = steps0 + (j - 1) as u64;
            self.predict(b, j, delta, strength);
            {
                let (mut rho, e) = (
                    std::mem::take(&mut self.particles.rho),
                    std::mem::take(&mut self.particles.e),
                );
                self.hold_failed(&mut rho);
                let p = &self.particles;
                let r = self.check(&rho, &e, &p.x, &p.v);
                if r.is_ok() {
                    self.update_eos(&rho, &e);
                }
                (self.particles.rho, self.particles.e) = (rho, e);
                r?;
            }
            self.wake_in_cycle(j);
            // Who ends a step now: bins up to the trailing zeros of j.
            let level = (j.trailing_zeros() as u8).min(top);
            let sleepers = self.sleep.mask();
            let bs = &mut self.block;
            bs.due.clear();
            bs.due
                .extend((0..n).map(|i| !asleep(sleepers, i) && bs.bin[i] <= level));
            if level < top {
                bs.passive.clear();
                bs.passive.extend(bs.due.iter().map(|d| !d));
                bs.level = Some(level as usize);
            }
            self.evaluate(b, true);
            self.block.level = None;
            self.block.passive.clear();
            let sync = self.correct(b, j, delta, strength)?;
            if sync && j < nsub {
                // Everyone to the present substep: rates for all here, the rest corrected.
                let sleepers = self.sleep.mask();
                let bs = &mut self.block;
                bs.due.clear();
                bs.due
                    .extend((0..n).map(|i| !asleep(sleepers, i) && bs.j0[i] < j));
                self.block.stats.syncs += 1;
                self.evaluate(b, false);
                self.correct(b, j, delta, strength)?;
                end = j;
                break;
            }
        }
        self.time = t0 + end as Real * delta;
        self.steps = steps0 + end as u64;
        self.dt_range = (self.dt_range.0.min(delta), self.dt_range.1.max(delta));
        let (rho, e) = (
            std::mem::take(&mut self.particles.rho),
            std::mem::take(&mut self.particles.e),
        );
        self.update_eos(&rho, &e);
        (self.particles.rho, self.particles.e) = (rho, e);
        b.r0_for = Some(super::step::fingerprint(&self.particles));
        Ok(Some(end as Real * delta))
    }

    /// The level lists are refiltered when the bins changed since they were filtered.
    fn new_generation_if_changed(&mut self) {
        let bs = &mut self.block;
        if bs.bin != bs.listed_bin {
            bs.listed_bin.clone_from(&bs.bin);
            bs.generation += 1;
        }
    }

    /// Each awake particle's bin for substep `delta`, up to `levels`; returns the largest.
    fn bins(&mut self, r: &super::Rates<D>, delta: Real, levels: u8) -> u8 {
        let n = self.particles.len();
        let mut bin = std::mem::take(&mut self.block.bin);
        {
            let limits = self.limits(r, self.v_cm());
            let axes = self.mirror_axes();
            let h_max = self.particles.h.iter().copied().fold(0.0, Real::max);
            let near = super::skin::MIRROR_BAND_SUPPORTS * (crate::kernel::SUPPORT * h_max);
            let x = &self.particles.x;
            bin.clear();
            bin.par_extend((0..n).into_par_iter().map(|i| {
                if (0..D).any(|k| axes & (1 << k) != 0 && x[i][k] < near) {
                    return 0;
                }
                let q = (limits.of(i) / delta).log2().floor();
                // NaN (no limit to trust) takes the substep.
                if q >= 1.0 {
                    q.min(levels as Real) as u8
                } else {
                    0
                }
            }));
        }
        // Neighbours' bins differ by one at most: a finer region is bordered by a graded one.
        // Neighbours are the pairs inside the support now, not every listed pair, so that the
        // list's skin does not change the bins.
        let sleepers = self.sleep.mask();
        let (list, ghosts, flips) = (&self.cells, &self.ghosts, &self.ghost_flip);
        let (x, h) = (&self.particles.x, &self.particles.h);
        let of = |j: u32| {
            let j = j as usize;
            if j < n {
                j
            } else {
                ghosts[j - n] as usize
            }
        };
        // Position of list entry j (an image is its particle reflected in its mirrors).
        let at = |j: u32| {
            let (p, mut y) = (of(j), x[of(j)]);
            if j as usize >= n {
                let f = flips[j as usize - n];
                for (k, c) in y.iter_mut().enumerate() {
                    if f & (1 << k) != 0 {
                        *c = -*c;
                    }
                }
            }
            (p, y)
        };
        let near = |a: u32, b: u32| {
            let ((i, xi), (j, xj)) = (at(a), at(b));
            let (d, support) = (crate::math::sub(&xi, &xj), h[i] + h[j]);
            crate::math::dot(&d, &d) < support * support
        };
        for _ in 0..levels {
            let mut changed = false;
            for (r, &li) in list.rows.iter().enumerate() {
                let i = of(li);
                if asleep(sleepers, i) {
                    continue;
                }
                for &lj in &list.nbr[list.start[r] as usize..list.start[r + 1] as usize] {
                    let j = of(lj);
                    if asleep(sleepers, j) || !near(li, lj) {
                        continue;
                    }
                    if bin[i] > bin[j] + 1 {
                        bin[i] = bin[j] + 1;
                        changed = true;
                    } else if bin[j] > bin[i] + 1 {
                        bin[j] = bin[i] + 1;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        let top = (0..n)
            .filter(|&i| !asleep(sleepers, i))
            .map(|i| bin[i])
            .max()
            .unwrap_or(0);
        self.block.bin = bin;
        top
    }

    /// Every particle predicted to substep `j` from the start of its own step.
    fn predict(&mut self, b: &StepBuffers<D>, j: u32, delta: Real, strength: bool) {
        let j0 = &self.block.j0;
        let st = start_of!(b);
        let p = &mut self.particles;
        let t = |i: usize| (j - j0[i]) as Real * delta;
        st.predict_all((&mut p.x, &mut p.v, &mut p.rho, &mut p.e), t, true);
        if strength {
            st.predict_deviators(&mut p.s, t);
            // The predicted deviator is returned to the yield surface (no strain recorded).
            let (mut s, e) = (
                std::mem::take(&mut self.particles.s),
                std::mem::take(&mut self.particles.e),
            );
            self.plasticity(&mut s, &e, &b.r0.strain_rate, false);
            (self.particles.s, self.particles.e) = (s, e);
        }
    }

    /// Sleepers near hot material wake; a woken particle starts a step of one substep now.
    fn wake_in_cycle(&mut self, j: u32) {
        if self.sleep.sleepers == 0 {
            return;
        }
        let before = self.sleep.sleepers;
        let mut was = std::mem::take(&mut self.block.was_asleep);
        was.clone_from(&self.sleep.asleep);
        self.wake();
        if self.sleep.sleepers != before {
            let now = &self.sleep.asleep;
            let bs = &mut self.block;
            for i in 0..was.len() {
                if was[i] && !now[i] {
                    bs.bin[i] = 0;
                    bs.j0[i] = j - 1;
                }
            }
            // The sleepers changed: the lists are stale whether or not the bins did.
            bs.generation += 1;
            bs.listed_bin.clone_from(&bs.bin);
        }
        self.block.was_asleep = was;
    }

    /// The rates at the current state into `b.r1` (a partial evaluation when a level is set);
    /// `substep`: counted as one (a synchronisation's extra evaluation is not).
    fn evaluate(&mut self, b: &mut StepBuffers<D>, substep: bool) {
        let awake = self.particles.len() - self.sleep.sleepers;
        let due = self.block.due.iter().filter(|&&d| d).count();
        let st = &mut self.block.stats;
        st.evaluated += due as u64;
        if substep {
            st.substeps += 1;
            st.single_rate += awake as u64;
            self.slept += self.sleep.sleepers as u64;
        }
        // Copies (rates reads the particles' other arrays, and their count, from `self`).
        let p = &self.particles;
        par_copy(&mut b.x1, &p.x);
        par_copy(&mut b.v1, &p.v);
        par_copy(&mut b.rho1, &p.rho);
        par_copy(&mut b.s1, &p.s);
        self.rates(&b.x1, &b.v1, &b.rho1, &b.s1, &mut b.r1);
    }

    /// The corrector of every due particle over its own step, then its next step's start;
    /// returns whether some particle's fresh limit is below the substep by more than the margin.
    fn correct(
        &mut self,
        b: &mut StepBuffers<D>,
        j: u32,
        delta: Real,
        strength: bool,
    ) -> Result<bool, SphError> {
        {
            let (due, j0) = (&self.block.due, &self.block.j0);
            let st = start_of!(b);
            let (r0, r1) = (&b.r0, &b.r1);
            let p = &mut self.particles;
            p.v.par_iter_mut()
                .zip(p.rho.par_iter_mut())
                .zip(p.e.par_iter_mut())
                .zip(b.rate.par_iter_mut())
                .enumerate()
                .for_each(|(i, (((v, rho), e), rate))| {
                    if !due[i] {
                        return;
                    }
                    (*v, *rho, *e) = st.corrected(r1, i, (j - j0[i]) as Real * delta);
                    if strength {
                        *rate = 0.5 * (r0.strain_rate[i] + r1.strain_rate[i]);
                    }
                });
            if strength {
                p.s.par_iter_mut().enumerate().for_each(|(i, s)| {
                    if due[i] {
                        *s = st.corrected_deviator(r1, i, (j - j0[i]) as Real * delta);
                    }
                });
            }
        }
        if strength {
            // Plastic strain and damage recorded for the due particles only.
            let bs = &mut self.block;
            bs.passive.clear();
            bs.passive.extend(bs.due.iter().map(|d| !d));
            let (mut s, e) = (
                std::mem::take(&mut self.particles.s),
                std::mem::take(&mut self.particles.e),
            );
            self.plasticity(&mut s, &e, &b.rate, true);
            (self.particles.s, self.particles.e) = (s, e);
            self.block.passive.clear();
        }
        let axes = self.mirror_axes();
        if axes != 0 {
            let p = &mut self.particles;
            super::axi::reflect(axes, &mut p.x, &mut p.v, &mut p.s, &mut b.reflected);
            for &(i, f) in &b.reflected {
                let i = i as usize;
                if self.block.due[i] {
                    b.r1.reflect(i, f);
                } else {
                    // Between its steps: its whole predicted path reflected (the reflection is
                    // linear), start state and rates.
                    flip(&mut b.x0[i], &mut b.v0[i], &mut b.s0[i], f, strength);
                    b.r0.reflect(i, f);
                }
            }
        }
        {
            let mut rho = std::mem::take(&mut self.particles.rho);
            self.hold_failed(&mut rho);
            self.particles.rho = rho;
            let p = &self.particles;
            self.check(&p.rho, &p.e, &p.x, &p.v)?;
        }
        // The due particles start their next step here, with the rates just evaluated.
        {
            let due = &self.block.due;
            let p = &self.particles;
            let r1 = &b.r1;
            b.x0.par_iter_mut()
                .zip(b.v0.par_iter_mut())
                .zip(b.rho0.par_iter_mut())
                .zip(b.e0.par_iter_mut())
                .zip(b.r0.sums.acc.par_iter_mut())
                .enumerate()
                .for_each(|(i, ((((x0, v0), rho0), e0), a0))| {
                    if due[i] {
                        (*x0, *v0, *rho0, *e0) = (p.x[i], p.v[i], p.rho[i], p.e[i]);
                        *a0 = r1.sums.acc[i];
                    }
                });
            if strength {
                b.s0.par_iter_mut()
                    .zip(b.r0.ds.par_iter_mut())
                    .zip(b.r0.strain_rate.par_iter_mut())
                    .enumerate()
                    .for_each(|(i, ((s0, ds), sr))| {
                        if due[i] {
                            (*s0, *ds, *sr) = (p.s[i], r1.ds[i], r1.strain_rate[i]);
                        }
                    });
            }
            let r0 = &mut b.r0.sums;
            for (i, d) in due.iter().enumerate() {
                if *d {
                    if let Some(g) = r0.grad.get_mut(i) {
                        *g = r1.sums.grad[i];
                    }
                    if let Some(x) = r0.xsph.get_mut(i) {
                        *x = r1.sums.xsph[i];
                    }
                }
            }
        }
        let v_cm = self.v_cm();
        let limits = super::step::Limits {
            o: self.options,
            h: &self.particles.h,
            c: &self.c,
            v: &self.particles.v,
            v_cm,
            sleepers: self.sleep.mask(),
            r: &b.r1,
        };
        let bs = &mut self.block;
        let (due, bin, j0) = (&bs.due, &mut bs.bin, &mut bs.j0);
        let (changed, sync) = bin
            .par_iter_mut()
            .zip(j0.par_iter_mut())
            .enumerate()
            .map(|(i, (bin, j0))| {
                if !due[i] {
                    return (false, false);
                }
                *j0 = j;
                let lim = limits.of(i);
                let step = (1u64 << *bin) as Real * delta;
                // Not `>=` alone: a NaN limit must end the cycle (and the next step fail).
                if lim >= step {
                    return (false, false);
                }
                let q = (lim / delta).log2().floor();
                let fit = if q >= 0.0 { q as u8 } else { 0 };
                let changed = fit < *bin;
                *bin = fit.min(*bin);
                (changed, lim.is_nan() || lim < SYNC_MARGIN * delta)
            })
            .reduce(|| (false, false), |a, b| (a.0 || b.0, a.1 || b.1));
        if changed {
            self.new_generation_if_changed();
        }
        Ok(sync)
    }
}

/// Reflects a start state in the axes of `f`.
fn flip<const D: usize>(
    x: &mut [Real; D],
    v: &mut [Real; D],
    s: &mut Tensor<D>,
    f: u8,
    strength: bool,
) {
    for k in 0..D {
        if f & (1 << k) != 0 {
            x[k] = -x[k];
            v[k] = -v[k];
        }
    }
    if strength {
        super::axi::flip_tensor(s, f);
    }
}
