//! Linear least squares through nalgebra: the fits the libraries make on small data sets.

use crate::Real;

/// The coefficients `c` that minimise |A c - y| for the rows of `a` (each as long as the
/// others), or `None` when the rows do not determine them: fewer rows than unknowns, or a
/// design whose smallest singular value is under `1e-9` of its largest (the points lie on a
/// lower-dimensional set).
pub fn least_squares(a: &[Vec<Real>], y: &[Real]) -> Option<Vec<Real>> {
    let n = a.first()?.len();
    if n == 0 || a.len() < n || a.len() != y.len() || a.iter().any(|r| r.len() != n) {
        return None;
    }
    let m = nalgebra::DMatrix::from_fn(a.len(), n, |i, j| a[i][j]);
    let svd = m.svd(true, true);
    let s = &svd.singular_values;
    let (hi, lo) = (s.max(), s.min());
    if !(hi > 0.0 && lo > 1e-9 * hi) {
        return None;
    }
    let b = nalgebra::DVector::from_column_slice(y);
    let c = svd.solve(&b, 1e-12 * hi).ok()?;
    Some(c.iter().copied().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_plane_and_refuses_a_line() {
        // y = 1 + 2 x0 - 3 x1 on four points, exactly.
        let pts = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [2.0, 3.0]];
        let a: Vec<Vec<Real>> = pts.iter().map(|p| vec![1.0, p[0], p[1]]).collect();
        let y: Vec<Real> = pts.iter().map(|p| 1.0 + 2.0 * p[0] - 3.0 * p[1]).collect();
        let c = least_squares(&a, &y).unwrap();
        for (got, want) in c.iter().zip([1.0, 2.0, -3.0]) {
            assert!((got - want).abs() < 1e-10, "{c:?}");
        }
        // Collinear points cannot fix a plane.
        let line: Vec<Vec<Real>> = (0..4)
            .map(|k| vec![1.0, k as Real, 2.0 * k as Real])
            .collect();
        assert_eq!(least_squares(&line, &[0.0; 4]), None);
        assert_eq!(least_squares(&a[..2], &y[..2]), None);
    }
}
