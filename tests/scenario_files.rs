//! What a user without the repository gets: `scenario` writes its figures and index.html beside
//! flight.csv, the shipped files are listed and printed in a form that runs anywhere, a copied
//! shipped scenario's include is refused naming the fix, and `check-params` checks an overlay
//! alone. Every command runs in an empty folder.

use std::path::Path;
use std::process::{Command, Output};

use firedrone_sitl::builtin;
use firedrone_sitl::figures::{self, FlightData, Page};

/// The binary, run in `dir`.
fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_firedrone-sitl"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `svg`'s polylines' point counts, where the polyline's stroke is `stroke`.
fn point_counts(svg: &str, stroke: &str) -> Vec<usize> {
    svg.split("<polyline")
        .skip(1)
        .filter(|tag| tag.contains(&format!("stroke=\"{stroke}\"")))
        .filter_map(|tag| {
            let points = tag.split_once("points=\"")?.1.split_once('"')?.0;
            Some(points.split_whitespace().count())
        })
        .collect()
}

#[test]
fn a_scenario_writes_its_figures_and_a_page_in_an_empty_folder() {
    let dir = tempfile::tempdir().unwrap();
    let result = run(dir.path(), &["scenario", "paper", "--out", "out"]);
    let stdout = text(&result.stdout);
    assert!(result.status.success(), "{stdout}{}", text(&result.stderr));
    assert!(
        stdout.contains("  figures                 out/index.html\n"),
        "{stdout}"
    );
    let out = dir.path().join("out");
    let mut written: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    written.sort();
    assert_eq!(
        written,
        [
            "fig6_euler.svg",
            "fig7_angles.svg",
            "fig8_trajectory.svg",
            "flight.csv",
            "index.html",
            "overview.svg"
        ]
    );

    // The figures are flight.csv's: drawn again from it, the same bytes.
    let csv = std::fs::read_to_string(out.join("flight.csv")).unwrap();
    let data = FlightData::parse(&csv).unwrap();
    let rows = data.len();
    assert!(rows > 8_000, "{rows} rows");
    // Fig. 7's aerodynamic angles and the setpoints need these; the simulator writes them.
    for column in ["u_mps", "v_mps", "w_mps", "x_sp_m", "yaw_sp_deg"] {
        assert_eq!(
            data.column(column).map(<[f64]>::len),
            Some(rows),
            "{column}"
        );
    }
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let summary = html
        .split_once("<pre>")
        .and_then(|(_, r)| r.split_once("</pre>"))
        .unwrap()
        .0;
    assert!(summary.contains("rocket"), "{summary}");
    let redrawn = figures::draw(&data).unwrap();
    for f in &redrawn {
        assert_eq!(
            std::fs::read_to_string(out.join(f.file)).unwrap(),
            f.svg,
            "{}",
            f.file
        );
        assert!(html.contains(&format!("<img src=\"{}\"", f.file)));
    }
    assert!(html.contains("<h1>Scenario paper</h1>"));

    // Fig. 6: the yaw line (the first colour) thinned from the log's rows to the figure's
    // width (at most four points a pixel column), on an axis over the log's 0…90° turn.
    let fig6 = &redrawn[0].svg;
    let yaw = point_counts(fig6, "#335599");
    assert_eq!(yaw.len(), 2, "the line and its legend mark: {yaw:?}");
    assert!(
        (1_000..=3_600).contains(&yaw[0]) && yaw[0] < rows,
        "{yaw:?}"
    );
    let turned = data.column("yaw_deg").unwrap();
    let max = turned.iter().copied().fold(f64::MIN, f64::max);
    assert!((89.0..=91.0).contains(&max), "yaw max {max}");
    assert!(fig6.contains(">\n90.0\n</text>") || fig6.contains(">90.0</text>"));

    // Fig. 8: the flown track in four views; the 3-D box's z ticks reach the 32 m climb.
    let fig8 = &redrawn[2].svg;
    let tracks = point_counts(fig8, "#335599");
    assert_eq!(tracks.len(), 5, "4 views and the legend's mark: {tracks:?}");
    assert_eq!(tracks[1], 2, "the 3-D view's legend mark: {tracks:?}");
    let views = [tracks[0], tracks[2], tracks[3], tracks[4]];
    assert!(views.iter().all(|&n| n > 100 && n < rows), "{tracks:?}");
    assert!(fig8.contains("30\n</text>") || fig8.contains(">30</text>"));

    // Drawn again with the same words: the page is the same too.
    let page = Page {
        title: "Scenario paper".into(),
        description: builtin::Shipped::Scenario.listed()[0].1.clone(),
        summary: text(&result.stdout)
            .split("  wall time")
            .next()
            .unwrap()
            .to_string(),
    };
    let again = figures::render(&csv, &page).unwrap();
    assert_eq!(again.last().unwrap().1, html);
}

#[test]
fn a_copied_shipped_scenario_names_the_fix_and_the_printed_one_runs_anywhere() {
    let dir = tempfile::tempdir().unwrap();
    let shipped = builtin::read(Path::new("builtin:params/scenarios/paper.toml")).unwrap();
    std::fs::write(dir.path().join("copy.toml"), shipped.as_ref()).unwrap();
    let copied = run(dir.path(), &["scenario", "copy.toml", "--out", "a"]);
    assert_eq!(copied.status.code(), Some(2));
    assert_eq!(
        text(&copied.stderr),
        "error: copy.toml: params: \"../firedrone.toml\": no such file (looked for \
         ../firedrone.toml); the shipped file of that name is \"builtin:params/firedrone.toml\": \
         write that to use the built-in copy (`firedrone-sitl scenario --print` prints a shipped \
         scenario with its paths so)\n"
    );
    assert!(!dir.path().join("a/flight.csv").exists());

    let printed = run(dir.path(), &["scenario", "--print", "paper"]);
    assert!(printed.status.success());
    std::fs::write(dir.path().join("mine.toml"), &printed.stdout).unwrap();
    let mine = run(dir.path(), &["scenario", "mine.toml", "--out", "b"]);
    assert!(mine.status.success(), "{}", text(&mine.stderr));
    let shipped_run = run(dir.path(), &["scenario", "paper", "--out", "c"]);
    assert!(shipped_run.status.success());
    let log = |d: &str| std::fs::read(dir.path().join(d).join("flight.csv")).unwrap();
    assert!(
        log("b") == log("c"),
        "the printed copy flies the shipped flight"
    );

    let nope = run(dir.path(), &["scenario", "--print", "nope"]);
    assert_eq!(nope.status.code(), Some(2));
    assert!(text(&nope.stderr).starts_with("error: nope: not a shipped scenario"));
}

#[test]
fn the_shipped_files_are_listed_and_help_shows_them() {
    let dir = tempfile::tempdir().unwrap();
    let list = run(dir.path(), &["scenario", "--list"]);
    assert!(list.status.success());
    assert_eq!(text(&list.stdout), builtin::listing());
    for line in [
        "  paper-wind            The paper's flight and shot in an 8 m/s crosswind from the south\n",
        "Shipped training tasks (`run --training NAME`",
        "  paper-windy-gps-loss  The paper's window shot in a 6 m/s gusty wind",
        "  builtin:params/firedrone.toml\n",
    ] {
        assert!(text(&list.stdout).contains(line), "{line}");
    }
    for args in [&["--help"][..], &["scenario", "--help"]] {
        let help = run(dir.path(), args);
        assert!(help.status.success());
        assert!(
            text(&help.stdout).contains("  paper-windy-gps-loss  "),
            "{args:?}: {}",
            text(&help.stdout)
        );
    }
    let neither = run(dir.path(), &["scenario"]);
    assert_eq!(neither.status.code(), Some(2));
    assert!(
        text(&neither.stderr).contains("<NAME|FILE>"),
        "{}",
        text(&neither.stderr)
    );
}

#[test]
fn check_params_lays_a_partial_overlay_over_the_built_in_base() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("ok.toml"), "[wind]\nspeed_mps = 3.5\n").unwrap();
    let checked = run(dir.path(), &["check-params", "ok.toml"]);
    let stdout = text(&checked.stdout);
    assert!(checked.status.success(), "{}", text(&checked.stderr));
    let line = |key: &str| {
        stdout
            .lines()
            .find(|l| l.starts_with(&format!("{key} ")))
            .unwrap_or_else(|| panic!("{key} in {stdout}"))
            .split_whitespace()
            .collect::<Vec<_>>()
    };
    assert_eq!(
        line("wind.speed_mps"),
        ["wind.speed_mps", "3.5", "m/s", "ok.toml"]
    );
    assert_eq!(line("airframe.mass_kg")[3], "builtin:params/firedrone.toml");
    // An out-of-range value in the overlay is still refused, naming it.
    std::fs::write(dir.path().join("bad.toml"), "[wind]\nspeed_mps = -1\n").unwrap();
    let bad = run(dir.path(), &["check-params", "bad.toml"]);
    assert_eq!(bad.status.code(), Some(2));
    let stderr = text(&bad.stderr);
    assert!(
        stderr.contains("bad.toml") && stderr.contains("wind.speed_mps"),
        "{stderr}"
    );
}
