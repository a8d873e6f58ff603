//! timeline-plot: one lane per kind of entry, a marker per entry with a short label, and bars
//! for the states that last (flight mode, armed, airborne, launcher armed).

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::label_style;
use crate::debrief::html::prepare::{Prepared, event_color};
use crate::debrief::html::text::{finite, fmt_clock, minutes, result_label, short};
use crate::debrief::model::{Debrief, TimelineEntry};
use crate::svg_style::{GREY, LIGHT, LINE, VIOLATION, WALL, face, plot_err as err, result_color};
use crate::vocab::TimelineKind;

pub(in crate::debrief::html) const LANES: [&str; 6] =
    ["mode", "arming", "launcher", "fire", "events", "violations"];
const EVENTS_LANE: usize = 4;
const VIOLATIONS_LANE: usize = 5;

fn lane_of(kind: TimelineKind) -> usize {
    match kind {
        TimelineKind::Mode => 0,
        TimelineKind::Armed
        | TimelineKind::Disarmed
        | TimelineKind::Airborne
        | TimelineKind::Landed
        | TimelineKind::Crash
        | TimelineKind::Restart => 1,
        TimelineKind::LauncherArmed | TimelineKind::LauncherSafe => 2,
        TimelineKind::Fire | TimelineKind::FireRefused => 3,
    }
}

/// The lane's y (mode at the top).
fn lane_y(lane: usize) -> f64 {
    (LANES.len() - 1 - lane) as f64
}

/// A state that lasted: its lane, from and to (s), colour and half height.
struct Bar {
    lane: usize,
    from: f64,
    to: f64,
    color: RGBAColor,
    half: f64,
}

/// An entry on its lane.
struct Marker {
    lane: usize,
    t: f64,
    label: String,
    color: RGBColor,
}

/// The state bars of `entries` (in time order); a state still on at the end lasts to `t1`.
fn state_bars(entries: &[&TimelineEntry], t1: f64) -> Vec<Bar> {
    let bar = |lane, from, to, color, half| Bar {
        lane,
        from,
        to,
        color,
        half,
    };
    let mut bars = Vec::new();
    let mut mode_from: Option<f64> = None;
    let mut modes = 0usize;
    let mut armed_from: Option<f64> = None;
    let mut airborne_from: Option<f64> = None;
    let mut launcher_from: Option<f64> = None;
    let arm_color = LINE.mix(0.25);
    let air_color = LINE.mix(0.6);
    let launcher_color = WALL.mix(0.35);
    let mode_colors = [LINE.mix(0.18), GREY.mix(0.25)];
    for e in entries {
        let t = e.t_s;
        match e.kind {
            TimelineKind::Mode => {
                if let Some(f) = mode_from.replace(t) {
                    bars.push(bar(0, f, t, mode_colors[modes % 2], 0.2));
                    modes += 1;
                }
            }
            TimelineKind::Armed => {
                armed_from.get_or_insert(t);
            }
            TimelineKind::Airborne => {
                airborne_from.get_or_insert(t);
            }
            TimelineKind::Landed => {
                if let Some(f) = airborne_from.take() {
                    bars.push(bar(1, f, t, air_color, 0.1));
                }
            }
            TimelineKind::Disarmed | TimelineKind::Crash => {
                if let Some(f) = airborne_from.take() {
                    bars.push(bar(1, f, t, air_color, 0.1));
                }
                if let Some(f) = armed_from.take() {
                    bars.push(bar(1, f, t, arm_color, 0.22));
                }
            }
            TimelineKind::LauncherArmed => {
                launcher_from.get_or_insert(t);
            }
            TimelineKind::LauncherSafe => {
                if let Some(f) = launcher_from.take() {
                    bars.push(bar(2, f, t, launcher_color, 0.2));
                }
            }
            TimelineKind::Fire | TimelineKind::FireRefused | TimelineKind::Restart => {}
        }
    }
    if let Some(f) = mode_from {
        bars.push(bar(0, f, t1, mode_colors[modes % 2], 0.2));
    }
    if let Some(f) = airborne_from {
        bars.push(bar(1, f, t1, air_color, 0.1));
    }
    if let Some(f) = armed_from {
        bars.push(bar(1, f, t1, arm_color, 0.22));
    }
    if let Some(f) = launcher_from {
        bars.push(bar(2, f, t1, launcher_color, 0.2));
    }
    // Wide bars first, so the airborne bar is drawn over the armed one.
    bars.sort_by(|a, b| b.half.total_cmp(&a.half));
    bars
}

/// A marker for each timeline entry, event, rule broken and shot, by lane then time.
fn markers(d: &Debrief, entries: &[&TimelineEntry]) -> Vec<Marker> {
    let mut markers: Vec<Marker> = entries
        .iter()
        .map(|e| {
            let label = match e.kind {
                TimelineKind::Mode => short(&e.text, 14),
                TimelineKind::Fire => "fire".into(),
                TimelineKind::FireRefused => "refused".into(),
                TimelineKind::LauncherArmed => "armed".into(),
                TimelineKind::LauncherSafe => "safe".into(),
                TimelineKind::Crash => "CRASH".into(),
                k @ (TimelineKind::Restart
                | TimelineKind::Armed
                | TimelineKind::Disarmed
                | TimelineKind::Airborne
                | TimelineKind::Landed) => k.word().into(),
            };
            let color = match e.kind {
                TimelineKind::Crash | TimelineKind::FireRefused => VIOLATION,
                _ => BLACK,
            };
            Marker {
                lane: lane_of(e.kind),
                t: e.t_s,
                label,
                color,
            }
        })
        .collect();
    for e in d.events.iter().filter(|e| finite(e.t_s)) {
        markers.push(Marker {
            lane: EVENTS_LANE,
            t: e.t_s,
            label: short(&e.text, 16),
            color: event_color(e.kind),
        });
    }
    for v in d.violations.iter().filter(|v| finite(v.t_s)) {
        markers.push(Marker {
            lane: VIOLATIONS_LANE,
            t: v.t_s,
            label: short(&v.rule, 16),
            color: VIOLATION,
        });
    }
    for s in d.shots.iter().filter(|s| finite(s.t_s)) {
        markers.push(Marker {
            lane: lane_of(TimelineKind::Fire),
            t: s.t_s,
            label: format!("R{} {}", s.round, result_label(s.result)),
            color: result_color(s.result),
        });
    }
    markers.sort_by(|a, b| a.lane.cmp(&b.lane).then(a.t.total_cmp(&b.t)));
    markers
}

/// timeline-plot: a marker per entry, lane per kind, with short labels; state bars.
pub(in crate::debrief::html) fn timeline_svg(
    d: &Debrief,
    data: &Prepared,
) -> Result<String, String> {
    let (t0, t1) = (data.t0, data.t1);
    let mut entries: Vec<&TimelineEntry> = d.timeline.iter().filter(|e| finite(e.t_s)).collect();
    entries.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    let bars = state_bars(&entries, t1);
    let markers = markers(d, &entries);

    let mut svg = String::new();
    {
        let height = 90 + 56 * LANES.len() as u32;
        let root = SVGBackend::with_string(&mut svg, (1120, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled("Timeline", face(18)).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .margin(10)
            .margin_right(28)
            .x_label_area_size(36)
            .y_label_area_size(84)
            .build_cartesian_2d(minutes(t0)..minutes(t1), -0.6..(LANES.len() as f64 - 0.4))
            .map_err(err)?;
        let lane_label = |y: &f64| {
            let i = y.round();
            if (y - i).abs() < 1e-6 && (0.0..LANES.len() as f64).contains(&i) {
                LANES[LANES.len() - 1 - i as usize].to_owned()
            } else {
                String::new()
            }
        };
        let clock = |m: &f64| fmt_clock(*m * 60.0);
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(LANES.len() + 1)
            .y_label_formatter(&lane_label)
            .x_label_formatter(&clock)
            .x_desc("time since start (mm:ss)")
            .draw()
            .map_err(err)?;
        chart
            .draw_series((0..LANES.len() - 1).map(|i| {
                let y = i as f64 + 0.5;
                PathElement::new(
                    vec![(minutes(t0), y), (minutes(t1), y)],
                    LIGHT.stroke_width(1),
                )
            }))
            .map_err(err)?;
        chart
            .draw_series(bars.iter().map(|b| {
                let y = lane_y(b.lane);
                Rectangle::new(
                    [(minutes(b.from), y - b.half), (minutes(b.to), y + b.half)],
                    b.color.filled(),
                )
            }))
            .map_err(err)?;
        // Labels alternate above and below their lane so neighbours overlap less.
        let mut per_lane = [0usize; LANES.len()];
        let mut elements = Vec::with_capacity(markers.len());
        for m in &markers {
            let k = per_lane[m.lane];
            per_lane[m.lane] += 1;
            let dy = if k % 2 == 0 { -8 } else { 8 };
            let v = if k % 2 == 0 { VPos::Bottom } else { VPos::Top };
            elements.push(
                EmptyElement::at((minutes(m.t), lane_y(m.lane)))
                    + TriangleMarker::new((0, 0), 5, m.color.filled())
                    + Text::new(
                        m.label.clone(),
                        (3, dy),
                        label_style(11, m.color, HPos::Left, v),
                    ),
            );
        }
        chart.draw_series(elements).map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}
