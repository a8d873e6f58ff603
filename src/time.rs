//! Simulated time: an integer count of microseconds, so that it never drifts and every run
//! with the same inputs is bit-for-bit the same.

use std::fmt;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct SimTime(u64);

impl SimTime {
    pub const ZERO: SimTime = SimTime(0);

    pub const fn from_micros(us: u64) -> Self {
        Self(us)
    }

    pub const fn as_micros(self) -> u64 {
        self.0
    }

    pub fn as_secs_f64(self) -> f64 {
        self.0 as f64 * 1e-6
    }

    /// The later time `us` microseconds on.
    pub const fn after_micros(self, us: u64) -> Self {
        // Saturating: "never" is the end of time, not a wrap to its start.
        Self(self.0.saturating_add(us))
    }

    /// Microseconds since `earlier` (zero if `earlier` is later).
    pub const fn micros_since(self, earlier: SimTime) -> u64 {
        self.0.saturating_sub(earlier.0)
    }
}

impl fmt::Display for SimTime {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{:06} s", self.0 / 1_000_000, self.0 % 1_000_000)
    }
}

/// µs since the Unix epoch as RFC 3339 UTC with milliseconds (days to civil date: Howard
/// Hinnant's algorithm), so that no date crate is needed for one timestamp. Wall-clock stamps (recorded sessions) use it.
pub fn rfc3339_utc(unix_us: u64) -> String {
    let secs = unix_us / 1_000_000;
    let millis = (unix_us / 1000) % 1000;
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}.{millis:03}Z",
        rem / 3600,
        (rem / 60) % 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rfc3339_of_known_instants() {
        assert_eq!(rfc3339_utc(0), "1970-01-01T00:00:00.000Z");
        // 2026-12-15 14:47:35.250 UTC
        assert_eq!(
            rfc3339_utc(1_797_346_055_250_000),
            "2026-12-15T14:47:35.250Z"
        );
        // A leap day.
        assert_eq!(rfc3339_utc(951_782_400_000_000), "2000-02-29T00:00:00.000Z");
    }
}
