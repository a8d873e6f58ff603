//! What the vehicle's texts and fields say: the failsafe a STATUSTEXT announces, the result a
//! LAUNCHER_STATUS reports, char arrays, parameter values and tilt. (A shot's STATUSTEXT is
//! `crate::vocab::ShotText`'s to parse.)

use crate::mavlink::dialect::LAUNCHER_STATUS_DATA;
use crate::vocab::{Failsafe, ShotResult};

/// The failsafes ArduCopter (and this vehicle) announce, by the STATUSTEXT's start.
const FAILSAFES: [(&str, Failsafe); 9] = [
    ("GCS Failsafe", Failsafe::Gcs),
    ("Radio Failsafe", Failsafe::Radio),
    ("Battery Failsafe", Failsafe::Battery),
    ("Battery 1 is low", Failsafe::Battery),
    ("Battery 1 is critical", Failsafe::Battery),
    ("EKF Failsafe", Failsafe::Ekf),
    ("EKF variance", Failsafe::Ekf),
    ("Fence breach", Failsafe::Fence),
    ("Fence Breach", Failsafe::Fence),
];

/// The failsafe a STATUSTEXT announces (None for others, and for "... Cleared").
pub(super) fn failsafe_of(text: &str) -> Option<Failsafe> {
    if text.contains("Cleared") || text.contains("cleared") {
        return None;
    }
    if let Some((_, failsafe)) = FAILSAFES.iter().find(|(start, _)| text.starts_with(start)) {
        return Some(*failsafe);
    }
    // "Max Alt fence breached", "Circle fence breached".
    (text.contains("fence breached") || text.contains("Fence breached")).then_some(Failsafe::Fence)
}

/// The launcher's result as LAUNCHER_STATUS reports it (when no STATUSTEXT said it).
pub(super) fn status_result(s: &LAUNCHER_STATUS_DATA) -> (ShotResult, Option<f64>) {
    let miss = Some(f64::from(s.miss_distance)).filter(|m| m.is_finite());
    if s.through_window != 0 {
        (ShotResult::ThroughWindow, miss)
    } else if miss.is_some() {
        (ShotResult::HitWall, miss)
    } else if !s.impact_z.is_finite() {
        (ShotResult::NotScored, None)
    } else if s.impact_z >= -0.01 {
        // A rocket that falls short ends its flight on the ground plane (NED z = 0).
        (ShotResult::Short, None)
    } else {
        (ShotResult::Missed, None)
    }
}

/// A MAVLink char array (NUL-terminated or full) as text.
pub(super) fn char_array_text(bytes: &[u8]) -> String {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).into_owned()
}

/// A float32 parameter value as the decimal it was typed as (6.1f32 is 6.1, not 6.0999999).
pub(super) fn f32_decimal(x: f32) -> f64 {
    x.to_string().parse().unwrap_or(f64::from(x))
}

/// tilt = acos(cos roll · cos pitch), degrees.
pub(super) fn tilt_of(roll: f32, pitch: f32) -> Option<f64> {
    let c = (f64::from(roll).cos() * f64::from(pitch).cos()).clamp(-1.0, 1.0);
    Some(c.acos().to_degrees()).filter(|t| t.is_finite())
}
