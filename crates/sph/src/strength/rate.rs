//! The deviatoric stress rate (Jaumann, with an elastic shear modulus) and the von Mises
//! stress with the strain-free missing directions of 1-D and 2-D.

use ricochet_units::Real;

use super::Tensor;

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
