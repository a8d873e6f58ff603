//! debrief.html: one self-contained page (no network), plots inline as SVG.
//!
//! The page is a pure function of the debrief and the samples: no clock, no randomness, no
//! hash-ordered maps, so the same input gives the same bytes. Nothing on it loads anything:
//! the CSS is in a `<style>`, the plots are inline SVG drawn with plotters (SVG backend only,
//! text left to the viewer's fonts), and there is no script. Every text that comes from the
//! data (names, texts, rules, a foreign log's strings) is HTML-escaped; plotters escapes what
//! it writes into the SVG itself.
//!
//! In order, with the ids a test (or `tools/check-debrief-page`) looks for:
//! 1. `header`: task, start, duration, vehicle, and the score (`score`) with its deductions
//!    (`deductions`);
//! 2. the timeline: a plot with one lane per kind (`timeline-plot`) and a table merging the
//!    timeline, the events, the rules broken and the shots, by time (`timeline`);
//! 3. the track (`track`): plan view (`track-plan`) and elevation (`track-elevation`);
//! 4. altitude, speed and tilt against time (`time-plots`);
//! 5. each shot against the window (`shots`);
//! 6. the parameters changed from their defaults (`params`), the events (`events`), the rules
//!    broken (`violations`) and the sources (`sources`).
//!
//! Samples that are not finite (or absurdly large, |v| ≥ 1e9) are skipped, series are
//! thinned to at most [`MAX_POINTS`] points (every k-th sample, and the last), and missing
//! pieces (no samples, no site, no task, no shots) give a sentence or an empty plot, never an
//! error.

use std::fmt::Write as _;

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::model::{
    Debrief, EventEntry, Sample, Score, Shot, Site, SitePoint, TimelineEntry, Violation,
    event_kind, timeline_kind,
};

/// The most points a plotted series keeps (the page stays small however long the flight).
pub const MAX_POINTS: usize = 2000;
/// Shots drawn one panel each; any beyond are in the table only.
const MAX_SHOT_PANELS: usize = 24;
/// Values this large (or not finite) are treated as missing.
const ABSURD: f64 = 1e9;

const HIT: RGBColor = RGBColor(0x1b, 0x9e, 0x77);
const WALL: RGBColor = RGBColor(0xd9, 0x5f, 0x02);
const LINE: RGBColor = RGBColor(0x33, 0x55, 0x99);
const EVENT: RGBColor = RGBColor(0x75, 0x70, 0xb3);
const FAILSAFE: RGBColor = RGBColor(0xe7, 0x29, 0x8a);
const VIOLATION: RGBColor = RGBColor(0xd6, 0x27, 0x28);
const SHORT: RGBColor = RGBColor(0x8c, 0x56, 0x4b);
const GREY: RGBColor = RGBColor(0x88, 0x88, 0x88);
const LIGHT: RGBColor = RGBColor(0xdd, 0xdd, 0xdd);
const WINDOW: RGBColor = RGBColor(0x1f, 0x77, 0xb4);

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("plot: {e:?}")
}

/// `write!` to a String cannot fail.
macro_rules! w {
    ($dst:expr, $($arg:tt)*) => {{
        let _ = write!($dst, $($arg)*);
    }};
}

/// The page for `debrief` with plots of `samples`.
pub fn render(debrief: &Debrief, samples: &[Sample]) -> Result<String, String> {
    let data = Prepared::new(debrief, samples);
    let mut page = String::with_capacity(256 * 1024);
    head(&mut page, debrief);
    header(&mut page, debrief);

    page.push_str("<section id=\"timeline-section\">\n<h2>Timeline</h2>\n");
    page.push_str("<figure id=\"timeline-plot\">\n");
    page.push_str(&timeline_svg(debrief, &data)?);
    page.push_str(
        "<figcaption>One lane per kind; bars: flight mode (alternating shades), armed (light) \
         and airborne (dark), launcher armed. Shots are coloured by result.</figcaption>\n\
         </figure>\n",
    );
    timeline_table(&mut page, debrief);
    page.push_str("</section>\n");

    page.push_str("<section id=\"track\">\n<h2>Track</h2>\n<div class=\"pair\">\n");
    page.push_str("<figure id=\"track-plan\">\n");
    page.push_str(&plan_svg(debrief, &data)?);
    page.push_str(
        "<figcaption>Plan view, east against north from home, equal scales.</figcaption>\n\
         </figure>\n<figure id=\"track-elevation\">\n",
    );
    page.push_str(&elevation_svg(debrief, &data)?);
    let elevation_caption = if data.geom.is_some() {
        "Elevation along the line from the launch point to the target (cross-track distance \
         is in the plan view)."
    } else {
        "Elevation, north against up (no site: no launch line to project on)."
    };
    w!(
        page,
        "<figcaption>{elevation_caption}</figcaption>\n</figure>\n</div>\n"
    );
    legend(
        &mut page,
        &[
            (GREY, "━", "wall"),
            (WINDOW, "▬", "window"),
            (LINE, "─", "track"),
            (BLACK, "○", "home"),
            (BLACK, "▲", "launch point"),
            (GREY, "◯", "vehicle at launch"),
            (GREY, "✕", "impact"),
            (SHORT, "─", "ground (elevation)"),
        ],
    );
    results_legend(&mut page);
    if data.track.is_empty() {
        page.push_str("<p class=\"note\">No flight samples: no track to draw.</p>\n");
    } else if data.track.len() < data.samples_in {
        w!(
            page,
            "<p class=\"note\">{} of {} samples had no usable position and were skipped.</p>\n",
            data.samples_in - data.track.len(),
            data.samples_in
        );
    }
    page.push_str("</section>\n");

    page.push_str("<section id=\"time-plots\">\n<h2>Altitude, speed and tilt</h2>\n<figure>\n");
    page.push_str(&time_svg(&data)?);
    page.push_str(
        "<figcaption>Altitude is above home. Vertical lines mark the events, rules broken and \
         shots (labelled on the altitude panel).</figcaption>\n</figure>\n",
    );
    legend(
        &mut page,
        &[
            (LINE, "─", "altitude, speed, tilt"),
            (WINDOW, "┄", "window centre altitude"),
            (EVENT, "│", "instructor event"),
            (FAILSAFE, "│", "failsafe"),
            (VIOLATION, "│", "rule broken"),
        ],
    );
    results_legend(&mut page);
    page.push_str("</section>\n");

    page.push_str("<section id=\"shots\">\n<h2>Shots</h2>\n");
    shots_section(&mut page, debrief, &data)?;
    page.push_str("</section>\n");

    tail_sections(&mut page, debrief);
    page.push_str("</body>\n</html>\n");
    Ok(page)
}

// ---------------------------------------------------------------------------------------------
// Text helpers

/// HTML-escape `&<>"'`.
fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// `x` with at most `dp` decimals, trailing zeros dropped; "n/a" when not finite.
fn num(x: f64, dp: usize) -> String {
    if !x.is_finite() {
        return "n/a".into();
    }
    let mut s = format!("{x:.dp$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" { "0".into() } else { s }
}

fn opt_num(x: Option<f64>, dp: usize, unit: &str) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{}{unit}", num(v, dp)),
        _ => "—".into(),
    }
}

/// Seconds as mm:ss.s (minutes not wrapped into hours).
fn fmt_time(t: f64) -> String {
    if !t.is_finite() || t.abs() >= ABSURD {
        return "--:--.-".into();
    }
    let tenths = (t.abs() * 10.0).round() as u64;
    let sign = if t < 0.0 && tenths > 0 { "-" } else { "" };
    let (m, rest) = (tenths / 600, tenths % 600);
    format!("{sign}{m:02}:{:02}.{}", rest / 10, rest % 10)
}

/// Seconds to minutes: the time axes are in minutes, so that plotters' 1-2-5 ticks fall on
/// 30 s, 1 min, 2 min, 5 min, … rather than on 50 s.
fn minutes(t: f64) -> f64 {
    t / 60.0
}

/// A time axis label: mm:ss, with the tenth only when there is one.
fn fmt_clock(t: f64) -> String {
    let s = fmt_time(t);
    s.strip_suffix(".0").map(str::to_owned).unwrap_or(s)
}

/// At most `n` characters, with an ellipsis when cut.
fn short(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_owned()
    } else {
        let mut out: String = s.chars().take(n.saturating_sub(1)).collect();
        out.push('…');
        out
    }
}

fn result_color(result: &str) -> RGBColor {
    match result {
        "through_window" => HIT,
        "hit_wall" => WALL,
        "short" => SHORT,
        "missed" => VIOLATION,
        _ => GREY,
    }
}

fn result_word(result: &str) -> &str {
    match result {
        "through_window" => "window",
        "hit_wall" => "wall",
        other => other,
    }
}

fn finite(v: f64) -> bool {
    v.is_finite() && v.abs() < ABSURD
}

// ---------------------------------------------------------------------------------------------
// Data preparation

/// The site as plain vectors: the horizontal unit normal `n` (target → launch point, paper
/// x/y), the viewer's right `r` on the wall, and the horizontal distance `dist`.
#[derive(Clone, Copy, Debug)]
struct Geom {
    target: [f64; 3],
    launch: [f64; 3],
    n: [f64; 2],
    r: [f64; 2],
    dist: f64,
    width: f64,
    height: f64,
}

impl Geom {
    /// None when the site has a value that is not finite. A launch point straight above or
    /// below the target leaves the wall's facing undefined: north is assumed.
    fn new(site: &Site) -> Option<Geom> {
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
    fn impact(&self, right: f64, up: f64) -> [f64; 3] {
        [
            self.target[0] + self.r[0] * right,
            self.target[1] + self.r[1] * right,
            self.target[2] + up,
        ]
    }

    /// Horizontal distance from the launch point towards the wall.
    fn along(&self, x: f64, y: f64) -> f64 {
        -((x - self.launch[0]) * self.n[0] + (y - self.launch[1]) * self.n[1])
    }
}

/// (t, value) points.
type Series = Vec<(f64, f64)>;

/// A vertical line on the time plots.
struct Mark {
    t: f64,
    label: String,
    color: RGBColor,
}

struct Prepared {
    samples_in: usize,
    /// Samples with a finite time and position, in time order (all of them: the launch
    /// positions are looked up here).
    track: Vec<Sample>,
    /// Thinned (t, value) series.
    alt: Series,
    speed: Series,
    tilt: Series,
    t0: f64,
    t1: f64,
    geom: Option<Geom>,
    marks: Vec<Mark>,
}

impl Prepared {
    fn new(d: &Debrief, samples: &[Sample]) -> Prepared {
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
            let color = if e.kind == event_kind::FAILSAFE {
                FAILSAFE
            } else {
                EVENT
            };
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
                color: result_color(&s.result),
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
    fn nearest(&self, t: f64) -> Option<&Sample> {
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
    fn track_thin(&self) -> Vec<Sample> {
        thin(&self.track, MAX_POINTS)
    }
}

/// At most `max` elements, evenly spaced by index, the first and the last included
/// (deterministic: element `i·(n−1)/(max−1)`, rounded down).
fn thin<T: Copy>(v: &[T], max: usize) -> Vec<T> {
    let max = max.max(2);
    let n = v.len();
    if n <= max {
        return v.to_vec();
    }
    (0..max).map(|i| v[i * (n - 1) / (max - 1)]).collect()
}

/// The extent of what a plot shows.
#[derive(Clone, Copy)]
struct Bounds {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Bounds {
    fn new() -> Bounds {
        Bounds {
            x0: f64::INFINITY,
            x1: f64::NEG_INFINITY,
            y0: f64::INFINITY,
            y1: f64::NEG_INFINITY,
        }
    }

    fn add(&mut self, x: f64, y: f64) {
        if finite(x) && finite(y) {
            self.x0 = self.x0.min(x);
            self.x1 = self.x1.max(x);
            self.y0 = self.y0.min(y);
            self.y1 = self.y1.max(y);
        }
    }

    /// Padded by `pad` of the span on every side, each axis at least `min_span` wide.
    fn finish(self, pad: f64, min_span: f64) -> Bounds {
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
    fn equal_aspect(self, px: (u32, u32)) -> Bounds {
        let (pw, ph) = (f64::from(px.0.max(1)), f64::from(px.1.max(1)));
        let scale = ((self.x1 - self.x0) / pw).max((self.y1 - self.y0) / ph);
        let (cx, cy) = ((self.x0 + self.x1) / 2.0, (self.y0 + self.y1) / 2.0);
        Bounds {
            x0: cx - scale * pw / 2.0,
            x1: cx + scale * pw / 2.0,
            y0: cy - scale * ph / 2.0,
            y1: cy + scale * ph / 2.0,
        }
    }
}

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

fn font(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().color(&BLACK)
}

fn label_style(size: u32, color: RGBColor, h: HPos, v: VPos) -> TextStyle<'static> {
    ("sans-serif", size)
        .into_font()
        .color(&color)
        .pos(Pos::new(h, v))
}

// ---------------------------------------------------------------------------------------------
// HTML sections

fn hex(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// A key under a figure: (colour, glyph, what). The plots carry no legend of their own, so
/// nothing in them is hidden behind one.
fn legend(page: &mut String, items: &[(RGBColor, &str, &str)]) {
    page.push_str("<p class=\"legend\">");
    for (color, glyph, what) in items {
        w!(
            page,
            "<span class=\"key\"><span class=\"glyph\" style=\"color:{}\">{glyph}</span> {}\
             </span>",
            hex(*color),
            esc(what)
        );
    }
    page.push_str("</p>\n");
}

/// The colours of the shot results, as every plot uses them.
fn results_legend(page: &mut String) {
    page.push_str("<p class=\"legend\">Shots by result: ");
    for r in ["through_window", "hit_wall", "short", "missed"] {
        w!(
            page,
            "<span class=\"key\"><span class=\"glyph\" style=\"color:{}\">●</span> {r}</span>",
            hex(result_color(r))
        );
    }
    page.push_str("</p>\n");
}

const CSS: &str = "\
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;margin:0 auto;\
max-width:1180px;padding:16px 24px 48px;color:#222;background:#fff;line-height:1.4}\
h1{margin:0 0 4px;font-size:1.8em}h2{margin:32px 0 8px;border-bottom:2px solid #ddd;\
padding-bottom:4px}h3{margin:16px 0 6px}\
header{border-bottom:3px solid #335599;padding-bottom:12px}\
dl.facts{display:grid;grid-template-columns:max-content 1fr;gap:2px 16px;margin:8px 0}\
dl.facts dt{font-weight:600;color:#555}dl.facts dd{margin:0}\
.score{font-size:3em;font-weight:700;margin:8px 0;color:#335599}\
.score.unscored{font-size:1.6em;color:#777}\
table{border-collapse:collapse;margin:8px 0;font-size:.92em}\
th,td{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top}\
th{background:#f0f2f6}td.n{text-align:right;font-variant-numeric:tabular-nums}\
tr.violation td{background:#fdecec}tr.shot td{background:#eef7f1}\
tr.event td{background:#f3f1fa}tr.failsafe td{background:#fcebf4}\
figure{margin:8px 0}figcaption{color:#555;font-size:.9em}\
svg{max-width:100%;height:auto;display:block}\
.pair{display:flex;flex-wrap:wrap;gap:12px}.pair figure{flex:1 1 540px}\
.note{color:#666;font-style:italic}\
.legend{font-size:.9em;margin:4px 0}.key{margin-right:16px;white-space:nowrap}\
.glyph{font-weight:700}\
.result-through_window{color:#1b9e77;font-weight:600}.result-hit_wall{color:#d95f02;\
font-weight:600}.result-short,.result-missed{color:#d62728;font-weight:600}\
";

fn head(page: &mut String, d: &Debrief) {
    let title = d
        .session
        .task
        .as_ref()
        .map_or("Recorded session", |t| t.name.as_str());
    w!(
        page,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>Debrief: {} ({})</title>\n<style>\n{CSS}\n</style>\n</head>\n<body>\n",
        esc(title),
        esc(&d.session.start_utc)
    );
}

fn header(page: &mut String, d: &Debrief) {
    let s = &d.session;
    let name = s
        .task
        .as_ref()
        .map_or("Recorded session", |t| t.name.as_str());
    page.push_str("<header id=\"header\">\n");
    w!(page, "<h1 id=\"task-name\">{}</h1>\n", esc(name));
    if let Some(t) = &s.task
        && !t.description.is_empty()
    {
        w!(
            page,
            "<p class=\"description\">{}</p>\n",
            esc(&t.description)
        );
    }
    page.push_str("<dl class=\"facts\">\n");
    w!(
        page,
        "<dt>Started</dt><dd id=\"start\">{}</dd>\n",
        esc(&s.start_utc)
    );
    w!(
        page,
        "<dt>Duration</dt><dd id=\"duration\">{} ({} s)</dd>\n",
        fmt_time(s.duration_s),
        num(s.duration_s, 1)
    );
    w!(
        page,
        "<dt>Vehicle</dt><dd id=\"vehicle\">{} (autopilot {}, system id {})</dd>\n",
        esc(&s.vehicle.software),
        esc(&s.vehicle.autopilot),
        s.vehicle.sysid
    );
    if let Some(t) = &s.task {
        w!(
            page,
            "<dt>Training file</dt><dd>{}</dd>\n<dt>Time limit</dt><dd>{} ({} s)</dd>\n",
            esc(&t.file),
            fmt_time(t.time_limit_s),
            num(t.time_limit_s, 1)
        );
    }
    w!(page, "<dt>Record ended</dt><dd>{}</dd>\n", esc(&s.end));
    match &s.site {
        Some(site) => w!(
            page,
            "<dt>Window</dt><dd>{} m × {} m, centre {} m N, {} m E, {} m up; launch point \
             {} m N, {} m E, {} m up</dd>\n",
            num(site.width_m, 2),
            num(site.height_m, 2),
            num(site.target.x_m, 1),
            num(-site.target.y_m, 1),
            num(site.target.z_m, 1),
            num(site.launch_point.x_m, 1),
            num(-site.launch_point.y_m, 1),
            num(site.launch_point.z_m, 1)
        ),
        None => page.push_str("<dt>Window</dt><dd>no site recorded</dd>\n"),
    }
    page.push_str("</dl>\n<h2 id=\"score-heading\">Score</h2>\n");
    match &d.score {
        Some(score) => score_block(page, score),
        None => page.push_str(
            "<p id=\"score\" class=\"score unscored\">not scored (no training task)</p>\n",
        ),
    }
    if let Some(t) = &s.task
        && !t.rules.is_empty()
    {
        page.push_str(
            "<h3>Rules</h3>\n<table id=\"rules\">\n<tr><th>rule</th><th>penalty</th>\
             <th>what it asks</th></tr>\n",
        );
        for r in &t.rules {
            w!(
                page,
                "<tr><td>{}</td><td class=\"n\">{}</td><td>{}</td></tr>\n",
                esc(&r.rule),
                num(r.penalty, 2),
                esc(&r.text)
            );
        }
        page.push_str("</table>\n");
    }
    page.push_str("</header>\n");
}

fn score_block(page: &mut String, score: &Score) {
    w!(
        page,
        "<p id=\"score\" class=\"score\">{} / {}</p>\n",
        num(score.points, 1),
        num(score.max, 1)
    );
    if score.deductions.is_empty() {
        page.push_str("<p id=\"deductions\">No deductions.</p>\n");
        return;
    }
    page.push_str(
        "<table id=\"deductions\">\n<tr><th>rule</th><th>count</th><th>points each</th>\
         <th>points</th><th>reason</th></tr>\n",
    );
    for x in &score.deductions {
        w!(
            page,
            "<tr><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>\
             <td class=\"n\">{}</td><td>{}</td></tr>\n",
            esc(&x.rule),
            x.count,
            num(x.penalty_each, 2),
            num(x.points, 2),
            esc(&x.reason)
        );
    }
    let total: f64 = score.deductions.iter().map(|x| x.points).sum();
    w!(
        page,
        "<tr><th colspan=\"3\">total</th><td class=\"n\">{}</td><td></td></tr>\n</table>\n",
        num(total, 2)
    );
}

fn set_text(set: &std::collections::BTreeMap<String, f64>) -> String {
    set.iter()
        .map(|(k, v)| format!("{} = {}", esc(k), num(*v, 4)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// One row of the merged timeline table.
struct Row {
    t: f64,
    class: &'static str,
    kind: String,
    text: String,
}

fn timeline_table(page: &mut String, d: &Debrief) {
    let mut rows: Vec<Row> = Vec::new();
    rows.extend(d.timeline.iter().map(|e: &TimelineEntry| Row {
        t: e.t_s,
        class: "timeline",
        kind: esc(&e.kind),
        text: esc(&e.text),
    }));
    rows.extend(d.events.iter().map(|e: &EventEntry| {
        let mut text = esc(&e.text);
        if !e.set.is_empty() {
            w!(text, " ({})", set_text(&e.set));
        }
        Row {
            t: e.t_s,
            class: if e.kind == event_kind::FAILSAFE {
                "failsafe"
            } else {
                "event"
            },
            kind: format!("event: {}", esc(&e.kind)),
            text,
        }
    }));
    rows.extend(d.violations.iter().map(|v: &Violation| Row {
        t: v.t_s,
        class: "violation",
        kind: format!("rule broken: {}", esc(&v.rule)),
        text: format!("{} (−{} points)", esc(&v.text), num(v.penalty, 2)),
    }));
    rows.extend(d.shots.iter().map(|s: &Shot| Row {
        t: s.t_s,
        class: "shot",
        kind: format!("shot: round {}", s.round),
        text: format!(
            "<span class=\"result-{0}\">{0}</span>, miss {1}",
            esc(&s.result),
            opt_num(s.miss_m, 2, " m")
        ),
    }));
    // Stable: equal times keep the order timeline, events, rules broken, shots.
    rows.sort_by(|a, b| a.t.total_cmp(&b.t));
    if rows.is_empty() {
        page.push_str("<p id=\"timeline\" class=\"note\">Nothing happened on the timeline.</p>\n");
        return;
    }
    page.push_str("<table id=\"timeline\">\n<tr><th>time</th><th>kind</th><th>what</th></tr>\n");
    for r in &rows {
        w!(
            page,
            "<tr class=\"{}\"><td class=\"n\">{}</td><td>{}</td><td>{}</td></tr>\n",
            r.class,
            fmt_time(r.t),
            r.kind,
            r.text
        );
    }
    page.push_str("</table>\n");
}

fn shots_section(page: &mut String, d: &Debrief, data: &Prepared) -> Result<(), String> {
    if d.shots.is_empty() {
        page.push_str("<p class=\"note\">No rocket was fired in this session.</p>\n");
        return Ok(());
    }
    page.push_str("<figure>\n");
    page.push_str(&shots_svg(d, data)?);
    let more = d.shots.len().saturating_sub(MAX_SHOT_PANELS);
    if more > 0 {
        w!(
            page,
            "<figcaption>The first {MAX_SHOT_PANELS} shots; {more} more are in the table.\
             </figcaption>\n"
        );
    } else {
        page.push_str(
            "<figcaption>The wall as seen from the launch point: the window (white), the \
             impact (cross) and its miss distance from the window centre.</figcaption>\n",
        );
    }
    page.push_str("</figure>\n");
    page.push_str(
        "<table id=\"shot-table\">\n<tr><th>round</th><th>time</th><th>result</th>\
         <th>miss</th><th>right</th><th>up</th><th>speed at launch</th>\
         <th>tilt at launch</th><th>from launch point</th></tr>\n",
    );
    for s in &d.shots {
        w!(
            page,
            "<tr class=\"shot\"><td class=\"n\">{}</td><td class=\"n\">{}</td>\
             <td class=\"result-{r}\">{r}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>\
             <td class=\"n\">{}</td><td class=\"n\">{} m/s</td><td class=\"n\">{}°</td>\
             <td class=\"n\">{}</td></tr>\n",
            s.round,
            fmt_time(s.t_s),
            opt_num(s.miss_m, 2, " m"),
            opt_num(s.impact_right_m, 2, " m"),
            opt_num(s.impact_up_m, 2, " m"),
            num(s.speed_mps, 2),
            num(s.tilt_deg, 1),
            opt_num(s.from_launch_point_m, 2, " m"),
            r = esc(&s.result),
        );
    }
    page.push_str("</table>\n");
    Ok(())
}

fn tail_sections(page: &mut String, d: &Debrief) {
    let s = &d.session;
    page.push_str("<section id=\"params\">\n<h2>Parameters changed from defaults</h2>\n");
    if s.params_changed.is_empty() {
        page.push_str("<p class=\"note\">Every parameter had its default value.</p>\n");
    } else {
        page.push_str(
            "<table id=\"params-table\">\n<tr><th>parameter</th><th>value</th>\
             <th>default</th></tr>\n",
        );
        for p in &s.params_changed {
            w!(
                page,
                "<tr><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td></tr>\n",
                esc(&p.name),
                num(p.value, 6),
                num(p.default, 6)
            );
        }
        page.push_str("</table>\n");
    }
    page.push_str("</section>\n<section id=\"events\">\n<h2>Events</h2>\n");
    if d.events.is_empty() {
        page.push_str("<p class=\"note\">No instructor event or failsafe.</p>\n");
    } else {
        page.push_str(
            "<table id=\"events-table\">\n<tr><th>time</th><th>kind</th><th>what</th>\
             <th>parameters set</th></tr>\n",
        );
        let mut events: Vec<&EventEntry> = d.events.iter().collect();
        events.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        for e in events {
            let class = if e.kind == event_kind::FAILSAFE {
                "failsafe"
            } else {
                "event"
            };
            w!(
                page,
                "<tr class=\"{class}\"><td class=\"n\">{}</td><td>{}</td><td>{}</td>\
                 <td>{}</td></tr>\n",
                fmt_time(e.t_s),
                esc(&e.kind),
                esc(&e.text),
                set_text(&e.set)
            );
        }
        page.push_str("</table>\n");
    }
    page.push_str("</section>\n<section id=\"violations\">\n<h2>Rules broken</h2>\n");
    if d.violations.is_empty() {
        page.push_str("<p class=\"note\">No rule was broken.</p>\n");
    } else {
        page.push_str(
            "<table id=\"violations-table\">\n<tr><th>time</th><th>rule</th><th>what</th>\
             <th>penalty</th></tr>\n",
        );
        let mut vs: Vec<&Violation> = d.violations.iter().collect();
        vs.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        for v in vs {
            w!(
                page,
                "<tr class=\"violation\"><td class=\"n\">{}</td><td>{}</td><td>{}</td>\
                 <td class=\"n\">{}</td></tr>\n",
                fmt_time(v.t_s),
                esc(&v.rule),
                esc(&v.text),
                num(v.penalty, 2)
            );
        }
        page.push_str("</table>\n");
    }
    page.push_str("</section>\n<section id=\"sources\">\n<h2>Sources</h2>\n");
    if s.sources.is_empty() {
        page.push_str("<p class=\"note\">No source recorded.</p>\n");
    } else {
        page.push_str("<ul>\n");
        for src in &s.sources {
            w!(page, "<li>{}</li>\n", esc(src));
        }
        page.push_str("</ul>\n");
    }
    w!(
        page,
        "<p class=\"note\">Schema {}.</p>\n</section>\n",
        esc(&d.schema)
    );
}

// ---------------------------------------------------------------------------------------------
// Plots

const LANES: [&str; 6] = ["mode", "arming", "launcher", "fire", "events", "violations"];

fn lane_of(kind: &str) -> usize {
    match kind {
        timeline_kind::MODE => 0,
        timeline_kind::ARMED
        | timeline_kind::DISARMED
        | timeline_kind::AIRBORNE
        | timeline_kind::LANDED
        | timeline_kind::CRASH => 1,
        timeline_kind::LAUNCHER_ARMED | timeline_kind::LAUNCHER_SAFE => 2,
        timeline_kind::FIRE | timeline_kind::FIRE_REFUSED => 3,
        _ => 4,
    }
}

/// The lane's y (mode at the top).
fn lane_y(lane: usize) -> f64 {
    (LANES.len() - 1 - lane) as f64
}

/// timeline-plot: a marker per entry, lane per kind, with short labels; state bars.
fn timeline_svg(d: &Debrief, data: &Prepared) -> Result<String, String> {
    struct Marker {
        lane: usize,
        t: f64,
        label: String,
        color: RGBColor,
    }
    let (t0, t1) = (data.t0, data.t1);
    let mut entries: Vec<&TimelineEntry> = d.timeline.iter().filter(|e| finite(e.t_s)).collect();
    entries.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));

    // State bars: (lane, from, to, colour, half height).
    let mut bars: Vec<(usize, f64, f64, RGBAColor, f64)> = Vec::new();
    let mut mode_from: Option<f64> = None;
    let mut modes = 0usize;
    let mut armed_from: Option<f64> = None;
    let mut airborne_from: Option<f64> = None;
    let mut launcher_from: Option<f64> = None;
    let arm_color = LINE.mix(0.25);
    let air_color = LINE.mix(0.6);
    let launcher_color = WALL.mix(0.35);
    let mode_colors = [LINE.mix(0.18), GREY.mix(0.25)];
    for e in &entries {
        let t = e.t_s;
        match e.kind.as_str() {
            timeline_kind::MODE => {
                if let Some(f) = mode_from.replace(t) {
                    bars.push((0, f, t, mode_colors[modes % 2], 0.2));
                    modes += 1;
                }
            }
            timeline_kind::ARMED => {
                armed_from.get_or_insert(t);
            }
            timeline_kind::AIRBORNE => {
                airborne_from.get_or_insert(t);
            }
            timeline_kind::LANDED => {
                if let Some(f) = airborne_from.take() {
                    bars.push((1, f, t, air_color, 0.1));
                }
            }
            timeline_kind::DISARMED | timeline_kind::CRASH => {
                if let Some(f) = airborne_from.take() {
                    bars.push((1, f, t, air_color, 0.1));
                }
                if let Some(f) = armed_from.take() {
                    bars.push((1, f, t, arm_color, 0.22));
                }
            }
            timeline_kind::LAUNCHER_ARMED => {
                launcher_from.get_or_insert(t);
            }
            timeline_kind::LAUNCHER_SAFE => {
                if let Some(f) = launcher_from.take() {
                    bars.push((2, f, t, launcher_color, 0.2));
                }
            }
            _ => {}
        }
    }
    if let Some(f) = mode_from {
        bars.push((0, f, t1, mode_colors[modes % 2], 0.2));
    }
    if let Some(f) = airborne_from {
        bars.push((1, f, t1, air_color, 0.1));
    }
    if let Some(f) = armed_from {
        bars.push((1, f, t1, arm_color, 0.22));
    }
    if let Some(f) = launcher_from {
        bars.push((2, f, t1, launcher_color, 0.2));
    }
    // Wide bars first, so the airborne bar is drawn over the armed one.
    bars.sort_by(|a, b| b.4.total_cmp(&a.4));

    let mut markers: Vec<Marker> = entries
        .iter()
        .map(|e| {
            let lane = lane_of(&e.kind);
            let label = match e.kind.as_str() {
                timeline_kind::MODE => short(&e.text, 14),
                timeline_kind::FIRE => "fire".into(),
                timeline_kind::FIRE_REFUSED => "refused".into(),
                timeline_kind::LAUNCHER_ARMED => "armed".into(),
                timeline_kind::LAUNCHER_SAFE => "safe".into(),
                timeline_kind::CRASH => "CRASH".into(),
                k if lane == 1 => k.to_owned(),
                _ => short(&e.text, 14),
            };
            let color = match e.kind.as_str() {
                timeline_kind::CRASH | timeline_kind::FIRE_REFUSED => VIOLATION,
                _ => BLACK,
            };
            Marker {
                lane,
                t: e.t_s,
                label,
                color,
            }
        })
        .collect();
    for e in d.events.iter().filter(|e| finite(e.t_s)) {
        markers.push(Marker {
            lane: 4,
            t: e.t_s,
            label: short(&e.text, 16),
            color: if e.kind == event_kind::FAILSAFE {
                FAILSAFE
            } else {
                EVENT
            },
        });
    }
    for v in d.violations.iter().filter(|v| finite(v.t_s)) {
        markers.push(Marker {
            lane: 5,
            t: v.t_s,
            label: short(&v.rule, 16),
            color: VIOLATION,
        });
    }
    for s in d.shots.iter().filter(|s| finite(s.t_s)) {
        markers.push(Marker {
            lane: 3,
            t: s.t_s,
            label: format!("R{} {}", s.round, result_word(&s.result)),
            color: result_color(&s.result),
        });
    }
    markers.sort_by(|a, b| a.lane.cmp(&b.lane).then(a.t.total_cmp(&b.t)));

    let mut svg = String::new();
    {
        let height = 90 + 56 * LANES.len() as u32;
        let root = SVGBackend::with_string(&mut svg, (1120, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled("Timeline", ("sans-serif", 18)).map_err(err)?;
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
            .draw_series(bars.iter().map(|&(lane, a, b, color, half)| {
                let y = lane_y(lane);
                Rectangle::new(
                    [(minutes(a), y - half), (minutes(b), y + half)],
                    color.filled(),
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

/// Labelled launch positions and impacts, in the paper frame.
struct ShotPoints {
    /// (sample at launch, result)
    launches: Vec<(Sample, String)>,
    /// (impact, result)
    impacts: Vec<([f64; 3], String)>,
}

fn shot_points(d: &Debrief, data: &Prepared) -> ShotPoints {
    let launches = d
        .shots
        .iter()
        .filter_map(|s| Some((*data.nearest(s.t_s)?, s.result.clone())))
        .collect();
    let impacts = match data.geom {
        Some(g) => d
            .shots
            .iter()
            .filter_map(|s| {
                let (r, u) = (s.impact_right_m?, s.impact_up_m?);
                (finite(r) && finite(u)).then(|| (g.impact(r, u), s.result.clone()))
            })
            .collect(),
        None => Vec::new(),
    };
    ShotPoints { launches, impacts }
}

/// track-plan: east against north, equal scales; the wall and window, the launch point, the
/// track, the vehicle at each launch and each impact.
fn plan_svg(d: &Debrief, data: &Prepared) -> Result<String, String> {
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
        let root = root
            .titled("Track, plan view", ("sans-serif", 18))
            .map_err(err)?;
        let (margin, xl, yl) = (10, 40, 56);
        let b = b
            .finish(0.08, 10.0)
            .equal_aspect(plot_px(&root, margin, xl, yl));
        let mut chart = ChartBuilder::on(&root)
            .margin(margin)
            .x_label_area_size(xl)
            .y_label_area_size(yl)
            .build_cartesian_2d(b.x0..b.x1, b.y0..b.y1)
            .map_err(err)?;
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
                    Circle::new(en(s.x_m, s.y_m), 5, result_color(r).stroke_width(2))
                }),
            )
            .map_err(err)?;
        chart
            .draw_series(
                shots
                    .impacts
                    .iter()
                    .map(|(p, r)| Cross::new(en(p[0], p[1]), 6, result_color(r).stroke_width(3))),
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
fn elevation_svg(d: &Debrief, data: &Prepared) -> Result<String, String> {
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
        let root = root
            .titled("Track, elevation", ("sans-serif", 18))
            .map_err(err)?;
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
                Circle::new((h(s.x_m, s.y_m), s.z_m), 5, result_color(r).stroke_width(2))
            }))
            .map_err(err)?;
        chart
            .draw_series(shots.impacts.iter().map(|(p, r)| {
                Cross::new((h(p[0], p[1]), p[2]), 6, result_color(r).stroke_width(3))
            }))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// time-plots: altitude, speed and tilt in three panels on one time axis, with a vertical line
/// at every event, rule broken and shot (labelled on the top panel).
fn time_svg(data: &Prepared) -> Result<String, String> {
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
            .titled("Altitude, speed and tilt", ("sans-serif", 18))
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

/// shots: one panel per shot, the wall as seen from the launch point (right, up from the
/// window centre, equal scales): the window, the impact and the miss.
fn shots_svg(d: &Debrief, data: &Prepared) -> Result<String, String> {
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
                ("sans-serif", 18),
            )
            .map_err(err)?;
        let areas = root.split_evenly((rows, cols));
        let metres = |v: &f64| num(*v, 2);
        for (area, s) in areas.iter().zip(shots) {
            let color = result_color(&s.result);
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
            let (margin, xl, yl) = (8, 34, 48);
            let b = b
                .finish(0.15, 1.0)
                .equal_aspect(plot_px(&area, margin, xl, yl));
            let mut chart = ChartBuilder::on(&area)
                .margin(margin)
                .x_label_area_size(xl)
                .y_label_area_size(yl)
                .build_cartesian_2d(b.x0..b.x1, b.y0..b.y1)
                .map_err(err)?;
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

#[cfg(test)]
pub mod tests {
    use std::collections::BTreeMap;

    use super::super::model::{
        Deduction, ParamChange, RuleInfo, SCHEMA, SessionInfo, TaskInfo, VehicleInfo,
    };
    use super::*;

    fn entry(t_s: f64, kind: &str, text: &str) -> TimelineEntry {
        TimelineEntry {
            t_s,
            kind: kind.into(),
            text: text.into(),
        }
    }

    /// A debrief with nothing in it: no task, site, score, shots or events.
    pub fn empty() -> Debrief {
        Debrief {
            schema: SCHEMA.into(),
            session: SessionInfo {
                start_utc: "2026-05-04T09:30:00Z".into(),
                start_unix_us: 1_777_887_000_000_000,
                duration_s: 0.0,
                vehicle: VehicleInfo {
                    sysid: 1,
                    software: "firedrone-sitl 0.1.0".into(),
                    autopilot: "firedrone".into(),
                },
                task: None,
                site: None,
                params_changed: vec![],
                end: "incomplete".into(),
                sources: vec![],
            },
            score: None,
            shots: vec![],
            events: vec![],
            violations: vec![],
            timeline: vec![],
        }
    }

    /// The window 60 m north and 10 m east of home, 22 m up, faced from a launch point 20 m
    /// south of it (so "right" on the wall is east).
    fn site() -> Site {
        Site {
            target: SitePoint {
                x_m: 60.0,
                y_m: -10.0,
                z_m: 22.0,
            },
            launch_point: SitePoint {
                x_m: 40.0,
                y_m: -10.0,
                z_m: 22.0,
            },
            width_m: 2.0,
            height_m: 1.5,
        }
    }

    /// A scored five-minute session: two shots (one through the window, one on the wall), an
    /// instructor event and a failsafe, two rules broken, and `n` samples of the flight.
    pub fn fixture_n(n: usize) -> (Debrief, Vec<Sample>) {
        let mut d = empty();
        d.session.duration_s = 300.0;
        d.session.end = "session_over".into();
        d.session.site = Some(site());
        d.session.sources = vec!["session.jsonl".into(), "flight.csv".into()];
        d.session.params_changed = vec![ParamChange {
            name: "SIM_WIND_SPD".into(),
            value: 4.0,
            default: 0.0,
        }];
        d.session.task = Some(TaskInfo {
            name: "Window shot in gusts".into(),
            description: "Fly to the launch point, hold, fire twice.".into(),
            file: "params/training/gusts.toml".into(),
            time_limit_s: 600.0,
            rules: vec![
                RuleInfo {
                    rule: "fence_breach".into(),
                    penalty: 10.0,
                    text: "stay inside the fence".into(),
                },
                RuleInfo {
                    rule: "missed_shot".into(),
                    penalty: 5.0,
                    text: "every rocket through the window".into(),
                },
            ],
        });
        d.score = Some(Score {
            points: 85.0,
            max: 100.0,
            deductions: vec![
                Deduction {
                    rule: "fence_breach".into(),
                    count: 1,
                    penalty_each: 10.0,
                    points: 10.0,
                    reason: "left the fence at 02:30.0".into(),
                },
                Deduction {
                    rule: "missed_shot".into(),
                    count: 1,
                    penalty_each: 5.0,
                    points: 5.0,
                    reason: "round 2 hit the wall".into(),
                },
            ],
        });
        d.shots = vec![
            Shot {
                round: 1,
                t_s: 120.0,
                result: "through_window".into(),
                miss_m: Some(0.3),
                impact_right_m: Some(0.2),
                impact_up_m: Some(-0.22),
                speed_mps: 0.31,
                tilt_deg: 2.1,
                from_launch_point_m: Some(0.4),
            },
            Shot {
                round: 2,
                t_s: 160.0,
                result: "hit_wall".into(),
                miss_m: Some(1.8),
                impact_right_m: Some(1.5),
                impact_up_m: Some(1.0),
                speed_mps: 1.2,
                tilt_deg: 7.5,
                from_launch_point_m: Some(1.1),
            },
        ];
        d.events = vec![
            EventEntry {
                t_s: 100.0,
                kind: event_kind::INSTRUCTOR.into(),
                text: "Gusts start".into(),
                set: BTreeMap::from([
                    ("SIM_WIND_SPD".to_string(), 6.0),
                    ("SIM_WIND_TURB".to_string(), 2.0),
                ]),
            },
            EventEntry {
                t_s: 230.0,
                kind: event_kind::FAILSAFE.into(),
                text: "battery low: RTL".into(),
                set: BTreeMap::new(),
            },
        ];
        d.violations = vec![
            Violation {
                t_s: 150.0,
                rule: "fence_breach".into(),
                text: "left the fence".into(),
                penalty: 10.0,
            },
            Violation {
                t_s: 160.0,
                rule: "missed_shot".into(),
                text: "round 2 hit the wall".into(),
                penalty: 5.0,
            },
        ];
        d.timeline = vec![
            entry(0.0, timeline_kind::MODE, "STABILIZE"),
            entry(5.0, timeline_kind::ARMED, "armed"),
            entry(8.0, timeline_kind::AIRBORNE, "airborne"),
            entry(15.0, timeline_kind::MODE, "GUIDED"),
            entry(100.0, timeline_kind::LAUNCHER_ARMED, "launcher armed"),
            entry(120.0, timeline_kind::FIRE, "fire round 1"),
            entry(160.0, timeline_kind::FIRE, "fire round 2"),
            entry(170.0, timeline_kind::LAUNCHER_SAFE, "launcher safe"),
            entry(200.0, timeline_kind::MODE, "RTL"),
            entry(290.0, timeline_kind::LANDED, "landed"),
            entry(295.0, timeline_kind::DISARMED, "disarmed"),
        ];
        let samples = (0..n)
            .map(|i| {
                let t = 300.0 * i as f64 / n.max(1) as f64;
                // Climb at home, fly to the launch point, hold (with a little wander), back.
                let (x, y, z) = if t < 20.0 {
                    (0.0, 0.0, 22.0 * t / 20.0)
                } else if t < 80.0 {
                    let f = (t - 20.0) / 60.0;
                    (40.0 * f, -10.0 * f, 22.0)
                } else if t < 200.0 {
                    let a = (t - 80.0) * 0.3;
                    (
                        40.0 + 0.3 * a.sin(),
                        -10.0 + 0.3 * a.cos(),
                        22.0 + 0.2 * a.sin(),
                    )
                } else if t < 280.0 {
                    let f = (t - 200.0) / 80.0;
                    (40.0 * (1.0 - f), -10.0 * (1.0 - f), 22.0)
                } else {
                    (0.0, 0.0, 22.0 * (300.0 - t) / 20.0)
                };
                Sample {
                    t_s: t,
                    x_m: x,
                    y_m: y,
                    z_m: z,
                    speed_mps: if (80.0..200.0).contains(&t) { 0.3 } else { 0.7 },
                    tilt_deg: 3.0 + 2.0 * (t * 0.1).sin(),
                }
            })
            .collect();
        (d, samples)
    }

    pub fn fixture() -> (Debrief, Vec<Sample>) {
        fixture_n(3000)
    }

    fn render_ok(d: &Debrief, s: &[Sample]) -> String {
        render(d, s).expect("renders")
    }

    fn count(page: &str, what: &str) -> usize {
        page.matches(what).count()
    }

    /// The text between `id="{id}"` and the end of its section.
    fn section<'a>(page: &'a str, id: &str) -> &'a str {
        let start = page.find(&format!("id=\"{id}\"")).expect(id);
        let end = page[start..]
            .find("</section>")
            .map_or(page.len(), |e| start + e);
        &page[start..end]
    }

    /// Writes the fixture page to $DEBRIEF_FIXTURE_OUT (for tools/check-debrief-page), and
    /// with it, when asked, a 100,000-sample one to $DEBRIEF_FIXTURE_OUT_LARGE and an empty
    /// one to $DEBRIEF_FIXTURE_OUT_EMPTY.
    #[test]
    fn writes_fixture_page_when_asked() {
        if let Some(path) = std::env::var_os("DEBRIEF_FIXTURE_OUT") {
            let (d, s) = fixture();
            std::fs::write(&path, render_ok(&d, &s)).expect("write the fixture page");
            if let Some(big) = std::env::var_os("DEBRIEF_FIXTURE_OUT_LARGE") {
                let (d, s) = fixture_n(100_000);
                std::fs::write(big, render_ok(&d, &s)).expect("write the large page");
            }
            if let Some(empty_page) = std::env::var_os("DEBRIEF_FIXTURE_OUT_EMPTY") {
                std::fs::write(empty_page, render_ok(&empty(), &[])).expect("write the page");
            }
        }
    }

    #[test]
    fn sections_have_their_ids_in_order() {
        let (d, s) = fixture();
        let page = render_ok(&d, &s);
        assert!(page.starts_with("<!DOCTYPE html>\n<html lang=\"en\">"));
        assert!(page.ends_with("</body>\n</html>\n"));
        let ids = [
            "header",
            "score",
            "deductions",
            "timeline-plot",
            "timeline",
            "track",
            "track-plan",
            "track-elevation",
            "time-plots",
            "shots",
            "params",
            "events",
            "violations",
            "sources",
        ];
        let mut last = 0;
        for id in ids {
            let needle = format!("id=\"{id}\"");
            assert_eq!(count(&page, &needle), 1, "{id} once");
            let at = page.find(&needle).unwrap();
            assert!(at > last, "{id} after the one before");
            last = at;
        }
    }

    #[test]
    fn one_svg_per_plot() {
        let (d, s) = fixture();
        let page = render_ok(&d, &s);
        // timeline, plan, elevation, time plots, shots.
        assert_eq!(count(&page, "<svg"), 5);
        assert_eq!(count(&page, "</svg>"), 5);
        for id in ["timeline-plot", "track-plan", "track-elevation"] {
            let at = page.find(&format!("id=\"{id}\"")).unwrap();
            assert!(
                page[at..].trim_start_matches(|c| c != '>')[1..]
                    .trim_start()
                    .starts_with("<svg")
            );
        }
        assert_eq!(count(section(&page, "time-plots"), "<svg"), 1);
        assert_eq!(count(section(&page, "shots"), "<svg"), 1);
        // Without shots the shots plot gives way to a sentence.
        let mut d = d;
        d.shots.clear();
        let page = render_ok(&d, &s);
        assert_eq!(count(&page, "<svg"), 4);
        assert!(section(&page, "shots").contains("No rocket was fired in this session."));
    }

    #[test]
    fn header_score_and_deductions() {
        let (d, s) = fixture();
        let page = render_ok(&d, &s);
        assert!(page.contains("<h1 id=\"task-name\">Window shot in gusts</h1>"));
        assert!(page.contains("<dd id=\"start\">2026-05-04T09:30:00Z</dd>"));
        assert!(page.contains("<dd id=\"duration\">05:00.0 (300 s)</dd>"));
        assert!(page.contains("firedrone-sitl 0.1.0 (autopilot firedrone, system id 1)"));
        assert!(page.contains("<p id=\"score\" class=\"score\">85 / 100</p>"));
        let ded = &page[page.find("id=\"deductions\"").unwrap()..];
        let ded = &ded[..ded.find("</table>").unwrap()];
        assert_eq!(count(ded, "<tr>"), 4, "header, two rules, total");
        assert!(ded.contains(
            "<td>fence_breach</td><td class=\"n\">1</td><td class=\"n\">10</td>\
             <td class=\"n\">10</td><td>left the fence at 02:30.0</td>"
        ));
        assert!(ded.contains("<td>missed_shot</td>"));
        assert!(ded.contains("total</th><td class=\"n\">15</td>"));
    }

    #[test]
    fn timeline_table_merges_and_sorts() {
        let (d, s) = fixture();
        let page = render_ok(&d, &s);
        let table = &page[page.find("<table id=\"timeline\">").unwrap()..];
        let table = &table[..table.find("</table>").unwrap()];
        // 11 timeline entries, 2 events, 2 rules broken, 2 shots, and the header.
        assert_eq!(count(table, "<tr"), 18);
        let order = [
            "<td class=\"n\">00:00.0</td><td>mode</td><td>STABILIZE</td>",
            "Gusts start (SIM_WIND_SPD = 6, SIM_WIND_TURB = 2)",
            "<td class=\"n\">02:00.0</td><td>fire</td>",
            "shot: round 1",
            "rule broken: fence_breach",
            "fire round 2",
            "rule broken: missed_shot",
            "shot: round 2",
            "battery low: RTL",
            "<td class=\"n\">04:55.0</td><td>disarmed</td>",
        ];
        let mut last = 0;
        for o in order {
            let at = table.find(o).unwrap_or_else(|| panic!("{o} in the table"));
            assert!(at >= last, "{o} in time order");
            last = at;
        }
        // The lanes of the plot are labelled.
        let plot = &page[page.find("id=\"timeline-plot\"").unwrap()..];
        for lane in LANES {
            assert!(plot.contains(&format!(">\n{lane}\n</text>")), "lane {lane}");
        }
        assert!(plot.contains("R1 window"));
        assert!(plot.contains("R2 wall"));
    }

    #[test]
    fn shots_show_result_and_miss() {
        let (d, s) = fixture();
        let page = render_ok(&d, &s);
        let shots = section(&page, "shots");
        assert!(shots.contains("Round 1 at 02:00.0: through_window"));
        assert!(shots.contains("Round 2 at 02:40.0: hit_wall"));
        assert!(shots.contains("miss 0.3 m, 0.31 m/s, tilt 2.1° at launch"));
        assert!(shots.contains("miss 1.8 m, 1.2 m/s, tilt 7.5° at launch"));
        assert!(shots.contains("<td class=\"result-through_window\">through_window</td>"));
        assert!(shots.contains("<td class=\"result-hit_wall\">hit_wall</td>"));
        assert!(shots.contains("<td class=\"n\">1.5 m</td><td class=\"n\">1 m</td>"));
    }

    #[test]
    fn nothing_loaded_from_the_network() {
        let (d, s) = fixture();
        let page = render_ok(&d, &s);
        let svg_ns = "xmlns=\"http://www.w3.org/2000/svg\"";
        assert_eq!(count(&page, svg_ns), 5);
        let rest = page.replace(svg_ns, "");
        assert!(
            !rest.contains("http://"),
            "no http:// but the SVG namespace"
        );
        assert!(!rest.contains("https://"));
        for bad in [
            "<script", "<link", "<img", "src=", "href=", "url(", "@import",
        ] {
            assert!(!page.contains(bad), "no {bad}");
        }
    }

    #[test]
    fn text_from_the_data_is_escaped() {
        let (mut d, s) = fixture();
        let task = d.session.task.as_mut().unwrap();
        task.name = "<script>alert('x')</script> & co".into();
        d.events[0].text = "<b>gust\"</b>".into();
        d.session.sources = vec!["<img src=x onerror=alert(1)>".into()];
        d.session.params_changed[0].name = "A<B".into();
        let page = render_ok(&d, &s);
        assert!(page.contains(
            "<h1 id=\"task-name\">&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; co</h1>"
        ));
        assert!(page.contains("<title>Debrief: &lt;script&gt;"));
        assert!(page.contains("<li>&lt;img src=x onerror=alert(1)&gt;</li>"));
        assert!(page.contains("<td>A&lt;B</td>"));
        // In the tables (our escaping) and in the SVG labels (plotters').
        let table = &page[page.find("<table id=\"timeline\">").unwrap()..];
        assert!(table.contains("<td>&lt;b&gt;gust&quot;&lt;/b&gt; (SIM_WIND_SPD = 6"));
        let plot = &page[page.find("id=\"timeline-plot\"").unwrap()..];
        let plot = &plot[..plot.find("</svg>").unwrap()];
        assert!(plot.contains(">\n&lt;b&gt;gust&quot;&lt;/b&gt;\n</text>"));
        for bad in ["<script", "<b>", "<img"] {
            assert!(!page.contains(bad), "no raw {bad}");
        }
    }

    #[test]
    fn degenerate_inputs_render() {
        // Nothing at all.
        let page = render_ok(&empty(), &[]);
        assert!(page.contains("<h1 id=\"task-name\">Recorded session</h1>"));
        assert!(page.contains(
            "<p id=\"score\" class=\"score unscored\">not scored (no training task)</p>"
        ));
        assert!(page.contains("No rocket was fired in this session."));
        assert!(page.contains("No flight samples: no track to draw."));
        assert!(page.contains("no site recorded"));
        assert_eq!(count(&page, "<svg"), 4);
        assert_eq!(count(&page, ">\nno samples\n</text>"), 3);
        for id in [
            "score",
            "timeline",
            "track",
            "time-plots",
            "shots",
            "sources",
        ] {
            assert!(page.contains(&format!("id=\"{id}\"")), "{id}");
        }

        // One sample; shots without a site or impact.
        let (mut d, _) = fixture();
        d.session.site = None;
        d.score = None;
        d.session.task = None;
        d.shots[1].impact_right_m = None;
        d.shots[1].impact_up_m = None;
        d.shots[1].miss_m = None;
        d.shots[1].result = "short".into();
        let one = [Sample {
            t_s: 3.0,
            x_m: 1.0,
            y_m: 2.0,
            z_m: 3.0,
            speed_mps: 0.5,
            tilt_deg: 1.0,
        }];
        let page = render_ok(&d, &one);
        assert_eq!(count(&page, "<svg"), 5);
        assert!(page.contains("did not reach the wall"));
        assert!(page.contains("no site: window unknown"));
        assert!(page.contains("miss —, 1.2 m/s"));

        // Non-finite and absurd values everywhere.
        let (mut d, mut s) = fixture();
        for (i, x) in s.iter_mut().enumerate() {
            match i % 7 {
                0 => x.t_s = f64::NAN,
                1 => x.x_m = f64::INFINITY,
                2 => x.z_m = f64::NEG_INFINITY,
                3 => x.speed_mps = f64::NAN,
                4 => x.tilt_deg = 1e300,
                _ => {}
            }
        }
        d.session.duration_s = f64::NAN;
        d.events[0].t_s = f64::INFINITY;
        d.shots[0].speed_mps = f64::NAN;
        d.shots[0].impact_up_m = Some(f64::NAN);
        d.session.site.as_mut().unwrap().width_m = f64::NAN;
        let page = render_ok(&d, &s);
        assert!(!page.contains("NaN"), "no NaN in the page");
        for bad in ["inf\"", "\"inf", "\"-inf", ">inf", "-inf<"] {
            assert!(!page.contains(bad), "no {bad} in the page");
        }
        assert!(page.contains("of 3000 samples had no usable position"));
        assert!(page.contains("--:--.-"), "the event at an infinite time");

        // All samples unusable, and samples out of time order.
        let nan = Sample {
            t_s: f64::NAN,
            x_m: f64::NAN,
            y_m: f64::NAN,
            z_m: f64::NAN,
            speed_mps: f64::NAN,
            tilt_deg: f64::NAN,
        };
        let page = render_ok(&empty(), &[nan; 10]);
        assert!(!page.contains("NaN"));
        let (d, mut s) = fixture();
        s.reverse();
        assert_eq!(render_ok(&d, &s), render_ok(&fixture().0, &fixture().1));
    }

    #[test]
    fn output_is_deterministic() {
        let (d, s) = fixture();
        let a = render_ok(&d, &s);
        let b = render_ok(&d.clone(), &s.clone());
        assert_eq!(a, b);
    }

    #[test]
    fn a_long_flight_stays_small() {
        let (d, s) = fixture_n(100_000);
        let started = std::time::Instant::now();
        let page = render_ok(&d, &s);
        let took = started.elapsed();
        eprintln!(
            "100000 samples: {} bytes in {:.0} ms",
            page.len(),
            took.as_secs_f64() * 1e3
        );
        assert!(page.len() < 2_000_000, "{} bytes", page.len());
        // Every polyline is thinned: track (plan, elevation) and three time series.
        let lines: Vec<usize> = page
            .split("<polyline")
            .skip(1)
            .map(|p| {
                let pts = &p[p.find("points=\"").unwrap() + 8..];
                pts[..pts.find('"').unwrap()].split_whitespace().count()
            })
            .collect();
        assert_eq!(lines.iter().filter(|n| **n > 1000).count(), 5);
        assert!(lines.iter().all(|n| *n <= MAX_POINTS), "{lines:?}");
    }

    #[test]
    fn thinning_keeps_the_ends() {
        let v: Vec<u32> = (0..10_000).collect();
        let t = thin(&v, 2000);
        assert_eq!(t.len(), 2000);
        assert_eq!(
            (t[0], t[1], t[1000], *t.last().unwrap()),
            (0, 5, 5002, 9999)
        );
        assert!(t.windows(2).all(|w| w[1] - w[0] == 5 || w[1] - w[0] == 6));
        assert_eq!(thin(&v[..5], 2000), vec![0, 1, 2, 3, 4]);
        assert_eq!(thin::<u32>(&[], 2000), Vec::<u32>::new());
    }

    #[test]
    fn times_format_as_minutes_and_seconds() {
        assert_eq!(fmt_time(0.0), "00:00.0");
        assert_eq!(fmt_time(83.44), "01:23.4");
        assert_eq!(fmt_time(59.96), "01:00.0");
        assert_eq!(fmt_time(3725.0), "62:05.0");
        assert_eq!(fmt_time(-1.25), "-00:01.3");
        assert_eq!(fmt_time(f64::NAN), "--:--.-");
        assert_eq!(fmt_clock(100.0), "01:40");
        assert_eq!(num(85.0, 1), "85");
        assert_eq!(num(72.25, 1), "72.2");
        assert_eq!(num(-0.001, 2), "0");
        assert_eq!(num(f64::INFINITY, 2), "n/a");
        assert_eq!(esc("a<b>&\"'"), "a&lt;b&gt;&amp;&quot;&#39;");
        assert_eq!(short("abcdef", 4), "abc…");
    }

    #[test]
    fn site_geometry() {
        let g = Geom::new(&site()).unwrap();
        // Looking north from the launch point, the right is east (-y).
        assert_eq!(g.impact(1.0, 0.5), [60.0, -11.0, 22.5]);
        assert_eq!(g.dist, 20.0);
        assert_eq!(g.along(40.0, -10.0), 0.0);
        assert_eq!(g.along(60.0, -10.0), 20.0);
        // A wall facing west (launch point west of the target, +y): looking east, right is
        // south.
        let mut s = site();
        s.launch_point = SitePoint {
            x_m: 60.0,
            y_m: 10.0,
            z_m: 22.0,
        };
        let g = Geom::new(&s).unwrap();
        let p = g.impact(2.0, 0.0);
        assert!(
            (p[0] - 58.0).abs() < 1e-12 && (p[1] + 10.0).abs() < 1e-12,
            "{p:?}"
        );
        s.target.x_m = f64::NAN;
        assert!(Geom::new(&s).is_none());
    }

    #[test]
    fn launch_position_is_the_nearest_sample() {
        let (d, s) = fixture();
        let data = Prepared::new(&d, &s);
        assert_eq!(data.nearest(120.0).unwrap().t_s, 120.0);
        assert_eq!(data.nearest(120.04).unwrap().t_s, 120.0);
        assert!((data.nearest(120.06).unwrap().t_s - 120.1).abs() < 1e-9);
        assert_eq!(data.nearest(-5.0).unwrap().t_s, 0.0);
        assert!((data.nearest(1e6).unwrap().t_s - 299.9).abs() < 1e-9);
        assert!(data.nearest(f64::NAN).is_none());
        assert_eq!((data.t0, data.t1), (0.0, 300.0));
    }

    #[test]
    fn equal_aspect_matches_the_pixels() {
        let b = Bounds {
            x0: 0.0,
            x1: 10.0,
            y0: 0.0,
            y1: 40.0,
        }
        .equal_aspect((400, 200));
        assert_eq!((b.y0, b.y1), (0.0, 40.0));
        assert_eq!((b.x0, b.x1), (-35.0, 45.0));
        let b = Bounds::new().finish(0.1, 10.0);
        assert_eq!((b.x0, b.x1, b.y0, b.y1), (-5.0, 5.0, -5.0, 5.0));
    }
}
