//! Ballistic-limit curves and the fit of a Christiansen-type form through (velocity, diameter)
//! points, the machinery the SPH-fitted lattice curve will reuse.
//!
//! The form is the three-regime shape of the JSC Whipple equations at one obliquity:
//! `d = k_l (V / 1 km/s)^p_l` up to `V_L`, `d = k_h (V / 1 km/s)^p_h` from `V_H`, and the straight
//! line between the two end values in between. The NNO exponents are `p_l = -(2/3)(18/19)` and
//! `p_h = -2/3`. With the transitions fixed the fit is linear in (k_l, k_h): weighted least
//! squares on relative error (weights 1/d^2). Optionally the transitions are searched too.

use ricochet_units::{Real, M_S_PER_KM_S};

use crate::BleError;

/// Choices of the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Exponents of the ballistic and hypervelocity branches.
    pub low_exponent: Real,
    pub high_exponent: Real,
    /// Transition speeds (m/s), the starting point when `fit_transitions`.
    pub v_low: Real,
    pub v_high: Real,
    /// Also choose V_L in [1.5, 5] km/s and V_H in [V_L + 1, 11] km/s (grid of 0.05 km/s).
    pub fit_transitions: bool,
}

impl Default for FitOptions {
    /// NNO at normal incidence: exponents -12/19 and -2/3, transitions 3 and 7 km/s, fixed.
    fn default() -> Self {
        Self {
            low_exponent: -12.0 / 19.0,
            high_exponent: -2.0 / 3.0,
            v_low: 3.0 * M_S_PER_KM_S,
            v_high: 7.0 * M_S_PER_KM_S,
            fit_transitions: false,
        }
    }
}

/// A fitted Christiansen-type curve.
#[derive(Debug, Clone, PartialEq)]
pub struct ChristiansenFit {
    /// Diameters (m) of the two branches at 1 km/s.
    pub k_low: Real,
    pub k_high: Real,
    pub low_exponent: Real,
    pub high_exponent: Real,
    /// Transitions (m/s).
    pub v_low: Real,
    pub v_high: Real,
    /// Relative residuals (d_i - d_fit) / d_fit, in the order of the points.
    pub residuals: Vec<Real>,
    /// sqrt(sum r^2 / (n - parameters)); `None` when there are no spare points.
    pub relative_sd: Option<Real>,
}

fn basis(v: Real, o: &FitOptions, vl: Real, vh: Real) -> (Real, Real) {
    let r = |v: Real, p: Real| (v / M_S_PER_KM_S).powf(p);
    if v <= vl {
        (r(v, o.low_exponent), 0.0)
    } else if v >= vh {
        (0.0, r(v, o.high_exponent))
    } else {
        let f = (v - vl) / (vh - vl);
        (
            r(vl, o.low_exponent) * (1.0 - f),
            r(vh, o.high_exponent) * f,
        )
    }
}

impl ChristiansenFit {
    /// The fitted critical diameter (m) at `v` (m/s).
    pub fn diameter(&self, v: Real) -> Real {
        let o = FitOptions {
            low_exponent: self.low_exponent,
            high_exponent: self.high_exponent,
            v_low: self.v_low,
            v_high: self.v_high,
            fit_transitions: false,
        };
        let (a, b) = basis(v, &o, self.v_low, self.v_high);
        self.k_low * a + self.k_high * b
    }
}

/// Weighted least squares at fixed transitions: (k_l, k_h, sum of squared relative residuals).
fn solve(
    points: &[(Real, Real)],
    o: &FitOptions,
    vl: Real,
    vh: Real,
) -> Option<(Real, Real, Real)> {
    let (mut saa, mut sab, mut sbb, mut sad, mut sbd) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(v, d) in points {
        let (a, b) = basis(v, o, vl, vh);
        let w = 1.0 / (d * d);
        saa += w * a * a;
        sab += w * a * b;
        sbb += w * b * b;
        sad += w * a * d;
        sbd += w * b * d;
    }
    let det = saa * sbb - sab * sab;
    if !(det.is_finite() && det.abs() > 1e-12 * (saa * sbb).max(Real::MIN_POSITIVE)) {
        return None;
    }
    let kl = (sad * sbb - sbd * sab) / det;
    let kh = (saa * sbd - sab * sad) / det;
    let ss = points
        .iter()
        .map(|&(v, d)| {
            let (a, b) = basis(v, o, vl, vh);
            let f = kl * a + kh * b;
            ((d - f) / f).powi(2)
        })
        .sum();
    Some((kl, kh, ss))
}

/// Fits the Christiansen-type form through `points` (velocity m/s, diameter m).
pub fn fit_christiansen(
    points: &[(Real, Real)],
    o: &FitOptions,
) -> Result<ChristiansenFit, BleError> {
    for (i, &(v, d)) in points.iter().enumerate() {
        if !(v.is_finite() && v > 0.0 && d.is_finite() && d > 0.0) {
            return Err(crate::invalid(
                &format!("points[{i}]"),
                format!("({} km/s, {} mm)", v / 1e3, d * 1e3),
                "positive velocity and diameter",
            ));
        }
    }
    if !(o.v_low > 0.0 && o.v_high > o.v_low) {
        return Err(crate::invalid(
            "transitions_km_s",
            format!("({}, {})", o.v_low / 1e3, o.v_high / 1e3),
            "0 < V_L < V_H",
        ));
    }
    let params = if o.fit_transitions { 4 } else { 2 };
    if points.len() < params {
        return Err(crate::invalid(
            "points",
            points.len(),
            &format!("at least {params} points"),
        ));
    }
    let unconstrained = || {
        BleError::Data(
            "the points do not constrain both branches: give points below V_H and above V_L".into(),
        )
    };
    let (kl, kh, vl, vh) = if o.fit_transitions {
        let mut best: Option<(Real, Real, Real, Real, Real)> = None;
        for i in 0..=70 {
            let vl = (1.5 + 0.05 * i as Real) * M_S_PER_KM_S;
            let mut j = 0;
            loop {
                let vh = vl + (1.0 + 0.05 * j as Real) * M_S_PER_KM_S;
                if vh > 11.0 * M_S_PER_KM_S + 1e-9 {
                    break;
                }
                j += 1;
                if let Some((kl, kh, ss)) = solve(points, o, vl, vh) {
                    if kl > 0.0 && kh > 0.0 && best.is_none_or(|b| ss < b.4) {
                        best = Some((kl, kh, vl, vh, ss));
                    }
                }
            }
        }
        let b = best.ok_or_else(unconstrained)?;
        (b.0, b.1, b.2, b.3)
    } else {
        let (kl, kh, _) = solve(points, o, o.v_low, o.v_high).ok_or_else(unconstrained)?;
        (kl, kh, o.v_low, o.v_high)
    };
    let mut fit = ChristiansenFit {
        k_low: kl,
        k_high: kh,
        low_exponent: o.low_exponent,
        high_exponent: o.high_exponent,
        v_low: vl,
        v_high: vh,
        residuals: Vec::new(),
        relative_sd: None,
    };
    fit.residuals = points
        .iter()
        .map(|&(v, d)| (d - fit.diameter(v)) / fit.diameter(v))
        .collect();
    let dof = points.len() - params;
    if dof > 0 {
        let ss: Real = fit.residuals.iter().map(|r| r * r).sum();
        fit.relative_sd = Some((ss / dof as Real).sqrt());
    }
    Ok(fit)
}

/// A ballistic-limit curve at one obliquity: its points, an optional fit, and an uncertainty
/// band from the fit's residual scatter.
#[derive(Debug, Clone, PartialEq)]
pub struct BallisticLimitCurve {
    pub label: String,
    /// Obliquity (rad).
    pub obliquity: Real,
    /// (velocity m/s, critical diameter m), increasing velocity.
    pub points: Vec<(Real, Real)>,
    pub fit: Option<ChristiansenFit>,
}

impl BallisticLimitCurve {
    /// A curve from points (sorted by velocity here).
    pub fn new(label: impl Into<String>, obliquity: Real, mut points: Vec<(Real, Real)>) -> Self {
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self {
            label: label.into(),
            obliquity,
            points,
            fit: None,
        }
    }

    /// Fits the Christiansen-type form through the points and keeps it.
    pub fn with_fit(mut self, o: &FitOptions) -> Result<Self, BleError> {
        self.fit = Some(fit_christiansen(&self.points, o)?);
        Ok(self)
    }

    /// The band d_fit (1 -/+ z s) at `v`, s the fit's relative scatter; `None` without one.
    pub fn band(&self, v: Real, z: Real) -> Option<(Real, Real)> {
        let f = self.fit.as_ref()?;
        let s = f.relative_sd?;
        let d = f.diameter(v);
        Some(((d * (1.0 - z * s)).max(0.0), d * (1.0 + z * s)))
    }

    /// The critical diameter at `v` (m/s): the fit if there is one, else linear between points.
    pub fn diameter(&self, v: Real) -> Option<Real> {
        if let Some(f) = &self.fit {
            return Some(f.diameter(v));
        }
        let p = &self.points;
        let i = p.iter().position(|q| q.0 >= v)?;
        if i == 0 {
            return (p[0].0 == v).then_some(p[0].1);
        }
        let (a, b) = (p[i - 1], p[i]);
        Some(a.1 + (b.1 - a.1) * (v - a.0) / (b.0 - a.0))
    }
}
