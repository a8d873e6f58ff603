//! Sweeps that explain themselves (issue 19): a varied parameter that cannot act in the
//! scenario's world is refused before anything flies; rows that all came out the same are
//! reported; a `not_fired` row says why; nothing varied draws no hit-rate chart; `--run I`
//! flies one row again alone, byte for byte.
//!
//! Flights are short (a hover at 10 m, a shot at a window 3 m away, 12 s at most).

#[path = "support/hover_shot.rs"]
mod hover_shot;

use std::path::Path;
use std::process::Command;

use hover_shot::{DEFAULT_WORLD, PAPER_WORLD, scenario};

use firedrone_sitl::startup::{SweepArgs, plan_sweep};
use firedrone_sitl::sweep::{Plan, RunResult, fly_runs, parse_csv, write_dir};

fn plan(file: &Path, runs: u64, vary: &[&str]) -> Result<Plan, String> {
    let vary: Vec<String> = vary.iter().map(|s| s.to_string()).collect();
    Plan::new(
        "hover-shot.toml",
        file,
        &[],
        Some(runs),
        Some(3),
        &vary,
        None,
    )
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_firedrone-sitl"))
}

#[test]
fn a_wind_sweep_on_paper_is_refused_with_the_reason_and_the_fix() {
    let args = |scenario: &str, vary: &[&str]| SweepArgs {
        scenario: scenario.into(),
        runs: Some(4),
        vary: vary.iter().map(|s| s.to_string()).collect(),
        ..Default::default()
    };
    let err = plan_sweep(&args("paper", &["SIM_WIND_SPD=uniform:0:10"]))
        .expect_err("a wind sweep on paper must be refused");
    for part in [
        "--vary SIM_WIND_SPD=uniform:0:10: SIM_WIND_SPD cannot act in scenario paper",
        "no drag on the airframe or the rocket",
        "SIM_DRAG = 0 from builtin:params/paper-exact.toml",
        "FD_RKT_DRAG = 0 from builtin:params/paper-exact.toml",
        "paper-wind",
        "--params",
    ] {
        assert!(err.contains(part), "`{part}` not in: {err}");
    }
    // Every wind parameter, by either name.
    let err = plan_sweep(&args("paper", &["wind.turbulence_mps=values:0,2"])).unwrap_err();
    assert!(err.contains("wind.turbulence_mps cannot act"), "{err}");
    // A world with drag: the same sweep plans.
    assert!(plan_sweep(&args("paper-wind", &["SIM_WIND_SPD=uniform:0:10"])).is_ok());
    // Drag varied alongside: the wind can act in the runs with drag.
    assert!(
        plan_sweep(&args(
            "paper",
            &["SIM_WIND_SPD=uniform:0:10", "SIM_DRAG=values:0,0.5"]
        ))
        .is_ok()
    );
    // Drag set by a scheduled event: the wind acts from then on.
    let tmp = tempfile::tempdir().unwrap();
    let evented = scenario(
        tmp.path(),
        PAPER_WORLD,
        "[[events]]\nat_s = 1.0\nset = { FD_RKT_DRAG = 0.02 }\n",
    );
    assert!(plan(&evented, 2, &["SIM_WIND_SPD=uniform:0:10"]).is_ok());

    // The binary: exit 2, the reason on stderr, nothing flown or written.
    let out_dir = tmp.path().join("refused");
    let out = bin()
        .args([
            "sweep",
            "paper",
            "--vary",
            "SIM_WIND_SPD=uniform:0:10",
            "--out",
        ])
        .arg(&out_dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("SIM_WIND_SPD cannot act in scenario paper"),
        "{stderr}"
    );
    assert!(!out_dir.exists());
}

#[test]
fn identical_rows_are_reported_in_the_summary_and_on_stderr() {
    let tmp = tempfile::tempdir().unwrap();
    // LNCH_RNG_MAX is the launcher's MAVLink-command interlock; the scenario's operator fires
    // by steadiness alone, and the paper's world has no noise: every row is the same.
    let file = scenario(tmp.path(), PAPER_WORLD, "");
    let out_dir = tmp.path().join("same");
    let out = bin()
        .arg("sweep")
        .arg(&file)
        .args(["--runs", "3", "--vary", "LNCH_RNG_MAX=values:0,100,500"])
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let warning = "every one of the 3 runs came out identical";
    assert!(stderr.contains(&format!("warning: {warning}")), "{stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains(warning), "{stdout}");
    let json = std::fs::read_to_string(out_dir.join("summary.json")).unwrap();
    assert!(json.contains("\"identical_rows\": true"), "{json}");
    let csv = std::fs::read_to_string(out_dir.join("runs.csv")).unwrap();
    let rows = parse_csv(&["LNCH_RNG_MAX".to_string()], &csv).unwrap();
    assert_eq!(rows.len(), 3);
    assert!(rows.iter().all(|r| r.result == RunResult::ThroughWindow));
    assert!(rows[0].same_outcome(&rows[2]) && rows[0].values != rows[2].values);
}

#[test]
fn a_not_fired_row_says_why_and_differing_rows_are_not_flagged() {
    let tmp = tempfile::tempdir().unwrap();
    // A uniform 20 m/s wind: the vehicle leans into it past LNCH_MAX_TILT and never fires.
    let file = scenario(
        tmp.path(),
        DEFAULT_WORLD,
        "[[events]]\nat_s = 0.0\nset = { SIM_WIND_T = 1 }\n",
    );
    let p = plan(&file, 2, &["SIM_WIND_SPD=values:0,20"]).unwrap();
    let rows = fly_runs(&p.prepared, &p.runs, 2, &|_| {});
    assert_ne!(rows[0].result, RunResult::NotFired, "{:?}", rows[0]);
    assert_eq!(rows[0].not_fired_reason, "");
    let windy = &rows[1];
    assert_eq!(windy.result, RunResult::NotFired, "{windy:?}");
    let why = &windy.not_fired_reason;
    // The fire step starts after the 2 s hold and waits until the 12 s run ends.
    assert!(
        why.starts_with(
            "no steady moment in 10.0 s at the fire step (max_duration_s 12 s ran out): at best "
        ),
        "{why}"
    );
    assert!(
        why.contains("(LNCH_MAX_TILT 10.0)") || why.contains("(LNCH_MAX_SPD"),
        "{why}"
    );
    let summary = write_dir(&tmp.path().join("out"), &p.meta, &rows).unwrap();
    assert!(!summary.identical);
    let csv = std::fs::read_to_string(tmp.path().join("out/runs.csv")).unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with(",error,not_fired_reason")
    );
    let back = parse_csv(&p.prepared.names(), &csv).unwrap();
    assert_eq!(&back[1].not_fired_reason, why);
}

#[test]
fn nothing_varied_draws_no_hit_rate_chart() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario(tmp.path(), PAPER_WORLD, "");
    let p = plan(&file, 1, &[]).unwrap();
    let rows = fly_runs(&p.prepared, &p.runs, 1, &|_| {});
    let out = tmp.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    // One left from an earlier sweep into the same folder goes too.
    std::fs::write(out.join("hit_rate.svg"), "<svg/>").unwrap();
    let summary = write_dir(&out, &p.meta, &rows).unwrap();
    assert!(!out.join("hit_rate.svg").exists());
    assert!(out.join("impacts.svg").exists() && out.join("runs.csv").exists());
    assert_eq!(summary.hit_rate(), Some(1.0));
    // One run, nothing varied: not "identical".
    assert!(!summary.identical);
}

#[test]
fn run_i_flies_one_row_again_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario(tmp.path(), DEFAULT_WORLD, "");
    let sweep = |extra: &[&str], out: &Path| {
        let out = bin()
            .arg("sweep")
            .arg(&file)
            .args([
                "--runs",
                "3",
                "--seed",
                "9",
                "--vary",
                "SIM_WIND_SPD=uniform:0:6",
            ])
            .args(extra)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let whole = tmp.path().join("whole");
    sweep(&["--threads", "2"], &whole);
    let one = tmp.path().join("one");
    let stdout = sweep(&["--run", "1"], &one);
    assert!(stdout.contains("run 1 of 3"), "{stdout}");
    let runs = std::fs::read_to_string(whole.join("runs.csv")).unwrap();
    let lines: Vec<&str> = runs.lines().collect();
    assert_eq!(lines.len(), 4);
    assert_eq!(
        std::fs::read_to_string(one.join("run.csv")).unwrap(),
        format!("{}\n{}\n", lines[0], lines[2])
    );
    // The flight log: a row every 10 ms over the flight (sim_s of the row, the last column
    // but two).
    let log = std::fs::read_to_string(one.join("flight.csv")).unwrap();
    let sim_s: f64 = lines[2].split(',').rev().nth(2).unwrap().parse().unwrap();
    let rows = log.lines().count() - 1;
    assert!(
        (rows as f64 - sim_s * 100.0).abs() <= 2.0,
        "{rows} log rows for {sim_s} s"
    );
    // Its figures, drawn from that log, and the page showing them.
    for figure in [
        "fig6_euler.svg",
        "fig7_angles.svg",
        "fig8_trajectory.svg",
        "overview.svg",
    ] {
        let svg = std::fs::read_to_string(one.join(figure)).unwrap();
        assert!(
            svg.contains("<polyline") || svg.contains("<path"),
            "{figure}"
        );
    }
    let index = std::fs::read_to_string(one.join("index.html")).unwrap();
    assert!(index.contains("Sweep run 1"), "{index}");
    // Out of the sweep's runs: refused.
    let out = bin()
        .arg("sweep")
        .arg(&file)
        .args(["--runs", "3", "--run", "3", "--out"])
        .arg(tmp.path().join("past"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
