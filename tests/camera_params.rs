//! The aiming camera's parameters (FD_CAM_*): the defaults, and every value the renderer
//! cannot draw refused at load with the file, the key and the value.

mod common;

use std::path::PathBuf;

use common::repo_path;
use firedrone_sitl::camera::View;
use firedrone_sitl::params::VehicleConfig;
use nalgebra::Vector3;

/// The published file under an overlay setting `lines` in `[camera]`.
fn load_with(lines: &str) -> (Result<VehicleConfig, String>, PathBuf, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let overlay = dir.path().join("camera.toml");
    std::fs::write(&overlay, format!("[camera]\n{lines}\n")).unwrap();
    let base = repo_path("params/firedrone.toml");
    let loaded = VehicleConfig::load(&[&base, &overlay]).map_err(|e| e.to_string());
    (loaded, overlay, dir)
}

#[test]
fn the_published_camera_is_70_degrees_640_by_360_at_30_fps_with_the_hud() {
    let c = VehicleConfig::load(&[repo_path("params/firedrone.toml")])
        .unwrap()
        .camera;
    assert_eq!(
        (c.hfov_deg, c.width_px, c.height_px, c.fps, c.tilt_deg),
        (70.0, 640, 360, 30.0, 0.0)
    );
    assert!(c.hud);
    assert_eq!(c.view, View::Visible);
    // Paper body (x forward, y left, z up) 0.25, 0, -0.05 is FRD 0.25, 0, +0.05.
    assert!((c.mount_frd - Vector3::new(0.25, 0.0, 0.05)).norm() < 1e-12);
}

#[test]
fn the_overlay_switches_to_the_thermal_view_without_the_hud() {
    let (loaded, _, _dir) = load_with("view = 1\nhud = 0\ntilt_deg = -5");
    let c = loaded.unwrap().camera;
    assert_eq!(c.view, View::Thermal);
    assert!(!c.hud);
    assert_eq!(c.tilt_deg, -5.0);
}

#[test]
fn what_cannot_be_drawn_is_refused_with_file_key_and_value() {
    let cases = [
        ("hfov_deg = 0", "`camera.hfov_deg` = 0"),
        ("hfov_deg = 180", "`camera.hfov_deg` = 180"),
        ("hfov_deg = 200", "`camera.hfov_deg` = 200"),
        ("width_px = 0", "`camera.width_px` = 0"),
        ("width_px = 641", "`camera.width_px` = 641"),
        ("width_px = 4098", "`camera.width_px` = 4098"),
        ("height_px = 0", "`camera.height_px` = 0"),
        ("height_px = 361", "`camera.height_px` = 361"),
        ("height_px = 5000", "`camera.height_px` = 5000"),
        ("width_px = 640.5", "`camera.width_px` = 640.5"),
        ("fps = 0", "`camera.fps` = 0"),
        ("hud = 2", "`camera.hud` = 2"),
        ("view = 0.5", "`camera.view` = 0.5"),
        // Each axis is within 5 m, the mount is not: the farthest axis is named.
        ("x_m = 3\ny_m = 4.5", "`camera.y_m` = 4.5"),
    ];
    for (line, want) in cases {
        let (loaded, overlay, _dir) = load_with(line);
        let err = loaded.expect_err(line);
        assert!(err.contains(want), "{line}: {err:?} should name {want}");
        assert!(
            err.contains(&overlay.display().to_string()),
            "{line}: {err:?} should name the file"
        );
    }
    // The edges themselves are accepted.
    for line in [
        "hfov_deg = 179.9",
        "width_px = 4096\nheight_px = 2",
        "fps = 1000",
    ] {
        let (loaded, _, _dir) = load_with(line);
        assert!(loaded.is_ok(), "{line}: {loaded:?}");
    }
}
