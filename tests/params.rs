//! Parameter files: every kind of fault is refused with the file, the key and the value.

mod common;

use std::path::PathBuf;

use common::repo_path;
use firedrone_sitl::params::{Key, PARAMS, ParamSet, VehicleConfig};

/// The published file with one line replaced (or, with `None`, removed), written to a temp dir.
fn variant(key: &str, replacement: Option<&str>) -> (tempfile::TempDir, PathBuf) {
    let text = std::fs::read_to_string(repo_path("params/firedrone.toml")).unwrap();
    let name = key.split('.').nth(1).unwrap();
    let mut found = false;
    let out: Vec<String> = text
        .lines()
        .filter_map(|l| {
            if l.split('=').next().map(str::trim) == Some(name) {
                found = true;
                replacement.map(str::to_string)
            } else {
                Some(l.to_string())
            }
        })
        .collect();
    assert!(found, "{key} not in the file");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, out.join("\n")).unwrap();
    (dir, path)
}

fn error_for(key: &str, replacement: Option<&str>) -> String {
    let (_dir, path) = variant(key, replacement);
    let err = VehicleConfig::load(&[&path])
        .expect_err("must be refused")
        .to_string();
    assert!(
        err.contains(&path.display().to_string()),
        "no file name in: {err}"
    );
    err
}

#[test]
fn published_file_loads_and_matches_table_1() {
    let set = ParamSet::load(&[repo_path("params/firedrone.toml")]).unwrap();
    for (key, value) in [
        (Key::AIRFRAME_MASS_KG, 7.34),
        (Key::AIRFRAME_MOTOR_TO_MOTOR_MM, 700.0),
        (Key::AIRFRAME_IXX_KGM2, 0.161),
        (Key::AIRFRAME_IYY_KGM2, 0.308),
        (Key::AIRFRAME_IZZ_KGM2, 0.332),
        (Key::AIRFRAME_KV_RPM_PER_VOLT, 1089.0),
        (Key::AIRFRAME_CT_NS2, 1.15e-3),
        (Key::AIRFRAME_CQ_NMS2, 1.06e-7),
    ] {
        assert_eq!(set.get(key), value, "{key}");
    }
}

#[test]
fn every_value_not_from_table_1_is_marked_assumed() {
    let table1 = [
        "mass_kg",
        "motor_to_motor_mm",
        "ixx_kgm2",
        "iyy_kgm2",
        "izz_kgm2",
        "kv_rpm_per_volt",
        "ct_ns2",
        "cq_nms2",
    ];
    let text = std::fs::read_to_string(repo_path("params/firedrone.toml")).unwrap();
    let mut keys = 0;
    let mut section = "";
    for line in text.lines() {
        if let Some(s) = line.trim().strip_prefix('[') {
            section = s.trim_end_matches(']');
            continue;
        }
        if !line.contains('=') || line.trim_start().starts_with('#') {
            continue;
        }
        keys += 1;
        let name = line.split('=').next().unwrap().trim();
        let comment = line.split_once('#').map(|(_, c)| c.trim()).unwrap_or("");
        if section == "airframe" && table1.contains(&name) {
            assert!(comment.starts_with("Table 1"), "{name}: {comment}");
        } else {
            assert!(
                comment.starts_with("assumed") && comment.len() > 12,
                "{name} needs `# assumed: reason`, has `{comment}`"
            );
        }
    }
    assert_eq!(keys, PARAMS.len());
}

#[test]
fn typical_cq_overlay_changes_only_cq() {
    let base = ParamSet::load(&[repo_path("params/firedrone.toml")]).unwrap();
    let overlay = repo_path("params/firedrone-typical-cq.toml");
    let both = ParamSet::load(&[repo_path("params/firedrone.toml"), overlay.clone()]).unwrap();
    for (def, v) in both.iter() {
        if def.key == Key::AIRFRAME_CQ_NMS2 {
            assert!((v - 0.016 * 1.15e-3).abs() < 1e-12);
            assert_eq!(both.origin(def.key), overlay.as_path());
        } else {
            assert_eq!(v, base.get(def.key), "{}", def.key);
        }
    }
}

#[test]
fn unknown_key_is_refused() {
    let (_dir, path) = variant("airframe.mass_kg", Some("mass_kg = 7.34\nmas_kg = 7.0"));
    let err = VehicleConfig::load(&[&path]).unwrap_err().to_string();
    assert!(
        err.contains("airframe.mas_kg") && err.contains("7.0") && err.contains("bad.toml"),
        "{err}"
    );
}

#[test]
fn missing_key_is_refused() {
    let err = error_for("airframe.iyy_kgm2", None);
    assert!(
        err.contains("missing key `airframe.iyy_kgm2`") && err.contains("none"),
        "{err}"
    );
}

#[test]
fn negative_mass_is_refused() {
    let err = error_for("airframe.mass_kg", Some("mass_kg = -7.34"));
    assert!(
        err.contains("airframe.mass_kg") && err.contains("-7.34"),
        "{err}"
    );
}

#[test]
fn non_positive_inertia_is_refused() {
    let err = error_for("airframe.ixx_kgm2", Some("ixx_kgm2 = 0.0"));
    assert!(
        err.contains("airframe.ixx_kgm2") && err.contains("= 0"),
        "{err}"
    );
}

#[test]
fn non_positive_thrust_coefficient_is_refused() {
    let err = error_for("airframe.ct_ns2", Some("ct_ns2 = -1e-3"));
    assert!(
        err.contains("airframe.ct_ns2") && err.contains("-0.001"),
        "{err}"
    );
}

#[test]
fn non_finite_values_are_refused() {
    let err = error_for("airframe.izz_kgm2", Some("izz_kgm2 = nan"));
    assert!(
        err.contains("airframe.izz_kgm2") && err.contains("nan") && err.contains("finite"),
        "{err}"
    );
    let err = error_for("limits.speed_xy_mps", Some("speed_xy_mps = inf"));
    assert!(
        err.contains("limits.speed_xy_mps") && err.contains("inf"),
        "{err}"
    );
}

#[test]
fn a_string_where_a_number_belongs_is_refused() {
    let err = error_for("airframe.mass_kg", Some("mass_kg = \"heavy\""));
    assert!(
        err.contains("airframe.mass_kg") && err.contains("heavy") && err.contains("not a number"),
        "{err}"
    );
}

#[test]
fn broken_toml_is_refused() {
    let err = error_for("airframe.mass_kg", Some("mass_kg = = 7"));
    assert!(
        err.contains("not valid TOML") && err.contains("mass_kg"),
        "{err}"
    );
}

#[test]
fn cross_checks_name_the_key_and_value() {
    let err = error_for("airframe.omega_max_radps", Some("omega_max_radps = 120.0"));
    assert!(
        err.contains("airframe.omega_max_radps") && err.contains("120") && err.contains("lift"),
        "{err}"
    );
    let err = error_for("sim.physics_rate_hz", Some("physics_rate_hz = 3000"));
    assert!(
        err.contains("sim.physics_rate_hz") && err.contains("3000") && err.contains("divides"),
        "{err}"
    );
    let err = error_for(
        "limits.omega_spin_armed_radps",
        Some("omega_spin_armed_radps = 50.0"),
    );
    assert!(
        err.contains("limits.omega_spin_armed_radps") && err.contains("50"),
        "{err}"
    );
}

#[test]
fn a_bad_overlay_is_blamed_not_the_base() {
    let dir = tempfile::tempdir().unwrap();
    let overlay = dir.path().join("overlay.toml");
    std::fs::write(&overlay, "[airframe]\nmass_kg = 0\n").unwrap();
    let err = VehicleConfig::load(&[repo_path("params/firedrone.toml"), overlay.clone()])
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with(&overlay.display().to_string()) && err.contains("`airframe.mass_kg` = 0"),
        "{err}"
    );
}

#[test]
fn missing_file_is_named() {
    let err = VehicleConfig::load(&["/nonexistent/params.toml"])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("/nonexistent/params.toml") && err.contains("cannot read"),
        "{err}"
    );
}
