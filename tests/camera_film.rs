//! The paper scenario filmed (`scenario::run_filmed`, what `scenario --frames` renders): the
//! launch frame shows the fire in the projected window with the reticle in it, the view north
//! before the turn shows none, frames are deterministic, the thermal view's hottest pixels are
//! the window's, and the HUD's predicted impact lands where the rocket struck.

mod common;

use std::path::PathBuf;

use common::repo_path;
use firedrone_sitl::camera::{CameraConfig, Image, ImagePoint, Pinhole, Renderer, Snapshot, View};
use firedrone_sitl::dynamics::{Facade, Outcome};
use firedrone_sitl::params::VehicleConfig;
use firedrone_sitl::sim::FlightLog;
use firedrone_sitl::sim::scenario::{Filming, FrameKind, Scenario, Summary, run_filmed};
use nalgebra::Vector3;

/// Keeps every snapshot a run hands out.
struct Kept(Vec<(FrameKind, Snapshot)>);

impl Filming for Kept {
    fn fps(&self) -> f64 {
        5.0
    }
    fn frame(&mut self, kind: FrameKind, snapshot: Snapshot) -> std::io::Result<()> {
        self.0.push((kind, snapshot));
        Ok(())
    }
}

struct Filmed {
    scenario: Scenario,
    summary: Summary,
    camera: CameraConfig,
    frames: Vec<(FrameKind, Snapshot)>,
}

impl Filmed {
    fn fly(name: &str, overlay: Option<&str>) -> Self {
        let scenario =
            Scenario::load(&repo_path(&format!("params/scenarios/{name}.toml"))).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let extra: Vec<PathBuf> = overlay
            .map(|text| {
                let p = dir.path().join("overlay.toml");
                std::fs::write(&p, text).unwrap();
                p
            })
            .into_iter()
            .collect();
        let params = scenario.param_set(&extra).unwrap();
        let camera = VehicleConfig::from_params(&params).unwrap().camera;
        let mut kept = Kept(Vec::new());
        let summary = run_filmed(
            &scenario,
            &params,
            None::<&mut FlightLog<std::io::Sink>>,
            Some(&mut kept),
        )
        .unwrap();
        Filmed {
            scenario,
            summary,
            camera,
            frames: kept.0,
        }
    }

    fn renderer(&self, change: impl FnOnce(&mut CameraConfig)) -> Renderer {
        let mut camera = self.camera;
        change(&mut camera);
        Renderer::new(&self.scenario.site().unwrap(), camera).unwrap()
    }

    fn frame(&self, kind: FrameKind) -> &Snapshot {
        &self
            .frames
            .iter()
            .find(|(k, _)| *k == kind)
            .expect("filmed")
            .1
    }

    fn facade(&self) -> Facade {
        self.scenario.facade().unwrap()
    }
}

/// A point on the wall `u` m to the window's right (as seen from outside) and `v` m up from
/// its centre.
fn on_wall(f: &Facade, u: f64, v: f64) -> Vector3<f64> {
    let up = Vector3::new(0.0, 0.0, -1.0);
    let right = up.cross(&f.normal).normalize();
    f.window_centre + right * u + up * v
}

fn pixel(image: &Image, p: ImagePoint) -> [u8; 3] {
    image
        .pixel(p.x as u32, p.y as u32)
        .expect("inside the image")
}

fn is_fire(c: [u8; 3]) -> bool {
    c[0] >= 200 && (80..=220).contains(&c[1]) && c[2] <= 90
}

/// The window's projected bounding box: (min x, min y, max x, max y), px.
fn window_box(cam: &Pinhole, f: &Facade) -> (f64, f64, f64, f64) {
    let (hw, hh) = (f.window_width / 2.0, f.window_height / 2.0);
    let corners = [(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh)];
    let mut b = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for (u, v) in corners {
        let p = cam.project(&on_wall(f, u, v)).expect("in view");
        b = (b.0.min(p.x), b.1.min(p.y), b.2.max(p.x), b.3.max(p.y));
    }
    b
}

fn inside(b: (f64, f64, f64, f64), x: f64, y: f64) -> bool {
    x >= b.0 && x <= b.2 && y >= b.1 && y <= b.3
}

#[test]
fn the_paper_launch_frame_shows_the_fire_in_the_window_and_the_reticle_in_it() {
    let run = Filmed::fly("paper", None);
    let f = run.facade();
    let launch = run.frame(FrameKind::Launch(1));
    assert!(run.frames.iter().any(|(k, _)| *k == FrameKind::Impact(1)));
    let bare = run.renderer(|c| c.hud = false);
    let cam = bare.pinhole(launch);
    let image = bare.render(launch);
    let centre = cam.project(&f.window_centre).expect("the window in view");
    assert!(
        is_fire(pixel(&image, centre)),
        "{:?}",
        pixel(&image, centre)
    );
    // Most of the opening's lower part burns (smoke may cross its top).
    let patch: Vec<bool> = (-4..=4)
        .flat_map(|i| (-4..=1).map(move |j| (i, j)))
        .map(|(i, j)| on_wall(&f, i as f64 * 0.12, j as f64 * 0.08))
        .map(|p| is_fire(pixel(&image, cam.project(&p).unwrap())))
        .collect();
    let burning = patch.iter().filter(|b| **b).count();
    assert!(burning * 10 >= patch.len() * 9, "{burning}/{}", patch.len());
    // The wall just outside the opening is not fire.
    let (hw, hh) = (f.window_width / 2.0 + 0.15, f.window_height / 2.0 + 0.15);
    for (u, v) in [(-hw, 0.0), (hw, 0.0), (0.0, -hh), (-hw, -hh), (hw, hh)] {
        let c = pixel(&image, cam.project(&on_wall(&f, u, v)).unwrap());
        assert!(!is_fire(c), "wall at ({u}, {v}): {c:?}");
    }
    // The scorer says through the window; the reticle is inside it.
    let impact = run.summary.launch.as_ref().expect("launched").impact;
    assert_eq!(impact.outcome, Outcome::ThroughWindow);
    let reticle = run.renderer(|_| ()).reticle(launch).expect("reticle");
    assert!(
        inside(window_box(&cam, &f), reticle.x, reticle.y),
        "reticle {reticle:?} outside {:?}",
        window_box(&cam, &f)
    );
}

#[test]
fn facing_north_before_the_turn_no_fire_is_near_the_centre() {
    let run = Filmed::fly("paper", None);
    let turn = run
        .frames
        .iter()
        .position(|(_, s)| s.hud.mode == "FACE TARGET")
        .expect("a turn");
    let (_, before) = &run.frames[turn - 1];
    let heading = before.hud.heading_deg;
    assert!(!(3.0..=357.0).contains(&heading), "facing north: {heading}");
    assert!(before.hud.altitude_m > 30.0, "{}", before.hud.altitude_m);
    let image = run.renderer(|c| c.hud = false).render(before);
    let (w, h) = (image.width() as f64, image.height() as f64);
    let near_centre = image.pixels().filter(|(x, y, c)| {
        (*x as f64 - w / 2.0).abs() < w / 4.0
            && (*y as f64 - h / 2.0).abs() < h / 4.0
            && is_fire(*c)
    });
    assert_eq!(near_centre.count(), 0);
    // It is in view after the turn: the launch frame has plenty.
    let launch = run
        .renderer(|c| c.hud = false)
        .render(run.frame(FrameKind::Launch(1)));
    assert!(launch.pixels().filter(|(_, _, c)| is_fire(*c)).count() > 5000);
}

#[test]
fn the_same_state_gives_byte_identical_frames() {
    let a = Filmed::fly("paper", None);
    let b = Filmed::fly("paper", None);
    assert_eq!(a.frames, b.frames, "the same run hands the same snapshots");
    let renderer = a.renderer(|_| ());
    for kind in [
        FrameKind::Launch(1),
        FrameKind::Impact(1),
        FrameKind::Every(200),
    ] {
        let one = renderer.render(a.frame(kind)).to_png().unwrap();
        let two = renderer.render(b.frame(kind)).to_png().unwrap();
        assert!(one == two, "{kind:?} differs");
    }
    let later = renderer.render(a.frame(FrameKind::Every(201)));
    assert!(
        later != renderer.render(a.frame(FrameKind::Every(200))),
        "the fire moves"
    );
}

#[test]
fn in_the_thermal_view_the_hottest_pixels_are_in_the_window() {
    let run = Filmed::fly("paper", None);
    let launch = run.frame(FrameKind::Launch(1));
    let thermal = run.renderer(|c| {
        c.hud = false;
        c.view = View::Thermal;
    });
    let image = thermal.render(launch);
    let heat = |c: [u8; 3]| c.iter().map(|&v| u32::from(v)).sum::<u32>();
    let hottest = image.pixels().map(|(_, _, c)| heat(c)).max().unwrap();
    let b = window_box(&thermal.pinhole(launch), &run.facade());
    let top: Vec<_> = image
        .pixels()
        .filter(|(_, _, c)| heat(*c) + 6 >= hottest)
        .collect();
    assert!(top.len() > 100, "{} hottest pixels", top.len());
    for (x, y, c) in top {
        assert!(
            inside(b, x as f64, y as f64),
            "{c:?} at ({x}, {y}) outside {b:?}"
        );
    }
}

#[test]
fn the_predicted_impact_mark_lands_where_the_rocket_struck() {
    let gusty_and_loose =
        "[wind]\nturbulence_mps = 2.0\n\n[launcher]\nmax_speed_mps = 2.0\nmax_tilt_deg = 25.0\n";
    let runs = [
        ("paper", None),
        ("paper-wind", None),
        ("paper-wind", Some(gusty_and_loose)),
    ];
    let mut tilts = Vec::new();
    for (name, overlay) in runs {
        let run = Filmed::fly(name, overlay);
        let launch = run.summary.launch.as_ref().expect("launched");
        tilts.push(launch.tilt_deg);
        let struck = launch.impact.point;
        let renderer = run.renderer(|_| ());
        let i = run
            .frames
            .iter()
            .position(|(k, _)| *k == FrameKind::Launch(1))
            .unwrap();
        // The launch frame's mark, and the periodic frame's before it (up to 0.2 s earlier,
        // the vehicle moving and tilting in the wind).
        for (kind, s) in [&run.frames[i], &run.frames[i - 1]] {
            let cam = renderer.pinhole(s);
            let mark = cam
                .project(&s.hud.predicted_impact.expect("a round left"))
                .unwrap();
            let hit = cam.project(&struck).unwrap();
            let px = ((mark.x - hit.x).powi(2) + (mark.y - hit.y).powi(2)).sqrt();
            assert!(px < 4.0, "{name} {overlay:?} {kind:?}: {px:.1} px");
        }
    }
    assert!(
        tilts[1] > 3.0 && tilts[2] > tilts[0],
        "tilted launches: {tilts:?}"
    );
}

/// `firedrone-sitl scenario paper --frames DIR --frames-fps FPS`, run in `dir`.
fn film_paper(dir: &std::path::Path, frames: &std::path::Path, fps: &str) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_firedrone-sitl"))
        .current_dir(repo_path("."))
        .args(["scenario", "paper", "--out"])
        .arg(dir.join("out"))
        .arg("--frames")
        .arg(frames)
        .args(["--frames-fps", fps])
        .output()
        .unwrap()
}

#[test]
fn scenario_frames_writes_the_periodic_launch_and_impact_frames() {
    let dir = tempfile::tempdir().unwrap();
    let frames = dir.path().join("frames");
    let out = film_paper(dir.path(), &frames, "0.5");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let names: Vec<String> = std::fs::read_dir(&frames)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(names.contains(&"launch-1.png".to_string()), "{names:?}");
    assert!(names.contains(&"impact-1.png".to_string()), "{names:?}");
    // The paper flight lasts 86 s: a frame every 2 s from 0.
    let periodic = names.iter().filter(|n| n.starts_with("frame-")).count();
    assert!((43..=45).contains(&periodic), "{periodic} periodic frames");
    assert!(names.contains(&"frame-000000.png".to_string()));
    let png = std::fs::File::open(frames.join("launch-1.png")).unwrap();
    let info = png::Decoder::new(std::io::BufReader::new(png))
        .read_info()
        .unwrap()
        .info()
        .clone();
    assert_eq!((info.width, info.height), (640, 360));

    let refused = film_paper(dir.path(), &frames, "0");
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("--frames-fps 0"), "{err}");
}
