//! The cubic B-spline (M4) kernel, support 2h, normalised in 1, 2 and 3 dimensions.

use ricochet_units::Real;
use std::f64::consts::PI;

/// Normalisation sigma_D of the M4 spline with W = sigma_D / h^D f(q).
#[inline]
pub const fn sigma(dim: usize) -> Real {
    match dim {
        1 => 2.0 / 3.0,
        2 => 10.0 / (7.0 * PI),
        _ => 1.0 / PI,
    }
}

/// Support radius in units of h.
pub const SUPPORT: Real = 2.0;

/// The M4 shape f(q), W = sigma_D / h^D f(q): ratios W(r)/W(r0) at one h need only this.
/// Written without branches, f = (2-q)+^3 / 4 - (1-q)+^3 (on q < 1 the familiar
/// 1 - 3/2 q^2 + 3/4 q^3), so the pair pass can evaluate it in vector lanes.
#[inline(always)]
pub fn shape(q: Real) -> Real {
    let t2 = (2.0 - q).max(0.0);
    let t1 = (1.0 - q).max(0.0);
    0.25 * t2 * t2 * t2 - t1 * t1 * t1
}

/// df/dq of [`shape`], also without branches: -3/4 (2-q)+^2 + 3 (1-q)+^2.
#[inline(always)]
pub fn dshape(q: Real) -> Real {
    let t2 = (2.0 - q).max(0.0);
    let t1 = (1.0 - q).max(0.0);
    -0.75 * t2 * t2 + 3.0 * t1 * t1
}

/// W(r, h) in `dim` dimensions.
#[inline]
pub fn w(dim: usize, r: Real, h: Real) -> Real {
    sigma(dim) / h.powi(dim as i32) * shape(r / h)
}

/// dW/dr (r, h) in `dim` dimensions (<= 0).
#[inline]
pub fn dw(dim: usize, r: Real, h: Real) -> Real {
    sigma(dim) / h.powi(dim as i32 + 1) * dshape(r / h)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kernel integrates to 1 in each dimension (midpoint rule, 1e-6) and its derivative is
    /// the derivative of W (central differences, 1e-6 relative).
    #[test]
    fn normalised_and_consistent() {
        let h = 0.7;
        let n = 20000;
        let dr = 2.0 * h / n as f64;
        for dim in 1..=3 {
            let mut total = 0.0;
            for k in 0..n {
                let r = (k as f64 + 0.5) * dr;
                let shell = match dim {
                    1 => 2.0,
                    2 => 2.0 * PI * r,
                    _ => 4.0 * PI * r * r,
                };
                total += w(dim, r, h) * shell * dr;
            }
            assert!((total - 1.0).abs() < 1e-6, "dim {dim}: {total}");
            for r in [0.1, 0.5, 0.9, 1.2, 1.9] {
                let e = 1e-6;
                let fd = (w(dim, r + e, h) - w(dim, r - e, h)) / (2.0 * e);
                assert!((dw(dim, r, h) - fd).abs() <= 1e-6 * fd.abs().max(1e-3));
            }
        }
        assert_eq!(w(3, 1.4 * 2.0, 1.4), 0.0);
    }
}
