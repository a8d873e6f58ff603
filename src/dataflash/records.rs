//! Each periodic message's fields, read from the simulated vehicle in the units its FMTU row
//! names (degrees where ArduPilot logs degrees, NED for PSC*, the true state for SIM). Where
//! the simulator has nothing to put in a field, the field holds what ArduPilot logs when it
//! has nothing either: NaN for floats, 0 for integers.

use nalgebra::{UnitQuaternion, Vector3};

use super::encoder::Field;
use crate::control::Setpoint;
use crate::sim::SimVehicle;
use crate::vehicle::FlightMode;

/// ArduPilot's AHRS type numbers for ATT's AEKF: EKF3, or SITL's perfect estimate.
const AEKF_EKF3: i64 = 3;
const AEKF_SIM: i64 = 10;
/// What IMU rows give as the sensor's temperature, °C (not simulated).
const IMU_TEMPERATURE_C: f64 = 25.0;
/// GPS_RAW_INT's HDOP (1.21), the receiver's dilution of precision.
const HDOP: f64 = 1.21;
/// Seconds from the Unix epoch to the GPS epoch (1980-01-06), and GPS − UTC since 2017.
const GPS_EPOCH_UNIX_S: u64 = 315_964_800;
const GPS_LEAP_S: u64 = 18;
const WEEK_S: u64 = 604_800;

/// A vector's three components as numbers.
pub fn xyz(v: &Vector3<f64>) -> [Field<'static>; 3] {
    [Field::Num(v.x), Field::Num(v.y), Field::Num(v.z)]
}

/// The first field of a timed message.
pub fn time(v: &SimVehicle) -> Field<'static> {
    Field::Int(v.time().as_micros() as i64)
}

/// Roll, pitch and heading (0–360), degrees.
fn euler_deg(q: &UnitQuaternion<f64>) -> (f64, f64, f64) {
    let (r, p, y) = q.euler_angles();
    (
        r.to_degrees(),
        p.to_degrees(),
        y.to_degrees().rem_euclid(360.0),
    )
}

/// The attitude the controller works to (the estimate's while it is not running).
fn desired_attitude(v: &SimVehicle) -> UnitQuaternion<f64> {
    v.world()
        .control_output()
        .map_or(v.estimate().attitude, |o| o.attitude_target)
}

/// ATT (AP_AHRS::Write_Attitude) and ANG (AC_AttitudeControl::Write_ANG, with the step as Dt).
pub fn att(v: &SimVehicle) -> [Field<'static>; 8] {
    let (dr, dp, dy) = euler_deg(&desired_attitude(v));
    let (r, p, y) = euler_deg(&v.estimate().attitude);
    let aekf = if v.config().estimator.use_truth {
        AEKF_SIM
    } else {
        AEKF_EKF3
    };
    [
        time(v),
        Field::Num(dr),
        Field::Num(r),
        Field::Num(dp),
        Field::Num(p),
        Field::Num(dy),
        Field::Num(y),
        Field::Int(aekf),
    ]
}

pub fn ang(v: &SimVehicle) -> [Field<'static>; 8] {
    let mut fields = att(v);
    fields[7] = Field::Num(v.config().sim.step_us as f64 * 1e-6);
    fields
}

/// Largest collective thrust of the rotors, N.
fn thrust_max(v: &SimVehicle) -> f64 {
    let a = v.world().plant().airframe();
    4.0 * a.thrust_coefficient * a.omega_max * a.omega_max
}

/// What the accelerometer says the vehicle accelerates at, NED, m/s² (gravity added back).
fn measured_accel_ned(v: &SimVehicle) -> Vector3<f64> {
    let gravity = Vector3::new(0.0, 0.0, v.config().environment.gravity);
    let specific = v
        .world()
        .sensors()
        .last_imu()
        .map_or_else(|| v.world().specific_force(), |s| s.accel);
    v.estimate().attitude * specific + gravity
}

/// RATE (AC_AttitudeControl::Write_Rate): body rates in deg/s; outputs normalised to ±1 from
/// the rotor commands through the airframe's effectiveness; vertical acceleration up.
pub fn rate(v: &SimVehicle) -> [Field<'static>; 14] {
    let e = v.estimate();
    let out = v.world().control_output();
    let target = out.map_or(Vector3::zeros(), |o| o.rate_target);
    let airframe = v.world().plant().airframe();
    let b = airframe.effectiveness();
    let (torque, full) = match out {
        Some(o) => {
            let w2 = o.rotor_speed.component_mul(&o.rotor_speed);
            (
                b * w2,
                b.abs() * nalgebra::Vector4::repeat(airframe.omega_max.powi(2)),
            )
        }
        None => (nalgebra::Vector4::zeros(), nalgebra::Vector4::repeat(1.0)),
    };
    let normalised = |i: usize| torque[i] / full[i].max(f64::MIN_POSITIVE);
    let accel_target = out
        .and_then(|o| o.acceleration_target)
        .map_or(f64::NAN, |a| -a.z);
    let throttle = out.map_or(0.0, |o| o.allocation.thrust / thrust_max(v));
    [
        time(v),
        Field::Num(target.x.to_degrees()),
        Field::Num(e.rate.x.to_degrees()),
        Field::Num(normalised(1)),
        Field::Num(target.y.to_degrees()),
        Field::Num(e.rate.y.to_degrees()),
        Field::Num(normalised(2)),
        Field::Num(target.z.to_degrees()),
        Field::Num(e.rate.z.to_degrees()),
        Field::Num(normalised(3)),
        Field::Num(accel_target),
        Field::Num(-measured_accel_ned(v).z),
        Field::Num(throttle),
        Field::Num(0.0),
    ]
}

/// The position the setpoint asks for, NED (None: it asks for none).
fn desired_position(v: &SimVehicle) -> Option<Vector3<f64>> {
    match *v.world().setpoint() {
        Setpoint::Position { position, .. } => Some(position),
        Setpoint::HorizontalClimb { north_east, .. } => {
            Some(Vector3::new(north_east.x, north_east.y, f64::NAN))
        }
        _ => None,
    }
}

/// The velocity the setpoint asks for (a feed-forward for a position), NED.
fn desired_velocity(v: &SimVehicle) -> Vector3<f64> {
    match *v.world().setpoint() {
        Setpoint::Position { velocity, .. } | Setpoint::Velocity { velocity, .. } => velocity,
        Setpoint::HorizontalClimb { climb_rate, .. }
        | Setpoint::AttitudeClimb { climb_rate, .. } => {
            Vector3::new(f64::NAN, f64::NAN, -climb_rate)
        }
        Setpoint::AttitudeThrust { .. } => Vector3::repeat(f64::NAN),
    }
}

/// CTUN (Copter::Log_Write_Control_Tuning): throttles as fractions of the rotors' largest
/// thrust; altitudes up from home; no rangefinder or terrain (NaN).
pub fn ctun(v: &SimVehicle) -> [Field<'static>; 13] {
    let e = v.estimate();
    let out = v.world().control_output();
    let max = thrust_max(v);
    let weight = v.world().plant().airframe().mass * v.config().environment.gravity;
    let manual = v.autopilot().mode() == FlightMode::Stabilize;
    let desired_alt = match desired_position(v) {
        _ if manual => 0.0,
        Some(p) if p.z.is_finite() => -p.z,
        _ => -e.position.z,
    };
    let desired_climb = match out.and_then(|o| o.velocity_target) {
        Some(t) if !manual => -t.z,
        _ => 0.0,
    };
    let baro = v.world().sensors().last_baro().unwrap_or(f64::NAN);
    [
        time(v),
        Field::Num(out.map_or(0.0, |o| o.thrust_demand / max)),
        Field::Num(0.0),
        Field::Num(out.map_or(0.0, |o| o.allocation.thrust / max)),
        Field::Num(weight / max),
        Field::Num(desired_alt),
        Field::Num(-e.position.z),
        Field::Num(baro),
        Field::Num(f64::NAN),
        Field::Num(f64::NAN),
        Field::Num(f64::NAN),
        Field::Num(desired_climb),
        Field::Num(-e.velocity.z),
    ]
}

/// PSCN, PSCE, PSCD (AC_PosControl::write_log): desired and target position (the setpoint's:
/// this controller shapes no position), desired velocity, the velocity and acceleration the
/// loops worked to, and the estimate, NED.
pub fn psc(v: &SimVehicle) -> [[Field<'static>; 10]; 3] {
    let e = v.estimate();
    let out = v.world().control_output();
    let position = desired_position(v).unwrap_or(Vector3::repeat(f64::NAN));
    let velocity = desired_velocity(v);
    let none = Vector3::repeat(f64::NAN);
    let vel_target = out.and_then(|o| o.velocity_target).unwrap_or(none);
    let acc_target = out.and_then(|o| o.acceleration_target).unwrap_or(none);
    let accel = measured_accel_ned(v);
    std::array::from_fn(|axis| {
        [
            time(v),
            Field::Num(position[axis]),
            Field::Num(position[axis]),
            Field::Num(e.position[axis]),
            Field::Num(velocity[axis]),
            Field::Num(vel_target[axis]),
            Field::Num(e.velocity[axis]),
            Field::Num(f64::NAN),
            Field::Num(acc_target[axis]),
            Field::Num(accel[axis]),
        ]
    })
}

/// GPS week and milliseconds into it at `unix_us` (0, 0 without a clock).
fn gps_time(unix_us: Option<u64>) -> (f64, i64) {
    let Some(unix_us) = unix_us else {
        return (0.0, 0);
    };
    let gps_ms = (unix_us / 1000).saturating_sub((GPS_EPOCH_UNIX_S - GPS_LEAP_S) * 1000);
    let week_ms = WEEK_S * 1000;
    (
        ((gps_ms % week_ms) as f64) * 1e-3,
        (gps_ms / week_ms) as i64,
    )
}

/// GPS (AP_GPS::Write_GPS): the receiver's last fix, stamped when it arrived.
pub fn gps(v: &SimVehicle, unix_us: Option<u64>) -> Option<[Field<'static>; 15]> {
    let sensors = v.world().sensors();
    let fix = sensors.last_fix()?;
    let healthy = sensors.health().gps;
    let geo = v.autopilot().frame().to_geo(&fix.position);
    let speed = fix.velocity.xy().norm();
    let (week_s, week) = gps_time(unix_us);
    Some([
        time(v),
        Field::Int(0),
        Field::Int(if healthy { 3 } else { 1 }),
        Field::Num(week_s),
        Field::Int(week),
        Field::Int(i64::from(fix.satellites)),
        Field::Num(HDOP),
        Field::Num(geo.lat_deg),
        Field::Num(geo.lon_deg),
        Field::Num(geo.alt_m),
        Field::Num(speed),
        Field::Num(
            fix.velocity
                .y
                .atan2(fix.velocity.x)
                .to_degrees()
                .rem_euclid(360.0),
        ),
        Field::Num(fix.velocity.z),
        Field::Num(0.0),
        Field::Int(i64::from(healthy)),
    ])
}

/// IMU (AP_InertialSensor::Write_IMU): the sensor's last sample (None while it is off).
pub fn imu(v: &SimVehicle) -> Option<Vec<Field<'static>>> {
    let sensors = v.world().sensors();
    let s = sensors.last_imu()?;
    let health = sensors.health();
    let rate_hz = Field::Num((1e6 / v.config().sim.step_us as f64).round());
    let mut fields = vec![time(v), Field::Int(0)];
    fields.extend(xyz(&s.gyro));
    fields.extend(xyz(&s.accel));
    fields.extend([
        Field::Int(0),
        Field::Int(0),
        Field::Num(IMU_TEMPERATURE_C),
        Field::Int(i64::from(health.gyro)),
        Field::Int(i64::from(health.accel)),
        rate_hz,
        rate_hz,
    ]);
    Some(fields)
}

/// ISA pressure (Pa) and temperature (°C) at `alt_m` above mean sea level.
fn atmosphere(alt_m: f64) -> (f64, f64) {
    let pressure = 101_325.0 * (1.0 - 2.255_77e-5 * alt_m).max(0.0).powf(5.255_88);
    (pressure, 15.0 - 0.0065 * alt_m)
}

/// BARO (AP_Baro::Write_Baro): the altitude above home it last read, and the standard
/// atmosphere's pressure and temperature there.
pub fn baro(v: &SimVehicle) -> [Field<'static>; 10] {
    let sensors = v.world().sensors();
    let alt = sensors.last_baro();
    let home = v.autopilot().frame().origin.alt_m;
    let (pressure, temperature) = atmosphere(home + alt.unwrap_or(0.0));
    [
        time(v),
        Field::Int(0),
        Field::Num(alt.unwrap_or(f64::NAN)),
        Field::Num(alt.map_or(f64::NAN, |_| pressure)),
        Field::Num(temperature),
        Field::Num(-v.estimate().velocity.z),
        Field::Num(v.time().as_secs_f64()),
        Field::Num(0.0),
        Field::Num(atmosphere(home).1),
        Field::Int(i64::from(sensors.health().baro)),
    ]
}

/// MAG (AP_Logger::Write_Compass): the compass's last reading, Gauss; no offsets.
pub fn mag(v: &SimVehicle) -> Option<Vec<Field<'static>>> {
    let sensors = v.world().sensors();
    let m = sensors.last_mag()? * 1e-3;
    let mut fields = vec![time(v), Field::Int(0)];
    fields.extend(xyz(&m));
    fields.extend([Field::Num(0.0); 6]);
    fields.push(Field::Int(i64::from(sensors.health().mag)));
    fields.push(Field::Num(v.time().as_secs_f64()));
    Some(fields)
}

/// RCIN: the pilot's sticks as the RC channels 1-4 (RCMAP's defaults: roll, pitch, throttle,
/// yaw) carry them, µs; 0 where no radio or override is heard.
pub fn rcin(v: &SimVehicle) -> [Field<'static>; 15] {
    let mut channels = [0i64; 14];
    if let Some(s) = v.autopilot().current_sticks() {
        let pwm = |x: f64| (1500.0 + 500.0 * x.clamp(-1.0, 1.0)).round() as i64;
        channels[0] = pwm(s.right);
        channels[1] = pwm(-s.forward); // stick forward is low PWM on the pitch channel
        channels[2] = pwm(2.0 * s.throttle - 1.0);
        channels[3] = pwm(s.yaw);
    }
    let mut fields = [Field::Int(0); 15];
    fields[0] = time(v);
    for (f, c) in fields[1..].iter_mut().zip(channels) {
        *f = Field::Int(c);
    }
    fields
}

/// RCOU: the motors' outputs (QUAD/X order), µs; the other outputs are not simulated (0).
pub fn rcou(v: &SimVehicle) -> [Field<'static>; 15] {
    let mut fields = [Field::Int(0); 15];
    fields[0] = time(v);
    for output in 1..=4u8 {
        fields[usize::from(output)] = Field::Int(i64::from(v.output_pwm(output)));
    }
    fields
}

/// BAT (AP_BattMonitor::Write_BAT), while the monitor reads: charge used in A·s and energy in
/// J (the FMTU multipliers store mAh and Wh, as ArduPilot does).
pub fn bat(v: &SimVehicle, energy_j: f64) -> Option<[Field<'static>; 9]> {
    let b = v.battery_monitor()?;
    Some([
        time(v),
        Field::Int(0),
        Field::Num(b.voltage_v),
        Field::Num(b.voltage_v),
        Field::Num(b.current_a),
        Field::Num(b.consumed_mah * 3.6),
        Field::Num(energy_j),
        Field::Num(0.0),
        Field::Num(0.0),
    ])
}

/// XKF1 (NavEKF3 core 0's outputs): the estimator's attitude, velocity and position from the
/// origin; no gyro bias is estimated (0).
pub fn xkf1(v: &SimVehicle) -> Vec<Field<'static>> {
    let e = v.estimate();
    let (r, p, y) = euler_deg(&e.attitude);
    let mut fields = vec![
        time(v),
        Field::Int(0),
        Field::Num(r),
        Field::Num(p),
        Field::Num(y),
    ];
    fields.extend(xyz(&e.velocity));
    fields.push(Field::Num(e.velocity.z));
    fields.extend(xyz(&e.position));
    fields.extend([Field::Num(0.0); 3]);
    fields.push(Field::Num(v.autopilot().frame().origin.alt_m));
    fields
}

/// SIM (SITL::Log_Write_SIMSTATE): the true attitude, altitude above sea level and position.
pub fn sim(v: &SimVehicle) -> [Field<'static>; 11] {
    let truth = v.world().truth();
    let (r, p, y) = euler_deg(&truth.attitude);
    let geo = v.autopilot().frame().to_geo(&truth.position);
    let q = truth.attitude.quaternion();
    [
        time(v),
        Field::Num(r),
        Field::Num(p),
        Field::Num(y),
        Field::Num(geo.alt_m),
        Field::Num(geo.lat_deg),
        Field::Num(geo.lon_deg),
        Field::Num(q.w),
        Field::Num(q.i),
        Field::Num(q.j),
        Field::Num(q.k),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gps_time_counts_weeks_from_1980_with_leap_seconds() {
        // 2024-01-01T00:00:00Z = Unix 1_704_067_200 s: GPS week 2295, 86 418 s into it.
        let (s, week) = gps_time(Some(1_704_067_200_000_000));
        assert_eq!(week, 2295);
        assert!((s - 86_418.0).abs() < 1e-9, "{s}");
        assert_eq!(gps_time(None), (0.0, 0));
    }

    #[test]
    fn the_standard_atmosphere_at_sea_level_and_at_1000_m() {
        let (p0, t0) = atmosphere(0.0);
        assert!((p0 - 101_325.0).abs() < 1e-6 && (t0 - 15.0).abs() < 1e-12);
        let (p, t) = atmosphere(1000.0);
        assert!((p - 89_874.6).abs() < 1.0, "{p}");
        assert!((t - 8.5).abs() < 1e-9);
    }
}
