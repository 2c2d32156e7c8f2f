//! Fixed-size vectors as plain arrays (`[Real; D]`), the form the solver's particles and the
//! scene diagnostics store: differences, sums, dot products, lengths, and the lift of a 2-D or
//! r-z point into scene coordinates. Sums run over the components in order, so a result is the
//! same to the bit as the expression written out by hand.

// Components are indexed, as the formulas are written.
#![allow(clippy::needless_range_loop)]

use crate::Real;

/// a - b.
#[inline]
pub fn sub<const D: usize>(a: &[Real; D], b: &[Real; D]) -> [Real; D] {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] - b[k];
    }
    r
}

/// a + b.
#[inline]
pub fn add<const D: usize>(a: &[Real; D], b: &[Real; D]) -> [Real; D] {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] + b[k];
    }
    r
}

/// s a.
#[inline]
pub fn scale<const D: usize>(a: &[Real; D], s: Real) -> [Real; D] {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] * s;
    }
    r
}

/// a . b, summed over the components in order.
#[inline]
pub fn dot<const D: usize>(a: &[Real; D], b: &[Real; D]) -> Real {
    let mut s = 0.0;
    for k in 0..D {
        s += a[k] * b[k];
    }
    s
}

/// |a|.
#[inline]
pub fn norm<const D: usize>(a: &[Real; D]) -> Real {
    dot(a, a).sqrt()
}

/// A point of a D-dimensional run in scene coordinates (x, y, z): 3-D as it is, a 2-D (x, z)
/// or r-z (r, z) point with y = 0.
#[inline]
pub fn lift3<const D: usize>(x: &[Real; D]) -> [Real; 3] {
    if D == 3 {
        [x[0], x[1], x[2]]
    } else {
        [x[0], 0.0, x[D - 1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The products equal the hand-written expressions to the bit (the diagnostics' verdicts
    /// were computed with those).
    #[test]
    fn products_match_the_written_out_forms() {
        let (a, b) = ([0.1, -2.3, 7.7], [1.0 / 3.0, 5.5, -0.25]);
        assert_eq!(dot(&a, &b), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
        assert_eq!(norm(&a), (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt());
        assert_eq!(sub(&a, &b), [a[0] - b[0], a[1] - b[1], a[2] - b[2]]);
        assert_eq!(add(&a, &b), [a[0] + b[0], a[1] + b[1], a[2] + b[2]]);
        assert_eq!(scale(&a, 2.0), [0.2, -4.6, 15.4]);
        assert_eq!(lift3(&[1.0, 2.0]), [1.0, 0.0, 2.0]);
        assert_eq!(lift3(&a), a);
    }
}
