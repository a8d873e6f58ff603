//! The page's five figures, each an SVG string drawn with plotters: the timeline, the track
//! (plan and elevation), altitude/speed/tilt against time, and the shots against the window.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::svg_style::face;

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
    area: &DrawingArea<DB, plotters::coord::Shift>,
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
