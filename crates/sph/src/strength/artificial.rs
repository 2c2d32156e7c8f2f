//! The Gray-Monaghan artificial stress against the tensile instability: the principal
//! stresses of a symmetric tensor and the repulsive term from their positive part.

use ricochet_units::Real;

use super::Tensor;

/// Eigenvalues and eigenvectors (columns) of a symmetric D x D tensor: closed form in 1 and 2 D,
/// cyclic Jacobi in 3 D (to 1e-14 of the norm).
pub fn sym_eigen<const D: usize>(a: &Tensor<D>) -> ([Real; D], Tensor<D>) {
    let mut m = *a;
    let mut v = [[0.0; D]; D];
    for k in 0..D {
        v[k][k] = 1.0;
    }
    if D == 2 {
        let (p, q, r) = (m[0][0], m[0][1], m[1][1]);
        let theta = 0.5 * (2.0 * q).atan2(p - r);
        let (s, c) = theta.sin_cos();
        let mut l = [0.0; D];
        l[0] = c * c * p + 2.0 * s * c * q + s * s * r;
        l[1] = s * s * p - 2.0 * s * c * q + c * c * r;
        v[0][0] = c;
        v[1][0] = s;
        v[0][1] = -s;
        v[1][1] = c;
        return (l, v);
    }
    if D == 3 {
        let norm: Real = m.iter().flatten().map(|x| x * x).sum::<Real>().sqrt();
        for _ in 0..50 {
            let off = m[0][1].powi(2) + m[0][2].powi(2) + m[1][2].powi(2);
            if off.sqrt() <= 1e-14 * norm.max(Real::MIN_POSITIVE) {
                break;
            }
            for (p, q) in [(0, 1), (0, 2), (1, 2)] {
                if m[p][q] == 0.0 {
                    continue;
                }
                // The rotation tan 2 theta = 2 m_pq / (m_qq - m_pp) by its algebraic form
                // (the smaller angle, |theta| <= pi/4), without trigonometric calls.
                let tau = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
                let t = if tau.abs() > 1e150 {
                    0.5 / tau
                } else {
                    tau.signum() / (tau.abs() + (tau * tau + 1.0).sqrt())
                };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                // m <- J^T m J with J the rotation in the (p, q) plane.
                for k in 0..D {
                    let (mkp, mkq) = (m[k][p], m[k][q]);
                    m[k][p] = c * mkp - s * mkq;
                    m[k][q] = s * mkp + c * mkq;
                }
                for k in 0..D {
                    let (mpk, mqk) = (m[p][k], m[q][k]);
                    m[p][k] = c * mpk - s * mqk;
                    m[q][k] = s * mpk + c * mqk;
                }
                for k in 0..D {
                    let (vkp, vkq) = (v[k][p], v[k][q]);
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut l = [0.0; D];
    for k in 0..D {
        l[k] = m[k][k];
    }
    (l, v)
}

/// The positive part sum over lambda > 0 of lambda e e^T of a symmetric 3 x 3 tensor, from the
/// closed-form eigenvalues (the trigonometric solution of the characteristic cubic) and one
/// eigenvector by a cross product of two rows of A - lambda I: several times cheaper than Jacobi
/// sweeps. With one tensile principal stress the part is lambda1 e1 e1^T, with two it is
/// A - lambda3 e3 e3^T; an eigenvector is ill-defined only when its eigenvalue nearly repeats a
/// neighbour across zero, where its weight is as small as the gap. `None` when the cross
/// products vanish to round-off (a nearly isotropic tensor): the caller falls back to Jacobi.
pub(super) fn positive_part_3(a: &[[Real; 3]; 3]) -> Option<[[Real; 3]; 3]> {
    let norm2: Real = a.iter().flatten().map(|x| x * x).sum();
    let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    let q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
    let (d0, d1, d2) = (a[0][0] - q, a[1][1] - q, a[2][2] - q);
    let p2 = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * off;
    if p2 <= 1e-28 * norm2 {
        // Isotropic: A = q I.
        return Some(if q > 0.0 { *a } else { [[0.0; 3]; 3] });
    }
    let p = (p2 / 6.0).sqrt();
    // The eigenvalues are q + 2 p cos(.), so within q -+ 2 p: when that interval does not
    // straddle zero the answer needs no trigonometry.
    if q + 2.0 * p <= 0.0 {
        return Some([[0.0; 3]; 3]);
    }
    if q - 2.0 * p > 0.0 {
        return Some(*a);
    }
    // B = (A - q I) / p; det(B) / 2 = cos(3 phi).
    let b = [
        [d0 / p, a[0][1] / p, a[0][2] / p],
        [a[1][0] / p, d1 / p, a[1][2] / p],
        [a[2][0] / p, a[2][1] / p, d2 / p],
    ];
    let det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
        - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
        + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
    let phi = (0.5 * det).clamp(-1.0, 1.0).acos() / 3.0;
    let l1 = q + 2.0 * p * phi.cos();
    let l3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    let l2 = 3.0 * q - l1 - l3;
    if l3 > 0.0 {
        return Some(*a);
    }
    if l1 <= 0.0 {
        return Some([[0.0; 3]; 3]);
    }
    // The eigenvector of the eigenvalue that is alone on its side of zero.
    let (lam, weight_of_one) = if l2 > 0.0 { (l3, false) } else { (l1, true) };
    let m = [
        [a[0][0] - lam, a[0][1], a[0][2]],
        [a[1][0], a[1][1] - lam, a[1][2]],
        [a[2][0], a[2][1], a[2][2] - lam],
    ];
    let cross = |u: &[Real; 3], v: &[Real; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let mut best = [0.0; 3];
    let mut best_n = 0.0;
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        let c = cross(&m[i], &m[j]);
        let n = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        if n > best_n {
            (best, best_n) = (c, n);
        }
    }
    // The cross products scale as (eigenvalue gap)^2 |A|^2; below round-off they say nothing.
    if best_n <= 1e-20 * norm2 * norm2 {
        return None;
    }
    let inv = 1.0 / best_n.sqrt();
    let e = [best[0] * inv, best[1] * inv, best[2] * inv];
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let pe = lam * e[i] * e[j];
            out[i][j] = if weight_of_one { pe } else { a[i][j] - pe };
        }
    }
    Some(out)
}

/// Gray-Monaghan artificial stress of a particle: R = -eps sum over positive principal stresses
/// of lambda / rho^2 e e^T (only tension is countered).
pub fn artificial_stress<const D: usize>(sigma: &Tensor<D>, rho: Real, eps: Real) -> Tensor<D> {
    // Gershgorin: no principal stress can be positive when every row's diagonal plus its
    // off-diagonal magnitudes is not, so a compressed particle needs no eigen-decomposition.
    let tension_possible = (0..D).any(|a| {
        sigma[a][a]
            + (0..D)
                .filter(|&b| b != a)
                .map(|b| sigma[a][b].abs())
                .sum::<Real>()
            > 0.0
    });
    if !tension_possible {
        return [[0.0; D]; D];
    }
    if D == 2 {
        // Closed form, no trigonometry: with the eigenvalues m +- r of [[p, q], [q, t]] the
        // projector onto the larger one's direction is (A - l2 I) / (2 r).
        let (p, q, t) = (sigma[0][0], sigma[0][1], sigma[1][1]);
        let m = 0.5 * (p + t);
        let d = 0.5 * (p - t);
        // (Not hypot: a library call; stresses squared stay far from overflow.)
        let r = (d * d + q * q).sqrt();
        let (l1, l2) = (m + r, m - r);
        let f = -eps / (rho * rho);
        let mut out = [[0.0; D]; D];
        if l2 >= 0.0 {
            // Both principal stresses tensile: all of sigma.
            for a in 0..2 {
                for b in 0..2 {
                    out[a][b] = f * sigma[a][b];
                }
            }
        } else if l1 > 0.0 {
            // l1 > 0 > l2, so r > 0.
            let w = f * l1 / (2.0 * r);
            out[0][0] = w * (p - l2);
            out[0][1] = w * q;
            out[1][0] = w * q;
            out[1][1] = w * (t - l2);
        }
        return out;
    }
    if D == 3 {
        let mut a = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] = sigma[i][j];
            }
        }
        if let Some(plus) = positive_part_3(&a) {
            let mut r = [[0.0; D]; D];
            let f = -eps / (rho * rho);
            for i in 0..3 {
                for j in 0..3 {
                    r[i][j] = f * plus[i][j];
                }
            }
            return r;
        }
    }
    let (l, v) = sym_eigen(sigma);
    let mut r = [[0.0; D]; D];
    for k in 0..D {
        if l[k] > 0.0 {
            let f = -eps * l[k] / (rho * rho);
            for a in 0..D {
                for b in 0..D {
                    r[a][b] += f * v[a][k] * v[b][k];
                }
            }
        }
    }
    r
}
