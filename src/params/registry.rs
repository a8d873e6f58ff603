//! Every parameter the vehicle has: its key in the TOML files, unit, valid range and meaning.
//! The files in `params/` must set each of these; nothing else is accepted.

/// One parameter's definition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamDef {
    /// `section.name` as written in the TOML files.
    pub key: &'static str,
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
}

#[allow(clippy::too_many_arguments)]
const fn def(
    key: &'static str,
    mav_name: &'static str,
    mav_scale: f64,
    unit: &'static str,
    min: f64,
    min_exclusive: bool,
    max: f64,
    doc: &'static str,
) -> ParamDef {
    ParamDef {
        key,
        mav_name,
        mav_scale,
        unit,
        min,
        min_exclusive,
        max,
        doc,
    }
}

const POSITIVE: bool = true;
const ZERO_OK: bool = false;

/// The registry, in file order.
pub const PARAMS: &[ParamDef] = &[
    // Table 1 of the paper.
    def(
        "airframe.mass_kg",
        "FD_MASS",
        1.0,
        "kg",
        0.0,
        POSITIVE,
        1000.0,
        "take-off mass with one rocket loaded",
    ),
    def(
        "airframe.motor_to_motor_mm",
        "FD_FRAME_MM",
        1.0,
        "mm",
        0.0,
        POSITIVE,
        10_000.0,
        "X-frame diagonal; arm = half of it",
    ),
    def(
        "airframe.ixx_kgm2",
        "FD_IXX",
        1.0,
        "kg·m²",
        0.0,
        POSITIVE,
        1000.0,
        "roll inertia (eq 16)",
    ),
    def(
        "airframe.iyy_kgm2",
        "FD_IYY",
        1.0,
        "kg·m²",
        0.0,
        POSITIVE,
        1000.0,
        "pitch inertia (eq 16)",
    ),
    def(
        "airframe.izz_kgm2",
        "FD_IZZ",
        1.0,
        "kg·m²",
        0.0,
        POSITIVE,
        1000.0,
        "yaw inertia (eq 16)",
    ),
    def(
        "airframe.kv_rpm_per_volt",
        "FD_MOT_KV",
        1.0,
        "rpm/V",
        0.0,
        ZERO_OK,
        100_000.0,
        "motor KV (informational: the model has no battery voltage)",
    ),
    def(
        "airframe.ct_ns2",
        "FD_CT",
        1.0,
        "N·s²",
        0.0,
        POSITIVE,
        1.0,
        "thrust coefficient, F = c_t ω² (eq 2)",
    ),
    def(
        "airframe.cq_nms2",
        "FD_CQ",
        1.0,
        "N·m·s²",
        0.0,
        POSITIVE,
        1.0,
        "rotor reaction torque coefficient, c_q ω² (eq 7)",
    ),
    // Not in the paper.
    def(
        "airframe.rotor_inertia_kgm2",
        "FD_JR",
        1.0,
        "kg·m²",
        0.0,
        ZERO_OK,
        1.0,
        "rotor + bell inertia J_r (erratum 7)",
    ),
    def(
        "airframe.omega_max_radps",
        "FD_WMAX",
        1.0,
        "rad/s",
        0.0,
        POSITIVE,
        100_000.0,
        "highest rotor speed",
    ),
    def(
        "airframe.motor_time_constant_s",
        "FD_MOT_TAU",
        1.0,
        "s",
        0.0,
        POSITIVE,
        10.0,
        "first-order motor lag",
    ),
    def(
        "airframe.drag_coefficient_ns2pm2",
        "SIM_DRAG",
        1.0,
        "N·s²/m²",
        0.0,
        ZERO_OK,
        100.0,
        "quadratic body drag k in F = −k|v|v (0 = off)",
    ),
    def(
        "environment.gravity_mps2",
        "SIM_GRAVITY",
        1.0,
        "m/s²",
        0.0,
        POSITIVE,
        100.0,
        "gravitational acceleration",
    ),
    def(
        "environment.wind_north_mps",
        "SIM_WIND_N",
        1.0,
        "m/s",
        -100.0,
        ZERO_OK,
        100.0,
        "wind velocity, north component",
    ),
    def(
        "environment.wind_east_mps",
        "SIM_WIND_E",
        1.0,
        "m/s",
        -100.0,
        ZERO_OK,
        100.0,
        "wind velocity, east component",
    ),
    def(
        "environment.wind_down_mps",
        "SIM_WIND_D",
        1.0,
        "m/s",
        -100.0,
        ZERO_OK,
        100.0,
        "wind velocity, down component",
    ),
    def(
        "sim.physics_rate_hz",
        "SIM_RATE_HZ",
        1.0,
        "Hz",
        50.0,
        ZERO_OK,
        100_000.0,
        "RK4 steps per simulated second; must divide 1 000 000",
    ),
    def(
        "sim.speedup",
        "SIM_SPEEDUP",
        1.0,
        "",
        0.0,
        ZERO_OK,
        100_000.0,
        "simulated seconds per wall second when running the vehicle (0: as fast as possible)",
    ),
    def(
        "control.outer_rate_hz",
        "FD_OUTER_HZ",
        1.0,
        "Hz",
        1.0,
        ZERO_OK,
        100_000.0,
        "rate of the position, velocity and heading loops (the attitude and rate loops run every physics step)",
    ),
    def(
        "control.pos_xy_p",
        "PSC_POSXY_P",
        1.0,
        "1/s",
        0.0,
        POSITIVE,
        100.0,
        "horizontal position P",
    ),
    def(
        "control.pos_z_p",
        "PSC_POSZ_P",
        1.0,
        "1/s",
        0.0,
        POSITIVE,
        100.0,
        "vertical position P",
    ),
    def(
        "control.vel_xy_p",
        "PSC_VELXY_P",
        1.0,
        "1/s",
        0.0,
        POSITIVE,
        100.0,
        "horizontal velocity P",
    ),
    def(
        "control.vel_xy_i",
        "PSC_VELXY_I",
        1.0,
        "1/s²",
        0.0,
        ZERO_OK,
        100.0,
        "horizontal velocity I",
    ),
    def(
        "control.vel_z_p",
        "PSC_VELZ_P",
        1.0,
        "1/s",
        0.0,
        POSITIVE,
        100.0,
        "vertical velocity P",
    ),
    def(
        "control.vel_z_i",
        "PSC_VELZ_I",
        1.0,
        "1/s²",
        0.0,
        ZERO_OK,
        100.0,
        "vertical velocity I",
    ),
    def(
        "control.att_rp_p",
        "FD_ATT_RP_P",
        1.0,
        "1/s",
        0.0,
        POSITIVE,
        100.0,
        "roll/pitch attitude P",
    ),
    def(
        "control.att_yaw_p",
        "ATC_ANG_YAW_P",
        1.0,
        "1/s",
        0.0,
        POSITIVE,
        100.0,
        "heading P",
    ),
    def(
        "control.rate_rp_p",
        "FD_RATE_RP_P",
        1.0,
        "1/s",
        0.0,
        POSITIVE,
        1000.0,
        "roll/pitch rate P (angular acceleration per rate error)",
    ),
    def(
        "control.rate_rp_i",
        "FD_RATE_RP_I",
        1.0,
        "1/s²",
        0.0,
        ZERO_OK,
        1000.0,
        "roll/pitch rate I",
    ),
    def(
        "control.rate_yaw_p",
        "FD_RATE_Y_P",
        1.0,
        "1/s",
        0.0,
        POSITIVE,
        1000.0,
        "yaw rate P",
    ),
    def(
        "control.rate_yaw_i",
        "FD_RATE_Y_I",
        1.0,
        "1/s²",
        0.0,
        ZERO_OK,
        1000.0,
        "yaw rate I",
    ),
    def(
        "limits.speed_xy_mps",
        "WPNAV_SPEED",
        100.0,
        "m/s",
        0.0,
        POSITIVE,
        50.0,
        "horizontal speed limit (WPNAV_SPEED)",
    ),
    def(
        "limits.speed_up_mps",
        "WPNAV_SPEED_UP",
        100.0,
        "m/s",
        0.0,
        POSITIVE,
        20.0,
        "climb rate limit (WPNAV_SPEED_UP)",
    ),
    def(
        "limits.speed_down_mps",
        "WPNAV_SPEED_DN",
        100.0,
        "m/s",
        0.0,
        POSITIVE,
        20.0,
        "descent rate limit (WPNAV_SPEED_DN)",
    ),
    def(
        "limits.accel_xy_mps2",
        "WPNAV_ACCEL",
        100.0,
        "m/s²",
        0.0,
        POSITIVE,
        20.0,
        "horizontal acceleration limit (WPNAV_ACCEL)",
    ),
    def(
        "limits.accel_z_mps2",
        "WPNAV_ACCEL_Z",
        100.0,
        "m/s²",
        0.0,
        POSITIVE,
        20.0,
        "vertical acceleration limit (WPNAV_ACCEL_Z)",
    ),
    def(
        "limits.tilt_max_deg",
        "ANGLE_MAX",
        100.0,
        "deg",
        0.0,
        POSITIVE,
        80.0,
        "largest lean angle (ANGLE_MAX)",
    ),
    def(
        "limits.yaw_rate_max_degps",
        "ATC_RATE_Y_MAX",
        1.0,
        "deg/s",
        0.0,
        POSITIVE,
        720.0,
        "largest heading rate",
    ),
    def(
        "limits.yaw_accel_share",
        "FD_YAW_ACC_SHR",
        1.0,
        "",
        0.0,
        POSITIVE,
        1.0,
        "share of the hover yaw authority heading changes plan with",
    ),
    def(
        "limits.omega_min_radps",
        "FD_WMIN",
        1.0,
        "rad/s",
        0.0,
        ZERO_OK,
        100_000.0,
        "lowest rotor speed in flight (MOT_SPIN_MIN)",
    ),
    def(
        "limits.omega_spin_armed_radps",
        "FD_WSPIN",
        1.0,
        "rad/s",
        0.0,
        ZERO_OK,
        100_000.0,
        "rotor speed armed on the ground (MOT_SPIN_ARM)",
    ),
    def(
        "landing.speed_mps",
        "LAND_SPEED",
        100.0,
        "m/s",
        0.0,
        POSITIVE,
        10.0,
        "final descent rate (LAND_SPEED)",
    ),
    def(
        "landing.alt_low_m",
        "LAND_ALT_LOW",
        100.0,
        "m",
        0.0,
        ZERO_OK,
        1000.0,
        "below this height the final descent rate applies (LAND_ALT_LOW)",
    ),
    def(
        "vehicle.sysid",
        "SYSID_THISMAV",
        1.0,
        "",
        1.0,
        ZERO_OK,
        254.0,
        "MAVLink system id of this vehicle",
    ),
    def(
        "vehicle.takeoff_alt_m",
        "PILOT_TKOFF_ALT",
        100.0,
        "m",
        0.0,
        ZERO_OK,
        1000.0,
        "default take-off height when a command gives none",
    ),
    def(
        "vehicle.rtl_alt_m",
        "RTL_ALT",
        100.0,
        "m",
        0.0,
        ZERO_OK,
        1000.0,
        "RTL climbs to at least this height above home before returning",
    ),
    def(
        "vehicle.arming_check",
        "ARMING_CHECK",
        1.0,
        "",
        0.0,
        ZERO_OK,
        1.0,
        "1: pre-arm checks on; 0: skip them",
    ),
    def(
        "vehicle.disarm_delay_s",
        "DISARM_DELAY",
        1.0,
        "s",
        0.0,
        ZERO_OK,
        127.0,
        "disarm this long after landing (0: never)",
    ),
    def(
        "vehicle.gcs_timeout_s",
        "FD_VEL_TIMEOUT",
        1.0,
        "s",
        0.1,
        ZERO_OK,
        60.0,
        "a guided velocity not refreshed for this long becomes a hold",
    ),
    def(
        "battery.capacity_mah",
        "BATT_CAPACITY",
        1.0,
        "mAh",
        0.0,
        POSITIVE,
        1_000_000.0,
        "battery capacity",
    ),
    def(
        "battery.voltage_full_v",
        "FD_BATT_VFULL",
        1.0,
        "V",
        0.0,
        POSITIVE,
        100.0,
        "battery voltage when full",
    ),
    def(
        "battery.voltage_empty_v",
        "FD_BATT_VEMPTY",
        1.0,
        "V",
        0.0,
        POSITIVE,
        100.0,
        "battery voltage when empty",
    ),
    def(
        "battery.efficiency",
        "FD_BATT_EFF",
        1.0,
        "",
        0.0,
        POSITIVE,
        1.0,
        "share of battery power that reaches the rotors as induced power",
    ),
];

/// Index of the parameter named `name` on MAVLink.
pub fn index_of_mav_name(name: &str) -> Option<usize> {
    PARAMS.iter().position(|p| p.mav_name == name)
}

/// Index of `key` in [`PARAMS`].
pub fn index_of(key: &str) -> Option<usize> {
    PARAMS.iter().position(|p| p.key == key)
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
        let open = if self.min_exclusive { "(" } else { "[" };
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        Err(format!(
            "must be in {open}{}, {}]{unit} ({})",
            self.min, self.max, self.doc
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_unique_and_sectioned() {
        for (i, p) in PARAMS.iter().enumerate() {
            assert_eq!(index_of(p.key), Some(i), "duplicate key {}", p.key);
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
                p.key.split('.').count(),
                2,
                "{} must be section.name",
                p.key
            );
            assert!(p.min <= p.max);
        }
    }
}
