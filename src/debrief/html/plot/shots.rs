//! shots: each shot against the window, as seen from the launch point.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::{equal_scale_chart, label_style};
use crate::debrief::html::MAX_SHOT_PANELS;
use crate::debrief::html::prepare::{Bounds, Prepared};
use crate::debrief::html::text::{finite, fmt_time, num, opt_num};
use crate::debrief::model::Debrief;
use crate::svg_style::{GREY, LIGHT, face, font, plot_err as err, result_color};

/// shots: one panel per shot, the wall as seen from the launch point (right, up from the
/// window centre, equal scales): the window, the impact and the miss.
pub(in crate::debrief::html) fn shots_svg(d: &Debrief, data: &Prepared) -> Result<String, String> {
    let shots = &d.shots[..d.shots.len().min(MAX_SHOT_PANELS)];
    let window = data.geom.map(|g| (g.width, g.height));
    let cols = shots.len().clamp(1, 3);
    let rows = shots.len().div_ceil(cols).max(1);
    let mut svg = String::new();
    {
        let width = (373 * cols as u32).max(560);
        let root =
            SVGBackend::with_string(&mut svg, (width, 40 + 360 * rows as u32)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root
            .titled(
                "Each shot against the window, as seen from the launch point",
                face(18),
            )
            .map_err(err)?;
        let areas = root.split_evenly((rows, cols));
        let metres = |v: &f64| num(*v, 2);
        for (area, s) in areas.iter().zip(shots) {
            let color = result_color(s.result);
            let area = area
                .titled(
                    &format!("Round {} at {}: {}", s.round, fmt_time(s.t_s), s.result),
                    label_style(15, color, HPos::Center, VPos::Top),
                )
                .map_err(err)?;
            let area = area
                .titled(
                    &format!(
                        "miss {}, {} m/s, tilt {}° at launch",
                        opt_num(s.miss_m, 2, " m"),
                        num(s.speed_mps, 2),
                        num(s.tilt_deg, 1)
                    ),
                    font(13),
                )
                .map_err(err)?;
            let impact = match (s.impact_right_m, s.impact_up_m) {
                (Some(r), Some(u)) if finite(r) && finite(u) => Some((r, u)),
                _ => None,
            };
            let mut b = Bounds::new();
            let (w, h) = window.unwrap_or((1.0, 1.0));
            b.add(-w / 2.0, -h / 2.0);
            b.add(w / 2.0, h / 2.0);
            if let Some((r, u)) = impact {
                let reach = r.abs().max(u.abs());
                b.add(-reach, -reach);
                b.add(reach, reach);
            }
            let (b, mut chart) = equal_scale_chart(&area, b.finish(0.15, 1.0), (8, 34, 48))?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_label_formatter(&metres)
                .y_label_formatter(&metres)
                .x_desc("right, m")
                .y_desc("up, m")
                .draw()
                .map_err(err)?;
            if let Some((w, h)) = window {
                let (hw, hh) = (w / 2.0, h / 2.0);
                chart
                    .draw_series([
                        Rectangle::new([(b.x0, b.y0), (b.x1, b.y1)], LIGHT.filled()),
                        Rectangle::new([(-hw, -hh), (hw, hh)], WHITE.filled()),
                        Rectangle::new([(-hw, -hh), (hw, hh)], BLACK.stroke_width(2)),
                    ])
                    .map_err(err)?;
            }
            chart
                .draw_series([Cross::new((0.0, 0.0), 4, BLACK.stroke_width(1))])
                .map_err(err)?;
            match impact {
                Some((r, u)) => {
                    chart
                        .draw_series([
                            PathElement::new(vec![(0.0, 0.0), (r, u)], GREY.stroke_width(1))
                                .into_dyn(),
                            Cross::new((r, u), 8, color.stroke_width(3)).into_dyn(),
                        ])
                        .map_err(err)?;
                }
                None => {
                    chart
                        .draw_series([EmptyElement::at((0.0, (b.y0 + b.y1) / 2.0))
                            + Text::new(
                                "did not reach the wall",
                                (0, -30),
                                label_style(14, color, HPos::Center, VPos::Center),
                            )])
                        .map_err(err)?;
                }
            }
            if window.is_none() {
                chart
                    .draw_series([EmptyElement::at(((b.x0 + b.x1) / 2.0, b.y0))
                        + Text::new(
                            "no site: window unknown",
                            (0, -12),
                            label_style(12, GREY, HPos::Center, VPos::Bottom),
                        )])
                    .map_err(err)?;
            }
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}
