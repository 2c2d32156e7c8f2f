//! What a lattice check measures while the SPH run goes (an [`Observer`] of the run): debris
//! clouds by their history, energies of projectile and shield, the rear wall's evidence, the
//! first-contact pressure; and at the end the bumper hole, the damage sites and the verdict.
//! The rules are stated in docs/lattice-check.md; the numbers here are those rules.

// Vectors are indexed by component, as the equations are written.
#![allow(clippy::needless_range_loop)]

use std::collections::HashMap;
use std::fmt::Write as _;
use std::hash::{BuildHasherDefault, Hasher};

use rayon::prelude::*;
use ricochet_sph::run::Observer;
use ricochet_sph::Simulation;
use ricochet_units::Real;
use serde::{Deserialize, Serialize};

use crate::mirror::Mirror;
use crate::build::{Part, PartRole};

/// Grid cells by integer coordinates. The std hasher resists hostile keys, which cell indices
/// are not; this one (a multiply-rotate, as rustc's Fx) costs a few cycles per cell.
type CellMap<V> = HashMap<(i64, i64, i64), V, BuildHasherDefault<CellHasher>>;

#[derive(Default)]
struct CellHasher(u64);

impl Hasher for CellHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_i64(&mut self, v: i64) {
        self.write_u64(v as u64);
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

/// A particle with no cloud.
const NONE: u32 = u32::MAX;

/// Mass fractions of the projectile above which material through the rear face perforates the
/// wall, and detached spall fails it.
pub const PERFORATION_FRACTION: Real = 1e-3;

/// Which points are joined to a seed by a chain of points each within `link` of the next
/// (a flood fill over a grid of cell size `link`).
fn joined_to(points: &[[Real; 3]], seeds: &[bool], link: Real) -> Vec<bool> {
    let cell = |x: &[Real; 3]| {
        let c = |v: Real| (v / link).floor() as i64;
        (c(x[0]), c(x[1]), c(x[2]))
    };
    let mut grid: CellMap<Vec<usize>> = CellMap::default();
    for (k, x) in points.iter().enumerate() {
        grid.entry(cell(x)).or_default().push(k);
    }
    let mut joined = seeds.to_vec();
    let mut todo: Vec<usize> = (0..points.len()).filter(|&k| seeds[k]).collect();
    let link2 = link * link;
    while let Some(k) = todo.pop() {
        let (cx, cy, cz) = cell(&points[k]);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = grid.get(&(cx + dx, cy + dy, cz + dz)) else {
                        continue;
                    };
                    for &j in list {
                        if !joined[j] {
                            let d = sub3(&points[j], &points[k]);
                            if dot3(&d, &d) <= link2 {
                                joined[j] = true;
                                todo.push(j);
                            }
                        }
                    }
                }
            }
        }
    }
    joined
}

/// The state the observer keeps per particle (by particle id) and per cloud, saved beside
/// checkpoints so a restarted run continues it.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct DebrisState {
    /// Current contact plate (part index) or -1.
    pub contact: Vec<i32>,
    /// Side of the contact plate the particle arrived from (+1 along its normal, -1 against).
    pub side_in: Vec<i8>,
    /// Contact point (m, scene coordinates) at arrival.
    pub contact_at: Vec<[Real; 3]>,
    /// Cloud index per particle, or u32::MAX.
    pub cloud: Vec<u32>,
    /// Cloud names and their representative particle (id).
    pub clouds: Vec<(String, u32)>,
    /// Rows of clouds.csv so far.
    pub rows: String,
    pub peak_pressure_pa: Real,
    pub max_bulge_m: Real,
    pub max_damage: Real,
    /// First time (s) each part showed damage >= 0.5.
    pub first_damage: Vec<Option<Real>>,
    /// The bumper hole (mm: major, minor) when the projectile has passed (see `hole_time`).
    pub hole_mm: Option<(Real, Option<Real>)>,
    /// When contacts are next sampled between history rows (s).
    #[serde(default)]
    pub next_contact_s: Real,
    /// Mass beyond the rear wall's rear face at the last history row (kg, per m in 2-D).
    #[serde(default)]
    pub through_kg: Real,
    /// The kinetic energy at the first history row, and at the last one the kinetic energy
    /// that can still reach the rear wall (J, per m in 2-D; see `Debris::stop_when_spent`).
    #[serde(default)]
    pub kinetic0_j: Real,
    #[serde(default)]
    pub threat_j: Real,
}

/// The observer of a lattice-check run.
pub struct Debris {
    pub parts: Vec<Part>,
    /// By id: initial position (scene coordinates) and body.
    x0: Vec<[Real; 3]>,
    body0: Vec<u16>,
    /// The impact point and the first-contact window (s) the peak pressure is taken in.
    pub aim: [Real; 3],
    window: (Real, Real),
    /// How often contacts are sampled between history rows (s).
    contact_interval: Real,
    /// When the bumper hole is measured: ten projectile transits after contact, before the
    /// debris reflected by the plates behind comes back to widen it.
    hole_time: Real,
    diameter: Real,
    axi: bool,
    rear_z: Real,
    projectile_mass: Real,
    /// End the run once the rear wall is perforated (the scene's `solver.stop_when_perforated`).
    pub stop_when_perforated: bool,
    /// End the run once the kinetic energy that can still reach the rear wall is below this
    /// fraction of the initial kinetic energy (the scene's `solver.stop_when_spent_fraction`).
    pub stop_when_spent: Option<Real>,
    /// The rear wall's lateral extent at the start (m, scene x and y; min, max).
    rear_lateral: [[Real; 2]; 2],
    /// The symmetry planes: the particles are a half or quarter of the scene, and every sum,
    /// extent and site here is the whole scene's (the model and its reflections).
    mirror: Mirror,
    /// Material slower than this (m/s, 1 % of the impact speed) is not debris: plates ringing
    /// in place, fragments that cannot perforate.
    slow: Real,
    pub state: DebrisState,
}

fn to3<const D: usize>(x: &[Real; D]) -> [Real; 3] {
    if D == 3 {
        [x[0], x[1], x[2]]
    } else {
        [x[0], 0.0, x[D - 1]]
    }
}

fn dot3(a: &[Real; 3], b: &[Real; 3]) -> Real {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub3(a: &[Real; 3], b: &[Real; 3]) -> [Real; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

impl Debris {
    /// For a run whose particles are in their initial order (ids = indices).
    pub fn new<const D: usize>(
        sim: &Simulation<D>,
        parts: Vec<Part>,
        aim: [Real; 3],
        contact_time: Real,
        diameter: Real,
        speed: Real,
        projectile_mass: Real,
    ) -> Self {
        let p = &sim.particles;
        let n = p.len();
        let mut x0 = vec![[0.0; 3]; n];
        let mut body0 = vec![0; n];
        for i in 0..n {
            x0[p.id[i] as usize] = to3(&p.x[i]);
            body0[p.id[i] as usize] = p.body[i];
        }
        let mut rear_z = Real::NEG_INFINITY;
        let mut rear_lateral = [[Real::INFINITY, Real::NEG_INFINITY]; 2];
        for i in 0..n {
            let part = &parts[body0[i] as usize];
            if part.role == PartRole::RearWall {
                rear_z = rear_z.max(x0[i][2] + 0.5 * part.spacing_m);
                for (k, l) in rear_lateral.iter_mut().enumerate() {
                    l[0] = l[0].min(x0[i][k] - 0.5 * part.spacing_m);
                    l[1] = l[1].max(x0[i][k] + 0.5 * part.spacing_m);
                }
            }
        }
        // Half the finest spacing at the impact speed: a debris particle crossing a plate is
        // seen in contact at least once (a 1 mm plate at 6 km/s takes 0.17 us; the history
        // rows come every 0.5 us).
        let contact_interval = 0.5
            * parts
                .iter()
                .map(|q| q.spacing_m)
                .fold(Real::INFINITY, Real::min)
            / speed.max(1.0);
        let state = DebrisState {
            contact: vec![-1; n],
            side_in: vec![0; n],
            contact_at: vec![[0.0; 3]; n],
            cloud: vec![NONE; n],
            first_damage: vec![None; parts.len()],
            ..DebrisState::default()
        };
        Self {
            parts,
            x0,
            body0,
            aim,
            window: (contact_time, contact_time + 2.0 * diameter / speed.max(1.0)),
            hole_time: contact_time + 10.0 * diameter / speed.max(1.0),
            contact_interval,
            diameter,
            axi: sim.options.axisymmetric,
            rear_z,
            projectile_mass,
            stop_when_perforated: false,
            stop_when_spent: None,
            rear_lateral,
            mirror: Mirror::default(),
            slow: 0.01 * speed,
            state,
        }
    }

    /// Whether material at `x` moving with `v` (scene coordinates) can still damage the rear
    /// wall: faster than 1 % of the impact speed, in front of the wall's rear face (the wall
    /// included), not moving away from it (v_z >= 0), and not beside it moving further out.
    /// Sideways debris inside the wall's extent counts (a plate may turn it toward the wall).
    fn can_reach_rear_wall(&self, x: &[Real; 3], v: &[Real; 3]) -> bool {
        if x[2] >= self.rear_z || v[2] < 0.0 || dot3(v, v) <= self.slow * self.slow {
            return false;
        }
        let lateral = if self.axi { 1 } else { 2 };
        (0..lateral).all(|k| {
            let [lo, hi] = self.rear_lateral[k];
            let beside = (x[k] < lo && v[k] <= 0.0) || (x[k] > hi && v[k] >= 0.0);
            !beside
        })
    }

    /// The run's symmetry planes (see [`Mirror`]): the rear wall's extent reaches across them.
    pub fn set_mirror(&mut self, m: Mirror) {
        for k in 0..2 {
            if m.planes[k] {
                let hi = self.rear_lateral[k][1];
                self.rear_lateral[k][0] = self.rear_lateral[k][0].min(-hi);
            }
        }
        self.mirror = m;
    }

    /// Restores the state a checkpoint kept (`observer.json`).
    pub fn restore(&mut self, json: &str) -> Result<(), serde_json::Error> {
        self.state = serde_json::from_str(json)?;
        Ok(())
    }

    fn cloud_index(&mut self, name: String, rep: u32) -> u32 {
        if let Some(k) = self.state.clouds.iter().position(|(c, _)| *c == name) {
            return k as u32;
        }
        self.state.clouds.push((name, rep));
        (self.state.clouds.len() - 1) as u32
    }

    /// Assigns debris to clouds by their contact history (see the module's doc).
    fn classify<const D: usize>(&mut self, sim: &Simulation<D>) {
        let p = &sim.particles;
        let n = p.len();
        let is_debris = |i: usize| {
            let id = p.id[i] as usize;
            let part = &self.parts[p.body[i] as usize];
            let x = to3(&p.x[i]);
            part.role == PartRole::Projectile
                || (p.damage[i] >= 1.0
                    && dot3(&sub3(&x, &self.x0[id]), &sub3(&x, &self.x0[id])).sqrt()
                        > part.spacing_m)
        };
        let debris: Vec<usize> = (0..n).into_par_iter().filter(|&i| is_debris(i)).collect();
        if debris.is_empty() {
            return;
        }
        // Intact shield material near the debris (its box grown by a cell; the rest of the
        // lattice cannot be in contact), hashed by cell of the largest spacing.
        let cell = self.parts.iter().map(|q| q.spacing_m).fold(0.0, Real::max) * 1.5;
        let (mut lo, mut hi) = ([Real::INFINITY; 3], [Real::NEG_INFINITY; 3]);
        for &i in &debris {
            let x = to3(&p.x[i]);
            for k in 0..3 {
                lo[k] = lo[k].min(x[k] - cell);
                hi[k] = hi[k].max(x[k] + cell);
            }
        }
        let key = |q: &[Real; 3]| {
            (
                (q[0] / cell).floor() as i64,
                (q[1] / cell).floor() as i64,
                (q[2] / cell).floor() as i64,
            )
        };
        let mut grid: CellMap<Vec<usize>> = CellMap::default();
        for i in 0..n {
            let part = &self.parts[p.body[i] as usize];
            let x = to3(&p.x[i]);
            let near = (0..3).all(|k| x[k] >= lo[k] && x[k] <= hi[k]);
            if near && part.role != PartRole::Projectile && p.damage[i] < 1.0 {
                grid.entry(key(&x)).or_default().push(i);
            }
        }
        // The nearest intact particle of another part within 1.5 of its spacing.
        let nearest = |i: usize| {
            let own = p.body[i] as usize;
            let x = to3(&p.x[i]);
            let (cx, cy, cz) = key(&x);
            let mut best: Option<(Real, usize)> = None;
            for a in -1..=1 {
                for b in -1..=1 {
                    for c in -1..=1 {
                        if let Some(list) = grid.get(&(cx + a, cy + b, cz + c)) {
                            for &j in list {
                                if p.body[j] as usize == own {
                                    continue;
                                }
                                let d = sub3(&x, &to3(&p.x[j]));
                                let r = dot3(&d, &d).sqrt();
                                let lim = 1.5 * self.parts[p.body[j] as usize].spacing_m;
                                if r < lim && best.is_none_or(|(br, _)| r < br) {
                                    best = Some((r, j));
                                }
                            }
                        }
                    }
                }
            }
            best
        };
        let found: Vec<Option<(Real, usize)>> = debris.par_iter().map(|&i| nearest(i)).collect();
        // In particle order, so clouds are numbered as they appear.
        for (&i, best) in debris.iter().zip(found) {
            let id = p.id[i] as usize;
            let part = &self.parts[p.body[i] as usize];
            let x = to3(&p.x[i]);
            let st = &mut self.state;
            match best {
                Some((_, j)) => {
                    let k = p.body[j] as i32;
                    if st.contact[id] != k {
                        let xj = to3(&p.x[j]);
                        let nrm = self.parts[k as usize].normal;
                        st.side_in[id] = if dot3(&sub3(&x, &xj), &nrm) >= 0.0 {
                            1
                        } else {
                            -1
                        };
                        st.contact[id] = k;
                        st.contact_at[id] = xj;
                    }
                }
                None if st.contact[id] >= 0 => {
                    let k = st.contact[id] as usize;
                    let nrm = self.parts[k].normal;
                    let out = if dot3(&sub3(&x, &st.contact_at[id]), &nrm) >= 0.0 {
                        1
                    } else {
                        -1
                    };
                    let kind = if out != st.side_in[id] {
                        "through"
                    } else {
                        "ricochet"
                    };
                    st.contact[id] = -1;
                    let name = format!("{kind}:{}", self.parts[k].name);
                    let c = self.cloud_index(name, id as u32);
                    self.state.cloud[id] = c;
                }
                None => {
                    if self.state.cloud[id] == NONE {
                        let name = if part.role == PartRole::Projectile {
                            "projectile".to_string()
                        } else {
                            let v = to3(&p.v[i]);
                            let kind = if dot3(&v, &part.normal) >= 0.0 {
                                "through"
                            } else {
                                "ricochet"
                            };
                            format!("{kind}:{}", part.name)
                        };
                        let c = self.cloud_index(name, id as u32);
                        self.state.cloud[id] = c;
                    }
                }
            }
        }
    }

    /// Per cloud: particles, mass, momentum (x, z), kinetic energy, direction from +z.
    /// With symmetry planes the whole scene's: each modelled particle also counts, reflected,
    /// in the cloud of its reflection (`through:p1-right` reflected in x = 0 is
    /// `through:p1-left`), so a cloud's momentum is the whole cloud's.
    pub fn cloud_totals<const D: usize>(&self, sim: &Simulation<D>) -> Vec<CloudTotals> {
        let p = &sim.particles;
        let mut names: Vec<String> = self.state.clouds.iter().map(|c| c.0.clone()).collect();
        // Per reflection, the cloud each cloud becomes (new names join the list).
        let reflections: Vec<u8> = self.mirror.reflections().collect();
        let mut image: Vec<Vec<usize>> = Vec::new();
        for &r in &reflections {
            let mut map = Vec::new();
            for c in 0..self.state.clouds.len() {
                let name = self.reflected_cloud(r, &self.state.clouds[c].0);
                let k = match names.iter().position(|n| *n == name) {
                    Some(k) => k,
                    None => {
                        names.push(name);
                        names.len() - 1
                    }
                };
                map.push(k);
            }
            image.push(map);
        }
        let mut out: Vec<CloudTotals> = names
            .into_iter()
            .map(|name| CloudTotals {
                name,
                ..CloudTotals::default()
            })
            .collect();
        let mut rep_speed = vec![Real::NAN; out.len()];
        for i in 0..p.len() {
            let id = p.id[i] as usize;
            let c = self.state.cloud[id];
            if c == NONE {
                continue;
            }
            for (r, map) in reflections.iter().zip(&image) {
                let v = Mirror::reflect(*r, to3(&p.v[i]));
                let k = map[c as usize];
                let t = &mut out[k];
                t.particles += 1;
                t.mass_kg += p.mass[i];
                for a in 0..3 {
                    t.momentum[a] += p.mass[i] * v[a];
                }
                t.kinetic_j += 0.5 * p.mass[i] * dot3(&v, &v);
                if self.state.clouds[c as usize].1 as usize == id && rep_speed[k].is_nan() {
                    rep_speed[k] = dot3(&v, &v).sqrt();
                }
            }
        }
        for (t, s) in out.iter_mut().zip(rep_speed) {
            t.direction_deg = t.momentum[0].atan2(t.momentum[2]).to_degrees();
            t.representative_speed_m_s = s;
        }
        out
    }

    /// The name of cloud `name` (`kind:part` or `projectile`) in the reflection `r`.
    fn reflected_cloud(&self, r: u8, name: &str) -> String {
        match name.split_once(':') {
            Some((kind, part)) if r != 0 => match self.parts.iter().position(|q| q.name == part) {
                Some(b) => format!("{kind}:{}", self.parts[self.mirror.part_of(r, b)].name),
                None => name.to_string(),
            },
            _ => name.to_string(),
        }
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
    fn through<const D: usize>(&self, sim: &Simulation<D>) -> (Real, Real) {
        let p = &sim.particles;
        let (mut other, mut spall) = (0.0, 0.0);
        if !self.rear_z.is_finite() {
            return (0.0, 0.0);
        }
        let (mut candidates, mut attached) = (Vec::new(), Vec::new());
        for i in 0..p.len() {
            let part = &self.parts[p.body[i] as usize];
            let z = to3(&p.x[i])[2];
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
            let points: Vec<[Real; 3]> = wall.iter().map(|&i| to3(&p.x[i])).collect();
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
            let mut points: Vec<[Real; 3]> = wall_intact.iter().map(|&i| to3(&p.x[i])).collect();
            let mut seeds = vec![true; points.len()];
            points.extend(attached.iter().map(|&i| to3(&p.x[i])));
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

    /// The rear wall's evidence and the verdict now.
    pub fn rear_wall<const D: usize>(&self, sim: &Simulation<D>) -> Option<RearWall> {
        if !self.rear_z.is_finite() {
            return None;
        }
        let (through, spall) = self.through(sim);
        let wall = self
            .parts
            .iter()
            .filter(|q| q.role == PartRole::RearWall)
            .map(|q| q.thickness_m)
            .fold(0.0, Real::max);
        let lim = PERFORATION_FRACTION * self.projectile_mass;
        let perforated = through > lim;
        let detached = spall > lim;
        let verdict = if perforated || detached {
            "fail"
        } else if self.state.max_damage >= 1.0 || self.state.max_bulge_m > wall {
            "critical"
        } else {
            "pass"
        };
        Some(RearWall {
            verdict,
            perforated,
            max_bulge_mm: self.state.max_bulge_m * 1e3,
            max_damage: self.state.max_damage,
            mass_through_g: through * 1e3,
            spall_mass_g: spall * 1e3,
        })
    }

    /// The bumper hole (mm): extents of the bumper material that is gone (failed or moved by
    /// more than a spacing) within five projectile diameters of the aim point, along its
    /// principal axes; (major, minor), minor `None` in 2-D.
    pub fn bumper_hole<const D: usize>(
        &self,
        sim: &Simulation<D>,
        diameter: Real,
        axi: bool,
    ) -> Option<(Real, Option<Real>)> {
        let p = &sim.particles;
        let mut pts: Vec<[Real; 2]> = Vec::new();
        let mut sp: Real = 0.0;
        for i in 0..p.len() {
            let id = p.id[i] as usize;
            let part = &self.parts[p.body[i] as usize];
            if part.role != PartRole::Bumper {
                continue;
            }
            sp = sp.max(part.spacing_m);
            let x = to3(&p.x[i]);
            let d = sub3(&x, &self.x0[id]);
            let gone = p.damage[i] >= 1.0 || dot3(&d, &d).sqrt() > part.spacing_m;
            for r in self.mirror.reflections() {
                let x = Mirror::reflect(r, self.x0[id]);
                let q = [x[0] - self.aim[0], x[1] - self.aim[1]];
                if gone && q[0].hypot(q[1]) < 5.0 * diameter {
                    pts.push(q);
                }
            }
        }
        if pts.is_empty() {
            return Some((0.0, if D == 3 || axi { Some(0.0) } else { None }));
        }
        if axi {
            let r = pts.iter().map(|q| q[0]).fold(0.0, Real::max) + 0.5 * sp;
            return Some((2e3 * r, Some(2e3 * r)));
        }
        if D == 2 {
            let (lo, hi) = pts
                .iter()
                .fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), q| {
                    (a.min(q[0]), b.max(q[0]))
                });
            return Some(((hi - lo + sp) * 1e3, None));
        }
        // Principal axes of the hole's points.
        let m = pts.len() as Real;
        let c = pts
            .iter()
            .fold([0.0; 2], |a, q| [a[0] + q[0] / m, a[1] + q[1] / m]);
        let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
        for q in &pts {
            let (dx, dy) = (q[0] - c[0], q[1] - c[1]);
            sxx += dx * dx;
            syy += dy * dy;
            sxy += dx * dy;
        }
        let th = 0.5 * (2.0 * sxy).atan2(sxx - syy);
        let (u, w) = ([th.cos(), th.sin()], [-th.sin(), th.cos()]);
        let ext = |a: [Real; 2]| {
            let (lo, hi) = pts
                .iter()
                .fold((Real::INFINITY, Real::NEG_INFINITY), |(l, h), q| {
                    let s = q[0] * a[0] + q[1] * a[1];
                    (l.min(s), h.max(s))
                });
            (hi - lo + sp) * 1e3
        };
        let (a, b) = (ext(u), ext(w));
        Some((a.max(b), Some(a.min(b))))
    }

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

    /// The body-to-id record of the first particles: body per id (for frames after a restart).
    pub fn body_of(&self, id: usize) -> u16 {
        self.body0[id]
    }
}

/// A damage site: the part and the centre of its damage (m, scene coordinates).
pub type Site = (usize, [Real; 3]);

/// One cloud's totals at a time (SI; per metre of depth in 2-D).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct CloudTotals {
    pub name: String,
    pub particles: usize,
    pub mass_kg: Real,
    pub momentum: [Real; 3],
    pub kinetic_j: Real,
    /// Of the momentum from +z toward +x (deg).
    pub direction_deg: Real,
    pub representative_speed_m_s: Real,
}

/// The rear wall's verdict and evidence (`summary.json`'s `rear_wall`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RearWall {
    pub verdict: &'static str,
    pub perforated: bool,
    pub max_bulge_mm: Real,
    pub max_damage: Real,
    pub mass_through_g: Real,
    pub spall_mass_g: Real,
}

impl<const D: usize> Observer<D> for Debris {
    fn columns(&self) -> Vec<String> {
        [
            "kinetic_j_projectile_material",
            "kinetic_j_shield",
            "internal_j_all",
            "total_j_all",
            "mass_through_rear_face_g",
            "rear_wall_bulge_mm",
        ]
        .map(String::from)
        .to_vec()
    }

    fn sample(&mut self, sim: &Simulation<D>) -> Vec<Real> {
        let p = &sim.particles;
        self.classify(sim);
        let (mut kp, mut ks, mut int) = (0.0, 0.0, 0.0);
        let mut bulge: Real = 0.0;
        let mut threat = 0.0;
        for i in 0..p.len() {
            let b = p.body[i] as usize;
            let v2: Real = p.v[i].iter().map(|c| c * c).sum();
            let k = 0.5 * p.mass[i] * v2;
            if self.can_reach_rear_wall(&to3(&p.x[i]), &to3(&p.v[i])) {
                threat += k;
            }
            if self.parts[b].role == PartRole::Projectile {
                kp += k;
            } else {
                ks += k;
            }
            int += p.mass[i] * p.e[i];
            let part = &self.parts[b];
            if part.role == PartRole::RearWall {
                self.state.max_damage = self.state.max_damage.max(p.damage[i]);
                if p.damage[i] < 1.0 {
                    let id = p.id[i] as usize;
                    bulge = bulge.max(to3(&p.x[i])[2] - self.x0[id][2]);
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
        self.state.max_bulge_m = self.state.max_bulge_m.max(bulge);
        if self.state.hole_mm.is_none() && sim.time >= self.hole_time {
            self.state.hole_mm = self.bumper_hole(sim, self.diameter, self.axi);
        }
        let (through, _) = self.through(sim);
        self.state.through_kg = through;
        if self.state.kinetic0_j == 0.0 {
            self.state.kinetic0_j = kp + ks;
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
        vec![kp, ks, int, kp + ks + int, through * 1e3, bulge * 1e3]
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

    /// Perforation is final: material beyond the rear face does not come back, so the verdict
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
        let lim = PERFORATION_FRACTION * self.projectile_mass;
        (self.stop_when_perforated && self.rear_z.is_finite() && self.state.through_kg > lim).then(
            || {
                format!(
                    "the rear wall is perforated: {:.4} g through its rear face (the limit is {:.4} g)",
                    self.state.through_kg * 1e3,
                    lim * 1e3
                )
            },
        )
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

/// The header of clouds.csv (2-D: mass, momentum and energy per metre of depth).
pub const CLOUDS_HEADER: &str = "time_us,cloud,particles,mass_g,momentum_x_kg_m_s,momentum_z_kg_m_s,kinetic_energy_j,direction_deg,representative_speed_km_s\n";

#[cfg(test)]
mod tests {
    use super::joined_to;

    /// A wall (intact), a failed layer touching it (attached) and a failed layer beyond a gap
    /// wider than the link (detached): only the last is not joined.
    #[test]
    fn spall_is_detached_only_across_a_gap() {
        let mut pts = Vec::new();
        let mut seeds = Vec::new();
        for (z0, n, intact) in [(0.0, 5, true), (5.0, 2, false), (9.5, 2, false)] {
            for k in 0..n {
                for x in 0..10 {
                    pts.push([x as f64, 0.0, z0 + k as f64]);
                    seeds.push(intact);
                }
            }
        }
        let j = joined_to(&pts, &seeds, 2.6);
        assert!(j[..70].iter().all(|&b| b), "wall and attached layer");
        assert!(j[70..].iter().all(|&b| !b), "the layer beyond a 3.5 gap");
        // A gap below the link keeps the layer attached.
        assert!(joined_to(&pts, &seeds, 3.6).iter().all(|&b| b));
    }
}
