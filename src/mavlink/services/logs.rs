//! The log protocol as ArduCopter answers it (AP_Logger_MAVLinkLogTransfer.cpp): LOG_REQUEST_LIST
//! → a LOG_ENTRY per log, LOG_REQUEST_DATA → LOG_DATA in 90-byte pieces, LOG_REQUEST_END,
//! LOG_ERASE (never acknowledged). Sans-IO: the logs are behind `LogStore`, which the edge
//! implements over its files (and a test over bytes in memory).
//!
//! The handlers only queue the requests (at most `MAX_QUEUED`); `serve` takes them in order
//! with the store and sends what is due, as ArduPilot's GCS update does: one LOG_ENTRY, or up to
//! 40 LOG_DATA ("assume USB speeds in SITL"), per 2.5 ms tick of simulated time (its 400 Hz
//! loop), a few ticks caught up per call at most. ArduCopter's answers, kept here:
//! - while armed nothing is served; the first request says "Disarm for log download" (ERROR),
//!   once until a request is taken while disarmed; a transfer under way pauses;
//! - a vehicle without logs answers a list with one LOG_ENTRY of zeros (num_logs 0); a listing
//!   that reaches an id past the last log, or a log whose size is 0, ends with such an entry
//!   (id 0, last_log_num 0), so a listing is never longer than the logs there are, plus one;
//! - a request while another link's transfer runs hears "Log download in progress" (INFO); a
//!   data request from the same link is dropped silently (MAVProxy streams its re-requests);
//! - LOG_REQUEST_DATA for an id outside 1..=num_logs is not answered; an offset at or past the
//!   end gets one LOG_DATA with count 0; a count is cut to the log's end; a transfer ends with
//!   its first piece shorter than 90 bytes or its last byte;
//! - LOG_REQUEST_END ends any listing or transfer.

use std::collections::VecDeque;

use crate::mavlink::dialect::{
    LOG_DATA_DATA, LOG_ENTRY_DATA, LOG_REQUEST_DATA_DATA, LOG_REQUEST_LIST_DATA, MavMessage,
    MavSeverity, STATUSTEXT_DATA,
};
use crate::mavlink::outbox::{LinkId, Outbox, Peer};
use crate::time::SimTime;

/// LOG_DATA's payload, bytes.
pub const LOG_DATA_LEN: usize = 90;
/// LOG_DATA sent per tick (AP_Logger::handle_log_sending's num_sends in SITL).
const DATA_PER_TICK: usize = 40;
/// GCS_MAVLINK::update_send runs in the 400 Hz main loop.
const TICK_US: u64 = 2_500;
/// A call catches up at most this many ticks (a turn that covered more simulated time sends no
/// more), so a call's work is bounded.
const MAX_TICKS_PER_SERVE: u64 = 4;
/// Requests waiting for `serve` at most (MAVProxy asks for up to 20 gaps at once); more are
/// dropped.
const MAX_QUEUED: usize = 32;

/// A log's size and time, as LOG_ENTRY gives them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LogInfo {
    pub size: u32,
    /// Seconds since the Unix epoch (0: unknown).
    pub time_utc: u32,
}

/// What a read gave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Read {
    /// This many bytes (0 at the end of the log).
    Bytes(usize),
    /// Not yet (the log is still being closed): asked again at the next tick.
    NotReady,
    /// The log cannot be read: the transfer ends as at its end (ArduPilot reports EOF).
    Failed,
}

/// The vehicle's logs, as the edge keeps them. Ids are list entries: 1 is the oldest log,
/// `count()` the newest.
pub trait LogStore {
    fn count(&mut self) -> u16;
    /// Log `id`'s size and time; zeros for an id without a file (ArduPilot lists it so).
    fn info(&mut self, id: u16) -> LogInfo;
    /// Up to `buf.len()` bytes of log `id` from `offset`. The first read of a transfer stops
    /// the log being written, as ArduPilot's does.
    fn read(&mut self, id: u16, offset: u32, buf: &mut [u8]) -> Read;
    /// LOG_ERASE: every log (asked only while disarmed).
    fn erase(&mut self);
    /// The transfer is over (ArduPilot closes the file it was reading).
    fn end_transfer(&mut self);
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Request {
    List { start: u16, end: u16 },
    Data { id: u16, ofs: u32, count: u32 },
    Erase,
    End,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Activity {
    #[default]
    Idle,
    Listing {
        link: LinkId,
        next: u16,
        last: u16,
        num_logs: u16,
    },
    Sending {
        link: LinkId,
        id: u16,
        offset: u32,
        remaining: u32,
    },
}

impl Activity {
    fn link(&self) -> Option<LinkId> {
        match *self {
            Activity::Idle => None,
            Activity::Listing { link, .. } | Activity::Sending { link, .. } => Some(link),
        }
    }
}

#[derive(Clone, Debug, Default)]
pub struct LogService {
    queue: VecDeque<(Peer, Request)>,
    activity: Activity,
    /// "Disarm for log download" was said since the last request taken while disarmed.
    warned_armed: bool,
    next_tick: Option<SimTime>,
}

impl LogService {
    pub fn request_list(&mut self, peer: Peer, m: &LOG_REQUEST_LIST_DATA) {
        self.queue(
            peer,
            Request::List {
                start: m.start,
                end: m.end,
            },
        );
    }

    pub fn request_data(&mut self, peer: Peer, m: &LOG_REQUEST_DATA_DATA) {
        self.queue(
            peer,
            Request::Data {
                id: m.id,
                ofs: m.ofs,
                count: m.count,
            },
        );
    }

    pub fn erase(&mut self, peer: Peer) {
        self.queue(peer, Request::Erase);
    }

    pub fn request_end(&mut self, peer: Peer) {
        self.queue(peer, Request::End);
    }

    /// Whether a listing or a transfer is under way.
    pub fn busy(&self) -> bool {
        self.activity != Activity::Idle
    }

    fn queue(&mut self, peer: Peer, request: Request) {
        if self.queue.len() < MAX_QUEUED {
            self.queue.push_back((peer, request));
        }
    }

    /// The requests that came since the last call, then what is due at the vehicle's time
    /// `now` (`armed`: the vehicle is armed, and might be flying).
    pub fn serve(&mut self, store: &mut dyn LogStore, armed: bool, now: SimTime, out: &mut Outbox) {
        while let Some((peer, request)) = self.queue.pop_front() {
            self.take(peer, request, armed, store, out);
        }
        let ticks = self.due_ticks(now);
        if armed {
            return; // might be flying: a transfer waits
        }
        for _ in 0..ticks {
            match self.activity {
                Activity::Idle => break,
                Activity::Listing { .. } => self.send_entry(store, out),
                Activity::Sending { .. } => self.send_data(store, out),
            }
        }
    }

    /// How many ticks passed since the last call (at most `MAX_TICKS_PER_SERVE`); the first
    /// call, and the first after a reboot, start the clock.
    fn due_ticks(&mut self, now: SimTime) -> u64 {
        let restart = now.after_micros(TICK_US);
        let next = match self.next_tick {
            Some(next) if next <= restart => next,
            // The first call, or the vehicle's clock started again (a reboot).
            _ => restart,
        };
        self.next_tick = Some(next);
        if now < next {
            return 0;
        }
        let passed = 1 + now.micros_since(next) / TICK_US;
        self.next_tick = Some(next.after_micros(passed * TICK_US));
        passed.min(MAX_TICKS_PER_SERVE)
    }

    /// One request, as AP_Logger::handle_log_message takes it.
    fn take(
        &mut self,
        peer: Peer,
        request: Request,
        armed: bool,
        store: &mut dyn LogStore,
        out: &mut Outbox,
    ) {
        if armed {
            if !self.warned_armed {
                text(
                    out,
                    peer.link,
                    MavSeverity::MAV_SEVERITY_ERROR,
                    "Disarm for log download",
                );
                self.warned_armed = true;
            }
            return;
        }
        self.warned_armed = false;
        match request {
            Request::List { start, end } => self.list(peer.link, start, end, store, out),
            Request::Data { id, ofs, count } => self.data(peer.link, id, ofs, count, store, out),
            Request::Erase => store.erase(),
            Request::End => self.end_transfer(store),
        }
    }

    fn list(
        &mut self,
        link: LinkId,
        start: u16,
        end: u16,
        store: &mut dyn LogStore,
        out: &mut Outbox,
    ) {
        if self.activity.link().is_some() {
            in_progress(out, link);
            return;
        }
        let num_logs = store.count();
        let (next, last) = if num_logs == 0 {
            (0, 0)
        } else {
            (start.max(1), end.min(num_logs))
        };
        self.activity = Activity::Listing {
            link,
            next,
            last,
            num_logs,
        };
        self.send_entry(store, out);
    }

    fn data(
        &mut self,
        link: LinkId,
        id: u16,
        ofs: u32,
        count: u32,
        store: &mut dyn LogStore,
        out: &mut Outbox,
    ) {
        if let Some(sending) = self.activity.link() {
            if sending != link {
                in_progress(out, link);
            }
            return;
        }
        if id == 0 || id > store.count() {
            return;
        }
        let size = store.info(id).size;
        self.activity = Activity::Sending {
            link,
            id,
            offset: ofs,
            remaining: size.saturating_sub(ofs).min(count),
        };
        self.send_data(store, out);
    }

    /// The next LOG_ENTRY of a listing (handle_log_send_listing): an id past the logs, or a log
    /// of size 0, is sent as the closing entry 0.
    fn send_entry(&mut self, store: &mut dyn LogStore, out: &mut Outbox) {
        let Activity::Listing {
            link,
            mut next,
            mut last,
            num_logs,
        } = self.activity
        else {
            return;
        };
        if next > num_logs {
            next = 0;
        }
        let mut info = LogInfo::default();
        if next != 0 {
            info = store.info(next);
            if info.size == 0 {
                next = 0;
                info = LogInfo::default();
            }
        }
        if next == 0 {
            last = 0;
        }
        out.send(
            link,
            MavMessage::LOG_ENTRY(LOG_ENTRY_DATA {
                time_utc: info.time_utc,
                size: info.size,
                id: next,
                num_logs,
                last_log_num: last,
            }),
        );
        self.activity = if next == last {
            Activity::Idle
        } else {
            Activity::Listing {
                link,
                next: next + 1,
                last,
                num_logs,
            }
        };
    }

    /// Up to `DATA_PER_TICK` LOG_DATA of a transfer.
    fn send_data(&mut self, store: &mut dyn LogStore, out: &mut Outbox) {
        for _ in 0..DATA_PER_TICK {
            let Activity::Sending {
                link,
                id,
                offset,
                remaining,
            } = self.activity
            else {
                return;
            };
            let want = (remaining as usize).min(LOG_DATA_LEN);
            let mut data = [0u8; LOG_DATA_LEN];
            let n = match store.read(id, offset, &mut data[..want]) {
                Read::Bytes(n) => n.min(want),
                Read::NotReady => return,
                Read::Failed => 0,
            };
            data[n..].fill(0);
            out.send(
                link,
                MavMessage::LOG_DATA(LOG_DATA_DATA {
                    ofs: offset,
                    id,
                    count: n as u8,
                    data,
                }),
            );
            let remaining = remaining - n as u32;
            if n < LOG_DATA_LEN || remaining == 0 {
                self.end_transfer(store);
            } else {
                self.activity = Activity::Sending {
                    link,
                    id,
                    offset: offset + n as u32,
                    remaining,
                };
            }
        }
    }

    fn end_transfer(&mut self, store: &mut dyn LogStore) {
        self.activity = Activity::Idle;
        store.end_transfer();
    }
}

/// Another link's listing or transfer is under way.
fn in_progress(out: &mut Outbox, link: LinkId) {
    text(
        out,
        link,
        MavSeverity::MAV_SEVERITY_INFO,
        "Log download in progress",
    );
}

/// A STATUSTEXT to the link that asked (ArduPilot's `link.send_text`).
fn text(out: &mut Outbox, link: LinkId, severity: MavSeverity, text: &str) {
    out.send(
        link,
        MavMessage::STATUSTEXT(STATUSTEXT_DATA {
            severity,
            text: text.into(),
            id: 0,
            chunk_seq: 0,
        }),
    );
}

#[cfg(test)]
mod tests;
