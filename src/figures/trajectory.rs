//! Figure 8: the 3-D trajectory, as the paper draws it (a projected 3-D view in a box scaled
//! per axis) and, so that nothing hides behind the projection, a plan view and two elevations
//! (equal scales in the plan view). Paper frame: x forward at the start, y left, z up.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::data::FlightData;
use super::panel::extent;
use super::thin::path;
use crate::svg_style::{
    GREY, HIT, LIGHT, LINE, VIOLATION, equal_aspect, face, font, plot_err as err,
};

/// A chart in metres (or the 3-D view's screen units) on both axes.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The viewer's azimuth (from +x towards +y) and elevation, radians: matplotlib's default view
/// (-60°, 30°), the one the paper's Figure 8 is drawn in.
const AZIMUTH: f64 = -60.0 * std::f64::consts::PI / 180.0;
const ELEVATION: f64 = 30.0 * std::f64::consts::PI / 180.0;

/// Least span of a horizontal axis, m: drift of millimetres is not magnified into a swerve.
const MIN_HORIZONTAL_M: f64 = 2.0;

type P3 = [f64; 3];

/// The box the 3-D view and the elevations show: x and y at least `MIN_HORIZONTAL_M` wide.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Box3 {
    pub lo: P3,
    pub hi: P3,
}

impl Box3 {
    fn of(points: &[P3]) -> Box3 {
        let axis = |k: usize, min: f64| extent(points.iter().map(|p| p[k]), min);
        let (x, y, z) = (
            axis(0, MIN_HORIZONTAL_M),
            axis(1, MIN_HORIZONTAL_M),
            axis(2, 1.0),
        );
        Box3 {
            lo: [x.0, y.0, z.0],
            hi: [x.1, y.1, z.1],
        }
    }

    /// `p` in the unit cube centred on the origin (each axis scaled on its own).
    fn unit(&self, p: P3) -> P3 {
        std::array::from_fn(|k| (p[k] - self.lo[k]) / (self.hi[k] - self.lo[k]) - 0.5)
    }
}

/// Where a point of the unit cube lands on the screen (right, up), in the orthographic view from
/// `AZIMUTH`, `ELEVATION`: the screen's right is horizontal, its up tilted back by the elevation.
pub(super) fn project(u: P3) -> (f64, f64) {
    let (sa, ca) = AZIMUTH.sin_cos();
    let (se, ce) = ELEVATION.sin_cos();
    let right = -u[0] * sa + u[1] * ca;
    let up = -u[0] * se * ca - u[1] * se * sa + u[2] * ce;
    (right, up)
}

/// Round tick values in `lo..=hi`, about `n` of them (steps of 1, 2 or 5 × 10^k).
pub(super) fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let raw = (hi - lo) / n.max(1) as f64;
    if !(raw > 0.0 && raw.is_finite()) {
        return vec![lo];
    }
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick's label: as many decimals as its step needs.
fn tick_label(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".into()
    } else {
        s
    }
}

/// What Figure 8 draws: the trajectory and, when the log has it, the setpoint.
struct Tracks {
    flown: Vec<P3>,
    setpoint: Option<Vec<P3>>,
    bounds: Box3,
}

impl Tracks {
    fn of(d: &FlightData) -> Tracks {
        let points = |[x, y, z]: [&[f64]; 3]| -> Vec<P3> {
            (0..x.len()).map(|i| [x[i], y[i], z[i]]).collect()
        };
        let flown = points([d.req("x_m"), d.req("y_m"), d.req("z_m")]);
        let setpoint = d.all(["x_sp_m", "y_sp_m", "z_sp_m"]).map(points);
        let bounds = Box3::of(&flown);
        // Thinned in the unit cube: a step of 1/1000 of a side is well under a pixel.
        let near = |a: &P3, b: &P3| {
            let (ua, ub) = (bounds.unit(*a), bounds.unit(*b));
            (0..3).map(|k| (ua[k] - ub[k]).abs()).fold(0.0, f64::max)
        };
        Tracks {
            flown: path(&flown, 1e-3, near),
            setpoint: setpoint.map(|s| path(&s, 1e-3, near)),
            bounds,
        }
    }
}

/// Figure 8: the 3-D view, the plan view and the two elevations, 2 × 2.
pub(super) fn trajectory(d: &FlightData) -> Result<String, String> {
    let tracks = Tracks::of(d);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 920)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root
            .titled("Fig. 8: 3-D trajectory", face(20))
            .map_err(err)?;
        let areas = root.split_evenly((2, 2));
        view_3d(&areas[0], &tracks)?;
        // (title, axes: horizontal, vertical; equal scales)
        let views = [
            ("Plan view (from above)", (0, 1), true),
            ("Elevation (from the side, −y)", (0, 2), false),
            ("Elevation (from behind, −x)", (1, 2), false),
        ];
        for (area, (title, axes, equal)) in areas[1..].iter().zip(views) {
            view_2d(area, &tracks, title, axes, equal)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

const AXIS_NAMES: [&str; 3] = ["x, m", "y, m", "z (up), m"];

/// A plan view or an elevation: two of the paper's axes, the trajectory, its setpoint, the
/// start and the end.
fn view_2d<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    tracks: &Tracks,
    title: &str,
    (h, v): (usize, usize),
    equal: bool,
) -> Result<(), String> {
    let area = area.titled(title, face(14)).map_err(err)?;
    let b = tracks.bounds;
    let (mut xr, mut yr) = ((b.lo[h], b.hi[h]), (b.lo[v], b.hi[v]));
    let (margin, x_label, y_label) = (10, 40, 56);
    if equal {
        let (w, ht) = area.dim_in_pixel();
        let px = (
            w.saturating_sub(2 * margin + y_label),
            ht.saturating_sub(2 * margin + x_label),
        );
        (xr, yr) = equal_aspect(xr, yr, px);
    }
    let mut chart = ChartBuilder::on(&area)
        .margin(margin)
        .x_label_area_size(x_label)
        .y_label_area_size(y_label)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(AXIS_NAMES[h])
        .y_desc(AXIS_NAMES[v])
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.12))
        .draw()
        .map_err(err)?;
    let on = |p: &P3| (p[h], p[v]);
    draw_tracks(&mut chart, tracks, on)
}

/// The trajectory (and setpoint, start, end) on a chart, each point placed by `on`.
fn draw_tracks<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    tracks: &Tracks,
    on: impl Fn(&P3) -> (f64, f64),
) -> Result<(), String> {
    if let Some(sp) = &tracks.setpoint {
        chart
            .draw_series([DashedPathElement::new(
                sp.iter().map(&on).collect::<Vec<_>>(),
                5,
                3,
                BLACK.stroke_width(1),
            )])
            .map_err(err)?;
    }
    chart
        .draw_series([PathElement::new(
            tracks.flown.iter().map(&on).collect::<Vec<_>>(),
            LINE.stroke_width(2),
        )])
        .map_err(err)?;
    if let (Some(first), Some(last)) = (tracks.flown.first(), tracks.flown.last()) {
        chart
            .draw_series([Circle::new(on(first), 5, HIT.filled())])
            .map_err(err)?;
        let (x, y) = on(last);
        chart
            .draw_series([
                EmptyElement::at((x, y)) + Rectangle::new([(-5, -5), (5, 5)], VIOLATION.filled())
            ])
            .map_err(err)?;
    }
    Ok(())
}

/// The projected 3-D view: the box's edges, ticks along three of them, the trajectory's
/// shadow on the floor, the trajectory, its setpoint, the start and the end, and a legend.
fn view_3d<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    tracks: &Tracks,
) -> Result<(), String> {
    let area = area.titled("3-D view", face(14)).map_err(err)?;
    let b = tracks.bounds;
    let corner =
        |i: usize| -> P3 { std::array::from_fn(|k| if i >> k & 1 == 1 { 0.5 } else { -0.5 }) };
    let corners: Vec<(f64, f64)> = (0..8).map(|i| project(corner(i))).collect();
    let (sx, sy) = (
        extent(corners.iter().map(|c| c.0), 0.0),
        extent(corners.iter().map(|c| c.1), 0.0),
    );
    // Room for the ticks' labels and the axes' names around the box.
    let grow = |(a, z): (f64, f64), by: f64| (a - by * (z - a), z + by * (z - a));
    let (w, h) = area.dim_in_pixel();
    let (sx, sy) = equal_aspect(
        grow(sx, 0.12),
        grow(sy, 0.1),
        (w.saturating_sub(20), h.saturating_sub(20)),
    );
    let mut chart = ChartBuilder::on(&area)
        .margin(10)
        .build_cartesian_2d(sx.0..sx.1, sy.0..sy.1)
        .map_err(err)?;
    let edges =
        (0..8usize).flat_map(|i| (0..3).map(move |k| (i, i | 1 << k)).filter(|(a, c)| a != c));
    chart
        .draw_series(
            edges.map(|(a, c)| {
                PathElement::new(vec![corners[a], corners[c]], LIGHT.stroke_width(1))
            }),
        )
        .map_err(err)?;
    draw_box_ticks(&mut chart, &b)?;
    let screen = |p: &P3| project(b.unit(*p));
    let floor = |p: &P3| project(b.unit([p[0], p[1], b.lo[2]]));
    chart
        .draw_series([PathElement::new(
            tracks.flown.iter().map(floor).collect::<Vec<_>>(),
            GREY.mix(0.5).stroke_width(1),
        )])
        .map_err(err)?;
    draw_tracks(&mut chart, tracks, screen)?;
    let legend: [(&str, ShapeStyle); 4] = [
        ("trajectory", LINE.stroke_width(2)),
        ("setpoint", BLACK.stroke_width(1)),
        ("start (circle), end (square)", HIT.stroke_width(2)),
        ("shadow on the floor", GREY.stroke_width(1)),
    ];
    for (k, (label, style)) in legend.iter().enumerate() {
        if k == 1 && tracks.setpoint.is_none() {
            continue;
        }
        let y = 30 + 16 * k as i32;
        area.draw(&PathElement::new([(8, y), (28, y)], *style))
            .map_err(err)?;
        let text = font(12).pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(*label, (34, y), text)).map_err(err)?;
    }
    Ok(())
}

/// Ticks and names of the box's axes along its edges nearest the viewer on the floor (x and y)
/// and its leftmost vertical edge (z).
fn draw_box_ticks<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, b: &Box3) -> Result<(), String> {
    let (sa, ca) = AZIMUTH.sin_cos();
    // The floor's edges nearest the viewer: along x at the y side facing the viewer, along y
    // at the x side facing it; z up the floor corner furthest left on the screen.
    let near_y = if sa > 0.0 { b.hi[1] } else { b.lo[1] };
    let near_x = if ca > 0.0 { b.hi[0] } else { b.lo[0] };
    let floor_corners = [
        [b.lo[0], b.lo[1]],
        [b.hi[0], b.lo[1]],
        [b.lo[0], b.hi[1]],
        [b.hi[0], b.hi[1]],
    ];
    let left = floor_corners
        .iter()
        .min_by(|p, q| {
            let sp = project(b.unit([p[0], p[1], b.lo[2]])).0;
            let sq = project(b.unit([q[0], q[1], b.lo[2]])).0;
            sp.total_cmp(&sq)
        })
        .copied()
        .unwrap_or([b.lo[0], b.lo[1]]);
    let centre = project([0.0; 3]);
    for (axis, name) in AXIS_NAMES.iter().enumerate() {
        let at = |v: f64| -> P3 {
            match axis {
                0 => [v, near_y, b.lo[2]],
                1 => [near_x, v, b.lo[2]],
                _ => [left[0], left[1], v],
            }
        };
        let values = ticks(b.lo[axis], b.hi[axis], 5);
        let step = values
            .get(1)
            .zip(values.first())
            .map_or(1.0, |(a, z)| a - z);
        let mut labels = Vec::new();
        for v in &values {
            let (x, y) = project(b.unit(at(*v)));
            // Outwards from the box's centre on the screen.
            let (dx, dy) = (x - centre.0, y - centre.1);
            let n = dx.hypot(dy).max(1e-9);
            labels.push(((x + 0.06 * dx / n, y + 0.06 * dy / n), tick_label(*v, step)));
        }
        chart
            .draw_series(labels.into_iter().map(|(p, text)| {
                Text::new(text, p, font(11).pos(Pos::new(HPos::Center, VPos::Center)))
            }))
            .map_err(err)?;
        let mid = (b.lo[axis] + b.hi[axis]) / 2.0;
        let (x, y) = project(b.unit(at(mid)));
        let (dx, dy) = (x - centre.0, y - centre.1);
        let n = dx.hypot(dy).max(1e-9);
        let style = face(13)
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart
            .draw_series([Text::new(
                *name,
                (x + 0.16 * dx / n, y + 0.16 * dy / n),
                style,
            )])
            .map_err(err)?;
    }
    Ok(())
}
