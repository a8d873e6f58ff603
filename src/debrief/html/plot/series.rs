//! time-plots: altitude, speed and tilt against time.

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::label_style;
use crate::debrief::html::prepare::{Bounds, Prepared, Series};
use crate::debrief::html::text::{fmt_clock, minutes};
use crate::svg_style::{GREY, LINE, WINDOW, face, plot_err as err};

/// time-plots: altitude, speed and tilt in three panels on one time axis, with a vertical line
/// at every event, rule broken and shot (labelled on the top panel).
pub(in crate::debrief::html) fn time_svg(data: &Prepared) -> Result<String, String> {
    let (t0, t1) = (minutes(data.t0), minutes(data.t1));
    let window_z = data.geom.map(|g| g.target[2]);
    // (axis, series, its least span)
    let panels: [(&str, &Series, f64); 3] = [
        ("altitude, m", &data.alt, 5.0),
        ("speed, m/s", &data.speed, 1.0),
        ("tilt, °", &data.tilt, 5.0),
    ];
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1120, 800)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root
            .titled("Altitude, speed and tilt", face(18))
            .map_err(err)?;
        let areas = root.split_evenly((3, 1));
        let clock = |m: &f64| fmt_clock(*m * 60.0);
        for (i, (area, (name, series, min_span))) in areas.iter().zip(panels).enumerate() {
            let last = i == panels.len() - 1;
            let mut b = Bounds::new();
            b.add(t0, 0.0);
            for &(t, v) in series {
                b.add(minutes(t), v);
            }
            if i == 0
                && let Some(z) = window_z
            {
                b.add(t0, z);
            }
            let b = b.finish(0.06, min_span);
            let mut chart = ChartBuilder::on(area)
                .margin(8)
                .margin_right(28)
                .x_label_area_size(if last { 40 } else { 24 })
                .y_label_area_size(64)
                .build_cartesian_2d(t0..t1, b.y0..b.y1)
                .map_err(err)?;
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(name).x_label_formatter(&clock);
            if last {
                mesh.x_desc("time since start (mm:ss)");
            }
            mesh.draw().map_err(err)?;
            chart
                .draw_series(data.marks.iter().map(|m| {
                    PathElement::new(
                        vec![(minutes(m.t), b.y0), (minutes(m.t), b.y1)],
                        m.color.stroke_width(1),
                    )
                }))
                .map_err(err)?;
            if i == 0 {
                if let Some(z) = window_z {
                    chart
                        .draw_series([DashedPathElement::new(
                            vec![(t0, z), (t1, z)],
                            6,
                            4,
                            WINDOW.stroke_width(1),
                        )])
                        .map_err(err)?;
                }
                chart
                    .draw_series(data.marks.iter().enumerate().map(|(k, m)| {
                        EmptyElement::at((minutes(m.t), b.y1))
                            + Text::new(
                                m.label.clone(),
                                (3, 2 + 12 * (k % 4) as i32),
                                label_style(11, m.color, HPos::Left, VPos::Top),
                            )
                    }))
                    .map_err(err)?;
            }
            chart
                .draw_series(LineSeries::new(
                    series.iter().map(|&(t, v)| (minutes(t), v)),
                    LINE.stroke_width(1),
                ))
                .map_err(err)?;
            if series.is_empty() {
                chart
                    .draw_series([EmptyElement::at(((t0 + t1) / 2.0, (b.y0 + b.y1) / 2.0))
                        + Text::new(
                            "no samples",
                            (0, 0),
                            label_style(14, GREY, HPos::Center, VPos::Center),
                        )])
                    .map_err(err)?;
            }
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}
