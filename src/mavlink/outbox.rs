//! What the microservices hand the endpoint to send, and who they answer. A service never
//! encodes a frame: it queues messages in an `Outbox` (to one link or to all, from one of our
//! components), and the endpoint numbers, signs and queues the frames in that order
//! (`endpoint::wire`). An outbox lives for one `handle` or `poll` call.

use crate::mavlink::dialect::{MavMessage, MavResult};
use crate::vehicle::Severity;

/// A peer: one UDP address or TCP connection, named by the I/O layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct LinkId(pub u64);

/// Who sent a frame: the link it came on, its system and component ids.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Peer {
    pub link: LinkId,
    pub system: u8,
    pub component: u8,
}

impl Peer {
    /// (system, component), as replies address their target.
    pub fn ids(&self) -> (u8, u8) {
        (self.system, self.component)
    }
}

/// Where a queued message goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum To {
    Link(LinkId),
    /// Every link, in link order.
    All,
}

/// A queued message.
// Nearly every item is a message: boxing it would cost an allocation each.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum Body {
    Message(MavMessage),
    /// A COMMAND_ACK for `command`, which the dialect may not define (see
    /// `codec::encode_command_ack`), addressed to `target`.
    CommandAck {
        command: u16,
        result: MavResult,
        target: (u8, u8),
    },
    /// A STATUSTEXT for every GCS, cut into chunks when it is long.
    Text(Severity, String),
}

/// One queued message: where, from which of our components, what.
#[derive(Clone, Debug)]
pub struct Sent {
    pub to: To,
    pub component: u8,
    pub body: Body,
}

/// Messages from one of our components (system `sysid`), in the order they are to go out.
#[derive(Debug)]
pub struct Outbox {
    sysid: u8,
    component: u8,
    items: Vec<Sent>,
}

impl Outbox {
    pub fn new(sysid: u8, component: u8) -> Self {
        Self {
            sysid,
            component,
            items: Vec::new(),
        }
    }

    /// Our system id as it was when this call began (a PARAM_SET of SYSID_THISMAV answers
    /// from the old one).
    pub fn sysid(&self) -> u8 {
        self.sysid
    }

    /// An empty outbox of the same system for `component` (append it to send its messages).
    pub fn with_component(&self, component: u8) -> Self {
        Self::new(self.sysid, component)
    }

    /// An empty outbox from the same component, for what must wait behind a reply (append it
    /// after the reply).
    pub fn later(&self) -> Self {
        Self::new(self.sysid, self.component)
    }

    /// Its messages, after those already queued.
    pub fn append(&mut self, later: Outbox) {
        self.items.extend(later.items);
    }

    pub fn send(&mut self, link: LinkId, msg: MavMessage) {
        self.push(To::Link(link), Body::Message(msg));
    }

    pub fn broadcast(&mut self, msg: MavMessage) {
        self.push(To::All, Body::Message(msg));
    }

    /// A STATUSTEXT to every link.
    pub fn text(&mut self, severity: Severity, text: impl Into<String>) {
        self.push(To::All, Body::Text(severity, text.into()));
    }

    /// The COMMAND_ACK for `command` from `to`.
    pub fn command_ack(&mut self, to: Peer, command: u16, result: MavResult) {
        let target = to.ids();
        self.push(
            To::Link(to.link),
            Body::CommandAck {
                command,
                result,
                target,
            },
        );
    }

    pub fn into_items(self) -> Vec<Sent> {
        self.items
    }

    fn push(&mut self, to: To, body: Body) {
        let component = self.component;
        self.items.push(Sent {
            to,
            component,
            body,
        });
    }
}
