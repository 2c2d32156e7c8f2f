//! Material strength: the deviatoric stress by the Jaumann rate with an elastic shear modulus,
//! yield by radial return (von Mises or Johnson-Cook with temperature from internal energy),
//! Johnson-Cook damage, and the Gray-Monaghan artificial stress against the tensile instability.
//!
//! In fewer than three dimensions the missing directions are strain-free (uniaxial strain in 1-D,
//! plane strain in 2-D): the deviator keeps its 3-D trace with the missing diagonal entries equal
//! and set by tr S = 0, and they enter the von Mises stress.

use ricochet_materials::{JohnsonCook, JohnsonCookDamage};
use ricochet_units::Real;

pub use crate::math::Tensor;

/// How a material yields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Yield {
    /// Never: linear elastic deviatoric response.
    Elastic,
    /// A constant yield stress (Pa).
    VonMises(Real),
    /// Johnson-Cook flow stress; temperature T = T_room + e / c_v.
    JohnsonCook {
        law: JohnsonCook,
        specific_heat: Real,
    },
    /// Linear (bilinear elastic-plastic) hardening: Y = y0 + modulus eps_p (Pa).
    LinearHardening { y0: Real, modulus: Real },
}

/// Strength and damage of a material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strength {
    /// Shear modulus G (Pa).
    pub shear_modulus: Real,
    pub yield_model: Yield,
    /// Johnson-Cook damage; damage D degrades the deviatoric stress and tension by (1 - D).
    pub damage: Option<JohnsonCookDamage>,
}

impl Strength {
    /// Whether a von Mises stress `eq` (Pa) is surely below the yield stress at specific internal
    /// energy `e`, from a bound that costs no powers or logarithms (most particles of an impact
    /// stay elastic). `false` means only "evaluate the yield stress".
    pub fn surely_elastic(&self, eq: Real, e: Real) -> bool {
        match self.yield_model {
            Yield::Elastic => true,
            Yield::VonMises(y) => eq <= y,
            Yield::LinearHardening { y0, modulus } => modulus >= 0.0 && eq <= y0,
            Yield::JohnsonCook { law, specific_heat } => {
                let t = temperature(&law, specific_heat, e);
                law.flow_stress_floor(t).is_some_and(|floor| eq <= floor)
            }
        }
    }

    /// The yield stress now (Pa), `None` for an elastic material.
    pub fn yield_stress(&self, eps_p: Real, rate: Real, e: Real) -> Option<Real> {
        match self.yield_model {
            Yield::Elastic => None,
            Yield::VonMises(y) => Some(y),
            Yield::LinearHardening { y0, modulus } => Some(y0 + modulus * eps_p),
            Yield::JohnsonCook { law, specific_heat } => {
                let t = temperature(&law, specific_heat, e);
                Some(law.flow_stress(eps_p, rate, t))
            }
        }
    }
}

impl Strength {
    /// The Johnson-Cook failure strain eps_f = (D1 + D2 exp(D3 sigma*)) (1 + D4 ln rate*)
    /// (1 + D5 T*), floored at 1e-6 (the 6061-T6 set goes negative above sigma* of about 1.35,
    /// where it means immediate failure). The rate and temperature terms use the Johnson-Cook
    /// strength law's reference rate, room and melt temperatures and T = T_room + e / c_v; with
    /// another yield model they are 1. `None` without damage.
    pub fn failure_strain(&self, sigma_star: Real, rate: Real, e: Real) -> Option<Real> {
        let d = self.damage?;
        let mut ef = d.failure_strain_reference(sigma_star);
        if let Yield::JohnsonCook { law, specific_heat } = self.yield_model {
            let rate_star = (rate / law.ref_strain_rate).max(1.0);
            let t_star = law.homologous(temperature(&law, specific_heat, e));
            ef *= (1.0 + d.d4 * rate_star.ln()) * (1.0 + d.d5 * t_star);
        }
        Some(ef.max(1e-6))
    }
}

/// The temperature (K) at specific internal energy `e` (J/kg): T_room + e / c_v, with no
/// cooling below room temperature.
#[inline]
fn temperature(law: &JohnsonCook, specific_heat: Real, e: Real) -> Real {
    law.t_room + e.max(0.0) / specific_heat
}

/// The out-of-plane diagonal entry of the deviator (each missing direction), from tr S = 0.
#[inline]
fn missing_diagonal<const D: usize>(s: &Tensor<D>) -> Real {
    if D >= 3 {
        return 0.0;
    }
    let tr: Real = (0..D).map(|k| s[k][k]).sum();
    -tr / (3 - D) as Real
}

/// Von Mises equivalent stress sqrt(3/2 S:S), the missing directions included.
pub fn von_mises<const D: usize>(s: &Tensor<D>) -> Real {
    let mut ss = 0.0;
    for a in 0..D {
        for b in 0..D {
            ss += s[a][b] * s[a][b];
        }
    }
    let m = missing_diagonal(s);
    ss += (3 - D.min(3)) as Real * m * m;
    (1.5 * ss).sqrt()
}

/// The Jaumann deviatoric stress rate from the velocity gradient L (L[a][b] = dv_a/dx_b):
/// dS/dt = 2G (eps_dot - tr(eps_dot)/3 I) + S Omega^T + Omega S, with the equivalent strain
/// rate sqrt(2/3 eps':eps').
///
/// `hoop`: the axisymmetric hoop strain rate v_r / r, the third diagonal of the strain rate in
/// an r-z run; `None` in a plane run, where the missing directions have no strain rate.
pub fn jaumann_rate<const D: usize>(
    s: &Tensor<D>,
    l: &Tensor<D>,
    g: Real,
    hoop: Option<Real>,
) -> (Tensor<D>, Real) {
    let mut eps = [[0.0; D]; D];
    let mut om = [[0.0; D]; D];
    for a in 0..D {
        for b in 0..D {
            eps[a][b] = 0.5 * (l[a][b] + l[b][a]);
            om[a][b] = 0.5 * (l[a][b] - l[b][a]);
        }
    }
    let tr: Real = ((0..D).map(|k| eps[k][k]).sum::<Real>() + hoop.unwrap_or(0.0)) / 3.0;
    let mut ds = [[0.0; D]; D];
    let mut dev2 = 0.0;
    for a in 0..D {
        for b in 0..D {
            let d = eps[a][b] - if a == b { tr } else { 0.0 };
            dev2 += d * d;
            let mut rot = 0.0;
            for c in 0..D {
                rot += s[a][c] * om[b][c] + om[a][c] * s[c][b];
            }
            ds[a][b] = 2.0 * g * d + rot;
        }
    }
    // The missing directions carry -tr/3 each in the strain deviator (the hoop direction its
    // own rate minus tr/3; its stress is -(trace of the in-plane deviator) either way).
    match hoop {
        Some(h) => dev2 += (h - tr) * (h - tr),
        None => dev2 += (3 - D.min(3)) as Real * tr * tr,
    }
    (ds, (2.0 / 3.0 * dev2).sqrt())
}

/// Radial return onto the yield surface: scales S to the yield stress and returns the plastic
/// strain increment (sigma_eq - Y) / (3 G).
pub fn radial_return<const D: usize>(s: &mut Tensor<D>, y: Real, g: Real) -> Real {
    let eq = von_mises(s);
    if eq <= y || eq == 0.0 {
        return 0.0;
    }
    let f = y.max(0.0) / eq;
    for row in s.iter_mut() {
        for v in row.iter_mut() {
            *v *= f;
        }
    }
    (eq - y.max(0.0)) / (3.0 * g)
}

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
fn positive_part_3(a: &[[Real; 3]; 3]) -> Option<[[Real; 3]; 3]> {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniaxial strain (1-D): S_yy = S_zz = -S_xx/2, so sigma_eq = 3/2 |S_xx|; plane strain
    /// pure shear: sigma_eq = sqrt(3) |S_xy|.
    #[test]
    fn von_mises_with_missing_directions() {
        assert!((von_mises(&[[2.0]]) - 3.0).abs() < 1e-15);
        assert!((von_mises(&[[0.0, 1.0], [1.0, 0.0]]) - 3f64.sqrt()).abs() < 1e-15);
        let s3 = [[2.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];
        assert!((von_mises(&s3) - 3.0).abs() < 1e-15);
    }

    /// Radial return lands on the yield surface and returns (sigma_eq - Y) / 3G.
    #[test]
    fn radial_return_to_the_surface() {
        let mut s = [[1.0, 0.5], [0.5, -0.2]];
        let eq = von_mises(&s);
        let dep = radial_return(&mut s, 0.5 * eq, 10.0);
        assert!((von_mises(&s) - 0.5 * eq).abs() < 1e-14);
        assert!((dep - 0.5 * eq / 30.0).abs() < 1e-15);
    }

    /// A rigid rotation leaves the invariant unchanged to first order; pure stretch builds 2G.
    #[test]
    fn jaumann_rate_basics() {
        let (ds, rate) = jaumann_rate(&[[0.0]], &[[1.0]], 5.0, None);
        // 1-D: eps' = 1 - 1/3 = 2/3, dS = 2G 2/3; equivalent rate sqrt(2/3 (4/9 + 2/9)) = 2/3.
        assert!((ds[0][0] - 20.0 / 3.0).abs() < 1e-14 && (rate - 2.0 / 3.0).abs() < 1e-14);
        let s = [[1.0, 0.0], [0.0, -1.0]];
        let spin = [[0.0, -1.0], [1.0, 0.0]];
        let (ds, _) = jaumann_rate(&s, &spin, 5.0, None);
        let work: f64 = (0..2)
            .flat_map(|a| (0..2).map(move |b| (a, b)))
            .map(|(a, b)| s[a][b] * ds[a][b])
            .sum();
        assert!(work.abs() < 1e-14);
    }

    /// The failure strain's terms: at the reference rate and room temperature it is the
    /// stress-triaxiality term; at T* = 0.5 the 6061-T6 set's D5 = 1.6 multiplies it by 1.8.
    #[test]
    fn failure_strain_terms() {
        let lib = ricochet_materials::MaterialLibrary::embedded().unwrap();
        let al = lib.get("al6061-t6").unwrap();
        let st = Strength {
            shear_modulus: al.shear_modulus(),
            yield_model: Yield::JohnsonCook {
                law: al.strength,
                specific_heat: al.specific_heat,
            },
            damage: Some(al.damage),
        };
        let base = al.damage.failure_strain_reference(-0.5);
        assert!((st.failure_strain(-0.5, 1.0, 0.0).unwrap() - base).abs() < 1e-15);
        let e_half = 0.5 * (al.strength.t_melt - al.strength.t_room) * al.specific_heat;
        let hot = st.failure_strain(-0.5, 1.0, e_half).unwrap();
        assert!((hot / base - (1.0 + al.damage.d5 * 0.5)).abs() < 1e-12);
        assert_eq!(st.failure_strain(3.0, 1.0, 0.0).unwrap(), 1e-6);
        let elastic = Strength { damage: None, ..st };
        assert!(elastic.failure_strain(0.0, 1.0, 0.0).is_none());
    }

    /// Eigen-decompositions reconstruct the tensor, in 2 and 3 D.
    #[test]
    fn eigen_reconstructs() {
        fn check<const D: usize>(a: Tensor<D>) {
            let (l, v) = sym_eigen(&a);
            // The Jacobi sweeps stop at 1e-14 of the norm; 1e-12 of it leaves round-off room.
            let norm = a
                .iter()
                .flatten()
                .map(|x| x * x)
                .sum::<f64>()
                .sqrt()
                .max(1.0);
            for i in 0..D {
                for j in 0..D {
                    let r: f64 = (0..D).map(|k| l[k] * v[i][k] * v[j][k]).sum();
                    assert!((r - a[i][j]).abs() < 1e-12 * norm, "{a:?}");
                }
            }
        }
        check([[2.0, 1.0], [1.0, -3.0]]);
        check([[4.0, 1.0, -2.0], [1.0, 2.0, 0.5], [-2.0, 0.5, -1.0]]);
        let r = artificial_stress(&[[3.0, 0.0], [0.0, -1.0]], 2.0, 0.3);
        assert!((r[0][0] + 0.3 * 3.0 / 4.0).abs() < 1e-15 && r[1][1].abs() < 1e-15);
        // Nearly degenerate and diagonal-dominant cases converge too.
        check([
            [1.0, 1e-9, 0.0],
            [1e-9, 1.0, 1e-12],
            [0.0, 1e-12, 1.0 + 1e-15],
        ]);
        check([[1e6, 1.0, 2.0], [1.0, -1e6, 3.0], [2.0, 3.0, 5.0]]);
    }

    /// The closed-form positive part agrees with the Jacobi decomposition on 20 000 random
    /// symmetric tensors (entries in [-1, 1]; a quarter nearly isotropic, a quarter with two
    /// eigenvalues 2e-9 apart across zero) to 1e-8 of the norm.
    #[test]
    fn closed_form_positive_part_matches_jacobi() {
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            2.0 * ((seed >> 11) as f64 / (1u64 << 53) as f64) - 1.0
        };
        let (mut worst, mut fallbacks) = (0.0f64, 0);
        for k in 0..20_000 {
            let mut a = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in i..3 {
                    a[i][j] = rnd();
                    a[j][i] = a[i][j];
                }
            }
            match k % 4 {
                // Nearly repeated eigenvalues: a scaled identity plus a small perturbation.
                0 => {
                    for i in 0..3 {
                        for j in 0..3 {
                            a[i][j] *= 1e-6;
                        }
                        a[i][i] += 0.3;
                    }
                }
                // Two eigenvalues a hair apart across zero, in random axes: (0.8, 1e-9, -1e-9).
                1 => {
                    let (_, r) = sym_eigen(&a);
                    let l = [0.8, 1e-9, -1e-9];
                    for i in 0..3 {
                        for j in 0..3 {
                            a[i][j] = (0..3).map(|m| l[m] * r[i][m] * r[j][m]).sum();
                        }
                    }
                }
                _ => {}
            }
            let (l, v) = sym_eigen(&a);
            let mut want = [[0.0; 3]; 3];
            for m in 0..3 {
                if l[m] > 0.0 {
                    for i in 0..3 {
                        for j in 0..3 {
                            want[i][j] += l[m] * v[i][m] * v[j][m];
                        }
                    }
                }
            }
            let norm = a.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
            let got = positive_part_3(&a).unwrap_or(want);
            fallbacks += positive_part_3(&a).is_none() as usize;
            for i in 0..3 {
                for j in 0..3 {
                    worst = worst.max((got[i][j] - want[i][j]).abs() / norm);
                }
            }
        }
        // Where two eigenvalues straddle zero 2e-9 apart, the eigenvector of either is
        // ill-conditioned and the error is bounded by the gap: 2.5e-9 of the norm here, and
        // 7.4e-9 measured; elsewhere it is round-off. 1e-8 of the norm: four times the gap.
        assert!(
            worst < 1e-8,
            "worst {worst:e}, {fallbacks} fallbacks to Jacobi"
        );
    }

    /// The artificial stress in 3-D: R = -eps / rho^2 sum over positive principal stresses of
    /// lambda e e^T, checked on a rotated diag(5, -2, 1) (the Gershgorin shortcut must not
    /// drop it); a fully compressed stress, which the shortcut skips, gives exactly zero.
    /// The 2-D closed form (no trigonometry) is the eigen-decomposition's sum over the tensile
    /// principal stresses, to round-off (1e-13 of the norm), in all three cases: both tensile,
    /// one, none; also for a near-isotropic and a pure-shear tensor.
    #[test]
    fn artificial_stress_in_2d_is_the_positive_part() {
        let cases = [
            [[3.0, 1.0], [1.0, 2.0]],
            [[2.0, 1.5], [1.5, -3.0]],
            [[-2.0, 0.5], [0.5, -3.0]],
            [[0.0, 4.0], [4.0, 0.0]],
            [[1.0, 1e-12], [1e-12, 1.0 + 1e-15]],
            [[-1e9, 3e8], [3e8, 2e8]],
        ];
        for a in cases {
            let r = artificial_stress(&a, 2.0, 0.3);
            let (l, v) = sym_eigen(&a);
            let norm = a.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
            for i in 0..2 {
                for j in 0..2 {
                    let want: f64 = (0..2)
                        .filter(|&k| l[k] > 0.0)
                        .map(|k| -0.3 * l[k] / 4.0 * v[i][k] * v[j][k])
                        .sum();
                    assert!((r[i][j] - want).abs() <= 1e-13 * norm, "{a:?}: {r:?}");
                }
            }
        }
    }

    #[test]
    fn artificial_stress_in_3d() {
        let (c, s) = (0.6f64, 0.8f64);
        let q = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
        let l = [5.0, -2.0, 1.0];
        let mut sigma = [[0.0; 3]; 3];
        let mut want = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                for k in 0..3 {
                    sigma[a][b] += l[k] * q[a][k] * q[b][k];
                    want[a][b] += -0.3 * l[k].max(0.0) / 4.0 * q[a][k] * q[b][k];
                }
            }
        }
        let r = artificial_stress(&sigma, 2.0, 0.3);
        for a in 0..3 {
            for b in 0..3 {
                assert!((r[a][b] - want[a][b]).abs() < 1e-14, "{r:?}");
            }
        }
        let compressed = [[-5.0, 1.0, 0.5], [1.0, -4.0, 0.2], [0.5, 0.2, -3.0]];
        assert_eq!(artificial_stress(&compressed, 2.0, 0.3), [[0.0; 3]; 3]);
        // Compressed on every axis, yet a principal stress is tensile: no shortcut.
        let shear = [[-1.0, 3.0, 0.0], [3.0, -1.0, 0.0], [0.0, 0.0, -1.0]];
        let r = artificial_stress(&shear, 1.0, 0.3);
        assert!((r[0][0] + 0.3 * 2.0 / 2.0).abs() < 1e-14, "{r:?}");
    }
}
