//! The aiming camera fed from a running vehicle (`sim::camera_view::snapshot`): the HUD shows
//! the autopilot's mode, altitude and heading, the launcher's own state and refusing
//! interlock, and the scorer's impact of a rocket fired now; the picture shows the rounds
//! that left.
mod common;

use common::gcs::Gcs;
use firedrone_sitl::camera::{Renderer, Site};
use firedrone_sitl::sim::camera_view::snapshot;

/// The dialect's MAV_CMD_DO_FIRE_ROCKET and MAV_CMD_DO_ARM_LAUNCHER, and the results.
const FIRE: u16 = 50000;
const ARM_LAUNCHER: u16 = 50001;
const ACCEPTED: u8 = 0;
const DENIED: u8 = 2;

#[test]
fn the_hud_shows_the_launchers_interlock_and_the_scorers_impact() {
    let mut g = Gcs::airborne(32.0);
    let facade = common::window_north(3.0, 32.1);
    let here = g.position();
    g.vehicle.set_site(Some(Site {
        facade,
        launch_point: here,
    }));

    let safe = snapshot(&g.vehicle);
    assert_eq!(safe.hud.mode, "GUIDED");
    assert!(
        (safe.hud.altitude_m - 32.0).abs() < 0.2,
        "{}",
        safe.hud.altitude_m
    );
    let heading = safe.hud.heading_deg;
    assert!(!(1.0..=359.0).contains(&heading), "facing north: {heading}");
    assert!(!safe.hud.launcher_armed);
    assert_eq!(safe.hud.rounds_left, 1);
    assert_eq!(safe.hud.interlock.as_deref(), Some("LAUNCHER SAFE"));
    // What the HUD says is what a fire gets.
    assert_eq!(g.command_id(FIRE, [0.0; 7], 0), DENIED);

    assert_eq!(
        g.command_id(ARM_LAUNCHER, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], 0),
        ACCEPTED
    );
    g.run(1.0);
    let ready = snapshot(&g.vehicle);
    assert!(ready.hud.launcher_armed);
    assert_eq!(ready.hud.interlock, None, "steady, armed and loaded");
    let predicted = ready.hud.predicted_impact.expect("the window is 3 m ahead");
    assert!(
        (predicted - facade.window_centre).norm() < 0.5,
        "aimed at the window: {predicted:?}"
    );

    assert_eq!(g.command_id(FIRE, [0.0; 7], 0), ACCEPTED);
    let struck = g.vehicle.last_impact().expect("scored").point;
    assert!(
        (struck - predicted).norm() < 0.02,
        "predicted {predicted:?}, struck {struck:?}"
    );
    g.run(0.5);
    let after = snapshot(&g.vehicle);
    assert_eq!(after.hud.rounds_left, 0);
    assert_eq!(after.hud.interlock.as_deref(), Some("LAUNCHER SAFE"));
    assert_eq!(after.hud.predicted_impact, None, "nothing left to fire");
    assert_eq!(after.launches.len(), 1, "the round that left is drawn");
    assert_eq!(after.impacts.len(), 1, "and where it went");

    // The renderer measures the range to the wall itself, along the tube.
    let site = g.vehicle.site().expect("a site");
    let renderer = Renderer::new(&site, g.vehicle.config().camera).unwrap();
    let range = renderer.boresight(&ready).range_m.expect("the wall ahead");
    assert!((range - 3.0).abs() < 0.3, "range {range}");
}
