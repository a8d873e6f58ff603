//! The telemetry microservice: each link's schedule (`schedule`), REQUEST_DATA_STREAM's groups,
//! the message commands (REQUEST_MESSAGE, SET_MESSAGE_INTERVAL, GET_MESSAGE_INTERVAL), and the
//! messages due at each poll, built by `telemetry`.

// REQUEST_DATA_STREAM is deprecated in the XML but still what QGroundControl and MAVProxy
// send.
#![allow(deprecated)]

use std::collections::BTreeMap;

use mavlink::MessageData;

use super::finite;
use crate::mavlink::dialect::*;
use crate::mavlink::outbox::{LinkId, Outbox};
use crate::mavlink::telemetry;
use crate::sim::{SimTime, SimVehicle};
use crate::vehicle::Refusal;

mod schedule;

use schedule::{Schedule, default_interval};

/// The longest message interval a client may ask for (an hour), µs.
const MAX_INTERVAL_US: f64 = 3_600_000_000.0;
/// Up to this speedup telemetry keeps its rates in simulated time.
const MAX_STREAM_SPEEDUP: f64 = 10.0;
/// The interval of a message that streams only on request, when asked for its default, µs.
const FALLBACK_INTERVAL_US: u64 = 1_000_000;

#[derive(Clone, Debug)]
pub struct StreamService {
    /// Per link; a link's schedule starts as `Schedule::default()` when first used.
    schedules: BTreeMap<LinkId, Schedule>,
    /// Stream intervals are stretched by this factor (see `set_wall_speedup`).
    scale: u64,
    /// Wall-clock Unix time at simulated time zero, µs (SYSTEM_TIME).
    unix_epoch_us: u64,
}

impl StreamService {
    pub fn new(unix_epoch_us: u64) -> Self {
        Self {
            schedules: BTreeMap::new(),
            scale: 1,
            unix_epoch_us,
        }
    }

    /// How fast simulated time runs against the wall clock. Streams keep their rates in
    /// simulated time up to 10× real time; beyond that they are stretched so that no message
    /// goes out more than 10 times as often (in wall time) as its nominal rate: a client cannot
    /// parse 100,000 messages a second, and a GCS does not need them.
    pub fn set_wall_speedup(&mut self, speedup: f64) {
        self.scale = if speedup.is_finite() && speedup > MAX_STREAM_SPEEDUP {
            (speedup / MAX_STREAM_SPEEDUP).round() as u64
        } else {
            1
        };
    }

    /// How many times the default intervals are stretched now (1 up to 10×, then speedup/10).
    pub fn scale(&self) -> u64 {
        self.scale
    }

    /// The wall clock's Unix time at simulated zero, µs.
    pub fn unix_epoch_us(&self) -> u64 {
        self.unix_epoch_us
    }

    /// A link that is gone: a new one under its id starts from the defaults.
    pub fn forget(&mut self, link: LinkId) {
        self.schedules.remove(&link);
    }

    /// REQUEST_DATA_STREAM: ArduPilot's stream groups.
    pub fn request_data_stream(
        &mut self,
        link: LinkId,
        r: &REQUEST_DATA_STREAM_DATA,
        now: SimTime,
    ) {
        let start = r.start_stop != 0;
        self.schedule(link)
            .request_stream(r.req_stream_id, r.req_message_rate, start, now);
    }

    /// MAV_CMD_REQUEST_MESSAGE: param1 the message id, sent once to `link`.
    pub fn request_message(
        &self,
        link: LinkId,
        id: f32,
        v: &SimVehicle,
        out: &mut Outbox,
    ) -> Result<MavResult, Refusal> {
        let id = finite(id, "Message id")? as u32;
        // A message this vehicle does not have gets ArduCopter's answer, FAILED and no text:
        // QGroundControl probes COMPONENT_INFORMATION and COMPONENT_METADATA on every connect,
        // and a warning would turn its indicator red for nothing.
        let Some(msg) = telemetry::build(id, v, self.unix_epoch_us) else {
            return Ok(MavResult::MAV_RESULT_FAILED);
        };
        out.send(link, msg);
        Ok(MavResult::MAV_RESULT_ACCEPTED)
    }

    /// MAV_CMD_SET_MESSAGE_INTERVAL: param1 the id, param2 µs (−1 stop, 0 the default).
    pub fn set_message_interval(
        &mut self,
        link: LinkId,
        id: f32,
        interval_us: f32,
        v: &SimVehicle,
    ) -> Result<MavResult, Refusal> {
        let id = finite(id, "Message id")? as u32;
        let us = finite(interval_us, "Interval")?;
        if !self.can_send(id, v) {
            // As for REQUEST_MESSAGE: ArduCopter's FAILED, silently.
            return Ok(MavResult::MAV_RESULT_FAILED);
        }
        if us > MAX_INTERVAL_US {
            return Err(Refusal(format!(
                "Message interval: {us} us is longer than an hour"
            )));
        }
        let interval = if us < 0.0 {
            None
        } else if us == 0.0 {
            default_interval(id).or(Some(FALLBACK_INTERVAL_US))
        } else {
            Some(us as u64)
        };
        self.schedule(link).set_interval(id, interval, v.time());
        Ok(MavResult::MAV_RESULT_ACCEPTED)
    }

    /// MAV_CMD_GET_MESSAGE_INTERVAL: MESSAGE_INTERVAL for param1's id on `link` (−1: this
    /// vehicle cannot send it; 0: not streamed).
    pub fn get_message_interval(
        &mut self,
        link: LinkId,
        id: f32,
        v: &SimVehicle,
        out: &mut Outbox,
    ) -> Result<MavResult, Refusal> {
        let id = finite(id, "Message id")? as u32;
        let interval_us = if !self.can_send(id, v) {
            -1
        } else {
            self.schedule(link).interval(id).map_or(0, |us| us as i32)
        };
        let msg = MavMessage::MESSAGE_INTERVAL(MESSAGE_INTERVAL_DATA {
            interval_us,
            message_id: id as u16,
        });
        out.send(link, msg);
        Ok(MavResult::MAV_RESULT_ACCEPTED)
    }

    /// The messages due on each of `links`.
    pub fn poll(&mut self, links: impl Iterator<Item = LinkId>, v: &SimVehicle, out: &mut Outbox) {
        let now = v.time();
        let scale = self.scale;
        for link in links {
            for id in self.schedule(link).due(now, scale) {
                if id == NAMED_VALUE_INT_DATA::ID {
                    for msg in telemetry::launcher_values(v) {
                        out.send(link, msg);
                    }
                } else if let Some(msg) = telemetry::build(id, v, self.unix_epoch_us) {
                    out.send(link, msg);
                }
            }
        }
    }

    /// Whether this vehicle has message `id` to send.
    fn can_send(&self, id: u32, v: &SimVehicle) -> bool {
        telemetry::build(id, v, self.unix_epoch_us).is_some()
    }

    fn schedule(&mut self, link: LinkId) -> &mut Schedule {
        self.schedules.entry(link).or_default()
    }
}
