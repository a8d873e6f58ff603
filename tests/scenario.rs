//! The paper's scenario, headless, through the library and through the binary.

mod common;

use std::process::Command;

use common::repo_path;
use firedrone_sitl::sim::scenario::{Scenario, run};
use firedrone_sitl::sim::{COLUMNS, FlightLog};

fn paper() -> Scenario {
    Scenario::load(&repo_path("params/scenarios/paper.toml")).expect("paper scenario loads")
}

fn fly_to_csv(s: &Scenario) -> (firedrone_sitl::sim::scenario::Summary, Vec<u8>) {
    let params = s.param_set(&[]).unwrap();
    let mut log = FlightLog::new(Vec::new()).unwrap();
    let summary = run(s, &params, Some(&mut log)).unwrap();
    (summary, log.finish().unwrap())
}

#[test]
fn paper_scenario_reaches_the_launch_point_within_tilt_limits() {
    let (summary, csv) = fly_to_csv(&paper());
    println!("{}", summary.render());
    assert!(summary.completed);
    let reached = summary
        .launch_point_reached_s
        .expect("reached the launch point");
    assert!(reached < 30.0, "reached at {reached} s");
    assert!(summary.overshoot_m.unwrap() <= 0.5);
    assert!(
        summary.hold_error_m.unwrap() <= 0.1,
        "hold error {:?}",
        summary.hold_error_m
    );
    assert!(summary.max_abs_roll_deg < 30.0 && summary.max_abs_pitch_deg < 30.0);
    assert!(summary.max_tilt_deg < 30.0);
    assert_eq!(summary.yaw_turn_s.len(), 1);
    // LAND_SPEED is 0.5 m/s: the vehicle touches down at that speed, not harder, not hovering.
    let touchdown = summary.touchdown_speed_mps.expect("touched down");
    assert!(
        (0.4..=0.6).contains(&touchdown),
        "touchdown {touchdown} m/s"
    );

    // The log: header, one row per 10 ms, ends on the ground facing the target.
    let text = String::from_utf8(csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), COLUMNS.join(","));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let col = |name: &str| COLUMNS.iter().position(|c| *c == name).unwrap();
    assert!(rows.iter().all(|r| r.len() == COLUMNS.len()));
    for pair in rows.windows(2) {
        assert!((pair[1][col("t_s")] - pair[0][col("t_s")] - 0.01).abs() < 1e-9);
    }
    let expected_rows = (summary.duration_s / 0.01).round() as usize;
    assert!(
        (rows.len() as i64 - expected_rows as i64).abs() <= 1,
        "{} rows for {} s",
        rows.len(),
        summary.duration_s
    );
    let top = rows.iter().map(|r| r[col("z_m")]).fold(f64::MIN, f64::max);
    assert!((top - 32.0).abs() < 0.5, "top {top}");
    let last = rows.last().unwrap();
    assert!(
        last[col("z_m")].abs() < 1e-6,
        "ends on the ground: {}",
        last[col("z_m")]
    );
    assert!(
        (last[col("yaw_deg")] - 90.0).abs() < 1.5,
        "faces the target: {}",
        last[col("yaw_deg")]
    );
    assert!(
        rows.iter()
            .all(|r| r[col("roll_deg")].abs() < 30.0 && r[col("pitch_deg")].abs() < 30.0)
    );
    // The launch: 7.34 kg before, 5.94 kg after, and the transient within the limits.
    let launch = summary.launch.as_ref().expect("fired");
    assert!((rows[0][col("mass_kg")] - 7.34).abs() < 1e-9);
    assert!((last[col("mass_kg")] - 5.94).abs() < 1e-9);
    let before: Vec<_> = rows
        .iter()
        .filter(|r| r[col("t_s")] < launch.time_s - 1e-6)
        .collect();
    assert!(
        before
            .iter()
            .all(|r| (r[col("mass_kg")] - 7.34).abs() < 1e-9)
    );
    assert_eq!(
        launch.impact.outcome,
        firedrone_sitl::dynamics::Outcome::ThroughWindow
    );
    assert!(
        launch.altitude_excursion_m <= 0.3
            && launch.pitch_transient_deg <= 5.0
            && launch.recovered_s <= 3.0,
        "{launch:?}"
    );
}

#[test]
fn two_runs_give_byte_identical_logs() {
    let s = paper();
    let (_, a) = fly_to_csv(&s);
    let (_, b) = fly_to_csv(&s);
    assert!(a.len() > 100_000);
    assert!(a == b, "the logs differ");
}

#[test]
fn binary_writes_flight_csv_and_summary() {
    let out = tempfile::tempdir().unwrap();
    let result = Command::new(env!("CARGO_BIN_EXE_firedrone-sitl"))
        .args([
            "scenario",
            repo_path("params/scenarios/paper.toml").to_str().unwrap(),
            "--out",
        ])
        .arg(out.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(
        result.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&result.stderr)
    );
    for figure in [
        "launch point reached at",
        "overshoot",
        "max tilt",
        "hold error",
        "yaw turn",
    ] {
        assert!(
            stdout.contains(figure),
            "summary lacks `{figure}`:\n{stdout}"
        );
    }
    let csv = std::fs::read_to_string(out.path().join("flight.csv")).unwrap();
    assert!(csv.starts_with("t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,roll_deg,pitch_deg,yaw_deg,p_radps,q_radps,r_radps,w1_radps,w2_radps,w3_radps,w4_radps,thrust_n,mass_kg"));
}

#[test]
fn binary_refuses_a_bad_parameter_overlay_naming_file_key_and_value() {
    let dir = tempfile::tempdir().unwrap();
    let overlay = dir.path().join("bad.toml");
    std::fs::write(&overlay, "[airframe]\nixx_kgm2 = -0.1\n").unwrap();
    let result = Command::new(env!("CARGO_BIN_EXE_firedrone-sitl"))
        .args([
            "scenario",
            repo_path("params/scenarios/paper.toml").to_str().unwrap(),
            "--out",
        ])
        .arg(dir.path().join("out"))
        .arg("--params")
        .arg(&overlay)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2));
    assert!(
        stderr.contains("bad.toml")
            && stderr.contains("airframe.ixx_kgm2")
            && stderr.contains("-0.1"),
        "{stderr}"
    );
    assert!(
        !dir.path().join("out/flight.csv").exists(),
        "nothing starts on a bad file"
    );
}

#[test]
fn scenario_file_errors_name_the_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.toml");
    let text = std::fs::read_to_string(repo_path("params/scenarios/paper.toml")).unwrap();
    std::fs::write(
        &path,
        text.replace("max_duration_s = 240.0", "max_duration_s = -1.0"),
    )
    .unwrap();
    let err = Scenario::load(&path).unwrap_err().to_string();
    assert!(
        err.contains("s.toml") && err.contains("max_duration_s") && err.contains("-1"),
        "{err}"
    );
    std::fs::write(
        &path,
        text.replace("do = \"land\"", "do = \"loop_the_loop\""),
    )
    .unwrap();
    let err = Scenario::load(&path).unwrap_err().to_string();
    assert!(
        err.contains("s.toml") && err.contains("loop_the_loop"),
        "{err}"
    );
}

fn paper_wind() -> Scenario {
    Scenario::load(&repo_path("params/scenarios/paper-wind.toml")).expect("paper-wind loads")
}

#[test]
fn the_paper_shot_in_an_8_mps_crosswind_goes_through_the_window() {
    let s = paper_wind();
    assert_eq!(s.events.len(), 1);
    let (summary, csv) = fly_to_csv(&s);
    assert!(summary.completed, "{}", summary.render());
    let launch = summary.launch.as_ref().expect("fired");
    println!("{}", summary.render());
    assert_eq!(
        launch.impact.outcome,
        firedrone_sitl::dynamics::Outcome::ThroughWindow
    );
    // The lean into the wind shows in the log: roll beyond the paper's calm hover.
    assert!(
        summary.max_abs_roll_deg > 5.0,
        "{}",
        summary.max_abs_roll_deg
    );
    // Noise and turbulence are seeded: the same flight twice, byte for byte.
    let (_, again) = fly_to_csv(&s);
    assert!(csv == again, "two windy runs differ");
}

#[test]
fn scheduled_events_change_parameters_live_and_bad_ones_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("gps-loss.toml");
    let text = std::fs::read_to_string(repo_path("params/scenarios/paper-wind.toml")).unwrap();
    let text = text.replace(
        "params = [\"../firedrone.toml\"]",
        &format!(
            "params = [\"{}\"]",
            repo_path("params/firedrone.toml").display()
        ),
    );
    // A wind change by file key and, 20 s in, a GPS loss: the scenario's steps are not an
    // autopilot, so the flight goes on, but the estimate drifts from the truth without GPS.
    let events =
        "\n[[events]]\nat_s = 20.0\nset = { SIM_GPS1_ENABLE = 0, \"wind.speed_mps\" = 2.0 }\n";
    std::fs::write(&path, format!("{text}{events}")).unwrap();
    let s = Scenario::load(&path).unwrap();
    assert_eq!(s.events.len(), 2);
    let (summary, _) = fly_to_csv(&s);
    assert!(summary.duration_s > 20.0);
    for (bad, what) in [
        ("{ SIM_WIND_SPD = -3 }", "SIM_WIND_SPD"),
        ("{ NO_SUCH_PARAM = 1 }", "NO_SUCH_PARAM"),
        ("{ SIM_WIND_SPD = \"fast\" }", "fast"),
    ] {
        let broken = format!("{text}\n[[events]]\nat_s = 1.0\nset = {bad}\n");
        std::fs::write(&path, broken).unwrap();
        let err = Scenario::load(&path).unwrap_err().to_string();
        assert!(
            err.contains("gps-loss.toml") && err.contains("events[1]") && err.contains(what),
            "{err}"
        );
    }
}
