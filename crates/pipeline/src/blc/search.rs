//! The bracket search of one ballistic-limit point: the next projectile diameter to run from
//! the verdicts so far. A pure function of the set of (diameter, failed) results, not of their
//! order or of which worker ran them, so a resumed or distributed sweep runs the same
//! diameters as an uninterrupted one on one machine.

use ricochet_units::Real;
use serde::{Deserialize, Serialize};

/// The search's limits (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Half the final bracket's width at most: the critical diameter is its midpoint to within
    /// this.
    pub tolerance_mm: Real,
    pub min_mm: Real,
    pub max_mm: Real,
    pub max_runs: usize,
}

/// Where a point's search stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Next {
    Run(Real),
    Done(Status),
}

/// How a point's search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// A pass and a fail at most two tolerances apart.
    Bracketed,
    /// The shield stops the largest diameter allowed.
    AboveRange,
    /// The shield fails at the smallest diameter allowed.
    BelowRange,
    /// The run budget of the point was spent before the bracket closed.
    MaxRuns,
    /// A run of the point failed (NaN, a bad state): no verdict.
    Error,
}

/// The largest pass below the smallest fail, and that fail (mm), and whether a pass lies above
/// the smallest fail (the verdict is not monotone in the diameter there).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bracket {
    pub pass_mm: Option<Real>,
    pub fail_mm: Option<Real>,
    pub non_monotone: bool,
}

/// Rounds a diameter to the 1 um grid the runs are named on.
pub fn on_grid(d_mm: Real) -> Real {
    (d_mm * 1e3).round() / 1e3
}

pub fn bracket(results: &[(Real, bool)]) -> Bracket {
    let fail = results
        .iter()
        .filter(|r| r.1)
        .map(|r| r.0)
        .fold(None, |m: Option<Real>, d| Some(m.map_or(d, |m| m.min(d))));
    let pass = results
        .iter()
        .filter(|r| !r.1 && fail.is_none_or(|f| r.0 < f))
        .map(|r| r.0)
        .fold(None, |m: Option<Real>, d| Some(m.map_or(d, |m| m.max(d))));
    let non_monotone = results
        .iter()
        .any(|r| !r.1 && fail.is_some_and(|f| r.0 > f));
    Bracket {
        pass_mm: pass,
        fail_mm: fail,
        non_monotone,
    }
}

/// The next diameter of a point from its `results` (diameter mm, failed), starting at `guess`
/// and widening by `step` (a fraction: 0.3 is 30 %), doubled after each run on the same side.
pub fn next(results: &[(Real, bool)], guess: Real, step: Real, l: &Limits) -> Next {
    if results.is_empty() {
        return Next::Run(on_grid(guess.clamp(l.min_mm, l.max_mm)));
    }
    let b = bracket(results);
    let ran = |d: Real| results.iter().any(|r| (r.0 - d).abs() < 5e-4);
    let widen = step * (2.0 as Real).powi(results.len() as i32 - 1);
    let n = match (b.pass_mm, b.fail_mm) {
        (Some(p), Some(f)) => {
            if f - p <= 2.0 * l.tolerance_mm {
                return Next::Done(Status::Bracketed);
            }
            on_grid(0.5 * (p + f))
        }
        (Some(p), None) => {
            if p >= l.max_mm - 5e-4 {
                return Next::Done(Status::AboveRange);
            }
            on_grid((p * (1.0 + widen)).min(l.max_mm))
        }
        (None, Some(f)) => {
            if f <= l.min_mm + 5e-4 {
                return Next::Done(Status::BelowRange);
            }
            on_grid((f / (1.0 + widen)).max(l.min_mm))
        }
        (None, None) => unreachable!("results is not empty"),
    };
    if results.len() >= l.max_runs {
        return Next::Done(Status::MaxRuns);
    }
    // The 1 um grid is finer than any tolerance allowed, so a repeat means the bracket closed.
    if ran(n) {
        return Next::Done(Status::Bracketed);
    }
    Next::Run(n)
}

/// The search replayed from its start through the verdicts `known` (by diameter): the path of
/// (diameter, failed) it took and where it stands. Runs made ahead of the search (on the
/// branch it did not take) are in `known` but not on the path, so they do not change it: the
/// same study gives the same path whatever ran ahead.
pub fn replay(
    known: &dyn Fn(Real) -> Option<bool>,
    guess: Real,
    step: Real,
    l: &Limits,
) -> (Vec<(Real, bool)>, Next) {
    let mut path = Vec::new();
    loop {
        match next(&path, guess, step, l) {
            Next::Run(d) => match known(d) {
                Some(f) => path.push((d, f)),
                None => return (path, Next::Run(d)),
            },
            done => return (path, done),
        }
    }
}

/// One point's search as the report takes it.
pub struct PointResult {
    pub velocity_km_s: Real,
    pub angle_deg: Real,
    pub status: Status,
    /// (diameter mm, failed) in the search's order.
    pub path: Vec<(Real, bool)>,
    /// Every verdict recorded for the point, runs ahead included, in the order they finished.
    pub verdicts: Vec<(Real, String)>,
    pub errors: Vec<String>,
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: Limits = Limits {
        tolerance_mm: 0.05,
        min_mm: 0.2,
        max_mm: 20.0,
        max_runs: 20,
    };

    /// Searches a threshold verdict (fail at d > limit) from `guess`: the bracket holds the
    /// limit, is at most two tolerances wide, and the run count is what bisection needs.
    fn search(limit: Real, guess: Real, step: Real) -> (Vec<(Real, bool)>, Status) {
        let mut r = Vec::new();
        loop {
            match next(&r, guess, step, &L) {
                Next::Run(d) => r.push((d, d > limit)),
                Next::Done(s) => return (r, s),
            }
        }
    }

    #[test]
    fn brackets_a_threshold_from_either_side() {
        for (limit, guess) in [(3.0, 6.0), (3.0, 1.0), (3.0, 3.1), (0.7, 9.0), (12.3, 2.0)] {
            let (r, s) = search(limit, guess, 0.3);
            assert_eq!(s, Status::Bracketed, "{limit} from {guess}: {r:?}");
            let b = bracket(&r);
            let (p, f) = (b.pass_mm.unwrap(), b.fail_mm.unwrap());
            assert!(p <= limit && limit < f && f - p <= 2.0 * L.tolerance_mm + 1e-9);
            assert!(!b.non_monotone);
            // Widening by 30, 60, 120 % ... then halving a bracket of up to 2x: 12 runs from a
            // start six times off.
            assert!(r.len() <= 12, "{limit} from {guess}: {} runs", r.len());
        }
    }

    #[test]
    fn order_of_results_does_not_matter() {
        let (mut r, _) = search(4.2, 2.0, 0.3);
        let last = r.pop().unwrap();
        let a = next(&r, 2.0, 0.3, &L);
        r.reverse();
        assert_eq!(a, next(&r, 2.0, 0.3, &L));
        r.push(last);
        assert_eq!(next(&r, 2.0, 0.3, &L), Next::Done(Status::Bracketed));
    }

    #[test]
    fn out_of_range_and_budget_end_the_search() {
        assert_eq!(search(50.0, 5.0, 0.3).1, Status::AboveRange);
        assert_eq!(search(0.1, 5.0, 0.3).1, Status::BelowRange);
        let tight = Limits { max_runs: 3, ..L };
        let r = [(5.0, true), (3.8, true), (2.0, false)];
        assert_eq!(next(&r, 5.0, 0.3, &tight), Next::Done(Status::MaxRuns));
    }

    /// Runs made ahead on the branch not taken leave the path as it was.
    #[test]
    fn runs_ahead_do_not_change_the_path() {
        let limit = 2.7;
        let (path, s) = search(limit, 5.0, 0.3);
        let mut known: Vec<(Real, bool)> = path.clone();
        for &(d, f) in &path {
            // The other branch after each run.
            let mut p: Vec<(Real, bool)> = path.iter().copied().take_while(|x| x.0 != d).collect();
            p.push((d, !f));
            if let Next::Run(x) = next(&p, 5.0, 0.3, &L) {
                known.push((x, x > limit));
            }
        }
        let look = |d: Real| known.iter().find(|k| (k.0 - d).abs() < 5e-4).map(|k| k.1);
        assert_eq!(replay(&look, 5.0, 0.3, &L), (path, Next::Done(s)));
    }

    #[test]
    fn a_pass_above_a_fail_is_flagged() {
        let b = bracket(&[(3.0, false), (3.5, true), (4.0, false), (5.0, true)]);
        assert_eq!((b.pass_mm, b.fail_mm), (Some(3.0), Some(3.5)));
        assert!(b.non_monotone);
    }
}
