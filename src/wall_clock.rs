//! The wall clock as Unix time: the one reading of `SystemTime` (the SYSTEM_TIME epoch, the
//! signing timestamp, the tlog's stamps, session folder names). An edge module: the
//! deterministic layers never call it (ARCHITECTURE.md, invariant 1).

/// Microseconds since the Unix epoch now (0 on a clock set before 1970).
pub fn unix_micros() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_micros() as u64)
}

#[cfg(test)]
mod tests {
    #[test]
    fn reads_a_time_after_this_code_was_written() {
        // 2025-01-01T00:00:00Z; and two readings never go far apart.
        let a = super::unix_micros();
        assert!(a > 1_735_689_600_000_000, "{a}");
        let b = super::unix_micros();
        assert!(b >= a && b - a < 60_000_000, "{a} {b}");
    }
}
