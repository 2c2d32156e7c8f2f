//! The equations in their native empirical units: cm, g/cm3, km/s, ksi, deg. They are fits,
//! not dimensionally homogeneous, so they live here behind the SI API of the crate root and
//! nowhere else. Inputs are assumed valid (checked by the caller).
//!
//! Sources (the equations as printed in these, read from rendered pages):
//! - NNO: Christiansen 1993 eqs. 9-12; NASA/TM-2009-214785 eqs. 4-23 to 4-26.
//! - Christiansen & Kerr 2001 eqs. (1)-(3) (IJIE 26, 93-104).
//! - Cour-Palais single wall: NASA/TM-2009-214785 eqs. 4-1 to 4-6.

/// The obliquity above which the Whipple equations are held constant (deg).
pub const OBLIQUITY_CLAMP_DEG: f64 = 65.0;

/// Which regime of a three-regime Whipple equation applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    Ballistic,
    Shatter,
    Hypervelocity,
}

impl Regime {
    pub fn name(self) -> &'static str {
        match self {
            Regime::Ballistic => "ballistic",
            Regime::Shatter => "shatter",
            Regime::Hypervelocity => "hypervelocity",
        }
    }
}

/// A Whipple shield in native units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Whipple {
    /// Bumper thickness t_b (cm) and density rho_b (g/cm3).
    pub t_b: f64,
    pub rho_b: f64,
    /// Standoff S, back of bumper to front of rear wall (cm).
    pub s: f64,
    /// Rear wall thickness t_w (cm), density rho_w (g/cm3) and yield sigma (ksi).
    pub t_w: f64,
    pub rho_w: f64,
    pub sigma: f64,
}

/// The obliquity the Whipple equations use: min(theta, 65 deg), as its cosine.
fn clamped_cos(theta_deg: f64) -> f64 {
    theta_deg.min(OBLIQUITY_CLAMP_DEG).to_radians().cos()
}

/// Linear blend between two end values at `v_lo` and `v_hi`.
fn blend(d_lo: f64, d_hi: f64, v_lo: f64, v_hi: f64, v: f64) -> f64 {
    d_lo + (d_hi - d_lo) * (v - v_lo) / (v_hi - v_lo)
}

/// NNO ballistic (low-velocity) regime, V_n <= 3 km/s.
fn nno_low(w: &Whipple, rho_p: f64, cos_t: f64, v: f64) -> f64 {
    ((w.t_w * (w.sigma / 40.0).sqrt() + w.t_b)
        / (0.6 * cos_t.powf(5.0 / 3.0) * rho_p.sqrt() * v.powf(2.0 / 3.0)))
    .powf(18.0 / 19.0)
}

/// NNO hypervelocity regime, V_n >= 7 km/s.
fn nno_high(w: &Whipple, rho_p: f64, cos_t: f64, v: f64) -> f64 {
    3.918
        * w.t_w.powf(2.0 / 3.0)
        * rho_p.powf(-1.0 / 3.0)
        * w.rho_b.powf(-1.0 / 9.0)
        * (v * cos_t).powf(-2.0 / 3.0)
        * w.s.powf(1.0 / 3.0)
        * (w.sigma / 70.0).powf(1.0 / 3.0)
}

/// JSC Whipple "new non-optimum" critical diameter (cm). The shatter regime is the exact linear
/// interpolation in V between the end-point equations at V_n = 3 and 7 km/s (the handbook's
/// rounded 1.248 and 1.071 differ from it in the 4th figure; in this form the handbook's
/// worked example, t_b 0.1 cm, t_w 0.25 cm, S 10 cm, 6.5 km/s, gives 0.4453 cm).
pub fn nno(w: &Whipple, rho_p: f64, v: f64, theta_deg: f64) -> (f64, Regime) {
    let c = clamped_cos(theta_deg);
    let (v_lo, v_hi) = (3.0 / c, 7.0 / c);
    if v <= v_lo {
        (nno_low(w, rho_p, c, v), Regime::Ballistic)
    } else if v >= v_hi {
        (nno_high(w, rho_p, c, v), Regime::Hypervelocity)
    } else {
        let d = blend(
            nno_low(w, rho_p, c, v_lo),
            nno_high(w, rho_p, c, v_hi),
            v_lo,
            v_hi,
            v,
        );
        (d, Regime::Shatter)
    }
}

/// How to read Christiansen & Kerr's k_h rule (Christiansen & Kerr 2001, eq. (1)). Both use the ratio
/// R = t_b / (t_w^(2/3) S^(1/3)) of the k_h formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KhRule {
    /// The printed direction: k_h = 7.451 R + 0.411 when R < 0.126, else 1.35. The paper prints
    /// S^(1/2) in the test but S^(1/3) in the formula; only one ratio makes the branches meet
    /// (7.451 x 0.126 + 0.411 = 1.3498), so the formula's is used in both places. The default.
    Printed,
    /// pyBLOSSUM's reading: k_h = 1.35 when R < 0.126, else 7.451 R + 0.411.
    Reversed,
}

impl KhRule {
    pub fn name(self) -> &'static str {
        match self {
            KhRule::Printed => "printed",
            KhRule::Reversed => "reversed",
        }
    }
}

/// Christiansen & Kerr's k_h under `rule`.
pub fn k_h(w: &Whipple, rule: KhRule) -> f64 {
    let r = w.t_b / (w.t_w.powf(2.0 / 3.0) * w.s.powf(1.0 / 3.0));
    let linear = 7.451 * r + 0.411;
    match (rule, r < 0.126) {
        (KhRule::Printed, true) | (KhRule::Reversed, false) => linear,
        _ => 1.35,
    }
}

fn ck_low(w: &Whipple, rho_p: f64, cos_t: f64, v: f64) -> f64 {
    const K_L: f64 = 1.9;
    const C_L: f64 = 0.37; // cm3/g
    K_L * (w.t_w * (w.sigma / 40.0).sqrt() + C_L * w.t_b * w.rho_b)
        / (cos_t.powf(11.0 / 6.0) * rho_p.sqrt() * v.powf(2.0 / 3.0))
}

fn ck_high(w: &Whipple, rho_p: f64, cos_t: f64, v: f64, kh: f64) -> f64 {
    kh * (w.t_w * w.rho_w).powf(2.0 / 3.0) * w.s.sqrt() * (w.sigma / 70.0).powf(1.0 / 3.0)
        / (rho_p.powf(1.0 / 3.0) * w.rho_b.powf(1.0 / 9.0) * (v * cos_t).powf(2.0 / 3.0))
}

/// Christiansen & Kerr (2001) generalised Whipple critical diameter (cm), no MLI:
/// low velocity up to V_L / cos^1.5, hypervelocity from V_H / cos, linear in V between.
pub fn christiansen_kerr(
    w: &Whipple,
    rho_p: f64,
    v: f64,
    theta_deg: f64,
    rule: KhRule,
) -> (f64, Regime) {
    let c = clamped_cos(theta_deg);
    let kh = k_h(w, rule);
    let (v_lo, v_hi) = (3.0 / c.powf(1.5), 7.0 / c);
    if v <= v_lo {
        (ck_low(w, rho_p, c, v), Regime::Ballistic)
    } else if v >= v_hi {
        (ck_high(w, rho_p, c, v, kh), Regime::Hypervelocity)
    } else {
        let d = blend(
            ck_low(w, rho_p, c, v_lo),
            ck_high(w, rho_p, c, v_hi, kh),
            v_lo,
            v_hi,
            v,
        );
        (d, Regime::Shatter)
    }
}

/// Which single-wall failure the Cour-Palais thickness factor k guards against.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WallFailure {
    /// t = 1.8 P_inf.
    Perforation,
    /// t = 2.2 P_inf.
    DetachedSpall,
    /// t = 3.0 P_inf.
    IncipientSpall,
}

impl WallFailure {
    pub fn k(self) -> f64 {
        match self {
            WallFailure::Perforation => 1.8,
            WallFailure::DetachedSpall => 2.2,
            WallFailure::IncipientSpall => 3.0,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            WallFailure::Perforation => "perforation",
            WallFailure::DetachedSpall => "detached_spall",
            WallFailure::IncipientSpall => "incipient_spall",
        }
    }
}

/// A single wall in native units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// Thickness t (cm), Brinell hardness, density rho_t (g/cm3), sound speed C_t (km/s).
    pub t: f64,
    pub bhn: f64,
    pub rho_t: f64,
    pub c_t: f64,
}

/// Cour-Palais / JSC single-wall critical diameter (cm). The density-ratio exponent is 1/2
/// below rho_p/rho_t = 1.5 and 2/3 above, as handbook eq. 4-2 (pyBLOSSUM's 3/2 is taken as a
/// typo, NASA/TM-2009-214785 eqs. 4-1 to 4-6). The obliquity uses V cos(theta), no clamp.
pub fn cour_palais(w: &Wall, rho_p: f64, v: f64, theta_deg: f64, failure: WallFailure) -> f64 {
    let beta = if rho_p / w.rho_t < 1.5 {
        0.5
    } else {
        2.0 / 3.0
    };
    let vn = v * theta_deg.to_radians().cos();
    (w.t * w.bhn.powf(0.25) * (w.rho_t / rho_p).powf(beta)
        / (failure.k() * 5.24 * (vn / w.c_t).powf(2.0 / 3.0)))
    .powf(18.0 / 19.0)
}
