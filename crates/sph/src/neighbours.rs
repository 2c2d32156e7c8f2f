//! Neighbour search: a uniform cell grid one support wide, particles bucketed by a counting
//! sort, and the half pair list (each pair once, i < j) within the support.

use ricochet_units::Real;

/// Reused buffers of the search: no allocation per step once warm.
#[derive(Debug, Default, Clone)]
pub struct CellList<const D: usize> {
    /// Start of each cell's run in `order` (length cells + 1).
    starts: Vec<u32>,
    /// Particle indices sorted by cell.
    pub order: Vec<u32>,
    cell_of: Vec<u32>,
    /// The half pair list.
    pub pairs: Vec<(u32, u32)>,
    sorted: Vec<[Real; D]>,
}

impl<const D: usize> CellList<D> {
    /// Rebuilds the pair list for positions `x` with a common support `support` (m). Pairs come
    /// out in a deterministic order (by cell, then by sorted position).
    pub fn build(&mut self, x: &[[Real; D]], support: Real) {
        let n = x.len();
        self.pairs.clear();
        if n == 0 {
            return;
        }
        let mut lo = [Real::INFINITY; D];
        let mut hi = [Real::NEG_INFINITY; D];
        for p in x {
            for k in 0..D {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let mut dims = [1usize; D];
        for k in 0..D {
            dims[k] = (((hi[k] - lo[k]) / support).floor() as usize + 1).max(1);
        }
        let cells: usize = dims.iter().product();
        let coord = |p: &[Real; D]| {
            let mut c = [0usize; D];
            for k in 0..D {
                c[k] = (((p[k] - lo[k]) / support) as usize).min(dims[k] - 1);
            }
            c
        };
        let linear = |c: &[usize; D]| {
            let mut i = 0;
            for k in (0..D).rev() {
                i = i * dims[k] + c[k];
            }
            i
        };
        // Counting sort by cell.
        self.starts.clear();
        self.starts.resize(cells + 1, 0);
        self.cell_of.clear();
        for p in x {
            let c = linear(&coord(p));
            self.cell_of.push(c as u32);
            self.starts[c + 1] += 1;
        }
        for c in 0..cells {
            self.starts[c + 1] += self.starts[c];
        }
        self.order.clear();
        self.order.resize(n, 0);
        let mut fill = self.starts.clone();
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.order[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        let s2 = support * support;
        // Positions in cell order, for locality.
        self.sorted.clear();
        self.sorted
            .extend(self.order.iter().map(|&i| x[i as usize]));
        // The forward half of the 3^D stencil: each pair of neighbouring cells is visited once.
        let mut forward: Vec<[isize; D]> = Vec::new();
        for o in 0..3usize.pow(D as u32) {
            let mut d = [0isize; D];
            let mut rem = o;
            for v in d.iter_mut() {
                *v = (rem % 3) as isize - 1;
                rem /= 3;
            }
            // Lexicographically positive, reading from the slowest-varying axis.
            if let Some(&first) = d.iter().rev().find(|&&v| v != 0) {
                if first > 0 {
                    forward.push(d);
                }
            }
        }
        let close = |a: &[Real; D], b: &[Real; D]| {
            let mut r2 = 0.0;
            for k in 0..D {
                let d = a[k] - b[k];
                r2 += d * d;
            }
            r2 < s2
        };
        for cell in 0..cells {
            let (a0, a1) = (self.starts[cell] as usize, self.starts[cell + 1] as usize);
            if a0 == a1 {
                continue;
            }
            let mut cc = [0usize; D];
            let mut rem = cell;
            for k in 0..D {
                cc[k] = rem % dims[k];
                rem /= dims[k];
            }
            for a in a0..a1 {
                for b in a + 1..a1 {
                    if close(&self.sorted[a], &self.sorted[b]) {
                        self.pairs.push((self.order[a], self.order[b]));
                    }
                }
            }
            for d in &forward {
                let mut nc = [0usize; D];
                let mut ok = true;
                for k in 0..D {
                    let v = cc[k] as isize + d[k];
                    if v < 0 || v >= dims[k] as isize {
                        ok = false;
                        break;
                    }
                    nc[k] = v as usize;
                }
                if !ok {
                    continue;
                }
                let nb = linear(&nc);
                let (b0, b1) = (self.starts[nb] as usize, self.starts[nb + 1] as usize);
                for a in a0..a1 {
                    let pa = self.sorted[a];
                    for b in b0..b1 {
                        if close(&pa, &self.sorted[b]) {
                            self.pairs.push((self.order[a], self.order[b]));
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cell list finds exactly the pairs a brute-force search finds, in 1, 2 and 3 D.
    #[test]
    fn matches_brute_force() {
        fn check<const D: usize>(n: usize) {
            let mut seed = 12345u64;
            let mut rnd = || {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (seed >> 11) as f64 / (1u64 << 53) as f64
            };
            let x: Vec<[f64; D]> = (0..n)
                .map(|_| {
                    let mut p = [0.0; D];
                    for v in &mut p {
                        *v = rnd();
                    }
                    p
                })
                .collect();
            let support = 0.15;
            let mut cl = CellList::<D>::default();
            cl.build(&x, support);
            let mut got: Vec<_> = cl
                .pairs
                .iter()
                .map(|&(a, b)| (a.min(b), a.max(b)))
                .collect();
            got.sort();
            let mut want = Vec::new();
            for i in 0..n {
                for j in i + 1..n {
                    let r2: f64 = (0..D).map(|k| (x[i][k] - x[j][k]).powi(2)).sum();
                    if r2 < support * support {
                        want.push((i as u32, j as u32));
                    }
                }
            }
            assert_eq!(got, want, "D = {D}");
        }
        check::<1>(300);
        check::<2>(600);
        check::<3>(900);
    }
}
