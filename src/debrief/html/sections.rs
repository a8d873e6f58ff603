//! The HTML around the figures: the head and its CSS, the header with the score, the merged
//! timeline table, the shots' table, the tail sections, and the figures' keys.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use plotters::style::RGBColor;

use super::MAX_SHOT_PANELS;
use super::plot::shots_svg;
use super::prepare::Prepared;
use super::text::{esc, fmt_time, num, opt_num};
use crate::debrief::model::{Debrief, EventEntry, Score, Shot, TimelineEntry, Violation};
use crate::svg_style::result_color;
use crate::vocab::{EventKind, Outcome, ShotResult};

/// A table row's class for an event.
fn event_class(kind: EventKind) -> &'static str {
    match kind {
        EventKind::Failsafe => "failsafe",
        EventKind::Instructor | EventKind::InstructorLive => "event",
    }
}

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

/// A figure's key: its own `items`, then the colours of the shot results.
pub(super) fn figure_key(page: &mut String, items: &[(RGBColor, &str, &str)]) {
    legend(page, items);
    results_legend(page);
}

/// The colours of the shot results, as every plot uses them.
fn results_legend(page: &mut String) {
    page.push_str("<p class=\"legend\">Shots by result: ");
    for r in Outcome::ALL.map(ShotResult::from) {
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

pub(super) fn head(page: &mut String, d: &Debrief) {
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

pub(super) fn header(page: &mut String, d: &Debrief) {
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
    w!(
        page,
        "<dt>Record ended</dt><dd>{}</dd>\n",
        esc(s.end.word())
    );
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

fn set_text(set: &BTreeMap<String, f64>) -> String {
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

pub(super) fn timeline_table(page: &mut String, d: &Debrief) {
    let mut rows: Vec<Row> = Vec::new();
    rows.extend(d.timeline.iter().map(|e: &TimelineEntry| Row {
        t: e.t_s,
        class: "timeline",
        kind: esc(e.kind.word()),
        text: esc(&e.text),
    }));
    rows.extend(d.events.iter().map(|e: &EventEntry| {
        let mut text = esc(&e.text);
        if !e.set.is_empty() {
            w!(text, " ({})", set_text(&e.set));
        }
        Row {
            t: e.t_s,
            class: event_class(e.kind),
            kind: format!("event: {}", esc(e.kind.word())),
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
            esc(s.result.word()),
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

pub(super) fn shots_section(page: &mut String, d: &Debrief, data: &Prepared) -> Result<(), String> {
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
            r = esc(s.result.word()),
        );
    }
    page.push_str("</table>\n");
    Ok(())
}

/// A table of `items`, a row each (after its `head`), or the note `empty` when there are none.
fn table_or_note<T>(
    page: &mut String,
    items: &[T],
    empty: &str,
    head: &str,
    mut row: impl FnMut(&mut String, &T),
) {
    if items.is_empty() {
        w!(page, "<p class=\"note\">{empty}</p>\n");
        return;
    }
    page.push_str(head);
    for item in items {
        row(page, item);
    }
    page.push_str("</table>\n");
}

pub(super) fn tail_sections(page: &mut String, d: &Debrief) {
    let s = &d.session;
    page.push_str("<section id=\"params\">\n<h2>Parameters changed from defaults</h2>\n");
    table_or_note(
        page,
        &s.params_changed,
        "Every parameter had its default value.",
        "<table id=\"params-table\">\n<tr><th>parameter</th><th>value</th>\
         <th>default</th></tr>\n",
        |page, p| {
            w!(
                page,
                "<tr><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td></tr>\n",
                esc(&p.name),
                num(p.value, 6),
                num(p.default, 6)
            )
        },
    );
    page.push_str("</section>\n<section id=\"events\">\n<h2>Events</h2>\n");
    let mut events: Vec<&EventEntry> = d.events.iter().collect();
    events.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    table_or_note(
        page,
        &events,
        "No instructor event or failsafe.",
        "<table id=\"events-table\">\n<tr><th>time</th><th>kind</th><th>what</th>\
         <th>parameters set</th></tr>\n",
        |page, e| {
            w!(
                page,
                "<tr class=\"{}\"><td class=\"n\">{}</td><td>{}</td><td>{}</td>\
                 <td>{}</td></tr>\n",
                event_class(e.kind),
                fmt_time(e.t_s),
                esc(e.kind.word()),
                esc(&e.text),
                set_text(&e.set)
            )
        },
    );
    page.push_str("</section>\n<section id=\"violations\">\n<h2>Rules broken</h2>\n");
    let mut violations: Vec<&Violation> = d.violations.iter().collect();
    violations.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    table_or_note(
        page,
        &violations,
        "No rule was broken.",
        "<table id=\"violations-table\">\n<tr><th>time</th><th>rule</th><th>what</th>\
         <th>penalty</th></tr>\n",
        |page, v| {
            w!(
                page,
                "<tr class=\"violation\"><td class=\"n\">{}</td><td>{}</td><td>{}</td>\
                 <td class=\"n\">{}</td></tr>\n",
                fmt_time(v.t_s),
                esc(&v.rule),
                esc(&v.text),
                num(v.penalty, 2)
            )
        },
    );
    page.push_str("</section>\n<section id=\"sources\">\n<h2>Sources</h2>\n");
    if s.sources.is_empty() {
        page.push_str("<p class=\"note\">No source recorded.</p>\n");
    } else {
        page.push_str("<ul>\n");
        for src in &s.sources {
            if src == crate::debrief::FLIGHT_VIDEO {
                // The one link of the page: the session's own video, beside it in the folder.
                w!(
                    page,
                    "<li><a href=\"{src}\">{src}</a> (the aiming camera's video)</li>\n"
                );
            } else {
                w!(page, "<li>{}</li>\n", esc(src));
            }
        }
        page.push_str("</ul>\n");
    }
    w!(
        page,
        "<p class=\"note\">Schema {}.</p>\n</section>\n",
        esc(&d.schema)
    );
}
