//! The debris observer as the run sees it: the history columns, a sample per history row,
//! the per-particle fields of frames, the state kept beside checkpoints, the early stops and
//! the contact sampling after each step.

use std::fmt::Write as _;

use ricochet_sph::run::Observer;
use ricochet_sph::Simulation;
use ricochet_units::Real;

use super::*;

impl<const D: usize> Observer<D> for Debris {
    fn columns(&self) -> Vec<String> {
        [
            "kinetic_j_projectile_material",
            "kinetic_j_shield",
            "internal_j_all",
            "total_j_all",
            "mass_through_rear_face_g",
            "rear_wall_bulge_mm",
            "kinetic_j_in_cell_projectile",
            "kinetic_j_in_cell_shield",
            "kinetic_j_left_cell",
        ]
        .map(String::from)
        .to_vec()
    }

    fn sample(&mut self, sim: &Simulation<D>) -> Vec<Real> {
        let p = &sim.particles;
        self.classify(sim);
        let (mut kp, mut ks, mut int) = (0.0, 0.0, 0.0);
        // Kinetic energy inside the cell (projectile, shield material) and outside it.
        let (mut cp, mut cs, mut out) = (0.0, 0.0, 0.0);
        let mut bulge: Real = 0.0;
        let mut threat = 0.0;
        let mut wall_energy = 0.0;
        for i in 0..p.len() {
            let b = p.body[i] as usize;
            let v2: Real = p.v[i].iter().map(|c| c * c).sum();
            let k = 0.5 * p.mass[i] * v2;
            let x = lift3(&p.x[i]);
            if self.can_reach_rear_wall(&x, &lift3(&p.v[i])) {
                threat += k;
            }
            let inside = (0..3).all(|a| x[a] >= self.cell[a][0] && x[a] <= self.cell[a][1]);
            let projectile = self.parts[b].role == PartRole::Projectile;
            if projectile {
                kp += k;
            } else {
                ks += k;
            }
            match (inside, projectile) {
                (true, true) => cp += k,
                (true, false) => cs += k,
                (false, _) => out += k,
            }
            int += p.mass[i] * p.e[i];
            let part = &self.parts[b];
            if part.role == PartRole::RearWall {
                wall_energy += k + p.mass[i] * p.e[i];
                self.state.max_damage = self.state.max_damage.max(p.damage[i]);
                if p.damage[i] < 1.0 {
                    let id = p.id[i] as usize;
                    bulge = bulge.max(lift3(&p.x[i])[2] - self.x0[id][2]);
                }
            }
            if p.damage[i] >= 0.5 {
                for r in self.mirror.reflections() {
                    let b = self.mirror.part_of(r, b);
                    if self.state.first_damage[b].is_none() {
                        self.state.first_damage[b] = Some(sim.time);
                    }
                }
            }
        }
        let copies = self.mirror.copies();
        (kp, ks, int, threat) = (copies * kp, copies * ks, copies * int, copies * threat);
        let wall_energy = copies * wall_energy;
        let e0 = *self.state.rear_energy0_j.get_or_insert(wall_energy);
        self.state.rear_absorbed_j = wall_energy - e0;
        (cp, cs, out) = (copies * cp, copies * cs, copies * out);
        self.state.max_bulge_m = self.state.max_bulge_m.max(bulge);
        if self.rear_z.is_finite() {
            self.state.bulge_history.push((sim.time, bulge));
        }
        if self.state.hole_mm.is_none() && sim.time >= self.hole_time {
            self.state.hole_mm = self.bumper_hole(sim, self.diameter, self.axi);
            self.state.aperture = self.bumper_aperture(sim);
        }
        let (through, _) = self.through(sim);
        self.state.through_kg = through;
        let wall = self.wall_failure(sim);
        if wall.hole_area > 0.0 && self.state.wall_hole_time_s.is_none() {
            self.state.wall_hole_time_s = Some(sim.time);
        }
        self.state.wall_hole_area = self.state.wall_hole_area.max(wall.hole_area);
        if self.state.kinetic0_j == 0.0 {
            self.state.kinetic0_j = kp + ks;
        }
        self.state.kinetic_in_cell_j = [cp, cs];
        self.state.kinetic_left_cell_j = out;
        for (f, at) in [0.1, 0.01]
            .iter()
            .zip(self.state.in_cell_below_s.iter_mut())
        {
            if at.is_none() && self.state.kinetic0_j > 0.0 && cp + cs < f * self.state.kinetic0_j {
                *at = Some(sim.time);
            }
        }
        self.state.threat_j = threat;
        for c in self.cloud_totals(sim) {
            let _ = writeln!(
                self.state.rows,
                "{:e},{},{},{:e},{:e},{:e},{:e},{:e},{:e}",
                sim.time * 1e6,
                c.name,
                c.particles,
                c.mass_kg * 1e3,
                c.momentum[0],
                c.momentum[2],
                c.kinetic_j,
                c.direction_deg,
                c.representative_speed_m_s / 1e3
            );
        }
        vec![
            kp,
            ks,
            int,
            kp + ks + int,
            through * 1e3,
            bulge * 1e3,
            cp,
            cs,
            out,
        ]
    }

    fn fields(&self, sim: &Simulation<D>) -> Vec<(String, Vec<Real>)> {
        let p = &sim.particles;
        let cloud = (0..p.len())
            .map(|i| match self.state.cloud[p.id[i] as usize] {
                NONE => -1.0,
                c => c as Real,
            })
            .collect();
        vec![("cloud".into(), cloud)]
    }

    fn state(&self) -> String {
        serde_json::to_string(&self.state).unwrap_or_default()
    }

    /// A hole through the rear wall is final: the debris goes through it, so the verdict
    /// `fail` cannot change after it (detached spall is not used: a gap in the connectivity
    /// can close again).
    fn settled(&self, sim: &Simulation<D>) -> Option<String> {
        if let Some(f) = self.stop_when_spent {
            // After the first contact's window: before it the projectile itself is the threat.
            let lim = f * self.state.kinetic0_j;
            if self.rear_z.is_finite() && sim.time > self.window.1 && self.state.threat_j < lim {
                return Some(format!(
                    "nothing can damage the rear wall any more: {:.4e} J{} of kinetic energy can still reach it (the limit is {:.4e}, {f} of the initial)",
                    self.state.threat_j,
                    if D == 2 && !self.axi { "/m" } else { "" },
                    lim
                ));
            }
        }
        let area = self.state.wall_hole_area;
        (self.stop_when_perforated && self.rear_z.is_finite() && area > 0.0).then(|| {
            format!(
                "the rear wall is perforated: a hole of {:.4} mm2{} opened at {:.2} us",
                area * 1e6,
                if D == 2 && !self.axi { "/m" } else { "" },
                self.state.wall_hole_time_s.unwrap_or(sim.time) * 1e6
            )
        })
    }

    /// Contacts, every `contact_interval` (between the history rows); and the first-contact
    /// pressure: in the window from contact to two projectile transits
    /// after it, the k-th highest particle pressure with k one twentieth of the projectile's
    /// particles (at least 3), so the one-particle spike of the first SPH contact (up to
    /// twice the shock pressure) does not stand for the shocked state.
    fn after_step(&mut self, sim: &Simulation<D>) {
        if sim.time >= self.state.next_contact_s {
            self.classify(sim);
            self.state.next_contact_s = sim.time + self.contact_interval;
        }
        if (self.window.0..=self.window.1).contains(&sim.time) {
            self.record_gauges(sim);
            // Ranked in the whole scene: a mirrored particle stands for `copies` of them.
            let copies = self.mirror.copies() as usize;
            let whole = (self.parts.first().map_or(0, |p| p.particles) * copies / 20).max(3);
            let k = whole.div_ceil(copies);
            let mut top: Vec<Real> = sim.p.iter().copied().filter(|p| *p > 0.0).collect();
            if top.len() >= k {
                let (_, kth, _) = top.select_nth_unstable_by(k - 1, |a, b| b.total_cmp(a));
                self.state.peak_pressure_pa = self.state.peak_pressure_pa.max(*kth);
            }
        }
    }
}
