//! A figure as data, a grid of panels each with its lines, shaded bands and legend, and
//! its drawing onto any plotters backend (SVG and PNG alike).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::decimate;

/// Most points a line keeps (see [`decimate::min_max`]): 500 lowest-highest pairs, about
/// one per pixel column of a panel.
pub const MAX_POINTS: usize = 1000;

/// Font family of all text; the PNG backend draws it with the embedded font.
pub const FONT: &str = "sans-serif";

/// One polyline of a panel, in its data units.
pub struct Line {
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub width: u32,
    /// Legend entry; `None` for a line that continues one already labelled.
    pub label: Option<String>,
}

/// One chart: title, axis descriptions (with units), ranges, and what is drawn on it.
pub struct Panel {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    /// Shaded x intervals spanning the whole height, drawn under the lines.
    pub bands: Vec<(f64, f64)>,
    pub band_label: String,
    pub lines: Vec<Line>,
    /// Points marked with a dot over the lines.
    pub markers: Vec<(f64, f64)>,
    pub marker_label: String,
    /// Where this panel shows the legend of its labelled lines, bands and markers, if it
    /// does.
    pub legend: Option<SeriesLabelPosition>,
}

impl Panel {
    /// An empty panel over `x_range` x `y_range`.
    pub fn new(
        title: impl Into<String>,
        x_desc: impl Into<String>,
        y_desc: impl Into<String>,
        x_range: (f64, f64),
        y_range: (f64, f64),
    ) -> Panel {
        Panel {
            title: title.into(),
            x_desc: x_desc.into(),
            y_desc: y_desc.into(),
            x_range,
            y_range,
            bands: Vec::new(),
            band_label: String::new(),
            lines: Vec::new(),
            markers: Vec::new(),
            marker_label: String::new(),
            legend: None,
        }
    }

    /// Adds `points` as one or more lines: thinned to [`MAX_POINTS`], cut where they
    /// leave the y range (or are not finite), the first piece carrying `label`.
    pub fn add(&mut self, points: &[(f64, f64)], color: RGBColor, width: u32, label: Option<&str>) {
        let mut label = label.map(str::to_string);
        for piece in clip(&decimate::min_max(points, MAX_POINTS), self.y_range) {
            self.lines.push(Line {
                points: piece,
                color,
                width,
                label: label.take(),
            });
        }
    }
}

/// The pieces of `points` inside `range` in y, each ended where it crosses the range's
/// boundary (at the crossing, interpolated linearly); non-finite points end a piece.
fn clip(points: &[(f64, f64)], (lo, hi): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite() && (lo..=hi).contains(&p.1);
    let crossing = |a: (f64, f64), b: (f64, f64)| {
        let edge = if a.1.max(b.1) > hi { hi } else { lo };
        let w = (edge - a.1) / (b.1 - a.1);
        (a.0 + w * (b.0 - a.0), edge)
    };
    let mut pieces = Vec::new();
    let mut piece: Vec<(f64, f64)> = Vec::new();
    for (k, &p) in points.iter().enumerate() {
        let prev = k.checked_sub(1).map(|j| points[j]);
        let finite = |q: (f64, f64)| q.0.is_finite() && q.1.is_finite();
        match (inside(&p), prev) {
            (true, Some(q)) if piece.is_empty() && finite(q) => piece.extend([crossing(p, q), p]),
            (true, _) => piece.push(p),
            (false, Some(q)) if !piece.is_empty() => {
                if finite(p) {
                    piece.push(crossing(q, p));
                }
                pieces.push(std::mem::take(&mut piece));
            }
            (false, _) => {}
        }
    }
    if !piece.is_empty() {
        pieces.push(piece);
    }
    pieces.retain(|p| p.len() >= 2);
    pieces
}

/// A figure: a `rows` x `cols` grid of panels (row by row) under a title, `size` pixels.
pub struct Figure {
    /// File stem: the figure is written as `<name>.svg` and `<name>.png`.
    pub name: &'static str,
    pub title: String,
    pub size: (u32, u32),
    pub rows: usize,
    pub cols: usize,
    pub panels: Vec<Panel>,
}

impl Figure {
    /// Draws the figure onto `root` and presents it (writes the file).
    pub fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let body = root.titled(&self.title, (FONT, 24))?;
        for (area, panel) in body
            .split_evenly((self.rows, self.cols))
            .iter()
            .zip(&self.panels)
        {
            draw_panel(area, panel)?;
        }
        root.present()
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x0, x1) = panel.x_range;
    let (y0, y1) = panel.y_range;
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 18))
        .margin(10)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let x_tick = |v: &f64| tick(*v, x1 - x0);
    let y_tick = |v: &f64| tick(*v, y1 - y0);
    chart
        .configure_mesh()
        .x_desc(&panel.x_desc)
        .y_desc(&panel.y_desc)
        .x_label_formatter(&x_tick)
        .y_label_formatter(&y_tick)
        .axis_desc_style((FONT, 16))
        .label_style((FONT, 14))
        .light_line_style(TRANSPARENT)
        .bold_line_style(BLACK.mix(0.15))
        .draw()?;
    let band_color = RGBColor(255, 160, 60).mix(0.25);
    for (k, &(a, b)) in panel.bands.iter().enumerate() {
        let drawn = chart.draw_series(std::iter::once(Rectangle::new(
            [(a, y0), (b, y1)],
            band_color.filled(),
        )))?;
        if k == 0 {
            drawn
                .label(panel.band_label.as_str())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 20, y + 6)], band_color.filled())
                });
        }
    }
    for line in &panel.lines {
        let style = line.color.stroke_width(line.width);
        let drawn = chart.draw_series(LineSeries::new(line.points.iter().copied(), style))?;
        if let Some(label) = &line.label {
            drawn
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
    }
    let marker_color = RGBColor(140, 40, 0);
    for (k, &p) in panel.markers.iter().enumerate() {
        let drawn = chart.draw_series(std::iter::once(Circle::new(p, 4, marker_color.filled())))?;
        if k == 0 {
            drawn
                .label(panel.marker_label.as_str())
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, marker_color.filled()));
        }
    }
    if let Some(position) = panel.legend.clone() {
        chart
            .configure_series_labels()
            .position(position)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font((FONT, 14))
            .draw()?;
    }
    Ok(())
}

/// A tick label of `v` on an axis spanning `span`: two significant digits of the span,
/// and never "-0".
fn tick(v: f64, span: f64) -> String {
    let decimals = (1.0 - span.abs().log10().floor()).clamp(0.0, 12.0) as usize;
    let text = format!("{v:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

#[cfg(test)]
mod tests {
    use super::{clip, tick};

    #[test]
    fn ticks_have_the_digits_of_their_axis() {
        assert_eq!(tick(250.0, 550.0), "250");
        assert_eq!(tick(0.2, 2.2), "0.2");
        assert_eq!(tick(-1e-17, 2.2), "0.0");
        assert_eq!(tick(4.0, 16.0), "4");
    }

    #[test]
    fn lines_are_cut_where_they_leave_the_range() {
        let points = [
            (0.0, 0.0),
            (1.0, 2.0),
            (2.0, 4.0),
            (3.0, f64::INFINITY),
            (4.0, 1.0),
            (5.0, 0.5),
        ];
        let pieces = clip(&points, (0.0, 3.0));
        assert_eq!(
            pieces,
            vec![
                vec![(0.0, 0.0), (1.0, 2.0), (1.5, 3.0)],
                vec![(4.0, 1.0), (5.0, 0.5)]
            ]
        );
    }
}
