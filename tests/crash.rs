//! Issue 20's crash: a vehicle whose motor dies at 30 m is wrecked on impact, the GCS hears
//! ArduPilot SITL's "SIM Hit ground at X m/s" and ArduCopter's "Crash: Disarming" within 5 s,
//! nothing is NaN, and a reboot brings back an intact vehicle at home. A normal LAND is no
//! wreck.

#[macro_use]
mod common;

use common::gcs::Gcs;
use firedrone_sitl::dynamics::{WreckCause, tilt_of};
use firedrone_sitl::mavlink::dialect::MavCmd;

const GUIDED: u32 = 4;
const LAND: u32 = 9;

/// Airborne and steady at `alt` m in GUIDED, with the texts so far taken.
fn hovering(alt: f32) -> Gcs {
    let mut g = Gcs::real_world();
    g.run(2.0);
    g.set_mode(GUIDED);
    g.arm();
    g.command(
        MavCmd::MAV_CMD_NAV_TAKEOFF,
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, alt],
    );
    g.run_until(60.0, |v| {
        (v.world().truth().position.z + f64::from(alt)).abs() < 0.3
    })
    .expect("reached the take-off altitude");
    g.run(3.0);
    g.take();
    g
}

/// Runs `seconds` in 0.1 s slices; the texts heard, each with when (s from now).
fn texts_over(g: &mut Gcs, seconds: f64) -> Vec<(f64, String)> {
    let mut heard = Vec::new();
    for i in 0..(seconds * 10.0).round() as usize {
        g.run(0.1);
        let t = (i + 1) as f64 * 0.1;
        heard.extend(Gcs::status_texts(&g.take()).into_iter().map(|s| (t, s)));
        let s = g.vehicle.world().truth();
        assert!(
            s.position
                .iter()
                .chain(s.velocity.iter())
                .all(|x| x.is_finite()),
            "NaN at {t} s: {s:?}"
        );
    }
    heard
}

fn when(heard: &[(f64, String)], prefix: &str) -> Option<f64> {
    heard
        .iter()
        .find(|(_, s)| s.starts_with(prefix))
        .map(|h| h.0)
}

#[test]
fn a_dead_motor_at_30_m_wrecks_it_and_the_crash_check_disarms_it_within_5_s() {
    let mut g = hovering(30.0);
    assert!(g.set_param("SIM_ENGINE_MUL", 0.0));
    assert!(g.set_param("SIM_ENGINE_FAIL", 1.0));
    let heard = texts_over(&mut g, 12.0);
    println!("{heard:?}");
    let plant = g.vehicle.world().plant();
    let wreck = plant.wreck().expect("wrecked");
    assert_eq!(wreck.cause, WreckCause::HitTooHard, "{wreck:?}");
    let impact = wreck.touchdown.expect("a touchdown").descent_speed;
    assert!(impact > 10.0, "{impact} m/s from 30 m");
    let hit = when(&heard, "SIM Hit ground at ").expect("the hit is heard");
    let said = format!("SIM Hit ground at {impact:.6} m/s");
    assert!(heard.iter().any(|(_, s)| *s == said), "{said} in {heard:?}");
    let disarmed = when(&heard, "Crash: Disarming").expect("the crash check disarmed it");
    println!(
        "hit at {impact:.2} m/s, {hit:.1} s after the failure; disarmed {:.1} s later",
        disarmed - hit
    );
    assert!(disarmed > hit && disarmed - hit <= 5.0, "{hit} {disarmed}");
    assert!(!g.vehicle.autopilot().is_armed());
    // It lies on its side, still, its motors stopped by the disarm.
    let s = g.vehicle.world().truth();
    assert!((tilt_of(&s.attitude).to_degrees() - 90.0).abs() < 1.0);
    assert_eq!(s.position.z, 0.0);
    let rotors = g.vehicle.world().plant().state().rotor_speed;
    assert!(rotors.max() < 1.0, "{rotors:?}");
    // A reboot brings back an intact vehicle at home.
    g.vehicle = g.vehicle.rebooted().unwrap();
    let plant = g.vehicle.world().plant();
    assert!(!plant.crashed());
    assert_eq!(plant.state().position, nalgebra::Vector3::zeros());
    assert!(tilt_of(&plant.state().attitude) < 1e-9);
}

#[test]
fn a_normal_land_is_no_wreck() {
    let mut g = hovering(10.0);
    g.set_mode(LAND);
    let heard = texts_over(&mut g, 40.0);
    println!("{heard:?}");
    let plant = g.vehicle.world().plant();
    assert!(!plant.crashed(), "{:?}", plant.wreck());
    let td = *plant.last_touchdown().expect("landed");
    assert!(td.descent_speed < 1.0, "{td:?}");
    let said = format!("SIM Hit ground at {:.6} m/s", td.descent_speed);
    assert!(heard.iter().any(|(_, s)| *s == said), "{said} in {heard:?}");
    assert_eq!(
        plant.touchdowns(),
        1,
        "one touchdown, however long it stands"
    );
    assert!(when(&heard, "Crash").is_none(), "{heard:?}");
    assert!(!g.vehicle.autopilot().is_armed(), "LAND disarms: {heard:?}");
}
