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
