//! What a user without the repository gets: `scenario` writes its figures and index.html beside
//! flight.csv. Every command runs in an empty folder.

use std::path::Path;
use std::process::{Command, Output};

use firedrone_sitl::figures::{self, FlightData, Page};
use firedrone_sitl::sim::scenario::Scenario;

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
        description: Scenario::load(Path::new("builtin:params/scenarios/paper.toml"))
            .unwrap()
            .description,
        summary: text(&result.stdout)
            .split("  wall time")
            .next()
            .unwrap()
            .to_string(),
    };
    let again = figures::render(&csv, &page).unwrap();
    assert_eq!(again.last().unwrap().1, html);
}
