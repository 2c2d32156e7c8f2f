//! Figures drawn from a finished SPH check's folder (its frames, `clouds.csv` and
//! `summary.json`): particle snapshots coloured by body and by speed with velocity arrows (the
//! paper's Figures 17-21), the representative particles' speed against time (Figures 23, 25)
//! and the SPH-measured debris paths drawn over the ray trace's section (Figure 13).

use std::path::Path;

use ricochet_plot::{colormap, palette, Dash, Diagram, Dot, LineChart, Series, Stroke};
use ricochet_sph::frame_read::{read_frame, read_pvd, Frame};
use ricochet_units::Real;

use crate::error::{message, Result};
use crate::figures::{write_diagram_grid, write_line_chart};
use crate::scene::Dimension;

/// What a snapshot's particles are coloured by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colouring {
    /// The paper's colours: projectile material red, shield debris (damage 1) green, intact
    /// shield grey.
    Body,
    /// Speed on the viridis scale from 0 to the impact speed, with velocity arrows.
    Speed,
}

const PROJECTILE: (u8, u8, u8) = (215, 25, 28);
const DEBRIS: (u8, u8, u8) = (26, 150, 65);
const INTACT: (u8, u8, u8) = (175, 175, 175);
/// A 3-D snapshot shows the particles within this many of the shield's spacing of y = 0: the
/// shield's rows sit half a spacing off the plane, so the slab holds the two nearest rows.
const SLAB: Real = 0.6;
/// Arrows drawn per panel at most (the fastest particles first would hide the cloud's shape, so
/// they are spread evenly over the moving particles).
const MAX_ARROWS: usize = 400;

/// The section coordinates (x, depth z; m) of a frame point and velocity: 2-D and r-z frames
/// hold (x or r, z, 0); 3-D frames (x, y, z), cut to the slab |y| < `slab`.
fn section(dim: Dimension, p: [Real; 3], slab: Real) -> Option<(Real, Real)> {
    match dim {
        Dimension::Three => (p[1].abs() < slab).then_some((p[0], p[2])),
        _ => Some((p[0], p[1])),
    }
}

fn velocity(dim: Dimension, v: [Real; 3]) -> (Real, Real) {
    match dim {
        Dimension::Three => (v[0], v[2]),
        _ => (v[0], v[1]),
    }
}

/// One panel: the particles of `frame` at `time_us`, in the view `(x, z)` (mm).
fn snapshot_panel(
    frame: &Frame,
    time_us: Real,
    (dim, projectile_bodies, spacing_mm, speed_m_s, mirror_x): (
        Dimension,
        &[bool],
        Real,
        Real,
        bool,
    ),
    colouring: Colouring,
    view: ((Real, Real), (Real, Real)),
) -> Diagram {
    let body = frame.scalar("body");
    let damage = frame.scalar("damage");
    let vel = frame.vector("velocity_m_s");
    let mut dots = Vec::new();
    let mut strokes = Vec::new();
    let mut moving = Vec::new();
    let slab = SLAB * 1e-3 * spacing_mm;
    for (i, &p) in frame.points.iter().enumerate() {
        let Some((x, z)) = section(dim, p, slab) else {
            continue;
        };
        let (vx, vz) = vel.as_ref().map_or((0.0, 0.0), |v| velocity(dim, v[i]));
        let speed = vx.hypot(vz);
        let color = match colouring {
            Colouring::Body => {
                let b = body.map_or(0, |b| b[i] as usize);
                if projectile_bodies.get(b).copied().unwrap_or(false) {
                    PROJECTILE
                } else if damage.is_some_and(|d| d[i] >= 1.0) {
                    DEBRIS
                } else {
                    INTACT
                }
            }
            Colouring::Speed => colormap(speed / speed_m_s),
        };
        // r-z frames hold r >= 0, and a run mirrored in x = 0 the half x > 0: the section is
        // drawn with its reflection.
        let mirror = if dim == Dimension::Axi || mirror_x {
            vec![1.0, -1.0]
        } else {
            vec![1.0]
        };
        for s in mirror {
            dots.push(Dot {
                at: (s * x * 1e3, z * 1e3),
                color,
                radius: 1,
            });
            if colouring == Colouring::Speed && speed > 0.05 * speed_m_s {
                moving.push(((s * x * 1e3, z * 1e3), (s * vx, vz)));
            }
        }
    }
    // Arrows: length a twentieth of the view's width at the impact speed.
    let len = 0.05 * (view.0 .1 - view.0 .0) / speed_m_s;
    let every = moving.len().div_ceil(MAX_ARROWS).max(1);
    for (at, v) in moving.into_iter().step_by(every) {
        strokes.push(Stroke {
            from: at,
            to: (at.0 + v.0 * len, at.1 + v.1 * len),
            color: (20, 20, 20),
            width: 1,
            arrow: true,
        });
    }
    Diagram {
        title: format!("t = {time_us:.1} us"),
        x_label: if dim == Dimension::Axi {
            "r, mirrored (mm)"
        } else {
            "x (mm)"
        }
        .into(),
        y_label: "depth z (mm)".into(),
        x_range: view.0,
        y_range: view.1,
        polygons: Vec::new(),
        strokes,
        dots,
        legend: match colouring {
            Colouring::Body => vec![
                ("projectile".into(), PROJECTILE),
                ("shield debris".into(), DEBRIS),
                ("intact shield".into(), INTACT),
            ],
            Colouring::Speed => (0..=4)
                .map(|k| {
                    let f = k as Real / 4.0;
                    (format!("{:.1} km/s", f * speed_m_s / 1e3), colormap(f))
                })
                .collect(),
        },
    }
}

/// The frames nearest to the given fractions of the last frame's time: (time s, file).
fn pick_frames(
    frames: &[(Real, std::path::PathBuf)],
    run: &Path,
    fractions: &[Real],
) -> Result<Vec<(Real, std::path::PathBuf)>> {
    let last = frames
        .last()
        .map(|f| f.0)
        .ok_or_else(|| message(format!("{}: no frames", run.display())))?;
    let mut out: Vec<(Real, std::path::PathBuf)> = Vec::new();
    for f in fractions {
        let t = f * last;
        if let Some(best) = frames
            .iter()
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
        {
            if !out.iter().any(|o| o.1 == best.1) {
                out.push(best.clone());
            }
        }
    }
    Ok(out)
}

/// Snapshot grids of a run at a tenth, a fifth, half and all of its time, coloured by body and
/// by speed: writes `snapshots-body` and `snapshots-speed` (.png and .svg) into `run`.
pub fn snapshots(run: &Path, dim: Dimension, title: &str) -> Result<Vec<String>> {
    let file = run.join("summary.json");
    let text =
        std::fs::read_to_string(&file).map_err(|e| message(format!("{}: {e}", file.display())))?;
    let summary: serde_json::Value = serde_json::from_str(&text)?;
    let parts = summary
        .get("parts")
        .and_then(|p| p.as_array())
        .ok_or_else(|| message(format!("{}: summary.json has no parts", run.display())))?;
    let projectile: Vec<bool> = parts
        .iter()
        .map(|p| p.get("role").and_then(|r| r.as_str()) == Some("projectile"))
        .collect();
    let spacing_mm = parts
        .iter()
        .filter_map(|p| p.get("spacing_m").and_then(|s| s.as_f64()))
        .fold(0.0, Real::max)
        * 1e3;
    let mirror_x = summary
        .get("mirror_planes")
        .and_then(|m| m.as_array())
        .is_some_and(|m| m.iter().any(|p| p.as_str() == Some("x = 0")));
    let all = read_pvd(&run.join("frames.pvd"))?;
    let frames = pick_frames(&all, run, &[0.1, 0.2, 0.5, 1.0])?;
    // The view: the shield and projectile as they were at the start, with a margin.
    let first = all
        .first()
        .map(|f| read_frame(&f.1))
        .transpose()?
        .ok_or_else(|| message("no first frame"))?;
    let (mut x0, mut x1, mut z0, mut z1) = (
        Real::INFINITY,
        Real::NEG_INFINITY,
        Real::INFINITY,
        Real::NEG_INFINITY,
    );
    for &p in &first.points {
        if let Some((x, z)) = section(dim, p, SLAB * 1e-3 * spacing_mm) {
            let x = x * 1e3;
            let xl = if dim == Dimension::Axi || mirror_x {
                -x
            } else {
                x
            };
            x0 = x0.min(xl);
            x1 = x1.max(x);
            z0 = z0.min(z * 1e3);
            z1 = z1.max(z * 1e3);
        }
    }
    if !(x0 < x1 && z0 < z1) {
        return Err(message(format!("{}: an empty first frame", run.display())));
    }
    let m = 0.03 * (x1 - x0).max(z1 - z0);
    let view = ((x0 - m, x1 + m), (z0 - 4.0 * m, z1 + m));
    let speed = summary
        .get("clouds")
        .and_then(|_| first.vector("velocity_m_s"))
        .map(|v| v.iter().map(ricochet_units::arr::norm).fold(0.0, Real::max))
        .filter(|s| *s > 0.0)
        .unwrap_or(1.0);
    let loaded: Vec<(Real, Frame)> = frames
        .iter()
        .map(|(t, f)| Ok((*t, read_frame(f)?)))
        .collect::<Result<_>>()?;
    let mut written = Vec::new();
    for (colouring, name) in [
        (Colouring::Body, "snapshots-body"),
        (Colouring::Speed, "snapshots-speed"),
    ] {
        let mut panels: Vec<Diagram> = loaded
            .iter()
            .map(|(t, f)| {
                snapshot_panel(
                    f,
                    t * 1e6,
                    (dim, &projectile, spacing_mm, speed, mirror_x),
                    colouring,
                    view,
                )
            })
            .collect();
        if let Some(p) = panels.first_mut() {
            p.title = format!("{title}: {}", p.title);
        }
        for ext in ["png", "svg"] {
            write_diagram_grid(&panels, 2, &run.join(format!("{name}.{ext}")))?;
        }
        written.push(name.to_string());
    }
    Ok(written)
}

/// A cloud's name, its representative particle's (time us, speed km/s) and its last mass (g).
type CloudCurve = (String, Vec<(Real, Real)>, Real);

/// The representative particle's speed (km/s) of each of the heaviest clouds against time, from
/// `clouds.csv` (the paper's Figures 23 and 25: one particle per debris-cloud component).
pub fn velocity_chart(run: &Path, title: &str, clouds: usize) -> Result<Option<LineChart>> {
    let Ok(text) = std::fs::read_to_string(run.join("clouds.csv")) else {
        return Ok(None);
    };
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n);
    let (Some(ct), Some(cn), Some(cm), Some(cv)) = (
        col("time_us"),
        col("cloud"),
        col("mass_g"),
        col("representative_speed_km_s"),
    ) else {
        return Ok(None);
    };
    // Per cloud: its (t, speed) rows and its last mass.
    let mut series: Vec<CloudCurve> = Vec::new();
    for l in lines {
        let c: Vec<&str> = l.split(',').collect();
        let num = |k: usize| c.get(k).and_then(|x| x.parse::<Real>().ok());
        let (Some(t), Some(name), Some(m), Some(v)) = (num(ct), c.get(cn), num(cm), num(cv)) else {
            continue;
        };
        match series.iter_mut().find(|s| s.0 == *name) {
            Some(s) => {
                s.1.push((t, v));
                s.2 = m;
            }
            None => series.push((name.to_string(), vec![(t, v)], m)),
        }
    }
    series.sort_by(|a, b| b.2.total_cmp(&a.2));
    // A symmetric shot's left and right clouds are mirror images: one curve draws both.
    let mut kept: Vec<CloudCurve> = Vec::new();
    for s in series {
        match kept.iter_mut().find(|k| k.1 == s.1) {
            Some(k) => k.0 = format!("{} = {}", k.0, s.0),
            None => kept.push(s),
        }
    }
    let mut series = kept;
    series.truncate(clouds);
    if series.is_empty() {
        return Ok(None);
    }
    let t_max = series
        .iter()
        .flat_map(|s| s.1.iter().map(|p| p.0))
        .fold(1.0, Real::max);
    let v_max = series
        .iter()
        .flat_map(|s| s.1.iter().map(|p| p.1))
        .fold(0.5, Real::max);
    Ok(Some(LineChart {
        title: format!("{title}: speed of each cloud's representative particle"),
        x_label: "time (us)".into(),
        y_label: "speed (km/s)".into(),
        x_range: (0.0, t_max),
        y_range: (0.0, 1.05 * v_max),
        series: series
            .into_iter()
            .enumerate()
            .map(|(k, (name, points, m))| Series {
                label: format!("{name} ({m:.2} g)"),
                points,
                color: palette(k),
                dash: if k < 8 { Dash::Solid } else { Dash::Dashed },
            })
            .collect(),
        ..LineChart::default()
    }))
}

/// Writes `velocity` (.png, .svg) into `run` when it has clouds; the name written.
pub fn write_velocity_chart(run: &Path, title: &str) -> Result<Option<String>> {
    let Some(chart) = velocity_chart(run, title, 6)? else {
        return Ok(None);
    };
    for ext in ["png", "svg"] {
        write_line_chart(&chart, &run.join(format!("velocity.{ext}")))?;
    }
    Ok(Some("velocity".into()))
}

/// The SPH-measured debris paths (damage site to damage site, `summary.json`'s
/// `measured_angles_deg` with their sites) drawn over a section diagram in blue, with each
/// path's angle to its plate's normal beside the ray tracer's.
pub fn overlay_paths(d: &mut Diagram, summary: &serde_json::Value) {
    let Some(paths) = summary
        .get("measured_angles_deg")
        .and_then(|p| p.as_array())
    else {
        return;
    };
    let xy = |v: Option<&serde_json::Value>| -> Option<(Real, Real)> {
        let a = v?.as_array()?;
        Some((a.first()?.as_f64()?, a.get(1)?.as_f64()?))
    };
    const BLUE: (u8, u8, u8) = (30, 80, 220);
    for p in paths {
        let (Some(a), Some(b)) = (xy(p.get("from_site_mm")), xy(p.get("to_site_mm"))) else {
            continue;
        };
        d.strokes.push(Stroke {
            from: a,
            to: b,
            color: BLUE,
            width: 2,
            arrow: true,
        });
        for at in [a, b] {
            d.dots.push(Dot {
                at,
                color: BLUE,
                radius: 3,
            });
        }
    }
    d.legend.push(("SPH damage-site path".into(), BLUE));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The heaviest clouds are drawn, mirror images share one curve, and a missing file is no
    /// figure rather than an error.
    #[test]
    fn velocity_curves_follow_the_clouds_file() {
        let dir = std::env::temp_dir().join(format!("ricochet-vel-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert!(velocity_chart(&dir, "t", 6).unwrap().is_none());
        let mut csv = String::from("time_us,cloud,particles,mass_g,momentum_x_kg_m_s,momentum_z_kg_m_s,kinetic_energy_j,direction_deg,representative_speed_km_s\n");
        for (t, v) in [(0.0, 6.0), (1.0, 3.0)] {
            csv += &format!("{t},projectile,10,5,0,0,0,0,{v}\n");
            csv += &format!("{t},through:p1-left,3,2,0,0,0,0,{}\n", v / 2.0);
            csv += &format!("{t},through:p1-right,3,2,0,0,0,0,{}\n", v / 2.0);
            csv += &format!("{t},ricochet:bumper,1,0.1,0,0,0,0,1\n");
        }
        std::fs::write(dir.join("clouds.csv"), csv).unwrap();
        let c = velocity_chart(&dir, "t", 2).unwrap().unwrap();
        let labels: Vec<&str> = c.series.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "projectile (5.00 g)",
                "through:p1-left = through:p1-right (2.00 g)"
            ]
        );
        assert_eq!(c.series[0].points, [(0.0, 6.0), (1.0, 3.0)]);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn measured_paths_are_drawn_site_to_site() {
        let mut d = Diagram {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            x_range: (-1.0, 1.0),
            y_range: (0.0, 1.0),
            polygons: Vec::new(),
            strokes: Vec::new(),
            dots: Vec::new(),
            legend: Vec::new(),
        };
        let summary = serde_json::json!({"measured_angles_deg": [
            {"from": "bumper", "to": "p1", "angle_deg": 20.0, "traced_deg": 19.0,
             "from_site_mm": [0.0, 0.5], "to_site_mm": [3.0, 10.0]},
            {"from": "p1", "to": "p2", "angle_deg": 20.0}
        ]});
        overlay_paths(&mut d, &summary);
        assert_eq!(d.strokes.len(), 1, "a path without sites is left out");
        assert_eq!(
            (d.strokes[0].from, d.strokes[0].to),
            ((0.0, 0.5), (3.0, 10.0))
        );
        assert_eq!(d.dots.len(), 2);
    }
}
