//! Plots for Ricochet, PNG and SVG, drawn with plotters and an embedded font.
//!
//! The font (DejaVu Sans, Bitstream Vera licence, `data/fonts/`) is compiled in and registered
//! once, so plots render the same on any machine and need no system font library. This crate
//! knows nothing of the physics: callers hand it named series of (x, y) points.

mod figures;

pub use figures::{
    colormap, diagram, diagram_grid, heatmap, Diagram, Dot, HeatMap, Polygon, Stroke,
};

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

const FONT: &[u8] = include_bytes!("../../../data/fonts/DejaVuSans.ttf");

/// Errors from drawing.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("plot `{path}`: {message}")]
    Draw { path: String, message: String },
    #[error("plot `{path}`: unsupported extension (use .png or .svg)")]
    Extension { path: String },
    #[error("plot: {0}")]
    Data(String),
}

/// Registers the embedded font under "sans-serif". Called by every plotting function.
pub fn init() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TTF shipped with the crate; a failure is a build defect and
        // shows up as a drawing error, never a panic.
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Line style of a series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    Solid,
    Dashed,
}

/// One named curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// RGB colour.
    pub color: (u8, u8, u8),
    pub dash: Dash,
}

/// Scattered points drawn as circles, filled or open (e.g. test shots: failed / passed).
#[derive(Debug, Clone, PartialEq)]
pub struct Markers {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: (u8, u8, u8),
    pub filled: bool,
}

/// A line chart: title, axis labels, axis ranges, series, markers, and optionally the region
/// above one series shaded (a ballistic-limit plot's failure region).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LineChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    pub series: Vec<Series>,
    pub markers: Vec<Markers>,
    /// Shade above series `index` in this colour, with this legend label.
    pub shade_above: Option<(usize, (u8, u8, u8), String)>,
}

/// A colour cycle that stays readable in print.
pub fn palette(i: usize) -> (u8, u8, u8) {
    const P: [(u8, u8, u8); 8] = [
        (31, 119, 180),
        (214, 39, 40),
        (44, 160, 44),
        (148, 103, 189),
        (255, 127, 14),
        (140, 86, 75),
        (23, 190, 207),
        (127, 127, 127),
    ];
    P[i % P.len()]
}

fn draw_on<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    chart: &LineChart,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut c = ChartBuilder::on(&root)
        .caption(&chart.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(
            chart.x_range.0..chart.x_range.1,
            chart.y_range.0..chart.y_range.1,
        )
        .map_err(|e| e.to_string())?;
    c.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|e| e.to_string())?;
    if let Some((i, col, label)) = &chart.shade_above {
        if let Some(s) = chart.series.get(*i) {
            let mut pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(x, y)| (x, y.min(chart.y_range.1)))
                .collect();
            if pts.len() >= 2 {
                let (x0, x1) = (pts[0].0, pts[pts.len() - 1].0);
                pts.push((x1, chart.y_range.1));
                pts.push((x0, chart.y_range.1));
                let fill = RGBColor(col.0, col.1, col.2).mix(0.18).filled();
                c.draw_series(std::iter::once(plotters::element::Polygon::new(pts, fill)))
                    .map_err(|e| e.to_string())?
                    .label(label.clone())
                    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], fill));
            }
        }
    }
    for m in &chart.markers {
        let color = RGBColor(m.color.0, m.color.1, m.color.2);
        let style = if m.filled {
            color.filled()
        } else {
            color.stroke_width(2)
        };
        let anno = c
            .draw_series(m.points.iter().map(|&p| Circle::new(p, 4, style)))
            .map_err(|e| e.to_string())?;
        // An empty label draws no legend entry (markers on a labelled curve).
        if !m.label.is_empty() {
            anno.label(m.label.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, style));
        }
    }
    for s in &chart.series {
        let color = RGBColor(s.color.0, s.color.1, s.color.2);
        let style = color.stroke_width(2);
        let pts = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite());
        let anno = match s.dash {
            Dash::Solid => c
                .draw_series(LineSeries::new(pts, style))
                .map_err(|e| e.to_string())?,
            Dash::Dashed => c
                .draw_series(DashedLineSeries::new(pts, 8, 5, style))
                .map_err(|e| e.to_string())?,
        };
        if !s.label.is_empty() {
            anno.label(s.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        }
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws `chart` to `path`; the extension (.png or .svg) picks the backend.
pub fn line_chart(chart: &LineChart, path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    init();
    let p = path.display().to_string();
    if !(chart.x_range.0 < chart.x_range.1 && chart.y_range.0 < chart.y_range.1) {
        return Err(PlotError::Data(format!(
            "empty axis range in `{}`",
            chart.title
        )));
    }
    let res = match path.extension().and_then(|e| e.to_str()) {
        Some("png") => draw_on(BitMapBackend::new(path, size).into_drawing_area(), chart),
        Some("svg") => draw_on(SVGBackend::new(path, size).into_drawing_area(), chart),
        _ => return Err(PlotError::Extension { path: p }),
    };
    res.map_err(|message| PlotError::Draw { path: p, message })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart() -> LineChart {
        LineChart {
            title: "Test chart".into(),
            x_label: "x (deg)".into(),
            y_label: "y (deg)".into(),
            x_range: (0.0, 10.0),
            y_range: (0.0, 5.0),
            series: vec![Series {
                label: "line".into(),
                points: vec![(0.0, 0.0), (10.0, 5.0), (5.0, f64::NAN)],
                color: palette(0),
                dash: Dash::Dashed,
            }],
            markers: vec![Markers {
                label: "shots".into(),
                points: vec![(2.0, 1.0), (3.0, 4.0)],
                color: palette(1),
                filled: false,
            }],
            shade_above: Some((0, (200, 0, 0), "failure".into())),
        }
    }

    #[test]
    fn draws_png_and_svg_with_the_embedded_font() {
        let dir = std::env::temp_dir().join(format!("ricochet-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("t.png");
        let svg = dir.join("t.svg");
        line_chart(&chart(), &png, (400, 300)).unwrap();
        line_chart(&chart(), &svg, (400, 300)).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("Test chart") && text.contains("x (deg)"));
        assert!(matches!(
            line_chart(&chart(), &dir.join("t.pdf"), (10, 10)),
            Err(PlotError::Extension { .. })
        ));
        let mut bad = chart();
        bad.x_range = (1.0, 1.0);
        assert!(matches!(
            line_chart(&bad, &png, (10, 10)),
            Err(PlotError::Data(_))
        ));
        std::fs::remove_dir_all(&dir).ok();
    }
}
