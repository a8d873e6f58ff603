//! The log's timestamps repaired: µs since the first, never decreasing, one corrupt stamp
//! neither stretching nor freezing the rest.

use super::records::MAX_PLAUSIBLE_US;

/// A forward step longer than this is believed only when the next record agrees, µs (1 h).
const MAX_JUMP_US: u64 = 3_600_000_000;
/// A step back this small is clamped (records from two links interleave), µs.
const MAX_JITTER_US: u64 = 1_000_000;

/// The log's timestamps as µs since the first, never decreasing. A jump (forward by more than
/// `MAX_JUMP_US`, back by more than `MAX_JITTER_US`) counts only when the next record
/// confirms it, so that one corrupt timestamp neither stretches nor freezes the rest; a
/// confirmed step back (the clock was set back) continues from where time was.
#[derive(Debug, Default)]
pub(super) struct Clock {
    /// The first timestamp (time zero).
    pub(super) base: Option<u64>,
    last_raw: u64,
    pub(super) now_us: u64,
    /// An unconfirmed jump's timestamp.
    pending: Option<u64>,
}

impl Clock {
    pub(super) fn stamp(&mut self, raw: u64) -> u64 {
        if raw > MAX_PLAUSIBLE_US {
            return self.now_us;
        }
        if self.base.is_none() {
            self.base = Some(raw);
            self.last_raw = raw;
            return 0;
        }
        if raw >= self.last_raw && raw - self.last_raw <= MAX_JUMP_US {
            return self.advance(raw - self.last_raw, raw);
        }
        if raw < self.last_raw && self.last_raw - raw <= MAX_JITTER_US {
            return self.now_us;
        }
        match self.pending.take() {
            Some(p) if raw >= p && raw - p <= MAX_JUMP_US => {
                // Confirmed: the time from the last good record to the jump (none if it went
                // back), then from the jump to this record.
                let step = p.saturating_sub(self.last_raw) + (raw - p);
                self.advance(step, raw)
            }
            _ => {
                self.pending = Some(raw);
                self.now_us
            }
        }
    }

    fn advance(&mut self, step: u64, raw: u64) -> u64 {
        self.now_us = self.now_us.saturating_add(step);
        self.last_raw = raw;
        self.pending = None;
        self.now_us
    }
}
