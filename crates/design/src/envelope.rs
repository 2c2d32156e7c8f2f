//! The incidence envelope of a chain and the minimax optimiser of its inclinations.

use ricochet_units::Real;

use crate::{trace, Chain, DesignError, Model, Path};

/// Both mirror images of one incidence angle.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeRow {
    /// |incidence| (rad).
    pub incidence: Real,
    /// The path coming in from the +x side (incidence +theta).
    pub plus: Path,
    /// The path coming in from the -x side (incidence -theta), the mirror cell's view.
    pub minus: Path,
}

impl EnvelopeRow {
    /// The larger rear-wall normal energy fraction of the two mirror paths.
    pub fn worst(&self) -> Real {
        self.plus
            .rear_wall
            .total()
            .max(self.minus.rear_wall.total())
    }
}

/// Rear-wall normal energy over an incidence range.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    pub rows: Vec<EnvelopeRow>,
}

impl Envelope {
    /// (incidence rad, value) of the worst row.
    pub fn worst(&self) -> (Real, Real) {
        self.rows.iter().map(|r| (r.incidence, r.worst())).fold(
            (0.0, Real::NEG_INFINITY),
            |a, b| if b.1 > a.1 { b } else { a },
        )
    }
}

/// Traces the chain at each |incidence| in `incidences` (rad, in [0, 90) deg), from both sides:
/// a lattice cell is mirror-symmetric, so a chain leaning one way is met from either side.
pub fn envelope(
    chain: &Chain,
    model: Model<'_>,
    incidences: &[Real],
) -> Result<Envelope, DesignError> {
    let rows = incidences
        .iter()
        .map(|&a| {
            Ok(EnvelopeRow {
                incidence: a.abs(),
                plus: trace(chain, model, a.abs())?,
                minus: trace(chain, model, -a.abs())?,
            })
        })
        .collect::<Result<_, DesignError>>()?;
    Ok(Envelope { rows })
}

/// What the optimiser may change and how hard it may try.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimiseOptions {
    /// (plate index, lower bound rad, upper bound rad) of each free inclination.
    pub free: Vec<(usize, Real, Real)>,
    /// Incidences (rad) the worst case is taken over.
    pub incidences: Vec<Real>,
    /// Keep the free inclinations non-decreasing down the chain (the paper's gradient design).
    pub monotone: bool,
    /// Evaluation budget.
    pub max_evaluations: usize,
    /// Stop when the pattern step falls below this (rad).
    pub tolerance: Real,
}

/// The optimiser's result, with its convergence history.
#[derive(Debug, Clone, PartialEq)]
pub struct Optimised {
    pub chain: Chain,
    /// Worst-case rear-wall normal energy fraction before and after.
    pub worst_before: Real,
    pub worst_after: Real,
    pub evaluations: usize,
    /// (evaluations so far, best worst-case so far) at each improvement.
    pub history: Vec<(usize, Real)>,
}

fn worst_case(
    chain: &Chain,
    model: Model<'_>,
    opts: &OptimiseOptions,
) -> Result<Real, DesignError> {
    // The same mirror-sided worst case the envelope reports; 0 for an empty incidence set.
    Ok(envelope(chain, model, &opts.incidences)?.worst().1.max(0.0))
}

/// A pattern search's result: the best point, its cost, evaluations spent, and (evaluations
/// so far, best cost so far) at each improvement.
#[derive(Debug, Clone, PartialEq)]
pub struct Found {
    pub x: Vec<Real>,
    pub cost: Real,
    pub evaluations: usize,
    pub history: Vec<(usize, Real)>,
}

/// Bounded compass (pattern) search: from each start in turn (the budget shared equally), poll
/// each coordinate by +- its step (a quarter of its range at first), take the first
/// improvement, halve the steps when none improves; stop at `tolerance` or the budget.
/// Derivative-free, so a cost with kinks (a worst case over incidences) or refusals (an
/// infeasible point costs infinity) is fine.
pub fn pattern_search<E>(
    starts: &[Vec<Real>],
    bounds: &[(Real, Real)],
    max_evaluations: usize,
    tolerance: Real,
    cost: &mut dyn FnMut(&[Real]) -> Result<Real, E>,
) -> Result<Found, E> {
    let mut evals = 0usize;
    let mut eval = |x: &[Real], evals: &mut usize| {
        *evals += 1;
        cost(x)
    };
    let Some(first) = starts.first() else {
        return Ok(Found {
            x: Vec::new(),
            cost: Real::INFINITY,
            evaluations: 0,
            history: Vec::new(),
        });
    };
    let mut best_x = first.clone();
    let mut best = eval(&best_x, &mut evals)?;
    let mut history = vec![(evals, best)];
    let per_start = (max_evaluations / starts.len()).max(1);
    for start in starts {
        let mut x = start.clone();
        let mut fx = eval(&x, &mut evals)?;
        let budget = evals + per_start;
        let mut step: Vec<Real> = bounds.iter().map(|&(lo, hi)| 0.25 * (hi - lo)).collect();
        while evals < budget && step.iter().any(|&s| s > tolerance) {
            let mut improved = false;
            for k in 0..x.len() {
                for sgn in [1.0, -1.0] {
                    let (lo, hi) = bounds[k];
                    let mut y = x.clone();
                    y[k] = (x[k] + sgn * step[k]).clamp(lo, hi);
                    if y[k] == x[k] {
                        continue;
                    }
                    let fy = eval(&y, &mut evals)?;
                    if fy < fx {
                        x = y;
                        fx = fy;
                        improved = true;
                        break;
                    }
                }
            }
            if !improved {
                step.iter_mut().for_each(|s| *s *= 0.5);
            }
            if fx < best {
                best = fx;
                best_x = x.clone();
                history.push((evals, best));
            }
        }
    }
    Ok(Found {
        x: best_x,
        cost: best,
        evaluations: evals,
        history,
    })
}

/// Minimises the worst-case rear-wall normal energy fraction over the incidence set by a bounded
/// compass (pattern) search from the current inclinations and from three spread starts.
///
/// The objective is a maximum over incidences, so it has kinks where the worst incidence
/// changes; a derivative-free pattern search is robust to that. The constraint of a monotone
/// chain is a penalty (the worst case plus the violation in rad), so infeasible polls lose.
pub fn optimise(
    chain: &Chain,
    model: Model<'_>,
    opts: &OptimiseOptions,
) -> Result<Optimised, DesignError> {
    for &(i, lo, hi) in &opts.free {
        if i >= chain.plates.len() {
            return Err(crate::invalid(
                "free plate index",
                i,
                "a plate of the chain",
            ));
        }
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            // In the request's terms: its field, in degrees.
            let d = |r: Real| ricochet_units::tidy(r.to_degrees());
            return Err(crate::invalid(
                format!("optimise.bounds_deg.{}", chain.plates[i].name),
                format!("[{}, {}] deg", d(lo), d(hi)),
                "finite, lower <= upper",
            ));
        }
    }
    let set = |c: &mut Chain, x: &[Real]| {
        for (k, &(i, _, _)) in opts.free.iter().enumerate() {
            c.plates[i].inclination = x[k];
        }
    };
    let mut evals = 0usize;
    let mut work = chain.clone();
    let mut cost = |x: &[Real], evals: &mut usize| -> Result<Real, DesignError> {
        *evals += 1;
        set(&mut work, x);
        let mut penalty = 0.0;
        if opts.monotone {
            for w in x.windows(2) {
                penalty += (w[0] - w[1]).max(0.0);
            }
        }
        Ok(worst_case(&work, model, opts)? + penalty)
    };
    let x0: Vec<Real> = opts
        .free
        .iter()
        .map(|&(i, lo, hi)| chain.plates[i].inclination.clamp(lo, hi))
        .collect();
    let worst_before = worst_case(chain, model, opts)?;
    let mut starts = vec![x0];
    for f in [0.25, 0.5, 0.75] {
        starts.push(
            opts.free
                .iter()
                .map(|&(_, lo, hi)| lo + f * (hi - lo))
                .collect(),
        );
    }
    let bounds: Vec<(Real, Real)> = opts.free.iter().map(|&(_, lo, hi)| (lo, hi)).collect();
    let found = pattern_search(
        &starts,
        &bounds,
        opts.max_evaluations,
        opts.tolerance,
        &mut |x: &[Real]| cost(x, &mut evals),
    )?;
    let (best_x, history) = (found.x, found.history);
    let mut out = chain.clone();
    set(&mut out, &best_x);
    let worst_after = worst_case(&out, model, opts)?;
    Ok(Optimised {
        chain: out,
        worst_before,
        worst_after,
        evaluations: evals,
        history,
    })
}
