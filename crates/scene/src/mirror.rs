//! Symmetry planes of a scene: which of x = 0 (2-D, 3-D) and y = 0 (3-D) a scene is symmetric
//! about, each part's mirror part, and the copies of the modelled half or quarter that make up
//! the whole scene for the diagnostics.
//!
//! A scene is symmetric about a plane when its shield's points are (all but a thousandth of
//! them mirrored by a point of the same material and reflected velocity, none on the plane:
//! a point-in-solid fill can differ by a boundary point between a plate and its mirror) and the
//! projectile's centre and path lie in the plane. Such a projectile is filled on a grid offset
//! by half a spacing across the plane whether or not the plane is used
//! (`ricochet_sph::setup::ball_points_offset`, in `build.rs`), so no particle sits on it
//! and the half model is the whole one's half, point for point.

use std::collections::HashMap;

use ricochet_units::Real;
use serde::Serialize;

use crate::error::{message, Result};
use crate::format::{Dimension, MirrorName};
use crate::parts::{Part, PartRole};

/// Whether a projectile centred at `c` flying along `dir` lies in the plane of scene axis `k`.
pub(crate) fn in_plane(c: &[Real; 3], dir: &[Real; 3], k: usize) -> bool {
    c[k].abs() <= 1e-9 && dir[k].abs() <= 1e-12
}

/// Chooses the planes (`solver.mirror`) and keeps the points on their positive sides.
/// `centre`: the projectile's (part 0) centre, `dir` its flight direction.
pub(crate) fn apply(
    choice: MirrorName,
    dim: Dimension,
    parts: &mut [Part],
    points: &mut [(Vec<[Real; 3]>, [Real; 3])],
    centre: Option<[Real; 3]>,
    dir: [Real; 3],
) -> Result<Mirror> {
    let candidates: &[usize] = match dim {
        Dimension::Axi => &[],
        Dimension::Plane => &[0],
        Dimension::Three => &[0, 1],
    };
    let wanted = |k: usize| match choice {
        MirrorName::Auto => true,
        MirrorName::None => false,
        MirrorName::X => k == 0,
        MirrorName::Y => k == 1,
        MirrorName::Xy => true,
    };
    let mut m = Mirror::default();
    for &k in candidates.iter().filter(|&&k| wanted(k)) {
        let why = match centre {
            Some(c) if !in_plane(&c, &dir, k) => Err(format!(
                "the projectile's path is off the plane (centre {:.3} mm, direction {:.4})",
                c[k] * 1e3,
                dir[k]
            )),
            _ => symmetric(parts, points, k),
        };
        match why {
            Ok(map) => {
                m.planes[k] = true;
                m.part[k] = map;
            }
            Err(e) if choice != MirrorName::Auto => {
                return Err(message(format!(
                    "solver.mirror = {}: the scene is not symmetric about {} = 0: {e} (use auto \
                     or none)",
                    format!("{choice:?}").to_lowercase(),
                    ["x", "y"][k]
                )));
            }
            Err(_) => {}
        }
    }
    if m.planes == [false; 2] {
        return Ok(m);
    }
    for (pts, _) in points.iter_mut() {
        pts.retain(|x| (0..2).all(|k| !m.planes[k] || x[k] > 0.0));
    }
    for (p, (pts, _)) in parts.iter_mut().zip(points.iter()) {
        p.particles = pts.len();
    }
    Ok(m)
}

/// The planes a scene runs with and, per plane, each part's mirror part.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Mirror {
    /// Scene x = 0 and y = 0.
    pub planes: [bool; 2],
    /// Per plane, the part that each part's reflected points belong to.
    #[serde(skip)]
    pub part: [Vec<usize>; 2],
}

impl Mirror {
    /// How many copies of the model make the whole scene (1, 2 or 4).
    pub fn copies(&self) -> Real {
        self.planes
            .iter()
            .map(|&p| if p { 2.0 } else { 1.0 })
            .product()
    }

    /// The copies as reflections: bit k reflects scene axis k; 0 is the model itself.
    pub fn reflections(&self) -> impl Iterator<Item = u8> + '_ {
        (0..4u8).filter(|s| (0..2).all(|k| s & (1 << k) == 0 || self.planes[k]))
    }

    /// A point or vector (scene coordinates) in the copy `s`.
    pub fn reflect(s: u8, x: [Real; 3]) -> [Real; 3] {
        let mut y = x;
        for (k, c) in y.iter_mut().take(2).enumerate() {
            if s & (1 << k) != 0 {
                *c = -*c;
            }
        }
        y
    }

    /// The part that part `b`'s points belong to in the copy `s`.
    pub fn part_of(&self, s: u8, b: usize) -> usize {
        let mut b = b;
        for k in 0..2 {
            if s & (1 << k) != 0 {
                b = self.part[k][b];
            }
        }
        b
    }

    /// The planes' names for the summary: `x = 0`, `y = 0`.
    pub fn names(&self) -> Vec<&'static str> {
        let mut out = Vec::new();
        for (k, name) in ["x = 0", "y = 0"].into_iter().enumerate() {
            if self.planes[k] {
                out.push(name);
            }
        }
        out
    }
}

/// Whether the shield (every part but the projectile) is symmetric about scene axis `k` = 0;
/// with each part's mirror part (the projectile its own), or why not.
pub fn symmetric(
    parts: &[Part],
    points: &[(Vec<[Real; 3]>, [Real; 3])],
    k: usize,
) -> std::result::Result<Vec<usize>, String> {
    let dx = parts
        .iter()
        .map(|p| p.spacing_m)
        .fold(Real::INFINITY, Real::min);
    if !dx.is_finite() {
        return Err("no particles".into());
    }
    // Points quantised at a thousandth of the finest spacing: a reflected point lands on the
    // key of its mirror whatever the last bits of either.
    let q = 1e-3 * dx;
    let key = |x: &[Real; 3]| {
        (
            (x[0] / q).round() as i64,
            (x[1] / q).round() as i64,
            (x[2] / q).round() as i64,
        )
    };
    let shield = |b: usize| parts[b].role != PartRole::Projectile;
    let mut owner: HashMap<(i64, i64, i64), usize> = HashMap::new();
    for (b, (pts, _)) in points.iter().enumerate().filter(|(b, _)| shield(*b)) {
        for x in pts {
            if x[k].abs() < 1e-6 * parts[b].spacing_m {
                return Err(format!(
                    "{} has particles on the plane ({:.4} mm from it)",
                    parts[b].name,
                    x[k].abs() * 1e3
                ));
            }
            owner.insert(key(x), b);
        }
    }
    let (mut total, mut missing) = (0usize, 0usize);
    let mut votes: Vec<HashMap<usize, usize>> = vec![HashMap::new(); parts.len()];
    for (b, (pts, v)) in points.iter().enumerate().filter(|(b, _)| shield(*b)) {
        for x in pts {
            total += 1;
            let mut y = *x;
            y[k] = -y[k];
            let found = owner.get(&key(&y)).copied().filter(|&o| {
                let mut w = *v;
                w[k] = -w[k];
                let vo = points[o].1;
                let same_v = (0..3).all(|a| (vo[a] - w[a]).abs() <= 1e-9 * (1.0 + w[a].abs()));
                parts[o].material == parts[b].material && same_v
            });
            match found {
                Some(o) => *votes[b].entry(o).or_default() += 1,
                None => missing += 1,
            }
        }
    }
    if missing as Real > 1e-3 * total as Real {
        return Err(format!(
            "{missing} of its {total} shield particles have no mirror image"
        ));
    }
    Ok((0..parts.len())
        .map(|b| {
            votes[b]
                .iter()
                .max_by_key(|(o, n)| (**n, std::cmp::Reverse(**o)))
                .map_or(b, |(o, _)| *o)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(name: &str, role: PartRole) -> Part {
        Part {
            name: name.into(),
            body: "b".into(),
            role,
            material: "al".into(),
            spacing_m: 1e-3,
            thickness_m: 1e-3,
            normal: [0.0, 0.0, 1.0],
            particles: 0,
            mass_kg: 0.0,
        }
    }

    #[test]
    fn plates_that_mirror_each_other_are_found() {
        // A left and a right plate, cell-centred: each the other's mirror; a centred bumper
        // its own.
        let parts = vec![
            part("left", PartRole::Plate),
            part("right", PartRole::Plate),
            part("bumper", PartRole::Bumper),
        ];
        let row = |lo: i32, hi: i32, z: Real| -> Vec<[Real; 3]> {
            (lo..hi)
                .map(|i| [(i as Real + 0.5) * 1e-3, 0.0, z])
                .collect()
        };
        let points = vec![
            (row(-5, -1, 0.01), [0.0; 3]),
            (row(1, 5, 0.01), [0.0; 3]),
            (row(-5, 5, 0.0), [0.0; 3]),
        ];
        assert_eq!(symmetric(&parts, &points, 0), Ok(vec![1, 0, 2]));
        // Moved sideways, the right plate breaks the symmetry; on the plane, the bumper.
        let mut off = points.clone();
        off[1].0 = row(2, 6, 0.01);
        assert!(symmetric(&parts, &off, 0)
            .unwrap_err()
            .contains("no mirror"));
        let mut on = points.clone();
        on[2].0 = (-5..=5).map(|i| [i as Real * 1e-3, 0.0, 0.0]).collect();
        assert!(symmetric(&parts, &on, 0)
            .unwrap_err()
            .contains("on the plane"));
        // A velocity across the plane is not mirrored by the same velocity.
        let mut moving = points;
        moving[2].1 = [100.0, 0.0, 0.0];
        assert!(symmetric(&parts, &moving, 0).is_err());
    }

    #[test]
    fn the_offset_ball_is_symmetric_and_off_the_planes() {
        let pts = ricochet_sph::setup::ball_points_offset(
            [0.0, 0.0, -3e-3],
            2.5e-3,
            0.5e-3,
            [true, true, false],
        );
        assert!(pts.iter().all(|p| p[0].abs() > 1e-5 && p[1].abs() > 1e-5));
        let key = |p: &[Real; 3]| {
            [
                (p[0] * 1e7).round() as i64,
                (p[1] * 1e7).round() as i64,
                (p[2] * 1e7).round() as i64,
            ]
        };
        let set: std::collections::HashSet<_> = pts.iter().map(key).collect();
        assert!(pts
            .iter()
            .all(|p| set.contains(&key(&[-p[0], -p[1], p[2]]))));
        // Its volume is the sphere's within 3 % at five spacings a radius.
        let v = pts.len() as Real * 0.5e-3f64.powi(3);
        let exact = 4.0 / 3.0 * std::f64::consts::PI * 2.5e-3f64.powi(3);
        assert!((v / exact - 1.0).abs() < 0.03, "{}", v / exact);
    }
}
