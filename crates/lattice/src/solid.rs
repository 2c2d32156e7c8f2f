//! The 3D plate solids of a panel: extruded slabs or revolved shells cut into convex pieces.

use ricochet_units::{Real, Vec2, Vec3};

use crate::{cell_range, Lattice, Plate, Role, Solid};

/// The geometry of one plate solid (SI).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape3 {
    /// A box: `axes` are unit vectors along the centre line, along y and along the normal;
    /// `half` the half-extents along them.
    Slab {
        centre: Vec3,
        axes: [Vec3; 3],
        half: Vec3,
    },
    /// A surface of revolution about the z axis: the section normal `normal_rz` (r, z) of its
    /// straight centre line, and convex pieces (point sets) that tile the shell in azimuth.
    Revolved {
        normal_rz: Vec2,
        /// A point of the section centre line (r, z).
        origin_rz: Vec2,
        pieces: Vec<Vec<Vec3>>,
    },
}

impl Shape3 {
    /// Unit surface normal at (or near) `p`, either orientation: exact for both kinds, so impact
    /// angles do not depend on how the shell was cut into pieces.
    pub fn normal_at(&self, p: Vec3) -> Vec3 {
        match self {
            Shape3::Slab { axes, .. } => axes[2],
            Shape3::Revolved { normal_rz, .. } => {
                let r = p.x.hypot(p.y);
                let (c, s) = if r > 1e-12 {
                    (p.x / r, p.y / r)
                } else {
                    (1.0, 0.0)
                };
                Vec3::new(normal_rz.x * c, normal_rz.x * s, normal_rz.y).normalize()
            }
        }
    }

    /// Signed distance of `p` from the plate's mid-surface along [`Shape3::normal_at`]:
    /// +-t/2 on the faces, in between inside the thickness.
    pub fn mid_offset(&self, p: Vec3) -> Real {
        match self {
            Shape3::Slab { centre, axes, .. } => (p - centre).dot(&axes[2]),
            Shape3::Revolved {
                normal_rz,
                origin_rz,
                ..
            } => {
                let q = Vec2::new(p.x.hypot(p.y), p.z);
                (q - origin_rz).dot(normal_rz)
            }
        }
    }
}

/// One plate solid of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Solid3 {
    /// The section plate's name, with `[i]` for cells other than the central one.
    pub name: String,
    /// Index of the section plate in [`Lattice::plates`].
    pub section_plate: usize,
    /// Cell index along x (0 is the cell on the origin).
    pub cell: i32,
    pub role: Role,
    pub material: String,
    /// Thickness (m).
    pub thickness: Real,
    /// Centre-line ends in the section plane, (x, z) with the cell shift, or (r, z) when
    /// revolved, before any joint fill (m).
    pub ends: (Vec2, Vec2),
    pub shape: Shape3,
}

/// All plate solids of a lattice panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub solids: Vec<Solid3>,
    /// x and y extent of the panel (m).
    pub extent: ((Real, Real), (Real, Real)),
    /// z of the front face (the bumpers' front surface, m).
    pub front_z: Real,
    /// z of the back face (the rear walls' back surface, m).
    pub back_z: Real,
}

impl Panel {
    /// Whether solids `i` and `j` are joined end to end (a V, an inverted V, an L or a butt
    /// joint): their material at the joint is one piece. T joints do not count.
    pub fn joined_end_to_end(&self, i: usize, j: usize) -> bool {
        let (a, b) = (&self.solids[i].ends, &self.solids[j].ends);
        let close = |p: Vec2, q: Vec2| (p - q).norm() < 1e-6;
        i != j && (close(a.0, b.0) || close(a.0, b.1) || close(a.1, b.0) || close(a.1, b.1))
    }
}

impl Solid3 {
    /// Whether `p` lies in the plate's material (faces included): inside the slab's box, or
    /// inside the revolved section rectangle at p's radius. The query that fills plates with
    /// SPH particles.
    pub fn contains(&self, p: Vec3) -> bool {
        const EPS: Real = 1e-12;
        match &self.shape {
            Shape3::Slab { centre, axes, half } => {
                let d = p - centre;
                (0..3).all(|k| d.dot(&axes[k]).abs() <= half[k] + EPS)
            }
            Shape3::Revolved { normal_rz, .. } => {
                let (a, b) = self.ends;
                let len = (b - a).norm();
                let u = (b - a) / len;
                let q = Vec2::new(p.x.hypot(p.y), p.z) - a;
                let along = q.dot(&u);
                (-EPS..=len + EPS).contains(&along)
                    && q.dot(normal_rz).abs() <= self.thickness / 2.0 + EPS
            }
        }
    }
}

impl Panel {
    /// The first solid whose material holds `p`, if any.
    pub fn solid_at(&self, p: Vec3) -> Option<usize> {
        self.solids.iter().position(|s| s.contains(p))
    }
}

impl Plate {
    /// The four corners of the plate's section rectangle (x, z), shifted by `dx`.
    pub fn section_corners(&self, dx: Real) -> [Vec2; 4] {
        let n = self.normal() * (self.thickness / 2.0);
        let s = Vec2::new(dx, 0.0);
        [
            self.from + n + s,
            self.to + n + s,
            self.to - n + s,
            self.from - n + s,
        ]
    }

    /// Whether the section point `q` (x, z) lies in the plate's section rectangle shifted by
    /// `dx` along x (faces included): the 2-D form of [`Solid3::contains`].
    pub fn section_contains(&self, q: Vec2, dx: Real) -> bool {
        let d = q - (self.from + Vec2::new(dx, 0.0));
        let along = d.dot(&self.direction());
        (-1e-12..=self.length() + 1e-12).contains(&along)
            && d.dot(&self.normal()).abs() <= self.thickness / 2.0 + 1e-12
    }
}

pub(crate) fn build(l: &Lattice) -> Panel {
    let extent = l.panel_extent();
    let mut solids: Vec<Solid3> = Vec::new();
    match l.solid {
        Solid::Extrude { .. } => {
            let (lo, hi) = cell_range(l.repeat.0);
            let (y0, y1) = extent.1;
            for cell in lo..=hi {
                let dx = cell as Real * l.cell_width;
                for (k, p) in l.plates.iter().enumerate() {
                    let a = p.from + Vec2::new(dx, 0.0);
                    let b = p.to + Vec2::new(dx, 0.0);
                    // Neighbouring cells may repeat a plate on their common edge: keep one.
                    let dup = solids.iter().any(|s| {
                        let q = &l.plates[s.section_plate];
                        let (qa, qb) = (
                            q.from + Vec2::new(s.cell as Real * l.cell_width, 0.0),
                            q.to + Vec2::new(s.cell as Real * l.cell_width, 0.0),
                        );
                        let close = |u: Vec2, v: Vec2| (u - v).norm() < 1e-9;
                        q.role == p.role
                            && (q.thickness - p.thickness).abs() < 1e-12
                            && ((close(qa, a) && close(qb, b)) || (close(qa, b) && close(qb, a)))
                    });
                    if dup {
                        continue;
                    }
                    let u2 = p.direction();
                    // Fill the outer corner of end-to-end joints (a V, an inverted V, an L):
                    // without it the faces stop short of the apex and a ray there would cross
                    // half the material.
                    let (ea, eb) = (
                        joint_extension(l, k, p.from, u2),
                        joint_extension(l, k, p.to, -u2),
                    );
                    let ends = (a, b);
                    let (a, b) = (a - u2 * ea, b + u2 * eb);
                    let len = (b - a).norm();
                    let c2 = (a + b) / 2.0;
                    let u = Vec3::new(u2.x, 0.0, u2.y);
                    let v = Vec3::new(0.0, 1.0, 0.0);
                    let n = Vec3::new(-u2.y, 0.0, u2.x);
                    solids.push(Solid3 {
                        name: cell_name(&p.name, cell),
                        section_plate: k,
                        cell,
                        role: p.role,
                        material: p.material.clone(),
                        thickness: p.thickness,
                        ends,
                        shape: Shape3::Slab {
                            centre: Vec3::new(c2.x, (y0 + y1) / 2.0, c2.y),
                            axes: [u, v, n],
                            half: Vec3::new(len / 2.0, (y1 - y0) / 2.0, p.thickness / 2.0),
                        },
                    });
                }
            }
        }
        Solid::Revolve { segments } => {
            for (k, p) in l.plates.iter().enumerate() {
                // Each plate right of the axis is revolved once; its mirror image is the same shell.
                let (a, b) = (p.from, p.to);
                let (a, b) = if a.x >= -1e-12 && b.x >= -1e-12 {
                    (a, b)
                } else if a.x <= 1e-12 && b.x <= 1e-12 {
                    continue;
                } else {
                    // A self-mirrored plate across the axis (a bumper, a rear wall): its right half.
                    let t = a.x / (a.x - b.x);
                    let m = a + (b - a) * t;
                    if a.x > 0.0 {
                        (m, a)
                    } else {
                        (m, b)
                    }
                };
                solids.push(Solid3 {
                    name: p.name.clone(),
                    section_plate: k,
                    cell: 0,
                    role: p.role,
                    material: p.material.clone(),
                    thickness: p.thickness,
                    ends: (a, b),
                    shape: revolved(a, b, p.thickness, segments),
                });
            }
        }
    }
    let front_z = solids
        .iter()
        .filter(|s| s.role == Role::Bumper)
        .map(|s| {
            let p = &l.plates[s.section_plate];
            p.from.y.min(p.to.y) - p.thickness / 2.0
        })
        .fold(Real::INFINITY, Real::min);
    let back_z = solids
        .iter()
        .filter(|s| s.role == Role::RearWall)
        .map(|s| {
            let p = &l.plates[s.section_plate];
            p.from.y.max(p.to.y) + p.thickness / 2.0
        })
        .fold(Real::NEG_INFINITY, Real::max);
    Panel {
        solids,
        extent,
        front_z,
        back_z,
    }
}

/// How far to extend plate `k` beyond its end `e` (m) so its outer face meets that of a plate
/// joined end to end there: `t/2 tan(delta/2)`, delta the turn between the two centre lines
/// (`u` points from the end into plate `k`); zero at T joints and free ends. Turns above 120 deg
/// are capped there, so the extension never exceeds `0.87 t`.
fn joint_extension(l: &Lattice, k: usize, e: Vec2, u: Vec2) -> Real {
    let p = &l.plates[k];
    let mut ext: Real = 0.0;
    for (j, q) in l.plates.iter().enumerate() {
        if j == k {
            continue;
        }
        for (qe, qu) in [(q.from, q.direction()), (q.to, -q.direction())] {
            if (qe - e).norm() < 1e-6 {
                // Both directions point away from the joint; the turn is pi minus their angle.
                let cos_between = u.dot(&qu).clamp(-1.0, 1.0);
                let turn = std::f64::consts::PI - cos_between.acos();
                let turn = turn.min(120.0_f64.to_radians());
                ext = ext.max(p.thickness.max(q.thickness) / 2.0 * (turn / 2.0).tan());
            }
        }
    }
    ext
}

fn cell_name(name: &str, cell: i32) -> String {
    if cell == 0 {
        name.to_string()
    } else {
        format!("{name}[{cell}]")
    }
}

/// The shell swept by the section segment a-b (r >= 0) of thickness t, cut into `n` pieces.
fn revolved(a: Vec2, b: Vec2, t: Real, n: u32) -> Shape3 {
    let u = (b - a).normalize();
    let normal_rz = Vec2::new(-u.y, u.x);
    let off = normal_rz * (t / 2.0);
    // The section rectangle in (r, z), clipped to r >= 0 where a plate reaches the axis (the tip
    // of a cone then lies where its faces cross the axis).
    let quad = [a + off, b + off, b - off, a - off];
    let mut corners: Vec<Vec2> = Vec::with_capacity(6);
    for i in 0..4 {
        let (p, q) = (quad[i], quad[(i + 1) % 4]);
        if p.x >= 0.0 {
            corners.push(p);
        }
        if (p.x >= 0.0) != (q.x >= 0.0) {
            let s = p.x / (p.x - q.x);
            corners.push(Vec2::new(0.0, p.y + (q.y - p.y) * s));
        }
    }
    let mut pieces = Vec::with_capacity(n as usize);
    for k in 0..n {
        let mut pts: Vec<Vec3> = Vec::with_capacity(12);
        for phi in [k, k + 1].map(|j| std::f64::consts::TAU * j as Real / n as Real) {
            let (s, c) = phi.sin_cos();
            for q in &corners {
                let p = Vec3::new(q.x * c, q.x * s, q.y);
                if !pts.iter().any(|r| (r - p).norm() < 1e-12) {
                    pts.push(p);
                }
            }
        }
        pieces.push(pts);
    }
    Shape3::Revolved {
        normal_rz,
        origin_rz: a,
        pieces,
    }
}
