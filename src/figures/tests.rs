use super::data::BODY_VELOCITY;
use super::thin::{envelope, path, segments};
use super::trajectory::{project, ticks};
use super::*;
use crate::svg_style::{LINE, WALL};

/// A flight log of `rows` rows at 10 Hz: every required column, `extra` ones after them, each
/// cell `value(column, t)`.
fn log(rows: usize, extra: &[&str], value: impl Fn(&str, f64) -> f64) -> String {
    let columns: Vec<&str> = REQUIRED.iter().chain(extra).copied().collect();
    let mut csv = columns.join(",") + "\n";
    for i in 0..rows {
        let t = i as f64 * 0.1;
        let row: Vec<String> = columns.iter().map(|c| format!("{}", value(c, t))).collect();
        csv += &(row.join(",") + "\n");
    }
    csv
}

/// A climb to 10 m over `rows` rows while yawing from 0 to 90°, a 4 m run along x.
fn climb(rows: usize) -> String {
    let end = (rows - 1) as f64 * 0.1;
    log(rows, &[], |c, t| match c {
        "t_s" => t,
        "x_m" => 4.0 * t / end,
        "z_m" => 10.0 * t / end,
        "yaw_deg" => 90.0 * t / end,
        "mass_kg" => 7.34,
        "thrust_n" => 72.0,
        _ => 0.0,
    })
}

/// A polyline's stroke colour, stroke width and points.
type Polyline = (String, String, Vec<(i32, i32)>);

/// An SVG's polylines.
fn polylines(svg: &str) -> Vec<Polyline> {
    let attr = |tag: &str, name: &str| -> String {
        let key = format!(" {name}=\"");
        tag.split_once(&key)
            .and_then(|(_, rest)| rest.split_once('"'))
            .map_or(String::new(), |(v, _)| v.to_string())
    };
    svg.split("<polyline")
        .skip(1)
        .map(|rest| {
            let tag = rest.split_once("/>").map_or(rest, |(t, _)| t);
            let points = attr(tag, "points")
                .split_whitespace()
                .filter_map(|p| {
                    let (x, y) = p.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect();
            (attr(tag, "stroke"), attr(tag, "stroke-width"), points)
        })
        .collect()
}

/// An SVG's texts, in order.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|rest| {
            let (_, body) = rest.split_once('>')?;
            let (text, _) = body.split_once("</text>")?;
            Some(text.trim().to_string())
        })
        .collect()
}

fn hex(c: plotters::style::RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

#[test]
fn a_log_is_read_by_column_name_and_a_bad_one_is_refused_naming_row_and_column() {
    let csv = log(3, &["extra"], |c, t| if c == "extra" { 7.0 } else { t });
    let d = FlightData::parse(&csv).unwrap();
    assert_eq!(d.len(), 3);
    assert_eq!(d.time(), &[0.0, 0.1, 0.2]);
    assert_eq!(d.column("extra"), Some(&[7.0, 7.0, 7.0][..]));
    assert_eq!(d.column("nope"), None);

    let without_mass = csv.replacen("mass_kg", "mass", 1);
    assert_eq!(
        FlightData::parse(&without_mass).unwrap_err(),
        "missing the column `mass_kg`"
    );
    let mut rows: Vec<&str> = csv.lines().collect();
    let bad = rows[2].replacen("0.1", "x", 1);
    rows[2] = &bad;
    assert_eq!(
        FlightData::parse(&rows.join("\n")).unwrap_err(),
        "row 3, column `t_s`: `x` is not a number"
    );
    let short = csv.lines().next().unwrap().to_string() + "\n1,2\n";
    assert_eq!(
        FlightData::parse(&short).unwrap_err(),
        format!("row 2 has 2 fields, the header {}", REQUIRED.len() + 1)
    );
    let header_only = csv.lines().next().unwrap();
    assert_eq!(
        FlightData::parse(header_only).unwrap_err(),
        "no rows after the header"
    );
    assert_eq!(FlightData::parse("").unwrap_err(), "empty: no header row");
}

#[test]
fn the_flight_and_aerodynamic_angles_have_the_papers_signs_and_are_undefined_at_rest() {
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
    let (gamma, chi) = flight_angles(1.0, 0.0, 1.0);
    assert!(close(gamma, 45.0) && close(chi, 0.0), "{gamma} {chi}");
    // Along +y (left): a course of +90°, level.
    let (gamma, chi) = flight_angles(0.0, 2.0, 0.0);
    assert!(close(gamma, 0.0) && close(chi, 90.0), "{gamma} {chi}");
    // Straight up: γ 90°, no ground track.
    let (gamma, chi) = flight_angles(0.0, 0.0, 3.0);
    assert!(close(gamma, 90.0) && chi.is_nan(), "{gamma} {chi}");
    let (gamma, chi) = flight_angles(0.05, 0.0, 0.05);
    assert!(gamma.is_nan() && chi.is_nan());

    // Forward at 10 m/s with the air from below (w up −1): α = atan(1/10) = 5.71°.
    let (alpha, beta) = aero_angles(10.0, 0.0, -1.0);
    assert!(close(alpha, 0.1f64.atan().to_degrees()) && close(beta, 0.0));
    // Moving left (v +1) has the air from the left: β negative, asin(1/√101).
    let (alpha, beta) = aero_angles(10.0, 1.0, 0.0);
    let expected = -(1.0 / 101f64.sqrt()).asin().to_degrees();
    assert!(close(alpha, 0.0) && close(beta, expected), "{beta}");
    let (alpha, beta) = aero_angles(0.0, 0.0, MIN_SPEED_MPS);
    assert!(alpha.is_nan() && beta.is_nan());
}

#[test]
fn thinning_keeps_every_peak_and_breaks_lines_at_undefined_values() {
    // 10 000 points of a sine over 900 columns: at most four per column, the extremes kept.
    let run: Vec<(f64, f64)> = (0..10_000)
        .map(|i| {
            let t = i as f64 * 0.01;
            (t, (t * 3.0).sin() + if i == 5_000 { 5.0 } else { 0.0 })
        })
        .collect();
    let thin = envelope(&run, (0.0, 99.99), 900);
    assert!(thin.len() <= 3_600 && thin.len() > 1_800, "{}", thin.len());
    assert_eq!(thin.first(), run.first());
    assert_eq!(thin.last(), run.last());
    assert!(thin.contains(&run[5_000]), "the spike stays");
    assert!(thin.windows(2).all(|w| w[0].0 < w[1].0), "in time order");
    // Few points are kept as they are.
    assert_eq!(envelope(&run[..100], (0.0, 1.0), 900), run[..100].to_vec());

    let nan = f64::NAN;
    let runs = segments([(0.0, 1.0), (1.0, nan), (2.0, 2.0), (3.0, 3.0), (4.0, nan)]);
    assert_eq!(runs, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);

    let line: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
    let kept = path(&line, 0.095, |a, b| (a - b).abs());
    assert_eq!(kept.len(), 11, "0, 0.1 … 1.0: {kept:?}");
    assert_eq!(kept.last(), Some(&1.0));
    // The first and the last are kept however close.
    assert_eq!(
        path(&[0.0, 0.01, 0.02], 1.0, |a: &f64, b: &f64| (a - b).abs()),
        [0.0, 0.02]
    );
}

#[test]
fn figure_6_draws_each_angle_from_every_row_on_the_logs_ranges() {
    let d = FlightData::parse(&climb(51)).unwrap();
    let svg = time_plots::euler(&d).unwrap();
    let lines = polylines(&svg);
    // The yaw line (the first colour) has every one of the 51 rows; the other polylines of that
    // colour are the legend's mark (two points).
    let yaw: Vec<_> = lines.iter().filter(|l| l.0 == hex(LINE)).collect();
    let counts: Vec<usize> = yaw.iter().map(|l| l.2.len()).collect();
    assert_eq!(counts, vec![51, 2], "{counts:?}");
    // Yaw climbs steadily: left to right, bottom to top, in one straight run.
    let pts = &yaw[0].2;
    assert!(pts.windows(2).all(|w| w[1].0 >= w[0].0 && w[1].1 <= w[0].1));
    assert!(pts[0].1 - pts[50].1 > 100, "{:?} {:?}", pts[0], pts[50]);
    // The yaw axis spans the log's 0…90° (ticks every 10°), the time axis its 0…5 s.
    let text = texts(&svg);
    for label in ["0.0", "90.0", "5.0", "time t, s", "yaw ψ, °", "pitch θ, °"] {
        assert!(text.iter().any(|t| t == label), "{label} in {text:?}");
    }
    assert!(!text.iter().any(|t| t == "100.0" || t == "6.0"), "{text:?}");
    // No setpoint column, no setpoint line.
    assert!(!text.iter().any(|t| t == "yaw setpoint"));
}

#[test]
fn a_long_log_is_thinned_to_the_figures_width() {
    let rows = 8_601;
    let d = FlightData::parse(&climb(rows)).unwrap();
    let svg = time_plots::euler(&d).unwrap();
    let longest = polylines(&svg)
        .into_iter()
        .map(|l| l.2.len())
        .max()
        .unwrap();
    assert!(
        (900..=4 * thin::COLUMNS).contains(&longest),
        "{longest} points from {rows} rows"
    );
}

#[test]
fn figure_7_has_its_angles_or_says_which_columns_it_lacks() {
    let d = FlightData::parse(&climb(51)).unwrap();
    let svg = time_plots::angles(&d).unwrap();
    let text = texts(&svg);
    assert!(
        text.iter()
            .any(|t| t == "no body velocity columns (u_mps, v_mps, w_mps)"),
        "{text:?}"
    );
    // With body velocities: α and β lines, and no note.
    let csv = log(51, &BODY_VELOCITY, |c, t| match c {
        "t_s" => t,
        "u_mps" | "vx_mps" => 5.0,
        "w_mps" => -0.5,
        _ => 0.0,
    });
    let svg = time_plots::angles(&FlightData::parse(&csv).unwrap()).unwrap();
    let text = texts(&svg);
    assert!(text.iter().any(|t| t == "angle of attack α"));
    assert!(!text.iter().any(|t| t.starts_with("no body velocity")));
    // α = atan(0.5/5) = 5.71° throughout, β 0: the axis spans them (ticks to 5°, not 7°).
    let aero = &text[text
        .iter()
        .position(|t| t == "aerodynamic angles, °")
        .unwrap()..];
    assert!(aero.iter().any(|t| t == "5.0"), "{aero:?}");
    assert!(!aero.iter().any(|t| t == "7.0" || t == "-1.0"), "{aero:?}");
}

#[test]
fn figure_8_draws_the_track_in_four_views_with_its_box() {
    let d = FlightData::parse(&climb(51)).unwrap();
    let svg = trajectory::trajectory(&d).unwrap();
    let tracks: Vec<_> = polylines(&svg)
        .into_iter()
        .filter(|l| l.0 == hex(LINE) && l.1 == "2")
        .collect();
    let counts: Vec<usize> = tracks.iter().map(|l| l.2.len()).collect();
    // The 3-D view and its legend's mark, the plan view, two elevations (every one of the 51
    // points moves visibly).
    assert_eq!(counts, vec![51, 2, 51, 51, 51], "{counts:?}");
    let text = texts(&svg);
    for label in ["x, m", "y, m", "z (up), m", "Plan view (from above)", "10"] {
        assert!(text.iter().any(|t| t == label), "{label} in {text:?}");
    }
    // No setpoint columns: no setpoint in the legend.
    assert!(!text.iter().any(|t| t == "setpoint"));

    // matplotlib's default view: z straight up, x to the right and down (towards the viewer),
    // y to the right and up (away), by cos/sin of 60° and sin 30°.
    let close =
        |(a, b): (f64, f64), (c, d): (f64, f64)| (a - c).abs() < 1e-12 && (b - d).abs() < 1e-12;
    let (s60, c60) = 60f64.to_radians().sin_cos();
    assert!(close(
        project([0.0, 0.0, 1.0]),
        (0.0, 30f64.to_radians().cos())
    ));
    assert!(close(project([1.0, 0.0, 0.0]), (s60, -0.5 * c60)));
    assert!(close(project([0.0, 1.0, 0.0]), (c60, 0.5 * s60)));
    assert_eq!(ticks(0.0, 10.0, 5), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
    assert_eq!(ticks(-0.3, 0.3, 5), vec![-0.2, 0.0, 0.2]);
}

#[test]
fn the_overview_puts_the_mass_on_an_axis_of_its_own() {
    let d = FlightData::parse(&climb(51)).unwrap();
    let svg = time_plots::overview(&d).unwrap();
    let text = texts(&svg);
    for label in [
        "position, m",
        "rotor speed, rad/s",
        "thrust, N",
        "mass, kg",
        "ω4",
    ] {
        assert!(text.iter().any(|t| t == label), "{label} in {text:?}");
    }
    let mass: Vec<usize> = polylines(&svg)
        .into_iter()
        .filter(|l| l.0 == hex(WALL))
        .map(|l| l.2.len())
        .collect();
    // y's position and ω2 (flat) and the mass share the second colour: all from 51 rows.
    assert!(mass.iter().filter(|&&n| n == 51).count() >= 3, "{mass:?}");
}

#[test]
fn the_files_and_the_page_follow_from_the_log_alone() {
    let page = Page {
        title: "Scenario <paper>".into(),
        description: "a & b".into(),
        summary: "  completed  yes\n".into(),
    };
    let csv = climb(51);
    let files = render(&csv, &page).unwrap();
    let names: Vec<&str> = files.iter().map(|f| f.0).collect();
    assert_eq!(names, file_names());
    assert_eq!(
        names,
        [
            "fig6_euler.svg",
            "fig7_angles.svg",
            "fig8_trajectory.svg",
            "overview.svg",
            "index.html"
        ]
    );
    assert_eq!(render(&csv, &page).unwrap(), files, "same log, same bytes");
    let html = &files[4].1;
    assert!(html.contains("<h1>Scenario &lt;paper&gt;</h1>"), "{html}");
    assert!(html.contains("<p>a &amp; b</p>"));
    assert!(html.contains("<pre>  completed  yes</pre>"));
    assert!(html.contains("<a href=\"flight.csv\">"));
    for f in &names[..4] {
        assert!(html.contains(&format!("<img src=\"{f}\"")), "{f}");
    }

    let dir = tempfile::tempdir().unwrap();
    let missing = write_dir(dir.path(), &page).unwrap_err();
    assert!(
        missing.starts_with(&format!("{}: cannot read", dir.path().join(CSV).display())),
        "{missing}"
    );
    std::fs::write(dir.path().join(CSV), "t_s\n0\n").unwrap();
    let bad = write_dir(dir.path(), &page).unwrap_err();
    assert_eq!(
        bad,
        format!(
            "{}: flight.csv: missing the column `x_m`",
            dir.path().display()
        )
    );
    std::fs::write(dir.path().join(CSV), &csv).unwrap();
    let written = write_dir(dir.path(), &page).unwrap();
    assert_eq!(written.last(), Some(&dir.path().join(INDEX_HTML)));
    for (name, text) in &files {
        assert_eq!(
            &std::fs::read_to_string(dir.path().join(name)).unwrap(),
            text
        );
    }
}
