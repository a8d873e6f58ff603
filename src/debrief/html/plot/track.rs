//! The track: track-plan (east against north, equal scales) and track-elevation (height
//! along the line from the launch point to the target), with the site, the vehicle at each
//! launch and each impact.

use plotters::prelude::*;

use super::equal_scale_chart;
use crate::debrief::html::prepare::{Bounds, Prepared};
use crate::debrief::html::text::finite;
use crate::debrief::model::{Debrief, Sample};
use crate::svg_style::{GREY, LINE, SHORT, WINDOW, face, plot_err as err, result_color};
use crate::vocab::ShotResult;

/// Labelled launch positions and impacts, in the paper frame.
struct ShotPoints {
    /// (sample at launch, result)
    launches: Vec<(Sample, ShotResult)>,
    /// (impact, result)
    impacts: Vec<([f64; 3], ShotResult)>,
}

fn shot_points(d: &Debrief, data: &Prepared) -> ShotPoints {
    let launches = d
        .shots
        .iter()
        .filter_map(|s| Some((*data.nearest(s.t_s)?, s.result)))
        .collect();
    let impacts = match data.geom {
        Some(g) => d
            .shots
            .iter()
            .filter_map(|s| {
                let (r, u) = (s.impact_right_m?, s.impact_up_m?);
                (finite(r) && finite(u)).then(|| (g.impact(r, u), s.result))
            })
            .collect(),
        None => Vec::new(),
    };
    ShotPoints { launches, impacts }
}

/// track-plan: east against north, equal scales; the wall and window, the launch point, the
/// track, the vehicle at each launch and each impact.
pub(in crate::debrief::html) fn plan_svg(d: &Debrief, data: &Prepared) -> Result<String, String> {
    let track = data.track_thin();
    let shots = shot_points(d, data);
    // (east, north) of a paper-frame point.
    let en = |x: f64, y: f64| (-y, x);
    let mut b = Bounds::new();
    b.add(0.0, 0.0);
    for s in &track {
        let (e, n) = en(s.x_m, s.y_m);
        b.add(e, n);
    }
    let wall = data.geom.map(|g| {
        let half = (3.0 * g.width).max(8.0);
        let p = |k: f64| en(g.target[0] + g.r[0] * k, g.target[1] + g.r[1] * k);
        ((p(-half), p(half)), (p(-g.width / 2.0), p(g.width / 2.0)))
    });
    if let (Some(g), Some((ends, _))) = (data.geom, wall) {
        b.add(ends.0.0, ends.0.1);
        b.add(ends.1.0, ends.1.1);
        let (e, n) = en(g.launch[0], g.launch[1]);
        b.add(e, n);
    }
    for (p, _) in &shots.impacts {
        let (e, n) = en(p[0], p[1]);
        b.add(e, n);
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (560, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled("Track, plan view", face(18)).map_err(err)?;
        let (_, mut chart) = equal_scale_chart(&root, b.finish(0.08, 10.0), (10, 40, 56))?;
        chart
            .configure_mesh()
            .x_desc("east of home, m")
            .y_desc("north of home, m")
            .draw()
            .map_err(err)?;
        if let Some((ends, window)) = wall {
            chart
                .draw_series([PathElement::new(vec![ends.0, ends.1], GREY.stroke_width(4))])
                .map_err(err)?;
            chart
                .draw_series([PathElement::new(
                    vec![window.0, window.1],
                    WINDOW.stroke_width(7),
                )])
                .map_err(err)?;
        }
        chart
            .draw_series(LineSeries::new(
                track.iter().map(|s| en(s.x_m, s.y_m)),
                LINE.stroke_width(1),
            ))
            .map_err(err)?;
        chart
            .draw_series([Circle::new((0.0, 0.0), 4, BLACK.stroke_width(1))])
            .map_err(err)?;
        if let Some(g) = data.geom {
            chart
                .draw_series([TriangleMarker::new(
                    en(g.launch[0], g.launch[1]),
                    7,
                    BLACK.filled(),
                )])
                .map_err(err)?;
        }
        chart
            .draw_series(
                shots.launches.iter().map(|(s, r)| {
                    Circle::new(en(s.x_m, s.y_m), 5, result_color(*r).stroke_width(2))
                }),
            )
            .map_err(err)?;
        chart
            .draw_series(
                shots
                    .impacts
                    .iter()
                    .map(|(p, r)| Cross::new(en(p[0], p[1]), 6, result_color(*r).stroke_width(3))),
            )
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// track-elevation: height against the horizontal distance from the launch point towards the
/// wall, measured along the line from the launch point to the target (the wall is then a
/// vertical line at that line's length, the window a bar on it and every impact on it; a
/// sideways drift shows in the plan view instead). Without a site there is no such line and
/// the elevation is north against up. Scales are not equal: flights are long and low.
pub(in crate::debrief::html) fn elevation_svg(
    d: &Debrief,
    data: &Prepared,
) -> Result<String, String> {
    let track = data.track_thin();
    let shots = shot_points(d, data);
    let g = data.geom;
    let h = |x: f64, y: f64| g.map_or(x, |g| g.along(x, y));
    let mut b = Bounds::new();
    b.add(0.0, 0.0);
    for s in &track {
        b.add(h(s.x_m, s.y_m), s.z_m);
    }
    if let Some(g) = g {
        b.add(0.0, g.launch[2]);
        b.add(g.dist, g.target[2] + g.height / 2.0 + 2.0);
    }
    for (p, _) in &shots.impacts {
        b.add(h(p[0], p[1]), p[2]);
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (560, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled("Track, elevation", face(18)).map_err(err)?;
        let b = b.finish(0.08, 10.0);
        let mut chart = ChartBuilder::on(&root)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(b.x0..b.x1, b.y0..b.y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(if g.is_some() {
                "towards the wall from the launch point, m"
            } else {
                "north of home, m"
            })
            .y_desc("up from home, m")
            .draw()
            .map_err(err)?;
        chart
            .draw_series([PathElement::new(
                vec![(b.x0, 0.0), (b.x1, 0.0)],
                SHORT.mix(0.6).stroke_width(2),
            )])
            .map_err(err)?;
        if let Some(g) = g {
            chart
                .draw_series([PathElement::new(
                    vec![(g.dist, b.y0.min(0.0)), (g.dist, b.y1)],
                    GREY.stroke_width(4),
                )])
                .map_err(err)?;
            chart
                .draw_series([PathElement::new(
                    vec![
                        (g.dist, g.target[2] - g.height / 2.0),
                        (g.dist, g.target[2] + g.height / 2.0),
                    ],
                    WINDOW.stroke_width(7),
                )])
                .map_err(err)?;
            chart
                .draw_series([TriangleMarker::new((0.0, g.launch[2]), 7, BLACK.filled())])
                .map_err(err)?;
        }
        chart
            .draw_series(LineSeries::new(
                track.iter().map(|s| (h(s.x_m, s.y_m), s.z_m)),
                LINE.stroke_width(1),
            ))
            .map_err(err)?;
        chart
            .draw_series(shots.launches.iter().map(|(s, r)| {
                Circle::new(
                    (h(s.x_m, s.y_m), s.z_m),
                    5,
                    result_color(*r).stroke_width(2),
                )
            }))
            .map_err(err)?;
        chart
            .draw_series(shots.impacts.iter().map(|(p, r)| {
                Cross::new((h(p[0], p[1]), p[2]), 6, result_color(*r).stroke_width(3))
            }))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}
