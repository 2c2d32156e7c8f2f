//! Neighbour search: a uniform cell grid at least one support wide, particles bucketed by a
//! counting sort, and the half neighbour list (each pair once) in compressed rows.
//!
//! The grid is dense while it has at most a few cells per particle. A debris cloud that spreads
//! over a large box would make a dense grid mostly empty (and, in 3-D, too large to allocate),
//! so then the occupied cells are sorted by key and found by search instead: a binary search
//! for the first cell of a share, then cursors that only move forward.

use rayon::prelude::*;
use ricochet_units::Real;

/// Cells per axis at most (keys stay in 63 bits in 3-D); wider boxes get wider cells.
const MAX_CELLS_PER_AXIS: Real = 2_097_151.0;

/// A dense grid may hold this many cells per particle before the sparse path is taken.
const DENSE_CELLS_PER_PARTICLE: usize = 4;

/// Cells are a half support wide and the stencil reaches two cells each way: the candidates
/// around a particle fill 5^3/8 support^3 instead of 27 (42 % fewer distance tests in 3-D)
/// for more, smaller runs.
const SUBDIV: usize = 2;

/// Particles below which one thread scans the cells (a split costs more than it saves).
const PARALLEL_PARTICLES: usize = 20_000;

/// Particles a parallel item of the bounding box takes.
const BLOCK: usize = 4096;

/// The bounding box of `x` (min and max are exact, so the blocks' boxes combine to the same
/// box in any order).
fn bounds<const D: usize>(x: &[[Real; D]]) -> ([Real; D], [Real; D]) {
    let mut lo = [Real::INFINITY; D];
    let mut hi = [Real::NEG_INFINITY; D];
    for p in x {
        for k in 0..D {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// The box around two boxes.
fn widen<const D: usize>(
    a: ([Real; D], [Real; D]),
    b: ([Real; D], [Real; D]),
) -> ([Real; D], [Real; D]) {
    let (mut lo, mut hi) = a;
    for k in 0..D {
        lo[k] = lo[k].min(b.0[k]);
        hi[k] = hi[k].max(b.1[k]);
    }
    (lo, hi)
}

/// The parts' rows, starts (shifted by `base` and the neighbours before them) and neighbours
/// into `rows`, `start` and `nbr`, which hold exactly theirs: halved recursively, each half
/// on its own thread (no allocation, so a warm step allocates nothing).
fn copy_parts(parts: &[Part], rows: &mut [u32], start: &mut [u32], nbr: &mut [u32], base: u32) {
    if parts.is_empty() {
        return;
    }
    if let [q] = parts {
        rows.copy_from_slice(&q.rows);
        for (d, &s) in start.iter_mut().zip(&q.start) {
            *d = s + base;
        }
        nbr.copy_from_slice(&q.nbr);
        return;
    }
    let (left, right) = parts.split_at(parts.len() / 2);
    let r: usize = left.iter().map(|q| q.rows.len()).sum();
    let p: usize = left.iter().map(|q| q.nbr.len()).sum();
    let (rows_l, rows_r) = rows.split_at_mut(r);
    let (start_l, start_r) = start.split_at_mut(r);
    let (nbr_l, nbr_r) = nbr.split_at_mut(p);
    rayon::join(
        || copy_parts(left, rows_l, start_l, nbr_l, base),
        || copy_parts(right, rows_r, start_r, nbr_r, base + p as u32),
    );
}

/// The rows one thread found for its share of the cells, with its scratch.
#[derive(Debug, Default, Clone)]
struct Part {
    rows: Vec<u32>,
    /// Starts relative to this part's `nbr`, one per row.
    start: Vec<u32>,
    nbr: Vec<u32>,
    near: Vec<(usize, usize)>,
    row: Vec<u32>,
    /// Sparse grid: per stencil row, the first occupied cell at or past its last lookup's
    /// start and end (cells are scanned in key order, and so each row's lookups only move
    /// forward: a step or two each instead of a binary search).
    cursors: Vec<(usize, usize)>,
}

/// A row of the forward stencil: the offset on the slower axes (`offset[0]` unused) and the
/// span of offsets along axis 0. Cells along axis 0 are consecutive keys, and so their
/// particles are one run of the sorted order: a row is one range, found with one lookup.
#[derive(Debug, Clone, Copy)]
struct Row<const D: usize> {
    offset: [i64; D],
    x_lo: i64,
    x_hi: i64,
}

/// The key of cell `c` in a grid of `dims` cells: axis 0 varies fastest, so the cells of a row
/// along it have consecutive keys.
#[inline]
fn cell_key<const D: usize>(dims: &[u64; D], c: &[u64; D]) -> u64 {
    let mut i = 0u64;
    for k in (0..D).rev() {
        i = i * dims[k] + c[k];
    }
    i
}

/// What the scan of a share of cells reads.
struct Grid<'a, const D: usize> {
    dims: [u64; D],
    sparse: bool,
    keys: &'a [u64],
    runs: &'a [u32],
    starts: &'a [u32],
    order: &'a [u32],
    sorted: &'a [[Real; D]],
    forward: &'a [Row<D>],
    s2: Real,
}

impl<const D: usize> Grid<'_, D> {
    fn linear(&self, c: &[u64; D]) -> u64 {
        cell_key(&self.dims, c)
    }

    /// The rows of the occupied cells `cells` (indices into `keys`) into `out`.
    fn scan(&self, cells: std::ops::Range<usize>, out: &mut Part) {
        out.rows.clear();
        out.start.clear();
        out.nbr.clear();
        let s2 = self.s2;
        let close = |a: &[Real; D], b: &[Real; D]| {
            let mut r2 = 0.0;
            for k in 0..D {
                let d = a[k] - b[k];
                r2 += d * d;
            }
            r2 < s2
        };
        out.cursors.clear();
        out.cursors.resize(self.forward.len(), (usize::MAX, 0));
        for c in cells {
            let (a0, a1) = (self.runs[c] as usize, self.runs[c + 1] as usize);
            let mut cc = [0u64; D];
            let mut rem = self.keys[c];
            for k in 0..D {
                cc[k] = rem % self.dims[k];
                rem /= self.dims[k];
            }
            out.near.clear();
            for (r, row) in self.forward.iter().enumerate() {
                let mut nc = [0u64; D];
                let mut ok = true;
                for k in 1..D {
                    let v = cc[k] as i64 + row.offset[k];
                    if v < 0 || v >= self.dims[k] as i64 {
                        ok = false;
                        break;
                    }
                    nc[k] = v as u64;
                }
                let lo = (cc[0] as i64 + row.x_lo).max(0);
                let hi = (cc[0] as i64 + row.x_hi).min(self.dims[0] as i64 - 1);
                if !ok || lo > hi {
                    continue;
                }
                nc[0] = lo as u64;
                let key_lo = self.linear(&nc);
                nc[0] = hi as u64;
                let key_hi = self.linear(&nc);
                let (b0, b1) = if self.sparse {
                    // The first occupied cell with key >= key_lo, and the first past key_hi.
                    // Both keys grow with the scanned cell's key, so the cursors move forward.
                    let keys = self.keys;
                    let (mut m0, mut m1) = out.cursors[r];
                    if m0 == usize::MAX {
                        m0 = keys.partition_point(|&k| k < key_lo);
                        m1 = m0;
                    }
                    while m0 < keys.len() && keys[m0] < key_lo {
                        m0 += 1;
                    }
                    m1 = m1.max(m0);
                    while m1 < keys.len() && keys[m1] <= key_hi {
                        m1 += 1;
                    }
                    out.cursors[r] = (m0, m1);
                    (self.runs[m0] as usize, self.runs[m1] as usize)
                } else {
                    (
                        self.starts[key_lo as usize] as usize,
                        self.starts[key_hi as usize + 1] as usize,
                    )
                };
                if b1 > b0 {
                    out.near.push((b0, b1));
                }
            }
            // Candidates per row, at most: the buffer below takes them without a check each.
            let most = (a1 - a0) + out.near.iter().map(|&(b0, b1)| b1 - b0).sum::<usize>();
            if out.row.len() < most {
                out.row.resize(most, 0);
            }
            for a in a0..a1 {
                let pa = self.sorted[a];
                out.rows.push(self.order[a]);
                out.start.push(out.nbr.len() as u32);
                // Written always, kept when close: no branch per candidate (a tenth of them
                // are neighbours, an unpredictable branch).
                let mut m = 0;
                for b in a + 1..a1 {
                    out.row[m] = self.order[b];
                    m += usize::from(close(&pa, &self.sorted[b]));
                }
                for &(b0, b1) in &out.near {
                    for b in b0..b1 {
                        out.row[m] = self.order[b];
                        m += usize::from(close(&pa, &self.sorted[b]));
                    }
                }
                out.nbr.extend_from_slice(&out.row[..m]);
            }
        }
    }
}

/// Reused buffers of the search: no allocation per step once warm.
#[derive(Debug, Default, Clone)]
pub struct CellList<const D: usize> {
    /// Particle indices sorted by cell.
    pub order: Vec<u32>,
    /// Row r of the half list belongs to particle `rows[r]` (rows follow the cell order);
    /// its neighbours are `nbr[start[r]..start[r + 1]]`.
    pub rows: Vec<u32>,
    pub start: Vec<u32>,
    pub nbr: Vec<u32>,
    /// Dense grid: the start of each cell's run in `order` (length cells + 1).
    starts: Vec<u32>,
    /// Occupied cells in key order with the start of their runs (both grids).
    keys: Vec<u64>,
    runs: Vec<u32>,
    key_of: Vec<(u64, u32)>,
    sorted: Vec<[Real; D]>,
    /// Scratch of the build, kept so that a rebuild allocates nothing.
    fill: Vec<u32>,
    forward: Vec<Row<D>>,
    /// One share of the scan per thread (its rows, their starts and neighbours, and scratch).
    parts: Vec<Part>,
    /// Whether the last build used the sparse grid.
    pub sparse: bool,
}

impl<const D: usize> CellList<D> {
    /// Number of pairs in the half list.
    pub fn pair_count(&self) -> usize {
        self.nbr.len()
    }

    /// Every pair (i, j) once, in the list's order.
    pub fn pairs(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.rows.iter().enumerate().flat_map(move |(r, &i)| {
            self.nbr[self.start[r] as usize..self.start[r + 1] as usize]
                .iter()
                .map(move |&j| (i, j))
        })
    }

    /// Rebuilds the half list for positions `x` with a common support `support` (m): every pair
    /// closer than the support, once. Pairs come out in a deterministic order.
    pub fn build(&mut self, x: &[[Real; D]], support: Real) {
        let n = x.len();
        self.order.clear();
        self.keys.clear();
        self.runs.clear();
        if n == 0 {
            self.rows.clear();
            self.nbr.clear();
            self.start.clear();
            self.start.push(0);
            return;
        }
        // At most one occupied cell per particle.
        self.keys.reserve(n);
        self.runs.reserve(n + 1);
        let parallel = n >= PARALLEL_PARTICLES;
        let (lo, hi) = if parallel {
            x.par_chunks(BLOCK)
                .map(bounds)
                .reduce(|| bounds(&[]), widen)
        } else {
            bounds(x)
        };
        // Cells at least a half support wide, so every neighbour is in the 5^D block around.
        let mut cell = [support; D];
        let mut dims = [1u64; D];
        for k in 0..D {
            cell[k] = (support / SUBDIV as Real).max((hi[k] - lo[k]) / MAX_CELLS_PER_AXIS);
            dims[k] = ((hi[k] - lo[k]) / cell[k]).floor() as u64 + 1;
        }
        let coord = |p: &[Real; D]| {
            let mut c = [0u64; D];
            for k in 0..D {
                c[k] = (((p[k] - lo[k]) / cell[k]) as u64).min(dims[k] - 1);
            }
            c
        };
        let linear = |c: &[u64; D]| cell_key(&dims, c);
        let cells = dims
            .iter()
            .try_fold(1u64, |a, &d| a.checked_mul(d))
            .unwrap_or(u64::MAX);
        self.sparse = cells > (DENSE_CELLS_PER_PARTICLE * n).max(64) as u64;
        if self.sparse {
            self.key_of.clear();
            let key = |(i, p): (usize, &[Real; D])| (linear(&coord(p)), i as u32);
            if parallel {
                self.key_of.par_extend(x.par_iter().enumerate().map(key));
                // The keys are distinct (they hold the index): any sort gives this order.
                self.key_of.par_sort_unstable();
            } else {
                self.key_of.extend(x.iter().enumerate().map(key));
                self.key_of.sort_unstable();
            }
            for (r, &(k, i)) in self.key_of.iter().enumerate() {
                if self.keys.last() != Some(&k) {
                    self.keys.push(k);
                    self.runs.push(r as u32);
                }
                self.order.push(i);
            }
        } else {
            // Counting sort by cell.
            let cells = cells as usize;
            self.starts.clear();
            // Headroom, so that a cloud whose box slowly grows does not reallocate each step.
            if self.starts.capacity() < cells + 1 {
                self.starts.reserve(cells + 1 + cells / 4);
                self.fill.reserve(cells + 1 + cells / 4);
            }
            self.starts.resize(cells + 1, 0);
            self.key_of.clear();
            let key = |(i, p): (usize, &[Real; D])| (linear(&coord(p)), i as u32);
            if parallel {
                self.key_of.par_extend(x.par_iter().enumerate().map(key));
            } else {
                self.key_of.extend(x.iter().enumerate().map(key));
            }
            for &(c, _) in &self.key_of {
                self.starts[c as usize + 1] += 1;
            }
            for c in 0..cells {
                self.starts[c + 1] += self.starts[c];
            }
            self.order.resize(n, 0);
            self.fill.clone_from(&self.starts);
            for &(c, i) in &self.key_of {
                self.order[self.fill[c as usize] as usize] = i;
                self.fill[c as usize] += 1;
            }
            for c in 0..cells {
                if self.starts[c + 1] > self.starts[c] {
                    self.keys.push(c as u64);
                    self.runs.push(self.starts[c]);
                }
            }
        }
        self.runs.push(n as u32);
        let s2 = support * support;
        // Positions in cell order, for locality.
        self.sorted.clear();
        if parallel {
            self.sorted
                .par_extend(self.order.par_iter().map(|&i| x[i as usize]));
        } else {
            self.sorted
                .extend(self.order.iter().map(|&i| x[i as usize]));
        }
        // The forward half of the (2 SUBDIV + 1)^D stencil, by rows along axis 0: each pair of
        // cells is visited once. On the slower axes, offsets lexicographically positive
        // (reading from the slowest) take the whole row; the zero offset takes x > 0.
        if self.forward.is_empty() {
            let side = 2 * SUBDIV + 1;
            let reach = SUBDIV as i64;
            for o in 0..side.pow(D as u32 - 1) {
                let mut offset = [0i64; D];
                let mut rem = o;
                for v in offset.iter_mut().skip(1) {
                    *v = (rem % side) as i64 - reach;
                    rem /= side;
                }
                match offset.iter().skip(1).rev().find(|&&v| v != 0) {
                    None => self.forward.push(Row {
                        offset,
                        x_lo: 1,
                        x_hi: reach,
                    }),
                    Some(&first) if first > 0 => self.forward.push(Row {
                        offset,
                        x_lo: -reach,
                        x_hi: reach,
                    }),
                    Some(_) => {}
                }
            }
        }
        let grid = Grid {
            dims,
            sparse: self.sparse,
            keys: &self.keys,
            runs: &self.runs,
            starts: &self.starts,
            order: &self.order,
            sorted: &self.sorted,
            forward: &self.forward,
            s2,
        };
        // Shares of the occupied cells with equal numbers of particles, one per thread.
        let cells = self.keys.len();
        let threads = if n < PARALLEL_PARTICLES {
            1
        } else {
            rayon::current_num_threads().max(1)
        };
        if self.parts.len() < threads {
            self.parts.resize_with(threads, Part::default);
        }
        let runs = &self.runs;
        let cut = |t: usize| -> usize {
            if t >= threads {
                return cells;
            }
            let target = (n * t / threads) as u32;
            runs[..cells].partition_point(|&r| r < target)
        };
        self.parts[..threads]
            .par_iter_mut()
            .enumerate()
            .for_each(|(t, part)| grid.scan(cut(t)..cut(t + 1), part));
        self.join_parts(threads);
        // Headroom for the pair list, which grows a little as material compresses.
        let pairs = self.nbr.len();
        if self.nbr.capacity() < pairs + pairs / 8 {
            self.nbr.reserve(pairs / 4);
        }
    }

    /// The list of `full`'s pairs (i, j) but those of two `skip`ped particles, without the
    /// rows left empty: the pass's list while some particles sleep, or a block step's level.
    /// Filtered in parallel by shares of rows with equal pairs and joined in row order: the
    /// same list whatever the threads. The order, and so the particles, are `full`'s.
    pub fn filter_from(&mut self, full: &CellList<D>, skip: impl Fn(u32) -> bool + Sync) {
        let rows = full.rows.len();
        let pairs = full.nbr.len();
        let threads = if pairs < 4 * PARALLEL_PARTICLES {
            1
        } else {
            rayon::current_num_threads().max(1)
        };
        if self.parts.len() < threads {
            self.parts.resize_with(threads, Part::default);
        }
        let cut = |t: usize| -> usize {
            if t >= threads {
                return rows;
            }
            let target = (pairs * t / threads) as u32;
            full.start[..rows].partition_point(|&s| s < target)
        };
        self.parts[..threads]
            .par_iter_mut()
            .enumerate()
            .for_each(|(t, part)| {
                part.rows.clear();
                part.start.clear();
                part.nbr.clear();
                for r in cut(t)..cut(t + 1) {
                    let i = full.rows[r];
                    let list = &full.nbr[full.start[r] as usize..full.start[r + 1] as usize];
                    let s0 = part.nbr.len();
                    if skip(i) {
                        part.nbr.extend(list.iter().copied().filter(|&j| !skip(j)));
                    } else {
                        part.nbr.extend_from_slice(list);
                    }
                    if part.nbr.len() > s0 {
                        part.rows.push(i);
                        part.start.push(s0 as u32);
                    }
                }
            });
        self.order.clone_from(&full.order);
        self.sparse = full.sparse;
        self.join_parts(threads);
    }

    /// The parts' rows one after another into the list, their starts shifted by the
    /// neighbours before them; copied in parallel, each part into its own slice (one thread's
    /// copy of a 3-D list, tens of millions of entries, left the other core idle).
    fn join_parts(&mut self, threads: usize) {
        let parts = &self.parts[..threads];
        let rows: usize = parts.iter().map(|q| q.rows.len()).sum();
        let pairs: usize = parts.iter().map(|q| q.nbr.len()).sum();
        // Every entry is overwritten below: truncated first, so that a list as long as the last
        // one is not zeroed.
        for (v, len) in [
            (&mut self.rows, rows),
            (&mut self.start, rows + 1),
            (&mut self.nbr, pairs),
        ] {
            v.truncate(len);
            v.resize(len, 0);
        }
        self.start[rows] = pairs as u32;
        copy_parts(
            parts,
            &mut self.rows[..],
            &mut self.start[..rows],
            &mut self.nbr[..],
            0,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute_force<const D: usize>(x: &[[f64; D]], support: f64) -> Vec<(u32, u32)> {
        let mut want = Vec::new();
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let r2: f64 = (0..D).map(|k| (x[i][k] - x[j][k]).powi(2)).sum();
                if r2 < support * support {
                    want.push((i as u32, j as u32));
                }
            }
        }
        want
    }

    fn random_points<const D: usize>(n: usize, scale: f64) -> Vec<[f64; D]> {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                let mut p = [0.0; D];
                for v in &mut p {
                    *v = scale * rnd();
                }
                p
            })
            .collect()
    }

    fn found<const D: usize>(x: &[[f64; D]], support: f64) -> (Vec<(u32, u32)>, bool) {
        let mut cl = CellList::<D>::default();
        cl.build(x, support);
        let mut got: Vec<_> = cl.pairs().map(|(a, b)| (a.min(b), a.max(b))).collect();
        got.sort();
        (got, cl.sparse)
    }

    /// The cell list finds exactly the pairs a brute-force search finds, in 1, 2 and 3 D.
    #[test]
    fn matches_brute_force() {
        fn check<const D: usize>(n: usize) {
            let x = random_points::<D>(n, 1.0);
            let (got, sparse) = found(&x, 0.15);
            assert!(!sparse);
            assert_eq!(got, brute_force(&x, 0.15), "D = {D}");
        }
        check::<1>(300);
        check::<2>(600);
        check::<3>(900);
    }

    /// A cloud with a few particles flung far away takes the sparse grid (a dense one would
    /// need 10^14 cells in 3-D) and still finds exactly the brute-force pairs; so does a box
    /// wider than the cell-key range, where cells are widened.
    #[test]
    fn sparse_grid_matches_brute_force() {
        fn check<const D: usize>(far: f64) {
            let mut x = random_points::<D>(400, 1.0);
            let mut outliers = random_points::<D>(40, far);
            // Pairs among the outliers too.
            let o0 = outliers[0];
            for k in 0..D {
                outliers[1][k] = o0[k] + 0.05;
            }
            x.extend(outliers);
            let (got, sparse) = found(&x, 0.15);
            assert!(sparse, "D = {D}");
            assert_eq!(got, brute_force(&x, 0.15), "D = {D}, far = {far}");
        }
        check::<1>(1e5);
        check::<2>(1e4);
        check::<3>(1e4);
        check::<3>(1e12);
    }

    /// The list of `x` at support 0.06, built on `threads` threads.
    fn build_on(threads: usize, x: &[[f64; 3]]) -> CellList<3> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut cl = CellList::<3>::default();
            cl.build(x, 0.06);
            cl
        })
    }

    /// Above `PARALLEL_PARTICLES` the cells are scanned in shares, one per thread: the list
    /// is the serial one, in the same order, for one, two and three threads.
    #[test]
    fn the_split_scan_gives_the_serial_list() {
        let x = random_points::<3>(30_000, 1.0);
        let build = |threads: usize| {
            let cl = build_on(threads, &x);
            (cl.rows, cl.start, cl.nbr)
        };
        let one = build(1);
        assert!(one.2.len() > 100_000, "{} pairs", one.2.len());
        assert_eq!(one, build(2));
        assert_eq!(one, build(3));
    }

    /// The sparse grid's forward cursors at scale: a 30 000-particle cloud with a few
    /// particles flung 10^4 supports away. Its pairs inside the cloud are the dense build's of
    /// the cloud alone, and one, two and three threads give the same list.
    #[test]
    fn the_sparse_scan_matches_the_dense_one_at_scale() {
        let cloud = random_points::<3>(30_000, 1.0);
        let mut x = cloud.clone();
        x.extend(random_points::<3>(40, 600.0));
        let sparse = build_on(1, &x);
        assert!(sparse.sparse);
        let n = cloud.len() as u32;
        let mut inside: Vec<(u32, u32)> = sparse
            .pairs()
            .filter(|&(i, j)| i < n && j < n)
            .map(|(i, j)| (i.min(j), i.max(j)))
            .collect();
        let dense = build_on(1, &cloud);
        assert!(!dense.sparse);
        let mut want: Vec<(u32, u32)> = dense.pairs().map(|(i, j)| (i.min(j), i.max(j))).collect();
        inside.sort_unstable();
        want.sort_unstable();
        assert!(want.len() > 100_000, "{} pairs", want.len());
        assert_eq!(inside, want);
        let key = |cl: &CellList<3>| (cl.rows.clone(), cl.start.clone(), cl.nbr.clone());
        assert_eq!(key(&sparse), key(&build_on(2, &x)));
        assert_eq!(key(&sparse), key(&build_on(3, &x)));
    }

    /// A list rebuilt in place, over a longer one, is the fresh build's; and the filtered list
    /// (pairs not both skipped, empty rows dropped) is the serial filter of the full list, in
    /// its order, on one, two and three threads.
    #[test]
    fn rebuilt_and_filtered_lists_are_the_serial_ones() {
        let big = random_points::<3>(40_000, 1.0);
        let small = random_points::<3>(30_000, 1.0);
        let fresh = build_on(1, &small);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let reused = pool.install(|| {
            let mut cl = CellList::<3>::default();
            cl.build(&big, 0.06);
            cl.build(&small, 0.06);
            cl
        });
        assert_eq!(
            (&fresh.rows, &fresh.start, &fresh.nbr),
            (&reused.rows, &reused.start, &reused.nbr)
        );
        // Every third particle skipped.
        let skip = |j: u32| j.is_multiple_of(3);
        let mut want = (Vec::new(), vec![], Vec::new());
        for (r, &i) in fresh.rows.iter().enumerate() {
            let list = &fresh.nbr[fresh.start[r] as usize..fresh.start[r + 1] as usize];
            let kept: Vec<u32> = list
                .iter()
                .copied()
                .filter(|&j| !(skip(i) && skip(j)))
                .collect();
            if !kept.is_empty() {
                want.0.push(i);
                want.1.push(want.2.len() as u32);
                want.2.extend(kept);
            }
        }
        want.1.push(want.2.len() as u32);
        assert!(want.2.len() < fresh.nbr.len() && want.2.len() > 100_000);
        for threads in 1..=3 {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let got = pool.install(|| {
                let mut out = CellList::<3>::default();
                // Over an earlier, longer list.
                out.filter_from(&fresh, |_| false);
                out.filter_from(&fresh, skip);
                out
            });
            assert_eq!(
                (&got.rows, &got.start, &got.nbr),
                (&want.0, &want.1, &want.2)
            );
            assert_eq!(got.order, fresh.order);
        }
    }
}
