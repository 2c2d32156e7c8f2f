//! Morton (Z-order) reordering of the particle arrays, and the density by summation (the two
//! operations that rebuild the state outside a step).

use ricochet_units::Real;

use super::Simulation;
use crate::kernel;
use crate::math::{dot, sub};

impl<const D: usize> Simulation<D> {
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
        self.sleep.permute(&order);
        // The leapfrog's cached rates follow their particles (they stay the rates of the same,
        // reordered state).
        if self.step_buf.r0_for.is_some() {
            let r = self.step_buf.cached_mut();
            permute(&mut r.sums.acc, &order);
            permute(&mut r.sums.grad, &order);
            permute(&mut r.sums.xsph, &order);
            permute(&mut r.ds, &order);
            permute(&mut r.strain_rate, &order);
            self.step_buf.r0_for = Some(super::step::fingerprint(&self.particles));
        }
        self.cells_support = 0.0;
    }
}
