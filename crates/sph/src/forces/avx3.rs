//! The 3-D strength pass with each pair's tensor work in AVX2 vectors of one tensor row.
//!
//! The generic pass leaves the pair's 3 x 3 algebra to the compiler, which vectorises it only in
//! part and pays in shuffles (146 instructions a pair). Here a vector holds one row
//! `[a0, a1, a2, 0]`: the pair stress is three row sums, T g three multiply-adds, and each row of
//! the velocity gradient and correction matrix one multiply-add, for the row particle in a
//! register and for the neighbour in memory (the records keep their layout). The kernel and
//! viscosity scalars come from the same batch as in the generic pass, gathered lean (no
//! difference vectors: this pass takes them from the records). Built twice: for AVX2 and, where
//! the CPU has it, with AVX-512VL's 32 registers (the row's sums then stay in registers; 1.1x).
//! Rounding differs from the generic pass in the last bits (a test bounds every build).

use std::arch::x86_64::*;
use std::ops::Range;

use ricochet_units::Real;

use super::{Batch, Core, PassParams, StressIn, Sums, BATCH};
use crate::neighbours::CellList;

/// Lanes 0-2 of a row (the sign bit of each 64-bit mask lane).
#[inline(always)]
unsafe fn row_mask() -> __m256i {
    unsafe { _mm256_set_epi64x(0, -1, -1, -1) }
}

/// Loads three doubles at `p` into lanes 0-2 (lane 3 zero), reading nothing past them.
#[inline(always)]
unsafe fn load3(p: *const f64) -> __m256d {
    unsafe { _mm256_maskload_pd(p, row_mask()) }
}

/// Lane k of `v` in all four lanes.
#[inline(always)]
unsafe fn lane<const K: i32>(v: __m256d) -> __m256d {
    unsafe { _mm256_permute4x64_pd::<K>(v) }
}

/// The sum of the four lanes.
#[inline(always)]
unsafe fn hsum(v: __m256d) -> Real {
    unsafe {
        let s = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd::<1>(v));
        _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)))
    }
}

/// The batch's gather and lane scalars, compiled for AVX2 alone: its four-lane loops run
/// slower in AVX-512's wider lanes (measured).
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
unsafe fn prepare<const A: bool>(
    b: &mut Batch<3>,
    pi: &Core<3>,
    chunk: &[u32],
    core: &[Core<3>],
    params: &PassParams,
) {
    b.gather::<true>(pi, chunk, core);
    b.scalars::<A, false, true>(pi, params);
}

/// The 3-D strength pass over `rows` (XSPH off; `C`: correction matrix, `A`: artificial stress),
/// for AVX2 and FMA.
///
/// # Safety
/// The CPU must have AVX2 and FMA; every index in the list must be below `core.len()`, and
/// `stress` and the sums must have one record per particle (as `pass` checks).
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn rows_pass_256<const C: bool, const A: bool>(
    cells: &CellList<3>,
    rows: Range<usize>,
    core: &[Core<3>],
    stress: &[StressIn<3>],
    params: &PassParams,
    sums: &mut Sums<3>,
) {
    unsafe { rows_pass::<C, A>(cells, rows, core, stress, params, sums) }
}

/// [`rows_pass_256`] with AVX-512VL's 32 vector registers (still four lanes).
///
/// # Safety
/// As [`rows_pass_256`], and the CPU must have AVX-512F and AVX-512VL.
#[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
pub(super) unsafe fn rows_pass_512<const C: bool, const A: bool>(
    cells: &CellList<3>,
    rows: Range<usize>,
    core: &[Core<3>],
    stress: &[StressIn<3>],
    params: &PassParams,
    sums: &mut Sums<3>,
) {
    unsafe { rows_pass::<C, A>(cells, rows, core, stress, params, sums) }
}

/// The body of both builds.
#[inline(always)]
unsafe fn rows_pass<const C: bool, const A: bool>(
    cells: &CellList<3>,
    rows: Range<usize>,
    core: &[Core<3>],
    stress: &[StressIn<3>],
    params: &PassParams,
    sums: &mut Sums<3>,
) {
    unsafe {
        let zero = _mm256_setzero_pd();
        let acc_base = sums.acc.as_mut_ptr();
        let grad_base = sums.grad.as_mut_ptr();
        let mut b = Batch::<3>::new();
        for row in rows {
            let i = cells.rows[row] as usize;
            let pi = core[i];
            let si = &stress[i];
            let xi = load3(pi.x.as_ptr());
            let vi = load3(pi.v.as_ptr());
            let ti = [0, 1, 2].map(|a| load3(si.t[a].as_ptr()));
            let ri = [0, 1, 2].map(|a| load3(si.r[a].as_ptr()));
            // The neighbour's [a, drho] gets -m_i T g and +m_i v.g.
            let coef_j = _mm256_set_pd(pi.m, -pi.m, -pi.m, -pi.m);
            let neg_voli = _mm256_set1_pd(-pi.vol);
            let half_mi = 0.5 * pi.m;
            let mut acc_i = zero;
            let (mut de_i, mut mu_i) = (0.0, 0.0);
            let mut li = [zero; 3];
            let mut mi = [zero; 3];
            let mut count = 0usize;
            let list = &cells.nbr[cells.start[row] as usize..cells.start[row + 1] as usize];
            for chunk in list.chunks(BATCH) {
                prepare::<A>(&mut b, &pi, chunk, core, params);
                count += b.len;
                for l in 0..b.len {
                    let j = b.j[l] as usize;
                    let pj = &*core.as_ptr().add(j);
                    let sj = &*stress.as_ptr().add(j);
                    let xij = _mm256_sub_pd(xi, load3(pj.x.as_ptr()));
                    let vij = _mm256_sub_pd(vi, load3(pj.v.as_ptr()));
                    let g = _mm256_mul_pd(_mm256_set1_pd(b.scale[l]), xij);
                    let vg = b.scale[l] * b.vr[l];
                    // The pair stress, row by row (symmetric: rows are columns).
                    let mut t = [zero; 3];
                    for a in 0..3 {
                        let mut ta = _mm256_add_pd(ti[a], load3(sj.t[a].as_ptr()));
                        if A {
                            let ra = _mm256_add_pd(ri[a], load3(sj.r[a].as_ptr()));
                            ta = _mm256_fmadd_pd(_mm256_set1_pd(b.f[l]), ra, ta);
                        }
                        t[a] = ta;
                    }
                    let mut tg = _mm256_mul_pd(t[0], lane::<0x00>(g));
                    tg = _mm256_fmadd_pd(t[1], lane::<0x55>(g), tg);
                    tg = _mm256_fmadd_pd(t[2], lane::<0xAA>(g), tg);
                    tg = _mm256_fnmadd_pd(_mm256_set1_pd(b.pi[l]), g, tg);
                    let work = hsum(_mm256_mul_pd(vij, tg));
                    // Momentum and continuity: [tg, v.g] to both ends.
                    let av = _mm256_blend_pd::<0b1000>(tg, _mm256_set1_pd(vg));
                    acc_i = _mm256_fmadd_pd(_mm256_set1_pd(pj.m), av, acc_i);
                    // [a0, a1, a2, drho] are the record's first four words (`repr(C)`).
                    let pa = acc_base.add(j) as *mut f64;
                    _mm256_storeu_pd(pa, _mm256_fmadd_pd(coef_j, av, _mm256_loadu_pd(pa)));
                    let aj = &mut *acc_base.add(j);
                    de_i = (-0.5 * pj.m).mul_add(work, de_i);
                    aj.de = (-half_mi).mul_add(work, aj.de);
                    let mu = b.mu[l];
                    mu_i = if mu > mu_i { mu } else { mu_i };
                    aj.mu_max = if mu > aj.mu_max { mu } else { aj.mu_max };
                    aj.neighbours += 1;
                    // Velocity gradient and correction matrix: row a gets v_a (or x_a) times
                    // -V grad W, at both ends (grad_j W_ji = -grad_i W_ij).
                    let gi_vol = _mm256_mul_pd(g, _mm256_set1_pd(-pj.vol));
                    let gj_vol = _mm256_mul_pd(g, neg_voli);
                    // The neighbour's rows: L0 L1 L2 M0 M1 M2 lie back to back (`repr(C)`), so
                    // a four-wide row also covers the next row's first entry. All six are loaded
                    // first and stored in order, each carrying that entry unchanged (its lane
                    // adds zero) until the next row's store writes it; the last row is masked so
                    // that nothing past the record is touched. No load waits on a store.
                    let pg = grad_base.add(j) as *mut f64;
                    let va = [lane::<0x00>(vij), lane::<0x55>(vij), lane::<0xAA>(vij)];
                    let mut rows_j = [zero; 6];
                    for (a, r) in rows_j.iter_mut().enumerate().take(if C { 5 } else { 3 }) {
                        *r = _mm256_loadu_pd(pg.add(3 * a));
                    }
                    if C {
                        rows_j[5] = load3(pg.add(15));
                    }
                    for a in 0..3 {
                        li[a] = _mm256_fmadd_pd(va[a], gi_vol, li[a]);
                        rows_j[a] = _mm256_fmadd_pd(va[a], gj_vol, rows_j[a]);
                    }
                    if C {
                        let xa = [lane::<0x00>(xij), lane::<0x55>(xij), lane::<0xAA>(xij)];
                        for a in 0..3 {
                            mi[a] = _mm256_fmadd_pd(xa[a], gi_vol, mi[a]);
                            rows_j[3 + a] = _mm256_fmadd_pd(xa[a], gj_vol, rows_j[3 + a]);
                        }
                        for (a, r) in rows_j.iter().enumerate().take(5) {
                            _mm256_storeu_pd(pg.add(3 * a), *r);
                        }
                        _mm256_maskstore_pd(pg.add(15), row_mask(), rows_j[5]);
                    } else {
                        for (a, r) in rows_j.iter().enumerate().take(3) {
                            _mm256_storeu_pd(pg.add(3 * a), *r);
                        }
                    }
                }
            }
            let pa = acc_base.add(i) as *mut f64;
            _mm256_storeu_pd(pa, _mm256_add_pd(_mm256_loadu_pd(pa), acc_i));
            let ai = &mut *acc_base.add(i);
            ai.de += de_i;
            ai.mu_max = if mu_i > ai.mu_max { mu_i } else { ai.mu_max };
            ai.neighbours += count as u32;
            let pg = grad_base.add(i) as *mut f64;
            for a in 0..3 {
                let p = pg.add(3 * a);
                _mm256_maskstore_pd(p, row_mask(), _mm256_add_pd(load3(p), li[a]));
                if C {
                    let p = pg.add(9 + 3 * a);
                    _mm256_maskstore_pd(p, row_mask(), _mm256_add_pd(load3(p), mi[a]));
                }
            }
        }
    }
}
