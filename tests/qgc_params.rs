//! QGroundControl's ArduCopter pages (../shared/qgc-notes.md): every parameter they read
//! without allowing it to be missing exists, with values under which every setup component
//! counts as complete; the names that would switch QGC to another vehicle's pages do not; the
//! flight-mode switch (FLTMODE_CH, FLTMODE1-6) selects modes from an RC override.
#![allow(deprecated)]

mod common;

use common::gcs::Gcs;
use firedrone_sitl::builtin::DEFAULT_PARAMS;
use firedrone_sitl::mavlink::dialect::*;
use firedrone_sitl::params::{Effect, Key, PARAMS, ParamSet, index_of_mav_name};
use firedrone_sitl::vehicle::FlightMode;

/// The names of the note's "must exist for a quad" table (QGroundControl v5.0.8).
const QGC_READS: &[&str] = &[
    // Airframe, Radio, Sensors components on connect.
    "FRAME_CLASS",
    "RCMAP_ROLL",
    "RCMAP_PITCH",
    "RCMAP_YAW",
    "RCMAP_THROTTLE",
    "RC1_MIN",
    "RC1_MAX",
    "RC1_TRIM",
    "RC2_MIN",
    "RC2_MAX",
    "RC2_TRIM",
    "RC3_MIN",
    "RC3_MAX",
    "RC3_TRIM",
    "RC4_MIN",
    "RC4_MAX",
    "RC4_TRIM",
    "COMPASS_DEV_ID",
    "COMPASS_DEV_ID2",
    "COMPASS_DEV_ID3",
    "COMPASS_USE",
    "COMPASS_USE2",
    "COMPASS_USE3",
    "COMPASS_OFS_X",
    "COMPASS_OFS_Y",
    "COMPASS_OFS_Z",
    "COMPASS_OFS2_X",
    "COMPASS_OFS2_Y",
    "COMPASS_OFS2_Z",
    "COMPASS_OFS3_X",
    "COMPASS_OFS3_Y",
    "COMPASS_OFS3_Z",
    "INS_ACCOFFS_X",
    "INS_ACCOFFS_Y",
    "INS_ACCOFFS_Z",
    // Summary pages.
    "FLTMODE1",
    "FLTMODE2",
    "FLTMODE3",
    "FLTMODE4",
    "FLTMODE5",
    "FLTMODE6",
    "BATT_MONITOR",
    "ARMING_CHECK",
    "COMPASS_DEC",
    // Flight Modes page: RC6..RC16_OPTION (no CH7_OPT).
    "RC6_OPTION",
    "RC7_OPTION",
    "RC8_OPTION",
    "RC9_OPTION",
    "RC10_OPTION",
    "RC11_OPTION",
    "RC12_OPTION",
    "RC13_OPTION",
    "RC14_OPTION",
    "RC15_OPTION",
    "RC16_OPTION",
    // Sensors page.
    "AHRS_ORIENTATION",
    "COMPASS_AUTODEC",
    "COMPASS_CAL_FIT",
    // Safety page.
    "FS_GCS_ENABLE",
    "FS_THR_ENABLE",
    "FS_THR_VALUE",
    "FENCE_ACTION",
    "FENCE_ENABLE",
    "FENCE_TYPE",
    "FENCE_ALT_MAX",
    "FENCE_MARGIN",
    "FENCE_RADIUS",
    "LAND_SPEED",
    "RTL_ALT",
    "RTL_LOIT_TIME",
    "RTL_ALT_FINAL",
    // Tuning page, basic and advanced.
    "ATC_RAT_RLL_P",
    "ATC_RAT_RLL_I",
    "ATC_RAT_PIT_P",
    "ATC_RAT_PIT_I",
    "PSC_ACCZ_P",
    "PSC_ACCZ_I",
    "MOT_SPIN_ARM",
    "MOT_SPIN_MIN",
    "AUTOTUNE_AXES",
    "TUNE",
    "TUNE_MIN",
    "TUNE_MAX",
    "ATC_ANG_RLL_P",
    "ATC_ANG_PIT_P",
    "ATC_ANG_YAW_P",
    "ATC_RAT_RLL_D",
    "ATC_RAT_PIT_D",
    "ATC_RAT_YAW_P",
    "ATC_RAT_YAW_I",
    // Fly-view toolbar.
    "BATT_FS_LOW_ACT",
    "BATT_LOW_VOLT",
    "BATT_LOW_MAH",
    "BATT_FS_CRT_ACT",
    "BATT_CRT_VOLT",
    "BATT_CRT_MAH",
    "FS_GCS_TIMEOUT",
    "FS_OPTIONS",
];

/// Names whose presence switches QGroundControl to other pages or demands names ArduCopter
/// 4.5 lacks (the note's "must not exist" and the guarded trios).
const QGC_MUST_NOT_SEE: &[&str] = &[
    "MODE1",
    "CH7_OPT",
    "MNT1_TYPE",
    "COMPASS_PRIO1_ID",
    "COMPASS_ORIENT2",
    "BARO1_DEVID",
];

/// The default MAVLink value of `name` (as PARAM_VALUE carries it).
fn default(set: &ParamSet, name: &str) -> f64 {
    let i = index_of_mav_name(name).unwrap_or_else(|| panic!("{name} is missing"));
    set.value(i) * PARAMS[i].mav_scale
}

#[test]
fn every_name_qgroundcontrol_reads_exists_and_none_it_must_not_see() {
    let set = ParamSet::load(&[DEFAULT_PARAMS]).unwrap();
    let missing: Vec<&str> = QGC_READS
        .iter()
        .copied()
        .filter(|n| index_of_mav_name(n).is_none())
        .collect();
    assert_eq!(missing, Vec::<&str>::new());
    // The Radio page reads TRIM, MAX and REVERSED of every channel whose MIN exists.
    for n in 1..=18 {
        if index_of_mav_name(&format!("RC{n}_MIN")).is_some() {
            for field in ["TRIM", "MAX", "REVERSED"] {
                let name = format!("RC{n}_{field}");
                assert!(index_of_mav_name(&name).is_some(), "{name} is missing");
            }
        }
    }
    for name in QGC_MUST_NOT_SEE {
        assert_eq!(index_of_mav_name(name), None, "{name} must not exist");
    }
    assert_eq!(QGC_READS.len(), 98);
    // Each has a default within its range (the set loaded, so it is), and a meaning.
    for name in QGC_READS {
        let def = &PARAMS[index_of_mav_name(name).unwrap()];
        assert!(!def.doc.is_empty(), "{name}");
        assert!(default(&set, name).is_finite(), "{name}");
    }
}

#[test]
fn the_defaults_make_every_setup_component_complete() {
    let set = ParamSet::load(&[DEFAULT_PARAMS]).unwrap();
    let d = |name: &str| default(&set, name);
    // Airframe: a frame class (0 is "no frame").
    assert_eq!((d("FRAME_CLASS"), d("FRAME_TYPE")), (1.0, 1.0));
    // Radio: every stick mapped, and a calibration other than ArduPilot's untouched 1100/1900/1500.
    let maps = ["RCMAP_ROLL", "RCMAP_PITCH", "RCMAP_THROTTLE", "RCMAP_YAW"].map(d);
    assert_eq!(maps, [1.0, 2.0, 3.0, 4.0]);
    let calibrated = maps.iter().any(|&ch| {
        let c = |f: &str| d(&format!("RC{ch}_{f}"));
        (c("MIN"), c("MAX"), c("TRIM")) != (1100.0, 1900.0, 1500.0)
    });
    assert!(calibrated);
    // Sensors: each compass in use has non-zero offsets in QGC's range; the accelerometer has
    // offsets not all zero.
    for (id, usage, ofs) in [("", "", "OFS"), ("2", "2", "OFS2"), ("3", "3", "OFS3")] {
        if d(&format!("COMPASS_DEV_ID{id}")) != 0.0 && d(&format!("COMPASS_USE{usage}")) != 0.0 {
            for axis in ["X", "Y", "Z"] {
                let v = d(&format!("COMPASS_{ofs}_{axis}"));
                assert!(v != 0.0 && v.abs() <= 400.0, "COMPASS_{ofs}_{axis} = {v}");
            }
        }
    }
    assert_ne!(d("COMPASS_DEV_ID"), 0.0);
    let acc = ["INS_ACCOFFS_X", "INS_ACCOFFS_Y", "INS_ACCOFFS_Z"].map(d);
    assert!(
        acc.iter().any(|&a| a != 0.0) && acc.iter().all(|a| a.abs() <= 3.5),
        "{acc:?}"
    );
    // Power: a monitor.
    assert_eq!(d("BATT_MONITOR"), 4.0);
    // QGC's ranges for the Safety page's sliders hold the defaults.
    assert!((910.0..=1100.0).contains(&d("FS_THR_VALUE")));
    assert!((30.0..=200.0).contains(&d("LAND_SPEED")));
    assert!((200.0..=300_000.0).contains(&d("RTL_ALT")));
}

#[test]
fn frame_and_page_only_parameters_say_what_they_are() {
    let frame = &PARAMS[index_of_mav_name("FRAME_CLASS").unwrap()];
    assert_eq!(frame.check(1.0), Ok(()));
    let refusal = frame.check(2.0).unwrap_err();
    assert!(
        refusal.starts_with("must be 1 (frame class: 1 QUAD"),
        "{refusal}"
    );
    let offset = &PARAMS[index_of_mav_name("COMPASS_OFS_X").unwrap()];
    assert_eq!(offset.effect, Effect::NoEffect);
    assert!(
        offset
            .meaning()
            .ends_with("; accepted, no effect in simulation")
    );
    let fltmode = &PARAMS[index_of_mav_name("FLTMODE1").unwrap()];
    assert_eq!(fltmode.effect, Effect::Acts);
    assert_eq!(fltmode.meaning(), fltmode.doc);
}

/// Channel 5 (FLTMODE_CH) held at `pwm` by RC override for `seconds`.
fn switch(g: &mut Gcs, pwm: u16, seconds: f64) {
    for _ in 0..(seconds * 10.0).round() as usize {
        g.send(MavMessage::RC_CHANNELS_OVERRIDE(
            RC_CHANNELS_OVERRIDE_DATA {
                chan5_raw: pwm,
                chan1_raw: u16::MAX,
                chan2_raw: u16::MAX,
                chan3_raw: u16::MAX,
                chan4_raw: u16::MAX,
                chan6_raw: u16::MAX,
                chan7_raw: u16::MAX,
                chan8_raw: u16::MAX,
                target_system: 1,
                target_component: 1,
                ..Default::default()
            },
        ));
        g.run(0.1);
    }
}

#[test]
fn the_mode_switch_selects_fltmode1_to_6() {
    let mut g = Gcs::airborne(10.0);
    let before = g.vehicle.autopilot().mode();
    // FLTMODE5 (LOITER) at 1700 µs: held 100 ms is not yet a move, 300 ms is.
    switch(&mut g, 1700, 0.1);
    assert_eq!(g.vehicle.autopilot().mode(), before);
    switch(&mut g, 1700, 0.3);
    assert_eq!(g.vehicle.autopilot().mode(), FlightMode::Loiter);
    // FLTMODE1 (ALT_HOLD) at 1100 µs.
    switch(&mut g, 1100, 0.5);
    assert_eq!(g.vehicle.autopilot().mode(), FlightMode::AltHold);
    // A new FLTMODE1 over MAVLink acts at the next move of the switch.
    assert!(g.set_param("FLTMODE1", 6.0));
    switch(&mut g, 1700, 0.5);
    switch(&mut g, 1100, 0.5);
    assert_eq!(g.vehicle.autopilot().mode(), FlightMode::Rtl);
}

#[test]
fn batt_monitor_0_removes_the_battery_and_other_monitors_are_refused() {
    let mut g = Gcs::new();
    assert!(g.vehicle.battery_monitor().is_some());
    assert!(g.set_param("BATT_MONITOR", 0.0));
    g.run(0.5);
    assert!(g.vehicle.battery_monitor().is_none());
    g.set_param("BATT_MONITOR", 3.0);
    assert_eq!(g.vehicle.params().get(Key::BATTERY_MONITOR), 0.0);
    assert!(g.set_param("BATT_MONITOR", 4.0));
    assert!(g.vehicle.battery_monitor().is_some());
}

#[test]
fn do_set_servo_drives_only_outputs_without_a_function() {
    let mut g = Gcs::new();
    let servo = |g: &mut Gcs, out: f32| {
        g.command(
            MavCmd::MAV_CMD_DO_SET_SERVO,
            [out, 1500.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        )
    };
    assert_eq!(servo(&mut g, 10.0), MavResult::MAV_RESULT_ACCEPTED);
    // 10: a camera trigger, ArduPilot's function number.
    assert!(g.set_param("SERVO10_FUNCTION", 10.0));
    g.take();
    assert_ne!(servo(&mut g, 10.0), MavResult::MAV_RESULT_ACCEPTED);
    let texts = Gcs::status_texts(&g.take());
    assert!(
        texts
            .iter()
            .any(|t| t.contains("output 10 is in use (SERVO10_FUNCTION 10)")),
        "{texts:?}"
    );
    // 51-66 are RC passthrough, which DO_SET_SERVO may drive.
    assert!(g.set_param("SERVO10_FUNCTION", 53.0));
    assert_eq!(servo(&mut g, 10.0), MavResult::MAV_RESULT_ACCEPTED);
    // The launcher's trigger (LNCH_SERVO_CH 9) cannot be given another function.
    g.set_param("SERVO9_FUNCTION", 10.0);
    assert_eq!(g.vehicle.params().get(Key::SERVO_OUT9_FUNCTION), 0.0);
}
