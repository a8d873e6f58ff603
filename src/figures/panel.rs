//! A figure of panels stacked on one time axis (Figures 6 and 7, the overview): each panel its
//! lines, thinned, with gaps where a value is undefined, and a legend at its right.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::thin::{COLUMNS, envelope, segments};
use crate::svg_style::{GREY, face, font, plot_err as err};

/// Width of the legend beside each panel, px.
const LEGEND_PX: u32 = 170;

/// One series: (t, value) points, NaN where undefined.
pub(super) struct Line {
    pub label: String,
    pub color: RGBColor,
    pub dashed: bool,
    pub points: Vec<(f64, f64)>,
}

impl Line {
    pub fn solid(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Line {
            label: label.into(),
            color,
            dashed: false,
            points,
        }
    }

    pub fn dashed(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Line {
            dashed: true,
            ..Line::solid(label, color, points)
        }
    }
}

/// A panel: its title, its y axis, its lines.
pub(super) struct Panel {
    pub title: String,
    pub y_desc: String,
    pub lines: Vec<Line>,
    /// The least span of the y axis, so a constant series (roll in still air) still has one.
    pub min_span: f64,
    /// Shown in the middle of a panel that has no line (a log without the columns).
    pub empty_note: Option<String>,
    /// A line on an axis of its own at the right (the overview's mass): its axis, its line,
    /// its least span.
    pub secondary: Option<(String, Line, f64)>,
}

impl Panel {
    pub fn new(title: impl Into<String>, y_desc: impl Into<String>, min_span: f64) -> Self {
        Panel {
            title: title.into(),
            y_desc: y_desc.into(),
            lines: Vec::new(),
            min_span,
            empty_note: None,
            secondary: None,
        }
    }

    pub fn with(mut self, line: Line) -> Self {
        self.lines.push(line);
        self
    }
}

/// The extent of the finite `values`, padded by 5 % and at least `min_span` wide (centred);
/// (-min_span/2, min_span/2) when none is finite.
pub(super) fn extent(values: impl IntoIterator<Item = f64>, min_span: f64) -> (f64, f64) {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-min_span / 2.0, min_span / 2.0);
    }
    let pad = (hi - lo) * 0.05;
    let (lo, hi) = (lo - pad, hi + pad);
    if hi - lo >= min_span {
        (lo, hi)
    } else {
        let mid = (lo + hi) / 2.0;
        (mid - min_span / 2.0, mid + min_span / 2.0)
    }
}

/// A line's finite runs, each thinned to the figure's columns.
fn thinned(line: &Line, span: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    segments(line.points.iter().copied())
        .into_iter()
        .map(|run| envelope(&run, span, COLUMNS))
        .collect()
}

/// Draws a `Line` with a chart's `draw_series` or `draw_secondary_series` (a macro: the two
/// take different element types for a dashed and a solid line).
macro_rules! draw_line {
    ($chart:ident . $method:ident, $line:expr, $span:expr) => {{
        let line: &Line = $line;
        let style = line.color.stroke_width(1);
        let runs = thinned(line, $span).into_iter();
        if line.dashed {
            $chart
                .$method(runs.map(|r| DashedPathElement::new(r, 5, 3, style)))
                .map(|_| ())
        } else {
            $chart
                .$method(runs.map(|r| PathElement::new(r, style)))
                .map(|_| ())
        }
        .map_err(err)
    }};
}

/// The SVG of a figure titled `title`, `size` px, with `panels` stacked over `t0..t1`
/// (seconds; the axis is named on the lowest panel only).
pub(super) fn time_figure(
    title: &str,
    size: (u32, u32),
    (t0, t1): (f64, f64),
    panels: &[Panel],
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(title, face(20)).map_err(err)?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (i, (area, panel)) in areas.iter().zip(panels).enumerate() {
            let last = i + 1 == panels.len();
            draw_panel(area, panel, (t0, t1), last)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    (t0, t1): (f64, f64),
    last: bool,
) -> Result<(), String> {
    let area = area.titled(&panel.title, face(14)).map_err(err)?;
    let (w, _) = area.dim_in_pixel();
    let (plot, legend) = area.split_horizontally(w.saturating_sub(LEGEND_PX));
    let values = panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1));
    let (y0, y1) = extent(values, panel.min_span);
    let mut builder = ChartBuilder::on(&plot);
    builder
        .margin(6)
        .margin_right(10)
        .x_label_area_size(if last { 38 } else { 22 })
        .y_label_area_size(62);
    if panel.secondary.is_some() {
        builder.right_y_label_area_size(62);
    }
    let mut chart = builder.build_cartesian_2d(t0..t1, y0..y1).map_err(err)?;
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(panel.y_desc.as_str())
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.12));
    if last {
        mesh.x_desc("time t, s");
    }
    mesh.draw().map_err(err)?;
    for line in &panel.lines {
        draw_line!(chart.draw_series, line, (t0, t1))?;
    }
    if let Some(note) = panel.empty_note.as_ref().filter(|_| panel.lines.is_empty()) {
        let style = face(13)
            .color(&GREY)
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart
            .draw_series([Text::new(
                note.clone(),
                ((t0 + t1) / 2.0, (y0 + y1) / 2.0),
                style,
            )])
            .map_err(err)?;
    }
    let mut legend_lines: Vec<&Line> = panel.lines.iter().collect();
    if let Some((desc, line, min_span)) = &panel.secondary {
        let (s0, s1) = extent(line.points.iter().map(|p| p.1), *min_span);
        let mut dual = chart.set_secondary_coord(t0..t1, s0..s1);
        dual.configure_secondary_axes()
            .y_desc(desc.as_str())
            .draw()
            .map_err(err)?;
        draw_line!(dual.draw_secondary_series, line, (t0, t1))?;
        legend_lines.push(line);
    }
    draw_legend(&legend, &legend_lines)
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    lines: &[&Line],
) -> Result<(), String> {
    for (k, line) in lines.iter().enumerate() {
        let y = 14 + 18 * k as i32;
        let style = line.color.stroke_width(2);
        let mark = [(4, y), (26, y)];
        if line.dashed {
            area.draw(&DashedPathElement::new(mark, 5, 3, style))
        } else {
            area.draw(&PathElement::new(mark, style))
        }
        .map_err(err)?;
        let text = font(12).pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(line.label.clone(), (32, y), text))
            .map_err(err)?;
    }
    Ok(())
}
