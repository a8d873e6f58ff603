//! Builds the telemetry messages from the vehicle's state (wire units: mm, cm/s, cdeg, e7).

use mavlink::MessageData;
use nalgebra::Vector3;

use crate::control::{Setpoint, heading_of};
use crate::dynamics::Outcome;
use crate::mavlink::dialect::*;
use crate::mavlink::identity::{FLIGHT_SW_VERSION, arducopter_mode_number};
use crate::sim::SimVehicle;
use crate::vehicle::{FlightMode, GuidedTarget, MissionState};

fn time_boot_ms(v: &SimVehicle) -> u32 {
    (v.time().as_micros() / 1000) as u32
}

fn e7(deg: f64) -> i32 {
    (deg * 1e7).round() as i32
}

fn cdeg_heading(rad: f64) -> u16 {
    (rad.to_degrees().rem_euclid(360.0) * 100.0).round() as u16 % 36000
}

pub fn heartbeat(v: &SimVehicle) -> MavMessage {
    let ap = v.autopilot();
    let mut base = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        | MavModeFlag::MAV_MODE_FLAG_STABILIZE_ENABLED;
    if ap.mode().controls_position() {
        base |= MavModeFlag::MAV_MODE_FLAG_GUIDED_ENABLED;
    }
    if ap.mode() == FlightMode::Auto {
        base |= MavModeFlag::MAV_MODE_FLAG_AUTO_ENABLED;
    }
    if ap.is_armed() {
        base |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
    }
    let status = if ap.is_armed() && ap.failsafe_active() {
        MavState::MAV_STATE_CRITICAL
    } else if ap.is_armed() {
        MavState::MAV_STATE_ACTIVE
    } else {
        MavState::MAV_STATE_STANDBY
    };
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: arducopter_mode_number(ap.mode()),
        mavtype: MavType::MAV_TYPE_QUADROTOR,
        autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
        base_mode: base,
        system_status: status,
        mavlink_version: 3,
    })
}

/// Health bits: what the sensors and the estimator say, PREARM_CHECK while arming would pass,
/// and the geofence bit set as ArduPilot sets it while no fence is breached (MAVProxy reports
/// a breach when it is clear).
fn health_bits(v: &SimVehicle) -> MavSysStatusSensor {
    const GEOFENCE: u32 = 1_048_576;
    let h = v.world().sensors().health();
    let ekf = v.world().estimator_status();
    let battery = v.battery_monitor().is_some();
    let mut bits = sensor_bits();
    for (ok, bit) in [
        (h.gyro, MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_GYRO),
        (h.accel, MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_ACCEL),
        (h.mag, MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_MAG),
        (
            h.baro,
            MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE,
        ),
        (h.gps, MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_GPS),
        (ekf.attitude, MavSysStatusSensor::MAV_SYS_STATUS_AHRS),
        (
            ekf.has_position(),
            MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL,
        ),
        (battery, MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_BATTERY),
        (
            v.autopilot().prearm_ok(),
            MavSysStatusSensor::MAV_SYS_STATUS_PREARM_CHECK,
        ),
    ] {
        if !ok {
            bits.remove(bit);
        }
    }
    bits | MavSysStatusSensor::from_bits_retain(GEOFENCE)
}

/// Sensors this vehicle has, all present, enabled and healthy (a simulation has no faults yet).
fn sensor_bits() -> MavSysStatusSensor {
    const GYRO: u32 = 1;
    const ACCEL: u32 = 2;
    const MAG: u32 = 4;
    const BARO: u32 = 8;
    const GPS: u32 = 32;
    const RATE_CONTROL: u32 = 1024;
    const ATTITUDE: u32 = 2048;
    const YAW: u32 = 4096;
    const Z: u32 = 8192;
    const XY: u32 = 16384;
    const MOTORS: u32 = 32768;
    const AHRS: u32 = 2_097_152;
    const BATTERY: u32 = 33_554_432;
    const PREARM_CHECK: u32 = 268_435_456;
    MavSysStatusSensor::from_bits_truncate(
        GYRO | ACCEL
            | MAG
            | BARO
            | GPS
            | RATE_CONTROL
            | ATTITUDE
            | YAW
            | Z
            | XY
            | MOTORS
            | AHRS
            | BATTERY
            | PREARM_CHECK,
    )
}

pub fn autopilot_version(v: &SimVehicle) -> MavMessage {
    let caps = MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2
        | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_INT
        | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT
        | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_COMMAND_INT
        | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
        | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT;
    #[allow(deprecated)]
    let caps = caps | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT;
    MavMessage::AUTOPILOT_VERSION(AUTOPILOT_VERSION_DATA {
        capabilities: caps,
        uid: 0x4644_5349_544c_0000 | v.autopilot().sysid() as u64,
        flight_sw_version: FLIGHT_SW_VERSION,
        middleware_sw_version: 0,
        os_sw_version: 0,
        board_version: 0,
        vendor_id: 0,
        product_id: 0,
        flight_custom_version: *b"fdsitl01",
        middleware_custom_version: [0; 8],
        os_custom_version: [0; 8],
        uid2: [0; 18],
    })
}

/// QGroundControl still asks for it (MAV_CMD_REQUEST_PROTOCOL_VERSION), though it is deprecated.
#[allow(deprecated)]
pub fn protocol_version() -> MavMessage {
    MavMessage::PROTOCOL_VERSION(PROTOCOL_VERSION_DATA {
        version: 200,
        min_version: 100,
        max_version: 200,
        spec_version_hash: [0; 8],
        library_version_hash: [0; 8],
    })
}

/// The launcher's state as NAMED_VALUE_INT: ROCKETS (rounds loaded) and LNCH_ARM (0 or 1).
pub fn launcher_values(v: &SimVehicle) -> [MavMessage; 2] {
    let l = v.autopilot().launcher();
    let value = |name: &str, value: i32| {
        MavMessage::NAMED_VALUE_INT(NAMED_VALUE_INT_DATA {
            time_boot_ms: time_boot_ms(v),
            value,
            name: name.into(),
        })
    };
    [
        value("ROCKETS", l.loaded() as i32),
        value("LNCH_ARM", l.is_armed() as i32),
    ]
}

/// The launcher's state and the last launch's score (the dialect's LAUNCHER_STATUS).
pub fn launcher_status(v: &SimVehicle) -> MavMessage {
    let l = v.autopilot().launcher();
    let impact = v.last_impact();
    let point = impact.map(|i| i.point.cast::<f32>());
    MavMessage::LAUNCHER_STATUS(LAUNCHER_STATUS_DATA {
        last_launch_usec: l.last_fire().map_or(0, |t| t.as_micros()),
        impact_x: point.map_or(f32::NAN, |p| p.x),
        impact_y: point.map_or(f32::NAN, |p| p.y),
        impact_z: point.map_or(f32::NAN, |p| p.z),
        miss_distance: impact
            .and_then(|i| i.miss_distance)
            .map_or(f32::NAN, |m| m as f32),
        rounds_loaded: l.loaded().min(255) as u8,
        armed: l.is_armed() as u8,
        through_window: impact.is_some_and(|i| i.outcome == Outcome::ThroughWindow) as u8,
    })
}

/// Where the mission is (MISSION_CURRENT; total excludes home, as ArduPilot reports it).
pub fn mission_current(v: &SimVehicle) -> MavMessage {
    let ap = v.autopilot();
    let plan = ap.mission();
    let state = match ap.mission_state() {
        MissionState::NoMission => crate::mavlink::dialect::MissionState::MISSION_STATE_NO_MISSION,
        MissionState::NotStarted => {
            crate::mavlink::dialect::MissionState::MISSION_STATE_NOT_STARTED
        }
        MissionState::Active => crate::mavlink::dialect::MissionState::MISSION_STATE_ACTIVE,
        MissionState::Paused => crate::mavlink::dialect::MissionState::MISSION_STATE_PAUSED,
        MissionState::Complete => crate::mavlink::dialect::MissionState::MISSION_STATE_COMPLETE,
    };
    MavMessage::MISSION_CURRENT(MISSION_CURRENT_DATA {
        seq: if plan.is_empty() {
            0
        } else {
            ap.mission_seq() as u16
        },
        total: if plan.is_empty() {
            u16::MAX
        } else {
            plan.len() as u16
        },
        mission_state: state,
        mission_mode: if ap.mode() == FlightMode::Auto { 1 } else { 2 },
        mission_id: 0,
        fence_id: 0,
        rally_points_id: 0,
    })
}

/// The message with id `msg_id`, if this vehicle can send it. `unix_us` is the wall-clock epoch
/// at simulated time zero (SYSTEM_TIME).
#[allow(deprecated)] // PROTOCOL_VERSION: QGroundControl still asks for it
pub fn build(msg_id: u32, v: &SimVehicle, unix_us: u64) -> Option<MavMessage> {
    Some(match msg_id {
        HEARTBEAT_DATA::ID => heartbeat(v),
        SYS_STATUS_DATA::ID => sys_status(v),
        SYSTEM_TIME_DATA::ID => system_time(v, unix_us),
        GPS_RAW_INT_DATA::ID => gps_raw_int(v),
        ATTITUDE_DATA::ID => attitude(v),
        ATTITUDE_QUATERNION_DATA::ID => attitude_quaternion(v),
        LOCAL_POSITION_NED_DATA::ID => local_position_ned(v),
        GLOBAL_POSITION_INT_DATA::ID => global_position_int(v),
        SERVO_OUTPUT_RAW_DATA::ID => servo_output_raw(v),
        VFR_HUD_DATA::ID => vfr_hud(v),
        POSITION_TARGET_LOCAL_NED_DATA::ID => position_target_local_ned(v),
        BATTERY_STATUS_DATA::ID => battery_status(v)?,
        HOME_POSITION_DATA::ID => home_position(v),
        LAUNCHER_STATUS_DATA::ID => launcher_status(v),
        MISSION_CURRENT_DATA::ID => mission_current(v),
        EXTENDED_SYS_STATE_DATA::ID => extended_sys_state(v),
        AUTOPILOT_VERSION_DATA::ID => autopilot_version(v),
        PROTOCOL_VERSION_DATA::ID => protocol_version(),
        EKF_STATUS_REPORT_DATA::ID => ekf_status_report(v),
        AHRS_DATA::ID => ahrs(),
        AHRS2_DATA::ID => ahrs2(v),
        SIMSTATE_DATA::ID => simstate(v),
        VIBRATION_DATA::ID => vibration(v),
        POWER_STATUS_DATA::ID => power_status(),
        NAV_CONTROLLER_OUTPUT_DATA::ID => nav_controller_output(v),
        WIND_DATA::ID => wind(v),
        _ => return None,
    })
}

/// The battery monitor's reading (zeros without one).
fn sys_status(v: &SimVehicle) -> MavMessage {
    let b = v.battery_monitor().unwrap_or(crate::sim::Battery {
        consumed_mah: 0.0,
        current_a: 0.0,
        voltage_v: 0.0,
        remaining_pct: 0.0,
    });
    MavMessage::SYS_STATUS(SYS_STATUS_DATA {
        onboard_control_sensors_present: sensor_bits(),
        onboard_control_sensors_enabled: sensor_bits(),
        onboard_control_sensors_health: health_bits(v),
        load: 100,
        voltage_battery: (b.voltage_v * 1000.0) as u16,
        current_battery: (b.current_a * 100.0).min(32767.0) as i16,
        battery_remaining: b.remaining_pct.round() as i8,
        drop_rate_comm: 0,
        errors_comm: 0,
        errors_count1: 0,
        errors_count2: 0,
        errors_count3: 0,
        errors_count4: 0,
        onboard_control_sensors_present_extended: MavSysStatusSensorExtended::empty(),
        onboard_control_sensors_enabled_extended: MavSysStatusSensorExtended::empty(),
        onboard_control_sensors_health_extended: MavSysStatusSensorExtended::empty(),
    })
}

fn system_time(v: &SimVehicle, unix_us: u64) -> MavMessage {
    MavMessage::SYSTEM_TIME(SYSTEM_TIME_DATA {
        time_unix_usec: unix_us + v.time().as_micros(),
        time_boot_ms: time_boot_ms(v),
    })
}

/// The estimate's attitude and rates.
fn attitude(v: &SimVehicle) -> MavMessage {
    let e = v.estimate();
    let (roll, pitch, yaw) = e.attitude.euler_angles();
    MavMessage::ATTITUDE(ATTITUDE_DATA {
        time_boot_ms: time_boot_ms(v),
        roll: roll as f32,
        pitch: pitch as f32,
        yaw: yaw as f32,
        rollspeed: e.rate.x as f32,
        pitchspeed: e.rate.y as f32,
        yawspeed: e.rate.z as f32,
    })
}

fn attitude_quaternion(v: &SimVehicle) -> MavMessage {
    let e = v.estimate();
    let q = e.attitude.quaternion();
    MavMessage::ATTITUDE_QUATERNION(ATTITUDE_QUATERNION_DATA {
        time_boot_ms: time_boot_ms(v),
        q1: q.w as f32,
        q2: q.i as f32,
        q3: q.j as f32,
        q4: q.k as f32,
        rollspeed: e.rate.x as f32,
        pitchspeed: e.rate.y as f32,
        yawspeed: e.rate.z as f32,
        repr_offset_q: [0.0; 4],
    })
}

fn local_position_ned(v: &SimVehicle) -> MavMessage {
    let e = v.estimate();
    MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
        time_boot_ms: time_boot_ms(v),
        x: e.position.x as f32,
        y: e.position.y as f32,
        z: e.position.z as f32,
        vx: e.velocity.x as f32,
        vy: e.velocity.y as f32,
        vz: e.velocity.z as f32,
    })
}

fn global_position_int(v: &SimVehicle) -> MavMessage {
    let e = v.estimate();
    let geo = v.autopilot().frame().to_geo(&e.position);
    let home = v.autopilot().home();
    MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
        time_boot_ms: time_boot_ms(v),
        lat: e7(geo.lat_deg),
        lon: e7(geo.lon_deg),
        alt: (geo.alt_m * 1000.0).round() as i32,
        relative_alt: ((home.z - e.position.z) * 1000.0).round() as i32,
        vx: (e.velocity.x * 100.0).round() as i16,
        vy: (e.velocity.y * 100.0).round() as i16,
        vz: (e.velocity.z * 100.0).round() as i16,
        hdg: cdeg_heading(heading_of(&e.attitude)),
    })
}

/// Rotor speeds as PWM, in ArduCopter's QUAD/X output order, as QGroundControl and log readers
/// expect.
fn servo_output_raw(v: &SimVehicle) -> MavMessage {
    let pwm = |output: u8| v.output_pwm(output);
    MavMessage::SERVO_OUTPUT_RAW(SERVO_OUTPUT_RAW_DATA {
        time_usec: v.time().as_micros() as u32,
        servo1_raw: pwm(1),
        servo2_raw: pwm(2),
        servo3_raw: pwm(3),
        servo4_raw: pwm(4),
        ..Default::default()
    })
}

/// Airspeed against the wind, throttle as the share of the rotors' most thrust.
fn vfr_hud(v: &SimVehicle) -> MavMessage {
    let e = v.estimate();
    let geo = v.autopilot().frame().to_geo(&e.position);
    let air = e.velocity - v.world().wind().velocity_ned();
    let airframe = &v.config().airframe;
    let thrust_max = 4.0 * airframe.thrust_coefficient * airframe.omega_max.powi(2);
    let thrust = v
        .world()
        .control_output()
        .map_or(0.0, |o| o.allocation.thrust);
    MavMessage::VFR_HUD(VFR_HUD_DATA {
        airspeed: air.norm() as f32,
        groundspeed: e.velocity.xy().norm() as f32,
        alt: geo.alt_m as f32,
        climb: -e.velocity.z as f32,
        heading: (cdeg_heading(heading_of(&e.attitude)) / 100) as i16,
        throttle: (100.0 * thrust / thrust_max).round().clamp(0.0, 100.0) as u16,
    })
}

/// The controller's setpoint, with the type mask naming what it holds.
fn position_target_local_ned(v: &SimVehicle) -> MavMessage {
    use PositionTargetTypemask as M;
    let position = M::POSITION_TARGET_TYPEMASK_X_IGNORE
        | M::POSITION_TARGET_TYPEMASK_Y_IGNORE
        | M::POSITION_TARGET_TYPEMASK_Z_IGNORE;
    let velocity = M::POSITION_TARGET_TYPEMASK_VX_IGNORE
        | M::POSITION_TARGET_TYPEMASK_VY_IGNORE
        | M::POSITION_TARGET_TYPEMASK_VZ_IGNORE;
    // Acceleration and yaw are never part of the setpoint sent.
    let unused = M::POSITION_TARGET_TYPEMASK_AX_IGNORE
        | M::POSITION_TARGET_TYPEMASK_AY_IGNORE
        | M::POSITION_TARGET_TYPEMASK_AZ_IGNORE
        | M::POSITION_TARGET_TYPEMASK_YAW_IGNORE
        | M::POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE;
    let zero = Vector3::zeros();
    let (p, vel, ignored) = match v.world().setpoint() {
        Setpoint::Position {
            position: p,
            velocity: vel,
            ..
        } if vel.norm() == 0.0 => (*p, *vel, unused | velocity),
        Setpoint::Position {
            position: p,
            velocity: vel,
            ..
        } => (*p, *vel, unused),
        Setpoint::Velocity { velocity: vel, .. } => (zero, *vel, unused | position),
        Setpoint::HorizontalClimb {
            north_east,
            climb_rate,
            ..
        } => (
            Vector3::new(north_east.x, north_east.y, 0.0),
            Vector3::new(0.0, 0.0, -climb_rate),
            unused
                | M::POSITION_TARGET_TYPEMASK_Z_IGNORE
                | M::POSITION_TARGET_TYPEMASK_VX_IGNORE
                | M::POSITION_TARGET_TYPEMASK_VY_IGNORE,
        ),
        _ => (zero, zero, M::all()),
    };
    let heading = match v.autopilot().guided_target() {
        GuidedTarget::Position { heading, .. } | GuidedTarget::PositionVelocity { heading, .. } => {
            heading
        }
        GuidedTarget::Velocity { .. } => 0.0,
    };
    MavMessage::POSITION_TARGET_LOCAL_NED(POSITION_TARGET_LOCAL_NED_DATA {
        time_boot_ms: time_boot_ms(v),
        x: p.x as f32,
        y: p.y as f32,
        z: p.z as f32,
        vx: vel.x as f32,
        vy: vel.y as f32,
        vz: vel.z as f32,
        afx: 0.0,
        afy: 0.0,
        afz: 0.0,
        yaw: heading as f32,
        yaw_rate: 0.0,
        type_mask: ignored,
        coordinate_frame: MavFrame::MAV_FRAME_LOCAL_NED,
    })
}

/// None without a battery monitor.
fn battery_status(v: &SimVehicle) -> Option<MavMessage> {
    let b = v.battery_monitor()?;
    let mut voltages = [u16::MAX; 10];
    voltages[0] = (b.voltage_v * 1000.0) as u16;
    Some(MavMessage::BATTERY_STATUS(BATTERY_STATUS_DATA {
        current_consumed: b.consumed_mah.round() as i32,
        energy_consumed: -1,
        temperature: i16::MAX,
        voltages,
        current_battery: (b.current_a * 100.0).min(32767.0) as i16,
        id: 0,
        battery_function: MavBatteryFunction::MAV_BATTERY_FUNCTION_ALL,
        mavtype: MavBatteryType::MAV_BATTERY_TYPE_LIPO,
        battery_remaining: b.remaining_pct.round() as i8,
        time_remaining: 0,
        charge_state: MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_OK,
        voltages_ext: [0; 4],
        mode: MavBatteryMode::MAV_BATTERY_MODE_UNKNOWN,
        fault_bitmask: MavBatteryFault::empty(),
    }))
}

fn home_position(v: &SimVehicle) -> MavMessage {
    let ap = v.autopilot();
    let (h, home) = (ap.home_geo(), ap.home());
    MavMessage::HOME_POSITION(HOME_POSITION_DATA {
        latitude: e7(h.lat_deg),
        longitude: e7(h.lon_deg),
        altitude: (h.alt_m * 1000.0).round() as i32,
        x: home.x as f32,
        y: home.y as f32,
        z: home.z as f32,
        q: [1.0, 0.0, 0.0, 0.0],
        approach_x: 0.0,
        approach_y: 0.0,
        approach_z: 0.0,
        time_usec: v.time().as_micros(),
    })
}

fn extended_sys_state(v: &SimVehicle) -> MavMessage {
    let landed_state = if v.is_landed() {
        MavLandedState::MAV_LANDED_STATE_ON_GROUND
    } else if matches!(v.autopilot().mode(), FlightMode::Land) {
        MavLandedState::MAV_LANDED_STATE_LANDING
    } else {
        MavLandedState::MAV_LANDED_STATE_IN_AIR
    };
    MavMessage::EXTENDED_SYS_STATE(EXTENDED_SYS_STATE_DATA {
        vtol_state: MavVtolState::MAV_VTOL_STATE_UNDEFINED,
        landed_state,
    })
}

/// Gyro drift estimates, accelerometer weight, renormalisation: a healthy DCM.
fn ahrs() -> MavMessage {
    MavMessage::AHRS(AHRS_DATA {
        omegaIx: 0.0,
        omegaIy: 0.0,
        omegaIz: 0.0,
        accel_weight: 0.0,
        renorm_val: 0.0,
        error_rp: 0.002,
        error_yaw: 0.002,
    })
}

/// The estimate's attitude and position.
fn ahrs2(v: &SimVehicle) -> MavMessage {
    let e = v.estimate();
    let geo = v.autopilot().frame().to_geo(&e.position);
    let (roll, pitch, yaw) = e.attitude.euler_angles();
    MavMessage::AHRS2(AHRS2_DATA {
        roll: roll as f32,
        pitch: pitch as f32,
        yaw: yaw as f32,
        altitude: geo.alt_m as f32,
        lat: e7(geo.lat_deg),
        lng: e7(geo.lon_deg),
    })
}

/// Rigid airframe, balanced rotors: no vibration is simulated.
fn vibration(v: &SimVehicle) -> MavMessage {
    MavMessage::VIBRATION(VIBRATION_DATA {
        time_usec: v.time().as_micros(),
        vibration_x: 0.0,
        vibration_y: 0.0,
        vibration_z: 0.0,
        clipping_0: 0,
        clipping_1: 0,
        clipping_2: 0,
    })
}

fn power_status() -> MavMessage {
    MavMessage::POWER_STATUS(POWER_STATUS_DATA {
        Vcc: 5000,
        Vservo: 0,
        flags: MavPowerStatus::MAV_POWER_STATUS_BRICK_VALID,
    })
}

/// The wind where the vehicle is, the direction it comes from in degrees (ArduPilot's
/// convention).
fn wind(v: &SimVehicle) -> MavMessage {
    let w = v.world().wind().velocity_ned();
    let speed = w.xy().norm();
    let from = if speed > 0.0 {
        (-w.y).atan2(-w.x).to_degrees().rem_euclid(360.0)
    } else {
        0.0
    };
    MavMessage::WIND(WIND_DATA {
        direction: from as f32,
        speed: speed as f32,
        speed_z: -w.z as f32,
    })
}

/// The receiver's last fix (not the estimate), or NO_FIX without one.
fn gps_raw_int(v: &SimVehicle) -> MavMessage {
    let sensors = v.world().sensors();
    let fix = sensors.last_fix().filter(|_| sensors.health().gps);
    let Some(f) = fix else {
        return MavMessage::GPS_RAW_INT(GPS_RAW_INT_DATA {
            time_usec: v.time().as_micros(),
            fix_type: GpsFixType::GPS_FIX_TYPE_NO_FIX,
            eph: u16::MAX,
            epv: u16::MAX,
            vel: u16::MAX,
            cog: u16::MAX,
            ..Default::default()
        });
    };
    let geo = v.autopilot().frame().to_geo(&f.position);
    let speed = f.velocity.xy().norm();
    MavMessage::GPS_RAW_INT(GPS_RAW_INT_DATA {
        time_usec: f.measured_at.as_micros(),
        lat: e7(geo.lat_deg),
        lon: e7(geo.lon_deg),
        alt: (geo.alt_m * 1000.0).round() as i32,
        eph: 121,
        epv: 200,
        vel: (speed * 100.0).round() as u16,
        cog: if speed > 0.2 {
            cdeg_heading(f.velocity.y.atan2(f.velocity.x))
        } else {
            0
        },
        fix_type: GpsFixType::GPS_FIX_TYPE_3D_FIX,
        satellites_visible: f.satellites,
        alt_ellipsoid: (geo.alt_m * 1000.0).round() as i32,
        h_acc: (f.h_acc * 1000.0).round() as u32,
        v_acc: (f.v_acc * 1000.0).round() as u32,
        vel_acc: 100,
        hdg_acc: 0,
        yaw: 0,
    })
}

/// The estimator's flags and test ratios, in EKF3's terms.
fn ekf_status_report(v: &SimVehicle) -> MavMessage {
    let e = v.world().estimator_status();
    let mut flags = EkfStatusFlags::empty();
    for (on, flag) in [
        (e.attitude, EkfStatusFlags::EKF_ATTITUDE),
        (e.velocity_horiz, EkfStatusFlags::EKF_VELOCITY_HORIZ),
        (e.velocity_vert, EkfStatusFlags::EKF_VELOCITY_VERT),
        (e.pos_horiz_rel, EkfStatusFlags::EKF_POS_HORIZ_REL),
        (e.pos_horiz_abs, EkfStatusFlags::EKF_POS_HORIZ_ABS),
        (e.pos_vert_abs, EkfStatusFlags::EKF_POS_VERT_ABS),
        (e.const_pos_mode, EkfStatusFlags::EKF_CONST_POS_MODE),
        (e.pred_pos_horiz_rel, EkfStatusFlags::EKF_PRED_POS_HORIZ_REL),
        (e.pred_pos_horiz_abs, EkfStatusFlags::EKF_PRED_POS_HORIZ_ABS),
        (e.uninitialized, EkfStatusFlags::EKF_UNINITIALIZED),
        (e.gps_glitching, EkfStatusFlags::EKF_GPS_GLITCHING),
    ] {
        if on {
            flags |= flag;
        }
    }
    MavMessage::EKF_STATUS_REPORT(EKF_STATUS_REPORT_DATA {
        flags,
        velocity_variance: e.velocity_ratio as f32,
        pos_horiz_variance: e.pos_horiz_ratio as f32,
        pos_vert_variance: e.pos_vert_ratio as f32,
        compass_variance: e.compass_ratio as f32,
        terrain_alt_variance: 0.0,
        airspeed_variance: 0.0,
    })
}

/// The true state, as ArduPilot SITL's SIMSTATE carries it: attitude, body accelerations (what
/// a perfect accelerometer reads: −g up at rest, thrust and drag over mass in flight) and rates.
fn simstate(v: &SimVehicle) -> MavMessage {
    let s = v.world().plant().state();
    let (roll, pitch, yaw) = s.attitude.euler_angles();
    let geo = v.autopilot().frame().to_geo(&s.position);
    let f = v.world().specific_force();
    MavMessage::SIMSTATE(SIMSTATE_DATA {
        roll: roll as f32,
        pitch: pitch as f32,
        yaw: yaw as f32,
        xacc: f.x as f32,
        yacc: f.y as f32,
        zacc: f.z as f32,
        xgyro: s.rate.x as f32,
        ygyro: s.rate.y as f32,
        zgyro: s.rate.z as f32,
        lat: e7(geo.lat_deg),
        lng: e7(geo.lon_deg),
    })
}

/// Desired attitude and the distance and bearing to the position target.
fn nav_controller_output(v: &SimVehicle) -> MavMessage {
    let e = v.estimate();
    let (nav_roll, nav_pitch, _) = v
        .world()
        .control_output()
        .map_or((0.0, 0.0, 0.0), |o| o.attitude_target.euler_angles());
    let (to_target, alt_error) = match v.world().setpoint() {
        Setpoint::Position { position, .. } => {
            let d = position - e.position;
            (Some(d.xy()), -d.z)
        }
        _ => (None, 0.0),
    };
    let bearing = |x: f64, y: f64| (y.atan2(x).to_degrees().round() as i16 + 360) % 360;
    let heading = heading_of(&e.attitude);
    let target_bearing =
        to_target.map_or(bearing(heading.cos(), heading.sin()), |d| bearing(d.x, d.y));
    MavMessage::NAV_CONTROLLER_OUTPUT(NAV_CONTROLLER_OUTPUT_DATA {
        nav_roll: nav_roll.to_degrees() as f32,
        nav_pitch: nav_pitch.to_degrees() as f32,
        nav_bearing: target_bearing,
        target_bearing,
        wp_dist: to_target.map_or(0, |d| d.norm().round().min(65_535.0) as u16),
        alt_error: alt_error as f32,
        aspd_error: 0.0,
        xtrack_error: 0.0,
    })
}
