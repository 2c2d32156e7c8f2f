//! The lattice optimiser: the inclinations of a lattice's inclined plate groups chosen by what
//! the ray trace counts, not by the analytic chain's straight flight.
//!
//! The analytic optimiser (`ricochet design`) sees one straight path and only the rear wall,
//! so it drives the paper's chain to its lower bounds (5, 20, 30 deg). Here each candidate is
//! the lattice itself with its groups turned (`ricochet_lattice::edit`, joints kept), traced
//! over incidence and impact offset across the cell with every ricochet followed. The cost is
//! the worst rear-wall normal-energy fraction over that map (the design check's trace
//! criterion) plus its mean (how much of the map is exposed, so that two candidates with the
//! same worst case, often the cell edge, are told apart). An edit that breaks a joint or an
//! overlap rule costs infinity. The search is the design crate's bounded compass search.

use std::collections::BTreeMap;

use ricochet_lattice::edit::{groups, with_inclinations};
use ricochet_lattice::LatticeFile;
use ricochet_units::Real;
use serde::{Deserialize, Serialize};

use crate::error::{message, Result};
use crate::trace::{run_sweep, Physics, SweepStudy, TraceLimits};

/// What to optimise and over what.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LatticeOptimiseStudy {
    pub lattice_name: String,
    pub lattice: LatticeFile,
    pub physics: Physics,
    /// Free groups (`p1`, as `ricochet_lattice::edit::groups` names them) and their
    /// inclination bounds (deg); the other plates stay.
    pub bounds_deg: BTreeMap<String, [Real; 2]>,
    /// Keep the free inclinations non-decreasing in file order (the paper's gradient).
    pub monotone: bool,
    pub angles_deg: Vec<Real>,
    pub offsets_mm: Vec<Real>,
    pub max_evaluations: usize,
}

impl LatticeOptimiseStudy {
    /// Incidence 0-75 deg by 5 and offsets about 1 mm apart across the cell: the trace stage's map,
    /// coarser (about 1200 traces a candidate).
    pub fn new(
        lattice_name: &str,
        lattice: &LatticeFile,
        physics: &Physics,
        bounds_deg: BTreeMap<String, [Real; 2]>,
    ) -> Self {
        // About 1 mm apart, the cell edges included (where the worst case often is).
        let half = lattice.cell_width_mm / 2.0;
        let n = half.ceil().max(1.0) as i64;
        Self {
            lattice_name: lattice_name.into(),
            lattice: lattice.clone(),
            physics: physics.clone(),
            bounds_deg,
            monotone: true,
            angles_deg: (0..=15).map(|k| 5.0 * k as Real).collect(),
            offsets_mm: (-n..=n).map(|k| k as Real * half / n as Real).collect(),
            max_evaluations: 400,
        }
    }
}

/// The cost's parts for one lattice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TraceCost {
    /// Worst rear-wall normal-energy fraction over the map.
    pub worst: Real,
    /// Its mean over the map.
    pub mean: Real,
}

impl TraceCost {
    pub fn value(&self) -> Real {
        self.worst + self.mean
    }
}

/// One group's inclination before and after.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupChange {
    pub group: String,
    pub before_deg: Real,
    pub after_deg: Real,
    pub bounds_deg: [Real; 2],
}

/// The optimiser's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LatticeOptimised {
    pub lattice: LatticeFile,
    pub before: TraceCost,
    pub after: TraceCost,
    pub groups: Vec<GroupChange>,
    pub evaluations: usize,
    /// Candidates refused (a joint or overlap rule broken).
    pub refused: usize,
    /// (evaluations so far, best cost so far) at each improvement.
    pub history: Vec<(usize, Real)>,
    pub wall_time_s: Real,
}

/// The trace cost of one lattice, or `None` when the lattice does not load.
pub fn trace_cost(s: &LatticeOptimiseStudy, lattice: &LatticeFile) -> Result<Option<TraceCost>> {
    let sweep = SweepStudy {
        lattice_name: s.lattice_name.clone(),
        lattice: lattice.clone(),
        angles_deg: s.angles_deg.clone(),
        offsets_mm: s.offsets_mm.clone(),
        offsets_y_mm: vec![0.0],
        azimuth_deg: 0.0,
        physics: s.physics.clone(),
        limits: TraceLimits::default(),
    };
    // A candidate the lattice rules refuse (overlap, fused plates) is infeasible, not an error.
    let lib = s.physics.library()?;
    if ricochet_lattice::Lattice::from_file(lattice, &lib).is_err() {
        return Ok(None);
    }
    let o = run_sweep(&sweep, None, None)?;
    let all: Vec<Real> = o
        .report
        .normal_energy_fraction
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    if all.is_empty() {
        return Err(message("the optimiser's trace map is empty"));
    }
    Ok(Some(TraceCost {
        worst: o.report.worst.normal_energy_fraction,
        mean: all.iter().sum::<Real>() / all.len() as Real,
    }))
}

/// Optimises the free groups' inclinations (docs/design-check.md, "the candidate").
pub fn optimise(s: &LatticeOptimiseStudy) -> Result<LatticeOptimised> {
    let t0 = std::time::Instant::now();
    let gs = groups(&s.lattice);
    let mut free = Vec::new();
    for (name, b) in &s.bounds_deg {
        let g = gs.iter().find(|g| &g.name == name).ok_or_else(|| {
            message(format!(
                "optimiser bounds: `{name}` is not an inclined plate group of the lattice (groups: {})",
                gs.iter().map(|g| g.name.as_str()).collect::<Vec<_>>().join(", ")
            ))
        })?;
        if !(b[0].is_finite() && b[1].is_finite() && 0.0 < b[0] && b[0] <= b[1] && b[1] < 90.0) {
            return Err(message(format!(
                "optimiser bounds of `{name}`: [{}, {}] deg; allowed 0 < lower <= upper < 90 deg",
                b[0], b[1]
            )));
        }
        free.push((g.name.clone(), g.inclination_deg, *b));
    }
    // File order, so that `monotone` runs down the lattice.
    free.sort_by_key(|f| gs.iter().position(|g| g.name == f.0));
    let before = trace_cost(s, &s.lattice)?
        .ok_or_else(|| message("the lattice to optimise does not load"))?;
    let bounds: Vec<(Real, Real)> = free.iter().map(|f| (f.2[0], f.2[1])).collect();
    let edit = |x: &[Real]| -> Vec<(String, Real)> {
        free.iter().zip(x).map(|(f, &v)| (f.0.clone(), v)).collect()
    };
    let mut refused = 0usize;
    let mut cost = |x: &[Real]| -> Result<Real> {
        let mut penalty = 0.0;
        if s.monotone {
            for w in x.windows(2) {
                penalty += (w[0] - w[1]).max(0.0).to_radians();
            }
        }
        let Ok(l) = with_inclinations(&s.lattice, &edit(x)) else {
            refused += 1;
            return Ok(Real::INFINITY);
        };
        Ok(match trace_cost(s, &l)? {
            Some(c) => c.value() + penalty,
            None => {
                refused += 1;
                Real::INFINITY
            }
        })
    };
    let x0: Vec<Real> = free.iter().map(|f| f.1.clamp(f.2[0], f.2[1])).collect();
    let mut starts = vec![x0];
    for f in [0.25, 0.5, 0.75] {
        starts.push(bounds.iter().map(|&(lo, hi)| lo + f * (hi - lo)).collect());
    }
    let found =
        ricochet_design::pattern_search(&starts, &bounds, s.max_evaluations, 0.25, &mut cost)?;
    // The original stays when nothing beat it.
    let (lattice, after) = if found.cost < before.value() {
        let l = with_inclinations(&s.lattice, &edit(&found.x))?;
        let c = trace_cost(s, &l)?.ok_or_else(|| message("the optimum does not load"))?;
        (l, c)
    } else {
        (s.lattice.clone(), before)
    };
    let after_groups = groups(&lattice);
    Ok(LatticeOptimised {
        groups: free
            .iter()
            .map(|f| GroupChange {
                group: f.0.clone(),
                before_deg: f.1,
                after_deg: after_groups
                    .iter()
                    .find(|g| g.name == f.0)
                    .map_or(f.1, |g| g.inclination_deg),
                bounds_deg: f.2,
            })
            .collect(),
        lattice: LatticeFile {
            name: format!("{}-optimised", s.lattice.name),
            ..lattice
        },
        before,
        after,
        evaluations: found.evaluations,
        refused,
        history: found.history,
        wall_time_s: t0.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> LatticeOptimiseStudy {
        let l = crate::inputs::lattice_file("zheng2025").unwrap();
        let bounds = [
            ("p1", [5.0, 45.0]),
            ("p2", [20.0, 70.0]),
            ("p3", [30.0, 80.0]),
        ]
        .into_iter()
        .map(|(n, b)| (n.to_string(), b))
        .collect();
        LatticeOptimiseStudy::new("zheng2025", &l, &Physics::default(), bounds)
    }

    /// The optimum is no worse than the paper lattice by its own cost, stays in its bounds,
    /// loads, and its reported cost is the one its file gives.
    #[test]
    fn the_paper_lattice_is_improved_or_kept() {
        let mut s = paper();
        s.max_evaluations = 40;
        let o = optimise(&s).unwrap();
        eprintln!(
            "before {:?} after {:?} groups {:?} evals {} refused {} in {:.2} s",
            o.before, o.after, o.groups, o.evaluations, o.refused, o.wall_time_s
        );
        assert!(o.after.value() <= o.before.value() + 1e-12, "{o:?}");
        for g in &o.groups {
            assert!(g.after_deg >= g.bounds_deg[0] - 1e-6 && g.after_deg <= g.bounds_deg[1] + 1e-6);
        }
        let again = trace_cost(&s, &o.lattice).unwrap().unwrap();
        assert_eq!(again, o.after);
        // The budget is checked between polls: each of the four starts may finish its poll.
        assert!(
            o.evaluations >= 10 && o.evaluations <= 40 + 4 * 6 + 1,
            "{}",
            o.evaluations
        );
    }

    #[test]
    fn bad_bounds_are_named() {
        let mut s = paper();
        s.bounds_deg.insert("p7".into(), [10.0, 20.0]);
        let e = optimise(&s).unwrap_err().to_string();
        assert!(e.contains("p7") && e.contains("p1, p2"), "{e}");
        let mut s = paper();
        s.bounds_deg.insert("p1".into(), [30.0, 10.0]);
        let e = optimise(&s).unwrap_err().to_string();
        assert!(e.contains("p1") && e.contains("lower <= upper"), "{e}");
    }
}
