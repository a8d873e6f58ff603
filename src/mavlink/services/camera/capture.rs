//! Photos in simulated time: a checked IMAGE_START_CAPTURE becomes one photo now and, for an
//! interval, one every `interval` s of simulated time after it, until its count is done or
//! IMAGE_STOP_CAPTURE. Each photo taken is remembered (its CAMERA_IMAGE_CAPTURED, filled in
//! with where the vehicle was) until the edge reports the file; at most `IN_FLIGHT` wait, so a
//! slow disk or renderer skips photos rather than queueing without end.

use std::collections::VecDeque;

use crate::mavlink::dialect::CAMERA_IMAGE_CAPTURED_DATA;
use crate::mavlink::services::finite;
use crate::time::SimTime;
use crate::vehicle::Refusal;

/// Shortest interval between photos, s of simulated time (a photo takes ~7 ms to render).
pub const MIN_INTERVAL_S: f64 = 0.2;
/// Longest interval between photos, s.
pub const MAX_INTERVAL_S: f64 = 3600.0;
/// Most photos one IMAGE_START_CAPTURE may ask for (0 is unlimited, until stopped).
pub const MAX_COUNT: u32 = 10_000;
/// Photos asked of the edge and not yet reported, at most.
pub const IN_FLIGHT: usize = 4;

/// A checked IMAGE_START_CAPTURE: how often, how many.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plan {
    /// µs of simulated time between photos (0 for a single photo).
    pub interval_us: u64,
    /// Photos in all (None: until stopped).
    pub count: Option<u32>,
}

/// IMAGE_START_CAPTURE's param2 (interval, s) and param3 (count: 1 single, 0 unlimited, N).
pub fn plan(interval_s: f32, count: f32) -> Result<Plan, Refusal> {
    // Reasons under 50 characters: one STATUSTEXT, not chunks a client may not join. The
    // numbers as the client sent them (f32), not as f64 widens them.
    let (shown_interval, shown_count) = (interval_s, count);
    let interval = finite(interval_s, "Photo interval")?;
    let count = finite(count, "Photo count")?;
    if count < 0.0 || count.fract() != 0.0 || count > MAX_COUNT as f64 {
        return Err(Refusal(format!(
            "Photo: count {shown_count} not in 0..{MAX_COUNT}"
        )));
    }
    if count == 1.0 {
        return Ok(Plan {
            interval_us: 0,
            count: Some(1),
        });
    }
    if !(MIN_INTERVAL_S..=MAX_INTERVAL_S).contains(&interval) {
        return Err(Refusal(format!(
            "Photo: interval {shown_interval} s not in {MIN_INTERVAL_S}..{MAX_INTERVAL_S}"
        )));
    }
    Ok(Plan {
        interval_us: (interval * 1e6).round() as u64,
        count: (count > 0.0).then_some(count as u32),
    })
}

/// An interval under way.
#[derive(Clone, Copy, Debug)]
struct Interval {
    every_us: u64,
    next_at: SimTime,
    /// Photos still to take (None: until stopped).
    left: Option<u32>,
}

/// The capture state.
#[derive(Clone, Debug, Default)]
pub struct Capture {
    interval: Option<Interval>,
    /// Photos asked of the edge, oldest first, each as its CAMERA_IMAGE_CAPTURED will say.
    in_flight: VecDeque<CAMERA_IMAGE_CAPTURED_DATA>,
    next_index: u32,
    /// Photos reported, written or not (CAMERA_CAPTURE_STATUS's image_count: the next
    /// photo's index, as MAVSDK counts on to ask for a CAMERA_IMAGE_CAPTURED it missed).
    reported: u32,
}

impl Capture {
    /// Starts `plan` at `now`: whether its first photo is due at once (always, unless a photo
    /// is already waiting for the edge).
    pub fn start(&mut self, plan: Plan, now: SimTime) -> Result<(), Refusal> {
        if self.interval.is_some() {
            return Err(Refusal(
                "Photo: an interval is under way (stop it first)".into(),
            ));
        }
        if self.in_flight.len() >= IN_FLIGHT {
            return Err(Refusal("Photo: still writing the last photos".into()));
        }
        let left = plan.count.map(|n| n.saturating_sub(1));
        if plan.interval_us > 0 && left != Some(0) {
            self.interval = Some(Interval {
                every_us: plan.interval_us,
                next_at: now.after_micros(plan.interval_us),
                left,
            });
        }
        Ok(())
    }

    /// IMAGE_STOP_CAPTURE: no more photos of the interval (those taken are still written).
    pub fn stop(&mut self) {
        self.interval = None;
    }

    /// Whether the interval has a photo due at `now` (at most one per call: a turn that
    /// jumped over several intervals takes one photo and the schedule restarts from `now`).
    pub fn due(&mut self, now: SimTime) -> bool {
        let Some(i) = self.interval.as_mut() else {
            return false;
        };
        if now < i.next_at {
            return false;
        }
        let next = i.next_at.after_micros(i.every_us);
        i.next_at = if next <= now {
            now.after_micros(i.every_us)
        } else {
            next
        };
        if let Some(left) = i.left.as_mut() {
            *left -= 1;
            if *left == 0 {
                self.interval = None;
            }
        }
        true
    }

    /// A photo taken now, as `taken` describes it: its index, or None when `IN_FLIGHT`
    /// photos already wait for the edge (this one is skipped).
    pub fn take(&mut self, mut taken: CAMERA_IMAGE_CAPTURED_DATA) -> Option<u32> {
        if self.in_flight.len() >= IN_FLIGHT {
            return None;
        }
        let index = self.next_index;
        self.next_index += 1;
        taken.image_index = index as i32;
        self.in_flight.push_back(taken);
        Some(index)
    }

    /// The edge's report of photo `index`: its CAMERA_IMAGE_CAPTURED (None: not one of ours).
    pub fn finish(&mut self, index: u32) -> Option<CAMERA_IMAGE_CAPTURED_DATA> {
        let at = self
            .in_flight
            .iter()
            .position(|t| t.image_index == index as i32)?;
        self.reported += 1;
        self.in_flight.remove(at)
    }

    /// CAMERA_CAPTURE_STATUS's image_status: 0 idle, 1 a photo being written, 2 an interval
    /// between photos, 3 an interval with a photo being written.
    pub fn image_status(&self) -> u8 {
        match (self.interval.is_some(), self.in_flight.is_empty()) {
            (false, true) => 0,
            (false, false) => 1,
            (true, true) => 2,
            (true, false) => 3,
        }
    }

    /// The interval under way, s (0 without one).
    pub fn interval_s(&self) -> f32 {
        self.interval.map_or(0.0, |i| i.every_us as f32 * 1e-6)
    }

    pub fn reported(&self) -> u32 {
        self.reported
    }
}
