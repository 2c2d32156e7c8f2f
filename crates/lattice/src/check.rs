//! Geometric checks of a section: plates inside the cell, no overlap beyond joints.

use ricochet_units::{to_mm, Real, Vec2};

use crate::{invalid, plate_err, LatticeError, Plate};

/// Positional tolerance of the checks (m): 1 um, far below any printed feature.
const TOL: Real = 1e-6;

pub(crate) fn positive(field: &str, v: Real, max: Real) -> Result<Real, LatticeError> {
    if v.is_finite() && v > 0.0 && v <= max {
        Ok(v)
    } else {
        Err(invalid(field, v, &format!("(0, {max}] mm")))
    }
}

/// The centre line must lie in the cell: |x| <= width/2, 0 <= z <= depth.
pub(crate) fn inside_cell(p: &Plate, width: Real, depth: Real) -> Result<(), LatticeError> {
    for (what, v) in [("from_mm", p.from), ("to_mm", p.to)] {
        if v.x.abs() > width / 2.0 + TOL || v.y < -TOL || v.y > depth + TOL {
            return Err(plate_err(
                &p.name,
                format!(
                    "{what} = [{}, {}] is outside the cell: x in [{}, {}] mm, z in [0, {}] mm",
                    to_mm(v.x),
                    to_mm(v.y),
                    -to_mm(width / 2.0),
                    to_mm(width / 2.0),
                    to_mm(depth)
                ),
            ));
        }
    }
    Ok(())
}

/// Closest distance between point `p` and segment `a`-`b`.
pub(crate) fn point_segment(p: Vec2, a: Vec2, b: Vec2) -> Real {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).norm()
}

fn cross(a: Vec2, b: Vec2) -> Real {
    a.x * b.y - a.y * b.x
}

/// Closest distance between segments `a0`-`a1` and `b0`-`b1` (zero when they cross).
pub(crate) fn segment_segment(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2) -> Real {
    let (da, db) = (a1 - a0, b1 - b0);
    let den = cross(da, db);
    if den.abs() > 1e-300 {
        let s = cross(b0 - a0, db) / den;
        let t = cross(b0 - a0, da) / den;
        if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
            return 0.0;
        }
    }
    point_segment(a0, b0, b1)
        .min(point_segment(a1, b0, b1))
        .min(point_segment(b0, a0, a1))
        .min(point_segment(b1, a0, a1))
}

/// Parameter intervals of segment `a0 + t (a1 - a0)`, t in [0, 1], farther than `r` from `j`.
fn outside_disc(a0: Vec2, a1: Vec2, j: Vec2, r: Real, spans: &[(Real, Real)]) -> Vec<(Real, Real)> {
    let d = a1 - a0;
    let f = a0 - j;
    let (qa, qb, qc) = (d.norm_squared(), 2.0 * f.dot(&d), f.norm_squared() - r * r);
    let disc = qb * qb - 4.0 * qa * qc;
    let mut out = Vec::new();
    for &(lo, hi) in spans {
        if disc <= 0.0 {
            out.push((lo, hi));
            continue;
        }
        let sq = disc.sqrt();
        let (t1, t2) = ((-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa));
        if lo < t1.min(hi) {
            out.push((lo, t1.min(hi)));
        }
        if t2.max(lo) < hi {
            out.push((t2.max(lo), hi));
        }
    }
    out
}

/// Rejects two plates whose material overlaps anywhere but at a joint.
///
/// Two plates may share material only near a joint, where an end of one lies on the other
/// (within half the other's thickness). Away from the joint, farther than
/// `(t_a + t_b) / (2 sin phi)` along either plate (phi the angle between them; at most
/// `2 (t_a + t_b)`), their centre lines must stay at least `(t_a + t_b) / 2` apart. Collinear plates may only meet end to end.
pub(crate) fn overlaps(plates: &[Plate]) -> Result<(), LatticeError> {
    for (i, a) in plates.iter().enumerate() {
        for b in &plates[i + 1..] {
            overlap_pair(a, b)?;
        }
    }
    Ok(())
}

fn overlap_pair(a: &Plate, b: &Plate) -> Result<(), LatticeError> {
    let clear = (a.thickness + b.thickness) / 2.0;
    let dist = segment_segment(a.from, a.to, b.from, b.to);
    if dist >= clear - TOL {
        return Ok(());
    }
    let fail = |detail: String| LatticeError::Overlap {
        a: a.name.clone(),
        b: b.name.clone(),
        detail,
    };
    let sin_phi = cross(a.direction(), b.direction()).abs();
    if sin_phi < 1e-6 {
        // Parallel: allowed only end to end along one line.
        let u = a.direction();
        let (a0, a1): (Real, Real) = (0.0, a.length());
        let (p, q) = ((b.from - a.from).dot(&u), (b.to - a.from).dot(&u));
        let (b0, b1) = (p.min(q), p.max(q));
        let shared = a1.min(b1) - a0.max(b0);
        let lateral = cross(u, b.from - a.from).abs();
        if shared > TOL && lateral < clear - TOL {
            return Err(fail(format!(
                "parallel centre lines {:.4} mm apart share {:.4} mm of length (need {:.4} mm apart)",
                to_mm(lateral),
                to_mm(shared),
                to_mm(clear)
            )));
        }
        return Ok(());
    }
    let mut joints = Vec::new();
    for e in [a.from, a.to] {
        if point_segment(e, b.from, b.to) <= b.thickness / 2.0 + TOL {
            joints.push(e);
        }
    }
    for e in [b.from, b.to] {
        if point_segment(e, a.from, a.to) <= a.thickness / 2.0 + TOL {
            joints.push(e);
        }
    }
    if joints.is_empty() {
        return Err(fail(format!(
            "centre lines {:.4} mm apart, less than half the summed thicknesses {:.4} mm, and no end of one lies on the other",
            to_mm(dist),
            to_mm(clear)
        )));
    }
    // Near the joint the plates share material over `clear / sin(phi)`; beyond four times the
    // clearance (phi below about 14.5 deg) they run fused, which is an overlap, not a joint.
    let reach = (clear / sin_phi).min(4.0 * clear) + TOL;
    for (p, q) in [(a, b), (b, a)] {
        let mut spans = vec![(0.0, 1.0)];
        for &j in &joints {
            spans = outside_disc(p.from, p.to, j, reach, &spans);
        }
        // Two straight plates can touch at two separate places only when they run (nearly)
        // along each other: joined at both ends and fused in between. The discs around the
        // joints can cover a short plate whole, so its middle is checked as well.
        let apart = joints
            .iter()
            .any(|&j| joints.iter().any(|&k| (j - k).norm() > 2.0 * clear));
        let mid = (p.from + p.to) / 2.0;
        if apart && point_segment(mid, q.from, q.to) < clear - TOL {
            return Err(fail(format!(
                "`{}` is joined to `{}` at both ends and runs within {:.4} mm of it in between (need {:.4} mm)",
                p.name,
                q.name,
                to_mm(point_segment(mid, q.from, q.to)),
                to_mm(clear)
            )));
        }
        for (lo, hi) in spans {
            let s0 = p.from + (p.to - p.from) * lo;
            let s1 = p.from + (p.to - p.from) * hi;
            let d = segment_segment(s0, s1, q.from, q.to);
            if d < clear - TOL {
                return Err(fail(format!(
                    "`{}` comes within {:.4} mm of `{}` at {:.4} mm from their joint (need {:.4} mm)",
                    p.name,
                    to_mm(d),
                    q.name,
                    to_mm(reach),
                    to_mm(clear)
                )));
            }
        }
    }
    Ok(())
}
