//! The small fixed-size vector and tensor helpers of the solver (D-dimensional arrays, no
//! allocation): differences, dot products, products and the inverse of a D x D tensor.

use ricochet_units::Real;

/// A D x D tensor (row-major), the in-plane components of a stress or a velocity gradient.
pub type Tensor<const D: usize> = [[Real; D]; D];

/// Differences and dot products of D-vectors: the project's one vector vocabulary.
pub(crate) use ricochet_units::arr::{dot, sub};

/// a b for D x D tensors.
pub(crate) fn mat_mul<const D: usize>(a: &Tensor<D>, b: &Tensor<D>) -> Tensor<D> {
    let mut r = [[0.0; D]; D];
    for i in 0..D {
        for j in 0..D {
            for k in 0..D {
                r[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    r
}

/// The inverse of a D x D matrix, `None` when it is near singular (a particle with too few
/// neighbours to correct).
pub(crate) fn inverse<const D: usize>(a: &Tensor<D>) -> Option<Tensor<D>> {
    let mut r = [[0.0; D]; D];
    match D {
        1 => {
            if a[0][0].abs() < 1e-3 {
                return None;
            }
            r[0][0] = 1.0 / a[0][0];
        }
        2 => {
            let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
            if det.abs() < 1e-3 {
                return None;
            }
            // One division, not four (the inverse runs once a particle and right-hand side).
            let inv = 1.0 / det;
            r[0][0] = a[1][1] * inv;
            r[1][1] = a[0][0] * inv;
            r[0][1] = -a[0][1] * inv;
            r[1][0] = -a[1][0] * inv;
        }
        _ => {
            let c = |i: usize, j: usize| a[i % 3][j % 3];
            let mut cof = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    cof[i][j] =
                        c(i + 1, j + 1) * c(i + 2, j + 2) - c(i + 1, j + 2) * c(i + 2, j + 1);
                }
            }
            let det = a[0][0] * cof[0][0] + a[0][1] * cof[0][1] + a[0][2] * cof[0][2];
            if det.abs() < 1e-3 {
                return None;
            }
            let inv = 1.0 / det;
            for i in 0..3 {
                for j in 0..3 {
                    r[i][j] = cof[j][i] * inv;
                }
            }
        }
    }
    Some(r)
}

/// A correction matrix with its upper triangle mirrored into the lower one (the passes sum
/// the upper triangle; the lower one is the same sum in exact arithmetic). Applied where the
/// matrix is read, not as a pass of its own over all particles.
#[inline]
pub(crate) fn symmetric<const D: usize>(m: &Tensor<D>) -> Tensor<D> {
    let mut s = *m;
    for a in 0..D {
        for b in 0..a {
            s[a][b] = m[b][a];
        }
    }
    s
}
