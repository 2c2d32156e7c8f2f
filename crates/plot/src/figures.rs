//! Section diagrams (plates as polygons, rays as arrows, equal aspect) and heat maps.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{init, PlotError};

/// A filled outline, e.g. a plate's section.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    pub points: Vec<(f64, f64)>,
    pub fill: (u8, u8, u8),
}

/// A straight stroke, optionally with an arrow head at its end.
#[derive(Debug, Clone, PartialEq)]
pub struct Stroke {
    pub from: (f64, f64),
    pub to: (f64, f64),
    pub color: (u8, u8, u8),
    /// Stroke width in pixels.
    pub width: u32,
    pub arrow: bool,
}

/// A filled dot of `radius` pixels (a particle in a snapshot).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dot {
    pub at: (f64, f64),
    pub color: (u8, u8, u8),
    pub radius: u32,
}

/// A drawing in data coordinates with equal scales on both axes. `y` grows downward (depth).
#[derive(Debug, Clone, PartialEq)]
pub struct Diagram {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    pub polygons: Vec<Polygon>,
    pub strokes: Vec<Stroke>,
    /// Drawn after the polygons, before the strokes.
    pub dots: Vec<Dot>,
    /// Legend entries (label, colour).
    pub legend: Vec<(String, (u8, u8, u8))>,
}

/// A map of values on a regular grid: `values[j][i]` at (`xs[i]`, `ys[j]`).
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub value_label: String,
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub values: Vec<Vec<f64>>,
    /// A point to mark (e.g. the worst case).
    pub mark: Option<(f64, f64)>,
}

fn rgb(c: (u8, u8, u8)) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// A perceptually ordered colour scale (viridis control points, linear between them).
pub fn colormap(t: f64) -> (u8, u8, u8) {
    const K: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (K.len() - 1) as f64;
    let i = (x.floor() as usize).min(K.len() - 2);
    let f = x - i as f64;
    let l = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    (
        l(K[i].0, K[i + 1].0),
        l(K[i].1, K[i + 1].1),
        l(K[i].2, K[i + 1].2),
    )
}

fn draw_diagram<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, d: &Diagram) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    panel(&root, d)?;
    root.present().map_err(|e| e.to_string())
}

/// One diagram on its area, not yet presented (a grid presents once, after every panel).
fn panel<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &Diagram) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut c = ChartBuilder::on(root)
        .caption(&d.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        // y grows downward: depth from the front face.
        .build_cartesian_2d(d.x_range.0..d.x_range.1, d.y_range.1..d.y_range.0)
        .map_err(|e| e.to_string())?;
    c.configure_mesh()
        .x_desc(&d.x_label)
        .y_desc(&d.y_label)
        .light_line_style(WHITE)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    let view = (d.x_range, d.y_range);
    for p in &d.polygons {
        let pts = clip_polygon(&p.points, view);
        if pts.len() < 3 {
            continue;
        }
        c.draw_series(std::iter::once(plotters::element::Polygon::new(
            pts,
            rgb(p.fill).filled(),
        )))
        .map_err(|e| e.to_string())?;
    }
    let inside_view = |p: (f64, f64)| {
        p.0 >= view.0 .0 && p.0 <= view.0 .1 && p.1 >= view.1 .0 && p.1 <= view.1 .1
    };
    c.draw_series(
        d.dots
            .iter()
            .filter(|q| inside_view(q.at))
            .map(|q| Circle::new(q.at, q.radius, rgb(q.color).filled())),
    )
    .map_err(|e| e.to_string())?;
    // Arrow heads scale with the drawing.
    let head = 0.015 * (d.x_range.1 - d.x_range.0).abs();
    for s in &d.strokes {
        let style = rgb(s.color).stroke_width(s.width);
        let Some((from, to)) = clip_segment(s.from, s.to, view) else {
            continue;
        };
        c.draw_series(std::iter::once(PathElement::new(vec![from, to], style)))
            .map_err(|e| e.to_string())?;
        let (dx, dy) = (s.to.0 - s.from.0, s.to.1 - s.from.1);
        let len = dx.hypot(dy);
        let (mx, my) = (s.from.0 + dx * 0.6, s.from.1 + dy * 0.6);
        let inside =
            |x: f64, y: f64| x >= view.0 .0 && x <= view.0 .1 && y >= view.1 .0 && y <= view.1 .1;
        if s.arrow && len > 2.0 * head && inside(mx, my) {
            let (ux, uy) = (dx / len, dy / len);
            let back = (mx - ux * head, my - uy * head);
            let wing = 0.5 * head;
            let tri = vec![
                (mx, my),
                (back.0 - uy * wing, back.1 + ux * wing),
                (back.0 + uy * wing, back.1 - ux * wing),
            ];
            c.draw_series(std::iter::once(plotters::element::Polygon::new(
                tri,
                rgb(s.color).filled(),
            )))
            .map_err(|e| e.to_string())?;
        }
    }
    for (label, color) in &d.legend {
        let color = rgb(*color);
        c.draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(|e| e.to_string())?
            .label(label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
            });
    }
    if !d.legend.is_empty() {
        c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn draw_heatmap<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, h: &HeatMap) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (main, bar) = root.split_horizontally(root.dim_in_pixel().0.saturating_sub(110));
    let half = |v: &[f64], i: usize| {
        if v.len() < 2 {
            0.5
        } else if i + 1 < v.len() {
            (v[i + 1] - v[i]) / 2.0
        } else {
            (v[i] - v[i - 1]) / 2.0
        }
    };
    let (x0, x1) = (
        h.xs[0] - half(&h.xs, 0),
        h.xs[h.xs.len() - 1] + half(&h.xs, h.xs.len() - 1),
    );
    let (y0, y1) = (
        h.ys[0] - half(&h.ys, 0),
        h.ys[h.ys.len() - 1] + half(&h.ys, h.ys.len() - 1),
    );
    let vmax = h
        .values
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let scale = if vmax > 0.0 { vmax } else { 1.0 };
    let mut c = ChartBuilder::on(&main)
        .caption(&h.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    c.configure_mesh()
        .disable_mesh()
        .x_desc(&h.x_label)
        .y_desc(&h.y_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    let mut rects = Vec::with_capacity(h.xs.len() * h.ys.len());
    for (j, row) in h.values.iter().enumerate() {
        for (i, v) in row.iter().enumerate() {
            let (hx, hy) = (half(&h.xs, i), half(&h.ys, j));
            rects.push(Rectangle::new(
                [(h.xs[i] - hx, h.ys[j] - hy), (h.xs[i] + hx, h.ys[j] + hy)],
                rgb(colormap(v / scale)).filled(),
            ));
        }
    }
    c.draw_series(rects).map_err(|e| e.to_string())?;
    if let Some(m) = h.mark {
        c.draw_series(std::iter::once(Cross::new(m, 8, RED.stroke_width(3))))
            .map_err(|e| e.to_string())?;
    }
    let mut b = ChartBuilder::on(&bar)
        .margin_top(40)
        .margin_bottom(52)
        .margin_right(10)
        .y_label_area_size(60)
        .caption(&h.value_label, ("sans-serif", 12))
        .build_cartesian_2d(0.0..1.0, 0.0..scale)
        .map_err(|e| e.to_string())?;
    b.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| e.to_string())?;
    let steps = 64;
    b.draw_series((0..steps).map(|k| {
        let (a, z) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
        Rectangle::new(
            [(0.0, a * scale), (1.0, z * scale)],
            rgb(colormap(a)).filled(),
        )
    }))
    .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

type View = ((f64, f64), (f64, f64));

/// The part of a convex or concave polygon inside the view (Sutherland-Hodgman): plotters does
/// not clip shapes to the plotting area.
fn clip_polygon(pts: &[(f64, f64)], ((x0, x1), (y0, y1)): View) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = pts.to_vec();
    // Each edge of the view as (inside test, intersection with the boundary line).
    let edges: [(usize, f64, bool); 4] =
        [(0, x0, true), (0, x1, false), (1, y0, true), (1, y1, false)];
    for (axis, bound, lower) in edges {
        let inside = |p: (f64, f64)| {
            let v = if axis == 0 { p.0 } else { p.1 };
            if lower {
                v >= bound
            } else {
                v <= bound
            }
        };
        let cut = |a: (f64, f64), b: (f64, f64)| {
            let (va, vb) = if axis == 0 { (a.0, b.0) } else { (a.1, b.1) };
            let s = (bound - va) / (vb - va);
            (a.0 + (b.0 - a.0) * s, a.1 + (b.1 - a.1) * s)
        };
        let input = std::mem::take(&mut out);
        for i in 0..input.len() {
            let (a, b) = (input[i], input[(i + 1) % input.len()]);
            match (inside(a), inside(b)) {
                (true, true) => out.push(b),
                (true, false) => out.push(cut(a, b)),
                (false, true) => {
                    out.push(cut(a, b));
                    out.push(b);
                }
                (false, false) => {}
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

/// The part of a segment inside the view (Liang-Barsky), if any.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    ((x0, x1), (y0, y1)): View,
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((
        (a.0 + dx * t0, a.1 + dy * t0),
        (a.0 + dx * t1, a.1 + dy * t1),
    ))
}

macro_rules! render {
    ($path:expr, $size:expr, $f:ident, $data:expr) => {{
        init();
        let p = $path.display().to_string();
        let res = match $path.extension().and_then(|e| e.to_str()) {
            Some("png") => $f(BitMapBackend::new($path, $size).into_drawing_area(), $data),
            Some("svg") => $f(SVGBackend::new($path, $size).into_drawing_area(), $data),
            _ => return Err(PlotError::Extension { path: p }),
        };
        res.map_err(|message| PlotError::Draw { path: p, message })
    }};
}

/// Draws a section diagram to `path` (.png or .svg).
pub fn diagram(d: &Diagram, path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    if !(d.x_range.0 < d.x_range.1 && d.y_range.0 < d.y_range.1) {
        return Err(PlotError::Data(format!(
            "empty axis range in `{}`",
            d.title
        )));
    }
    render!(path, size, draw_diagram, d)
}

fn draw_grid<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    (panels, cols): (&[Diagram], usize),
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let rows = panels.len().div_ceil(cols);
    for (area, d) in root.split_evenly((rows, cols)).into_iter().zip(panels) {
        panel(&area, d)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Draws `panels` in a grid of `cols` columns, row by row, to `path` (.png or .svg).
pub fn diagram_grid(
    panels: &[Diagram],
    cols: usize,
    path: &Path,
    size: (u32, u32),
) -> Result<(), PlotError> {
    if panels.is_empty() || cols == 0 {
        return Err(PlotError::Data("a grid needs panels and columns".into()));
    }
    if let Some(d) = panels
        .iter()
        .find(|d| !(d.x_range.0 < d.x_range.1 && d.y_range.0 < d.y_range.1))
    {
        return Err(PlotError::Data(format!(
            "empty axis range in `{}`",
            d.title
        )));
    }
    render!(path, size, draw_grid, (panels, cols))
}

/// Draws a heat map to `path` (.png or .svg).
pub fn heatmap(h: &HeatMap, path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    if h.xs.is_empty() || h.ys.is_empty() {
        return Err(PlotError::Data(format!("empty grid in `{}`", h.title)));
    }
    if h.values.len() != h.ys.len() || h.values.iter().any(|r| r.len() != h.xs.len()) {
        return Err(PlotError::Data(format!(
            "`{}`: values must be {} rows of {}",
            h.title,
            h.ys.len(),
            h.xs.len()
        )));
    }
    render!(path, size, draw_heatmap, h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagrams_and_heatmaps_render_to_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("ricochet-fig-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let d = Diagram {
            title: "Section".into(),
            x_label: "x (mm)".into(),
            y_label: "z (mm)".into(),
            x_range: (-10.0, 10.0),
            y_range: (0.0, 20.0),
            polygons: vec![Polygon {
                points: vec![(-10.0, 0.0), (10.0, 0.0), (10.0, 1.0), (-10.0, 1.0)],
                fill: (120, 120, 120),
            }],
            strokes: vec![Stroke {
                from: (0.0, -5.0),
                to: (0.0, 15.0),
                color: (220, 30, 30),
                width: 2,
                arrow: true,
            }],
            dots: vec![Dot {
                at: (1.0, 5.0),
                color: (0, 0, 200),
                radius: 2,
            }],
            legend: vec![("transmitted".into(), (220, 30, 30))],
        };
        diagram(&d, &dir.join("d.svg"), (300, 300)).unwrap();
        diagram_grid(
            &[d.clone(), d.clone(), d.clone()],
            2,
            &dir.join("g.svg"),
            (600, 600),
        )
        .unwrap();
        let grid = std::fs::read_to_string(dir.join("g.svg")).unwrap();
        assert_eq!(grid.matches("Section").count(), 3);
        assert!(diagram_grid(&[], 2, &dir.join("g.svg"), (600, 600)).is_err());
        diagram(&d, &dir.join("d.png"), (300, 300)).unwrap();
        let svg = std::fs::read_to_string(dir.join("d.svg")).unwrap();
        assert!(svg.contains("Section") && svg.contains("transmitted"));
        let h = HeatMap {
            title: "Map".into(),
            x_label: "offset (mm)".into(),
            y_label: "angle (deg)".into(),
            value_label: "energy".into(),
            xs: vec![0.0, 1.0, 2.0],
            ys: vec![0.0, 5.0],
            values: vec![vec![0.0, 0.5, 1.0], vec![0.2, f64::NAN, 0.1]],
            mark: Some((2.0, 0.0)),
        };
        heatmap(&h, &dir.join("h.png"), (400, 300)).unwrap();
        heatmap(&h, &dir.join("h.svg"), (400, 300)).unwrap();
        let mut bad = h.clone();
        bad.values.pop();
        assert!(matches!(
            heatmap(&bad, &dir.join("h.png"), (10, 10)),
            Err(PlotError::Data(_))
        ));
        assert_eq!(colormap(0.0), (68, 1, 84));
        // Shapes are clipped to the view: a square half outside keeps its inside half.
        let view = ((0.0, 1.0), (0.0, 1.0));
        let sq = clip_polygon(&[(0.5, 0.2), (1.5, 0.2), (1.5, 0.8), (0.5, 0.8)], view);
        let area: f64 = (0..sq.len())
            .map(|i| {
                let (a, b) = (sq[i], sq[(i + 1) % sq.len()]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f64>()
            / 2.0;
        assert!((area.abs() - 0.3).abs() < 1e-12);
        assert_eq!(
            clip_segment((-1.0, 0.5), (2.0, 0.5), view),
            Some(((0.0, 0.5), (1.0, 0.5)))
        );
        assert_eq!(clip_segment((2.0, 2.0), (3.0, 3.0), view), None);
        assert_eq!(colormap(1.0), (253, 231, 37));
        std::fs::remove_dir_all(&dir).ok();
    }
}
