//! The debrief and the samples made ready for plotting: the site as vectors, the samples in
//! time order and thinned, the marks on the time plots, and a plot's extent.

use plotters::style::RGBColor;

use super::super::model::{Debrief, Sample, Site, SitePoint};
use super::MAX_POINTS;
use super::text::{finite, short};
use crate::svg_style::{EVENT, FAILSAFE, VIOLATION, result_color};
use crate::vocab::EventKind;

/// An event's colour: a failsafe's, or the instructor's.
pub(super) fn event_color(kind: EventKind) -> RGBColor {
    match kind {
        EventKind::Failsafe => FAILSAFE,
        EventKind::Instructor | EventKind::InstructorLive => EVENT,
    }
}

/// The site as plain vectors: the horizontal unit normal `n` (target → launch point, paper
/// x/y), the viewer's right `r` on the wall, and the horizontal distance `dist`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Geom {
    pub(super) target: [f64; 3],
    pub(super) launch: [f64; 3],
    pub(super) n: [f64; 2],
    pub(super) r: [f64; 2],
    pub(super) dist: f64,
    pub(super) width: f64,
    pub(super) height: f64,
}

impl Geom {
    /// None when the site has a value that is not finite. A launch point straight above or
    /// below the target leaves the wall's facing undefined: north is assumed.
    pub(super) fn new(site: &Site) -> Option<Geom> {
        let p = |s: &SitePoint| [s.x_m, s.y_m, s.z_m];
        let (target, launch) = (p(&site.target), p(&site.launch_point));
        if !target.iter().chain(&launch).all(|v| finite(*v)) {
            return None;
        }
        let (dx, dy) = (launch[0] - target[0], launch[1] - target[1]);
        let dist = dx.hypot(dy);
        let n = if dist > 1e-6 {
            [dx / dist, dy / dist]
        } else {
            [1.0, 0.0]
        };
        // Looking along d = -n (paper x north, y west, z up), the right is (d.y, -d.x).
        let r = [-n[1], n[0]];
        let size = |v: f64| if finite(v) && v > 0.0 { v } else { 0.0 };
        Some(Geom {
            target,
            launch,
            n,
            r,
            dist,
            width: size(site.width_m),
            height: size(site.height_m),
        })
    }

    /// Where a shot met the wall, paper frame.
    pub(super) fn impact(&self, right: f64, up: f64) -> [f64; 3] {
        [
            self.target[0] + self.r[0] * right,
            self.target[1] + self.r[1] * right,
            self.target[2] + up,
        ]
    }

    /// Horizontal distance from the launch point towards the wall.
    pub(super) fn along(&self, x: f64, y: f64) -> f64 {
        -((x - self.launch[0]) * self.n[0] + (y - self.launch[1]) * self.n[1])
    }
}

/// (t, value) points.
pub(super) type Series = Vec<(f64, f64)>;

/// A vertical line on the time plots.
pub(super) struct Mark {
    pub(super) t: f64,
    pub(super) label: String,
    pub(super) color: RGBColor,
}

pub(super) struct Prepared {
    pub(super) samples_in: usize,
    /// Samples with a finite time and position, in time order (all of them: the launch
    /// positions are looked up here).
    pub(super) track: Vec<Sample>,
    /// Thinned (t, value) series.
    pub(super) alt: Series,
    pub(super) speed: Series,
    pub(super) tilt: Series,
    pub(super) t0: f64,
    pub(super) t1: f64,
    pub(super) geom: Option<Geom>,
    pub(super) marks: Vec<Mark>,
}

impl Prepared {
    pub(super) fn new(d: &Debrief, samples: &[Sample]) -> Prepared {
        let mut sorted: Vec<Sample> = samples.iter().filter(|s| finite(s.t_s)).copied().collect();
        sorted.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        let track: Vec<Sample> = sorted
            .iter()
            .filter(|s| finite(s.x_m) && finite(s.y_m) && finite(s.z_m))
            .copied()
            .collect();
        let series = |f: fn(&Sample) -> f64| {
            let v: Vec<(f64, f64)> = sorted
                .iter()
                .filter(|s| finite(f(s)))
                .map(|s| (s.t_s, f(s)))
                .collect();
            thin(&v, MAX_POINTS)
        };
        let alt = series(|s| s.z_m);
        let speed = series(|s| s.speed_mps);
        let tilt = series(|s| s.tilt_deg);

        let mut t0 = 0.0f64;
        let mut t1 = if finite(d.session.duration_s) {
            d.session.duration_s
        } else {
            0.0
        };
        let times = sorted
            .iter()
            .map(|s| s.t_s)
            .chain(d.timeline.iter().map(|e| e.t_s))
            .chain(d.events.iter().map(|e| e.t_s))
            .chain(d.violations.iter().map(|v| v.t_s))
            .chain(d.shots.iter().map(|s| s.t_s))
            .filter(|t| finite(*t));
        for t in times {
            t0 = t0.min(t);
            t1 = t1.max(t);
        }
        if t1 - t0 < 1.0 {
            t1 = t0 + 1.0;
        }

        let mut marks = Vec::new();
        for e in d.events.iter().filter(|e| finite(e.t_s)) {
            let color = event_color(e.kind);
            marks.push(Mark {
                t: e.t_s,
                label: short(&e.text, 18),
                color,
            });
        }
        for v in d.violations.iter().filter(|v| finite(v.t_s)) {
            marks.push(Mark {
                t: v.t_s,
                label: short(&v.rule, 18),
                color: VIOLATION,
            });
        }
        for s in d.shots.iter().filter(|s| finite(s.t_s)) {
            marks.push(Mark {
                t: s.t_s,
                label: format!("R{}", s.round),
                color: result_color(s.result),
            });
        }
        marks.sort_by(|a, b| a.t.total_cmp(&b.t));

        Prepared {
            samples_in: samples.len(),
            track,
            alt,
            speed,
            tilt,
            t0,
            t1,
            geom: d.session.site.as_ref().and_then(Geom::new),
            marks,
        }
    }

    /// The sample nearest in time to `t` (the earlier one on a tie).
    pub(super) fn nearest(&self, t: f64) -> Option<&Sample> {
        if !finite(t) || self.track.is_empty() {
            return None;
        }
        let i = self.track.partition_point(|s| s.t_s < t);
        let after = self.track.get(i);
        let before = i.checked_sub(1).and_then(|j| self.track.get(j));
        match (before, after) {
            (Some(b), Some(a)) => Some(if t - b.t_s <= a.t_s - t { b } else { a }),
            (b, a) => b.or(a),
        }
    }

    /// The track thinned for plotting.
    pub(super) fn track_thin(&self) -> Vec<Sample> {
        thin(&self.track, MAX_POINTS)
    }
}

/// At most `max` elements, evenly spaced by index, the first and the last included
/// (deterministic: element `i·(n−1)/(max−1)`, rounded down).
pub(super) fn thin<T: Copy>(v: &[T], max: usize) -> Vec<T> {
    let max = max.max(2);
    let n = v.len();
    if n <= max {
        return v.to_vec();
    }
    (0..max).map(|i| v[i * (n - 1) / (max - 1)]).collect()
}

/// The extent of what a plot shows.
#[derive(Clone, Copy)]
pub(super) struct Bounds {
    pub(super) x0: f64,
    pub(super) x1: f64,
    pub(super) y0: f64,
    pub(super) y1: f64,
}

impl Bounds {
    pub(super) fn new() -> Bounds {
        Bounds {
            x0: f64::INFINITY,
            x1: f64::NEG_INFINITY,
            y0: f64::INFINITY,
            y1: f64::NEG_INFINITY,
        }
    }

    pub(super) fn add(&mut self, x: f64, y: f64) {
        if finite(x) && finite(y) {
            self.x0 = self.x0.min(x);
            self.x1 = self.x1.max(x);
            self.y0 = self.y0.min(y);
            self.y1 = self.y1.max(y);
        }
    }

    /// Padded by `pad` of the span on every side, each axis at least `min_span` wide.
    pub(super) fn finish(self, pad: f64, min_span: f64) -> Bounds {
        fn axis(a: f64, b: f64, pad: f64, min_span: f64) -> (f64, f64) {
            if !(a.is_finite() && b.is_finite()) {
                return (-min_span / 2.0, min_span / 2.0);
            }
            let span = (b - a) * (1.0 + 2.0 * pad);
            let span = if span.is_finite() {
                span.max(min_span)
            } else {
                min_span
            };
            let c = (a + b) / 2.0;
            (c - span / 2.0, c + span / 2.0)
        }
        let (x0, x1) = axis(self.x0, self.x1, pad, min_span);
        let (y0, y1) = axis(self.y0, self.y1, pad, min_span);
        Bounds { x0, x1, y0, y1 }
    }

    /// Widened on one axis so that a metre is as long across as up on a `px` plotting area.
    pub(super) fn equal_aspect(self, px: (u32, u32)) -> Bounds {
        let ((x0, x1), (y0, y1)) =
            crate::svg_style::equal_aspect((self.x0, self.x1), (self.y0, self.y1), px);
        Bounds { x0, x1, y0, y1 }
    }
}
