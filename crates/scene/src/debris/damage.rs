//! Damage sites: the centre of each plate's damage, and the debris paths between the sites of
//! consecutive plates (the measured trajectory angles).

use ricochet_sph::Simulation;
use ricochet_units::Real;

use super::*;

impl Debris {
    /// The debris path as damage sites: per damaged part (damage >= 0.5; centre of the initial
    /// positions, mass-weighted; the projectile left out) in the order the parts were first
    /// damaged, paired with its predecessor: the latest part damaged before it whose site is
    /// not across the aim point from its own (a symmetric shot splits left and right; each
    /// side is one path). Returns (predecessor, part) with their sites.
    pub fn damage_paths<const D: usize>(&self, sim: &Simulation<D>) -> Vec<(Site, Site)> {
        let sites = self.damage_sites(sim);
        let side = |x: &[Real; 3]| {
            let d = x[0] - self.aim[0];
            if d.abs() < 0.5 * self.diameter {
                0
            } else if d > 0.0 {
                1
            } else {
                -1
            }
        };
        let mut out = Vec::new();
        for k in 1..sites.len() {
            let b = sites[k];
            if let Some(a) = sites[..k]
                .iter()
                .rev()
                .find(|a| side(&a.1) * side(&b.1) >= 0)
            {
                out.push((*a, b));
            }
        }
        out
    }

    /// Centres of the damage sites (damage >= 0.5, initial positions, mass-weighted) per part,
    /// in the order the parts were first damaged; the projectile is left out.
    pub fn damage_sites<const D: usize>(&self, sim: &Simulation<D>) -> Vec<(usize, [Real; 3])> {
        let p = &sim.particles;
        let mut acc: Vec<([Real; 3], Real)> = vec![([0.0; 3], 0.0); self.parts.len()];
        for i in 0..p.len() {
            let b = p.body[i] as usize;
            if self.parts[b].role == PartRole::Projectile || p.damage[i] < 0.5 {
                continue;
            }
            for r in self.mirror.reflections() {
                let x = Mirror::reflect(r, self.x0[p.id[i] as usize]);
                let to = self.mirror.part_of(r, b);
                for k in 0..3 {
                    acc[to].0[k] += p.mass[i] * x[k];
                }
                acc[to].1 += p.mass[i];
            }
        }
        let mut out: Vec<(usize, [Real; 3], Real)> = acc
            .into_iter()
            .enumerate()
            .filter(|(_, (_, m))| *m > 0.0)
            .map(|(b, (s, m))| {
                (
                    b,
                    [s[0] / m, s[1] / m, s[2] / m],
                    self.state.first_damage[b].unwrap_or(Real::INFINITY),
                )
            })
            .collect();
        out.sort_by(|a, b| a.2.total_cmp(&b.2));
        out.into_iter().map(|(b, c, _)| (b, c)).collect()
    }
}

/// A damage site: the part and the centre of its damage (m, scene coordinates).
pub type Site = (usize, [Real; 3]);
