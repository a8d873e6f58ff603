//! The README's wind table, flown: the default world (body drag, sensors, estimator) holding
//! at 32 m in GUIDED, wind from the south uniform with height, at 0, 4, 8 and 12 m/s with
//! SIM_WIND_TURB 0, 1 and 2 m/s. Prints the table (`--nocapture`) and asserts its shape.

mod common;

use common::gcs::Gcs;
use firedrone_sitl::mavlink::dialect::*;

struct Row {
    speed: f32,
    turb: f32,
    rms: f64,
    max: f64,
    lean: f64,
}

fn fly(speed: f32, turb: f32) -> Row {
    let mut g = Gcs::real_world();
    for (name, v) in [
        ("SIM_SEED", 7.0),
        ("SIM_WIND_T", 1.0),
        ("SIM_WIND_DIR", 180.0),
        ("SIM_WIND_SPD", speed),
        ("SIM_WIND_TURB", turb),
    ] {
        assert!(g.set_param(name, v), "{name}");
    }
    g.run(2.0);
    assert_eq!(g.set_mode(4), MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(g.arm(), MavResult::MAV_RESULT_ACCEPTED);
    g.command(
        MavCmd::MAV_CMD_NAV_TAKEOFF,
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 32.0],
    );
    g.run(40.0); // climb and settle
    let target = nalgebra::Vector3::new(0.0, 0.0, -32.0);
    let (mut sum, mut max, mut lean, mut n) = (0.0, 0.0f64, 0.0, 0);
    for _ in 0..600 {
        g.run(0.1);
        let s = g.vehicle.world().truth();
        let e = (s.position - target).norm();
        sum += e * e;
        max = max.max(e);
        lean += (s.attitude * nalgebra::Vector3::z())
            .z
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees();
        n += 1;
    }
    g.take();
    assert!(
        g.vehicle.autopilot().is_armed(),
        "{speed} m/s, turbulence {turb}"
    );
    Row {
        speed,
        turb,
        rms: (sum / n as f64).sqrt(),
        max,
        lean: lean / n as f64,
    }
}

#[test]
fn hold_error_and_lean_against_wind_and_turbulence() {
    let mut rows = Vec::new();
    for speed in [0.0, 4.0, 8.0, 12.0] {
        for turb in [0.0, 1.0, 2.0] {
            rows.push(fly(speed, turb));
        }
    }
    println!(
        "| wind (m/s) | turbulence σ_w (m/s) | hold error RMS (m) | hold error max (m) | mean lean (°) |"
    );
    println!("|---|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {} | {:.3} | {:.3} | {:.1} |",
            r.speed, r.turb, r.rms, r.max, r.lean
        );
    }
    let at = |s: f32, t: f32| rows.iter().find(|r| r.speed == s && r.turb == t).unwrap();
    // Still air holds to centimetres; steady wind costs little; turbulence costs more.
    assert!(at(0.0, 0.0).max < 0.2, "{}", at(0.0, 0.0).max);
    assert!(at(8.0, 0.0).max < 0.5, "{}", at(8.0, 0.0).max);
    assert!(at(8.0, 2.0).rms > at(8.0, 0.0).rms, "turbulence adds error");
    // The lean follows the drag: about 7.5° at 8 m/s, more at 12, little at 4.
    assert!(
        (5.0..=15.0).contains(&at(8.0, 0.0).lean),
        "{}",
        at(8.0, 0.0).lean
    );
    assert!(at(12.0, 0.0).lean > at(8.0, 0.0).lean && at(8.0, 0.0).lean > at(4.0, 0.0).lean);
    assert!(at(0.0, 0.0).lean < 0.5);
    // Even the roughest case stays within a couple of metres.
    assert!(at(12.0, 2.0).max < 3.0, "{}", at(12.0, 2.0).max);
}
