//! The figures, as SVG (plotters, SVG backend only: text is left to the viewer's fonts, so
//! nothing needs a font at build or run time). Functions of the summary and the rows only, so
//! merged shards draw the same figures as one machine.

use plotters::prelude::*;

use super::meta::WindowSize;
use super::row::{Row, RunResult};
use super::summary::{SweepSummary, wilson};
use crate::svg_style::{LINE, face, plot_err as err, result_color};

/// hit_rate.svg: the hit rate (through the window) against each varied parameter, binned,
/// with 95 % Wilson intervals; one panel per parameter. A sweep with nothing varied has no
/// such chart (its one hit rate is in the summary).
pub fn hit_rate_svg(summary: &SweepSummary, title: &str) -> Result<String, String> {
    struct Panel {
        name: String,
        /// (x, rate, lo, hi, runs)
        points: Vec<(f64, f64, f64, f64, u64)>,
    }
    let panels: Vec<Panel> = summary
        .by_parameter
        .iter()
        .map(|p| Panel {
            name: p.name.clone(),
            points: p
                .bins
                .iter()
                .filter_map(|b| {
                    let (lo, hi) = wilson(b.hits, b.runs)?;
                    let x = (b.low + b.high) / 2.0;
                    Some((x, b.hits as f64 / b.runs as f64, lo, hi, b.runs))
                })
                .collect(),
        })
        .collect();
    if panels.is_empty() {
        return Err("hit_rate.svg: nothing was varied, so there is no parameter to chart".into());
    }
    let mut svg = String::new();
    {
        let height = 60 + 320 * panels.len() as u32;
        let root = SVGBackend::with_string(&mut svg, (820, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(title, face(20)).map_err(err)?;
        let areas = root.split_evenly((panels.len(), 1));
        for (area, panel) in areas.iter().zip(&panels) {
            let xs = panel.points.iter().map(|p| p.0);
            let (mut x0, mut x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
            if !x0.is_finite() {
                (x0, x1) = (0.0, 1.0);
            }
            let pad = if x1 > x0 {
                (x1 - x0) * 0.08
            } else {
                x0.abs().max(1.0) * 0.5
            };
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(56)
                .build_cartesian_2d((x0 - pad)..(x1 + pad), 0.0..1.05)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc(panel.name.as_str())
                .y_desc("hit rate (95 % Wilson interval)")
                .draw()
                .map_err(err)?;
            chart
                .draw_series(LineSeries::new(
                    panel.points.iter().map(|p| (p.0, p.1)),
                    LINE.stroke_width(1),
                ))
                .map_err(err)?;
            let cap = (x1 - x0 + 2.0 * pad) * 0.006;
            for &(x, rate, lo, hi, _) in &panel.points {
                let style = LINE.stroke_width(2);
                chart
                    .draw_series([
                        PathElement::new(vec![(x, lo), (x, hi)], style),
                        PathElement::new(vec![(x - cap, lo), (x + cap, lo)], style),
                        PathElement::new(vec![(x - cap, hi), (x + cap, hi)], style),
                    ])
                    .map_err(err)?;
                chart
                    .draw_series([Circle::new((x, rate), 4, LINE.filled())])
                    .map_err(err)?;
            }
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// impacts.svg: where the shots met the wall, seen from the vehicle (right and up from the
/// window centre), with the window's outline. Shots that fell short or missed the wall have no
/// point on it and are counted in the title.
pub fn impacts_svg(
    rows: &[Row],
    window: Option<WindowSize>,
    title: &str,
) -> Result<String, String> {
    let points: Vec<(f64, f64, RunResult)> = rows
        .iter()
        .filter_map(|r| Some((r.impact_right_m?, r.impact_up_m?, r.result)))
        .collect();
    let (w, h) = window.map_or((1.0, 1.0), |w| (w.width_m, w.height_m));
    let reach = points
        .iter()
        .map(|p| p.0.abs().max(p.1.abs()))
        .fold(0.0f64, f64::max);
    let r = (reach * 1.1).max(w.max(h) * 0.75);
    let shots = rows
        .iter()
        .filter(|r| r.result != RunResult::NotFired)
        .count();
    let caption = format!(
        "{title}: {} of {shots} shots met the wall ({} through the window)",
        points.len(),
        points
            .iter()
            .filter(|p| p.2 == RunResult::ThroughWindow)
            .count()
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 760)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, face(18))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(-r..r, -r..r)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("right of the window centre, m (as seen from the vehicle)")
            .y_desc("above the window centre, m")
            .draw()
            .map_err(err)?;
        let (hw, hh) = (w / 2.0, h / 2.0);
        chart
            .draw_series([PathElement::new(
                vec![(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh), (-hw, -hh)],
                BLACK.stroke_width(2),
            )])
            .map_err(err)?
            .label(format!("window {w} m × {h} m"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2)));
        for result in [RunResult::ThroughWindow, RunResult::HitWall] {
            let color = result_color(result);
            chart
                .draw_series(
                    points
                        .iter()
                        .filter(|p| p.2 == result)
                        .map(|p| Circle::new((p.0, p.1), 3, color.mix(0.7).filled())),
                )
                .map_err(err)?
                .label(result.word())
                .legend(move |(x, y)| Circle::new((x + 9, y), 4, color.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}
