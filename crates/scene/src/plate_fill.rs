//! Filling a lattice's plates with SPH particle positions: a lattice of points at a spacing,
//! kept where the lattice crate's point-in-solid query says a plate's material is. The solver
//! never sees the geometry, only the points and which plate each belongs to.

use ricochet_lattice::{Lattice, Panel};
use ricochet_units::{Real, Vec2, Vec3};

/// The points of one plate.
#[derive(Debug, Clone, PartialEq)]
pub struct PlatePoints<const D: usize> {
    /// Section plate index (2-D) or panel solid index (3-D).
    pub plate: usize,
    pub points: Vec<[Real; D]>,
}

/// Cell centres (i + 1/2) dx of the whole-spacing grid covering [lo, hi].
fn axis(lo: Real, hi: Real, dx: Real) -> impl Iterator<Item = Real> {
    let (a, b) = ((lo / dx).floor() as i64, (hi / dx).ceil() as i64);
    (a..b).map(move |i| (i as Real + 0.5) * dx)
}

/// The section plane (x, z) of the cells `cells` of a lattice filled at spacing `dx`: each
/// point goes to the first plate that holds it, so material shared at a joint is filled once.
pub fn section_points(
    l: &Lattice,
    cells: std::ops::RangeInclusive<i32>,
    dx: Real,
) -> Vec<PlatePoints<2>> {
    let mut plates: Vec<(usize, Real)> = Vec::new();
    let (mut lo, mut hi) = (
        Vec2::repeat(Real::INFINITY),
        Vec2::repeat(Real::NEG_INFINITY),
    );
    for c in cells {
        let shift = c as Real * l.cell_width;
        for (k, p) in l.plates.iter().enumerate() {
            for q in p.section_corners(shift) {
                lo = lo.inf(&q);
                hi = hi.sup(&q);
            }
            plates.push((k, shift));
        }
    }
    let mut out: Vec<PlatePoints<2>> = Vec::new();
    for x in axis(lo.x, hi.x, dx) {
        for z in axis(lo.y, hi.y, dx) {
            let q = Vec2::new(x, z);
            if let Some(&(k, _)) = plates
                .iter()
                .find(|(k, shift)| l.plates[*k].section_contains(q, *shift))
            {
                match out.iter_mut().find(|p| p.plate == k) {
                    Some(p) => p.points.push([x, z]),
                    None => out.push(PlatePoints {
                        plate: k,
                        points: vec![[x, z]],
                    }),
                }
            }
        }
    }
    out.sort_by_key(|p| p.plate);
    out
}

/// The panel's plate solids filled at spacing `dx` (3-D), each point to the first solid that
/// holds it.
pub fn panel_points(panel: &Panel, dx: Real) -> Vec<PlatePoints<3>> {
    let ((x0, x1), (y0, y1)) = panel.extent;
    let mut out: Vec<PlatePoints<3>> = (0..panel.solids.len())
        .map(|plate| PlatePoints {
            plate,
            points: Vec::new(),
        })
        .collect();
    for x in axis(x0, x1, dx) {
        for y in axis(y0, y1, dx) {
            for z in axis(panel.front_z, panel.back_z, dx) {
                if let Some(k) = panel.solid_at(Vec3::new(x, y, z)) {
                    out[k].points.push([x, y, z]);
                }
            }
        }
    }
    out.retain(|p| !p.points.is_empty());
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use ricochet_materials::MaterialLibrary;

    /// Every plate of the paper lattice is filled with about its section area / dx^2 points,
    /// no point twice. The bound is the grid's own: a grid of spacing dx cuts a plate of
    /// thickness t into t/dx rows plus or minus one, so the count may be off by dx/t (a fifth
    /// for 1.256 mm at 0.25 mm), plus 2 % for the plate ends. (A scene rescales the particle
    /// masses to the plate's true mass.)
    #[test]
    fn plates_get_their_area_in_points() {
        let lib = MaterialLibrary::embedded().unwrap();
        let l = Lattice::zheng2025(&lib).unwrap();
        let dx = 0.25e-3;
        let filled = section_points(&l, 0..=0, dx);
        let mut seen = std::collections::HashSet::new();
        for p in &filled {
            let plate = &l.plates[p.plate];
            let area = plate.length() * plate.thickness;
            let want = area / (dx * dx);
            let got = p.points.len() as Real;
            assert!(
                (got / want - 1.0).abs() < dx / plate.thickness + 0.02,
                "{}: {got} points for {want:.0}",
                plate.name
            );
            for q in &p.points {
                assert!(seen.insert(((q[0] / dx).floor() as i64, (q[1] / dx).floor() as i64)));
            }
        }
        assert!(
            filled.len() >= l.plates.len() - 1,
            "some plate got no points"
        );
    }

    /// The 3-D panel: every point lies in the solid it is given to, and a bumper whose
    /// thickness is a whole number of spacings gets its volume / dx^3 points (2 %: the grid
    /// and the slab's faces line up, so only the ends may differ).
    #[test]
    fn panel_solids_get_their_volume_in_points() {
        let lib = MaterialLibrary::embedded().unwrap();
        let l = Lattice::from_json(
            r#"{ "name": "t", "cell_width_mm": 40.0, "depth_mm": 30.0,
            "plates": [
              { "name": "bumper", "role": "bumper", "from_mm": [-20, 0], "to_mm": [20, 0], "thickness_mm": 1.0, "material": "alsi10mg-slm" },
              { "name": "rear", "role": "rear_wall", "from_mm": [-20, 30], "to_mm": [20, 30], "thickness_mm": 2.0, "material": "alsi10mg-slm" }
            ],
            "solid": { "extrude_mm": 10 } }"#,
            &lib,
        )
        .unwrap();
        let panel = l.panel();
        let dx = 0.25e-3;
        let filled = panel_points(&panel, dx);
        for p in &filled {
            let s = &panel.solids[p.plate];
            assert!(p
                .points
                .iter()
                .all(|q| s.contains(Vec3::new(q[0], q[1], q[2]))));
        }
        for (name, t) in [("bumper", 1e-3), ("rear", 2e-3)] {
            let k = panel.solids.iter().position(|s| s.name == name).unwrap();
            let got = filled
                .iter()
                .find(|p| p.plate == k)
                .map_or(0, |p| p.points.len()) as Real;
            let want = 40e-3 * 10e-3 * t / dx.powi(3);
            assert!(
                (got / want - 1.0).abs() < 0.02,
                "{name}: {got} points for {want:.0}"
            );
        }
    }
}
