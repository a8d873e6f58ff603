//! TIMESYNC: a request (tc1 = 0) is answered with our clock in ns and the request's ts1.

use crate::mavlink::dialect::{MavMessage, TIMESYNC_DATA};
use crate::mavlink::outbox::{Outbox, Peer};
use crate::sim::SimTime;

/// Answers a TIMESYNC request; a reply (tc1 ≠ 0) is not ours to answer.
pub fn answer(peer: Peer, t: &TIMESYNC_DATA, now: SimTime, out: &mut Outbox) {
    if t.tc1 != 0 {
        return;
    }
    let reply = MavMessage::TIMESYNC(TIMESYNC_DATA {
        tc1: (now.as_micros() * 1000) as i64,
        ts1: t.ts1,
        target_system: peer.system,
        target_component: peer.component,
    });
    out.send(peer.link, reply);
}
