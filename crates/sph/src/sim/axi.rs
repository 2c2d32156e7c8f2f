//! Axisymmetric r-z SPH: the pair pass of a plane run on ring masses, plus the hoop terms.
//!
//! Formulation (Petschek & Libersky 1993, J. Comput. Phys. 109:76; in the area-density form of
//! Brookshaw 2003, ANZIAM J. 44(E):C114): with ring masses m = 2 pi r rho dA, the plane SPH sums
//! evaluated with the area density eta = 2 pi r rho and the stress 2 pi r sigma give
//! (1/rho) [div(sigma) + sigma_rr / r e_r] in the r-z plane, so the momentum equation is the plane
//! pass plus -sigma_tt / (rho r) on the radial component; continuity is
//! drho/dt = -rho (div_rz v + v_r / r) with div_rz v the trace of the velocity gradient summed
//! over the neighbours' own areas m_j / eta_j (the form m_j / eta_i of the plane continuity sum
//! is off by the factor r_j / r_i, large within a support of the axis); the energy rate gains sigma_tt v_r / (rho r),
//! the exact work of the hoop force, so energy stays closed.
//!
//! Near the axis 1/r is replaced by the factor G_i = rho_i sum_j m_j (1/(eta_i rho_i) +
//! 1/(eta_j rho_j)) dW_ij/dr_i (the pair pass's radial force of a uniform unit stress), which
//! tends to 1/r away from it: the images carry |r| in their ring masses, so the smoothed radius
//! has a kink on the axis and the plane sum of a uniform pressure no longer balances p / (rho r)
//! there (measured: 13 % low pressure on the axis of a planar shock). With G the balance is exact
//! for a uniform stress at any r, and the force and the energy rate use the same G. The hoop deviator is
//! -(S_rr + S_zz) (traceless), the hoop strain rate v_r / r (in `jaumann_rate`).
//!
//! The axis is a mirror: particles within one support of it get images at -r with v_r and the
//! r-z shear reversed, so the sums near the axis see a full neighbourhood and nothing flows
//! through it; a particle that crosses r = 0 in a step is reflected (`reflect`). The symmetry
//! planes of `Options::mirror` use the same images and reflection, in any axis.

use std::f64::consts::TAU;

use ricochet_units::Real;

use crate::forces::{Acc, Core, Grad, StressIn};
use crate::kernel;
use crate::math::Tensor;
use crate::neighbours::CellList;

/// The radius used in the 1/r terms: |r|, floored at 1 % of h so a particle on the axis has
/// finite hoop terms (they vanish there with v_r and the deviator's hoop part).
#[inline]
pub(crate) fn radius(r: Real, h: Real) -> Real {
    r.abs().max(0.01 * h)
}

/// 2 pi r: the factor from the volume density to the area density.
#[inline]
pub(crate) fn ring(r: Real, h: Real) -> Real {
    TAU * radius(r, h)
}

/// Fills the records after the `n` particles with the mirror images of `ghosts`, each
/// reflected in the axes of its `flip` bits: x_k and v_k reversed, and every tensor entry
/// (a, b) with exactly one of a, b reflected (the shears across the mirror).
pub(crate) fn mirror<const D: usize>(
    ghosts: &[u32],
    flip: &[u8],
    n: usize,
    core: &mut [Core<D>],
    stress: &mut [StressIn<D>],
) {
    for (k, (&i, &f)) in ghosts.iter().zip(flip).enumerate() {
        let sign = |a: usize| if f & (1 << a) != 0 { -1.0 } else { 1.0 };
        let mut g = core[i as usize];
        for a in 0..D {
            g.x[a] *= sign(a);
            g.v[a] *= sign(a);
        }
        core[n + k] = g;
        if !stress.is_empty() {
            let mut t = stress[i as usize];
            flip_tensor(&mut t.t, f);
            flip_tensor(&mut t.r, f);
            stress[n + k] = t;
        }
    }
}

/// The hoop stress sigma_tt of a particle: -p (damage lowers tension as in the pass) plus the
/// hoop deviator -(S_rr + S_zz) scaled by (1 - damage).
#[inline]
fn hoop_stress<const D: usize>(p: Real, s: &Tensor<D>, damage: Real, strength: bool) -> Real {
    if !strength {
        return -p;
    }
    let d = damage.clamp(0.0, 1.0);
    let pe = if p < 0.0 { (1.0 - d) * p } else { p };
    let trace: Real = (0..D).map(|k| s[k][k]).sum();
    -pe - (1.0 - d) * trace
}

/// Adds the hoop terms to the plane sums of the `n = acc.len()` particles.
#[allow(clippy::too_many_arguments)]
pub(crate) fn hoop_terms<const D: usize>(
    v: &[[Real; D]],
    rho: &[Real],
    s: &[Tensor<D>],
    p: &[Real],
    damage: &[Real],
    strength: bool,
    grad: &[Grad<D>],
    g: &[Real],
    acc: &mut [Acc<D>],
) {
    use rayon::prelude::*;
    acc.par_iter_mut().enumerate().for_each(|(i, a)| {
        let inv_r = g[i];
        let vr = v[i][0];
        let st = hoop_stress(
            p[i],
            &s.get(i).copied().unwrap_or([[0.0; D]; D]),
            damage[i],
            strength,
        );
        let div: Real = (0..D).map(|k| grad[i].l[k][k]).sum();
        a.drho = -rho[i] * (div + vr * inv_r);
        a.a[0] -= st * inv_r / rho[i];
        a.de += st * vr * inv_r / rho[i];
    });
}

/// Reflects particles that crossed a mirror (bit k of `axes`: x_k = 0) in a step: x_k -> -x_k,
/// v_k -> -v_k, and the deviator's entries across the mirror (see [`mirror`]); `out` gets
/// each reflected particle with the axes it was reflected in.
pub(crate) fn reflect<const D: usize>(
    axes: u8,
    x: &mut [[Real; D]],
    v: &mut [[Real; D]],
    s: &mut [Tensor<D>],
    out: &mut Vec<(u32, u8)>,
) {
    out.clear();
    for (i, (x, v)) in x.iter_mut().zip(v.iter_mut()).enumerate() {
        let mut f = 0u8;
        for k in 0..D {
            if axes & (1 << k) != 0 && x[k] < 0.0 {
                x[k] = -x[k];
                v[k] = -v[k];
                f |= 1 << k;
            }
        }
        if f != 0 {
            if let Some(t) = s.get_mut(i) {
                flip_tensor(t, f);
            }
            out.push((i as u32, f));
        }
    }
}

/// A tensor as seen in the mirror of the axes of `f`: entry (a, b) reversed when exactly one of
/// a, b is reflected.
#[inline]
pub(crate) fn flip_tensor<const D: usize>(t: &mut Tensor<D>, f: u8) {
    for a in 0..D {
        for b in 0..D {
            if ((f >> a) ^ (f >> b)) & 1 != 0 {
                t[a][b] = -t[a][b];
            }
        }
    }
}

/// The factor G_i (see the module's doc) of the `n` particles into `out`: summed over the list
/// (into the scratch `sum`) for those within `band` of the axis, 1/r beyond. `core` holds the
/// particles and their images (x, m, eta, h); `rho` the particles' densities. Only the rows
/// within `band + reach` of the axis are visited (`reach`: the longest listed pair), so a run
/// whose material stays off the axis pays one division a particle, not a sweep of the whole
/// list.
#[allow(clippy::too_many_arguments)]
pub(crate) fn axis_factor<const D: usize>(
    cells: &CellList<D>,
    core: &[Core<D>],
    ghosts: &[u32],
    rho: &[Real],
    band: Real,
    reach: Real,
    out: &mut Vec<Real>,
    sum: &mut Vec<Real>,
) {
    let n = rho.len();
    let rho_of = |j: usize| {
        if j < n {
            rho[j]
        } else {
            rho[ghosts[j - n] as usize]
        }
    };
    out.clear();
    out.extend((0..n).map(|i| 1.0 / radius(core[i].x[0], core[i].h)));
    let near = |i: usize| i < n && core[i].x[0].abs() < band;
    if !(0..n).any(near) {
        return;
    }
    sum.clear();
    sum.resize(n, 0.0);
    for (r, &i) in cells.rows.iter().enumerate() {
        let i = i as usize;
        // A pair with a particle within the band has both within band + reach.
        if core[i].x[0].abs() >= band + reach {
            continue;
        }
        for &j in &cells.nbr[cells.start[r] as usize..cells.start[r + 1] as usize] {
            let j = j as usize;
            let (ni, nj) = (near(i), near(j));
            if !(ni || nj) {
                continue;
            }
            let (a, b) = (&core[i], &core[j]);
            let mut d2 = 0.0;
            for k in 0..D {
                d2 += (a.x[k] - b.x[k]) * (a.x[k] - b.x[k]);
            }
            // Listed pairs beyond the support (the list's skin) add nothing: W' is zero there.
            let support = a.h + b.h;
            if d2 == 0.0 || d2 >= support * support {
                continue;
            }
            let r = d2.sqrt();
            let dw = kernel::dw(D, r, 0.5 * (a.h + b.h)) / r;
            let pair = 1.0 / (a.rho * rho_of(i)) + 1.0 / (b.rho * rho_of(j));
            // d W_ij / d r_i = dW/dr (r_i - r_j) / |x_ij|, and the opposite for j.
            let dr = a.x[0] - b.x[0];
            if ni {
                sum[i] += b.m * pair * dw * dr;
            }
            if nj {
                sum[j] -= a.m * pair * dw * dr;
            }
        }
    }
    // Clamped to [0, 2/r]: in a full neighbourhood G stays near or below 1/r (the smoothed |r|
    // is flatter than r near the axis); a debris particle with a one-sided neighbourhood can
    // sum to any value, and an inverted or inflated hoop term compresses it without limit
    // (unclamped, a coarse Whipple shot reached 4.5 rho0). At [0, 1/r] the axis of a Taylor
    // bar was squeezed to 2 rho0 by 49 us; at [0, 2/r] the bar runs to its end (22.1 mm).
    for i in 0..n {
        if near(i) {
            out[i] = (rho[i] * sum[i]).clamp(0.0, 2.0 * out[i]);
        }
    }
}
