//! The Schonberg oblique-impact debris-cloud trajectory-angle equations, their regimes and guards.
//!
//! Eq. (1) and (2) of Zheng et al. (after Schonberg & Taylor 1989):
//! `gamma1/theta = k (V/C)^a cos^b(theta) (t_s/d)^c` for the transmitted (in-line) cloud, measured
//! from the plate normal, and the same form for the ricochet cloud angle `alpha_c`, measured from
//! the plate surface on the forward side. The coefficients are data ([`CoefficientSet`]).
//!
//! The printed forms misbehave (evaluated in docs/trajectory-equations.md), so every result is guarded: `gamma1` is
//! clamped to at most `theta`, `alpha_c` to at most the specular angle `90 deg - theta`, and the
//! result carries [`Warnings`] when it was clamped or an input lies outside the data range.
//! The power laws are evaluated in logarithms, so no finite valid input can produce NaN or inf.

mod coefficients;
mod split;

pub use coefficients::{coefficient_set, coefficient_sets, CoefficientSet, DataRange, PowerLaw};
pub use split::{DebrisSplit, PiecewiseSplit, Split};

use ricochet_units::{to_deg, to_km_s, RangeError, Real};
use std::f64::consts::FRAC_PI_2;

/// Below this incidence (deg) ricochet is negligible (Zheng et al., section 2).
pub const RICOCHET_ONSET_DEG: Real = 45.0;
/// From this incidence (deg) transmission is negligible (Zheng et al., section 2).
pub const TRANSMISSION_CUTOFF_DEG: Real = 75.0;

/// Errors for inputs the equations cannot take.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// An input is NaN, infinite or outside its domain.
    #[error(transparent)]
    InvalidInput(#[from] RangeError),
    /// No coefficient set of that name.
    #[error("unknown coefficient set `{name}`; known sets: {known}")]
    UnknownCoefficients { name: String, known: String },
    /// The coefficient data is malformed.
    #[error("coefficient data: {0}")]
    Data(String),
}

/// One oblique impact of a debris cloud (or projectile) on a plate, SI inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impact {
    /// Incidence angle from the plate normal (rad), in [0, pi/2).
    pub incidence: Real,
    /// Impact speed (m/s).
    pub velocity: Real,
    /// Target sound speed C (m/s).
    pub sound_speed: Real,
    /// Plate thickness t_s (m).
    pub thickness: Real,
    /// Projectile (debris) diameter d (m).
    pub diameter: Real,
}

fn check(
    field: &'static str,
    value: Real,
    ok: bool,
    allowed: &'static str,
) -> Result<(), TrajectoryError> {
    ricochet_units::check_range(field, value, ok, allowed)?;
    Ok(())
}

impl Impact {
    /// Validates the inputs: the angle in [0, 90) deg, the others finite and positive.
    pub fn new(
        incidence: Real,
        velocity: Real,
        sound_speed: Real,
        thickness: Real,
        diameter: Real,
    ) -> Result<Self, TrajectoryError> {
        check(
            "incidence",
            to_deg(incidence),
            (0.0..FRAC_PI_2).contains(&incidence),
            "[0, 90) deg",
        )?;
        check("velocity", velocity, velocity > 0.0, "(0, inf) m/s")?;
        check(
            "sound_speed",
            sound_speed,
            sound_speed > 0.0,
            "(0, inf) m/s",
        )?;
        check("thickness", thickness, thickness > 0.0, "(0, inf) m")?;
        check("diameter", diameter, diameter > 0.0, "(0, inf) m")?;
        Ok(Self {
            incidence,
            velocity,
            sound_speed,
            thickness,
            diameter,
        })
    }
    /// V/C.
    pub fn v_over_c(&self) -> Real {
        self.velocity / self.sound_speed
    }
    /// t_s/d.
    pub fn t_over_d(&self) -> Real {
        self.thickness / self.diameter
    }
}

/// Which debris clouds carry significant mass at a given incidence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    /// Below 45 deg: transmitted cloud only.
    Transmission,
    /// 45 to 75 deg: both clouds.
    TransmissionAndRicochet,
    /// From 75 deg: ricochet only.
    Ricochet,
}

impl Regime {
    /// The regime of an incidence angle (rad).
    pub fn of(incidence: Real) -> Self {
        let deg = to_deg(incidence);
        if deg >= TRANSMISSION_CUTOFF_DEG {
            Regime::Ricochet
        } else if deg >= RICOCHET_ONSET_DEG {
            Regime::TransmissionAndRicochet
        } else {
            Regime::Transmission
        }
    }
    /// The name used in JSON (`transmission`, `transmission_and_ricochet`, `ricochet`).
    pub fn name(self) -> &'static str {
        match self {
            Regime::Transmission => "transmission",
            Regime::TransmissionAndRicochet => "transmission_and_ricochet",
            Regime::Ricochet => "ricochet",
        }
    }
    /// Whether a ricochet cloud is produced.
    pub fn has_ricochet(self) -> bool {
        self != Regime::Transmission
    }
    /// Whether a transmitted cloud is produced.
    pub fn has_transmission(self) -> bool {
        self != Regime::Ricochet
    }
}

/// Kinds of warning a result can carry. A bit set, so results stay allocation-free.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u16)]
pub enum Warning {
    /// gamma1 from the formula exceeded theta and was clamped to theta.
    TransmittedClamped = 1,
    /// alpha_c from the formula exceeded 90 deg - theta and was clamped to it.
    RicochetClamped = 2,
    /// V outside the regression's velocity range.
    VelocityOutsideData = 4,
    /// theta outside the regression's incidence range.
    IncidenceOutsideData = 8,
    /// theta outside the ricochet regression's incidence range.
    RicochetIncidenceOutsideData = 16,
    /// t/d outside the regression's range.
    ThicknessRatioOutsideData = 32,
}

impl Warning {
    const ALL: [Warning; 6] = [
        Warning::TransmittedClamped,
        Warning::RicochetClamped,
        Warning::VelocityOutsideData,
        Warning::IncidenceOutsideData,
        Warning::RicochetIncidenceOutsideData,
        Warning::ThicknessRatioOutsideData,
    ];
    /// A stable identifier.
    pub fn code(self) -> &'static str {
        match self {
            Warning::TransmittedClamped => "transmitted_clamped",
            Warning::RicochetClamped => "ricochet_clamped",
            Warning::VelocityOutsideData => "velocity_outside_data",
            Warning::IncidenceOutsideData => "incidence_outside_data",
            Warning::RicochetIncidenceOutsideData => "ricochet_incidence_outside_data",
            Warning::ThicknessRatioOutsideData => "thickness_ratio_outside_data",
        }
    }
}

/// A set of [`Warning`]s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Warnings(u16);

impl Warnings {
    /// Adds one.
    pub fn insert(&mut self, w: Warning) {
        self.0 |= w as u16;
    }
    /// Tests one.
    pub fn contains(self, w: Warning) -> bool {
        self.0 & (w as u16) != 0
    }
    /// True when there are none.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
    /// The warnings present, in a fixed order.
    pub fn iter(self) -> impl Iterator<Item = Warning> {
        Warning::ALL.into_iter().filter(move |w| self.contains(*w))
    }
    /// Union.
    pub fn union(self, other: Warnings) -> Warnings {
        Warnings(self.0 | other.0)
    }
}

/// The debris-cloud angles of one impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Angles {
    /// The impact these angles belong to.
    pub impact: Impact,
    /// Transmitted (in-line) cloud angle gamma1 from the plate normal, after the guard (rad).
    pub transmitted: Real,
    /// Ricochet cloud angle alpha_c from the plate surface, after the guard (rad).
    pub ricochet: Real,
    /// gamma1 as the formula gives it (rad; capped at f64::MAX, never inf).
    pub transmitted_raw: Real,
    /// alpha_c as the formula gives it (rad; capped at f64::MAX, never inf).
    pub ricochet_raw: Real,
    /// Which clouds are significant.
    pub regime: Regime,
    /// Clamps applied and data-range excursions.
    pub warnings: Warnings,
    /// The data range of the coefficient set used, for messages.
    pub data_range: DataRange,
}

impl Angles {
    /// Human-readable warning messages with the numbers that triggered them.
    pub fn warning_messages(&self) -> Vec<String> {
        let r = &self.data_range;
        let i = &self.impact;
        self.warnings
            .iter()
            .map(|w| match w {
                Warning::TransmittedClamped => format!(
                    "transmitted angle {:.2} deg from the formula exceeds the incidence {:.2} deg; clamped to it",
                    to_deg(self.transmitted_raw),
                    to_deg(i.incidence)
                ),
                Warning::RicochetClamped => format!(
                    "ricochet angle {:.4e} deg from the printed formula exceeds the specular angle {:.2} deg (90 - incidence); clamped to it",
                    to_deg(self.ricochet_raw),
                    90.0 - to_deg(i.incidence)
                ),
                Warning::VelocityOutsideData => format!(
                    "velocity {:.3} km/s is outside the data range {}-{} km/s",
                    to_km_s(i.velocity),
                    r.velocity_km_s[0],
                    r.velocity_km_s[1]
                ),
                Warning::IncidenceOutsideData => format!(
                    "incidence {:.2} deg is outside the data range {}-{} deg",
                    to_deg(i.incidence),
                    r.incidence_deg[0],
                    r.incidence_deg[1]
                ),
                Warning::RicochetIncidenceOutsideData => format!(
                    "incidence {:.2} deg is outside the ricochet data range {}-{} deg; the ricochet angle is indicative only",
                    to_deg(i.incidence),
                    r.ricochet_incidence_deg[0],
                    r.ricochet_incidence_deg[1]
                ),
                Warning::ThicknessRatioOutsideData => format!(
                    "t/d = {:.4} is outside the data range {}-{}",
                    i.t_over_d(),
                    r.t_over_d[0],
                    r.t_over_d[1]
                ),
            })
            .collect()
    }
}

/// Evaluates `theta * exp(ln_ratio)` capped at `cap`, without overflow: returns (guarded, raw, clamped).
fn scaled(theta: Real, ln_ratio: Real, cap: Real) -> (Real, Real, bool) {
    if theta == 0.0 {
        return (0.0, 0.0, false);
    }
    // ln(f64::MAX) is about 709.78; beyond it the raw value is reported as f64::MAX.
    let ln_raw = theta.ln() + ln_ratio;
    let raw = if ln_raw >= 709.0 {
        Real::MAX
    } else {
        ln_raw.exp()
    };
    if raw > cap {
        (cap, raw, true)
    } else {
        (raw, raw, false)
    }
}

/// The transmitted and ricochet debris-cloud angles of one impact, guarded.
pub fn trajectory_angles(impact: &Impact, set: &CoefficientSet) -> Angles {
    let theta = impact.incidence;
    // Logarithms of the ratios as differences, so extreme but finite inputs cannot underflow to 0.
    let ln_vc = impact.velocity.ln() - impact.sound_speed.ln();
    let ln_td = impact.thickness.ln() - impact.diameter.ln();
    let ln_cos = theta.cos().ln();
    let (gamma, gamma_raw, g_clamped) =
        scaled(theta, set.transmitted.ln_ratio(ln_vc, ln_cos, ln_td), theta);
    let (alpha, alpha_raw, a_clamped) = scaled(
        theta,
        set.ricochet.ln_ratio(ln_vc, ln_cos, ln_td),
        FRAC_PI_2 - theta,
    );
    let regime = Regime::of(theta);
    let r = &set.data_range;
    let mut w = Warnings::default();
    if g_clamped {
        w.insert(Warning::TransmittedClamped);
    }
    if a_clamped {
        w.insert(Warning::RicochetClamped);
    }
    let v = to_km_s(impact.velocity);
    if !(r.velocity_km_s[0]..=r.velocity_km_s[1]).contains(&v) {
        w.insert(Warning::VelocityOutsideData);
    }
    let deg = to_deg(theta);
    if !(r.incidence_deg[0]..=r.incidence_deg[1]).contains(&deg) {
        w.insert(Warning::IncidenceOutsideData);
    }
    if regime.has_ricochet()
        && !(r.ricochet_incidence_deg[0]..=r.ricochet_incidence_deg[1]).contains(&deg)
    {
        w.insert(Warning::RicochetIncidenceOutsideData);
    }
    let td = impact.t_over_d();
    if !(r.t_over_d[0]..=r.t_over_d[1]).contains(&td) {
        w.insert(Warning::ThicknessRatioOutsideData);
    }
    Angles {
        impact: *impact,
        transmitted: gamma,
        ricochet: alpha,
        transmitted_raw: gamma_raw,
        ricochet_raw: alpha_raw,
        regime,
        warnings: w,
        data_range: *r,
    }
}
