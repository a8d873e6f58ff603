//! The aiming camera on the paper's site (params/scenarios/paper.toml): the fire where the
//! projected window is, nothing fire-coloured anywhere else from any view, the reticle and
//! the predicted impact, determinism, the thermal view, refused configurations, and the rocket
//! drawn along the scorer's own flight.

use firedrone_sitl::camera::{
    CameraConfig, CameraError, HudData, Image, ImagePoint, ImpactMark, Launch, Pinhole, Renderer,
    Site, Snapshot, View, is_fire_colour,
};
use firedrone_sitl::dynamics::{Facade, Outcome, Shot, fly, in_flight};
use firedrone_sitl::frames::{PaperEuler, attitude_from_paper_euler, frd_from_paper_body};
use firedrone_sitl::rng::SimRng;
use firedrone_sitl::time::SimTime;
use nalgebra::{UnitQuaternion, Vector3};

#[path = "common/paper_site.rs"]
mod paper_site;
use paper_site::paper_site;

/// Where params/firedrone.toml seats the rocket: `rocket.z_m = -0.15` (paper body, z up).
fn tube_frd() -> Vector3<f64> {
    frd_from_paper_body(Vector3::new(0.0, 0.0, -0.15))
}

/// Level at the launch point with the paper's yaw (90°: facing the target after the turn).
fn at_launch_point(site: &Site, paper_yaw_deg: f64, t_s: f64) -> Snapshot {
    let attitude = attitude_from_paper_euler(PaperEuler {
        roll: 0.0,
        pitch: 0.0,
        yaw: paper_yaw_deg.to_radians(),
    });
    let mut s = Snapshot::new(
        SimTime::from_micros((t_s * 1e6) as u64),
        1,
        site.launch_point,
        attitude,
    );
    s.tube_frd = tube_frd();
    s
}

fn config(width: u32, height: u32, hud: bool) -> CameraConfig {
    CameraConfig {
        width_px: width,
        height_px: height,
        hud,
        ..CameraConfig::default()
    }
}

/// The window's corners and axes: centre, along the wall (horizontal) and up, NED.
fn window_axes(f: &Facade) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let along = Vector3::z().cross(&f.normal).normalize();
    (f.window_centre, along, Vector3::new(0.0, 0.0, -1.0))
}

/// A point of the wall's plane at (`u` along, `v` up) m from the window's centre.
fn on_wall(f: &Facade, u: f64, v: f64) -> Vector3<f64> {
    let (c, along, up) = window_axes(f);
    c + along * u + up * v
}

fn pixel_at(image: &Image, p: ImagePoint) -> [u8; 3] {
    let (x, y) = p.pixel(image.width(), image.height()).expect("in frame");
    image.pixel(x, y).unwrap()
}

/// The projected window: the pixels whose centres lie inside it, shrunk by `inset` of its size.
fn window_pixels(cam: &Pinhole, f: &Facade, inset: f64) -> Vec<(u32, u32)> {
    let (w, h) = cam.size();
    let (hw, hh) = (
        f.window_width / 2.0 * (1.0 - inset),
        f.window_height / 2.0 * (1.0 - inset),
    );
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let centre = ImagePoint {
                x: f64::from(x) + 0.5,
                y: f64::from(y) + 0.5,
            };
            if let Some((u, v, _)) = wall_point_of(cam, f, centre)
                && u.abs() < hw
                && v.abs() < hh
            {
                out.push((x, y));
            }
        }
    }
    out
}

/// Where the ray through `at` meets the wall's plane: (along, up) from the window's centre,
/// and the distance; None if it never does.
fn wall_point_of(cam: &Pinhole, f: &Facade, at: ImagePoint) -> Option<(f64, f64, f64)> {
    let ray = cam.ray(at);
    let denom = ray.dot(&f.normal);
    if denom.abs() < 1e-12 {
        return None;
    }
    let t = (f.point - cam.position()).dot(&f.normal) / denom;
    (t > 0.0).then(|| {
        let q = cam.position() + ray * t;
        let (c, along, up) = window_axes(f);
        (
            (q - c).dot(&along),
            (q - c).dot(&up),
            (q - cam.position()).norm(),
        )
    })
}

#[test]
fn at_the_launch_moment_the_window_is_fire_and_the_wall_around_it_is_not() {
    let site = paper_site();
    let f = site.facade;
    let r = Renderer::new(&site, config(640, 360, false)).unwrap();
    for t in [20.0, 20.37, 21.5, 33.3] {
        let s = at_launch_point(&site, 90.0, t);
        let image = r.render(&s);
        let cam = r.pinhole(&s);
        let centre = cam.project(&f.window_centre).expect("the window is ahead");
        let c = pixel_at(&image, centre);
        assert!(is_fire_colour(c), "t {t}: centre {c:?}");
        // Most of the opening burns.
        let inside = window_pixels(&cam, &f, 0.05);
        assert!(inside.len() > 10_000, "{} px", inside.len());
        let fire = inside
            .iter()
            .filter(|&&(x, y)| is_fire_colour(image.pixel(x, y).unwrap()))
            .count();
        assert!(
            fire * 10 >= inside.len() * 7,
            "t {t}: {fire} of {}",
            inside.len()
        );
        // 10 cm outside each edge: the wall.
        let (hw, hh) = (f.window_width / 2.0, f.window_height / 2.0);
        for (u, v) in [
            (-hw - 0.1, 0.0),
            (hw + 0.1, 0.0),
            (0.0, hh + 0.1),
            (0.0, -hh - 0.1),
        ] {
            let p = cam.project(&on_wall(&f, u, v)).unwrap();
            let c = pixel_at(&image, p);
            assert!(!is_fire_colour(c), "t {t}: ({u}, {v}) m is {c:?}");
        }
    }
}

#[test]
fn facing_north_before_the_turn_nothing_is_fire_coloured() {
    let site = paper_site();
    let r = Renderer::new(&site, config(640, 360, true)).unwrap();
    for (height, t) in [(0.5, 2.0), (10.0, 6.0), (20.0, 9.0), (32.0, 14.0)] {
        let mut s = at_launch_point(&site, 0.0, t);
        s.position.z = -height;
        let image = r.render(&s);
        let fire: Vec<_> = image.pixels().filter(|p| is_fire_colour(p.2)).collect();
        assert!(
            fire.is_empty(),
            "{height} m: {} fire pixels, e.g. {:?}",
            fire.len(),
            fire[0]
        );
        // And the building is in the picture (its wall on the left), not an empty sky.
        let left = image.pixel(20, 200).unwrap();
        assert_ne!(left, image.pixel(320, 20).unwrap());
    }
}

/// The shot World::fire makes, simplified: from the tube along body x at the paper's 40 m/s.
fn shot_from(s: &Snapshot, wind: Vector3<f64>, drag: f64) -> Shot {
    Shot {
        position: s.position + s.attitude * s.tube_frd,
        velocity: s.attitude * Vector3::new(40.0, 0.0, 0.0),
        drag_per_mass: drag,
        gravity: 9.80665,
        wind,
    }
}

#[test]
fn the_reticle_lies_in_the_window_when_the_scorer_says_through_window() {
    let site = paper_site();
    let f = site.facade;
    let r = Renderer::new(&site, config(640, 360, true)).unwrap();
    let mut s = at_launch_point(&site, 90.0, 20.0);
    let impact = fly(&shot_from(&s, Vector3::zeros(), 0.0), &f);
    assert_eq!(impact.outcome, Outcome::ThroughWindow);
    s.hud.predicted_impact = Some(impact.point);
    let cam = r.pinhole(&s);
    let reticle = r.reticle(&s).expect("the reticle is in view");
    let (u, v, _) = wall_point_of(&cam, &f, reticle).unwrap();
    assert!(
        u.abs() < f.window_width / 2.0 && v.abs() < f.window_height / 2.0,
        "reticle at ({u:.3}, {v:.3}) m from the window's centre"
    );
    // The laser measures the 3 m to the wall from the tube (on the vehicle's centre line).
    let range = r.boresight(&s).range_m.unwrap();
    assert!((range - 3.0).abs() < 1e-3, "{range}");
    // Both marks are drawn where the projection puts them.
    let image = r.render(&s);
    assert_eq!(pixel_at(&image, reticle), [64, 255, 112]);
    let predicted = cam.project(&impact.point).unwrap();
    assert_eq!(pixel_at(&image, predicted), [80, 220, 255]);
    // Turned 30° off the window, the laser hits the wall beside it and the reticle follows.
    let turned = at_launch_point(&site, 60.0, 20.0);
    let off = r.reticle(&turned).unwrap();
    let (u, _, _) = wall_point_of(&r.pinhole(&turned), &f, off).unwrap();
    assert!(u.abs() > f.window_width / 2.0, "{u}");
    let miss = fly(&shot_from(&turned, Vector3::zeros(), 0.0), &f);
    assert_eq!(miss.outcome, Outcome::HitWall);
}

#[test]
fn the_same_state_gives_the_same_bytes() {
    let site = paper_site();
    let mut s = at_launch_point(&site, 80.0, 25.125);
    s.seed = 77;
    s.hud = HudData {
        mode: "LOITER".into(),
        altitude_m: 32.0,
        heading_deg: 270.0,
        launcher_armed: true,
        rounds_left: 1,
        interlock: Some("TILT 12° > 10°".into()),
        predicted_impact: Some(on_wall(&site.facade, 0.3, -0.1)),
    };
    s.launches.push(Launch {
        time: SimTime::from_micros(25_100_000),
        shot: shot_from(&s, Vector3::new(1.0, 2.0, 0.0), 0.0016),
        length_m: 0.6,
    });
    for view in [View::Visible, View::Thermal] {
        let c = CameraConfig {
            view,
            ..config(640, 360, true)
        };
        let a = Renderer::new(&site, c).unwrap().render(&s);
        let b = Renderer::new(&site, c).unwrap().render(&s.clone());
        assert!(a == b, "{view:?}: the same state drew two pictures");
        assert_eq!(a.to_png().unwrap(), b.to_png().unwrap());
        assert_eq!(a.as_bytes().len(), 640 * 360 * 3);
        // The fire is seeded and moves with time.
        let mut other_seed = s.clone();
        other_seed.seed = 78;
        let mut later = s.clone();
        later.time = SimTime::from_micros(25_225_000);
        let r = Renderer::new(&site, c).unwrap();
        assert_ne!(
            r.render(&other_seed),
            a,
            "{view:?}: the seed changes the fire"
        );
        assert_ne!(r.render(&later), a, "{view:?}: the fire flickers");
    }
}

#[test]
fn in_the_thermal_view_the_window_is_the_hottest_and_the_sky_the_coldest() {
    let site = paper_site();
    let f = site.facade;
    let thermal = CameraConfig {
        view: View::Thermal,
        ..config(640, 360, false)
    };
    let r = Renderer::new(&site, thermal).unwrap();
    let heat = |p: [u8; 3]| p.iter().map(|&c| u32::from(c)).sum::<u32>();
    // Close, at the launch moment: every one of the hottest pixels is in the window.
    let s = at_launch_point(&site, 90.0, 20.0);
    let image = r.render(&s);
    let cam = r.pinhole(&s);
    let hottest = image.pixels().map(|p| heat(p.2)).max().unwrap();
    for (x, y, p) in image.pixels().filter(|p| heat(p.2) + 15 >= hottest) {
        let at = ImagePoint {
            x: f64::from(x) + 0.5,
            y: f64::from(y) + 0.5,
        };
        let (u, v, _) = wall_point_of(&cam, &f, at).unwrap();
        assert!(
            u.abs() <= f.window_width / 2.0 + 0.01 && v.abs() <= f.window_height / 2.0 + 0.01,
            "hot pixel {p:?} at ({u:.2}, {v:.2}) m"
        );
    }
    // From 25 m out: the fire, then the wall beside it, then the wall far off, then the sky.
    let mut far = at_launch_point(&site, 90.0, 20.0);
    far.position += f.normal * 22.0 + Vector3::new(0.0, 0.0, -3.0);
    let image = r.render(&far);
    let cam = r.pinhole(&far);
    let mean = |points: &[(f64, f64)]| {
        let sum: u32 = points
            .iter()
            .map(|&(u, v)| heat(pixel_at(&image, cam.project(&on_wall(&f, u, v)).unwrap())))
            .sum();
        sum / points.len() as u32
    };
    let window = mean(&[(0.0, 0.0), (0.2, -0.1), (-0.2, -0.2)]);
    let around = mean(&[(-1.0, 0.0), (1.0, 0.0), (0.0, 1.0), (0.0, 1.4)]);
    let far_wall = mean(&[(-6.4, 1.4), (6.4, 1.4), (-6.4, -1.6)]);
    let sky = heat(image.pixel(320, 2).unwrap());
    assert!(
        window > around && around > far_wall && far_wall > sky,
        "{window} {around} {far_wall} {sky}"
    );
    assert!(window > 600 && sky < 150, "{window} {sky}");
}

#[test]
fn bad_configurations_are_refused_with_name_and_value() {
    let site = paper_site();
    let refused = |c: CameraConfig| match Renderer::new(&site, c) {
        Err(CameraError::Config(e)) => e.to_string(),
        other => panic!("accepted: {other:?}"),
    };
    let base = CameraConfig::default();
    for (c, want) in [
        (
            CameraConfig {
                hfov_deg: 0.0,
                ..base
            },
            "camera.hfov_deg = 0",
        ),
        (
            CameraConfig {
                hfov_deg: 180.0,
                ..base
            },
            "camera.hfov_deg = 180",
        ),
        (
            CameraConfig {
                width_px: 0,
                ..base
            },
            "camera.width_px = 0",
        ),
        (
            CameraConfig {
                width_px: 639,
                ..base
            },
            "camera.width_px = 639",
        ),
        (
            CameraConfig {
                height_px: 5000,
                ..base
            },
            "camera.height_px = 5000",
        ),
        (CameraConfig { fps: 0.0, ..base }, "camera.fps = 0"),
    ] {
        let e = refused(c);
        assert!(e.starts_with(want), "{e}");
    }
    let mut bad_site = site;
    bad_site.facade.window_height = -1.0;
    assert!(matches!(
        Renderer::new(&bad_site, base),
        Err(CameraError::Site(_))
    ));
}

#[test]
fn the_projection_maps_the_boresight_to_the_centre_and_behind_to_none() {
    let site = paper_site();
    let r = Renderer::new(&site, CameraConfig::default()).unwrap();
    let s = at_launch_point(&site, 90.0, 0.0);
    let cam = r.pinhole(&s);
    let ahead = cam.position() + cam.attitude() * Vector3::new(7.0, 0.0, 0.0);
    let c = cam.project(&ahead).unwrap();
    assert!(
        (c.x - 320.0).abs() < 1e-9 && (c.y - 180.0).abs() < 1e-9,
        "{c:?}"
    );
    assert_eq!(
        cam.project(&(cam.position() - cam.attitude() * Vector3::x())),
        None
    );
}

/// Every fire-coloured pixel, from any view, is a ray into the open window: over many seeded
/// views (near and far, above and beside the building, tilted, rolled, with rockets, flashes,
/// scorches and the HUD, visible and thermal).
#[test]
fn no_pixel_but_the_fire_is_fire_coloured_from_any_view() {
    let site = paper_site();
    let f = site.facade;
    let mut rng = SimRng::new(2024, 1);
    let mut u = |lo: f64, hi: f64| lo + (hi - lo) * rng.uniform();
    let mut views_with_fire = 0;
    for view in 0..72 {
        let thermal = view % 4 == 3;
        let c = CameraConfig {
            view: if thermal {
                View::Thermal
            } else {
                View::Visible
            },
            hfov_deg: u(30.0, 110.0),
            ..config(192, 108, view % 2 == 0)
        };
        let r = Renderer::new(&site, c).unwrap();
        // Half of the views look at the window from in front of it, the rest anywhere.
        let position = if view % 2 == 0 {
            on_wall(&f, u(-10.0, 10.0), u(-10.0, 12.0)) + f.normal * u(1.5, 25.0)
        } else {
            Vector3::new(u(-60.0, 60.0), u(-45.0, 70.0), -u(0.3, 75.0))
        };
        let to_window = f.window_centre - position;
        let heading = if view % 2 == 0 {
            to_window.y.atan2(to_window.x) + u(-0.3, 0.3)
        } else {
            u(-3.2, 3.2)
        };
        let pitch = if view % 2 == 0 {
            (-to_window.z).atan2(to_window.xy().norm()) + u(-0.2, 0.2)
        } else {
            u(-0.5, 0.5)
        };
        let attitude = UnitQuaternion::from_euler_angles(u(-0.3, 0.3), pitch, heading);
        let t = u(0.0, 900.0);
        let mut s = Snapshot::new(
            SimTime::from_micros((t * 1e6) as u64),
            view,
            position,
            attitude,
        );
        s.tube_frd = tube_frd();
        s.launches.push(Launch {
            time: SimTime::from_micros(((t - u(0.0, 0.15)) * 1e6) as u64),
            shot: shot_from(&s, Vector3::new(u(-5.0, 5.0), u(-5.0, 5.0), 0.0), 0.0016),
            length_m: 0.6,
        });
        s.impacts.push(ImpactMark {
            time: SimTime::from_micros(((t - u(0.0, 1.0)) * 1e6) as u64),
            point: on_wall(&f, u(-3.0, 3.0), u(-2.0, 2.0)),
            outcome: Outcome::HitWall,
        });
        s.hud = HudData {
            mode: "GUIDED".into(),
            altitude_m: -position.z,
            heading_deg: heading.to_degrees(),
            launcher_armed: view % 3 == 0,
            rounds_left: 1,
            interlock: (view % 3 == 1).then(|| "TILT 12° > 10°".to_string()),
            predicted_impact: Some(on_wall(&f, u(-1.0, 1.0), u(-1.0, 1.0))),
        };
        let image = r.render(&s);
        let cam = r.pinhole(&s);
        let mut fire = 0;
        for (x, y, p) in image.pixels().filter(|p| is_fire_colour(p.2)) {
            assert!(
                !thermal,
                "view {view}: the thermal picture has fire colour {p:?}"
            );
            let at = ImagePoint {
                x: f64::from(x) + 0.5,
                y: f64::from(y) + 0.5,
            };
            let (u, v, d) = wall_point_of(&cam, &f, at)
                .unwrap_or_else(|| panic!("view {view}: fire {p:?} at ({x}, {y}) off the wall"));
            // Two pixels' worth of slack at that distance, stretched at grazing angles.
            let slant = cam.ray(at).normalize().dot(&f.normal).abs().max(0.05);
            let slack = 2.0 * d / cam.focal_px() / slant + 0.01;
            assert!(
                u.abs() <= f.window_width / 2.0 + slack && v.abs() <= f.window_height / 2.0 + slack,
                "view {view}: fire {p:?} at ({x}, {y}) is ({u:.2}, {v:.2}) m from the window"
            );
            fire += 1;
        }
        views_with_fire += usize::from(fire >= 20);
    }
    assert!(
        views_with_fire >= 20,
        "only {views_with_fire} views showed the fire"
    );
}

/// The rocket drawn in flight ends where the scorer says it struck: tilted, windy, moving.
#[test]
fn the_rocket_in_flight_ends_at_the_scored_impact() {
    let site = paper_site();
    let f = site.facade;
    let r = Renderer::new(&site, CameraConfig::default()).unwrap();
    for (roll, pitch, yaw, wind, drift) in [
        (0.0, 0.0, 90.0, Vector3::zeros(), Vector3::zeros()),
        (
            4.0,
            -3.0,
            95.0,
            Vector3::new(3.0, -2.0, 0.0),
            Vector3::zeros(),
        ),
        (
            -2.0,
            5.0,
            84.0,
            Vector3::new(-6.0, 4.0, 0.5),
            Vector3::new(0.4, -0.3, 0.1),
        ),
    ] {
        let attitude = attitude_from_paper_euler(PaperEuler {
            roll: f64::to_radians(roll),
            pitch: f64::to_radians(pitch),
            yaw: f64::to_radians(yaw),
        });
        let mut s = Snapshot::new(SimTime::ZERO, 3, site.launch_point, attitude);
        s.tube_frd = tube_frd();
        let mut shot = shot_from(&s, wind, 0.0016);
        shot.velocity += drift;
        let impact = fly(&shot, &f);
        assert_eq!(in_flight(&shot, &f, 0.0).unwrap().position, shot.position);
        let last = in_flight(&shot, &f, impact.time - 1e-9).expect("still flying");
        assert!(
            (last.position - impact.point).norm() < 1e-6,
            "{} vs {}",
            last.position,
            impact.point
        );
        assert_eq!(in_flight(&shot, &f, impact.time + 1e-3), None);
        assert_eq!(in_flight(&shot, &f, -0.1), None);
        // Seen from the launch point, the end of the drawn flight and the scored impact are
        // the same pixel.
        let cam = r.pinhole(&s);
        let (a, b) = (
            cam.project(&last.position).unwrap(),
            cam.project(&impact.point).unwrap(),
        );
        assert!((a.x - b.x).hypot(a.y - b.y) < 0.01, "{a:?} {b:?}");
    }
}
