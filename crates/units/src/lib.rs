//! The one math and units seam of Ricochet.
//!
//! Every crate takes its scalar and vector types from here, and every conversion between the
//! engineer's units (mm, km/s, deg, us, g/cm3, MPa, GPa) and SI happens through the functions
//! below. Inside the libraries all quantities are SI (m, m/s, rad, s, kg/m3, Pa, K) unless a
//! name says otherwise (`angle_deg`, `velocity_km_s`), which only happens at IO boundaries and in
//! empirical equations whose native units are part of their definition.

pub mod arr;
pub mod fit;

pub use fit::least_squares;

/// The scalar type used throughout.
pub type Real = f64;
/// A 2D vector (the lattice section plane: x across the cell, z in depth).
pub type Vec2 = nalgebra::Vector2<Real>;
/// A 3D vector.
pub type Vec3 = nalgebra::Vector3<Real>;

/// Metres per millimetre.
pub const M_PER_MM: Real = 1.0e-3;
/// Metres per second per km/s.
pub const M_S_PER_KM_S: Real = 1.0e3;
/// Seconds per microsecond.
pub const S_PER_US: Real = 1.0e-6;
/// kg/m3 per g/cm3.
pub const KG_M3_PER_G_CM3: Real = 1.0e3;
/// Pascal per megapascal.
pub const PA_PER_MPA: Real = 1.0e6;
/// Pascal per gigapascal.
pub const PA_PER_GPA: Real = 1.0e9;
/// Pascal per ksi (1000 lbf/in^2), used by the NASA ballistic-limit equations.
pub const PA_PER_KSI: Real = 6.894_757_293_168e6;

/// Millimetres to metres.
#[inline]
pub fn mm(v: Real) -> Real {
    v * M_PER_MM
}
/// Metres to millimetres.
#[inline]
pub fn to_mm(m: Real) -> Real {
    m / M_PER_MM
}
/// km/s to m/s.
#[inline]
pub fn km_s(v: Real) -> Real {
    v * M_S_PER_KM_S
}
/// m/s to km/s.
#[inline]
pub fn to_km_s(v: Real) -> Real {
    v / M_S_PER_KM_S
}
/// Degrees to radians.
#[inline]
pub fn deg(v: Real) -> Real {
    v.to_radians()
}
/// Radians to degrees.
#[inline]
pub fn to_deg(rad: Real) -> Real {
    rad.to_degrees()
}
/// Microseconds to seconds.
#[inline]
pub fn us(v: Real) -> Real {
    v * S_PER_US
}
/// g/cm3 to kg/m3.
#[inline]
pub fn g_cm3(v: Real) -> Real {
    v * KG_M3_PER_G_CM3
}
/// kg/m3 to g/cm3.
#[inline]
pub fn to_g_cm3(v: Real) -> Real {
    v / KG_M3_PER_G_CM3
}
/// MPa to Pa.
#[inline]
pub fn mpa(v: Real) -> Real {
    v * PA_PER_MPA
}
/// Pa to MPa.
#[inline]
pub fn to_mpa(v: Real) -> Real {
    v / PA_PER_MPA
}
/// GPa to Pa.
#[inline]
pub fn gpa(v: Real) -> Real {
    v * PA_PER_GPA
}
/// Pa to GPa.
#[inline]
pub fn to_gpa(v: Real) -> Real {
    v / PA_PER_GPA
}
/// ksi to Pa.
#[inline]
pub fn ksi(v: Real) -> Real {
    v * PA_PER_KSI
}
/// Pa to ksi.
#[inline]
pub fn to_ksi(v: Real) -> Real {
    v / PA_PER_KSI
}

/// A value for a message or report, rounded to 1e-9 of its unit: a unit conversion's float
/// noise (113.24999999999999 mm, -29.999999999999996 deg) does not reach the user.
#[inline]
pub fn tidy(v: Real) -> Real {
    (v * 1e9).round() / 1e9
}

/// A value outside its allowed range: the one validation error of Ricochet. Every crate's
/// `Invalid` variant wraps it, so every refusal reads the same way, naming the field (in the
/// user's terms), the value and the range.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RangeError {
    pub field: String,
    pub value: String,
    pub allowed: String,
}

impl RangeError {
    pub fn new(field: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

impl std::fmt::Display for RangeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // A huge or tiny number reads in exponent form (1e300, not 301 digits).
        let value = match self.value.parse::<Real>() {
            Ok(v) if self.value.len() > 17 && v.is_finite() => format!("{v:e}"),
            _ => self.value.clone(),
        };
        write!(
            f,
            "`{}` = {value} is outside the allowed range {}",
            self.field, self.allowed
        )
    }
}

impl std::error::Error for RangeError {}

/// `Ok(v)` when `ok` holds and `v` is finite (a NaN never passes), else the [`RangeError`].
pub fn check_range(field: &str, v: Real, ok: bool, allowed: &str) -> Result<Real, RangeError> {
    if ok && v.is_finite() {
        Ok(v)
    } else {
        Err(RangeError::new(field, v, allowed))
    }
}

/// Unit vector in the section plane at `angle` (rad) from the +z (depth) axis, rotating toward +x.
#[inline]
pub fn dir2(angle: Real) -> Vec2 {
    Vec2::new(angle.sin(), angle.cos())
}

/// Signed angle (rad) of a section-plane vector from the +z axis, positive toward +x.
#[inline]
pub fn angle_of(v: Vec2) -> Real {
    v.x.atan2(v.y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn conversions_round_trip() {
        assert_relative_eq!(to_mm(mm(0.9)), 0.9, max_relative = 1e-15);
        assert_relative_eq!(km_s(6.2), 6200.0, max_relative = 1e-15);
        assert_relative_eq!(to_deg(deg(37.5)), 37.5, max_relative = 1e-15);
        assert_relative_eq!(g_cm3(2.703), 2703.0, max_relative = 1e-15);
        assert_relative_eq!(us(1.5), 1.5e-6, max_relative = 1e-15);
        assert_relative_eq!(to_gpa(gpa(80.3)), 80.3, max_relative = 1e-15);
    }

    /// Physics reference 5.1: 276 MPa is 40.03 ksi (the NASA BLE rear-wall yield convention).
    #[test]
    fn ksi_conversion_matches_reference() {
        assert_relative_eq!(to_ksi(mpa(276.0)), 40.03, max_relative = 1e-4);
    }

    #[test]
    fn section_plane_angles() {
        let d = dir2(deg(30.0));
        assert_relative_eq!(d.norm(), 1.0, max_relative = 1e-15);
        assert_relative_eq!(to_deg(angle_of(d)), 30.0, max_relative = 1e-12);
        assert_relative_eq!(
            to_deg(angle_of(dir2(deg(-120.0)))),
            -120.0,
            max_relative = 1e-12
        );
    }
}
