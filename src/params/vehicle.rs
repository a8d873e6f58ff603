//! Typed configuration built from a validated [`ParamSet`], with the checks that involve more
//! than one parameter.

use nalgebra::{Matrix3, Vector3};

use super::error::ParamError;
use super::set::ParamSet;
use crate::control::{ControllerConfig, Gains, Limits};
use crate::dynamics::{Airframe, Environment, LaunchPulse, Rocket, WindConfig, WindProfile};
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
    /// Fraction of full stick.
    pub deadzone: f64,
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
}

impl VehicleConfig {
    pub fn from_params(p: &ParamSet) -> Result<Self, ParamError> {
        let airframe = Airframe {
            mass: p.get("airframe.mass_kg"),
            inertia: Matrix3::from_diagonal(&Vector3::new(
                p.get("airframe.ixx_kgm2"),
                p.get("airframe.iyy_kgm2"),
                p.get("airframe.izz_kgm2"),
            )),
            thrust_coefficient: p.get("airframe.ct_ns2"),
            torque_coefficient: p.get("airframe.cq_nms2"),
            rotor_inertia: p.get("airframe.rotor_inertia_kgm2"),
            omega_max: p.get("airframe.omega_max_radps"),
            motor_time_constant: p.get("airframe.motor_time_constant_s"),
            drag_coefficient: p.get("airframe.drag_coefficient_ns2pm2"),
            motors: Airframe::x_frame_motors(0.5e-3 * p.get("airframe.motor_to_motor_mm")),
        };
        let environment = Environment {
            gravity: p.get("environment.gravity_mps2"),
            wind_ned: Vector3::zeros(),
        };
        let wind = WindConfig {
            speed: p.get("wind.speed_mps"),
            from_direction: p.get("wind.from_deg").to_radians(),
            vertical_angle: p.get("wind.vertical_deg").to_radians(),
            turbulence: p.get("wind.turbulence_mps"),
            time_constant: p.get("wind.time_constant_s"),
            profile: WindProfile::from_ardupilot(whole(p, "wind.profile")? as f64)
                .ok_or_else(|| p.invalid("wind.profile", "must be 0, 1 or 2"))?,
            profile_alt: p.get("wind.profile_alt_m"),
            profile_coef: p.get("wind.profile_coef"),
            seed: whole(p, "sensors.seed")? as u64,
        };
        let sensors = sensor_config(p)?;
        let estimator = EstimatorConfig {
            use_truth: match whole(p, "sensors.ekf_type")? {
                3 => false,
                10 => true,
                _ => {
                    return Err(p.invalid(
                        "sensors.ekf_type",
                        "must be 3 (the estimate) or 10 (the true state)",
                    ));
                }
            },
            gravity: environment.gravity,
        };
        let engine_fail = whole(p, "faults.engine_fail")? as u8;
        let volts = p.get("faults.batt_voltage_v");
        let faults = SimFaults {
            engine_fail,
            engine_mul: p.get("faults.engine_mul"),
            battery_voltage: (volts > 0.0).then_some(volts),
            rc_fail: whole(p, "faults.rc_fail")? as u8,
            shove: Vector3::new(
                p.get("faults.shove_x_mps2"),
                p.get("faults.shove_y_mps2"),
                p.get("faults.shove_z_mps2"),
            ),
            shove_time: whole(p, "faults.shove_time_ms")? as f64 * 1e-3,
        };

        let rate = p.get("sim.physics_rate_hz");
        if rate.fract() != 0.0 || 1_000_000 % (rate as u64) != 0 {
            return Err(p.invalid(
                "sim.physics_rate_hz",
                "must be a whole number of hertz that divides 1 000 000 (1000, 2000, 4000, …)",
            ));
        }
        let sim = SimConfig {
            step_us: 1_000_000 / rate as u64,
            speedup: p.get("sim.speedup"),
        };
        let dt = sim.step_us as f64 * 1e-6;
        if airframe.motor_time_constant < 2.0 * dt {
            return Err(p.invalid(
                "airframe.motor_time_constant_s",
                format!("must be at least two physics steps ({} s)", 2.0 * dt),
            ));
        }

        let weight = airframe.mass * environment.gravity;
        let thrust_at = |w: f64| 4.0 * airframe.thrust_coefficient * w * w;
        let omega_hover = airframe.hover_omega(environment.gravity);
        if thrust_at(airframe.omega_max) < 1.2 * weight {
            return Err(p.invalid(
                "airframe.omega_max_radps",
                format!(
                    "rotors must lift at least 1.2× the weight; hover needs {omega_hover:.1} rad/s, \
                     so at least {:.1} rad/s",
                    omega_hover * 1.2f64.sqrt()
                ),
            ));
        }
        let omega_min = p.get("limits.omega_min_radps");
        if thrust_at(omega_min) > 0.5 * weight {
            return Err(p.invalid(
                "limits.omega_min_radps",
                format!(
                    "must leave room to descend: at most {:.1} rad/s",
                    omega_hover * 0.5f64.sqrt()
                ),
            ));
        }
        let omega_spin = p.get("limits.omega_spin_armed_radps");
        if omega_spin > omega_min {
            return Err(p.invalid(
                "limits.omega_spin_armed_radps",
                format!("must not exceed limits.omega_min_radps ({omega_min})"),
            ));
        }

        let gains = Gains {
            position_xy_p: p.get("control.pos_xy_p"),
            position_z_p: p.get("control.pos_z_p"),
            velocity_xy_p: p.get("control.vel_xy_p"),
            velocity_xy_i: p.get("control.vel_xy_i"),
            velocity_z_p: p.get("control.vel_z_p"),
            velocity_z_i: p.get("control.vel_z_i"),
            attitude_roll_pitch_p: p.get("control.att_rp_p"),
            attitude_yaw_p: p.get("control.att_yaw_p"),
            rate_roll_pitch_p: p.get("control.rate_rp_p"),
            rate_roll_pitch_i: p.get("control.rate_rp_i"),
            rate_yaw_p: p.get("control.rate_yaw_p"),
            rate_yaw_i: p.get("control.rate_yaw_i"),
        };
        let limits = Limits {
            speed_xy: p.get("limits.speed_xy_mps"),
            speed_up: p.get("limits.speed_up_mps"),
            speed_down: p.get("limits.speed_down_mps"),
            accel_xy: p.get("limits.accel_xy_mps2"),
            accel_z: p.get("limits.accel_z_mps2"),
            tilt_max: p.get("limits.tilt_max_deg").to_radians(),
            yaw_rate_max: p.get("limits.yaw_rate_max_degps").to_radians(),
            yaw_accel_share: p.get("limits.yaw_accel_share"),
            omega_min,
            omega_spin_armed: omega_spin,
        };
        let outer_rate = p.get("control.outer_rate_hz");
        if outer_rate > rate {
            return Err(p.invalid(
                "control.outer_rate_hz",
                format!("must not exceed sim.physics_rate_hz ({rate})"),
            ));
        }
        let control = ControllerConfig {
            gains,
            limits,
            airframe,
            gravity: environment.gravity,
            outer_period: 1.0 / outer_rate,
        };
        let landing = LandingConfig {
            speed: p.get("landing.speed_mps"),
            alt_low: p.get("landing.alt_low_m"),
        };
        let autopilot = AutopilotConfig {
            sysid: p.get("vehicle.sysid") as u8,
            takeoff_alt: p.get("vehicle.takeoff_alt_m"),
            rtl_alt: p.get("vehicle.rtl_alt_m"),
            arming_check: p.get("vehicle.arming_check") >= 0.5,
            disarm_delay: p.get("vehicle.disarm_delay_s"),
            velocity_timeout: p.get("vehicle.gcs_timeout_s"),
            wp_radius: p.get("mission.wp_radius_m"),
        };
        let pilot = PilotConfig {
            climb_rate: p.get("pilot.climb_rate_mps"),
            descent_rate: match p.get("pilot.descent_rate_mps") {
                0.0 => p.get("pilot.climb_rate_mps"),
                d => d,
            },
            loiter_speed: p.get("pilot.loiter_speed_mps"),
            loiter_accel: p.get("pilot.loiter_accel_mps2"),
            loiter_brake_accel: p.get("pilot.loiter_brake_accel_mps2"),
            yaw_rate: p.get("pilot.yaw_rate_dps").to_radians(),
            yaw_expo: p.get("pilot.yaw_expo"),
            rp_expo: p.get("pilot.rp_expo"),
            deadzone: p.get("pilot.deadzone"),
            throttle_deadzone: p.get("pilot.throttle_deadzone") / 1000.0,
            override_timeout: p.get("pilot.override_timeout_s"),
            gcs_sysid: whole(p, "pilot.gcs_sysid")? as u8,
            angle_max: p.get("limits.tilt_max_deg").to_radians(),
        };
        let options = whole(p, "failsafe.options")? as u32;
        let failsafe = FailsafeConfig {
            gcs: match whole(p, "failsafe.gcs_enable")? {
                0 => FailsafeAction::None,
                1 | 3 | 6 => FailsafeAction::Rtl,
                4 | 5 => FailsafeAction::Land,
                7 => FailsafeAction::Brake,
                _ => {
                    return Err(p.invalid(
                        "failsafe.gcs_enable",
                        "2 was removed from ArduCopter; use 1 (RTL)",
                    ));
                }
            },
            gcs_timeout: p.get("failsafe.gcs_timeout_s"),
            gcs_continue_auto: options & 2 != 0,
            continue_landing: options & 8 != 0,
            gcs_continue_pilot: options & 16 != 0,
            batt_low_volt: p.get("failsafe.batt_low_volt"),
            batt_low_mah: p.get("failsafe.batt_low_mah"),
            batt_low_timer: p.get("failsafe.batt_low_timer_s"),
            batt_low_action: battery_action(p, "failsafe.batt_low_action")?,
            batt_crt_volt: p.get("failsafe.batt_crt_volt"),
            batt_crt_mah: p.get("failsafe.batt_crt_mah"),
            batt_crt_action: battery_action(p, "failsafe.batt_crt_action")?,
            ekf_action: match whole(p, "failsafe.ekf_action")? {
                1 => EkfFailsafeAction::Land,
                2 => EkfFailsafeAction::AltHold,
                _ => EkfFailsafeAction::LandAlways,
            },
            ekf_thresh: p.get("failsafe.ekf_thresh"),
            crash_check: whole(p, "failsafe.crash_check")? == 1,
        };
        let kind = whole(p, "fence.kind")? as u32;
        let fence = FenceConfig {
            enabled: whole(p, "fence.enable")? == 1,
            altitude: kind & 1 != 0,
            circle: kind & 2 != 0,
            action: match whole(p, "fence.action")? {
                0 => FailsafeAction::None,
                1 | 3 | 5 => FailsafeAction::Rtl,
                2 => FailsafeAction::Land,
                _ => FailsafeAction::Brake,
            },
            radius: p.get("fence.radius_m"),
            alt_max: p.get("fence.alt_max_m"),
            margin: p.get("fence.margin_m"),
        };
        if p.get("vehicle.sysid").fract() != 0.0 {
            return Err(p.invalid("vehicle.sysid", "must be a whole number"));
        }
        let battery = BatteryConfig {
            capacity_mah: p.get("battery.capacity_mah"),
            voltage_full: p.get("battery.voltage_full_v"),
            voltage_empty: p.get("battery.voltage_empty_v"),
            efficiency: p.get("battery.efficiency"),
        };
        if battery.voltage_empty >= battery.voltage_full {
            return Err(p.invalid(
                "battery.voltage_empty_v",
                "must be below battery.voltage_full_v",
            ));
        }
        let rocket = RocketConfig {
            rocket: Rocket {
                mass: p.get("rocket.mass_kg"),
                position_frd: frd_from_paper_body(Vector3::new(
                    p.get("rocket.x_m"),
                    0.0,
                    p.get("rocket.z_m"),
                )),
                length: p.get("rocket.length_m"),
            },
            pulse: LaunchPulse {
                friction_force: p.get("rocket.friction_n"),
                pitch_moment: p.get("rocket.pitch_moment_nm"),
                duration_us: (p.get("rocket.pulse_ms") * 1000.0).round() as u64,
            },
            muzzle_speed: p.get("rocket.muzzle_speed_mps"),
            drag_per_mass: p.get("rocket.drag_per_mass"),
        };
        let rounds = p.get("launcher.rounds");
        if rounds.fract() != 0.0 {
            return Err(p.invalid("launcher.rounds", "must be a whole number"));
        }
        if rounds * rocket.rocket.mass >= 0.8 * airframe.mass {
            return Err(p.invalid(
                "launcher.rounds",
                format!(
                    "{rounds} rockets of {} kg would be most of the {} kg vehicle",
                    rocket.rocket.mass, airframe.mass
                ),
            ));
        }
        let channel = p.get("launcher.servo_channel");
        if channel.fract() != 0.0 || (1.0..=4.0).contains(&channel) {
            return Err(p.invalid(
                "launcher.servo_channel",
                "must be a whole number, 0 (off) or 5-16 (1-4 are the motors)",
            ));
        }
        if p.get("launcher.range_max_m") > 0.0
            && p.get("launcher.range_min_m") > p.get("launcher.range_max_m")
        {
            return Err(p.invalid(
                "launcher.range_min_m",
                "must not exceed launcher.range_max_m",
            ));
        }
        let launcher = LauncherConfig {
            rounds: rounds as u32,
            max_speed: p.get("launcher.max_speed_mps"),
            max_tilt: p.get("launcher.max_tilt_deg").to_radians(),
            range_min: p.get("launcher.range_min_m"),
            range_max: p.get("launcher.range_max_m"),
            servo_channel: p.get("launcher.servo_channel") as u16,
            servo_fire_pwm: p.get("launcher.servo_fire_pwm") as u16,
        };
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
        })
    }

    /// Reads and validates `files` (base first, then overlays).
    pub fn load<P: AsRef<std::path::Path>>(files: &[P]) -> Result<Self, ParamError> {
        Self::from_params(&ParamSet::load(files)?)
    }
}

/// A parameter that must be a whole number (an enumeration or a bit mask).
/// The sensors' `SIM_*` values. Where ArduPilot 4.6 renamed a parameter (SIM_GPS_* to
/// SIM_GPS1_*) both names exist and `ParamSet` keeps them equal; the new one is read here.
fn sensor_config(p: &ParamSet) -> Result<SensorConfig, ParamError> {
    let flag = |key: &str| -> Result<bool, ParamError> { Ok(whole(p, key)? == 1) };
    Ok(SensorConfig {
        gps: GpsConfig {
            enabled: flag("sensors.gps1_enable")?,
            rate_hz: p.get("sensors.gps1_hz"),
            lag_s: p.get("sensors.gps1_lag_ms") * 1e-3,
            noise_m: p.get("sensors.gps1_noise_m"),
            satellites: whole(p, "sensors.gps1_numsats")? as u8,
            glitch_lat_deg: p.get("sensors.gps1_glitch_x_deg"),
            glitch_lon_deg: p.get("sensors.gps1_glitch_y_deg"),
            glitch_alt_m: p.get("sensors.gps1_glitch_z_m"),
            cos_lat: 1.0,
        },
        baro: BaroConfig {
            enabled: !flag("sensors.baro_disable")?,
            noise_m: p.get("sensors.baro_noise_m"),
            drift_mps: p.get("sensors.baro_drift_mps"),
            glitch_m: p.get("sensors.baro_glitch_m"),
        },
        imu: ImuConfig {
            gyro_noise: p.get("sensors.gyr1_noise_dps").to_radians(),
            accel_noise: p.get("sensors.acc1_noise_mps2"),
            gyro_bias: Vector3::new(
                p.get("sensors.gyr1_bias_x_radps"),
                p.get("sensors.gyr1_bias_y_radps"),
                p.get("sensors.gyr1_bias_z_radps"),
            ),
            accel_bias: Vector3::new(
                p.get("sensors.acc1_bias_x_mps2"),
                p.get("sensors.acc1_bias_y_mps2"),
                p.get("sensors.acc1_bias_z_mps2"),
            ),
            accel_failed: flag("sensors.accel1_fail")?,
            thr_min: p.get("sensors.ins_thr_min"),
        },
        mag: MagConfig {
            noise_mgauss: p.get("sensors.mag_noise_mgauss"),
            failed: flag("sensors.mag1_fail")?,
        },
        seed: whole(p, "sensors.seed")? as u64,
    })
}

fn whole(p: &ParamSet, key: &str) -> Result<i64, ParamError> {
    let v = p.get(key);
    if v.fract() != 0.0 {
        return Err(p.invalid(key, "must be a whole number"));
    }
    Ok(v as i64)
}

/// BATT_FS_LOW_ACT / BATT_FS_CRT_ACT.
fn battery_action(p: &ParamSet, key: &str) -> Result<FailsafeAction, ParamError> {
    Ok(match whole(p, key)? {
        0 => FailsafeAction::None,
        1 | 4 => FailsafeAction::Land,
        2 | 3 | 6 => FailsafeAction::Rtl,
        7 => FailsafeAction::Brake,
        _ => return Err(p.invalid(key, "5 (terminate: motors off in flight) is not simulated")),
    })
}
