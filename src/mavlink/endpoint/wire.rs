//! Where outboxes become bytes: each message encoded as MAVLink 2 with its link's next sequence
//! number, signed on the way (the one place frames are queued, so nothing leaves unsigned while
//! keyed), long STATUSTEXTs cut into chunks, and at most `MAX_FRAMES` frames waiting between two
//! `take`s (beyond it, what is sent is dropped).

use std::collections::BTreeMap;

use crate::mavlink::codec::{encode, encode_command_ack};
use crate::mavlink::dialect::*;
use crate::mavlink::outbox::{Body, LinkId, Outbox, Sent, To};
use crate::mavlink::services::signing::{LinkInfo, SigningService};
use crate::sim::SimTime;
use crate::vehicle::Severity;

/// At most this many outgoing frames queued between polls.
const MAX_FRAMES: usize = 4096;
/// A long STATUSTEXT is cut into at most this many 50-character chunks.
const MAX_STATUSTEXT_CHUNKS: usize = 4;

/// Bytes for one link.
#[derive(Clone, Debug)]
pub struct Outgoing {
    pub link: LinkId,
    pub bytes: Vec<u8>,
}

/// What the endpoint keeps of a link.
#[derive(Debug, Default)]
pub(super) struct Link {
    /// The next frame's sequence number.
    sequence: u8,
    pub(super) last_heard: Option<SimTime>,
    pub(super) info: LinkInfo,
}

pub(super) type Links = BTreeMap<LinkId, Link>;

#[derive(Debug, Default)]
pub(super) struct Wire {
    frames: Vec<Outgoing>,
    /// The id of the last STATUSTEXT sent in chunks.
    statustext_id: u16,
}

impl Wire {
    pub(super) fn take(&mut self) -> Vec<Outgoing> {
        std::mem::take(&mut self.frames)
    }

    /// Encodes, numbers and signs everything in `out`, in its order.
    pub(super) fn send(&mut self, out: Outbox, links: &mut Links, signing: &mut SigningService) {
        let sysid = out.sysid();
        for Sent {
            to,
            component,
            body,
        } in out.into_items()
        {
            match body {
                Body::Message(m) => {
                    self.to(to, links, signing, |seq| encode(sysid, component, seq, &m));
                }
                Body::CommandAck {
                    command,
                    result,
                    target,
                } => {
                    let ack = command_ack(result, target);
                    self.to(to, links, signing, |seq| {
                        encode_command_ack(sysid, component, seq, command, &ack)
                    });
                }
                Body::Text(severity, text) => {
                    for m in self.status_texts(severity, &text) {
                        self.to(to, links, signing, |seq| encode(sysid, component, seq, &m));
                    }
                }
            }
        }
    }

    /// One frame (built with the link's sequence number) to `to`.
    fn to(
        &mut self,
        to: To,
        links: &mut Links,
        signing: &mut SigningService,
        frame: impl Fn(u8) -> Vec<u8>,
    ) {
        match to {
            To::Link(link) => self.push(link, links, signing, &frame),
            To::All => {
                let all: Vec<LinkId> = links.keys().copied().collect();
                for link in all {
                    self.push(link, links, signing, &frame);
                }
            }
        }
    }

    fn push(
        &mut self,
        link: LinkId,
        links: &mut Links,
        signing: &mut SigningService,
        frame: impl Fn(u8) -> Vec<u8>,
    ) {
        if self.frames.len() >= MAX_FRAMES {
            return;
        }
        let Some(l) = links.get_mut(&link) else {
            return;
        };
        let seq = l.sequence;
        l.sequence = l.sequence.wrapping_add(1);
        let mut bytes = frame(seq);
        signing.sign(link, &mut bytes);
        self.frames.push(Outgoing { link, bytes });
    }

    /// A STATUSTEXT, or for a text over 50 characters up to four chunks sharing an id
    /// (MAVLink 2's STATUSTEXT.id); a GCS that does not reassemble them still shows each part.
    fn status_texts(&mut self, severity: Severity, text: &str) -> Vec<MavMessage> {
        let severity = mav_severity(severity);
        let t: String = text.chars().filter(|c| c.is_ascii()).collect();
        if t.len() <= 50 {
            return vec![statustext(severity, &t, 0, 0)];
        }
        self.statustext_id = self.statustext_id.wrapping_add(1).max(1);
        let id = self.statustext_id;
        t.as_bytes()
            .chunks(50)
            .take(MAX_STATUSTEXT_CHUNKS)
            .enumerate()
            .map(|(i, chunk)| {
                let chunk = std::str::from_utf8(chunk).unwrap_or("");
                statustext(severity, chunk, id, i as u8)
            })
            .collect()
    }
}

/// A COMMAND_ACK with a stand-in command (`encode_command_ack` writes the real id).
fn command_ack(result: MavResult, target: (u8, u8)) -> COMMAND_ACK_DATA {
    COMMAND_ACK_DATA {
        command: MavCmd::MAV_CMD_NAV_WAYPOINT,
        result,
        progress: 0,
        result_param2: 0,
        target_system: target.0,
        target_component: target.1,
    }
}

fn statustext(severity: MavSeverity, text: &str, id: u16, chunk_seq: u8) -> MavMessage {
    MavMessage::STATUSTEXT(STATUSTEXT_DATA {
        severity,
        text: text.into(),
        id,
        chunk_seq,
    })
}

fn mav_severity(severity: Severity) -> MavSeverity {
    match severity {
        Severity::Emergency => MavSeverity::MAV_SEVERITY_EMERGENCY,
        Severity::Critical => MavSeverity::MAV_SEVERITY_CRITICAL,
        Severity::Error => MavSeverity::MAV_SEVERITY_ERROR,
        Severity::Warning => MavSeverity::MAV_SEVERITY_WARNING,
        Severity::Notice => MavSeverity::MAV_SEVERITY_NOTICE,
        Severity::Info => MavSeverity::MAV_SEVERITY_INFO,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mavlink::codec::split_datagram;
    use crate::mavlink::identity::AUTOPILOT_COMPONENT;
    use mavlink::MessageData;

    fn links(ids: &[u64]) -> Links {
        ids.iter().map(|&i| (LinkId(i), Link::default())).collect()
    }

    /// (link, sequence, system, component, message id) of each frame.
    fn headers(frames: &[Outgoing]) -> Vec<(u64, u8, u8, u8, u32)> {
        frames
            .iter()
            .map(|o| {
                let f = &split_datagram(&o.bytes)[0];
                (
                    o.link.0,
                    o.bytes[4],
                    f.system_id,
                    f.component_id,
                    f.message_id,
                )
            })
            .collect()
    }

    #[test]
    fn frames_are_numbered_per_link_in_the_outbox_order() {
        let mut wire = Wire::default();
        let mut links = links(&[1, 2]);
        let mut signing = SigningService::default();
        let mut out = Outbox::new(7, AUTOPILOT_COMPONENT);
        out.send(LinkId(2), MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()));
        out.broadcast(MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()));
        let mut camera = out.with_component(100);
        camera.command_ack(
            crate::mavlink::outbox::Peer {
                link: LinkId(1),
                system: 255,
                component: 190,
            },
            50_000,
            MavResult::MAV_RESULT_ACCEPTED,
        );
        out.append(camera);
        out.send(LinkId(9), MavMessage::HEARTBEAT(HEARTBEAT_DATA::default())); // no such link
        wire.send(out, &mut links, &mut signing);
        assert_eq!(
            headers(&wire.take()),
            [
                (2, 0, 7, 1, 0),
                (1, 0, 7, 1, 0),
                (2, 1, 7, 1, 0),
                (1, 1, 7, 100, COMMAND_ACK_DATA::ID),
            ]
        );
        assert!(wire.take().is_empty());
    }

    #[test]
    fn a_long_text_goes_in_chunks_sharing_an_id_and_a_short_one_whole() {
        let mut wire = Wire::default();
        let mut links = links(&[1]);
        let mut signing = SigningService::default();
        let mut out = Outbox::new(1, AUTOPILOT_COMPONENT);
        out.text(Severity::Warning, "é".repeat(3) + &"x".repeat(260));
        out.text(Severity::Info, "short");
        wire.send(out, &mut links, &mut signing);
        let texts: Vec<STATUSTEXT_DATA> = wire
            .take()
            .iter()
            .map(|o| match split_datagram(&o.bytes)[0].message.clone() {
                Some(MavMessage::STATUSTEXT(s)) => s,
                other => panic!("{other:?}"),
            })
            .collect();
        // Non-ASCII dropped, then 260 characters: four chunks of 50 at most.
        assert_eq!(texts.len(), 5);
        assert!(texts[..4].iter().all(|t| t.id == 1));
        assert_eq!(
            texts[..4].iter().map(|t| t.chunk_seq).collect::<Vec<_>>(),
            [0, 1, 2, 3]
        );
        assert_eq!(texts[4].id, 0);
        assert_eq!(texts[4].severity, MavSeverity::MAV_SEVERITY_INFO);
    }

    #[test]
    fn at_most_max_frames_wait() {
        let mut wire = Wire::default();
        let mut links = links(&[1, 2]);
        let mut signing = SigningService::default();
        let mut out = Outbox::new(1, AUTOPILOT_COMPONENT);
        for _ in 0..MAX_FRAMES {
            out.broadcast(MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()));
        }
        wire.send(out, &mut links, &mut signing);
        assert_eq!(wire.take().len(), MAX_FRAMES);
    }
}
