//! Speed of one camera frame on the paper's site at the launch moment (the window and the
//! fire ahead, smoke, a rocket in flight): 640×360 and 1280×720, with and without the HUD,
//! visible and thermal; and hovering 32 m over home facing north, the lower half of the
//! picture open ground (the costliest view in flight). One core. Run: cargo bench --bench camera

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use firedrone_sitl::camera::{
    CameraConfig, HudData, Image, Launch, Renderer, Site, Snapshot, View,
};
use firedrone_sitl::dynamics::Shot;
use firedrone_sitl::frames::{PaperEuler, attitude_from_paper_euler, frd_from_paper_body};
use firedrone_sitl::time::SimTime;
use nalgebra::{UnitQuaternion, Vector3};

#[path = "../tests/common/paper_site.rs"]
mod paper_site;
use paper_site::paper_site;

/// The launch moment, backed off 8 m so the frame holds the wall, the window, the smoke, the
/// street and the sky, with a rocket 50 ms out of the tube.
fn launch_moment(site: &Site) -> Snapshot {
    let attitude = attitude_from_paper_euler(PaperEuler {
        roll: 0.0,
        pitch: 0.0,
        yaw: 90f64.to_radians(),
    });
    let position = site.launch_point + site.facade.normal * 8.0;
    let mut s = Snapshot::new(SimTime::from_micros(20_000_000), 1, position, attitude);
    // params/firedrone.toml: rocket.z_m = -0.15 (paper body, z up).
    s.tube_frd = frd_from_paper_body(Vector3::new(0.0, 0.0, -0.15));
    s.launches.push(Launch {
        time: SimTime::from_micros(19_950_000),
        shot: Shot {
            position: position + attitude * s.tube_frd,
            velocity: attitude * Vector3::new(40.0, 0.0, 0.0),
            drag_per_mass: 0.0,
            gravity: 9.80665,
            wind: Vector3::zeros(),
        },
        length_m: 0.6,
    });
    s.hud = HudData {
        mode: "GUIDED".into(),
        altitude_m: 32.0,
        heading_deg: 270.0,
        launcher_armed: true,
        rounds_left: 1,
        interlock: Some("TILT 5.2° > 5.0°".into()),
        predicted_impact: Some(site.facade.window_centre),
    };
    s
}

/// Hovering level 32 m over home facing north: ground below the horizon, sky above.
fn over_open_ground() -> Snapshot {
    let mut s = Snapshot::new(
        SimTime::from_micros(20_000_000),
        1,
        Vector3::new(0.0, 0.0, -32.0),
        UnitQuaternion::identity(),
    );
    s.hud = HudData {
        mode: "GUIDED".into(),
        altitude_m: 32.0,
        heading_deg: 0.0,
        ..HudData::default()
    };
    s
}

fn frames(c: &mut Criterion) {
    let site = paper_site();
    let snapshot = launch_moment(&site);
    {
        let renderer = Renderer::new(&site, CameraConfig::default()).expect("camera");
        let (snapshot, mut image) = (over_open_ground(), Image::new(640, 360));
        c.bench_function("camera_frame/640x360_open_ground", |b| {
            b.iter(|| renderer.render_into(black_box(&snapshot), &mut image))
        });
    }
    let mut group = c.benchmark_group("camera_frame");
    for (w, h) in [(640, 360), (1280, 720)] {
        for (view, hud, name) in [
            (View::Visible, true, "hud"),
            (View::Visible, false, "no_hud"),
            (View::Thermal, true, "thermal_hud"),
        ] {
            let config = CameraConfig {
                width_px: w,
                height_px: h,
                hud,
                view,
                ..CameraConfig::default()
            };
            let renderer = Renderer::new(&site, config).expect("camera");
            let mut image = Image::new(w, h);
            group.bench_function(format!("{w}x{h}_{name}"), |b| {
                b.iter(|| renderer.render_into(black_box(&snapshot), &mut image))
            });
        }
    }
    group.finish();
    let renderer = Renderer::new(&site, CameraConfig::default()).expect("camera");
    let image = renderer.render(&snapshot);
    c.bench_function("camera_png_640x360", |b| {
        b.iter(|| black_box(&image).to_png().expect("png"))
    });
}

criterion_group!(benches, frames);
criterion_main!(benches);
