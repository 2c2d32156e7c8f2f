//! Sleeping particles: material at rest that nothing has reached yet does no work.
//!
//! The rule (`Options::sleep`):
//! - At the first step every particle at rest (velocity exactly zero) whose pressure and
//!   deviator norm are at most `quiet_stress` falls asleep.
//! - Before every step a particle is *hot* when its speed exceeds `quiet_speed` or its pressure
//!   or deviator norm exceeds `quiet_stress`. Every sleeper within [`WAKE_SUPPORTS`] x 1.1
//!   supports of a hot particle wakes (3.3 supports: the rule was proven with lists of skin 0.1
//!   and keeps that reach whatever the skin), and a woken particle stays awake.
//! - A sleeper's rates are zero, so its state is frozen. It still serves its awake neighbours as
//!   a neighbour at rest. Pairs of two sleepers are left out of the pass, and a sleeper's
//!   equation of state, radial return, stress rate and artificial stress are skipped.
//!
//! Why it is safe: one evaluation carries a disturbance at most one support (the pair range), a
//! step has at most two evaluations (Heun) and moves no particle more than a fraction of h. So
//! material hot at a step's start cannot disturb the neighbours of a sleeper three supports away
//! before the next check. What a sleeper misses are the forces of quiet neighbours, which are
//! of the order of the tolerances. The test `a_wave_reaches_sleepers_on_time` measures it: an
//! elastic wave entering a sleeping bar arrives when it does without sleeping.

use ricochet_units::Real;

use super::Simulation;
use crate::kernel;
use crate::neighbours::CellList;

/// Sleepers wake within this many list supports of a hot particle (see the module's note).
pub const WAKE_SUPPORTS: Real = 3.0;

/// When a particle counts as quiet (both SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sleep {
    /// Speed (m/s) up to which a particle is quiet.
    pub quiet_speed: Real,
    /// Pressure and deviator norm sqrt(S:S) (Pa) up to which a particle is quiet.
    pub quiet_stress: Real,
}

impl Sleep {
    /// Quiet to `tolerance` of an impact at `speed` (m/s) into material of density `density`
    /// (kg/m3): speeds up to tolerance x speed, stresses up to tolerance x rho V^2 (the impact's
    /// stress scale; at 1e-6 and 6 km/s into aluminium, 6 mm/s and 0.1 MPa, the stress of an
    /// elastic wave of that particle speed).
    pub fn for_impact(tolerance: Real, speed: Real, density: Real) -> Self {
        Self {
            quiet_speed: tolerance * speed,
            quiet_stress: tolerance * density * speed * speed,
        }
    }
}

/// The sleepers' cells: a grid [`WAKE_SUPPORTS`] supports wide with a cell of padding on every
/// side, so a sleeper's cell and its neighbours are always inside.
#[derive(Debug, Clone)]
struct WakeGrid<const D: usize> {
    lo: [Real; D],
    cell: Real,
    dims: [usize; D],
    /// Sleepers of cell c: `members[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    members: Vec<u32>,
    /// Cells that still hold sleepers.
    occupied: Vec<u32>,
    hot: Vec<bool>,
    /// Linear offsets of a cell's 3^D block.
    block: Vec<isize>,
}

/// The sleep bookkeeping of a run.
#[derive(Debug, Clone, Default)]
pub(crate) struct SleepState<const D: usize> {
    /// Whether the first step has put the quiet particles to sleep.
    pub(crate) started: bool,
    /// Per particle (empty before the start).
    pub(crate) asleep: Vec<bool>,
    pub(crate) sleepers: usize,
    /// The wake grid's cell width (m), chosen once (0 before): cells are aligned to the origin,
    /// so a rebuilt grid (after a restart or a reordering) puts every sleeper in the same cell.
    pub(crate) cell: Real,
    grid: Option<WakeGrid<D>>,
    /// The pair list without the pairs of two sleepers, and the list build it was made from
    /// (`None`: stale).
    pub(crate) list: CellList<D>,
    list_from: Option<u64>,
}

impl<const D: usize> SleepState<D> {
    /// The mask while anyone sleeps, else empty (so loops test nothing).
    pub(crate) fn mask(&self) -> &[bool] {
        if self.sleepers > 0 {
            &self.asleep
        } else {
            &[]
        }
    }

    /// After a reordering: the mask follows the particles, the grid and list are rebuilt.
    pub(crate) fn permute(&mut self, order: &[usize]) {
        if self.asleep.len() == order.len() {
            self.asleep = order.iter().map(|&i| self.asleep[i]).collect();
        }
        self.grid = None;
        self.list_from = None;
    }

    /// Restores a checkpoint's mask (empty: not started).
    pub(crate) fn restore(&mut self, started: bool, asleep: Vec<bool>, cell: Real) {
        self.sleepers = asleep.iter().filter(|&&s| s).count();
        self.cell = cell;
        self.started = started;
        self.asleep = asleep;
        self.grid = None;
        self.list_from = None;
    }
}

/// Whether `i` is asleep, for a mask that may be empty.
#[inline]
pub(crate) fn asleep(mask: &[bool], i: usize) -> bool {
    mask.get(i).copied().unwrap_or(false)
}

impl<const D: usize> Simulation<D> {
    /// Particles asleep now.
    pub fn sleeping(&self) -> usize {
        self.sleep.sleepers
    }

    /// Whether each particle is asleep (empty while nobody sleeps).
    pub fn asleep(&self) -> &[bool] {
        self.sleep.mask()
    }

    fn quiet(&self, i: usize, rule: &Sleep) -> bool {
        let v = &self.particles.v[i];
        let s = &self.particles.s[i];
        let speed2: Real = v.iter().map(|c| c * c).sum();
        let dev2: Real = s.iter().flatten().map(|c| c * c).sum();
        let q = rule.quiet_stress;
        speed2 <= rule.quiet_speed * rule.quiet_speed && self.p[i].abs() <= q && dev2 <= q * q
    }

    /// Puts the quiet particles at rest to sleep at the first step, then wakes every sleeper
    /// near a hot particle. Pressures must be current.
    pub(super) fn wake(&mut self) {
        let Some(rule) = self.options.sleep else {
            return;
        };
        let n = self.particles.len();
        if !self.sleep.started {
            self.sleep.started = true;
            let asleep: Vec<bool> = (0..n)
                .map(|i| self.particles.v[i].iter().all(|&c| c == 0.0) && self.quiet(i, &rule))
                .collect();
            self.sleep.restore(true, asleep, 0.0);
        }
        if self.sleep.sleepers == 0 {
            return;
        }
        if self.sleep.grid.is_none() {
            let grid = self.wake_grid();
            self.sleep.cell = grid.cell;
            self.sleep.grid = Some(grid);
        }
        let mut grid = self.sleep.grid.take().expect("built above");
        grid.hot.fill(false);
        let stride = strides(&grid.dims);
        for i in 0..n {
            if self.sleep.asleep[i] || self.quiet(i, &rule) {
                continue;
            }
            let mut c = 0usize;
            let mut inside = true;
            for k in 0..D {
                let q = ((self.particles.x[i][k] - grid.lo[k]) / grid.cell).floor();
                // NaN or outside: a cell's width or more from every sleeper.
                if !(q >= 0.0 && q < grid.dims[k] as Real) {
                    inside = false;
                    break;
                }
                c += q as usize * stride[k];
            }
            if inside {
                grid.hot[c] = true;
            }
        }
        let mut woken = 0usize;
        let mut k = 0;
        while k < grid.occupied.len() {
            let c = grid.occupied[k] as usize;
            if grid
                .block
                .iter()
                .any(|&o| grid.hot[(c as isize + o) as usize])
            {
                for &m in &grid.members[grid.start[c] as usize..grid.start[c + 1] as usize] {
                    self.sleep.asleep[m as usize] = false;
                    woken += 1;
                }
                grid.occupied.swap_remove(k);
            } else {
                k += 1;
            }
        }
        self.sleep.grid = Some(grid);
        if woken > 0 {
            self.sleep.sleepers -= woken;
            self.sleep.list_from = None;
        }
    }

    /// The grid of the sleepers' (frozen) positions.
    fn wake_grid(&self) -> WakeGrid<D> {
        let p = &self.particles;
        let asleep = &self.sleep.asleep;
        let h_max = p.h.iter().copied().fold(0.0, Real::max);
        let chosen = self.sleep.cell > 0.0;
        let mut cell = if chosen {
            self.sleep.cell
        } else {
            WAKE_SUPPORTS * kernel::SUPPORT * h_max * (1.0 + super::DEFAULT_SKIN)
        };
        let (mut lo, mut hi) = ([Real::INFINITY; D], [Real::NEG_INFINITY; D]);
        for i in (0..p.len()).filter(|&i| asleep[i]) {
            for k in 0..D {
                lo[k] = lo[k].min(p.x[i][k]);
                hi[k] = hi[k].max(p.x[i][k]);
            }
        }
        // Cells aligned to the origin, with one cell of padding each side.
        let grid_for = |cell: Real| {
            let (mut l, mut d) = ([0.0; D], [0usize; D]);
            for k in 0..D {
                let first = (lo[k] / cell).floor() - 1.0;
                l[k] = first * cell;
                d[k] = ((hi[k] / cell).floor() - first) as usize + 2;
            }
            (l, d)
        };
        // Wider cells (a coarser, still safe wake) rather than a grid of many more cells than
        // particles.
        while !chosen && grid_for(cell).1.iter().product::<usize>() > 4 * p.len() + 1024 {
            cell *= 2.0;
        }
        let (lo, dims) = grid_for(cell);
        let stride = strides(&dims);
        let cells: usize = dims.iter().product();
        let of = |x: &[Real; D]| -> usize {
            (0..D)
                .map(|k| (((x[k] - lo[k]) / cell) as usize).clamp(1, dims[k] - 2) * stride[k])
                .sum()
        };
        let mut start = vec![0u32; cells + 1];
        for i in (0..p.len()).filter(|&i| asleep[i]) {
            start[of(&p.x[i]) + 1] += 1;
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut members = vec![0u32; start[cells] as usize];
        for i in (0..p.len()).filter(|&i| asleep[i]) {
            let c = of(&p.x[i]);
            members[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        let occupied = (0..cells as u32)
            .filter(|&c| start[c as usize + 1] > start[c as usize])
            .collect();
        let mut block = vec![0isize];
        for k in 0..D {
            block = block
                .iter()
                .flat_map(|&b| [-1isize, 0, 1].map(|d| b + d * stride[k] as isize))
                .collect();
        }
        WakeGrid {
            lo,
            cell,
            dims,
            start,
            members,
            occupied,
            hot: vec![false; cells],
            block,
        }
    }

    /// The list the pass runs on: every pair, or while anyone sleeps the pairs with at least
    /// one awake particle (refreshed when the list is rebuilt or a sleeper wakes).
    pub(super) fn refresh_awake_list(&mut self) {
        if self.sleep.sleepers == 0 || self.sleep.list_from == Some(self.list_builds) {
            return;
        }
        let n = self.particles.len();
        filter_pairs(
            &self.cells,
            &self.ghosts,
            n,
            &self.sleep.asleep,
            &mut self.sleep.list,
        );
        self.sleep.list_from = Some(self.list_builds);
    }
}

/// `out` = the pairs of `full` with at least one particle not `skip`ped (an image counts as
/// its particle), in parallel ([`CellList::filter_from`]; in 3-D the refresh runs at every
/// wake, as often as the list build).
pub(super) fn filter_pairs<const D: usize>(
    full: &CellList<D>,
    ghosts: &[u32],
    n: usize,
    skip: &[bool],
    out: &mut CellList<D>,
) {
    out.filter_from(full, |j: u32| {
        let j = j as usize;
        if j < n {
            skip[j]
        } else {
            skip[ghosts[j - n] as usize]
        }
    });
}

fn strides<const D: usize>(dims: &[usize; D]) -> [usize; D] {
    let mut s = [1usize; D];
    for k in 1..D {
        s[k] = s[k - 1] * dims[k - 1];
    }
    s
}
