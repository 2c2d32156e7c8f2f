//! The parry3d seam: plate solids as parry shapes in one BVH, and the one query the tracer
//! needs, "which plate does this ray enter first, and where does it leave the material".
//!
//! Every parry call of the project lives in this file, behind [`Scene::first_crossing`], so a
//! parry upgrade touches nothing else.

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy, TraversalAction};
use parry3d_f64::query::Ray;
use parry3d_f64::shape::{ConvexPolyhedron, Cuboid, Shape};
use ricochet_lattice::{Lattice, Panel, Role, Shape3, Solid3};
use ricochet_materials::{MaterialLibrary, SoundSpeed};
use ricochet_units::{Real, Vec3};

use crate::RaytraceError;

/// Material of a solid the ray is just leaving that ends within this distance (m) of its origin
/// is the same crossing seen again from its boundary (a corner graze), not a new hit.
const SELF_HIT: Real = 1e-6;
/// Intervals ending this close behind or at the origin (m) are behind the ray.
const BEHIND: Real = 1e-12;
/// Crossings closer than this (m) merge into one: material shared at a joint is one penetration.
const MERGE: Real = 1e-9;

/// The material data a plate solid needs for the trajectory equations and the energy model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateProps {
    /// Density (kg/m3).
    pub density: Real,
    /// Sound speed C used by the trajectory equations (m/s).
    pub sound_speed: Real,
}

enum Part {
    Cuboid(Cuboid),
    Convex(ConvexPolyhedron),
}

impl Part {
    fn shape(&self) -> &dyn Shape {
        match self {
            Part::Cuboid(c) => c,
            Part::Convex(c) => c,
        }
    }
}

/// One ray's passage through material: the first solid entered, the entry and exit distances
/// along the ray (exit past every solid sharing material with it), and the solids involved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Index of the solid entered first (ties: the lower index).
    pub solid: usize,
    pub t_in: Real,
    pub t_out: Real,
    /// Solids merged into this crossing (the first is `solid`); `count` are valid.
    pub group: [u32; 4],
    pub count: usize,
}

impl Crossing {
    /// The solids of the crossing.
    pub fn solids(&self) -> &[u32] {
        &self.group[..self.count]
    }
}

/// A lattice panel ready for ray casting.
pub struct Scene {
    pub panel: Panel,
    pub props: Vec<PlateProps>,
    parts: Vec<(Pose, Part)>,
    part_solid: Vec<u32>,
    part_size: Vec<Real>,
    /// For each solid, the solids joined to it end to end (their crossings merge).
    joined: Vec<Vec<u32>>,
    bvh: Bvh,
}

/// Reused per-thread buffers of [`Scene::first_crossing`]: no allocation per ray once warm.
#[derive(Default)]
pub struct CastBuffer {
    candidates: Vec<u32>,
    intervals: Vec<(Real, Real, u32)>,
}

fn v(p: Vec3) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

impl Scene {
    /// Builds the panel of `lattice` and resolves each plate's material with `sound_speed`.
    pub fn new(
        lattice: &Lattice,
        lib: &MaterialLibrary,
        sound_speed: SoundSpeed,
    ) -> Result<Self, RaytraceError> {
        let panel = lattice.panel();
        let mut props = Vec::with_capacity(panel.solids.len());
        let mut parts = Vec::new();
        let mut part_solid = Vec::new();
        let mut part_size = Vec::new();
        for (k, s) in panel.solids.iter().enumerate() {
            let m = lib
                .get(&s.material)
                .map_err(|source| RaytraceError::Material {
                    plate: s.name.clone(),
                    source,
                })?;
            props.push(PlateProps {
                density: m.density,
                sound_speed: m.sound_speed(sound_speed),
            });
            for (pose, part) in parts_of(s)? {
                let aabb = part.shape().compute_aabb(&pose);
                part_size.push((aabb.maxs - aabb.mins).length());
                parts.push((pose, part));
                part_solid.push(k as u32);
            }
        }
        let aabbs: Vec<Aabb> = parts
            .iter()
            .map(|(pose, part)| part.shape().compute_aabb(pose))
            .collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
        let n = panel.solids.len();
        let joined = (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&j| panel.joined_end_to_end(i, j))
                    .map(|j| j as u32)
                    .collect()
            })
            .collect();
        Ok(Self {
            joined,
            panel,
            props,
            parts,
            part_solid,
            part_size,
            bvh,
        })
    }

    /// The solid with index `i`.
    pub fn solid(&self, i: usize) -> &Solid3 {
        &self.panel.solids[i]
    }

    /// Number of parry parts (one per slab, `segments` per revolved plate).
    pub fn part_count(&self) -> usize {
        self.parts.len()
    }

    /// The first crossing of material along `origin + t dir` (dir unit, t in (0, max_t]),
    /// ignoring slivers (under 1 um) of the solids in `leaving` at its origin.
    ///
    /// All parts whose box the ray crosses are cast (entry by a solid cast, exit by a cast back
    /// from beyond the part), then the earliest interval is merged with every interval that
    /// touches it, so a ray through a joint is one penetration of one plate: no plate is missed,
    /// none is counted twice, and the plate just left is not hit again.
    pub fn first_crossing(
        &self,
        origin: Vec3,
        dir: Vec3,
        max_t: Real,
        leaving: &[u32],
        buf: &mut CastBuffer,
    ) -> Option<Crossing> {
        let ray = Ray::new(v(origin), v(dir));
        buf.candidates.clear();
        buf.intervals.clear();
        let cands = &mut buf.candidates;
        self.bvh.traverse(|node| {
            if node.cast_ray(&ray, max_t) < Real::MAX {
                if let Some(leaf) = node.leaf_data() {
                    cands.push(leaf);
                }
                TraversalAction::Continue
            } else {
                TraversalAction::Prune
            }
        });
        for &leaf in &buf.candidates {
            let (pose, part) = &self.parts[leaf as usize];
            let shape = part.shape();
            let Some(t_in) = shape.cast_ray(pose, &ray, max_t, true) else {
                continue;
            };
            let far = t_in + 2.0 * self.part_size[leaf as usize] + 1e-3;
            let back = Ray::new(ray.point_at(far), -ray.dir);
            let t_out = match shape.cast_ray(pose, &back, far, true) {
                Some(s) => far - s,
                None => t_in,
            };
            if t_out <= BEHIND {
                continue;
            }
            let solid = self.part_solid[leaf as usize];
            // Leaving a solid, the ray may graze its boundary for a sliver; a real re-entry
            // (a child that turns back into material it came out of at a joint) is a hit.
            if t_out < SELF_HIT && leaving.contains(&solid) {
                continue;
            }
            buf.intervals.push((t_in, t_out, solid));
        }
        if buf.intervals.is_empty() {
            return None;
        }
        buf.intervals
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
        // Entries within MERGE of the first are a tie (a joint met exactly): a rear wall wins
        // (it is the target), then the lower index.
        let is_wall = |s: u32| self.panel.solids[s as usize].role == Role::RearWall;
        let t_first = buf.intervals[0].0;
        let first = buf
            .intervals
            .iter()
            .take_while(|i| i.0 <= t_first + MERGE)
            .map(|i| i.2)
            .min_by_key(|&s| (!is_wall(s), s))
            .unwrap_or(buf.intervals[0].2);
        let (t_in, mut t_out) = (t_first, buf.intervals[0].1);
        let mut group = [first, 0, 0, 0];
        let mut count = 1;
        // Only plates joined end to end (one piece of material at a V or an L) merge into the
        // crossing. At a T joint the ray leaves the first plate inside the second and meets it
        // next, as its own impact; the rear wall, the target, is always met on its own: a
        // crossing stops where the wall's material starts.
        for &(a, b, s) in &buf.intervals {
            if s == first {
                t_out = t_out.max(b);
                continue;
            }
            if a > t_out + MERGE {
                break;
            }
            let merges = !is_wall(first)
                && !is_wall(s)
                && group[..count]
                    .iter()
                    .any(|&g| self.joined[g as usize].contains(&s));
            if !merges {
                if is_wall(s) && !is_wall(first) {
                    t_out = t_out.min(a.max(t_in));
                    break;
                }
                continue;
            }
            t_out = t_out.max(b);
            if count < group.len() && !group[..count].contains(&s) {
                group[count] = s;
                count += 1;
            }
        }
        Some(Crossing {
            solid: first as usize,
            t_in,
            t_out,
            group,
            count,
        })
    }

    /// Roles of the solids, by index.
    pub fn role(&self, i: usize) -> Role {
        self.panel.solids[i].role
    }
}

fn parts_of(s: &Solid3) -> Result<Vec<(Pose, Part)>, RaytraceError> {
    match &s.shape {
        Shape3::Slab { centre, axes, half } => {
            let m = parry3d_f64::math::Mat3::from_cols(v(axes[0]), v(axes[1]), v(axes[2]));
            let pose = Pose::from_parts(v(*centre), Rotation::from_mat3(&m));
            Ok(vec![(pose, Part::Cuboid(Cuboid::new(v(*half))))])
        }
        Shape3::Revolved { pieces, .. } => pieces
            .iter()
            .enumerate()
            .map(|(k, pts)| {
                let pts: Vec<Vector> = pts.iter().map(|p| v(*p)).collect();
                ConvexPolyhedron::from_convex_hull(&pts)
                    .map(|c| (Pose::IDENTITY, Part::Convex(c)))
                    .ok_or_else(|| RaytraceError::Geometry {
                        plate: s.name.clone(),
                        problem: format!("revolved piece {k} has no convex hull (degenerate)"),
                    })
            })
            .collect(),
    }
}
