//! The Verlet skin of the pair list: how much wider than the support the list is built.
//!
//! A list built with skin s (a fraction of the support) holds every interacting pair until two
//! particles have closed in by s supports, so it serves several evaluations. A wider skin means
//! fewer builds but more listed pairs, which the pass gathers and rejects. The best skin
//! depends on the scene: the rubber rings move slowly and rebuild every 17 evaluations at
//! s = 0.1; a lattice check's debris forces a build every one or two.
//!
//! `Skin::Auto` (the default) chooses the skin at each build from how the last list lasted.
//! Per evaluation a list costs about
//!
//!   f(s) = P (1 + s)^D + B n / N(s),
//!
//! in units of one listed pair's gather in the pass: P pairs in support (the last list's pairs
//! the pass ran on over (1 + s_last)^D), n particles, B the cost of a build per particle in
//! the same units (measured, [`BUILD_COST`]), and N(s) = s L / u the evaluations a list
//! lasts when pairs close in by u an evaluation (L the support). u comes from the list
//! that just expired: it served `served` evaluations while the particles closed in by `moved`.
//! The choice depends only on the run's own state (the counts and positions a checkpoint
//! holds), never on a clock, so a run is deterministic and a restart continues it to the bit.

use ricochet_units::Real;

use crate::SphError;

/// The skin of a run's first list under `Skin::Auto`: the fixed value the solver was verified
/// with before the skin was chosen per run.
pub const DEFAULT_SKIN: Real = 0.1;

/// The range `Skin::Auto` chooses from. Below 0.05 a list of a quiet scene rebuilds too often
/// for any gain; at 0.4 a 3-D list already holds 2.7x the pairs in support (memory).
pub const AUTO_RANGE: (Real, Real) = (0.05, 0.4);

/// The cost of a list build per particle, in gathers of a listed pair that the pass rejects.
/// Measured with the stage clocks at two skins each (docs/sph.md, "Verlet skin"): 22 on the
/// rubber rings, 46 on the 2-D and 46 on the 3-D paper lattice (their builds also refilter
/// the sleepers' list). The chosen skin moves as about the square root of this (s^2 (1 + s)^(D-1)
/// is proportional to it at the minimum), so one value serves.
const BUILD_COST: Real = 40.0;

/// The band along the r-z axis and the symmetry planes, in supports, where the axis factor G
/// is summed (1/r beyond) and block steps keep the smallest substep: two lists of the first
/// skin, the band both were verified with, fixed so that the skin changes neither.
pub(super) const MIRROR_BAND_SUPPORTS: Real = 2.0 * (1.0 + DEFAULT_SKIN);

/// How wide the pair list is built beyond the support.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Skin {
    /// Chosen at every build from how the last list lasted (the module's note).
    #[default]
    Auto,
    /// This fraction of the support, in (0, 1].
    Fixed(Real),
}

impl Skin {
    pub(super) fn validate(&self) -> Result<(), SphError> {
        match *self {
            Skin::Fixed(s) if !(s > 0.0 && s <= 1.0) => {
                Err(crate::input("options.skin", s, "(0, 1] of the support"))
            }
            _ => Ok(()),
        }
    }

    /// The skin of a run's first list.
    pub(super) fn first(&self) -> Real {
        match *self {
            Skin::Auto => DEFAULT_SKIN,
            Skin::Fixed(s) => s,
        }
    }
}

/// What the list that just expired tells about the scene.
#[derive(Debug, Clone, Copy)]
pub(super) struct Expired {
    /// Its skin (fraction of the support).
    pub skin: Real,
    /// The evaluations it served.
    pub served: u64,
    /// How far the particles closed in over them (m): the expiry test's displacement.
    pub moved: Real,
    /// The support (m).
    pub support: Real,
    /// The pairs the pass ran on, and the particles the build sorted.
    pub pairs: usize,
    pub particles: usize,
}

/// The skin for the next list: `rule`'s fixed value, or the minimum of the cost model.
pub(super) fn next<const D: usize>(rule: Skin, last: &Expired) -> Real {
    let Skin::Auto = rule else {
        return rule.first();
    };
    let e = last;
    if !(e.moved > 0.0 && e.moved.is_finite() && e.served > 0 && e.support > 0.0) {
        return e.skin;
    }
    let in_support = e.pairs as Real / (1.0 + e.skin).powi(D as i32);
    // Evaluations per unit of skin: N(s) = kappa s.
    let kappa = e.served as Real * e.support / e.moved;
    let build = BUILD_COST * e.particles as Real;
    let cost = |s: Real| in_support * (1.0 + s).powi(D as i32) + build / (kappa * s).max(1.0);
    // A grid of 1/100 steps: the minimum is flat, and a grid is exact to reproduce.
    let (lo, hi) = AUTO_RANGE;
    let (first, last) = ((lo * 100.0).round() as u32, (hi * 100.0).round() as u32);
    (first..=last)
        .map(|k| k as Real / 100.0)
        .fold((hi, Real::INFINITY), |(bs, bc), s| {
            let c = cost(s);
            if c < bc {
                (s, c)
            } else {
                (bs, bc)
            }
        })
        .0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn expired(served: u64, moved: Real) -> Expired {
        Expired {
            skin: 0.1,
            served,
            moved,
            support: 1e-3,
            pairs: 100_000,
            particles: 10_000,
        }
    }

    #[test]
    fn fast_scenes_get_a_wider_skin_and_slow_ones_a_thinner() {
        // Debris: the list lasted one evaluation.
        let fast = next::<2>(Skin::Auto, &expired(1, 0.5e-4));
        // Rings: 17 evaluations.
        let slow = next::<2>(Skin::Auto, &expired(17, 0.5e-4));
        assert!(fast > DEFAULT_SKIN, "{fast}");
        assert!(slow < fast, "{slow} {fast}");
        for s in [fast, slow] {
            assert!((AUTO_RANGE.0..=AUTO_RANGE.1).contains(&s), "{s}");
        }
        // 3-D lists more pairs per unit of skin: a thinner skin for the same motion.
        assert!(next::<3>(Skin::Auto, &expired(1, 0.5e-4)) <= fast);
    }

    #[test]
    fn a_fixed_skin_stays_and_bad_input_keeps_the_last() {
        assert_eq!(next::<3>(Skin::Fixed(0.25), &expired(1, 1e-4)), 0.25);
        assert_eq!(next::<2>(Skin::Auto, &expired(0, 1e-4)), 0.1);
        assert_eq!(next::<2>(Skin::Auto, &expired(3, Real::NAN)), 0.1);
        assert!(Skin::Fixed(0.0).validate().is_err());
        assert!(Skin::Fixed(1.5).validate().is_err());
        assert!(Skin::Fixed(0.3).validate().is_ok());
    }
}
