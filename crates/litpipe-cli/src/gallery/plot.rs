//! Line plots (plotters, bitmap backend) for the gallery: intensity profiles and the curves of
//! the equation's factors. The labels use DejaVu Sans, shipped in `assets/` (a subset).

use super::draw::{Canvas, Rgb};
use plotters::prelude::*;
use std::ops::Range;

const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans-subset.ttf");
const FAMILY: &str = "sans-serif";

/// One curve.
pub struct Series {
    pub label: String,
    pub color: Rgb,
    pub points: Vec<(f32, f32)>,
}

/// One chart: its axes, vertical marker lines (at `markers` x values), and its curves.
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_range: Range<f32>,
    pub y_range: Range<f32>,
    pub markers: Vec<f32>,
    pub series: Vec<Series>,
}

fn register_font() -> Result<(), String> {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *ONCE
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err("the plot font could not be loaded".into())
    }
}

fn color(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// Draws `charts` one above the other into a `width x height` image.
pub fn charts(width: u32, height: u32, charts: &[Chart]) -> Result<Canvas, String> {
    register_font()?;
    let mut rgb = vec![255u8; (3 * width * height) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let areas = root.split_evenly((charts.len().max(1), 1));
        for (chart, area) in charts.iter().zip(&areas) {
            draw_chart(area, chart, height as f32 / charts.len().max(1) as f32)
                .map_err(|e| format!("plot \"{}\": {e}", chart.title))?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(Canvas { width, height, rgb })
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn draw_chart<'a>(
    area: &Area<'a>,
    chart: &Chart,
    area_height: f32,
) -> Result<(), Box<dyn std::error::Error + 'a>> {
    let text = (area_height / 11.0).clamp(10.0, 15.0) as u32;
    let mut c = ChartBuilder::on(area)
        .caption(&chart.title, (FAMILY, text + 1))
        .margin(6)
        .x_label_area_size(2 * text + 6)
        .y_label_area_size(3 * text + 10)
        .build_cartesian_2d(chart.x_range.clone(), chart.y_range.clone())?;
    c.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .label_style((FAMILY, text))
        .axis_desc_style((FAMILY, text))
        .light_line_style(RGBColor(236, 236, 236))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_labels(6)
        .y_labels(5)
        .x_label_formatter(&|v| super::describe::num(*v))
        .y_label_formatter(&|v| super::describe::num(*v))
        .draw()?;
    let (y0, y1) = (chart.y_range.start, chart.y_range.end);
    for &m in &chart.markers {
        c.draw_series(std::iter::once(PathElement::new(
            vec![(m, y0), (m, y1)],
            RGBColor(170, 190, 230),
        )))?;
    }
    for s in &chart.series {
        let style = color(s.color).stroke_width(2);
        c.draw_series(LineSeries::new(s.points.iter().copied(), style))?
            .label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
    }
    if chart.series.iter().any(|s| !s.label.is_empty()) {
        c.configure_series_labels()
            .label_font((FAMILY, text))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    Ok(())
}

/// The gallery's colours for up to six curves (colour-blind safe, after Okabe and Ito).
pub const PALETTE: [Rgb; 6] = [
    [0, 114, 178],
    [213, 94, 0],
    [0, 158, 115],
    [204, 121, 167],
    [230, 159, 0],
    [86, 180, 233],
];

/// The y range of `values` with a margin, for a chart.
pub fn padded_range(values: impl IntoIterator<Item = f32>) -> Range<f32> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.08).max(1e-3);
    lo - pad..hi + pad
}
