//! The page's five figures, each an SVG string drawn with plotters: the timeline, the track
//! (plan and elevation), altitude/speed/tilt against time, and the shots against the window.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::prepare::Bounds;
use crate::svg_style::{face, plot_err as err};

mod series;
mod shots;
mod timeline;
mod track;

pub(super) use series::time_svg;
pub(super) use shots::shots_svg;
#[cfg(test)]
pub(super) use timeline::LANES;
pub(super) use timeline::timeline_svg;
pub(super) use track::{elevation_svg, plan_svg};

/// The plotting area a ChartBuilder with these sizes leaves on `area`.
fn plot_px<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    margin: u32,
    x_label: u32,
    y_label: u32,
) -> (u32, u32) {
    let (w, h) = area.dim_in_pixel();
    (
        w.saturating_sub(2 * margin + y_label),
        h.saturating_sub(2 * margin + x_label),
    )
}

/// A label of `size` px in `color`, anchored at (`h`, `v`).
fn label_style(size: u32, color: RGBColor, h: HPos, v: VPos) -> TextStyle<'static> {
    face(size).color(&color).pos(Pos::new(h, v))
}

/// A chart with metres on both axes.
type MetreChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A chart in metres on `area`, scaled equally across and up: `bounds` widened to the plotting
/// area a margin of `margin` and label areas of `x_label` (below) and `y_label` (left) leave.
/// Returns the bounds it shows.
fn equal_scale_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    bounds: Bounds,
    (margin, x_label, y_label): (u32, u32, u32),
) -> Result<(Bounds, MetreChart<'a, DB>), String> {
    let b = bounds.equal_aspect(plot_px(area, margin, x_label, y_label));
    let chart = ChartBuilder::on(area)
        .margin(margin)
        .x_label_area_size(x_label)
        .y_label_area_size(y_label)
        .build_cartesian_2d(b.x0..b.x1, b.y0..b.y1)
        .map_err(err)?;
    Ok((b, chart))
}
