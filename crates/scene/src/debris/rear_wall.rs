//! The rear wall's evidence and verdict: the hole and detached fragments that decide it
//! (`wall_failure.rs`), and beside them the mass through its rear face, bulge and damage, and
//! the debris that can still reach it.

use std::collections::HashMap;

use ricochet_sph::Simulation;
use ricochet_units::Real;
use serde::Serialize;

use super::*;

impl Debris {
    /// Whether material at `x` moving with `v` (scene coordinates) can still damage the rear
    /// wall: faster than 1 % of the impact speed, in front of the wall's rear face (the wall
    /// included), not moving away from it (v_z >= 0), and not beside it moving further out.
    /// Sideways debris inside the wall's extent counts (a plate may turn it toward the wall).
    pub(super) fn can_reach_rear_wall(&self, x: &[Real; 3], v: &[Real; 3]) -> bool {
        if x[2] >= self.rear_z || v[2] < 0.0 || dot(v, v) <= self.slow * self.slow {
            return false;
        }
        let lateral = if self.axi { 1 } else { 2 };
        (0..lateral).all(|k| {
            let [lo, hi] = self.rear_lateral[k];
            let beside = (x[k] < lo && v[k] <= 0.0) || (x[k] > hi && v[k] >= 0.0);
            !beside
        })
    }

    /// Mass (kg) beyond the rear wall's rear face: of other bodies, and of the wall's own failed
    /// material that has come off (detached spall: no chain of wall particles, each within a
    /// support of the next, joins it to the wall's intact material). Failed material still
    /// joined to the wall is a crack or attached spall: critical, not fail. Likewise intact
    /// material of another shield part joined through intact material to the intact wall is a
    /// plate joined to the wall and carried by its bulge, not material through it (on the
    /// paper lattice the third plate's joint particles lie within the wall's thickness, and a
    /// 1.5 mm bulge carried them past the rear face plus a spacing: a false `fail`). The
    /// projectile's material, failed shield material and other bodies beyond the face always
    /// count.
    pub(super) fn through<const D: usize>(&self, sim: &Simulation<D>) -> (Real, Real) {
        let p = &sim.particles;
        let (mut other, mut spall) = (0.0, 0.0);
        if !self.rear_z.is_finite() {
            return (0.0, 0.0);
        }
        let (mut candidates, mut attached) = (Vec::new(), Vec::new());
        for i in 0..p.len() {
            let part = &self.parts[p.body[i] as usize];
            let z = lift3(&p.x[i])[2];
            if z > self.rear_z + part.spacing_m {
                match part.role {
                    PartRole::RearWall if p.damage[i] >= 1.0 => candidates.push(i),
                    PartRole::RearWall => {}
                    PartRole::Bumper | PartRole::Plate if p.damage[i] < 1.0 => attached.push(i),
                    _ => other += p.mass[i],
                }
            }
        }
        if candidates.is_empty() && attached.is_empty() {
            return (self.mirror.copies() * other, 0.0);
        }
        let wall: Vec<usize> = (0..p.len())
            .filter(|&i| self.parts[p.body[i] as usize].role == PartRole::RearWall)
            .collect();
        let link = wall
            .iter()
            .map(|&i| ricochet_sph::kernel::SUPPORT * p.h[i])
            .fold(0.0, Real::max);
        if !candidates.is_empty() {
            let points: Vec<[Real; 3]> = wall.iter().map(|&i| lift3(&p.x[i])).collect();
            let intact: Vec<bool> = wall.iter().map(|&i| p.damage[i] < 1.0).collect();
            let joined = joined_to(&points, &intact, link);
            let at: HashMap<usize, usize> = wall.iter().enumerate().map(|(k, &i)| (i, k)).collect();
            for i in candidates {
                if !joined[at[&i]] {
                    spall += p.mass[i];
                }
            }
        }
        if !attached.is_empty() {
            // Chains through intact material only: the intact wall (seeds) and the intact
            // material of other parts beyond the face.
            let wall_intact: Vec<usize> = wall.into_iter().filter(|&i| p.damage[i] < 1.0).collect();
            let mut points: Vec<[Real; 3]> = wall_intact.iter().map(|&i| lift3(&p.x[i])).collect();
            let mut seeds = vec![true; points.len()];
            points.extend(attached.iter().map(|&i| lift3(&p.x[i])));
            seeds.resize(points.len(), false);
            let joined = joined_to(&points, &seeds, link);
            for (k, &i) in attached.iter().enumerate() {
                if !joined[wall_intact.len() + k] {
                    other += p.mass[i];
                }
            }
        }
        // Spall joined to the wall only across a plane is joined within the model too (a
        // reflected neighbour is farther than the unreflected one).
        let c = self.mirror.copies();
        (c * other, c * spall)
    }

    /// The rear wall's evidence and the verdict now: `fail` when a hole opened at a history
    /// row (it is final) or detached fragments move away from the wall now; `critical` when the
    /// wall failed somewhere (damage 1) or bulged more than its thickness, with no hole and
    /// nothing detached; else `pass`. The mass through the rear face is evidence, not a rule.
    pub fn rear_wall<const D: usize>(&self, sim: &Simulation<D>) -> Option<RearWall> {
        if !self.rear_z.is_finite() {
            return None;
        }
        let (through, _) = self.through(sim);
        let now = self.wall_failure(sim);
        let hole = self.state.wall_hole_area.max(now.hole_area);
        let wall = self
            .parts
            .iter()
            .filter(|q| q.role == PartRole::RearWall)
            .map(|q| q.thickness_m)
            .fold(0.0, Real::max);
        let perforated = hole > 0.0;
        let detached = now.fragments > 0;
        let verdict = if perforated || detached {
            "fail"
        } else if self.state.max_damage >= 1.0 || self.state.max_bulge_m > wall {
            "critical"
        } else {
            "pass"
        };
        // Equivalent diameter of the open area (its width in 2-D).
        let hole_mm = if self.axi || D == 3 {
            2e3 * (hole / std::f64::consts::PI).sqrt()
        } else {
            hole * 1e3
        };
        let (permanent, swing) = late_bulge(&self.state.bulge_history);
        Some(RearWall {
            permanent_bulge_mm: permanent * 1e3,
            bulge_swing_mm: swing * 1e3,
            bulge_settled: swing <= SETTLED_SWING * permanent.abs(),
            verdict,
            perforated,
            hole_diameter_mm: hole_mm,
            hole_opened_us: self.state.wall_hole_time_s.map(|t| t * 1e6),
            detached_fragments: now.fragments,
            spall_mass_g: now.detached_mass * 1e3,
            detached_momentum_n_s: now.detached_momentum_z,
            largest_detached_piece_particles: now.largest_piece_particles,
            min_fragment_particles: self.min_fragment_particles() as u32,
            max_bulge_mm: self.state.max_bulge_m * 1e3,
            max_damage: self.state.max_damage,
            mass_through_g: through * 1e3,
            absorbed_energy_j: self.state.rear_absorbed_j,
        })
    }
}

/// The rear wall's verdict and evidence (`summary.json`'s `rear_wall`; per m in 2-D).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RearWall {
    pub verdict: &'static str,
    /// A hole opened through the wall (`hole_diameter_mm` > 0).
    pub perforated: bool,
    /// The largest open area seen, as the diameter of a disc of that area (mm; the open width
    /// in 2-D), and when it first opened.
    pub hole_diameter_mm: Real,
    pub hole_opened_us: Option<Real>,
    /// Detached fragments moving away from the rear face at the end, their mass (g) and
    /// momentum along +z (N s), the largest detached piece beyond the face in particles
    /// (counted or not) and the smallest that counts.
    pub detached_fragments: u32,
    pub spall_mass_g: Real,
    pub detached_momentum_n_s: Real,
    pub largest_detached_piece_particles: u32,
    pub min_fragment_particles: u32,
    pub max_bulge_mm: Real,
    /// The permanent deflection: the mean bulge over the last fifth of the run (mm), the
    /// bulge's swing (max - min) there, and whether the wall has settled (the swing within
    /// [`SETTLED_SWING`] of the mean). A wall still ringing or still being hit needs a longer
    /// run (`end_time_us`) before its deflection is the protrusion a test would measure.
    pub permanent_bulge_mm: Real,
    pub bulge_swing_mm: Real,
    pub bulge_settled: bool,
    pub max_damage: Real,
    /// Material of other bodies (and failed shield material) beyond the rear face: evidence.
    pub mass_through_g: Real,
    /// The energy the wall's material took up: its kinetic plus internal energy at the last
    /// history row less that at the first (J, J/m in 2-D), the SPH counterpart of the ray
    /// tracer's rear-wall energy.
    pub absorbed_energy_j: Real,
}

/// A settled wall's bulge swings by at most this fraction of its mean over the last fifth of
/// the run (the 10 % to which two spacings must agree for a converged measure).
pub const SETTLED_SWING: Real = 0.1;

/// The mean and the swing (max - min) of the bulge over the last fifth of the run's rows (m).
pub(super) fn late_bulge(h: &[(Real, Real)]) -> (Real, Real) {
    let Some(&(t_end, _)) = h.last() else {
        return (0.0, 0.0);
    };
    let t0 = h.first().map_or(0.0, |x| x.0);
    let from = t_end - 0.2 * (t_end - t0);
    let late: Vec<Real> = h.iter().filter(|x| x.0 >= from).map(|x| x.1).collect();
    let mean = late.iter().sum::<Real>() / late.len() as Real;
    let (lo, hi) = late
        .iter()
        .fold((Real::INFINITY, Real::NEG_INFINITY), |(l, u), &b| {
            (l.min(b), u.max(b))
        });
    (mean, hi - lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_late_bulge_is_the_last_fifths_mean_and_swing() {
        // A bulge that rises to 2 mm and rings by +-0.05 mm over the last fifth: 2 mm, swing
        // 0.1 mm (settled: 5 %); one still rising is not settled.
        let ringing: Vec<(Real, Real)> = (0..=100)
            .map(|k| {
                let t = k as Real;
                (
                    t,
                    if t < 50.0 {
                        2e-3 * t / 50.0
                    } else {
                        2e-3 + 5e-5 * (t * 1.7).sin()
                    },
                )
            })
            .collect();
        let (m, s) = late_bulge(&ringing);
        assert!((m - 2e-3).abs() < 2e-5 && s <= 1e-4 && s > 5e-5, "{m} {s}");
        assert!(s <= SETTLED_SWING * m);
        let rising: Vec<(Real, Real)> = (0..=100).map(|k| (k as Real, 2e-5 * k as Real)).collect();
        let (m, s) = late_bulge(&rising);
        assert!(s > SETTLED_SWING * m, "{m} {s}");
        assert_eq!(late_bulge(&[]), (0.0, 0.0));
    }
}
