//! Every figure assembled from results: what is drawn, with which labels, ranges and colours.
//! The `plot` crate only draws; the studies call these and write through [`write_line_chart`],
//! [`write_diagram`] and [`write_heatmap`], atomically (ricochet-io).

use std::path::Path;

use ricochet_design::{envelope, Chain, Envelope, Model, Optimised};
use ricochet_lattice::{Lattice, Role};
use ricochet_plot::{palette, Dash, Diagram, HeatMap, LineChart, Polygon, Series, Stroke};
use ricochet_raytrace::{Scene, SegmentKind, Trace};
use ricochet_schonberg::{trajectory_angles, CoefficientSet, Impact};
use ricochet_units::{deg, to_deg, to_km_s, to_mm, Real};

use crate::error::{message, Result};

/// The most curves one chart takes unless told otherwise (`--max-curves`): beyond it the
/// legend covers the plot and the palette repeats.
pub const MAX_CURVES: usize = 24;

/// Refuses a chart of more than `limit` curves, naming the flag that made them.
pub fn check_curves(flag: &str, curves: usize, limit: usize) -> Result<()> {
    if curves > limit {
        return Err(message(format!(
            "{flag} gives {curves} curves on one plot; the limit is {limit} (raise it with \
             --max-curves)"
        )));
    }
    Ok(())
}

/// Refuses a path whose extension is not `what` (png or svg), naming the flag.
pub fn check_extension(flag: &str, path: &Path, what: &str) -> Result<()> {
    if path.extension().and_then(|e| e.to_str()) != Some(what) {
        return Err(message(format!(
            "{flag} = {} must end in .{what}",
            path.display()
        )));
    }
    Ok(())
}

fn supported(path: &Path) -> Result<()> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("png" | "svg") => Ok(()),
        _ => Err(ricochet_plot::PlotError::Extension {
            path: path.display().to_string(),
        }
        .into()),
    }
}

/// The drawing error's own message, without the (temporary) path it was drawn to.
fn draw_message(e: ricochet_plot::PlotError) -> String {
    match e {
        ricochet_plot::PlotError::Draw { message, .. } => message,
        other => other.to_string(),
    }
}

/// Draws a line chart (900 x 600) to `out` atomically.
pub fn write_line_chart(chart: &LineChart, out: &Path) -> Result<()> {
    supported(out)?;
    Ok(ricochet_io::write_atomic_with(out, |tmp| {
        ricochet_plot::line_chart(chart, tmp, (900, 600)).map_err(draw_message)
    })?)
}

/// Draws a section diagram at equal scales (the plot area, about 830 px wide, keeps the
/// section's aspect) to `out` atomically.
pub fn write_diagram(d: &Diagram, out: &Path) -> Result<()> {
    supported(out)?;
    let aspect = (d.y_range.1 - d.y_range.0) / (d.x_range.1 - d.x_range.0);
    let height = (830.0 * aspect + 110.0).clamp(300.0, 2400.0) as u32;
    Ok(ricochet_io::write_atomic_with(out, |tmp| {
        ricochet_plot::diagram(d, tmp, (900, height)).map_err(draw_message)
    })?)
}

/// Draws panels in a grid of `cols` columns, each about 450 px wide at its section's aspect,
/// to `out` atomically.
pub fn write_diagram_grid(panels: &[Diagram], cols: usize, out: &Path) -> Result<()> {
    supported(out)?;
    let d = panels
        .first()
        .ok_or_else(|| crate::error::message("a grid without panels"))?;
    let aspect = (d.y_range.1 - d.y_range.0) / (d.x_range.1 - d.x_range.0);
    let rows = panels.len().div_ceil(cols.max(1)) as f64;
    let height = ((380.0 * aspect + 100.0) * rows).clamp(300.0, 3000.0) as u32;
    Ok(ricochet_io::write_atomic_with(out, |tmp| {
        ricochet_plot::diagram_grid(panels, cols, tmp, (450 * cols as u32, height))
            .map_err(draw_message)
    })?)
}

/// Draws a heat map (900 x 700) to `out` atomically.
pub fn write_heatmap(h: &HeatMap, out: &Path) -> Result<()> {
    supported(out)?;
    Ok(ricochet_io::write_atomic_with(out, |tmp| {
        ricochet_plot::heatmap(h, tmp, (900, 700)).map_err(draw_message)
    })?)
}

/// The paper's Fig. 4: transmitted and ricochet angles against incidence for several t/d.
pub fn angle_chart(
    set: &CoefficientSet,
    velocity: Real,
    c: Real,
    def: &str,
    t_over_d: &[Real],
) -> Result<LineChart> {
    let mut series = Vec::new();
    for (k, &td) in t_over_d.iter().enumerate() {
        let mut tr = Vec::new();
        let mut ri = Vec::new();
        for i in 0..=890 {
            let th = i as Real * 0.1;
            let imp = Impact::new(deg(th), velocity, c, td * 1e-3, 1e-3)?;
            let a = trajectory_angles(&imp, set);
            if a.regime.has_transmission() {
                tr.push((th, to_deg(a.transmitted)));
            }
            if a.regime.has_ricochet() {
                ri.push((th, to_deg(a.ricochet)));
            }
        }
        series.push(Series {
            label: format!("transmitted, t/d = {td}"),
            points: tr,
            color: palette(k),
            dash: Dash::Solid,
        });
        series.push(Series {
            label: format!("ricochet, t/d = {td}"),
            points: ri,
            color: palette(k),
            dash: Dash::Dashed,
        });
    }
    series.push(Series {
        label: "gamma1 = theta (clamp)".into(),
        points: vec![(0.0, 0.0), (75.0, 75.0)],
        color: (0, 0, 0),
        dash: Dash::Dashed,
    });
    Ok(LineChart {
        title: format!(
            "Debris-cloud angles, V = {:.2} km/s, C = {:.2} km/s ({def}), `{}`",
            to_km_s(velocity),
            to_km_s(c),
            set.name
        ),
        x_label: "incidence angle (deg from plate normal)".into(),
        y_label: "transmitted (from normal) / ricochet (from surface) angle (deg)".into(),
        x_range: (0.0, 90.0),
        y_range: (0.0, 90.0),
        series,
        ..LineChart::default()
    })
}

pub fn envelope_chart(
    chain: &Chain,
    env: &Envelope,
    opt: Option<&Optimised>,
    model: Model<'_>,
    angles: &[Real],
) -> Result<LineChart> {
    let pts = |e: &Envelope| {
        e.rows
            .iter()
            .map(|r| (to_deg(r.incidence), r.worst()))
            .collect::<Vec<_>>()
    };
    let mut series = vec![
        Series {
            label: format!("{}: worst of both sides", chain.name),
            points: pts(env),
            color: palette(0),
            dash: Dash::Solid,
        },
        Series {
            label: "main path, +x side".into(),
            points: env
                .rows
                .iter()
                .map(|r| (to_deg(r.incidence), r.plus.rear_wall.main))
                .collect(),
            color: palette(2),
            dash: Dash::Dashed,
        },
        Series {
            label: "main path, -x side".into(),
            points: env
                .rows
                .iter()
                .map(|r| (to_deg(r.incidence), r.minus.rear_wall.main))
                .collect(),
            color: palette(4),
            dash: Dash::Dashed,
        },
    ];
    if let Some(o) = opt {
        let e2 = envelope(&o.chain, model, angles)?;
        series.push(Series {
            label: "optimised chain: worst of both sides".into(),
            points: pts(&e2),
            color: palette(1),
            dash: Dash::Solid,
        });
    }
    Ok(LineChart {
        title: "Kinetic energy normal to the rear wall (fraction of incident)".into(),
        x_label: "incidence angle (deg)".into(),
        y_label: "normal energy fraction".into(),
        x_range: (
            0.0,
            90.0_f64.min(to_deg(*angles.last().unwrap_or(&0.0)) + 1.0),
        ),
        y_range: (0.0, 1.05),
        series,
        ..LineChart::default()
    })
}

/// The paper's Fig. 6: the section with its plates, transmitted rays red, ricochet green.
pub fn section_diagram(l: &Lattice, sc: &Scene, t: &Trace, title: &str) -> Diagram {
    let half = to_mm(l.cell_width) / 2.0;
    // Show the centre cell, widened to where the rays went, within the panel.
    let ((px0, px1), _) = sc.panel.extent;
    let (mut x0, mut x1) = (-half, half);
    for g in &t.segments {
        for p in [g.start, g.end] {
            x0 = x0.min(to_mm(p.x));
            x1 = x1.max(to_mm(p.x));
        }
    }
    let (x0, x1) = (x0.max(to_mm(px0)), x1.min(to_mm(px1)));
    let z0 = to_mm(sc.panel.front_z - 0.25 * (sc.panel.back_z - sc.panel.front_z));
    let z1 = to_mm(sc.panel.back_z) + 2.0;
    let mut polygons = Vec::new();
    for c in l.cells_x() {
        let dx = c as Real * l.cell_width;
        for p in &l.plates {
            let poly = plate_polygon(p, dx);
            if poly.points.iter().all(|q| q.0 < x0 - 1.0)
                || poly.points.iter().all(|q| q.0 > x1 + 1.0)
            {
                continue;
            }
            polygons.push(poly);
        }
    }
    let strokes = t
        .segments
        .iter()
        .map(|g| Stroke {
            from: (to_mm(g.start.x), to_mm(g.start.z)),
            to: (to_mm(g.end.x), to_mm(g.end.z)),
            color: match g.kind {
                SegmentKind::Incident => (0, 0, 0),
                SegmentKind::Transmitted => (215, 25, 28),
                SegmentKind::Ricochet => (26, 150, 65),
            },
            width: 1 + (3.0 * g.energy.sqrt()).round() as u32,
            arrow: true,
        })
        .collect();
    Diagram {
        title: title.to_string(),
        x_label: "x across the cell (mm)".into(),
        y_label: "depth z (mm)".into(),
        x_range: (x0 - 2.0, x1 + 2.0),
        y_range: (z0, z1),
        polygons,
        strokes,
        dots: Vec::new(),
        legend: vec![
            ("incident".into(), (0, 0, 0)),
            ("transmitted".into(), (215, 25, 28)),
            ("ricochet".into(), (26, 150, 65)),
        ],
    }
}

/// A line chart as assembled here (drawn by `crates/plot`).
pub type Chart = LineChart;
/// A section diagram as assembled here.
pub type SectionDiagram = Diagram;

/// The sweep's map: the rear-wall normal energy over impact offset (mm) and incidence (deg),
/// the worst case marked.
pub fn normal_energy_map(
    title: &str,
    offsets_mm: &[Real],
    angles_deg: &[Real],
    values: &[Vec<Real>],
    worst: (Real, Real),
) -> HeatMap {
    HeatMap {
        title: title.to_string(),
        x_label: "impact offset x (mm)".into(),
        y_label: "incidence angle (deg)".into(),
        value_label: "normal KE fraction".into(),
        xs: offsets_mm.to_vec(),
        ys: angles_deg.to_vec(),
        values: values.to_vec(),
        mark: Some(worst),
    }
}

/// One family and integrator of the run-time-against-error bench: (wall time s, error pp)
/// in order of wall time.
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoCurve {
    pub label: String,
    pub points: Vec<(Real, Real)>,
    pub dashed: bool,
    pub filled: bool,
}

/// The bench's Pareto plot: wall time against the error of the kinetic energy left late in
/// the run, a line and markers per curve (a curve of one run a labelled marker), each curve's
/// colour by its place in `curves` (empty ones keep theirs).
pub fn pareto_chart(curves: &[ParetoCurve]) -> LineChart {
    let mut series = Vec::new();
    let mut markers = Vec::new();
    let (mut x_max, mut y_max): (Real, Real) = (1.0, 1.0);
    for (k, c) in curves.iter().enumerate() {
        if c.points.is_empty() {
            continue;
        }
        for p in &c.points {
            x_max = x_max.max(p.0);
            y_max = y_max.max(p.1);
        }
        let color = palette(k);
        if c.points.len() > 1 {
            series.push(Series {
                label: c.label.clone(),
                points: c.points.clone(),
                color,
                dash: if c.dashed { Dash::Dashed } else { Dash::Solid },
            });
        }
        markers.push(ricochet_plot::Markers {
            label: if c.points.len() > 1 {
                String::new()
            } else {
                c.label.clone()
            },
            points: c.points.clone(),
            color,
            filled: c.filled,
        });
    }
    LineChart {
        title: "Lattice check: wall time against error of the kinetic energy left".into(),
        x_label: "wall time (s), this 2-core machine".into(),
        y_label: "|KE - KE_finest| at 30 us (lattice) / 20 us (Whipple), % of initial".into(),
        x_range: (0.0, 1.1 * x_max),
        y_range: (0.0, 1.1 * y_max),
        series,
        markers,
        shade_above: None,
    }
}

/// A set of test shots on a limit plot: label, (velocity km/s, diameter mm), perforated.
pub type TestMarkers = (String, Vec<(Real, Real)>, bool);

/// One incidence angle of an equation's ballistic-limit plot: the curve (velocity km/s,
/// critical diameter mm) and the database's tests of the configuration (label, points,
/// perforated).
#[derive(Debug, Clone, PartialEq)]
pub struct LimitAngle {
    pub label: String,
    pub curve: Vec<(Real, Real)>,
    pub tests: Vec<TestMarkers>,
}

/// An equation's ballistic-limit plot: a curve per angle, the tests as filled (perforated) and
/// open markers, the failure side of the first angle shaded. Scaled to twice the curves' median
/// (the ballistic branch climbs steeply at low speed) and to every test; curve points above
/// the top are left out rather than drawn clamped to its edge.
pub fn limit_chart(
    title: String,
    x_range: (Real, Real),
    angles: &[LimitAngle],
    shade_label: String,
) -> LineChart {
    let mut series = Vec::new();
    let mut markers = Vec::new();
    let mut y_max: Real = 0.0;
    for (k, a) in angles.iter().enumerate() {
        let mut sorted: Vec<Real> = a.curve.iter().map(|p| p.1).collect();
        sorted.sort_by(|a, b| a.total_cmp(b));
        y_max = y_max.max(2.0 * sorted[sorted.len() / 2]);
        series.push(Series {
            label: a.label.clone(),
            points: a.curve.clone(),
            color: palette(k),
            dash: Dash::Solid,
        });
        for (label, pts, failed) in &a.tests {
            if !pts.is_empty() {
                y_max = pts.iter().fold(y_max, |m, p| m.max(p.1));
                markers.push(ricochet_plot::Markers {
                    label: label.clone(),
                    points: pts.clone(),
                    color: palette(k),
                    filled: *failed,
                });
            }
        }
    }
    let top = 1.15 * y_max.max(1e-6);
    for s in &mut series {
        s.points.retain(|p| p.1 <= top);
    }
    LineChart {
        title,
        x_label: "impact velocity (km/s)".into(),
        y_label: "critical projectile diameter (mm)".into(),
        x_range,
        y_range: (0.0, top),
        series,
        markers,
        shade_above: Some((0, (200, 30, 30), shade_label)),
    }
}

/// One point of an SPH ballistic-limit curve as the chart draws it (mm; velocity km/s).
#[derive(Debug, Clone, PartialEq)]
pub struct LimitPoint {
    pub velocity_km_s: Real,
    pub angle_deg: Real,
    /// Largest passing and smallest failing diameter.
    pub pass_mm: Option<Real>,
    pub fail_mm: Option<Real>,
    pub critical_mm: Option<Real>,
}

/// A comparison Whipple's critical diameters at each of the chart's points (mm).
#[derive(Debug, Clone, PartialEq)]
pub struct LimitComparison {
    pub name: String,
    pub nno_mm: Vec<Option<Real>>,
    pub sph_mm: Option<Vec<Option<Real>>>,
}

/// What the ballistic-limit chart draws: plain numbers, no command's report.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitChart {
    pub title: String,
    pub points: Vec<LimitPoint>,
    /// The fitted curve per angle (deg).
    pub fits: Vec<(Real, ricochet_ballistic::ChristiansenFit)>,
    pub whipples: Vec<LimitComparison>,
}

/// Critical diameter against velocity: per angle the bracket bars, the midpoints, the fit; the
/// comparison Whipples by NNO (dashed) and by SPH (open circles).
pub fn blc_chart(r: &LimitChart) -> LineChart {
    let mut series = Vec::new();
    let mut markers: Vec<ricochet_plot::Markers> = Vec::new();
    let mut y_max: Real = 0.0;
    let angles: Vec<Real> = r
        .fits
        .iter()
        .map(|f| f.0)
        .chain(r.points.iter().map(|p| p.angle_deg))
        .fold(Vec::new(), |mut v, a| {
            if !v.contains(&a) {
                v.push(a);
            }
            v
        });
    let vs: Vec<Real> = r.points.iter().map(|p| p.velocity_km_s).collect();
    let (v0, v1) = vs
        .iter()
        .fold((Real::INFINITY, Real::NEG_INFINITY), |m, &v| {
            (m.0.min(v), m.1.max(v))
        });
    for (k, &a) in angles.iter().enumerate() {
        let c = palette(k);
        let at: Vec<&LimitPoint> = r.points.iter().filter(|p| p.angle_deg == a).collect();
        for p in &at {
            if let (Some(lo), Some(hi)) = (p.pass_mm, p.fail_mm) {
                y_max = y_max.max(hi);
                series.push(Series {
                    label: String::new(),
                    points: vec![(p.velocity_km_s, lo), (p.velocity_km_s, hi)],
                    color: c,
                    dash: Dash::Solid,
                });
            }
        }
        markers.push(ricochet_plot::Markers {
            label: format!("SPH critical diameter, {a} deg (bar: pass .. fail)"),
            points: at
                .iter()
                .filter_map(|p| Some((p.velocity_km_s, p.critical_mm?)))
                .collect(),
            color: c,
            filled: true,
        });
        if let Some((_, fit)) = r.fits.iter().find(|f| f.0 == a) {
            let n = 60;
            series.push(Series {
                label: format!("fit, {a} deg"),
                points: (0..=n)
                    .map(|i| {
                        let v = v0 + (v1 - v0) * i as Real / n as Real;
                        (v, fit.diameter(v * 1e3))
                    })
                    .collect(),
                color: c,
                dash: Dash::Solid,
            });
        }
    }
    for (j, w) in r.whipples.iter().enumerate() {
        let col = palette(angles.len() + j);
        let a0 = angles.first().copied().unwrap_or(0.0);
        let pts: Vec<(Real, Real)> = r
            .points
            .iter()
            .zip(&w.nno_mm)
            .filter(|(p, _)| p.angle_deg == a0)
            .filter_map(|(p, d)| Some((p.velocity_km_s, (*d)?)))
            .collect();
        y_max = pts.iter().fold(y_max, |m, p| m.max(p.1));
        series.push(Series {
            label: format!("NNO, Whipple of the {} ({a0} deg)", w.name),
            points: pts,
            color: col,
            dash: Dash::Dashed,
        });
        if let Some(s) = &w.sph_mm {
            let pts: Vec<(Real, Real)> = r
                .points
                .iter()
                .zip(s)
                .filter(|(p, _)| p.angle_deg == a0)
                .filter_map(|(p, d)| Some((p.velocity_km_s, (*d)?)))
                .collect();
            y_max = pts.iter().fold(y_max, |m, p| m.max(p.1));
            markers.push(ricochet_plot::Markers {
                label: format!("SPH, Whipple of the {}", w.name),
                points: pts,
                color: col,
                filled: false,
            });
        }
    }
    for m in &markers {
        y_max = m.points.iter().fold(y_max, |a, p| a.max(p.1));
    }
    LineChart {
        title: r.title.clone(),
        x_label: "impact velocity (km/s)".into(),
        y_label: "critical projectile diameter (mm)".into(),
        x_range: (v0.min(v1) - 0.5, v1.max(v0) + 0.5),
        y_range: (0.0, 1.15 * y_max.max(0.1)),
        series,
        markers,
        shade_above: None,
    }
}

/// The database validation's map: each shot at (velocity km/s, d / d_c NNO), filled where the
/// test perforated, open where it held, green where SPH called it right and red where wrong;
/// the NNO limit (d = d_c) dashed. `points`: (velocity, ratio, perforated, SPH right).
pub fn validation_map(points: &[(Real, Real, bool, bool)], title: &str) -> LineChart {
    let (mut x0, mut x1, mut y1): (Real, Real, Real) = (3.0, 8.0, 1.5);
    for p in points {
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        y1 = y1.max(p.1);
    }
    let set = |label: &str, perforated: bool, right: bool| ricochet_plot::Markers {
        label: label.into(),
        points: points
            .iter()
            .filter(|p| p.2 == perforated && p.3 == right)
            .map(|p| (p.0, p.1))
            .collect(),
        color: if right { (30, 140, 60) } else { (200, 30, 30) },
        filled: perforated,
    };
    LineChart {
        title: title.into(),
        x_label: "impact velocity (km/s)".into(),
        y_label: "d / d_c (NNO)".into(),
        x_range: (x0 - 0.25, x1 + 0.25),
        y_range: (0.0, 1.1 * y1),
        series: vec![Series {
            label: "NNO limit".into(),
            points: vec![(x0 - 0.25, 1.0), (x1 + 0.25, 1.0)],
            color: (0, 0, 0),
            dash: Dash::Dashed,
        }],
        markers: vec![
            set("test P, SPH right", true, true),
            set("test P, SPH wrong", true, false),
            set("test NP, SPH right", false, true),
            set("test NP, SPH wrong", false, false),
        ],
        shade_above: None,
    }
}

/// The ray tracer's rear-wall energy against SPH's (fractions of the projectile's kinetic
/// energy), one point per shot: the plug model open, the calibrated model filled, the line of
/// agreement dashed.
pub fn trace_against_sph_chart(
    plug: &[(Real, Real)],
    calibrated: &[(Real, Real)],
    title: &str,
) -> LineChart {
    let top = plug
        .iter()
        .chain(calibrated)
        .flat_map(|p| [p.0, p.1])
        .filter(|v| v.is_finite())
        .fold(0.05, Real::max)
        * 1.1;
    LineChart {
        title: title.into(),
        x_label: "SPH: energy the rear wall took up / projectile's".into(),
        y_label: "ray trace: energy at the rear wall / projectile's".into(),
        x_range: (0.0, top),
        y_range: (0.0, top),
        series: vec![Series {
            label: "trace = SPH".into(),
            points: vec![(0.0, 0.0), (top, top)],
            color: (0, 0, 0),
            dash: Dash::Dashed,
        }],
        markers: vec![
            ricochet_plot::Markers {
                label: "plug model".into(),
                points: plug.to_vec(),
                color: (200, 30, 30),
                filled: false,
            },
            ricochet_plot::Markers {
                label: "calibrated model".into(),
                points: calibrated.to_vec(),
                color: (30, 90, 200),
                filled: true,
            },
        ],
        shade_above: None,
    }
}

/// A calibration quantity against incidence (deg): one solid curve per SPH series (thickness
/// over diameter, speed), the references (the paper's reading, the plug model) dashed.
pub fn calibration_chart(
    title: &str,
    y_label: &str,
    sph: &[(String, Vec<(Real, Real)>)],
    references: &[(String, Vec<(Real, Real)>)],
) -> LineChart {
    let top = sph
        .iter()
        .chain(references)
        .flat_map(|s| s.1.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(0.1, Real::max)
        * 1.1;
    let mut series: Vec<Series> = sph
        .iter()
        .enumerate()
        .map(|(i, (label, points))| Series {
            label: label.clone(),
            points: points.clone(),
            color: ricochet_plot::palette(i),
            dash: Dash::Solid,
        })
        .collect();
    series.extend(
        references
            .iter()
            .enumerate()
            .map(|(i, (label, points))| Series {
                label: label.clone(),
                points: points.clone(),
                color: if i == 0 { (0, 0, 0) } else { (120, 120, 120) },
                dash: Dash::Dashed,
            }),
    );
    LineChart {
        title: title.into(),
        x_label: "incidence from the plate's normal (deg)".into(),
        y_label: y_label.into(),
        x_range: (0.0, 80.0),
        y_range: (0.0, top),
        series,
        markers: Vec::new(),
        shade_above: None,
    }
}

/// A plate's section shifted by `dx` (m) across, in mm, shaded by its role.
fn plate_polygon(p: &ricochet_lattice::Plate, dx: Real) -> Polygon {
    Polygon {
        points: p
            .section_corners(dx)
            .iter()
            .map(|q| (to_mm(q.x), to_mm(q.y)))
            .collect(),
        fill: match p.role {
            Role::Bumper | Role::RearWall => (90, 90, 90),
            Role::Side => (70, 110, 170),
            Role::Inclined => (140, 140, 140),
        },
    }
}

/// The centre cell's plates of a lattice, without rays: a design's section at equal scales.
pub fn lattice_diagram(l: &Lattice, title: &str) -> Diagram {
    let half = to_mm(l.cell_width) / 2.0;
    let mut polygons = Vec::new();
    let (mut z0, mut z1) = (Real::INFINITY, Real::NEG_INFINITY);
    for p in &l.plates {
        let poly = plate_polygon(p, 0.0);
        for q in &poly.points {
            z0 = z0.min(q.1);
            z1 = z1.max(q.1);
        }
        polygons.push(poly);
    }
    if !z0.is_finite() {
        (z0, z1) = (0.0, 1.0);
    }
    Diagram {
        title: title.to_string(),
        x_label: "x across the cell (mm)".into(),
        y_label: "depth z (mm)".into(),
        x_range: (-half - 2.0, half + 2.0),
        y_range: (z0 - 2.0, z1 + 2.0),
        polygons,
        strokes: Vec::new(),
        dots: Vec::new(),
        legend: Vec::new(),
    }
}
