//! Trace-driven pruning (`solver.prune`): before a lattice run, the ray tracer follows the
//! debris tree of the shot, and the lattice plates (each cell's copy a part of its own) that
//! the debris cannot reach before the end time get no particles. `summary.json`'s `pruned`
//! lists them, with how far their nearest particle lay outside the reach.
//!
//! **The reach.** A bundle of rays across the projectile's footprint (five offsets in 2-D,
//! nine in 3-D) and across the cloud's cone (half-angle atan(spread), five directions in 2-D,
//! seventeen in 3-D) is traced through the lattice as the scene has it (one cell or the panel).
//! Each segment is followed at its own speed from the first contact, so only the part of the
//! tree reached by the end time counts. Around a point of the tree at path length `s` from the
//! bumper the debris may lie within `r0 + spread * s`:
//! - `spread` (`solver.prune_spread`, 0.7 by default) is the cloud's expansion over its
//!   travel. In the 3-D paper shot at 0 deg (0.75 mm) failed material spreads sideways at
//!   about 1.7 km/s, 0.27 of the 6.23 km/s impact. On the 2-D panel at 0 deg a spread of 0.5
//!   left out p3-left[1], which the debris crossing p3-right reaches at 13.5 us (the history
//!   off by 1.7e-2 of the initial kinetic energy); 0.6 kept it with under a millimetre to
//!   spare; 0.7 is the default (docs/sph.md, "Trace-driven pruning").
//! - `r0` is the bumper's damaged zone about the impact, two projectile diameters (the SPH
//!   holes of the paper's shot are 3.6-3.8 diameters across), plus four particle spacings
//!   for the kernel's support.
//!
//! A plate is kept whole when any of its particles lies in the reach, and left out whole
//! otherwise, so no plate is cut. When the tracer cannot follow a ray of the bundle (an
//! offset into a gap, a first plate that is not a bumper), nothing is left out. Left out are only plates: never the projectile or another
//! body, and never every rear-wall part (the verdict is the wall's).

use rayon::prelude::*;
use ricochet_lattice::Lattice;
use ricochet_materials::MaterialLibrary;
use ricochet_raytrace::{trace, PlugModel, Scene as TraceScene, SegmentKind, TraceOptions};
use ricochet_units::{Real, Vec3};
use serde::Serialize;

use crate::error::Result;
use crate::parts::{Part, PartRole};

/// A plate left out of the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PrunedPart {
    pub part: String,
    /// Particles it would have had in the whole scene (pruning comes before the symmetry
    /// planes).
    pub particles: usize,
    /// How far its nearest particle lay outside the debris' reach at least (mm).
    pub outside_reach_mm: Real,
    pub reason: String,
}

/// The shot the reach is traced for (SI, scene coordinates).
pub(crate) struct Shot {
    pub aim: [Real; 3],
    pub direction: [Real; 3],
    pub speed: Real,
    pub diameter: Real,
    pub density: Real,
    /// Time from the first contact to the end of the run (s).
    pub horizon: Real,
    pub spacing: Real,
    pub spread: Real,
    pub three_d: bool,
    /// Planes x = 0, y = 0 that hold the projectile's centre and path: the debris is
    /// symmetric about them, so the reach is made so (the tracer sends a ray on a plate's
    /// apex to one side only).
    pub symmetric: [bool; 2],
}

/// One reached piece of a ray: from `a` along unit `e` for `len`, at path length `s0` from
/// the bumper at `a`.
#[derive(Debug, Clone, Copy)]
struct Tube {
    a: Vec3,
    e: Vec3,
    len: Real,
    s0: Real,
}

/// Where the debris can be by the end time: tubes about the traced rays widening with path.
pub(crate) struct Reach {
    tubes: Vec<Tube>,
    r0: Real,
    spread: Real,
    /// 1 / sqrt(1 - spread^2): where along a tube a point is closest to being covered.
    lean: Real,
}

impl Reach {
    /// Traces the bundle of `shot` through each lattice (a scene may hold several); `None`
    /// when the tracer cannot follow one of its rays (an offset into a gap between bumpers,
    /// a first plate that is no bumper): then nothing is left out.
    pub(crate) fn trace<'l>(
        lattices: impl IntoIterator<Item = &'l Lattice>,
        lib: &MaterialLibrary,
        shot: &Shot,
    ) -> Result<Option<Self>> {
        let coefficients = ricochet_schonberg::coefficient_set("printed")?;
        let model = PlugModel::default();
        let opts = TraceOptions::new(
            shot.speed,
            shot.diameter,
            shot.density,
            coefficients,
            &model,
        );
        let d = Vec3::from(shot.direction);
        let r = 0.5 * shot.diameter;
        let mut offsets = vec![(0.0, 0.0)];
        if shot.three_d {
            offsets.extend((0..8).map(|k| {
                let a = k as Real * std::f64::consts::FRAC_PI_4;
                (r * a.cos(), r * a.sin())
            }));
        } else {
            offsets.extend([(-r, 0.0), (-0.5 * r, 0.0), (0.5 * r, 0.0), (r, 0.0)]);
        }
        // Directions across the cloud's cone (half-angle atan(spread)): its edges meet plates
        // the centre ray misses, and the tracer follows what they transmit.
        let cone = shot.spread.atan();
        let mut dirs = vec![d];
        // Two unit vectors across d: the cone's axes (u alone in 2-D's x-z plane).
        let seed = if shot.three_d && d.x.abs() > 0.9 {
            Vec3::y()
        } else {
            Vec3::x()
        };
        let u = (seed - d * seed.dot(&d)).normalize();
        let w = d.cross(&u);
        for a in [0.5 * cone, cone] {
            let azimuths = if shot.three_d { 8 } else { 2 };
            for k in 0..azimuths {
                let phi = if shot.three_d {
                    k as Real * std::f64::consts::FRAC_PI_4
                } else {
                    k as Real * std::f64::consts::PI
                };
                let side = u * phi.cos() + w * phi.sin();
                dirs.push(d * a.cos() + side * a.sin());
            }
        }
        let mut tubes = Vec::new();
        for l in lattices {
            let scene = TraceScene::new(l, lib, ricochet_materials::SoundSpeed::Bulk)?;
            let ((x0, x1), (y0, y1)) = scene.panel.extent;
            for ((ox, oy), dir) in offsets
                .iter()
                .flat_map(|o| dirs.iter().map(move |v| (o, v)))
            {
                let at = (
                    (shot.aim[0] + ox).clamp(x0, x1),
                    (shot.aim[1] + oy).clamp(y0, y1),
                );
                // The tracer takes incidences below 89 deg: a cone edge beyond it (an oblique
                // shot's) is traced grazing, along the bumper.
                let incidence = dir.z.clamp(-1.0, 1.0).acos().min(87.0_f64.to_radians());
                let azimuth = dir.y.atan2(dir.x);
                let Ok(t) = trace(&scene, &opts, incidence, azimuth, at) else {
                    return Ok(None);
                };
                // Per segment id: (time, path length) at its end, from the first contact.
                let mut ends: Vec<(Real, Real)> = vec![(0.0, 0.0); t.segments.len()];
                for seg in &t.segments {
                    let (t0, s0) = seg.parent.map_or((0.0, 0.0), |p| ends[p as usize]);
                    let v = seg.speed * shot.speed;
                    let full = (seg.end - seg.start).norm();
                    if seg.kind == SegmentKind::Incident {
                        // Before the bumper: the projectile's own path.
                        ends[seg.id as usize] = (0.0, 0.0);
                        continue;
                    }
                    let reach = if v > 0.0 {
                        ((shot.horizon - t0) * v).clamp(0.0, full)
                    } else {
                        0.0
                    };
                    ends[seg.id as usize] = (t0 + full / v.max(1e-300), s0 + full);
                    if reach > 0.0 {
                        tubes.push(Tube {
                            a: seg.start,
                            e: seg.direction,
                            len: reach,
                            s0,
                        });
                    }
                }
                // The impact point itself, so a tree without children still has a reach.
                tubes.push(Tube {
                    a: Vec3::new(at.0, at.1, shot.aim[2]),
                    e: d,
                    len: 0.0,
                    s0: 0.0,
                });
            }
        }
        for k in 0..2 {
            if shot.symmetric[k] {
                let flipped: Vec<Tube> = tubes
                    .iter()
                    .map(|t| {
                        let mut m = *t;
                        m.a[k] = -m.a[k];
                        m.e[k] = -m.e[k];
                        m
                    })
                    .collect();
                tubes.extend(flipped);
            }
        }
        let spread = shot.spread;
        Ok(Some(Self {
            tubes,
            r0: 2.0 * shot.diameter + 4.0 * shot.spacing,
            spread,
            lean: 1.0 / (1.0 - spread * spread).sqrt(),
        }))
    }

    /// How far `p` lies outside tube `t` (m; <= 0 inside).
    fn outside(&self, t: &Tube, p: Vec3) -> Real {
        let w = p - t.a;
        let x = w.dot(&t.e);
        let y = (w.norm_squared() - x * x).max(0.0).sqrt();
        // The distance minus the growing radius is convex along the tube: its minimum.
        let l = (x + self.spread * y * self.lean).clamp(0.0, t.len);
        ((x - l) * (x - l) + y * y).sqrt() - (self.r0 + self.spread * (t.s0 + l))
    }

    /// How far `p` lies outside the reach (m; <= 0 inside).
    #[cfg(test)]
    fn distance(&self, p: [Real; 3]) -> Real {
        self.tubes
            .iter()
            .map(|t| self.outside(t, Vec3::from(p)))
            .fold(Real::INFINITY, Real::min)
    }

    /// How far the nearest of `pts` lies outside the reach (<= 0: one is inside), or a lower
    /// bound of it. Tubes that cannot come within the points' bounding sphere are only bounded
    /// (the distance is 1-Lipschitz in the point).
    fn nearest(&self, pts: &[[Real; 3]]) -> Real {
        let mut lo = Vec3::repeat(Real::INFINITY);
        let mut hi = Vec3::repeat(Real::NEG_INFINITY);
        for p in pts {
            let p = Vec3::from(*p);
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
        let c = 0.5 * (lo + hi);
        let rho = 0.5 * (hi - lo).norm();
        let mut best = Real::INFINITY;
        let mut near = Vec::new();
        for t in &self.tubes {
            let bound = self.outside(t, c) - rho;
            if bound <= 0.0 {
                near.push(*t);
            } else {
                best = best.min(bound);
            }
        }
        for p in pts {
            let p = Vec3::from(*p);
            for t in &near {
                let d = self.outside(t, p);
                if d <= 0.0 {
                    return d;
                }
                best = best.min(d);
            }
        }
        best
    }
}

/// Leaves out the lattice plates (parts of the bodies named in `lattice_bodies`) that no
/// particle of which the reach covers; returns what was left out.
pub(crate) fn apply(
    reach: &Reach,
    lattice_bodies: &[String],
    parts: &mut Vec<Part>,
    points: &mut Vec<(Vec<[Real; 3]>, [Real; 3])>,
    horizon_us: Real,
) -> Vec<PrunedPart> {
    let prunable = |p: &Part| {
        lattice_bodies.contains(&p.body)
            && matches!(
                p.role,
                PartRole::Bumper | PartRole::Plate | PartRole::RearWall
            )
    };
    let outside: Vec<Option<Real>> = parts
        .par_iter()
        .zip(points.par_iter())
        .map(|(p, (pts, _))| {
            if !prunable(p) || pts.is_empty() {
                return None;
            }
            let d = reach.nearest(pts);
            (d > 0.0).then_some(d)
        })
        .collect();
    let mut drop: Vec<bool> = outside.iter().map(Option::is_some).collect();
    // The verdict is the rear wall's: keep it all when the debris reaches none of it.
    let walls = |drop: &[bool]| {
        parts
            .iter()
            .zip(drop)
            .any(|(p, &d)| p.role == PartRole::RearWall && !d)
    };
    if !walls(&drop) {
        for (k, p) in parts.iter().enumerate() {
            if p.role == PartRole::RearWall {
                drop[k] = false;
            }
        }
    }
    let mut out = Vec::new();
    let mut keep_parts = Vec::with_capacity(parts.len());
    let mut keep_points = Vec::with_capacity(points.len());
    for (k, (p, pts)) in parts.drain(..).zip(points.drain(..)).enumerate() {
        if drop[k] {
            let d = outside[k].unwrap_or(0.0);
            out.push(PrunedPart {
                reason: format!(
                    "beyond the debris' reach by {horizon_us} us: its nearest particle lies \
                     at least {:.1} mm outside the traced rays' widening tubes",
                    d * 1e3
                ),
                part: p.name.clone(),
                particles: pts.0.len(),
                outside_reach_mm: d * 1e3,
            });
        } else {
            keep_parts.push(p);
            keep_points.push(pts);
        }
    }
    *parts = keep_parts;
    *points = keep_points;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One tube along +z from the origin.
    fn reach(len: Real, s0: Real) -> Reach {
        Reach {
            tubes: vec![Tube {
                a: Vec3::zeros(),
                e: Vec3::z(),
                len,
                s0,
            }],
            r0: 1.0,
            spread: 0.5,
            lean: 1.0 / (0.75 as Real).sqrt(),
        }
    }

    /// The closed-form nearest point of a widening tube against a fine scan along it.
    #[test]
    fn the_tube_distance_is_the_minimum_along_the_tube() {
        let r = reach(10.0, 2.0);
        let t = r.tubes[0];
        let points: [[Real; 3]; 5] = [
            [3.0, 0.0, 5.0],
            [8.0, 1.0, -2.0],
            [0.5, 0.0, 14.0],
            [20.0, -3.0, 9.0],
            [0.0, 0.0, 30.0],
        ];
        for p in points {
            let scan = (0..=100_000)
                .map(|i| {
                    let l = t.len * i as Real / 100_000.0;
                    let d = ((p[0]).powi(2) + (p[1]).powi(2) + (p[2] - l).powi(2)).sqrt();
                    d - (r.r0 + r.spread * (t.s0 + l))
                })
                .fold(Real::INFINITY, Real::min);
            assert!(
                (r.distance(p) - scan).abs() < 1e-6,
                "{p:?}: {} vs {scan}",
                r.distance(p)
            );
        }
    }

    /// A part is kept when one point is inside, and reported with its distance otherwise.
    #[test]
    fn only_plates_wholly_outside_are_left_out() {
        let r = reach(4.0, 0.0);
        let part = |name: &str, role| Part {
            name: name.into(),
            body: "lattice".into(),
            role,
            material: "m".into(),
            spacing_m: 0.1,
            thickness_m: 0.3,
            normal: [0.0, 0.0, 1.0],
            particles: 0,
            mass_kg: 0.0,
        };
        let mut parts = vec![
            part("near", PartRole::Plate),
            part("far", PartRole::Plate),
            part("wall", PartRole::RearWall),
        ];
        let mut points = vec![
            (vec![[50.0, 0.0, 0.0], [2.0, 0.0, 3.0]], [0.0; 3]),
            (vec![[50.0, 0.0, 0.0], [10.0, 0.0, 3.0]], [0.0; 3]),
            (vec![[40.0, 0.0, 9.0]], [0.0; 3]),
        ];
        let out = apply(&r, &["lattice".into()], &mut parts, &mut points, 30.0);
        let names: Vec<&str> = parts.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["near", "wall"], "the only rear wall is kept");
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].part, "far");
        // Reported is a lower bound of the nearest point's (10, 0, 3) distance.
        let want = r.distance([10.0, 0.0, 3.0]);
        assert!(want > 0.0 && out[0].outside_reach_mm > 0.0);
        assert!(out[0].outside_reach_mm <= want * 1e3 + 1e-9);
    }
}
