//! The sensor reply, as SIM_JSON.cpp reads it.
//!
//! ArduPilot turns every newline into a string end and parses the last complete line, so the
//! reply is `"\n" + json + "\n"`. Its parser (before AP_JSON_FieldParser) finds `"key":` by
//! substring and skips exactly the quote and colon after a key, then reads scalars with
//! atof and vectors with `sscanf("[%f, %f, %f]")`, where the space matches any white space
//! or none: so the JSON is compact (nothing after a colon), every key is unique and no key is
//! inside another, and vectors are `[a,b,c]`. Numbers are fixed-point, never NaN or infinite
//! (the newer parser refuses a packet with those outside `rng_*`).
//!
//! Fields, all required by ArduPilot but `rng_1`: `timestamp` (s, the simulated clock to the
//! µs, exactly), `imu.gyro` (rad/s, body FRD), `imu.accel_body` (m/s², body FRD, the specific
//! force), `position` (m, NED from home), `velocity` (m/s, NED), `quaternion` ([w, x, y, z],
//! body FRD → NED), `rng_1` (m, the forward rangefinder).

use nalgebra::{UnitQuaternion, Vector3};

use crate::sim::push_fixed;
use crate::time::SimTime;

/// What `rng_1` reads when the boresight meets no facade, m: beyond any rangefinder's
/// RNGFND1_MAX, so ArduPilot reports "out of range high", as a real lidar with nothing in
/// front does (a negative value would mean "no sensor", NaN is refused by older parsers).
pub const NO_ECHO_M: f64 = 10_000.0;

/// Decimal places: µs, µrad/s and µm/s² are far below what ArduPilot's floats resolve.
const VECTOR_DECIMALS: u32 = 6;
/// A unit quaternion's parts to 1e-9 (ArduPilot keeps them as float, 6e-8).
const QUATERNION_DECIMALS: u32 = 9;
/// The rangefinder to the millimetre.
const RANGE_DECIMALS: u32 = 3;

/// One reply's values, in the frames and units ArduPilot wants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorReply {
    pub time: SimTime,
    pub gyro_frd: Vector3<f64>,
    pub accel_frd: Vector3<f64>,
    pub position_ned: Vector3<f64>,
    pub velocity_ned: Vector3<f64>,
    pub attitude: UnitQuaternion<f64>,
    /// m; `NO_ECHO_M` when there is nothing ahead.
    pub range_m: f64,
}

impl SensorReply {
    /// Replaces `out` with the reply's text.
    pub fn write(&self, out: &mut String) {
        out.clear();
        out.push_str("\n{\"timestamp\":");
        let us = self.time.as_micros();
        let mut digits = itoa::Buffer::new();
        out.push_str(digits.format(us / 1_000_000));
        out.push('.');
        let micros = digits.format(us % 1_000_000);
        for _ in micros.len()..6 {
            out.push('0');
        }
        out.push_str(micros);
        out.push_str(",\"imu\":{\"gyro\":");
        push_vector(out, &self.gyro_frd);
        out.push_str(",\"accel_body\":");
        push_vector(out, &self.accel_frd);
        out.push_str("},\"position\":");
        push_vector(out, &self.position_ned);
        out.push_str(",\"velocity\":");
        push_vector(out, &self.velocity_ned);
        out.push_str(",\"quaternion\":[");
        let q = self.attitude.quaternion();
        for (i, part) in [q.w, q.i, q.j, q.k].into_iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            push_number(out, part, QUATERNION_DECIMALS);
        }
        out.push_str("],\"rng_1\":");
        push_number(out, self.range_m, RANGE_DECIMALS);
        out.push_str("}\n");
    }
}

fn push_vector(out: &mut String, v: &Vector3<f64>) {
    out.push('[');
    push_number(out, v.x, VECTOR_DECIMALS);
    out.push(',');
    push_number(out, v.y, VECTOR_DECIMALS);
    out.push(',');
    push_number(out, v.z, VECTOR_DECIMALS);
    out.push(']');
}

/// A finite number in fixed point. The plant never lets a non-finite value out; should one
/// come, 0 keeps the reply parseable rather than sending what ArduPilot refuses.
fn push_number(out: &mut String, x: f64, decimals: u32) {
    push_fixed(out, if x.is_finite() { x } else { 0.0 }, decimals);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reply_is_compact_json_between_newlines() {
        let reply = SensorReply {
            time: SimTime::from_micros(12_000_305),
            gyro_frd: Vector3::new(0.1, -0.25, 1e-9),
            accel_frd: Vector3::new(0.0, 0.0, -9.80665),
            position_ned: Vector3::new(1.5, -2.0, -32.0),
            velocity_ned: Vector3::new(f64::NAN, 0.0, 0.0),
            attitude: UnitQuaternion::identity(),
            range_m: 3.25,
        };
        let mut text = String::new();
        reply.write(&mut text);
        assert_eq!(
            text,
            "\n{\"timestamp\":12.000305,\"imu\":{\"gyro\":[0.100000,-0.250000,0.000000],\
             \"accel_body\":[0.000000,0.000000,-9.806650]},\"position\":[1.500000,-2.000000,\
             -32.000000],\"velocity\":[0.000000,0.000000,0.000000],\"quaternion\":[1.000000000,\
             0.000000000,0.000000000,0.000000000],\"rng_1\":3.250}\n"
        );
        let v: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
        assert_eq!(v["imu"]["accel_body"][2], -9.80665);
    }
}
