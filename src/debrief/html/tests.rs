use std::collections::BTreeMap;

use super::plot::LANES;
use super::prepare::{Bounds, Geom, Prepared, thin};
use super::text::{esc, fmt_clock, fmt_time, num, short};
use super::{Frames, MAX_POINTS, render};
use crate::debrief::model::{
    Debrief, Deduction, EventEntry, ParamChange, RuleInfo, SCHEMA, Sample, Score, SessionInfo,
    Shot, Site, SitePoint, TaskInfo, TimelineEntry, VehicleInfo, Violation,
};
use crate::vocab::{EndReason, EventKind, ShotResult, TimelineKind};

fn entry(t_s: f64, kind: TimelineKind, text: &str) -> TimelineEntry {
    TimelineEntry {
        t_s,
        kind,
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
            end: EndReason::Incomplete,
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
    d.session.end = EndReason::SessionOver;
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
            result: ShotResult::ThroughWindow,
            miss_m: Some(0.3),
            impact_right_m: Some(0.2),
            impact_up_m: Some(-0.22),
            speed_mps: 0.31,
            tilt_deg: 2.1,
            from_launch_point_m: Some(0.4),
            launch_frame: None,
        },
        Shot {
            round: 2,
            t_s: 160.0,
            result: ShotResult::HitWall,
            miss_m: Some(1.8),
            impact_right_m: Some(1.5),
            impact_up_m: Some(1.0),
            speed_mps: 1.2,
            tilt_deg: 7.5,
            from_launch_point_m: Some(1.1),
            launch_frame: None,
        },
    ];
    d.events = vec![
        EventEntry {
            t_s: 100.0,
            kind: EventKind::Instructor,
            text: "Gusts start".into(),
            set: BTreeMap::from([
                ("SIM_WIND_SPD".to_string(), 6.0),
                ("SIM_WIND_TURB".to_string(), 2.0),
            ]),
        },
        EventEntry {
            t_s: 230.0,
            kind: EventKind::Failsafe,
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
        entry(0.0, TimelineKind::Mode, "STABILIZE"),
        entry(5.0, TimelineKind::Armed, "armed"),
        entry(8.0, TimelineKind::Airborne, "airborne"),
        entry(15.0, TimelineKind::Mode, "GUIDED"),
        entry(100.0, TimelineKind::LauncherArmed, "launcher armed"),
        entry(120.0, TimelineKind::Fire, "fire round 1"),
        entry(160.0, TimelineKind::Fire, "fire round 2"),
        entry(170.0, TimelineKind::LauncherSafe, "launcher safe"),
        entry(200.0, TimelineKind::Mode, "RTL"),
        entry(290.0, TimelineKind::Landed, "landed"),
        entry(295.0, TimelineKind::Disarmed, "disarmed"),
    ];
    (d, fixture_samples(n))
}

/// `n` samples of the fixture's five-minute flight.
fn fixture_samples(n: usize) -> Vec<Sample> {
    (0..n)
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
        .collect()
}

pub fn fixture() -> (Debrief, Vec<Sample>) {
    fixture_n(3000)
}

fn render_ok(d: &Debrief, s: &[Sample]) -> String {
    render(d, s, &Frames::new()).expect("renders")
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
    assert!(
        page.contains("<p id=\"score\" class=\"score unscored\">not scored (no training task)</p>")
    );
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
    d.shots[1].result = ShotResult::Short;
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

#[test]
fn a_shots_launch_frame_is_embedded_only_when_its_file_was_read() {
    let (mut d, s) = fixture();
    assert_eq!(d.shots.len(), 2);
    d.shots[0].launch_frame = Some("launch-1.png".into());
    d.shots[1].launch_frame = Some("launch-2.png".into());
    // Round 2's file was not found: only round 1's frame is on the page.
    let frames = Frames::from([("launch-1.png".to_string(), b"\x89PNG fake".to_vec())]);
    let page = render(&d, &s, &frames).unwrap();
    assert_eq!(count(&page, "<figure class=\"launch-frame\""), 1);
    assert_eq!(
        count(&page, "src=\"data:image/png;base64,iVBORyBmYWtl\""),
        1
    );
    assert_eq!(count(&page, "id=\"launch-frame-1\""), 1);
    assert_eq!(count(&page, "id=\"launch-frame-2\""), 0);
    // No frames: no gallery at all.
    assert_eq!(count(&render_ok(&d, &s), "launch-frames"), 0);
}

#[test]
fn the_sessions_video_is_the_pages_one_link() {
    let (mut d, s) = fixture();
    d.session.sources = vec!["session.jsonl".into(), "flight.mp4".into()];
    let page = render_ok(&d, &s);
    assert_eq!(count(&page, "href="), 1);
    assert!(
        page.contains("<li><a href=\"flight.mp4\">flight.mp4</a> (the aiming camera's video)</li>")
    );
    assert!(page.contains("<li>session.jsonl</li>"));
}
