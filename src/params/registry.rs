//! Every parameter the vehicle has: its key in the TOML files, unit, valid range and meaning.
//! The files in `params/` must set each of these; nothing else is accepted.
//!
//! The registry is the table at the bottom of this file, one parameter a line. Each line also
//! names the parameter's [`Key`] constant (`Key::AIRFRAME_MASS_KG` for `airframe.mass_kg`), so
//! code that reads a parameter names it with a constant the compiler checks. Adding a
//! parameter is adding its line, its value to `params/firedrone.toml` (with its `# assumed:`
//! reason) and README's table again (`firedrone-sitl params --markdown`).

// COMPASS_DEC's range is ArduPilot's ±3.142 rad, a number of its metadata, not π.
#![allow(clippy::approx_constant)]

use std::fmt;

/// One parameter's definition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamDef {
    /// `section.name` as written in the TOML files.
    pub key: Key,
    /// Name on MAVLink (at most 16 characters; ArduPilot's name where the meaning is the same).
    pub mav_name: &'static str,
    /// MAVLink value = file value × this (100 where ArduPilot speaks cm, cm/s or centidegrees).
    pub mav_scale: f64,
    pub unit: &'static str,
    pub min: f64,
    /// When true, `min` itself is not allowed (strictly positive quantities).
    pub min_exclusive: bool,
    pub max: f64,
    pub doc: &'static str,
    /// Whether the simulator gives the value a meaning (see [`Effect`]).
    pub effect: Effect,
}

/// What a parameter does in the simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Effect {
    /// The simulator reads the value (or, when `min == max`, it states what this vehicle is
    /// and other values are refused).
    Acts,
    /// ArduCopter's parameter, there so that a ground station's pages open (QGroundControl's
    /// setup pages read it without allowing it to be missing): any value in range is taken,
    /// kept and reported, and changes nothing in the simulation.
    NoEffect,
}

/// The registry's marker for [`Effect::NoEffect`].
const NO_EFFECT: Effect = Effect::NoEffect;

/// A parameter named in code: one constant per registry line (`Key::AIRFRAME_MASS_KG`), so a
/// key that does not exist does not compile. Names that come from outside (files, MAVLink,
/// `--vary`) are looked up by string: [`Key::named`], [`index_of`], [`index_of_mav_name`],
/// [`resolve`]. Shown (`{}`) as its file key.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Key {
    index: usize,
    name: &'static str,
}

impl Key {
    /// Position in [`PARAMS`] (the MAVLink parameter index).
    pub const fn index(self) -> usize {
        self.index
    }

    /// `section.name` as written in the TOML files.
    pub const fn name(self) -> &'static str {
        self.name
    }

    pub fn def(self) -> &'static ParamDef {
        &PARAMS[self.index]
    }

    /// The parameter at `index` in registry order.
    pub fn from_index(index: usize) -> Option<Key> {
        PARAMS.get(index).map(|d| d.key)
    }

    /// The parameter whose file key is `key` (`airframe.mass_kg`).
    pub fn named(key: &str) -> Option<Key> {
        PARAMS.iter().map(|d| d.key).find(|k| k.name == key)
    }
}

impl fmt::Display for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name)
    }
}

impl fmt::Debug for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Key({})", self.name)
    }
}

const POSITIVE: bool = true;
const ZERO_OK: bool = false;

/// Defines [`PARAMS`] and a [`Key`] constant per line, from the one table below.
macro_rules! registry {
    (@effect) => { Effect::Acts };
    (@effect $effect:ident) => { $effect };
    ($($name:ident, $key:literal, $mav:literal, $scale:literal, $unit:literal, $min:literal,
       $kind:ident, $max:literal, $doc:literal $(, $effect:ident)?;)*) => {
        /// Registry positions: the compiler numbers them and refuses a constant twice.
        #[allow(non_camel_case_types, clippy::upper_case_acronyms)]
        enum Slot { $($name),* }

        impl Key {
            $(
                #[doc = concat!("`", $key, "` (", $mav, "): ", $doc)]
                pub const $name: Key = Key { index: Slot::$name as usize, name: $key };
            )*
        }

        /// The registry, in file order.
        pub const PARAMS: &[ParamDef] = &[$(
            ParamDef {
                key: Key::$name,
                mav_name: $mav,
                mav_scale: $scale,
                unit: $unit,
                min: $min,
                min_exclusive: $kind,
                max: $max,
                doc: $doc,
                effect: registry!(@effect $($effect)?),
            },
        )*];

        /// Each line's constant, as written (the tests check it spells the key).
        #[cfg(test)]
        const CONSTANT_NAMES: &[&str] = &[$(stringify!($name)),*];
    };
}

// One parameter a line: its constant, file key, MAVLink name, MAVLink scale (MAVLink value =
// file value × scale), unit in the file, minimum, whether the minimum itself is allowed
// (POSITIVE: no), maximum, meaning; then NO_EFFECT for a parameter the simulation accepts and
// ignores (see `Effect`). A minimum equal to the maximum states what this vehicle is.
registry! {
    // constant                       file key                            MAVLink             scale  unit           min  kind              max  meaning
    // Table 1 of the paper.
    AIRFRAME_MASS_KG,                 "airframe.mass_kg",                 "FD_MASS",            1.0, "kg",          0.0, POSITIVE,      1000.0, "take-off mass with one rocket loaded";
    AIRFRAME_MOTOR_TO_MOTOR_MM,       "airframe.motor_to_motor_mm",       "FD_FRAME_MM",        1.0, "mm",          0.0, POSITIVE,    10_000.0, "X-frame diagonal; arm = half of it";
    AIRFRAME_IXX_KGM2,                "airframe.ixx_kgm2",                "FD_IXX",             1.0, "kg·m²",       0.0, POSITIVE,      1000.0, "roll inertia (eq 16)";
    AIRFRAME_IYY_KGM2,                "airframe.iyy_kgm2",                "FD_IYY",             1.0, "kg·m²",       0.0, POSITIVE,      1000.0, "pitch inertia (eq 16)";
    AIRFRAME_IZZ_KGM2,                "airframe.izz_kgm2",                "FD_IZZ",             1.0, "kg·m²",       0.0, POSITIVE,      1000.0, "yaw inertia (eq 16)";
    AIRFRAME_KV_RPM_PER_VOLT,         "airframe.kv_rpm_per_volt",         "FD_MOT_KV",          1.0, "rpm/V",       0.0, ZERO_OK,    100_000.0, "motor KV (informational: the model has no battery voltage)";
    AIRFRAME_CT_NS2,                  "airframe.ct_ns2",                  "FD_CT",              1.0, "N·s²",        0.0, POSITIVE,         1.0, "thrust coefficient, F = c_t ω² (eq 2)";
    AIRFRAME_CQ_NMS2,                 "airframe.cq_nms2",                 "FD_CQ",        1000000.0, "N·m·s²",      0.0, POSITIVE,         1.0, "rotor reaction torque coefficient, c_q ω² (eq 7); µN·m·s² on MAVLink, so that MAVProxy's six decimals keep it";
    // Not in the paper.
    AIRFRAME_ROTOR_INERTIA_KGM2,      "airframe.rotor_inertia_kgm2",      "FD_JR",              1.0, "kg·m²",       0.0, ZERO_OK,          1.0, "rotor + bell inertia J_r (erratum 7)";
    AIRFRAME_OMEGA_MAX_RADPS,         "airframe.omega_max_radps",         "FD_WMAX",            1.0, "rad/s",       0.0, POSITIVE,   100_000.0, "highest rotor speed";
    AIRFRAME_MOTOR_TIME_CONSTANT_S,   "airframe.motor_time_constant_s",   "FD_MOT_TAU",         1.0, "s",           0.0, POSITIVE,        10.0, "first-order motor lag";
    AIRFRAME_DRAG_COEFFICIENT_NS2PM2, "airframe.drag_coefficient_ns2pm2", "SIM_DRAG",           1.0, "N·s²/m²",     0.0, ZERO_OK,        100.0, "quadratic body drag k in F = −k|v|v (0 = off)";
    AIRFRAME_GEAR_MAX_DESCENT_MPS,    "airframe.gear_max_descent_mps",    "FD_GEAR_SPD",        1.0, "m/s",         0.0, POSITIVE,       100.0, "fastest vertical touchdown the landing gear survives; a harder one wrecks the vehicle";
    AIRFRAME_TIP_OVER_DEG,            "airframe.tip_over_deg",            "FD_TIP_ANGLE",       1.0, "deg",         0.0, POSITIVE,       180.0, "tilt at touchdown past which the vehicle tips over and is wrecked";
    ENVIRONMENT_GRAVITY_MPS2,         "environment.gravity_mps2",         "SIM_GRAVITY",        1.0, "m/s²",        0.0, POSITIVE,       100.0, "gravitational acceleration";
    SIM_PHYSICS_RATE_HZ,              "sim.physics_rate_hz",              "SIM_RATE_HZ",        1.0, "Hz",         50.0, ZERO_OK,    100_000.0, "RK4 steps per simulated second; must divide 1 000 000";
    SIM_SPEEDUP,                      "sim.speedup",                      "SIM_SPEEDUP",        1.0, "",            0.0, ZERO_OK,    100_000.0, "simulated seconds per wall second when running the vehicle (0: as fast as possible)";
    WIND_SPEED_MPS,                   "wind.speed_mps",                   "SIM_WIND_SPD",       1.0, "m/s",         0.0, ZERO_OK,        100.0, "mean wind speed at full strength (SIM_WIND_SPD)";
    WIND_FROM_DEG,                    "wind.from_deg",                    "SIM_WIND_DIR",       1.0, "deg",         0.0, ZERO_OK,        360.0, "direction the wind comes from, clockwise from north (SIM_WIND_DIR)";
    WIND_TURBULENCE_MPS,              "wind.turbulence_mps",              "SIM_WIND_TURB",      1.0, "m/s",         0.0, ZERO_OK,         20.0, "Dryden vertical intensity σ_w (MIL-F-8785C); the horizontal σ follows with height";
    WIND_TIME_CONSTANT_S,             "wind.time_constant_s",             "SIM_WIND_TC",        1.0, "s",           0.0, ZERO_OK,        600.0, "time over which changes of the mean wind take effect (SIM_WIND_TC)";
    WIND_VERTICAL_DEG,                "wind.vertical_deg",                "SIM_WIND_DIR_Z",     1.0, "deg",       -90.0, ZERO_OK,         90.0, "vertical direction: 0 horizontal, 90 pure updraft (SIM_WIND_DIR_Z)";
    WIND_PROFILE,                     "wind.profile",                     "SIM_WIND_T",         1.0, "",            0.0, ZERO_OK,          2.0, "height profile: 0 square law, 1 none, 2 linear (SIM_WIND_T)";
    WIND_PROFILE_ALT_M,               "wind.profile_alt_m",               "SIM_WIND_T_ALT",     1.0, "m",           0.0, POSITIVE,     10000.0, "height at which the wind reaches full strength (SIM_WIND_T_ALT)";
    WIND_PROFILE_COEF,                "wind.profile_coef",                "SIM_WIND_T_COEF",    1.0, "",            0.0, ZERO_OK,          1.0, "linear profile coefficient (SIM_WIND_T_COEF)";
    SENSORS_SEED,                     "sensors.seed",                     "SIM_SEED",           1.0, "",            0.0, ZERO_OK,   16777215.0, "seed of every random process (sensor noise, turbulence)";
    SENSORS_EKF_TYPE,                 "sensors.ekf_type",                 "AHRS_EKF_TYPE",      1.0, "",            3.0, ZERO_OK,         10.0, "estimator: 3 the fused estimate (in EKF3's place), 10 the true state (ArduPilot's SITL type)";
    SENSORS_GPS1_ENABLE,              "sensors.gps1_enable",              "SIM_GPS1_ENABLE",    1.0, "",            0.0, ZERO_OK,          1.0, "GPS on (ArduPilot 4.6 name; SIM_GPS_DISABLE is its inverse)";
    SENSORS_GPS_DISABLE,              "sensors.gps_disable",              "SIM_GPS_DISABLE",    1.0, "",            0.0, ZERO_OK,          1.0, "GPS off (pre-4.6 name; always 1 − SIM_GPS1_ENABLE)";
    SENSORS_GPS1_HZ,                  "sensors.gps1_hz",                  "SIM_GPS1_HZ",        1.0, "Hz",          1.0, ZERO_OK,         50.0, "GPS fix rate";
    SENSORS_GPS1_LAG_MS,              "sensors.gps1_lag_ms",              "SIM_GPS1_LAG_MS",    1.0, "ms",          0.0, ZERO_OK,        900.0, "GPS lag";
    SENSORS_GPS_LAG_MS,               "sensors.gps_lag_ms",               "SIM_GPS_LAG_MS",     1.0, "ms",          0.0, ZERO_OK,        900.0, "GPS lag (pre-4.6 name of SIM_GPS1_LAG_MS)";
    SENSORS_GPS1_NOISE_M,             "sensors.gps1_noise_m",             "SIM_GPS1_NOISE",     1.0, "m",           0.0, ZERO_OK,        100.0, "GPS position noise, one standard deviation per axis";
    SENSORS_GPS_NOISE_M,              "sensors.gps_noise_m",              "SIM_GPS_NOISE",      1.0, "m",           0.0, ZERO_OK,        100.0, "GPS position noise (pre-4.6 name of SIM_GPS1_NOISE)";
    SENSORS_GPS1_NUMSATS,             "sensors.gps1_numsats",             "SIM_GPS1_NUMSATS",   1.0, "",            0.0, ZERO_OK,         50.0, "satellites in view";
    SENSORS_GPS_NUMSATS,              "sensors.gps_numsats",              "SIM_GPS_NUMSATS",    1.0, "",            0.0, ZERO_OK,         50.0, "satellites in view (pre-4.6 name of SIM_GPS1_NUMSATS)";
    SENSORS_GPS1_GLITCH_X_DEG,        "sensors.gps1_glitch_x_deg",        "SIM_GPS1_GLTCH_X",   1.0, "deg",        -1.0, ZERO_OK,          1.0, "GPS glitch: latitude offset";
    SENSORS_GPS1_GLITCH_Y_DEG,        "sensors.gps1_glitch_y_deg",        "SIM_GPS1_GLTCH_Y",   1.0, "deg",        -1.0, ZERO_OK,          1.0, "GPS glitch: longitude offset";
    SENSORS_GPS1_GLITCH_Z_M,          "sensors.gps1_glitch_z_m",          "SIM_GPS1_GLTCH_Z",   1.0, "m",       -1000.0, ZERO_OK,       1000.0, "GPS glitch: altitude offset";
    SENSORS_GPS_GLITCH_X_DEG,         "sensors.gps_glitch_x_deg",         "SIM_GPS_GLITCH_X",   1.0, "deg",        -1.0, ZERO_OK,          1.0, "GPS glitch latitude offset (pre-4.6 name of SIM_GPS1_GLTCH_X)";
    SENSORS_GPS_GLITCH_Y_DEG,         "sensors.gps_glitch_y_deg",         "SIM_GPS_GLITCH_Y",   1.0, "deg",        -1.0, ZERO_OK,          1.0, "GPS glitch longitude offset (pre-4.6 name of SIM_GPS1_GLTCH_Y)";
    SENSORS_GPS_GLITCH_Z_M,           "sensors.gps_glitch_z_m",           "SIM_GPS_GLITCH_Z",   1.0, "m",       -1000.0, ZERO_OK,       1000.0, "GPS glitch altitude offset (pre-4.6 name of SIM_GPS1_GLTCH_Z)";
    SENSORS_BARO_NOISE_M,             "sensors.baro_noise_m",             "SIM_BARO_RND",       1.0, "m",           0.0, ZERO_OK,        100.0, "barometer altitude noise, one standard deviation";
    SENSORS_BARO_DRIFT_MPS,           "sensors.baro_drift_mps",           "SIM_BARO_DRIFT",     1.0, "m/s",       -10.0, ZERO_OK,         10.0, "barometer drift rate";
    SENSORS_BARO_DISABLE,             "sensors.baro_disable",             "SIM_BARO_DISABLE",   1.0, "",            0.0, ZERO_OK,          1.0, "barometer off";
    SENSORS_BARO_GLITCH_M,            "sensors.baro_glitch_m",            "SIM_BARO_GLITCH",    1.0, "m",       -1000.0, ZERO_OK,       1000.0, "barometer altitude offset";
    SENSORS_ACC1_NOISE_MPS2,          "sensors.acc1_noise_mps2",          "SIM_ACC1_RND",       1.0, "m/s²",        0.0, ZERO_OK,        100.0, "accelerometer noise while the motors turn";
    SENSORS_GYR1_NOISE_DPS,           "sensors.gyr1_noise_dps",           "SIM_GYR1_RND",       1.0, "deg/s",       0.0, ZERO_OK,        100.0, "gyro noise while the motors turn";
    SENSORS_ACC1_BIAS_X_MPS2,         "sensors.acc1_bias_x_mps2",         "SIM_ACC1_BIAS_X",    1.0, "m/s²",      -10.0, ZERO_OK,         10.0, "accelerometer bias, body x";
    SENSORS_ACC1_BIAS_Y_MPS2,         "sensors.acc1_bias_y_mps2",         "SIM_ACC1_BIAS_Y",    1.0, "m/s²",      -10.0, ZERO_OK,         10.0, "accelerometer bias, body y";
    SENSORS_ACC1_BIAS_Z_MPS2,         "sensors.acc1_bias_z_mps2",         "SIM_ACC1_BIAS_Z",    1.0, "m/s²",      -10.0, ZERO_OK,         10.0, "accelerometer bias, body z";
    SENSORS_GYR1_BIAS_X_RADPS,        "sensors.gyr1_bias_x_radps",        "SIM_GYR1_BIAS_X",    1.0, "rad/s",      -1.0, ZERO_OK,          1.0, "gyro bias, body x";
    SENSORS_GYR1_BIAS_Y_RADPS,        "sensors.gyr1_bias_y_radps",        "SIM_GYR1_BIAS_Y",    1.0, "rad/s",      -1.0, ZERO_OK,          1.0, "gyro bias, body y";
    SENSORS_GYR1_BIAS_Z_RADPS,        "sensors.gyr1_bias_z_radps",        "SIM_GYR1_BIAS_Z",    1.0, "rad/s",      -1.0, ZERO_OK,          1.0, "gyro bias, body z";
    SENSORS_INS_THR_MIN,              "sensors.ins_thr_min",              "SIM_INS_THR_MIN",    1.0, "",            0.0, ZERO_OK,          1.0, "IMU noise applies above this fraction of the largest rotor speed";
    SENSORS_ACCEL1_FAIL,              "sensors.accel1_fail",              "SIM_ACCEL1_FAIL",    1.0, "",            0.0, ZERO_OK,          1.0, "accelerometer failed";
    SENSORS_MAG_NOISE_MGAUSS,         "sensors.mag_noise_mgauss",         "SIM_MAG_RND",        1.0, "mGauss",      0.0, ZERO_OK,       1000.0, "compass noise";
    SENSORS_MAG1_FAIL,                "sensors.mag1_fail",                "SIM_MAG1_FAIL",      1.0, "",            0.0, ZERO_OK,          1.0, "compass failed";
    FAULTS_ENGINE_FAIL,               "faults.engine_fail",               "SIM_ENGINE_FAIL",    1.0, "",            0.0, ZERO_OK,         15.0, "motors (ArduCopter outputs, bit 0 = output 1) whose thrust SIM_ENGINE_MUL scales";
    FAULTS_ENGINE_MUL,                "faults.engine_mul",                "SIM_ENGINE_MUL",     1.0, "",            0.0, ZERO_OK,          1.0, "thrust factor of the motors in SIM_ENGINE_FAIL";
    FAULTS_BATT_VOLTAGE_V,            "faults.batt_voltage_v",            "SIM_BATT_VOLTAGE",   1.0, "V",           0.0, ZERO_OK,        100.0, "battery voltage the monitor reads (0: the battery model's)";
    FAULTS_RC_FAIL,                   "faults.rc_fail",                   "SIM_RC_FAIL",        1.0, "",            0.0, ZERO_OK,          2.0, "RC: 0 ok, 1 no pulses (sticks lost), 2 neutral sticks with throttle low";
    FAULTS_SHOVE_X_MPS2,              "faults.shove_x_mps2",              "SIM_SHOVE_X",        1.0, "m/s²",     -100.0, ZERO_OK,        100.0, "shove: acceleration along body x";
    FAULTS_SHOVE_Y_MPS2,              "faults.shove_y_mps2",              "SIM_SHOVE_Y",        1.0, "m/s²",     -100.0, ZERO_OK,        100.0, "shove: acceleration along body y";
    FAULTS_SHOVE_Z_MPS2,              "faults.shove_z_mps2",              "SIM_SHOVE_Z",        1.0, "m/s²",     -100.0, ZERO_OK,        100.0, "shove: acceleration along body z";
    FAULTS_SHOVE_TIME_MS,             "faults.shove_time_ms",             "SIM_SHOVE_TIME",     1.0, "ms",          0.0, ZERO_OK,      60000.0, "shove duration; setting it starts the shove, and it returns to 0 after";
    CONTROL_OUTER_RATE_HZ,            "control.outer_rate_hz",            "FD_OUTER_HZ",        1.0, "Hz",          1.0, ZERO_OK,    100_000.0, "rate of the position, velocity and heading loops (the attitude and rate loops run every physics step)";
    CONTROL_POS_XY_P,                 "control.pos_xy_p",                 "PSC_POSXY_P",        1.0, "1/s",         0.0, POSITIVE,       100.0, "horizontal position P";
    CONTROL_POS_Z_P,                  "control.pos_z_p",                  "PSC_POSZ_P",         1.0, "1/s",         0.0, POSITIVE,       100.0, "vertical position P";
    CONTROL_VEL_XY_P,                 "control.vel_xy_p",                 "PSC_VELXY_P",        1.0, "1/s",         0.0, POSITIVE,       100.0, "horizontal velocity P";
    CONTROL_VEL_XY_I,                 "control.vel_xy_i",                 "PSC_VELXY_I",        1.0, "1/s²",        0.0, ZERO_OK,        100.0, "horizontal velocity I";
    CONTROL_VEL_Z_P,                  "control.vel_z_p",                  "PSC_VELZ_P",         1.0, "1/s",         0.0, POSITIVE,       100.0, "vertical velocity P";
    CONTROL_VEL_Z_I,                  "control.vel_z_i",                  "PSC_VELZ_I",         1.0, "1/s²",        0.0, ZERO_OK,        100.0, "vertical velocity I";
    CONTROL_ATT_RP_P,                 "control.att_rp_p",                 "FD_ATT_RP_P",        1.0, "1/s",         0.0, POSITIVE,       100.0, "roll/pitch attitude P";
    CONTROL_ATT_YAW_P,                "control.att_yaw_p",                "ATC_ANG_YAW_P",      1.0, "1/s",         0.0, POSITIVE,       100.0, "heading P";
    CONTROL_RATE_RP_P,                "control.rate_rp_p",                "FD_RATE_RP_P",       1.0, "1/s",         0.0, POSITIVE,      1000.0, "roll/pitch rate P (angular acceleration per rate error)";
    CONTROL_RATE_RP_I,                "control.rate_rp_i",                "FD_RATE_RP_I",       1.0, "1/s²",        0.0, ZERO_OK,       1000.0, "roll/pitch rate I";
    CONTROL_RATE_YAW_P,               "control.rate_yaw_p",               "FD_RATE_Y_P",        1.0, "1/s",         0.0, POSITIVE,      1000.0, "yaw rate P";
    CONTROL_RATE_YAW_I,               "control.rate_yaw_i",               "FD_RATE_Y_I",        1.0, "1/s²",        0.0, ZERO_OK,       1000.0, "yaw rate I";
    LIMITS_SPEED_XY_MPS,              "limits.speed_xy_mps",              "WPNAV_SPEED",      100.0, "m/s",         0.0, POSITIVE,        50.0, "horizontal speed limit (WPNAV_SPEED)";
    LIMITS_SPEED_UP_MPS,              "limits.speed_up_mps",              "WPNAV_SPEED_UP",   100.0, "m/s",         0.0, POSITIVE,        20.0, "climb rate limit (WPNAV_SPEED_UP)";
    LIMITS_SPEED_DOWN_MPS,            "limits.speed_down_mps",            "WPNAV_SPEED_DN",   100.0, "m/s",         0.0, POSITIVE,        20.0, "descent rate limit (WPNAV_SPEED_DN)";
    LIMITS_ACCEL_XY_MPS2,             "limits.accel_xy_mps2",             "WPNAV_ACCEL",      100.0, "m/s²",        0.0, POSITIVE,        20.0, "horizontal acceleration limit (WPNAV_ACCEL)";
    LIMITS_ACCEL_Z_MPS2,              "limits.accel_z_mps2",              "WPNAV_ACCEL_Z",    100.0, "m/s²",        0.0, POSITIVE,        20.0, "vertical acceleration limit (WPNAV_ACCEL_Z)";
    LIMITS_TILT_MAX_DEG,              "limits.tilt_max_deg",              "ANGLE_MAX",        100.0, "deg",         0.0, POSITIVE,        80.0, "largest lean angle (ANGLE_MAX)";
    LIMITS_YAW_RATE_MAX_DEGPS,        "limits.yaw_rate_max_degps",        "ATC_RATE_Y_MAX",     1.0, "deg/s",       0.0, POSITIVE,       720.0, "largest heading rate";
    LIMITS_YAW_ACCEL_SHARE,           "limits.yaw_accel_share",           "FD_YAW_ACC_SHR",     1.0, "",            0.0, POSITIVE,         1.0, "share of the hover yaw authority heading changes plan with";
    LIMITS_OMEGA_MIN_RADPS,           "limits.omega_min_radps",           "FD_WMIN",            1.0, "rad/s",       0.0, ZERO_OK,    100_000.0, "lowest rotor speed in flight (MOT_SPIN_MIN)";
    LIMITS_OMEGA_SPIN_ARMED_RADPS,    "limits.omega_spin_armed_radps",    "FD_WSPIN",           1.0, "rad/s",       0.0, ZERO_OK,    100_000.0, "rotor speed armed on the ground (MOT_SPIN_ARM)";
    LANDING_SPEED_MPS,                "landing.speed_mps",                "LAND_SPEED",       100.0, "m/s",         0.0, POSITIVE,        10.0, "final descent rate (LAND_SPEED)";
    LANDING_ALT_LOW_M,                "landing.alt_low_m",                "LAND_ALT_LOW",     100.0, "m",           0.0, ZERO_OK,       1000.0, "below this height the final descent rate applies (LAND_ALT_LOW)";
    VEHICLE_SYSID,                    "vehicle.sysid",                    "SYSID_THISMAV",      1.0, "",            1.0, ZERO_OK,        254.0, "MAVLink system id of this vehicle";
    VEHICLE_TAKEOFF_ALT_M,            "vehicle.takeoff_alt_m",            "PILOT_TKOFF_ALT",  100.0, "m",           0.0, ZERO_OK,       1000.0, "default take-off height when a command gives none";
    VEHICLE_RTL_ALT_M,                "vehicle.rtl_alt_m",                "RTL_ALT",          100.0, "m",           0.0, ZERO_OK,       1000.0, "RTL climbs to at least this height above home before returning";
    VEHICLE_ARMING_CHECK,             "vehicle.arming_check",             "ARMING_CHECK",       1.0, "",            0.0, ZERO_OK,          1.0, "1: pre-arm checks on; 0: skip them";
    VEHICLE_DISARM_DELAY_S,           "vehicle.disarm_delay_s",           "DISARM_DELAY",       1.0, "s",           0.0, ZERO_OK,        127.0, "disarm this long after landing (0: never)";
    VEHICLE_GCS_TIMEOUT_S,            "vehicle.gcs_timeout_s",            "FD_VEL_TIMEOUT",     1.0, "s",           0.1, ZERO_OK,         60.0, "a guided velocity not refreshed for this long becomes a hold";
    BATTERY_CAPACITY_MAH,             "battery.capacity_mah",             "BATT_CAPACITY",      1.0, "mAh",         0.0, POSITIVE, 1_000_000.0, "battery capacity";
    BATTERY_VOLTAGE_FULL_V,           "battery.voltage_full_v",           "FD_BATT_VFULL",      1.0, "V",           0.0, POSITIVE,       100.0, "battery voltage when full";
    BATTERY_VOLTAGE_EMPTY_V,          "battery.voltage_empty_v",          "FD_BATT_VEMPTY",     1.0, "V",           0.0, POSITIVE,       100.0, "battery voltage when empty";
    BATTERY_EFFICIENCY,               "battery.efficiency",               "FD_BATT_EFF",        1.0, "",            0.0, POSITIVE,         1.0, "share of battery power that reaches the rotors as induced power";
    ROCKET_MASS_KG,                   "rocket.mass_kg",                   "FD_RKT_MASS",        1.0, "kg",          0.0, POSITIVE,       100.0, "mass of one rocket (the paper cites 1.3–1.5 kg extinguishing balls)";
    ROCKET_X_M,                       "rocket.x_m",                       "FD_RKT_X",           1.0, "m",          -5.0, ZERO_OK,          5.0, "rocket centre ahead of the loaded centre of gravity (paper x_rocket)";
    ROCKET_Z_M,                       "rocket.z_m",                       "FD_RKT_Z",           1.0, "m",          -5.0, ZERO_OK,          5.0, "rocket centre above the loaded centre of gravity (paper z_rocket; negative = below)";
    ROCKET_LENGTH_M,                  "rocket.length_m",                  "FD_RKT_LEN",         1.0, "m",           0.0, ZERO_OK,          5.0, "rocket length (a uniform rod along x_b for the inertia change)";
    ROCKET_FRICTION_N,                "rocket.friction_n",                "FD_RKT_FMS",         1.0, "N",           0.0, ZERO_OK,     10_000.0, "F_ms: friction on the vehicle while the rocket is in the tube (eq 21)";
    ROCKET_PITCH_MOMENT_NM,           "rocket.pitch_moment_nm",           "FD_RKT_MMS",         1.0, "N·m",     -1000.0, ZERO_OK,       1000.0, "M_ms: pitch moment while the rocket is in the tube (eq 21, erratum 5)";
    ROCKET_PULSE_MS,                  "rocket.pulse_ms",                  "FD_RKT_TAU",         1.0, "ms",          0.0, ZERO_OK,       1000.0, "τ: how long the rocket is in the tube";
    ROCKET_MUZZLE_SPEED_MPS,          "rocket.muzzle_speed_mps",          "FD_RKT_V0",          1.0, "m/s",         0.0, POSITIVE,      1000.0, "rocket speed relative to the vehicle at the muzzle";
    ROCKET_DRAG_PER_MASS,             "rocket.drag_per_mass",             "FD_RKT_DRAG",        1.0, "1/m",         0.0, ZERO_OK,         10.0, "rocket quadratic drag k/m (0: none)";
    LAUNCHER_ROUNDS,                  "launcher.rounds",                  "LNCH_ROUNDS",        1.0, "",            0.0, ZERO_OK,         16.0, "rockets in the magazine at start (the airframe mass includes them)";
    LAUNCHER_MAX_SPEED_MPS,           "launcher.max_speed_mps",           "LNCH_MAX_SPD",       1.0, "m/s",         0.0, POSITIVE,        20.0, "firing refused above this speed";
    LAUNCHER_MAX_TILT_DEG,            "launcher.max_tilt_deg",            "LNCH_MAX_TILT",      1.0, "deg",         0.0, POSITIVE,        45.0, "firing refused above this tilt";
    LAUNCHER_RANGE_MIN_M,             "launcher.range_min_m",             "LNCH_RNG_MIN",       1.0, "m",           0.0, ZERO_OK,       1000.0, "firing refused nearer than this to the target window (0: no check)";
    LAUNCHER_RANGE_MAX_M,             "launcher.range_max_m",             "LNCH_RNG_MAX",       1.0, "m",           0.0, ZERO_OK,       1000.0, "firing refused farther than this from the target window (0: no check)";
    LAUNCHER_SERVO_CHANNEL,           "launcher.servo_channel",           "LNCH_SERVO_CH",      1.0, "",            0.0, ZERO_OK,         16.0, "DO_SET_SERVO on this output fires (0: off; 1-4 are the motors)";
    LAUNCHER_SERVO_FIRE_PWM,          "launcher.servo_fire_pwm",          "LNCH_SERVO_PWM",     1.0, "us",        800.0, ZERO_OK,       2200.0, "DO_SET_SERVO at or above this PWM on LNCH_SERVO_CH fires";
    MISSION_WP_RADIUS_M,              "mission.wp_radius_m",              "WPNAV_RADIUS",     100.0, "m",          0.05, ZERO_OK,         10.0, "a mission waypoint counts as reached this close (WPNAV_RADIUS)";
    PILOT_CLIMB_RATE_MPS,             "pilot.climb_rate_mps",             "PILOT_SPEED_UP",   100.0, "m/s",         0.0, POSITIVE,         5.0, "full-stick climb rate in ALT_HOLD and LOITER (PILOT_SPEED_UP)";
    PILOT_DESCENT_RATE_MPS,           "pilot.descent_rate_mps",           "PILOT_SPEED_DN",   100.0, "m/s",         0.0, ZERO_OK,          5.0, "full-stick descent rate (0: PILOT_SPEED_UP) (PILOT_SPEED_DN)";
    PILOT_LOITER_SPEED_MPS,           "pilot.loiter_speed_mps",           "LOIT_SPEED",       100.0, "m/s",         0.0, POSITIVE,        20.0, "full-stick horizontal speed in LOITER (LOIT_SPEED)";
    PILOT_LOITER_ACCEL_MPS2,          "pilot.loiter_accel_mps2",          "LOIT_ACC_MAX",     100.0, "m/s/s",       0.0, POSITIVE,        10.0, "LOITER's acceleration toward the stick's velocity (LOIT_ACC_MAX)";
    PILOT_LOITER_BRAKE_ACCEL_MPS2,    "pilot.loiter_brake_accel_mps2",    "LOIT_BRK_ACCEL",   100.0, "m/s/s",       0.0, POSITIVE,        10.0, "LOITER's braking when the stick is released (LOIT_BRK_ACCEL)";
    PILOT_YAW_RATE_DPS,               "pilot.yaw_rate_dps",               "PILOT_Y_RATE",       1.0, "deg/s",       0.0, POSITIVE,       360.0, "full-stick yaw rate (PILOT_Y_RATE; the airframe's own limit still applies)";
    PILOT_YAW_EXPO,                   "pilot.yaw_expo",                   "PILOT_Y_EXPO",       1.0, "",           -0.5, ZERO_OK,          1.0, "yaw stick expo (PILOT_Y_EXPO)";
    PILOT_RP_EXPO,                    "pilot.rp_expo",                    "FD_STK_RP_EXPO",     1.0, "",            0.0, ZERO_OK,         0.95, "roll/pitch stick expo (0: linear)";
    PILOT_THROTTLE_DEADZONE,          "pilot.throttle_deadzone",          "THR_DZ",             1.0, "us",          0.0, ZERO_OK,        300.0, "throttle dead band around mid-stick, of the 1000 us range (THR_DZ)";
    PILOT_OVERRIDE_TIMEOUT_S,         "pilot.override_timeout_s",         "RC_OVERRIDE_TIME",   1.0, "s",           0.0, POSITIVE,       120.0, "sticks (MANUAL_CONTROL, RC override) older than this are lost (RC_OVERRIDE_TIME)";
    PILOT_GCS_SYSID,                  "pilot.gcs_sysid",                  "SYSID_MYGCS",        1.0, "",            1.0, ZERO_OK,        255.0, "the GCS whose sticks and heartbeats count (SYSID_MYGCS)";
    FAILSAFE_GCS_ENABLE,              "failsafe.gcs_enable",              "FS_GCS_ENABLE",      1.0, "",            0.0, ZERO_OK,          7.0, "GCS heartbeat lost: 0 off, 1 RTL, 3 RTL, 4 LAND, 5 LAND, 6 RTL, 7 BRAKE-or-LAND (FS_GCS_ENABLE)";
    FAILSAFE_GCS_TIMEOUT_S,           "failsafe.gcs_timeout_s",           "FS_GCS_TIMEOUT",     1.0, "s",           2.0, ZERO_OK,        120.0, "no GCS heartbeat for this long is a GCS failsafe (FS_GCS_TIMEOUT)";
    FAILSAFE_OPTIONS,                 "failsafe.options",                 "FS_OPTIONS",         1.0, "",            0.0, ZERO_OK,        255.0, "bits: 2 continue AUTO on GCS loss, 8 continue landing, 16 continue pilot modes (FS_OPTIONS)";
    FAILSAFE_BATT_LOW_VOLT,           "failsafe.batt_low_volt",           "BATT_LOW_VOLT",      1.0, "V",           0.0, ZERO_OK,        100.0, "battery low below this voltage (0: off) (BATT_LOW_VOLT)";
    FAILSAFE_BATT_LOW_MAH,            "failsafe.batt_low_mah",            "BATT_LOW_MAH",       1.0, "mAh",         0.0, ZERO_OK,    1000000.0, "battery low below this remaining capacity (0: off) (BATT_LOW_MAH)";
    FAILSAFE_BATT_LOW_TIMER_S,        "failsafe.batt_low_timer_s",        "BATT_LOW_TIMER",     1.0, "s",           0.0, ZERO_OK,        120.0, "the voltage must stay low this long (BATT_LOW_TIMER)";
    FAILSAFE_BATT_LOW_ACTION,         "failsafe.batt_low_action",         "BATT_FS_LOW_ACT",    1.0, "",            0.0, ZERO_OK,          7.0, "battery low: 0 none, 1 LAND, 2 RTL, 3 RTL, 4 LAND, 6 RTL, 7 BRAKE-or-LAND (BATT_FS_LOW_ACT)";
    FAILSAFE_BATT_CRT_VOLT,           "failsafe.batt_crt_volt",           "BATT_CRT_VOLT",      1.0, "V",           0.0, ZERO_OK,        100.0, "battery critical below this voltage (0: off) (BATT_CRT_VOLT)";
    FAILSAFE_BATT_CRT_MAH,            "failsafe.batt_crt_mah",            "BATT_CRT_MAH",       1.0, "mAh",         0.0, ZERO_OK,    1000000.0, "battery critical below this remaining capacity (0: off) (BATT_CRT_MAH)";
    FAILSAFE_BATT_CRT_ACTION,         "failsafe.batt_crt_action",         "BATT_FS_CRT_ACT",    1.0, "",            0.0, ZERO_OK,          7.0, "battery critical: as BATT_FS_LOW_ACT (BATT_FS_CRT_ACT)";
    FAILSAFE_EKF_ACTION,              "failsafe.ekf_action",              "FS_EKF_ACTION",      1.0, "",            1.0, ZERO_OK,          3.0, "EKF failsafe: 1 LAND, 2 ALT_HOLD, 3 LAND even in modes without GPS";
    FAILSAFE_EKF_THRESH,              "failsafe.ekf_thresh",              "FS_EKF_THRESH",      1.0, "",            0.0, POSITIVE,         1.0, "EKF failsafe: test ratio at which a variance counts as bad";
    FAILSAFE_CRASH_CHECK,             "failsafe.crash_check",             "FS_CRASH_CHECK",     1.0, "",            0.0, ZERO_OK,          1.0, "disarm when crashed";
    FENCE_ENABLE,                     "fence.enable",                     "FENCE_ENABLE",       1.0, "",            0.0, ZERO_OK,          1.0, "the geofence is on (FENCE_ENABLE)";
    FENCE_KIND,                       "fence.kind",                       "FENCE_TYPE",         1.0, "",            0.0, ZERO_OK,         15.0, "bits: 1 max altitude, 2 circle around home (4 polygon, 8 min altitude: not simulated) (FENCE_TYPE)";
    FENCE_ACTION,                     "fence.action",                     "FENCE_ACTION",       1.0, "",            0.0, ZERO_OK,          5.0, "breach: 0 report, 1 RTL-or-LAND, 2 LAND, 3 RTL, 4 BRAKE-or-LAND, 5 RTL (FENCE_ACTION)";
    FENCE_RADIUS_M,                   "fence.radius_m",                   "FENCE_RADIUS",       1.0, "m",          30.0, ZERO_OK,      10000.0, "circle fence radius around home (FENCE_RADIUS)";
    FENCE_ALT_MAX_M,                  "fence.alt_max_m",                  "FENCE_ALT_MAX",      1.0, "m",          10.0, ZERO_OK,       1000.0, "altitude fence above home (FENCE_ALT_MAX)";
    FENCE_MARGIN_M,                   "fence.margin_m",                   "FENCE_MARGIN",       1.0, "m",           1.0, ZERO_OK,         10.0, "guided targets must stay this far inside the fence (FENCE_MARGIN)";
    LOG_BITMASK,                      "log.bitmask",                      "LOG_BITMASK",        1.0, "",            0.0, ZERO_OK,    4194303.0, "what the DataFlash log records, ArduCopter's bits: 0 fast attitude (ANG, RATE at 400 Hz), 1 medium attitude (10 Hz), 2 GPS, 4 CTUN, 5 PSC, 6 RCIN, 7 IMU and BARO, 8 CMD, 9 BAT, 10 RCOU, 13 MAG, 18 fast IMU; 3, 11, 12, 15, 17, 19-21 accepted, no effect in simulation (0: no log)";
    LOG_DISARMED,                     "log.disarmed",                     "LOG_DISARMED",       1.0, "",            0.0, ZERO_OK,          3.0, "log while disarmed: 0 no (a log starts at arming), 1 yes, 2 yes (no USB here), 3 yes, and a log of a vehicle that never armed is discarded";
    // ArduCopter's parameters that QGroundControl's setup pages read (../shared/qgc-notes.md),
    // with values under which every setup component is complete, as ArduPilot SITL's are.
    FRAME_CLASS,                      "frame.class",                      "FRAME_CLASS",        1.0, "",              1.0, ZERO_OK,             1.0, "frame class: 1 QUAD, the X-frame quadrotor of the paper (other classes are refused)";
    FRAME_TYPE,                       "frame.type",                       "FRAME_TYPE",         1.0, "",              1.0, ZERO_OK,             1.0, "frame type: 1 X, the motors on the diagonals of eq 7 (other types are refused)";
    RC_MAP_ROLL,                      "rc.map_roll",                      "RCMAP_ROLL",         1.0, "",              1.0, ZERO_OK,            16.0, "RC channel of the roll stick (RCMAP_ROLL)";
    RC_MAP_PITCH,                     "rc.map_pitch",                     "RCMAP_PITCH",        1.0, "",              1.0, ZERO_OK,            16.0, "RC channel of the pitch stick (RCMAP_PITCH)";
    RC_MAP_THROTTLE,                  "rc.map_throttle",                  "RCMAP_THROTTLE",     1.0, "",              1.0, ZERO_OK,            16.0, "RC channel of the throttle stick (RCMAP_THROTTLE)";
    RC_MAP_YAW,                       "rc.map_yaw",                       "RCMAP_YAW",          1.0, "",              1.0, ZERO_OK,            16.0, "RC channel of the yaw stick (RCMAP_YAW)";
    RC_CH1_MIN_US,                    "rc.ch1_min_us",                    "RC1_MIN",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 1: PWM at the low end (calibration)";
    RC_CH1_TRIM_US,                   "rc.ch1_trim_us",                   "RC1_TRIM",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 1: PWM at the centre (calibration)";
    RC_CH1_MAX_US,                    "rc.ch1_max_us",                    "RC1_MAX",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 1: PWM at the high end (calibration)";
    RC_CH1_REVERSED,                  "rc.ch1_reversed",                  "RC1_REVERSED",       1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 1 reversed (1)";
    RC_CH1_DZ_US,                     "rc.ch1_dz_us",                     "RC1_DZ",             1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 1: dead band around trim (around the low end on the throttle channel)";
    RC_CH1_OPTION,                    "rc.ch1_option",                    "RC1_OPTION",         1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 1: auxiliary switch function (ArduCopter's RC1_OPTION numbers)", NO_EFFECT;
    RC_CH2_MIN_US,                    "rc.ch2_min_us",                    "RC2_MIN",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 2: PWM at the low end (calibration)";
    RC_CH2_TRIM_US,                   "rc.ch2_trim_us",                   "RC2_TRIM",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 2: PWM at the centre (calibration)";
    RC_CH2_MAX_US,                    "rc.ch2_max_us",                    "RC2_MAX",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 2: PWM at the high end (calibration)";
    RC_CH2_REVERSED,                  "rc.ch2_reversed",                  "RC2_REVERSED",       1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 2 reversed (1)";
    RC_CH2_DZ_US,                     "rc.ch2_dz_us",                     "RC2_DZ",             1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 2: dead band around trim (around the low end on the throttle channel)";
    RC_CH2_OPTION,                    "rc.ch2_option",                    "RC2_OPTION",         1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 2: auxiliary switch function (ArduCopter's RC2_OPTION numbers)", NO_EFFECT;
    RC_CH3_MIN_US,                    "rc.ch3_min_us",                    "RC3_MIN",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 3: PWM at the low end (calibration)";
    RC_CH3_TRIM_US,                   "rc.ch3_trim_us",                   "RC3_TRIM",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 3: PWM at the centre (calibration)";
    RC_CH3_MAX_US,                    "rc.ch3_max_us",                    "RC3_MAX",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 3: PWM at the high end (calibration)";
    RC_CH3_REVERSED,                  "rc.ch3_reversed",                  "RC3_REVERSED",       1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 3 reversed (1)";
    RC_CH3_DZ_US,                     "rc.ch3_dz_us",                     "RC3_DZ",             1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 3: dead band around trim (around the low end on the throttle channel)";
    RC_CH3_OPTION,                    "rc.ch3_option",                    "RC3_OPTION",         1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 3: auxiliary switch function (ArduCopter's RC3_OPTION numbers)", NO_EFFECT;
    RC_CH4_MIN_US,                    "rc.ch4_min_us",                    "RC4_MIN",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 4: PWM at the low end (calibration)";
    RC_CH4_TRIM_US,                   "rc.ch4_trim_us",                   "RC4_TRIM",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 4: PWM at the centre (calibration)";
    RC_CH4_MAX_US,                    "rc.ch4_max_us",                    "RC4_MAX",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 4: PWM at the high end (calibration)";
    RC_CH4_REVERSED,                  "rc.ch4_reversed",                  "RC4_REVERSED",       1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 4 reversed (1)";
    RC_CH4_DZ_US,                     "rc.ch4_dz_us",                     "RC4_DZ",             1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 4: dead band around trim (around the low end on the throttle channel)";
    RC_CH4_OPTION,                    "rc.ch4_option",                    "RC4_OPTION",         1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 4: auxiliary switch function (ArduCopter's RC4_OPTION numbers)", NO_EFFECT;
    RC_CH5_MIN_US,                    "rc.ch5_min_us",                    "RC5_MIN",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 5: PWM at the low end (calibration)";
    RC_CH5_TRIM_US,                   "rc.ch5_trim_us",                   "RC5_TRIM",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 5: PWM at the centre (calibration)";
    RC_CH5_MAX_US,                    "rc.ch5_max_us",                    "RC5_MAX",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 5: PWM at the high end (calibration)";
    RC_CH5_REVERSED,                  "rc.ch5_reversed",                  "RC5_REVERSED",       1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 5 reversed (1)";
    RC_CH5_DZ_US,                     "rc.ch5_dz_us",                     "RC5_DZ",             1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 5: dead band around trim (around the low end on the throttle channel)";
    RC_CH5_OPTION,                    "rc.ch5_option",                    "RC5_OPTION",         1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 5: auxiliary switch function (ArduCopter's RC5_OPTION numbers)", NO_EFFECT;
    RC_CH6_MIN_US,                    "rc.ch6_min_us",                    "RC6_MIN",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 6: PWM at the low end (calibration)";
    RC_CH6_TRIM_US,                   "rc.ch6_trim_us",                   "RC6_TRIM",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 6: PWM at the centre (calibration)";
    RC_CH6_MAX_US,                    "rc.ch6_max_us",                    "RC6_MAX",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 6: PWM at the high end (calibration)";
    RC_CH6_REVERSED,                  "rc.ch6_reversed",                  "RC6_REVERSED",       1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 6 reversed (1)";
    RC_CH6_DZ_US,                     "rc.ch6_dz_us",                     "RC6_DZ",             1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 6: dead band around trim (around the low end on the throttle channel)";
    RC_CH6_OPTION,                    "rc.ch6_option",                    "RC6_OPTION",         1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 6: auxiliary switch function (ArduCopter's RC6_OPTION numbers)", NO_EFFECT;
    RC_CH7_MIN_US,                    "rc.ch7_min_us",                    "RC7_MIN",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 7: PWM at the low end (calibration)";
    RC_CH7_TRIM_US,                   "rc.ch7_trim_us",                   "RC7_TRIM",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 7: PWM at the centre (calibration)";
    RC_CH7_MAX_US,                    "rc.ch7_max_us",                    "RC7_MAX",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 7: PWM at the high end (calibration)";
    RC_CH7_REVERSED,                  "rc.ch7_reversed",                  "RC7_REVERSED",       1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 7 reversed (1)";
    RC_CH7_DZ_US,                     "rc.ch7_dz_us",                     "RC7_DZ",             1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 7: dead band around trim (around the low end on the throttle channel)";
    RC_CH7_OPTION,                    "rc.ch7_option",                    "RC7_OPTION",         1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 7: auxiliary switch function (ArduCopter's RC7_OPTION numbers)", NO_EFFECT;
    RC_CH8_MIN_US,                    "rc.ch8_min_us",                    "RC8_MIN",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 8: PWM at the low end (calibration)";
    RC_CH8_TRIM_US,                   "rc.ch8_trim_us",                   "RC8_TRIM",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 8: PWM at the centre (calibration)";
    RC_CH8_MAX_US,                    "rc.ch8_max_us",                    "RC8_MAX",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 8: PWM at the high end (calibration)";
    RC_CH8_REVERSED,                  "rc.ch8_reversed",                  "RC8_REVERSED",       1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 8 reversed (1)";
    RC_CH8_DZ_US,                     "rc.ch8_dz_us",                     "RC8_DZ",             1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 8: dead band around trim (around the low end on the throttle channel)";
    RC_CH8_OPTION,                    "rc.ch8_option",                    "RC8_OPTION",         1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 8: auxiliary switch function (ArduCopter's RC8_OPTION numbers)", NO_EFFECT;
    RC_CH9_MIN_US,                    "rc.ch9_min_us",                    "RC9_MIN",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 9: PWM at the low end (calibration)";
    RC_CH9_TRIM_US,                   "rc.ch9_trim_us",                   "RC9_TRIM",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 9: PWM at the centre (calibration)";
    RC_CH9_MAX_US,                    "rc.ch9_max_us",                    "RC9_MAX",            1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 9: PWM at the high end (calibration)";
    RC_CH9_REVERSED,                  "rc.ch9_reversed",                  "RC9_REVERSED",       1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 9 reversed (1)";
    RC_CH9_DZ_US,                     "rc.ch9_dz_us",                     "RC9_DZ",             1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 9: dead band around trim (around the low end on the throttle channel)";
    RC_CH9_OPTION,                    "rc.ch9_option",                    "RC9_OPTION",         1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 9: auxiliary switch function (ArduCopter's RC9_OPTION numbers)", NO_EFFECT;
    RC_CH10_MIN_US,                   "rc.ch10_min_us",                   "RC10_MIN",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 10: PWM at the low end (calibration)";
    RC_CH10_TRIM_US,                  "rc.ch10_trim_us",                  "RC10_TRIM",          1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 10: PWM at the centre (calibration)";
    RC_CH10_MAX_US,                   "rc.ch10_max_us",                   "RC10_MAX",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 10: PWM at the high end (calibration)";
    RC_CH10_REVERSED,                 "rc.ch10_reversed",                 "RC10_REVERSED",      1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 10 reversed (1)";
    RC_CH10_DZ_US,                    "rc.ch10_dz_us",                    "RC10_DZ",            1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 10: dead band around trim (around the low end on the throttle channel)";
    RC_CH10_OPTION,                   "rc.ch10_option",                   "RC10_OPTION",        1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 10: auxiliary switch function (ArduCopter's RC10_OPTION numbers)", NO_EFFECT;
    RC_CH11_MIN_US,                   "rc.ch11_min_us",                   "RC11_MIN",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 11: PWM at the low end (calibration)";
    RC_CH11_TRIM_US,                  "rc.ch11_trim_us",                  "RC11_TRIM",          1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 11: PWM at the centre (calibration)";
    RC_CH11_MAX_US,                   "rc.ch11_max_us",                   "RC11_MAX",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 11: PWM at the high end (calibration)";
    RC_CH11_REVERSED,                 "rc.ch11_reversed",                 "RC11_REVERSED",      1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 11 reversed (1)";
    RC_CH11_DZ_US,                    "rc.ch11_dz_us",                    "RC11_DZ",            1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 11: dead band around trim (around the low end on the throttle channel)";
    RC_CH11_OPTION,                   "rc.ch11_option",                   "RC11_OPTION",        1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 11: auxiliary switch function (ArduCopter's RC11_OPTION numbers)", NO_EFFECT;
    RC_CH12_MIN_US,                   "rc.ch12_min_us",                   "RC12_MIN",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 12: PWM at the low end (calibration)";
    RC_CH12_TRIM_US,                  "rc.ch12_trim_us",                  "RC12_TRIM",          1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 12: PWM at the centre (calibration)";
    RC_CH12_MAX_US,                   "rc.ch12_max_us",                   "RC12_MAX",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 12: PWM at the high end (calibration)";
    RC_CH12_REVERSED,                 "rc.ch12_reversed",                 "RC12_REVERSED",      1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 12 reversed (1)";
    RC_CH12_DZ_US,                    "rc.ch12_dz_us",                    "RC12_DZ",            1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 12: dead band around trim (around the low end on the throttle channel)";
    RC_CH12_OPTION,                   "rc.ch12_option",                   "RC12_OPTION",        1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 12: auxiliary switch function (ArduCopter's RC12_OPTION numbers)", NO_EFFECT;
    RC_CH13_MIN_US,                   "rc.ch13_min_us",                   "RC13_MIN",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 13: PWM at the low end (calibration)";
    RC_CH13_TRIM_US,                  "rc.ch13_trim_us",                  "RC13_TRIM",          1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 13: PWM at the centre (calibration)";
    RC_CH13_MAX_US,                   "rc.ch13_max_us",                   "RC13_MAX",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 13: PWM at the high end (calibration)";
    RC_CH13_REVERSED,                 "rc.ch13_reversed",                 "RC13_REVERSED",      1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 13 reversed (1)";
    RC_CH13_DZ_US,                    "rc.ch13_dz_us",                    "RC13_DZ",            1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 13: dead band around trim (around the low end on the throttle channel)";
    RC_CH13_OPTION,                   "rc.ch13_option",                   "RC13_OPTION",        1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 13: auxiliary switch function (ArduCopter's RC13_OPTION numbers)", NO_EFFECT;
    RC_CH14_MIN_US,                   "rc.ch14_min_us",                   "RC14_MIN",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 14: PWM at the low end (calibration)";
    RC_CH14_TRIM_US,                  "rc.ch14_trim_us",                  "RC14_TRIM",          1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 14: PWM at the centre (calibration)";
    RC_CH14_MAX_US,                   "rc.ch14_max_us",                   "RC14_MAX",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 14: PWM at the high end (calibration)";
    RC_CH14_REVERSED,                 "rc.ch14_reversed",                 "RC14_REVERSED",      1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 14 reversed (1)";
    RC_CH14_DZ_US,                    "rc.ch14_dz_us",                    "RC14_DZ",            1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 14: dead band around trim (around the low end on the throttle channel)";
    RC_CH14_OPTION,                   "rc.ch14_option",                   "RC14_OPTION",        1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 14: auxiliary switch function (ArduCopter's RC14_OPTION numbers)", NO_EFFECT;
    RC_CH15_MIN_US,                   "rc.ch15_min_us",                   "RC15_MIN",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 15: PWM at the low end (calibration)";
    RC_CH15_TRIM_US,                  "rc.ch15_trim_us",                  "RC15_TRIM",          1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 15: PWM at the centre (calibration)";
    RC_CH15_MAX_US,                   "rc.ch15_max_us",                   "RC15_MAX",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 15: PWM at the high end (calibration)";
    RC_CH15_REVERSED,                 "rc.ch15_reversed",                 "RC15_REVERSED",      1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 15 reversed (1)";
    RC_CH15_DZ_US,                    "rc.ch15_dz_us",                    "RC15_DZ",            1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 15: dead band around trim (around the low end on the throttle channel)";
    RC_CH15_OPTION,                   "rc.ch15_option",                   "RC15_OPTION",        1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 15: auxiliary switch function (ArduCopter's RC15_OPTION numbers)", NO_EFFECT;
    RC_CH16_MIN_US,                   "rc.ch16_min_us",                   "RC16_MIN",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 16: PWM at the low end (calibration)";
    RC_CH16_TRIM_US,                  "rc.ch16_trim_us",                  "RC16_TRIM",          1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 16: PWM at the centre (calibration)";
    RC_CH16_MAX_US,                   "rc.ch16_max_us",                   "RC16_MAX",           1.0, "us",          800.0, ZERO_OK,          2200.0, "RC channel 16: PWM at the high end (calibration)";
    RC_CH16_REVERSED,                 "rc.ch16_reversed",                 "RC16_REVERSED",      1.0, "",              0.0, ZERO_OK,             1.0, "RC channel 16 reversed (1)";
    RC_CH16_DZ_US,                    "rc.ch16_dz_us",                    "RC16_DZ",            1.0, "us",            0.0, ZERO_OK,           200.0, "RC channel 16: dead band around trim (around the low end on the throttle channel)";
    RC_CH16_OPTION,                   "rc.ch16_option",                   "RC16_OPTION",        1.0, "",              0.0, ZERO_OK,           307.0, "RC channel 16: auxiliary switch function (ArduCopter's RC16_OPTION numbers)", NO_EFFECT;
    FLIGHT_MODES_CHANNEL,             "flight_modes.channel",             "FLTMODE_CH",         1.0, "",              0.0, ZERO_OK,            16.0, "RC channel of the flight-mode switch (0: none); a position held 200 ms selects FLTMODE1-6";
    FLIGHT_MODES_MODE1,               "flight_modes.mode1",               "FLTMODE1",           1.0, "",              0.0, ZERO_OK,            29.0, "flight mode (ArduCopter's number) with the switch at PWM 1230 or below";
    FLIGHT_MODES_MODE2,               "flight_modes.mode2",               "FLTMODE2",           1.0, "",              0.0, ZERO_OK,            29.0, "flight mode (ArduCopter's number) with the switch at PWM 1231-1360";
    FLIGHT_MODES_MODE3,               "flight_modes.mode3",               "FLTMODE3",           1.0, "",              0.0, ZERO_OK,            29.0, "flight mode (ArduCopter's number) with the switch at PWM 1361-1490";
    FLIGHT_MODES_MODE4,               "flight_modes.mode4",               "FLTMODE4",           1.0, "",              0.0, ZERO_OK,            29.0, "flight mode (ArduCopter's number) with the switch at PWM 1491-1620";
    FLIGHT_MODES_MODE5,               "flight_modes.mode5",               "FLTMODE5",           1.0, "",              0.0, ZERO_OK,            29.0, "flight mode (ArduCopter's number) with the switch at PWM 1621-1749";
    FLIGHT_MODES_MODE6,               "flight_modes.mode6",               "FLTMODE6",           1.0, "",              0.0, ZERO_OK,            29.0, "flight mode (ArduCopter's number) with the switch at PWM 1750 or above";
    SERVO_OUT1_FUNCTION,              "servo.out1_function",              "SERVO1_FUNCTION",    1.0, "",             33.0, ZERO_OK,            33.0, "output 1: motor 1, front right (QUAD/X; the motors are wired to outputs 1-4, other functions are refused)";
    SERVO_OUT2_FUNCTION,              "servo.out2_function",              "SERVO2_FUNCTION",    1.0, "",             34.0, ZERO_OK,            34.0, "output 2: motor 2, rear left (QUAD/X; the motors are wired to outputs 1-4, other functions are refused)";
    SERVO_OUT3_FUNCTION,              "servo.out3_function",              "SERVO3_FUNCTION",    1.0, "",             35.0, ZERO_OK,            35.0, "output 3: motor 3, front left (QUAD/X; the motors are wired to outputs 1-4, other functions are refused)";
    SERVO_OUT4_FUNCTION,              "servo.out4_function",              "SERVO4_FUNCTION",    1.0, "",             36.0, ZERO_OK,            36.0, "output 4: motor 4, rear right (QUAD/X; the motors are wired to outputs 1-4, other functions are refused)";
    SERVO_OUT5_FUNCTION,              "servo.out5_function",              "SERVO5_FUNCTION",    1.0, "",             -1.0, ZERO_OK,           188.0, "output 5's function: 0 none, 1 and 51-66 RC passthrough (DO_SET_SERVO drives these; the launcher's trigger is LNCH_SERVO_CH), any other refuses DO_SET_SERVO as in use";
    SERVO_OUT6_FUNCTION,              "servo.out6_function",              "SERVO6_FUNCTION",    1.0, "",             -1.0, ZERO_OK,           188.0, "output 6's function: 0 none, 1 and 51-66 RC passthrough (DO_SET_SERVO drives these; the launcher's trigger is LNCH_SERVO_CH), any other refuses DO_SET_SERVO as in use";
    SERVO_OUT7_FUNCTION,              "servo.out7_function",              "SERVO7_FUNCTION",    1.0, "",             -1.0, ZERO_OK,           188.0, "output 7's function: 0 none, 1 and 51-66 RC passthrough (DO_SET_SERVO drives these; the launcher's trigger is LNCH_SERVO_CH), any other refuses DO_SET_SERVO as in use";
    SERVO_OUT8_FUNCTION,              "servo.out8_function",              "SERVO8_FUNCTION",    1.0, "",             -1.0, ZERO_OK,           188.0, "output 8's function: 0 none, 1 and 51-66 RC passthrough (DO_SET_SERVO drives these; the launcher's trigger is LNCH_SERVO_CH), any other refuses DO_SET_SERVO as in use";
    SERVO_OUT9_FUNCTION,              "servo.out9_function",              "SERVO9_FUNCTION",    1.0, "",             -1.0, ZERO_OK,           188.0, "output 9's function: 0 none, 1 and 51-66 RC passthrough (DO_SET_SERVO drives these; the launcher's trigger is LNCH_SERVO_CH), any other refuses DO_SET_SERVO as in use";
    SERVO_OUT10_FUNCTION,             "servo.out10_function",             "SERVO10_FUNCTION",   1.0, "",             -1.0, ZERO_OK,           188.0, "output 10's function: 0 none, 1 and 51-66 RC passthrough (DO_SET_SERVO drives these; the launcher's trigger is LNCH_SERVO_CH), any other refuses DO_SET_SERVO as in use";
    SERVO_OUT11_FUNCTION,             "servo.out11_function",             "SERVO11_FUNCTION",   1.0, "",             -1.0, ZERO_OK,           188.0, "output 11's function: 0 none, 1 and 51-66 RC passthrough (DO_SET_SERVO drives these; the launcher's trigger is LNCH_SERVO_CH), any other refuses DO_SET_SERVO as in use";
    SERVO_OUT12_FUNCTION,             "servo.out12_function",             "SERVO12_FUNCTION",   1.0, "",             -1.0, ZERO_OK,           188.0, "output 12's function: 0 none, 1 and 51-66 RC passthrough (DO_SET_SERVO drives these; the launcher's trigger is LNCH_SERVO_CH), any other refuses DO_SET_SERVO as in use";
    SERVO_OUT13_FUNCTION,             "servo.out13_function",             "SERVO13_FUNCTION",   1.0, "",             -1.0, ZERO_OK,           188.0, "output 13's function: 0 none, 1 and 51-66 RC passthrough (DO_SET_SERVO drives these; the launcher's trigger is LNCH_SERVO_CH), any other refuses DO_SET_SERVO as in use";
    SERVO_OUT14_FUNCTION,             "servo.out14_function",             "SERVO14_FUNCTION",   1.0, "",             -1.0, ZERO_OK,           188.0, "output 14's function: 0 none, 1 and 51-66 RC passthrough (DO_SET_SERVO drives these; the launcher's trigger is LNCH_SERVO_CH), any other refuses DO_SET_SERVO as in use";
    SERVO_OUT15_FUNCTION,             "servo.out15_function",             "SERVO15_FUNCTION",   1.0, "",             -1.0, ZERO_OK,           188.0, "output 15's function: 0 none, 1 and 51-66 RC passthrough (DO_SET_SERVO drives these; the launcher's trigger is LNCH_SERVO_CH), any other refuses DO_SET_SERVO as in use";
    SERVO_OUT16_FUNCTION,             "servo.out16_function",             "SERVO16_FUNCTION",   1.0, "",             -1.0, ZERO_OK,           188.0, "output 16's function: 0 none, 1 and 51-66 RC passthrough (DO_SET_SERVO drives these; the launcher's trigger is LNCH_SERVO_CH), any other refuses DO_SET_SERVO as in use";
    COMPASS_DEV_ID,                   "compass.dev_id",                   "COMPASS_DEV_ID",     1.0, "",           97539.0, ZERO_OK,         97539.0, "device id of compass 1, the simulated compass (read-only)";
    COMPASS_DEV_ID2,                  "compass.dev_id2",                  "COMPASS_DEV_ID2",    1.0, "",              0.0, ZERO_OK,             0.0, "device id of compass 2: none is simulated (read-only)";
    COMPASS_DEV_ID3,                  "compass.dev_id3",                  "COMPASS_DEV_ID3",    1.0, "",              0.0, ZERO_OK,             0.0, "device id of compass 3: none is simulated (read-only)";
    COMPASS_USE,                      "compass.use",                      "COMPASS_USE",        1.0, "",              0.0, ZERO_OK,             1.0, "use compass 1 for heading (the estimator uses the simulated compass)", NO_EFFECT;
    COMPASS_USE2,                     "compass.use2",                     "COMPASS_USE2",       1.0, "",              0.0, ZERO_OK,             1.0, "use compass 2 for heading (the estimator uses the simulated compass)", NO_EFFECT;
    COMPASS_USE3,                     "compass.use3",                     "COMPASS_USE3",       1.0, "",              0.0, ZERO_OK,             1.0, "use compass 3 for heading (the estimator uses the simulated compass)", NO_EFFECT;
    COMPASS_OFS_X_MGAUSS,             "compass.ofs_x_mgauss",             "COMPASS_OFS_X",      1.0, "mGauss",     -400.0, ZERO_OK,           400.0, "compass 1 offset, x (its calibration; the simulated compass has no offset to correct)", NO_EFFECT;
    COMPASS_OFS_Y_MGAUSS,             "compass.ofs_y_mgauss",             "COMPASS_OFS_Y",      1.0, "mGauss",     -400.0, ZERO_OK,           400.0, "compass 1 offset, y (its calibration; the simulated compass has no offset to correct)", NO_EFFECT;
    COMPASS_OFS_Z_MGAUSS,             "compass.ofs_z_mgauss",             "COMPASS_OFS_Z",      1.0, "mGauss",     -400.0, ZERO_OK,           400.0, "compass 1 offset, z (its calibration; the simulated compass has no offset to correct)", NO_EFFECT;
    COMPASS_OFS2_X_MGAUSS,            "compass.ofs2_x_mgauss",            "COMPASS_OFS2_X",     1.0, "mGauss",     -400.0, ZERO_OK,           400.0, "compass 2 offset, x (its calibration; the simulated compass has no offset to correct)", NO_EFFECT;
    COMPASS_OFS2_Y_MGAUSS,            "compass.ofs2_y_mgauss",            "COMPASS_OFS2_Y",     1.0, "mGauss",     -400.0, ZERO_OK,           400.0, "compass 2 offset, y (its calibration; the simulated compass has no offset to correct)", NO_EFFECT;
    COMPASS_OFS2_Z_MGAUSS,            "compass.ofs2_z_mgauss",            "COMPASS_OFS2_Z",     1.0, "mGauss",     -400.0, ZERO_OK,           400.0, "compass 2 offset, z (its calibration; the simulated compass has no offset to correct)", NO_EFFECT;
    COMPASS_OFS3_X_MGAUSS,            "compass.ofs3_x_mgauss",            "COMPASS_OFS3_X",     1.0, "mGauss",     -400.0, ZERO_OK,           400.0, "compass 3 offset, x (its calibration; the simulated compass has no offset to correct)", NO_EFFECT;
    COMPASS_OFS3_Y_MGAUSS,            "compass.ofs3_y_mgauss",            "COMPASS_OFS3_Y",     1.0, "mGauss",     -400.0, ZERO_OK,           400.0, "compass 3 offset, y (its calibration; the simulated compass has no offset to correct)", NO_EFFECT;
    COMPASS_OFS3_Z_MGAUSS,            "compass.ofs3_z_mgauss",            "COMPASS_OFS3_Z",     1.0, "mGauss",     -400.0, ZERO_OK,           400.0, "compass 3 offset, z (its calibration; the simulated compass has no offset to correct)", NO_EFFECT;
    COMPASS_DEC_RAD,                  "compass.dec_rad",                  "COMPASS_DEC",        1.0, "rad",        -3.142, ZERO_OK,           3.142, "magnetic declination (the simulated field has none)", NO_EFFECT;
    COMPASS_AUTODEC,                  "compass.autodec",                  "COMPASS_AUTODEC",    1.0, "",              0.0, ZERO_OK,             1.0, "declination from the position (1)", NO_EFFECT;
    COMPASS_CAL_FIT,                  "compass.cal_fit",                  "COMPASS_CAL_FIT",    1.0, "",              4.0, ZERO_OK,           100.0, "onboard calibration fitness (4-32; QGroundControl sets 100 while it calibrates)", NO_EFFECT;
    INS_ACCOFFS_X_MPS2,               "ins.accoffs_x_mps2",               "INS_ACCOFFS_X",      1.0, "m/s²",         -3.5, ZERO_OK,             3.5, "accelerometer 1 offset, x (its calibration; SIM_ACC1_BIAS is the simulated error)", NO_EFFECT;
    INS_ACCOFFS_Y_MPS2,               "ins.accoffs_y_mps2",               "INS_ACCOFFS_Y",      1.0, "m/s²",         -3.5, ZERO_OK,             3.5, "accelerometer 1 offset, y (its calibration; SIM_ACC1_BIAS is the simulated error)", NO_EFFECT;
    INS_ACCOFFS_Z_MPS2,               "ins.accoffs_z_mps2",               "INS_ACCOFFS_Z",      1.0, "m/s²",         -3.5, ZERO_OK,             3.5, "accelerometer 1 offset, z (its calibration; SIM_ACC1_BIAS is the simulated error)", NO_EFFECT;
    INS_AHRS_ORIENTATION,             "ins.ahrs_orientation",             "AHRS_ORIENTATION",   1.0, "",              0.0, ZERO_OK,             0.0, "board orientation: 0 none (the simulated board is mounted level and forward; other rotations are refused)";
    BATTERY_MONITOR,                  "battery.monitor",                  "BATT_MONITOR",       1.0, "",              0.0, ZERO_OK,             4.0, "battery monitor: 0 none (SYS_STATUS without battery, no BATTERY_STATUS, no battery failsafe), 4 analog voltage and current (others are refused)";
    FAILSAFE_THR_ENABLE,              "failsafe.thr_enable",              "FS_THR_ENABLE",      1.0, "",              0.0, ZERO_OK,             7.0, "radio (throttle) failsafe action (here sticks lost for RC_OVERRIDE_TIME hold position in LOITER)", NO_EFFECT;
    FAILSAFE_THR_VALUE_US,            "failsafe.thr_value_us",            "FS_THR_VALUE",       1.0, "us",          910.0, ZERO_OK,          1100.0, "throttle PWM below which the radio counts as lost", NO_EFFECT;
    VEHICLE_RTL_LOITER_TIME_MS,       "vehicle.rtl_loiter_time_ms",       "RTL_LOIT_TIME",      1.0, "ms",            0.0, ZERO_OK,         60000.0, "time RTL hovers over home before descending (this vehicle's RTL descends on arrival)", NO_EFFECT;
    VEHICLE_RTL_ALT_FINAL_M,          "vehicle.rtl_alt_final_m",          "RTL_ALT_FINAL",    100.0, "m",             0.0, ZERO_OK,            10.0, "height RTL ends at (0: it lands, as this vehicle's RTL always does)", NO_EFFECT;
    TUNING_RATE_ROLL_P,               "tuning.rate_roll_p",               "ATC_RAT_RLL_P",      1.0, "",             0.01, ZERO_OK,             0.5, "ArduCopter's roll rate P (this vehicle's controller uses FD_RATE_RP_P)", NO_EFFECT;
    TUNING_RATE_ROLL_I,               "tuning.rate_roll_i",               "ATC_RAT_RLL_I",      1.0, "",             0.01, ZERO_OK,             2.0, "ArduCopter's roll rate I (this vehicle's controller uses FD_RATE_RP_I)", NO_EFFECT;
    TUNING_RATE_ROLL_D,               "tuning.rate_roll_d",               "ATC_RAT_RLL_D",      1.0, "",              0.0, ZERO_OK,            0.05, "ArduCopter's roll rate D (this vehicle's controller has no such term)", NO_EFFECT;
    TUNING_RATE_PITCH_P,              "tuning.rate_pitch_p",              "ATC_RAT_PIT_P",      1.0, "",             0.01, ZERO_OK,             0.5, "ArduCopter's pitch rate P (this vehicle's controller uses FD_RATE_RP_P)", NO_EFFECT;
    TUNING_RATE_PITCH_I,              "tuning.rate_pitch_i",              "ATC_RAT_PIT_I",      1.0, "",             0.01, ZERO_OK,             2.0, "ArduCopter's pitch rate I (this vehicle's controller uses FD_RATE_RP_I)", NO_EFFECT;
    TUNING_RATE_PITCH_D,              "tuning.rate_pitch_d",              "ATC_RAT_PIT_D",      1.0, "",              0.0, ZERO_OK,            0.05, "ArduCopter's pitch rate D (this vehicle's controller has no such term)", NO_EFFECT;
    TUNING_RATE_YAW_P,                "tuning.rate_yaw_p",                "ATC_RAT_YAW_P",      1.0, "",              0.1, ZERO_OK,             2.5, "ArduCopter's yaw rate P (this vehicle's controller uses FD_RATE_Y_P)", NO_EFFECT;
    TUNING_RATE_YAW_I,                "tuning.rate_yaw_i",                "ATC_RAT_YAW_I",      1.0, "",             0.01, ZERO_OK,             1.0, "ArduCopter's yaw rate I (this vehicle's controller uses FD_RATE_Y_I)", NO_EFFECT;
    TUNING_ANGLE_ROLL_P,              "tuning.angle_roll_p",              "ATC_ANG_RLL_P",      1.0, "",              3.0, ZERO_OK,            12.0, "ArduCopter's roll angle P (this vehicle's controller uses FD_ATT_RP_P)", NO_EFFECT;
    TUNING_ANGLE_PITCH_P,             "tuning.angle_pitch_p",             "ATC_ANG_PIT_P",      1.0, "",              3.0, ZERO_OK,            12.0, "ArduCopter's pitch angle P (this vehicle's controller uses FD_ATT_RP_P)", NO_EFFECT;
    TUNING_ACCEL_Z_P,                 "tuning.accel_z_p",                 "PSC_ACCZ_P",         1.0, "",              0.2, ZERO_OK,             1.5, "ArduCopter's vertical acceleration P (this vehicle's controller has no such term)", NO_EFFECT;
    TUNING_ACCEL_Z_I,                 "tuning.accel_z_i",                 "PSC_ACCZ_I",         1.0, "",              0.0, ZERO_OK,             3.0, "ArduCopter's vertical acceleration I (this vehicle's controller has no such term)", NO_EFFECT;
    TUNING_SPIN_ARM,                  "tuning.spin_arm",                  "MOT_SPIN_ARM",       1.0, "",              0.0, ZERO_OK,             0.2, "ArduCopter's throttle armed on the ground (this vehicle's controller uses FD_WSPIN)", NO_EFFECT;
    TUNING_SPIN_MIN,                  "tuning.spin_min",                  "MOT_SPIN_MIN",       1.0, "",              0.0, ZERO_OK,             0.3, "ArduCopter's lowest throttle in flight (this vehicle's controller uses FD_WMIN)", NO_EFFECT;
    TUNING_AUTOTUNE_AXES,             "tuning.autotune_axes",             "AUTOTUNE_AXES",      1.0, "",              0.0, ZERO_OK,            15.0, "ArduCopter's axes AUTOTUNE tunes (bits: roll, pitch, yaw, yaw D)", NO_EFFECT;
    TUNING_TUNE,                      "tuning.tune",                      "TUNE",               1.0, "",              0.0, ZERO_OK,           100.0, "ArduCopter's what the tuning knob (channel 6) tunes (0: nothing)", NO_EFFECT;
    TUNING_TUNE_MIN,                  "tuning.tune_min",                  "TUNE_MIN",           1.0, "",              0.0, ZERO_OK,         32767.0, "ArduCopter's the tuning knob's lowest value", NO_EFFECT;
    TUNING_TUNE_MAX,                  "tuning.tune_max",                  "TUNE_MAX",           1.0, "",              0.0, ZERO_OK,         32767.0, "ArduCopter's the tuning knob's highest value", NO_EFFECT;
    CAMERA_HFOV_DEG,                  "camera.hfov_deg",                  "FD_CAM_HFOV",        1.0, "deg",         0.0, POSITIVE,       179.9, "aiming camera's horizontal field of view (below 180)";
    CAMERA_WIDTH_PX,                  "camera.width_px",                  "FD_CAM_WIDTH",       1.0, "px",          0.0, POSITIVE,      4096.0, "aiming camera's image width, even (H.264 4:2:0)";
    CAMERA_HEIGHT_PX,                 "camera.height_px",                 "FD_CAM_HEIGHT",      1.0, "px",          0.0, POSITIVE,      4096.0, "aiming camera's image height, even (H.264 4:2:0)";
    CAMERA_FPS,                       "camera.fps",                       "FD_CAM_FPS",         1.0, "Hz",          0.0, POSITIVE,      1000.0, "aiming camera's frames per second (wall clock live)";
    CAMERA_X_M,                       "camera.x_m",                       "FD_CAM_X",           1.0, "m",          -5.0, ZERO_OK,          5.0, "camera's optical centre ahead of the centre of gravity (paper body frame, like rocket.x_m)";
    CAMERA_Y_M,                       "camera.y_m",                       "FD_CAM_Y",           1.0, "m",          -5.0, ZERO_OK,          5.0, "camera's optical centre left of the centre of gravity (paper body frame)";
    CAMERA_Z_M,                       "camera.z_m",                       "FD_CAM_Z",           1.0, "m",          -5.0, ZERO_OK,          5.0, "camera's optical centre above the centre of gravity (paper body frame; negative = below)";
    CAMERA_TILT_DEG,                  "camera.tilt_deg",                  "FD_CAM_TILT",        1.0, "deg",       -90.0, ZERO_OK,         90.0, "camera pitched up from the launcher tube's axis (0: boresighted)";
    CAMERA_HUD,                       "camera.hud",                       "FD_CAM_HUD",         1.0, "",            0.0, ZERO_OK,          1.0, "head-up display over the picture: 1 on, 0 off";
    CAMERA_VIEW,                      "camera.view",                      "FD_CAM_VIEW",        1.0, "",            0.0, ZERO_OK,          1.0, "picture: 0 visible, 1 thermal (white-hot)";
    CAMERA_BITRATE_KBPS,              "camera.bitrate_kbps",              "FD_CAM_BITRATE",     1.0, "kbit/s",    100.0, ZERO_OK,      50000.0, "live video's H.264 bitrate (each stream; --video, --thermal)";
}

/// A number as a person would write it back (`inf`, `NaN` and `-3.5` alike).
pub fn format_number(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else {
        format!("{x}")
    }
}

/// Index of the parameter named `name` on MAVLink.
pub fn index_of_mav_name(name: &str) -> Option<usize> {
    PARAMS.iter().position(|p| p.mav_name == name)
}

/// Parameters ArduPilot 4.6 renamed: (old key, new key, whether the value is inverted: 1 − x).
/// Both names exist, so scripts written for either work; setting one sets the other.
pub const LINKED: &[(Key, Key, bool)] = &[
    (Key::SENSORS_GPS_DISABLE, Key::SENSORS_GPS1_ENABLE, true),
    (Key::SENSORS_GPS_LAG_MS, Key::SENSORS_GPS1_LAG_MS, false),
    (Key::SENSORS_GPS_NOISE_M, Key::SENSORS_GPS1_NOISE_M, false),
    (Key::SENSORS_GPS_NUMSATS, Key::SENSORS_GPS1_NUMSATS, false),
    (
        Key::SENSORS_GPS_GLITCH_X_DEG,
        Key::SENSORS_GPS1_GLITCH_X_DEG,
        false,
    ),
    (
        Key::SENSORS_GPS_GLITCH_Y_DEG,
        Key::SENSORS_GPS1_GLITCH_Y_DEG,
        false,
    ),
    (
        Key::SENSORS_GPS_GLITCH_Z_M,
        Key::SENSORS_GPS1_GLITCH_Z_M,
        false,
    ),
];

/// The other name of a renamed parameter, and the value it takes when this one is `value`.
pub fn linked(index: usize, value: f64) -> Option<(usize, f64)> {
    let key = PARAMS.get(index)?.key;
    LINKED.iter().find_map(|&(old, new, inverted)| {
        let other = if key == old {
            new
        } else if key == new {
            old
        } else {
            return None;
        };
        let v = if inverted { 1.0 - value } else { value };
        Some((other.index(), v))
    })
}

/// A parameter named either way: its MAVLink name (value in MAVLink units) or its file key
/// (value in file units). Returns the index and the factor that turns such a value into file
/// units.
pub fn resolve(name: &str) -> Option<(usize, f64)> {
    if let Some(i) = index_of(name) {
        return Some((i, 1.0));
    }
    let i = index_of_mav_name(name)?;
    Some((i, 1.0 / PARAMS[i].mav_scale))
}

/// Index of `key` in [`PARAMS`].
pub fn index_of(key: &str) -> Option<usize> {
    Key::named(key).map(Key::index)
}

impl ParamDef {
    /// Whether `value` is in range, and if not, what the range is.
    pub fn check(&self, value: f64) -> Result<(), String> {
        let low_ok = if self.min_exclusive {
            value > self.min
        } else {
            value >= self.min
        };
        if value.is_finite() && low_ok && value <= self.max {
            return Ok(());
        }
        if !value.is_finite() {
            return Err("must be a finite number".into());
        }
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        if self.min == self.max {
            // A value that states what this vehicle is: the reason is what it is.
            return Err(format!("must be {}{unit} ({})", self.min, self.doc));
        }
        Err(format!("must be in {}{unit} ({})", self.range(), self.doc))
    }

    /// The meaning as `params` lists it: the doc, and for a parameter that is there only so
    /// that a ground station's pages open, that it changes nothing.
    pub fn meaning(&self) -> String {
        match self.effect {
            Effect::Acts => self.doc.to_string(),
            Effect::NoEffect => format!("{}; accepted, no effect in simulation", self.doc),
        }
    }

    /// The valid range as an interval, in file units: `(0, 1000]`, `[0, 1]`.
    pub fn range(&self) -> String {
        let open = if self.min_exclusive { "(" } else { "[" };
        format!("{open}{}, {}]", self.min, self.max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_unique_and_sectioned() {
        for (i, p) in PARAMS.iter().enumerate() {
            assert_eq!(index_of(p.key.name()), Some(i), "duplicate key {}", p.key);
            assert_eq!(p.key.index(), i);
            assert_eq!(Key::from_index(i), Some(p.key));
            assert_eq!(
                index_of_mav_name(p.mav_name),
                Some(i),
                "duplicate name {}",
                p.mav_name
            );
            assert!(
                p.mav_name.len() <= 16 && !p.mav_name.is_empty(),
                "{}",
                p.mav_name
            );
            assert_eq!(
                p.key.name().split('.').count(),
                2,
                "{} must be section.name",
                p.key
            );
            assert!(p.min <= p.max);
        }
    }

    #[test]
    fn each_constant_spells_its_key() {
        assert_eq!(CONSTANT_NAMES.len(), PARAMS.len());
        for (name, p) in CONSTANT_NAMES.iter().zip(PARAMS) {
            assert_eq!(*name, p.key.name().to_uppercase().replace('.', "_"));
        }
        assert_eq!(Key::AIRFRAME_MASS_KG.name(), "airframe.mass_kg");
        assert_eq!(Key::named("fence.margin_m"), Some(Key::FENCE_MARGIN_M));
        assert_eq!(Key::named("fence.margin"), None);
        assert_eq!(format!("[{:<12}]", Key::SIM_SPEEDUP), "[sim.speedup ]");
    }

    #[test]
    fn renamed_parameters_find_each_other() {
        let (old, new) = (Key::SENSORS_GPS_DISABLE, Key::SENSORS_GPS1_ENABLE);
        assert_eq!(linked(old.index(), 1.0), Some((new.index(), 0.0)));
        assert_eq!(linked(new.index(), 0.25), Some((old.index(), 0.75)));
        let lag = Key::SENSORS_GPS_LAG_MS.index();
        assert_eq!(
            linked(lag, 120.0),
            Some((Key::SENSORS_GPS1_LAG_MS.index(), 120.0))
        );
        assert_eq!(linked(Key::AIRFRAME_MASS_KG.index(), 1.0), None);
    }
}
