//! Typed configuration built from a validated [`ParamSet`], with the checks that involve more
//! than one parameter.

use nalgebra::{Matrix3, Vector3};

use super::error::ParamError;
use super::rc::{OutputsConfig, RcConfig, outputs_config, rc_config};
use super::registry::Key;
use super::set::{ParamSet, whole};
use crate::camera::{CameraConfig, View};
use crate::control::{ControllerConfig, Gains, Limits};
use crate::dynamics::{
    Airframe, Environment, LandingGear, LaunchPulse, Rocket, WindConfig, WindProfile,
};
use crate::estimator::EstimatorConfig;
use crate::frames::frd_from_paper_body;
use crate::sensors::{BaroConfig, GpsConfig, ImuConfig, MagConfig, SensorConfig};

/// Simulation settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Physics step, µs (a whole number so that simulated time never drifts).
    pub step_us: u64,
    /// Simulated seconds per wall second when running live; 0 = as fast as possible.
    pub speedup: f64,
}

/// How the vehicle lands (ArduCopter's LAND_SPEED / LAND_ALT_LOW meaning).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LandingConfig {
    /// Final descent rate, m/s.
    pub speed: f64,
    /// Height above which the vehicle descends at the descent limit instead, m.
    pub alt_low: f64,
}

/// What a failsafe does (ArduCopter's SmartRTL and DO_LAND_START variants fly plain RTL here).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailsafeAction {
    None,
    Rtl,
    Land,
    Brake,
}

/// Stick flying (MANUAL_CONTROL and RC_CHANNELS_OVERRIDE), ArduCopter's meanings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PilotConfig {
    /// m/s.
    pub climb_rate: f64,
    /// m/s (already resolved: PILOT_SPEED_DN 0 means PILOT_SPEED_UP).
    pub descent_rate: f64,
    /// m/s.
    pub loiter_speed: f64,
    /// m/s².
    pub loiter_accel: f64,
    pub loiter_brake_accel: f64,
    /// rad/s.
    pub yaw_rate: f64,
    pub yaw_expo: f64,
    pub rp_expo: f64,
    /// Fraction of the throttle range, each side of mid-stick.
    pub throttle_deadzone: f64,
    /// s.
    pub override_timeout: f64,
    pub gcs_sysid: u8,
    /// rad.
    pub angle_max: f64,
}

/// Failsafes (ArduCopter's names and meanings).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FailsafeConfig {
    pub gcs: FailsafeAction,
    /// s.
    pub gcs_timeout: f64,
    /// FS_OPTIONS bit 1: keep flying AUTO on GCS loss.
    pub gcs_continue_auto: bool,
    /// FS_OPTIONS bit 3: keep landing.
    pub continue_landing: bool,
    /// FS_OPTIONS bit 4: keep the pilot's stick mode on GCS loss.
    pub gcs_continue_pilot: bool,
    /// V and mAh remaining; 0 = that check off.
    pub batt_low_volt: f64,
    pub batt_low_mah: f64,
    /// s.
    pub batt_low_timer: f64,
    pub batt_low_action: FailsafeAction,
    pub batt_crt_volt: f64,
    pub batt_crt_mah: f64,
    pub batt_crt_action: FailsafeAction,
    /// FS_EKF_ACTION (None: off is not an ArduCopter value; 1 LAND, 2 ALT_HOLD, 3 LAND always).
    pub ekf_action: EkfFailsafeAction,
    /// FS_EKF_THRESH.
    pub ekf_thresh: f64,
    /// FS_CRASH_CHECK.
    pub crash_check: bool,
}

/// FS_EKF_ACTION.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EkfFailsafeAction {
    /// LAND, in modes that need a position.
    Land,
    /// ALT_HOLD, in modes that need a position.
    AltHold,
    /// LAND, whatever the mode.
    LandAlways,
}

/// Faults set by `SIM_*` parameters (the other front door is MAV_CMD_INJECT_FAILURE).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimFaults {
    /// SIM_ENGINE_FAIL: ArduCopter outputs (bit 0 = output 1) scaled by `engine_mul`.
    pub engine_fail: u8,
    pub engine_mul: f64,
    /// SIM_BATT_VOLTAGE: what the battery monitor reads, V (None: the model's voltage).
    pub battery_voltage: Option<f64>,
    /// SIM_RC_FAIL: 0 ok, 1 no pulses, 2 neutral with throttle low.
    pub rc_fail: u8,
    /// SIM_SHOVE_X/Y/Z, body FRD, m/s².
    pub shove: Vector3<f64>,
    /// SIM_SHOVE_TIME, s.
    pub shove_time: f64,
}

/// The geofence: a cylinder around home.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FenceConfig {
    pub enabled: bool,
    pub altitude: bool,
    pub circle: bool,
    pub action: FailsafeAction,
    /// m.
    pub radius: f64,
    pub alt_max: f64,
    pub margin: f64,
}

/// Autopilot behaviour (ArduCopter's meanings).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutopilotConfig {
    pub sysid: u8,
    /// m above home.
    pub takeoff_alt: f64,
    /// m above home.
    pub rtl_alt: f64,
    pub arming_check: bool,
    /// s; 0 = never.
    pub disarm_delay: f64,
    /// s.
    pub velocity_timeout: f64,
    /// A mission waypoint counts as reached this close, m (WPNAV_RADIUS).
    pub wp_radius: f64,
}

/// A simple battery: capacity and a voltage that falls linearly with the charge used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatteryConfig {
    pub capacity_mah: f64,
    pub voltage_full: f64,
    pub voltage_empty: f64,
    /// Induced (ideal) rotor power / battery power.
    pub efficiency: f64,
    /// BATT_MONITOR 4 (analog voltage and current): the battery is measured; 0: there is no
    /// monitor (no battery in SYS_STATUS, no BATTERY_STATUS, no battery failsafe).
    pub monitored: bool,
}

/// The launcher's interlocks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LauncherConfig {
    pub rounds: u32,
    /// m/s.
    pub max_speed: f64,
    /// rad.
    pub max_tilt: f64,
    /// Distance to the target window allowed for a launch, m (0: no limit on that side).
    pub range_min: f64,
    pub range_max: f64,
    /// DO_SET_SERVO on this output (0: none) at or above `servo_fire_pwm` µs fires.
    pub servo_channel: u16,
    pub servo_fire_pwm: u16,
}

/// One rocket and what firing it does (every round is alike).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RocketConfig {
    /// Mass, position relative to the loaded centre of gravity (FRD) and length.
    pub rocket: Rocket,
    pub pulse: LaunchPulse,
    /// m/s along x_b, relative to the vehicle.
    pub muzzle_speed: f64,
    /// k/m, 1/m.
    pub drag_per_mass: f64,
}

/// What the DataFlash log records (ArduCopter's LOG_BITMASK and LOG_DISARMED).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogConfig {
    /// LOG_BITMASK, ArduCopter's bits (0: no log at all).
    pub bitmask: u32,
    /// LOG_DISARMED 1, 2 or 3: log while disarmed too.
    pub while_disarmed: bool,
    /// LOG_DISARMED 3: the log of a vehicle that never armed is discarded (by whoever keeps
    /// the files).
    pub discard_unarmed: bool,
}

/// Everything one vehicle is configured with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleConfig {
    pub airframe: Airframe,
    pub environment: Environment,
    pub sim: SimConfig,
    pub control: ControllerConfig,
    pub landing: LandingConfig,
    pub autopilot: AutopilotConfig,
    pub battery: BatteryConfig,
    pub rocket: RocketConfig,
    pub launcher: LauncherConfig,
    pub pilot: PilotConfig,
    pub failsafe: FailsafeConfig,
    pub fence: FenceConfig,
    pub wind: WindConfig,
    pub sensors: SensorConfig,
    pub estimator: EstimatorConfig,
    pub faults: SimFaults,
    pub log: LogConfig,
    pub rc: RcConfig,
    pub outputs: OutputsConfig,
    pub camera: CameraConfig,
}

impl VehicleConfig {
    /// The configuration `p` describes, or the first value that does not make sense with the
    /// others. The checks run in a fixed order, so a file always gets the same error.
    pub fn from_params(p: &ParamSet) -> Result<Self, ParamError> {
        let airframe = airframe(p);
        let environment = Environment {
            gravity: p.get(Key::ENVIRONMENT_GRAVITY_MPS2),
            wind_ned: Vector3::zeros(),
        };
        let wind = wind_config(p)?;
        let sensors = sensor_config(p)?;
        let estimator = estimator_config(p, environment.gravity)?;
        let faults = sim_faults(p)?;
        let sim = sim_config(p)?;
        check_motors(p, &airframe, environment.gravity, &sim)?;
        let control = controller_config(p, airframe, environment.gravity)?;
        let landing = LandingConfig {
            speed: p.get(Key::LANDING_SPEED_MPS),
            alt_low: p.get(Key::LANDING_ALT_LOW_M),
        };
        let pilot = pilot_config(p)?;
        let failsafe = failsafe_config(p)?;
        let fence = fence_config(p)?;
        let autopilot = autopilot_config(p)?;
        let battery = battery_config(p)?;
        let rocket = rocket_config(p);
        let launcher = launcher_config(p, &rocket, &airframe)?;
        let log = log_config(p)?;
        let rc = rc_config(p)?;
        let outputs = outputs_config(p)?;
        check_trigger_output(p, &launcher, &outputs)?;
        let camera = camera_config(p)?;
        Ok(Self {
            pilot,
            failsafe,
            fence,
            rocket,
            launcher,
            autopilot,
            battery,
            airframe,
            environment,
            sim,
            control,
            landing,
            wind,
            sensors,
            estimator,
            faults,
            log,
            rc,
            outputs,
            camera,
        })
    }

    /// Reads and validates `files` (base first, then overlays).
    pub fn load<P: AsRef<std::path::Path>>(files: &[P]) -> Result<Self, ParamError> {
        Self::from_params(&ParamSet::load(files)?)
    }
}

/// Table 1's vehicle (and the rotor values the paper does not give).
fn airframe(p: &ParamSet) -> Airframe {
    Airframe {
        mass: p.get(Key::AIRFRAME_MASS_KG),
        inertia: Matrix3::from_diagonal(&Vector3::new(
            p.get(Key::AIRFRAME_IXX_KGM2),
            p.get(Key::AIRFRAME_IYY_KGM2),
            p.get(Key::AIRFRAME_IZZ_KGM2),
        )),
        thrust_coefficient: p.get(Key::AIRFRAME_CT_NS2),
        torque_coefficient: p.get(Key::AIRFRAME_CQ_NMS2),
        rotor_inertia: p.get(Key::AIRFRAME_ROTOR_INERTIA_KGM2),
        omega_max: p.get(Key::AIRFRAME_OMEGA_MAX_RADPS),
        motor_time_constant: p.get(Key::AIRFRAME_MOTOR_TIME_CONSTANT_S),
        drag_coefficient: p.get(Key::AIRFRAME_DRAG_COEFFICIENT_NS2PM2),
        motors: Airframe::x_frame_motors(0.5e-3 * p.get(Key::AIRFRAME_MOTOR_TO_MOTOR_MM)),
        gear: LandingGear {
            max_descent_speed: p.get(Key::AIRFRAME_GEAR_MAX_DESCENT_MPS),
            tip_over_angle: p.get(Key::AIRFRAME_TIP_OVER_DEG).to_radians(),
        },
    }
}

/// SIM_WIND_*: the mean wind, its height profile and the turbulence.
fn wind_config(p: &ParamSet) -> Result<WindConfig, ParamError> {
    Ok(WindConfig {
        speed: p.get(Key::WIND_SPEED_MPS),
        from_direction: p.get(Key::WIND_FROM_DEG).to_radians(),
        vertical_angle: p.get(Key::WIND_VERTICAL_DEG).to_radians(),
        turbulence: p.get(Key::WIND_TURBULENCE_MPS),
        time_constant: p.get(Key::WIND_TIME_CONSTANT_S),
        profile: WindProfile::from_ardupilot(whole(p, Key::WIND_PROFILE)? as f64)
            .ok_or_else(|| p.invalid(Key::WIND_PROFILE, "must be 0, 1 or 2"))?,
        profile_alt: p.get(Key::WIND_PROFILE_ALT_M),
        profile_coef: p.get(Key::WIND_PROFILE_COEF),
        seed: whole(p, Key::SENSORS_SEED)? as u64,
    })
}

/// AHRS_EKF_TYPE: the estimate, or the true state.
fn estimator_config(p: &ParamSet, gravity: f64) -> Result<EstimatorConfig, ParamError> {
    let use_truth = match whole(p, Key::SENSORS_EKF_TYPE)? {
        3 => false,
        10 => true,
        _ => {
            return Err(p.invalid(
                Key::SENSORS_EKF_TYPE,
                "must be 3 (the estimate) or 10 (the true state)",
            ));
        }
    };
    Ok(EstimatorConfig { use_truth, gravity })
}

fn sim_faults(p: &ParamSet) -> Result<SimFaults, ParamError> {
    let engine_fail = whole(p, Key::FAULTS_ENGINE_FAIL)? as u8;
    let volts = p.get(Key::FAULTS_BATT_VOLTAGE_V);
    Ok(SimFaults {
        engine_fail,
        engine_mul: p.get(Key::FAULTS_ENGINE_MUL),
        battery_voltage: (volts > 0.0).then_some(volts),
        rc_fail: whole(p, Key::FAULTS_RC_FAIL)? as u8,
        shove: Vector3::new(
            p.get(Key::FAULTS_SHOVE_X_MPS2),
            p.get(Key::FAULTS_SHOVE_Y_MPS2),
            p.get(Key::FAULTS_SHOVE_Z_MPS2),
        ),
        shove_time: whole(p, Key::FAULTS_SHOVE_TIME_MS)? as f64 * 1e-3,
    })
}

fn sim_config(p: &ParamSet) -> Result<SimConfig, ParamError> {
    let rate = p.get(Key::SIM_PHYSICS_RATE_HZ);
    if rate.fract() != 0.0 || 1_000_000 % (rate as u64) != 0 {
        return Err(p.invalid(
            Key::SIM_PHYSICS_RATE_HZ,
            "must be a whole number of hertz that divides 1 000 000 (1000, 2000, 4000, …)",
        ));
    }
    Ok(SimConfig {
        step_us: 1_000_000 / rate as u64,
        speedup: p.get(Key::SIM_SPEEDUP),
    })
}

/// The motors can follow the physics step, lift the vehicle with a margin, and idle low
/// enough to descend.
fn check_motors(
    p: &ParamSet,
    airframe: &Airframe,
    gravity: f64,
    sim: &SimConfig,
) -> Result<(), ParamError> {
    let dt = sim.step_us as f64 * 1e-6;
    if airframe.motor_time_constant < 2.0 * dt {
        return Err(p.invalid(
            Key::AIRFRAME_MOTOR_TIME_CONSTANT_S,
            format!("must be at least two physics steps ({} s)", 2.0 * dt),
        ));
    }
    let weight = airframe.mass * gravity;
    let thrust_at = |w: f64| 4.0 * airframe.thrust_coefficient * w * w;
    let omega_hover = airframe.hover_omega(gravity);
    if thrust_at(airframe.omega_max) < 1.2 * weight {
        return Err(p.invalid(
            Key::AIRFRAME_OMEGA_MAX_RADPS,
            format!(
                "rotors must lift at least 1.2× the weight; hover needs {omega_hover:.1} rad/s, \
                 so at least {:.1} rad/s",
                omega_hover * 1.2f64.sqrt()
            ),
        ));
    }
    let omega_min = p.get(Key::LIMITS_OMEGA_MIN_RADPS);
    if thrust_at(omega_min) > 0.5 * weight {
        return Err(p.invalid(
            Key::LIMITS_OMEGA_MIN_RADPS,
            format!(
                "must leave room to descend: at most {:.1} rad/s",
                omega_hover * 0.5f64.sqrt()
            ),
        ));
    }
    let omega_spin = p.get(Key::LIMITS_OMEGA_SPIN_ARMED_RADPS);
    if omega_spin > omega_min {
        return Err(p.invalid(
            Key::LIMITS_OMEGA_SPIN_ARMED_RADPS,
            format!("must not exceed limits.omega_min_radps ({omega_min})"),
        ));
    }
    Ok(())
}

/// The cascade's gains and limits, and how often its outer loops run.
fn controller_config(
    p: &ParamSet,
    airframe: Airframe,
    gravity: f64,
) -> Result<ControllerConfig, ParamError> {
    let gains = Gains {
        position_xy_p: p.get(Key::CONTROL_POS_XY_P),
        position_z_p: p.get(Key::CONTROL_POS_Z_P),
        velocity_xy_p: p.get(Key::CONTROL_VEL_XY_P),
        velocity_xy_i: p.get(Key::CONTROL_VEL_XY_I),
        velocity_z_p: p.get(Key::CONTROL_VEL_Z_P),
        velocity_z_i: p.get(Key::CONTROL_VEL_Z_I),
        attitude_roll_pitch_p: p.get(Key::CONTROL_ATT_RP_P),
        attitude_yaw_p: p.get(Key::CONTROL_ATT_YAW_P),
        rate_roll_pitch_p: p.get(Key::CONTROL_RATE_RP_P),
        rate_roll_pitch_i: p.get(Key::CONTROL_RATE_RP_I),
        rate_yaw_p: p.get(Key::CONTROL_RATE_YAW_P),
        rate_yaw_i: p.get(Key::CONTROL_RATE_YAW_I),
    };
    let limits = Limits {
        speed_xy: p.get(Key::LIMITS_SPEED_XY_MPS),
        speed_up: p.get(Key::LIMITS_SPEED_UP_MPS),
        speed_down: p.get(Key::LIMITS_SPEED_DOWN_MPS),
        accel_xy: p.get(Key::LIMITS_ACCEL_XY_MPS2),
        accel_z: p.get(Key::LIMITS_ACCEL_Z_MPS2),
        tilt_max: p.get(Key::LIMITS_TILT_MAX_DEG).to_radians(),
        yaw_rate_max: p.get(Key::LIMITS_YAW_RATE_MAX_DEGPS).to_radians(),
        yaw_accel_share: p.get(Key::LIMITS_YAW_ACCEL_SHARE),
        omega_min: p.get(Key::LIMITS_OMEGA_MIN_RADPS),
        omega_spin_armed: p.get(Key::LIMITS_OMEGA_SPIN_ARMED_RADPS),
    };
    let rate = p.get(Key::SIM_PHYSICS_RATE_HZ);
    let outer_rate = p.get(Key::CONTROL_OUTER_RATE_HZ);
    if outer_rate > rate {
        return Err(p.invalid(
            Key::CONTROL_OUTER_RATE_HZ,
            format!("must not exceed sim.physics_rate_hz ({rate})"),
        ));
    }
    Ok(ControllerConfig {
        gains,
        limits,
        airframe,
        gravity,
        outer_period: 1.0 / outer_rate,
    })
}

fn autopilot_config(p: &ParamSet) -> Result<AutopilotConfig, ParamError> {
    if p.get(Key::VEHICLE_SYSID).fract() != 0.0 {
        return Err(p.invalid(Key::VEHICLE_SYSID, "must be a whole number"));
    }
    Ok(AutopilotConfig {
        sysid: p.get(Key::VEHICLE_SYSID) as u8,
        takeoff_alt: p.get(Key::VEHICLE_TAKEOFF_ALT_M),
        rtl_alt: p.get(Key::VEHICLE_RTL_ALT_M),
        arming_check: p.get(Key::VEHICLE_ARMING_CHECK) >= 0.5,
        disarm_delay: p.get(Key::VEHICLE_DISARM_DELAY_S),
        velocity_timeout: p.get(Key::VEHICLE_GCS_TIMEOUT_S),
        wp_radius: p.get(Key::MISSION_WP_RADIUS_M),
    })
}

fn pilot_config(p: &ParamSet) -> Result<PilotConfig, ParamError> {
    Ok(PilotConfig {
        climb_rate: p.get(Key::PILOT_CLIMB_RATE_MPS),
        descent_rate: match p.get(Key::PILOT_DESCENT_RATE_MPS) {
            0.0 => p.get(Key::PILOT_CLIMB_RATE_MPS),
            d => d,
        },
        loiter_speed: p.get(Key::PILOT_LOITER_SPEED_MPS),
        loiter_accel: p.get(Key::PILOT_LOITER_ACCEL_MPS2),
        loiter_brake_accel: p.get(Key::PILOT_LOITER_BRAKE_ACCEL_MPS2),
        yaw_rate: p.get(Key::PILOT_YAW_RATE_DPS).to_radians(),
        yaw_expo: p.get(Key::PILOT_YAW_EXPO),
        rp_expo: p.get(Key::PILOT_RP_EXPO),
        throttle_deadzone: p.get(Key::PILOT_THROTTLE_DEADZONE) / 1000.0,
        override_timeout: p.get(Key::PILOT_OVERRIDE_TIMEOUT_S),
        gcs_sysid: whole(p, Key::PILOT_GCS_SYSID)? as u8,
        angle_max: p.get(Key::LIMITS_TILT_MAX_DEG).to_radians(),
    })
}

fn failsafe_config(p: &ParamSet) -> Result<FailsafeConfig, ParamError> {
    let options = whole(p, Key::FAILSAFE_OPTIONS)? as u32;
    Ok(FailsafeConfig {
        gcs: match whole(p, Key::FAILSAFE_GCS_ENABLE)? {
            0 => FailsafeAction::None,
            1 | 3 | 6 => FailsafeAction::Rtl,
            4 | 5 => FailsafeAction::Land,
            7 => FailsafeAction::Brake,
            _ => {
                return Err(p.invalid(
                    Key::FAILSAFE_GCS_ENABLE,
                    "2 was removed from ArduCopter; use 1 (RTL)",
                ));
            }
        },
        gcs_timeout: p.get(Key::FAILSAFE_GCS_TIMEOUT_S),
        gcs_continue_auto: options & 2 != 0,
        continue_landing: options & 8 != 0,
        gcs_continue_pilot: options & 16 != 0,
        batt_low_volt: p.get(Key::FAILSAFE_BATT_LOW_VOLT),
        batt_low_mah: p.get(Key::FAILSAFE_BATT_LOW_MAH),
        batt_low_timer: p.get(Key::FAILSAFE_BATT_LOW_TIMER_S),
        batt_low_action: battery_action(p, Key::FAILSAFE_BATT_LOW_ACTION)?,
        batt_crt_volt: p.get(Key::FAILSAFE_BATT_CRT_VOLT),
        batt_crt_mah: p.get(Key::FAILSAFE_BATT_CRT_MAH),
        batt_crt_action: battery_action(p, Key::FAILSAFE_BATT_CRT_ACTION)?,
        ekf_action: match whole(p, Key::FAILSAFE_EKF_ACTION)? {
            1 => EkfFailsafeAction::Land,
            2 => EkfFailsafeAction::AltHold,
            _ => EkfFailsafeAction::LandAlways,
        },
        ekf_thresh: p.get(Key::FAILSAFE_EKF_THRESH),
        crash_check: whole(p, Key::FAILSAFE_CRASH_CHECK)? == 1,
    })
}

fn fence_config(p: &ParamSet) -> Result<FenceConfig, ParamError> {
    let kind = whole(p, Key::FENCE_KIND)? as u32;
    Ok(FenceConfig {
        enabled: whole(p, Key::FENCE_ENABLE)? == 1,
        altitude: kind & 1 != 0,
        circle: kind & 2 != 0,
        action: match whole(p, Key::FENCE_ACTION)? {
            0 => FailsafeAction::None,
            1 | 3 | 5 => FailsafeAction::Rtl,
            2 => FailsafeAction::Land,
            _ => FailsafeAction::Brake,
        },
        radius: p.get(Key::FENCE_RADIUS_M),
        alt_max: p.get(Key::FENCE_ALT_MAX_M),
        margin: p.get(Key::FENCE_MARGIN_M),
    })
}

fn battery_config(p: &ParamSet) -> Result<BatteryConfig, ParamError> {
    let battery = BatteryConfig {
        capacity_mah: p.get(Key::BATTERY_CAPACITY_MAH),
        voltage_full: p.get(Key::BATTERY_VOLTAGE_FULL_V),
        voltage_empty: p.get(Key::BATTERY_VOLTAGE_EMPTY_V),
        efficiency: p.get(Key::BATTERY_EFFICIENCY),
        monitored: match whole(p, Key::BATTERY_MONITOR)? {
            0 => false,
            4 => true,
            _ => {
                return Err(p.invalid(
                    Key::BATTERY_MONITOR,
                    "this vehicle simulates 0 (no monitor) and 4 (analog voltage and current)",
                ));
            }
        },
    };
    if battery.voltage_empty >= battery.voltage_full {
        return Err(p.invalid(
            Key::BATTERY_VOLTAGE_EMPTY_V,
            "must be below battery.voltage_full_v",
        ));
    }
    Ok(battery)
}

fn rocket_config(p: &ParamSet) -> RocketConfig {
    RocketConfig {
        rocket: Rocket {
            mass: p.get(Key::ROCKET_MASS_KG),
            position_frd: frd_from_paper_body(Vector3::new(
                p.get(Key::ROCKET_X_M),
                0.0,
                p.get(Key::ROCKET_Z_M),
            )),
            length: p.get(Key::ROCKET_LENGTH_M),
        },
        pulse: LaunchPulse {
            friction_force: p.get(Key::ROCKET_FRICTION_N),
            pitch_moment: p.get(Key::ROCKET_PITCH_MOMENT_NM),
            duration_us: (p.get(Key::ROCKET_PULSE_MS) * 1000.0).round() as u64,
        },
        muzzle_speed: p.get(Key::ROCKET_MUZZLE_SPEED_MPS),
        drag_per_mass: p.get(Key::ROCKET_DRAG_PER_MASS),
    }
}

/// The magazine (no heavier than most of the vehicle), the trigger output and the range
/// interlock.
fn launcher_config(
    p: &ParamSet,
    rocket: &RocketConfig,
    airframe: &Airframe,
) -> Result<LauncherConfig, ParamError> {
    let rounds = p.get(Key::LAUNCHER_ROUNDS);
    if rounds.fract() != 0.0 {
        return Err(p.invalid(Key::LAUNCHER_ROUNDS, "must be a whole number"));
    }
    if rounds * rocket.rocket.mass >= 0.8 * airframe.mass {
        return Err(p.invalid(
            Key::LAUNCHER_ROUNDS,
            format!(
                "{rounds} rockets of {} kg would be most of the {} kg vehicle",
                rocket.rocket.mass, airframe.mass
            ),
        ));
    }
    let channel = p.get(Key::LAUNCHER_SERVO_CHANNEL);
    if channel.fract() != 0.0 || (1.0..=4.0).contains(&channel) {
        return Err(p.invalid(
            Key::LAUNCHER_SERVO_CHANNEL,
            "must be a whole number, 0 (off) or 5-16 (1-4 are the motors)",
        ));
    }
    if p.get(Key::LAUNCHER_RANGE_MAX_M) > 0.0
        && p.get(Key::LAUNCHER_RANGE_MIN_M) > p.get(Key::LAUNCHER_RANGE_MAX_M)
    {
        return Err(p.invalid(
            Key::LAUNCHER_RANGE_MIN_M,
            "must not exceed launcher.range_max_m",
        ));
    }
    Ok(LauncherConfig {
        rounds: rounds as u32,
        max_speed: p.get(Key::LAUNCHER_MAX_SPEED_MPS),
        max_tilt: p.get(Key::LAUNCHER_MAX_TILT_DEG).to_radians(),
        range_min: p.get(Key::LAUNCHER_RANGE_MIN_M),
        range_max: p.get(Key::LAUNCHER_RANGE_MAX_M),
        servo_channel: channel as u16,
        servo_fire_pwm: p.get(Key::LAUNCHER_SERVO_FIRE_PWM) as u16,
    })
}

/// The aiming camera (FD_CAM_*): the mount from the paper's body frame, as the rocket's seat;
/// what the renderer cannot draw (an odd size, a field of view of 180°) is refused by its own
/// check, under the parameter's name and value.
fn camera_config(p: &ParamSet) -> Result<CameraConfig, ParamError> {
    let flag = |key: Key| -> Result<bool, ParamError> { Ok(whole(p, key)? == 1) };
    let config = CameraConfig {
        hfov_deg: p.get(Key::CAMERA_HFOV_DEG),
        width_px: whole(p, Key::CAMERA_WIDTH_PX)? as u32,
        height_px: whole(p, Key::CAMERA_HEIGHT_PX)? as u32,
        fps: p.get(Key::CAMERA_FPS),
        mount_frd: frd_from_paper_body(Vector3::new(
            p.get(Key::CAMERA_X_M),
            p.get(Key::CAMERA_Y_M),
            p.get(Key::CAMERA_Z_M),
        )),
        tilt_deg: p.get(Key::CAMERA_TILT_DEG),
        hud: flag(Key::CAMERA_HUD)?,
        view: if flag(Key::CAMERA_VIEW)? {
            View::Thermal
        } else {
            View::Visible
        },
    };
    config.validate().map_err(|e| {
        // The mount is three parameters: the one farthest out is named.
        let key = Key::named(e.name).unwrap_or_else(|| {
            let mount = [Key::CAMERA_X_M, Key::CAMERA_Y_M, Key::CAMERA_Z_M];
            let farthest = |a: &Key, b: &Key| p.get(*a).abs().total_cmp(&p.get(*b).abs());
            mount
                .into_iter()
                .max_by(farthest)
                .unwrap_or(Key::CAMERA_X_M)
        });
        p.invalid(key, e.reason)
    })?;
    Ok(config)
}

/// The sensors' `SIM_*` values. Where ArduPilot 4.6 renamed a parameter (SIM_GPS_* to
/// SIM_GPS1_*) both names exist and `ParamSet` keeps them equal; the new one is read here.
fn sensor_config(p: &ParamSet) -> Result<SensorConfig, ParamError> {
    let flag = |key: Key| -> Result<bool, ParamError> { Ok(whole(p, key)? == 1) };
    Ok(SensorConfig {
        gps: GpsConfig {
            enabled: flag(Key::SENSORS_GPS1_ENABLE)?,
            rate_hz: p.get(Key::SENSORS_GPS1_HZ),
            lag_s: p.get(Key::SENSORS_GPS1_LAG_MS) * 1e-3,
            noise_m: p.get(Key::SENSORS_GPS1_NOISE_M),
            satellites: whole(p, Key::SENSORS_GPS1_NUMSATS)? as u8,
            glitch_lat_deg: p.get(Key::SENSORS_GPS1_GLITCH_X_DEG),
            glitch_lon_deg: p.get(Key::SENSORS_GPS1_GLITCH_Y_DEG),
            glitch_alt_m: p.get(Key::SENSORS_GPS1_GLITCH_Z_M),
            cos_lat: 1.0,
        },
        baro: BaroConfig {
            enabled: !flag(Key::SENSORS_BARO_DISABLE)?,
            noise_m: p.get(Key::SENSORS_BARO_NOISE_M),
            drift_mps: p.get(Key::SENSORS_BARO_DRIFT_MPS),
            glitch_m: p.get(Key::SENSORS_BARO_GLITCH_M),
        },
        imu: ImuConfig {
            gyro_noise: p.get(Key::SENSORS_GYR1_NOISE_DPS).to_radians(),
            accel_noise: p.get(Key::SENSORS_ACC1_NOISE_MPS2),
            gyro_bias: Vector3::new(
                p.get(Key::SENSORS_GYR1_BIAS_X_RADPS),
                p.get(Key::SENSORS_GYR1_BIAS_Y_RADPS),
                p.get(Key::SENSORS_GYR1_BIAS_Z_RADPS),
            ),
            accel_bias: Vector3::new(
                p.get(Key::SENSORS_ACC1_BIAS_X_MPS2),
                p.get(Key::SENSORS_ACC1_BIAS_Y_MPS2),
                p.get(Key::SENSORS_ACC1_BIAS_Z_MPS2),
            ),
            accel_failed: flag(Key::SENSORS_ACCEL1_FAIL)?,
            thr_min: p.get(Key::SENSORS_INS_THR_MIN),
        },
        mag: MagConfig {
            noise_mgauss: p.get(Key::SENSORS_MAG_NOISE_MGAUSS),
            failed: flag(Key::SENSORS_MAG1_FAIL)?,
        },
        seed: whole(p, Key::SENSORS_SEED)? as u64,
    })
}

fn log_config(p: &ParamSet) -> Result<LogConfig, ParamError> {
    let disarmed = whole(p, Key::LOG_DISARMED)?;
    Ok(LogConfig {
        bitmask: whole(p, Key::LOG_BITMASK)? as u32,
        while_disarmed: disarmed != 0,
        discard_unarmed: disarmed == 3,
    })
}

/// The launcher's trigger output (LNCH_SERVO_CH) must be one DO_SET_SERVO can drive.
fn check_trigger_output(
    p: &ParamSet,
    launcher: &LauncherConfig,
    outputs: &OutputsConfig,
) -> Result<(), ParamError> {
    let channel = launcher.servo_channel;
    if channel == 0 || outputs.settable(channel) {
        return Ok(());
    }
    let key =
        Key::named(&format!("servo.out{channel}_function")).unwrap_or(Key::LAUNCHER_SERVO_CHANNEL);
    Err(p.invalid(
        key,
        format!(
            "output {channel} is the launcher's trigger (LNCH_SERVO_CH): its function must be 0 \
             (none), 1 or 51-66 (RC passthrough), which DO_SET_SERVO can drive"
        ),
    ))
}

/// BATT_FS_LOW_ACT / BATT_FS_CRT_ACT.
fn battery_action(p: &ParamSet, key: Key) -> Result<FailsafeAction, ParamError> {
    Ok(match whole(p, key)? {
        0 => FailsafeAction::None,
        1 | 4 => FailsafeAction::Land,
        2 | 3 | 6 => FailsafeAction::Rtl,
        7 => FailsafeAction::Brake,
        _ => return Err(p.invalid(key, "5 (terminate: motors off in flight) is not simulated")),
    })
}
