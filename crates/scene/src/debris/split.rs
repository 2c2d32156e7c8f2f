//! How the first impact divides the debris (`bumper_split` in summary.json): the projectile's
//! and the bumper's material behind the bumper's rear face (the transmitted cloud), in front of
//! its struck face (the ricochet cloud, with the spray thrown back) and still within its
//! thickness, with mass, kinetic energy and momentum per side. It is what the ray tracer's
//! debris model states per impact (the transmitted and ricochet mass, speed and direction), so
//! single-plate shots calibrate it (`ricochet sph calibrate`, docs/ray-tracing.md).
//!
//! The sides are cut by position along the bumper's normal against its faces at the start, each
//! side's material faster than 1 % of the impact speed and not heading back into the plate.
//! Bumper material counts only as debris (fully damaged and moved more than a spacing): a plate
//! that bulges but holds stays in the plate.

use ricochet_sph::Simulation;
use ricochet_units::Real;
use serde::Serialize;

use super::*;

/// One side of the bumper (SI in the fields' units; per metre of depth in 2-D).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct SplitSide {
    pub projectile_mass_g: Real,
    pub plate_mass_g: Real,
    /// All the side's material.
    pub kinetic_energy_j: Real,
    /// The projectile's material only.
    pub projectile_kinetic_energy_j: Real,
    /// Scene x, y, z (kg m/s).
    pub momentum_kg_m_s: [Real; 3],
    /// The momentum's angle from the bumper's normal (deg; 0 straight through, 180 straight
    /// back), NaN for an empty side.
    pub angle_from_normal_deg: Real,
    /// How fast the side's material spreads about its mean direction: the half-angle of the
    /// cone whose edge moves at the mass-weighted RMS of the velocity across the mean velocity
    /// times sqrt(2) (a uniformly filled round cloud; sqrt(3) for the plane-strain strip) over
    /// the mean speed (deg; 0 for an empty side).
    pub spread_half_angle_deg: Real,
}

/// The bumper's split at the end of the run ([module docs](self)).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BumperSplit {
    pub plate: String,
    /// The projectile's mass and kinetic energy at the start (g, J; the whole scene's).
    pub projectile_mass_g: Real,
    pub projectile_kinetic_energy_j: Real,
    /// Behind the rear face and moving on, in front of the struck face and moving back, and the
    /// rest (within the thickness, or outside it but moving toward the plate).
    pub transmitted: SplitSide,
    pub ricochet: SplitSide,
    pub in_plate: SplitSide,
    pub time_us: Real,
}

impl Debris {
    /// The split of the bumper's impact now; `None` without a bumper or a projectile.
    /// `projectile_kinetic_j` is the projectile's kinetic energy at the start (the whole
    /// scene's, the built scene's `initial_kinetic`).
    pub fn bumper_split<const D: usize>(
        &self,
        sim: &Simulation<D>,
        projectile_kinetic_j: Real,
    ) -> Option<BumperSplit> {
        let b = self.parts.iter().position(|q| q.role == PartRole::Bumper)?;
        let proj = self
            .parts
            .iter()
            .position(|q| q.role == PartRole::Projectile)?;
        let n = self.parts[b].normal;
        let half = 0.5 * self.parts[b].spacing_m;
        // The faces at the start, along the normal.
        let (mut front, mut rear) = (Real::INFINITY, Real::NEG_INFINITY);
        for (x, &body) in self.x0.iter().zip(&self.body0) {
            if body as usize == b {
                let s = dot(x, &n);
                front = front.min(s - half);
                rear = rear.max(s + half);
            }
        }
        if !front.is_finite() {
            return None;
        }
        let p = &sim.particles;
        let mut sides = [
            SplitSide::default(),
            SplitSide::default(),
            SplitSide::default(),
        ];
        let mut m0 = 0.0;
        let mut side_of: Vec<Option<usize>> = vec![None; p.len()];
        for i in 0..p.len() {
            let body = p.body[i] as usize;
            if body != b && body != proj {
                continue;
            }
            let x = lift3(&p.x[i]);
            let v = lift3(&p.v[i]);
            let is_proj = body == proj;
            let debris = self.is_debris(sim, i);
            // A side's material has left the plate: faster than the observer's `slow` (1 % of
            // the impact speed) and not heading back into it (within 60 deg of the normal into
            // the plate). What lies in front of the struck face at rest or still moving into it
            // (the projectile's residue in a crater too deep to pass) stays with the plate; the
            // debris sliding off along a grazing plate does not.
            let s = dot(&x, &n);
            let (vn, speed) = (dot(&v, &n), dot(&v, &v).sqrt());
            let left = speed > self.slow;
            let side = if !debris || (s >= front && s <= rear) || !left {
                2
            } else if s > rear && vn > -0.5 * speed {
                0
            } else if s < front && vn < 0.5 * speed {
                1
            } else {
                2
            };
            side_of[i] = Some(side);
            let t = &mut sides[side];
            let k = 0.5 * p.mass[i] * dot(&v, &v);
            if is_proj {
                t.projectile_mass_g += p.mass[i] * 1e3;
                t.projectile_kinetic_energy_j += k;
                m0 += p.mass[i];
            } else {
                t.plate_mass_g += p.mass[i] * 1e3;
            }
            t.kinetic_energy_j += k;
            for r in self.mirror.reflections() {
                let w = Mirror::reflect(r, v);
                for a in 0..3 {
                    t.momentum_kg_m_s[a] += p.mass[i] * w[a];
                }
            }
        }
        // In r-z the rings' radial momentum cancels in the whole body: only the axial is real.
        if self.axi {
            for t in &mut sides {
                t.momentum_kg_m_s[0] = 0.0;
            }
        }
        // Across each side's mean velocity, in a second pass (a reflection leaves the square of
        // the cross component as it is).
        let mean: Vec<([Real; 3], Real)> = sides
            .iter()
            .map(|t| {
                let m = t.projectile_mass_g + t.plate_mass_g;
                let u = t.momentum_kg_m_s.map(|c| {
                    if m > 0.0 {
                        c / (m * 1e-3 * self.mirror.copies())
                    } else {
                        0.0
                    }
                });
                (u, dot(&u, &u).sqrt())
            })
            .collect();
        let mut cross = [0.0; 3];
        for i in 0..p.len() {
            let body = p.body[i] as usize;
            if body != b && body != proj {
                continue;
            }
            let Some(side) = side_of[i] else { continue };
            let (u, speed) = mean[side];
            if speed <= 0.0 {
                continue;
            }
            let v = lift3(&p.v[i]);
            let along = dot(&v, &u) / speed;
            let c2 = (dot(&v, &v) - along * along).max(0.0);
            // Reflected copies of a particle across the planes have the same cross speed only
            // when the mean lies in the planes, which the symmetric scene guarantees.
            cross[side] += p.mass[i] * c2;
        }
        let edge = if D == 2 && !self.axi { 3.0 } else { 2.0 };
        let copies = self.mirror.copies();
        for (k, t) in sides.iter_mut().enumerate() {
            let m = (t.projectile_mass_g + t.plate_mass_g) * 1e-3;
            let (_, speed) = mean[k];
            t.spread_half_angle_deg = if m > 0.0 && speed > 0.0 {
                ((edge * cross[k] / m).sqrt() / speed).atan().to_degrees()
            } else {
                0.0
            };
        }
        for t in &mut sides {
            t.projectile_mass_g *= copies;
            t.plate_mass_g *= copies;
            t.kinetic_energy_j *= copies;
            t.projectile_kinetic_energy_j *= copies;
            let m = &t.momentum_kg_m_s;
            let norm = dot(m, m).sqrt();
            t.angle_from_normal_deg = if norm > 0.0 {
                (dot(m, &n) / norm).clamp(-1.0, 1.0).acos().to_degrees()
            } else {
                Real::NAN
            };
        }
        let [transmitted, ricochet, in_plate] = sides;
        Some(BumperSplit {
            plate: self.parts[b].name.clone(),
            projectile_mass_g: m0 * copies * 1e3,
            projectile_kinetic_energy_j: projectile_kinetic_j,
            transmitted,
            ricochet,
            in_plate,
            time_us: sim.time * 1e6,
        })
    }
}
