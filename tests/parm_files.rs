//! ArduPilot parameter files (`.parm`): what MAVProxy's `param save` writes loads back to the
//! same values; a bad value is refused with its file, line and name; names this vehicle lacks
//! are skipped in one warning; typos get a "did you mean".

use std::fmt::Write as _;
use std::path::PathBuf;

use firedrone_sitl::builtin::DEFAULT_PARAMS;
use firedrone_sitl::params::{Key, PARAMS, ParamSet};

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> PathBuf {
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Why the built-in set with the overlay `name` holding `text` is refused.
fn refusal(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let overlay = write(dir, name, text);
    ParamSet::load(&[PathBuf::from(DEFAULT_PARAMS), overlay])
        .unwrap_err()
        .to_string()
}

/// Every parameter as MAVProxy's `param save` writes it: the MAVLink name padded to 16, the
/// value as the float32 PARAM_VALUE carried it, printed with `%f`.
fn mavproxy_save(set: &ParamSet) -> String {
    let mut out = String::new();
    for (def, value) in set.iter() {
        let wire = (value * def.mav_scale) as f32;
        writeln!(out, "{:<16} {:.6}", def.mav_name, wire).unwrap();
    }
    out
}

#[test]
fn a_mavproxy_param_save_loads_back_to_the_same_values() {
    let base = ParamSet::load(&[DEFAULT_PARAMS]).unwrap();
    // Change a few values first, so the round trip is not only of the defaults.
    let mut changed = base.clone();
    let here = std::path::Path::new("gcs");
    changed
        .set(Key::VEHICLE_RTL_ALT_M.index(), 42.5, here)
        .unwrap();
    changed
        .set(Key::FLIGHT_MODES_MODE3.index(), 6.0, here)
        .unwrap();
    changed
        .set(Key::RC_CH1_MIN_US.index(), 988.0, here)
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let saved = write(&dir, "saved.parm", &mavproxy_save(&changed));
    let loaded = ParamSet::load(&[PathBuf::from(DEFAULT_PARAMS), saved]).unwrap();
    assert!(loaded.warnings().is_empty(), "{:?}", loaded.warnings());
    let mut worst = 0.0_f64;
    for (i, def) in PARAMS.iter().enumerate() {
        let (want, got) = (changed.value(i), loaded.value(i));
        // float32 and six decimals on the way: relative 1e-6, or 1e-6 absolute near zero.
        let error = (got - want).abs() / want.abs().max(1.0);
        assert!(
            error <= 1e-6,
            "{}: saved {want}, loaded {got}",
            def.mav_name
        );
        worst = worst.max(error);
    }
    assert_eq!(loaded.get(Key::VEHICLE_RTL_ALT_M), 42.5);
    assert_eq!(loaded.get(Key::FLIGHT_MODES_MODE3), 6.0);
    assert_eq!(loaded.get(Key::RC_CH1_MIN_US), 988.0);
    assert!(worst < 1e-6, "worst relative error {worst}");
}

#[test]
fn a_bad_value_is_refused_with_its_file_line_and_name() {
    let dir = tempfile::tempdir().unwrap();
    let e = refusal(&dir, "bad.parm", "# tuning\nRTL_ALT,1500\nFRAME_CLASS 2\n");
    assert!(
        e.starts_with(&format!(
            "{}:3: FRAME_CLASS 2: must be 1 (frame class",
            dir.path().join("bad.parm").display()
        )),
        "{e}"
    );
    let e = refusal(&dir, "scaled.parm", "RTL_ALT -100\n");
    assert!(
        e.contains(":1: RTL_ALT -100 (`vehicle.rtl_alt_m` = -1 m): must be in [0, 1000] m"),
        "{e}"
    );
    let e = refusal(&dir, "garbled.parm", "RTL_ALT fifteen\n");
    assert!(e.ends_with(":1: RTL_ALT fifteen: not a number"), "{e}");
}

#[test]
fn names_this_vehicle_lacks_are_skipped_in_one_warning() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(
        &dir,
        "copter.parm",
        "FRAME_CLASS 1\nEK3_ENABLE 1\nRTL_ALT 2000\nSIM_WIND_SPDD 4\n",
    );
    let set = ParamSet::load(&[PathBuf::from(DEFAULT_PARAMS), file.clone()]).unwrap();
    assert_eq!(set.get(Key::VEHICLE_RTL_ALT_M), 20.0);
    assert_eq!(
        set.warnings(),
        [format!(
            "{}: skipped 2 parameters this vehicle does not have: EK3_ENABLE (line 2), \
             SIM_WIND_SPDD (line 4; did you mean `SIM_WIND_SPD`?)",
            file.display()
        )]
    );
}

#[test]
fn a_toml_typo_or_a_mavlink_name_in_toml_gets_a_hint() {
    let dir = tempfile::tempdir().unwrap();
    let e = refusal(&dir, "typo.toml", "[wind]\nsped_mps = 3\n");
    assert!(
        e.ends_with("unknown key `wind.sped_mps` = 3; did you mean `wind.speed_mps`?"),
        "{e}"
    );
    let e = refusal(&dir, "mav.toml", "SIM_WIND_SPD = 3\n");
    assert!(
        e.ends_with(
            "; SIM_WIND_SPD is the MAVLink name of `wind.speed_mps` (a TOML file uses the key)"
        ),
        "{e}"
    );
}
