//! The CSV history: per row the time, step, and each body's energies and momentum.

use std::fmt::Write as _;

use ricochet_units::Real;

use crate::sim::Simulation;

/// The CSV header of the history: time in us, then per body kinetic, internal and total energy
/// (J) and momentum (kg m/s per component).
pub fn history_header<const D: usize>(bodies: usize) -> String {
    let mut s = String::from("time_us");
    for b in 0..bodies {
        let _ = write!(s, ",kinetic_j_body{b},internal_j_body{b},total_j_body{b}");
        for k in 0..D {
            let _ = write!(s, ",momentum_kg_m_s_{}_body{b}", ["x", "y", "z"][k]);
        }
    }
    s.push('\n');
    s
}

/// One CSV history row for the current state.
pub fn history_row<const D: usize>(sim: &Simulation<D>, bodies: usize) -> String {
    let p = &sim.particles;
    let mut kin = vec![0.0; bodies];
    let mut int = vec![0.0; bodies];
    let mut mom = vec![[0.0; D]; bodies];
    for i in 0..p.len() {
        let b = (p.body[i] as usize).min(bodies.saturating_sub(1));
        let v2: Real = p.v[i].iter().map(|c| c * c).sum();
        kin[b] += 0.5 * p.mass[i] * v2;
        int[b] += p.mass[i] * p.e[i];
        for k in 0..D {
            mom[b][k] += p.mass[i] * p.v[i][k];
        }
    }
    let mut s = format!("{:e}", sim.time * 1e6);
    for b in 0..bodies {
        let _ = write!(s, ",{:e},{:e},{:e}", kin[b], int[b], kin[b] + int[b]);
        for k in 0..D {
            let _ = write!(s, ",{:e}", mom[b][k]);
        }
    }
    s.push('\n');
    s
}
