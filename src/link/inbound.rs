//! What the endpoint tasks hand the loop, over one bounded channel. A new kind of endpoint adds
//! a variant here and an arm in `Peers::deliver`; the loop itself does not change.

use std::net::SocketAddr;

use tokio::sync::mpsc;

use crate::mavlink::codec::Frame;
use crate::mavlink::{LinkId, LinkInfo};

pub(super) enum Inbound {
    /// A datagram on UDP socket `socket` (its index in the peer table).
    Datagram {
        socket: usize,
        from: SocketAddr,
        data: Vec<u8>,
    },
    /// A TCP client connected: its link, its outgoing queue.
    TcpOpen {
        link: LinkId,
        writer: mpsc::Sender<Vec<u8>>,
        info: LinkInfo,
    },
    TcpData {
        link: LinkId,
        frames: Vec<Frame>,
    },
    TcpClosed {
        link: LinkId,
    },
}
