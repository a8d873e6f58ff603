//! The renderer on a plain site (a wall 3 m north, window 20 m up): sprites, marks, the HUD
//! switch, buffer reuse. The paper's site and the checks are in tests/camera.rs.

use nalgebra::{UnitQuaternion, Vector3};

use super::scene::tests::north_wall;
use super::*;
use crate::dynamics::{Outcome, Shot};
use crate::time::SimTime;

fn renderer(config: CameraConfig) -> Renderer {
    Renderer::new(&north_wall(), config).unwrap()
}

fn small() -> CameraConfig {
    CameraConfig {
        width_px: 320,
        height_px: 180,
        hud: false,
        ..CameraConfig::default()
    }
}

/// Level at the launch point, facing the wall (north).
fn facing_wall(t_s: f64) -> Snapshot {
    let mut s = Snapshot::new(
        SimTime::from_micros((t_s * 1e6) as u64),
        42,
        Vector3::new(0.0, 0.0, -20.0),
        UnitQuaternion::identity(),
    );
    s.tube_frd = Vector3::new(0.0, 0.0, 0.15);
    s
}

fn brightness(p: [u8; 3]) -> u32 {
    p.iter().map(|&c| u32::from(c)).sum()
}

fn at(image: &Image, p: ImagePoint) -> [u8; 3] {
    let (x, y) = p.pixel(image.width(), image.height()).expect("in frame");
    image.pixel(x, y).unwrap()
}

#[test]
fn the_rocket_shows_in_flight_and_is_gone_after_the_impact() {
    let r = renderer(small());
    let mut s = facing_wall(10.0);
    let shot = Shot {
        position: s.position + s.tube_frd,
        velocity: Vector3::new(40.0, 0.0, 0.0),
        drag_per_mass: 0.0,
        gravity: 9.80665,
        wind: Vector3::zeros(),
    };
    let empty = r.render(&s);
    s.launches.push(Launch {
        time: SimTime::from_micros(9_960_000),
        shot,
        length_m: 0.6,
    });
    let flying = r.render(&s);
    // 40 ms after the launch the rocket is 1.6 m out, about 1.35 m in front of the lens.
    let where_ = crate::dynamics::in_flight(&shot, &north_wall().facade, 0.04).unwrap();
    let p = r.pinhole(&s).project(&where_.position).unwrap();
    let (before, now) = (at(&empty, p), at(&flying, p));
    assert_ne!(before, now);
    assert!(
        now.iter().all(|&c| c > 120) && !is_fire_colour(now),
        "{now:?}"
    );
    // A second after the launch it has struck: nothing left of it (no impact listed).
    s.time = SimTime::from_micros(11_000_000);
    assert_eq!(r.render(&s), r.render(&facing_wall(11.0)));
}

#[test]
fn an_impact_flashes_then_leaves_a_scorch_on_the_wall() {
    let r = renderer(small());
    // On the wall 0.8 m right of the window (east), at its height.
    let point = Vector3::new(3.0, 1.4, -20.0);
    let impact = ImpactMark {
        time: SimTime::from_micros(5_000_000),
        point,
        outcome: Outcome::HitWall,
    };
    let with = |t_s: f64| {
        let mut s = facing_wall(t_s);
        s.impacts.push(impact);
        s
    };
    let p = r.pinhole(&facing_wall(5.1)).project(&point).unwrap();
    let plain = at(&r.render(&facing_wall(5.1)), p);
    let flash = at(&r.render(&with(5.1)), p);
    assert!(
        brightness(flash) > brightness(plain) + 150,
        "{plain:?} → {flash:?}"
    );
    assert!(!is_fire_colour(flash));
    // Long after: no flash, a dark mark.
    let scorch = at(&r.render(&with(30.0)), p);
    let wall = at(&r.render(&facing_wall(30.0)), p);
    assert!(
        brightness(scorch) * 3 < brightness(wall),
        "{wall:?} → {scorch:?}"
    );
    // Before the impact happened, nothing.
    assert_eq!(r.render(&with(4.0)), r.render(&facing_wall(4.0)));
}

#[test]
fn the_hud_is_switchable_and_marks_the_predicted_impact() {
    let plain = renderer(small());
    let hud = renderer(CameraConfig {
        hud: true,
        ..small()
    });
    let mut s = facing_wall(3.0);
    let predicted = Vector3::new(3.0, -0.4, -19.8);
    s.hud = HudData {
        mode: "GUIDED".into(),
        altitude_m: 20.0,
        heading_deg: 0.0,
        launcher_armed: true,
        rounds_left: 1,
        interlock: Some("TILT 12° > 10°".into()),
        predicted_impact: Some(predicted),
    };
    let (a, b) = (plain.render(&s), hud.render(&s));
    let changed = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.2 != q.2)
        .count();
    assert!(changed > 500, "{changed} pixels of HUD");
    let mark = hud.pinhole(&s).project(&predicted).unwrap();
    assert_eq!(
        at(&b, mark),
        [80, 220, 255],
        "the predicted-impact mark's centre"
    );
    let reticle = hud.reticle(&s).unwrap();
    assert_eq!(at(&b, reticle), [64, 255, 112], "the reticle's centre dot");
    // The range is the tube's laser: 3 m to the wall.
    let range = hud.boresight(&s).range_m.unwrap();
    assert!((range - 3.0).abs() < 1e-3, "{range}");
}

#[test]
fn render_into_reuses_the_buffer_and_equals_render() {
    let r = renderer(small());
    let s = facing_wall(1.0);
    let mut image = Image::new(2, 2);
    r.render_into(&s, &mut image);
    assert_eq!((image.width(), image.height()), (320, 180));
    assert_eq!(image, r.render(&s));
    let before = image.as_bytes().as_ptr();
    r.render_into(&facing_wall(2.0), &mut image);
    assert_eq!(image.as_bytes().as_ptr(), before);
}

#[test]
fn smoke_darkens_the_wall_above_the_window() {
    let r = renderer(small());
    let s = facing_wall(7.0);
    let image = r.render(&s);
    let cam = r.pinhole(&s);
    // 0.5 m above the window's top, over its centre, against 1.5 m to its side at that height.
    let above = at(&image, cam.project(&Vector3::new(3.0, 0.0, -21.0)).unwrap());
    let beside = at(&image, cam.project(&Vector3::new(3.0, 1.8, -21.0)).unwrap());
    assert!(
        brightness(above) + 60 < brightness(beside),
        "{above:?} vs {beside:?}"
    );
    assert!(
        (i32::from(above[0]) - i32::from(above[2])).abs() < 40,
        "grey: {above:?}"
    );
}

/// The culling of `s`'s view, once its picture has been found equal to the unculled one.
fn culled_as_unculled(r: &Renderer, s: &Snapshot, view: &str) -> Culling {
    let culling = Culling::new(&r.pinhole(s), r.scene());
    let (mut a, mut b) = (Image::new(2, 2), Image::new(2, 2));
    r.draw(s, &culling, &mut a);
    r.draw(s, &Culling::none(r.scene()), &mut b);
    assert!(a == b, "{view}: culling changed the picture");
    culling
}

#[test]
fn culling_changes_no_pixel() {
    let visible = renderer(small());
    let thermal = renderer(CameraConfig {
        view: View::Thermal,
        ..small()
    });
    let mut rng = crate::rng::SimRng::new(5, 1);
    let mut u = |lo: f64, hi: f64| lo + (hi - lo) * rng.uniform();
    let mut culled_something = 0;
    for view in 0..40 {
        let r = if view % 3 == 0 { &thermal } else { &visible };
        let attitude = UnitQuaternion::from_euler_angles(u(-0.3, 0.3), u(-0.6, 0.6), u(-3.2, 3.2));
        let position = Vector3::new(u(-40.0, 2.5), u(-40.0, 40.0), -u(0.01, 60.0));
        let mut s = Snapshot::new(
            SimTime::from_micros(7_000_000 * view),
            view,
            position,
            attitude,
        );
        s.tube_frd = Vector3::new(0.0, 0.0, 0.15);
        let culling = culled_as_unculled(r, &s, &format!("view {view}"));
        let centre = cull::Tile {
            x0: 160.5,
            x1: 160.5,
            y0: 90.5,
            y1: 90.5,
        };
        let all = (1 << r.scene().blocks.len()) - 1;
        let culled =
            culling.blocks_over(&centre) != all || culling.sheets_over(&centre) != [true; 2];
        culled_something += usize::from(culled);
    }
    assert!(culled_something > 20, "{culled_something}");
}

#[test]
fn culling_clips_a_wall_beside_the_lens() {
    let r = renderer(small());
    let (w, h) = (320.0, 180.0);
    // Hugging the wall 3 m north (a few centimetres to a metre off it, part of the building
    // behind the lens), looking along it, up, down and obliquely.
    for (gap, yaw_deg, pitch) in [
        (0.3, 90.0, 0.0),
        (0.05, 90.0, 0.3),
        (1.0, -90.0, -0.4),
        (0.3, 60.0, 0.0),
        (0.02, 100.0, 0.0),
        (0.5, -120.0, 0.6),
    ] {
        let attitude = UnitQuaternion::from_euler_angles(0.0, pitch, f64::to_radians(yaw_deg));
        let s = Snapshot::new(
            SimTime::from_micros(3_000_000),
            7,
            Vector3::new(3.0 - gap, 0.5, -18.0),
            attitude,
        );
        let culling = culled_as_unculled(&r, &s, &format!("{gap} m off, yaw {yaw_deg}°"));
        if yaw_deg == 90.0 && pitch == 0.0 {
            // Looking east along it, the wall fills the left; the right edge shows none of it.
            let right = cull::Tile {
                x0: w - 8.5,
                x1: w - 0.5,
                y0: h / 2.0 - 4.0,
                y1: h / 2.0 + 4.0,
            };
            assert_eq!(culling.blocks_over(&right), 0, "{gap} m off");
        }
    }
}

#[test]
fn culling_holds_for_a_camera_on_the_ground() {
    // The rays of a lens below 2 cm start 2 cm up; the culling sees the boxes from there.
    let r = renderer(small());
    for (height, yaw_deg) in [
        (0.0, 180.0),
        (0.01, 180.0),
        (0.04, 150.0),
        (0.0, 0.0),
        (0.3, 200.0),
    ] {
        let attitude = UnitQuaternion::from_euler_angles(0.0, 0.0, f64::to_radians(yaw_deg));
        let mut s = Snapshot::new(
            SimTime::from_micros(5_000_000),
            3,
            Vector3::new(0.0, 0.0, -height),
            attitude,
        );
        // The lens at the vehicle's centre of gravity.
        s.tube_frd = Vector3::zeros();
        let culling = culled_as_unculled(&r, &s, &format!("{height} m up, yaw {yaw_deg}°"));
        if yaw_deg == 180.0 {
            // Facing away from the wall: the picture's centre cannot show the building.
            let centre = cull::Tile {
                x0: 156.5,
                x1: 163.5,
                y0: 86.5,
                y1: 93.5,
            };
            assert_eq!(culling.blocks_over(&centre) & 1, 0, "{height} m up");
        }
    }
}
