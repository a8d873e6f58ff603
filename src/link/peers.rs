//! The peer table: one MAVLink link (`LinkId`) per fixed `--out` target, UDP source heard or
//! TCP client; where each link's bytes go; the fan-out of what the core queued; and the
//! forgetting of UDP sources that went silent.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::time::Instant;

use tokio::sync::mpsc;

use crate::mavlink::codec::{Frame, split_datagram};
use crate::mavlink::{LinkId, LinkInfo, MavlinkVehicle};
use crate::record::Recorder;
use crate::sim::SimVehicle;
use crate::time::SimTime;

use super::inbound::Inbound;
use super::tcp;
use super::udp;

/// UDP peers (over all sockets) at most; datagrams from further new addresses are ignored.
const MAX_UDP_PEERS: usize = 64;

/// Largest datagram the vehicle sends: frames to one UDP peer are packed up to this size
/// (every client here reads several frames from one datagram), keeping syscalls few.
const DATAGRAM_MAX: usize = 1200;

/// Where a link's bytes go.
pub(super) enum Peer {
    Udp(udp::Peer),
    Tcp(tcp::Peer),
}

impl Peer {
    /// Never blocks: a full socket buffer or queue drops, never stalls the loop.
    fn send(&self, bytes: Vec<u8>) {
        match self {
            Peer::Udp(p) => p.send(&bytes),
            Peer::Tcp(p) => p.send(bytes),
        }
    }
}

#[derive(Default)]
pub(super) struct Peers {
    links: HashMap<LinkId, Peer>,
    /// The UDP sockets, by the index their datagrams carry.
    sockets: Vec<udp::Socket>,
    /// UDP links by (socket, peer address): the fixed targets and the sources heard.
    udp_links: HashMap<(usize, SocketAddr), LinkId>,
    /// The last UDP link id given (TCP ids are counted apart, from 2³², by the accept tasks).
    last_udp_link: u64,
}

impl Peers {
    /// A bound UDP socket, its datagrams read into `tx`; its index.
    pub fn add_socket(&mut self, socket: udp::Socket, tx: &mpsc::Sender<Inbound>) -> usize {
        let index = self.sockets.len();
        socket.spawn_reader(index, tx.clone());
        self.sockets.push(socket);
        index
    }

    /// A UDP peer at `addr` through socket `index` (`fixed`: a `--out` target, never forgotten);
    /// the new link and what the core is told of it.
    pub fn add_udp(&mut self, index: usize, addr: SocketAddr, fixed: bool) -> (LinkId, LinkInfo) {
        self.last_udp_link += 1;
        let link = LinkId(self.last_udp_link);
        let socket = &self.sockets[index];
        self.udp_links.insert((index, addr), link);
        self.links
            .insert(link, Peer::Udp(udp::Peer::new(socket, addr, fixed)));
        let info = LinkInfo {
            loopback: addr.ip().is_loopback(),
            trusted: socket.trusted,
        };
        (link, info)
    }

    /// The link of a datagram from `from` on socket `index`, a new one when the datagram held a
    /// frame (`valid`) and there is room: a flood of garbage or of spoofed sources cannot grow
    /// the table. None: the datagram is ignored.
    fn udp_link(
        &mut self,
        index: usize,
        from: SocketAddr,
        valid: bool,
        core: &mut MavlinkVehicle,
    ) -> Option<LinkId> {
        let link = match self.udp_links.get(&(index, from)) {
            Some(link) => *link,
            None if !valid || self.udp_links.len() >= MAX_UDP_PEERS => return None,
            None => {
                let (link, info) = self.add_udp(index, from, false);
                core.add_link_with(link, info);
                link
            }
        };
        if let Some(Peer::Udp(p)) = self.links.get_mut(&link) {
            p.heard(Instant::now());
        }
        Some(link)
    }

    /// Hands `msg` to the core, links in and out of the table; the frames it held, for the tlog.
    pub fn deliver(
        &mut self,
        msg: Inbound,
        core: &mut MavlinkVehicle,
        vehicle: &mut SimVehicle,
    ) -> Vec<Frame> {
        let (link, frames) = match msg {
            Inbound::Datagram { socket, from, data } => {
                let frames = split_datagram(&data);
                match self.udp_link(socket, from, !frames.is_empty(), core) {
                    Some(link) => (link, frames),
                    None => return Vec::new(),
                }
            }
            Inbound::TcpOpen { link, writer, info } => {
                self.links.insert(link, Peer::Tcp(tcp::Peer::new(writer)));
                core.add_link_with(link, info);
                return Vec::new();
            }
            Inbound::TcpData { link, frames } => (link, frames),
            Inbound::TcpClosed { link } => {
                self.remove(link);
                core.remove_link(link);
                return Vec::new();
            }
        };
        for frame in &frames {
            core.handle(link, frame, vehicle);
        }
        frames
    }

    fn remove(&mut self, link: LinkId) {
        self.links.remove(&link);
        self.udp_links.retain(|_, l| *l != link);
    }

    /// Forgets the UDP sources silent for too long (at `now`), in the core too.
    pub fn forget_silent(&mut self, now: Instant, core: &mut MavlinkVehicle) {
        let stale: Vec<LinkId> = self
            .links
            .iter()
            .filter(|(_, p)| matches!(p, Peer::Udp(u) if u.is_silent(now)))
            .map(|(l, _)| *l)
            .collect();
        for link in stale {
            self.remove(link);
            core.remove_link(link);
        }
    }

    /// Sends what the core queued (each frame into the tlog as well), packed per link.
    pub fn flush(&self, core: &mut MavlinkVehicle, recorder: &mut Option<Recorder>, now: SimTime) {
        let mut pending: Vec<(LinkId, Vec<u8>)> = Vec::new();
        for out in core.take_outgoing() {
            if let Some(r) = recorder.as_mut() {
                r.frame(&out.bytes, now);
            }
            // Only onto the link's last datagram: frames leave in the order they were made (a
            // signed frame that overtook an older one would be refused as a replay).
            match pending.iter_mut().rev().find(|(l, _)| *l == out.link) {
                Some((_, b)) if b.len() + out.bytes.len() <= DATAGRAM_MAX => {
                    b.extend_from_slice(&out.bytes)
                }
                _ => pending.push((out.link, out.bytes)),
            }
        }
        for (link, bytes) in pending {
            if let Some(peer) = self.links.get(&link) {
                peer.send(bytes);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mavlink::codec::encode;
    use crate::mavlink::dialect::{HEARTBEAT_DATA, MavMessage};
    use crate::vehicle::GeoPoint;
    use std::time::Duration;

    fn vehicle() -> SimVehicle {
        let origin = GeoPoint {
            lat_deg: -35.0,
            lon_deg: 149.0,
            alt_m: 584.0,
        };
        SimVehicle::new(
            vec![crate::builtin::DEFAULT_PARAMS.into()],
            None,
            origin,
            0.0,
        )
        .unwrap()
    }

    fn heartbeat() -> Vec<u8> {
        encode(
            255,
            190,
            0,
            &MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()),
        )
    }

    fn from(port: u16) -> SocketAddr {
        SocketAddr::from(([127, 0, 0, 1], port))
    }

    fn datagram(port: u16, data: Vec<u8>) -> Inbound {
        Inbound::Datagram {
            socket: 0,
            from: from(port),
            data,
        }
    }

    /// A table with one listening socket (trusted or not) and one fixed `--out` peer.
    async fn table(trusted: bool) -> (Peers, MavlinkVehicle, mpsc::Receiver<Inbound>) {
        let (tx, rx) = mpsc::channel(4);
        let mut peers = Peers::default();
        let socket = udp::Socket::listening(from(0), trusted).await.unwrap();
        assert_eq!(peers.add_socket(socket, &tx), 0);
        let mut core = MavlinkVehicle::new(0);
        let (link, info) = peers.add_udp(0, from(9), true);
        assert_eq!(link, LinkId(1));
        assert!(info.loopback && info.trusted == trusted);
        core.add_link_with(link, info);
        (peers, core, rx)
    }

    #[tokio::test]
    async fn a_new_source_needs_a_frame_and_room_in_the_table() {
        let (mut peers, mut core, _rx) = table(false).await;
        let mut v = vehicle();
        // Garbage from a new address: nothing delivered, no link made.
        assert!(
            peers
                .deliver(datagram(1000, vec![0xAB; 40]), &mut core, &mut v)
                .is_empty()
        );
        assert_eq!(peers.udp_links.len(), 1);
        // A heartbeat: a link of its own, the frame delivered.
        assert_eq!(
            peers
                .deliver(datagram(1000, heartbeat()), &mut core, &mut v)
                .len(),
            1
        );
        assert_eq!(peers.udp_links.get(&(0, from(1000))), Some(&LinkId(2)));
        // Then garbage from a known source is still that link's (it splits into no frames).
        assert!(
            peers
                .deliver(datagram(1000, vec![0xAB; 40]), &mut core, &mut v)
                .is_empty()
        );
        // Up to MAX_UDP_PEERS in all (the fixed one counts), then new sources are ignored.
        for port in 1001..1100 {
            peers.deliver(datagram(port, heartbeat()), &mut core, &mut v);
        }
        assert_eq!(peers.udp_links.len(), MAX_UDP_PEERS);
        assert_eq!(peers.links.len(), MAX_UDP_PEERS);
        assert!(
            peers
                .deliver(datagram(2000, heartbeat()), &mut core, &mut v)
                .is_empty()
        );
        assert!(!peers.udp_links.contains_key(&(0, from(2000))));
    }

    #[tokio::test]
    async fn silent_sources_are_forgotten_and_fixed_targets_kept() {
        let (mut peers, mut core, _rx) = table(true).await;
        let mut v = vehicle();
        peers.deliver(datagram(1000, heartbeat()), &mut core, &mut v);
        assert_eq!(peers.links.len(), 2);
        peers.forget_silent(Instant::now() + Duration::from_secs(9), &mut core);
        assert_eq!(peers.links.len(), 2);
        peers.forget_silent(Instant::now() + Duration::from_secs(11), &mut core);
        assert_eq!(peers.links.len(), 1);
        assert!(peers.links.contains_key(&LinkId(1)));
        assert_eq!(peers.udp_links.len(), 1);
        // Heard again: a new link (ids are never reused).
        peers.deliver(datagram(1000, heartbeat()), &mut core, &mut v);
        assert_eq!(peers.udp_links.get(&(0, from(1000))), Some(&LinkId(3)));
    }

    #[tokio::test]
    async fn tcp_clients_come_and_go() {
        let (mut peers, mut core, _rx) = table(false).await;
        let mut v = vehicle();
        let (writer, mut queued) = mpsc::channel(4);
        let link = LinkId(1 << 32);
        let info = LinkInfo {
            loopback: true,
            trusted: false,
        };
        let open = Inbound::TcpOpen { link, writer, info };
        assert!(peers.deliver(open, &mut core, &mut v).is_empty());
        let frames = split_datagram(&heartbeat());
        let data = Inbound::TcpData { link, frames };
        assert_eq!(peers.deliver(data, &mut core, &mut v).len(), 1);
        // The core answers a GCS heartbeat with nothing at once; queue one frame by hand.
        peers.links[&link].send(vec![1, 2, 3]);
        assert_eq!(queued.try_recv().unwrap(), vec![1, 2, 3]);
        assert!(
            peers
                .deliver(Inbound::TcpClosed { link }, &mut core, &mut v)
                .is_empty()
        );
        assert!(!peers.links.contains_key(&link));
    }

    #[tokio::test]
    async fn what_the_core_queued_leaves_packed_in_datagrams_in_order() {
        let (mut peers, mut core, _rx) = table(false).await;
        let gcs = std::net::UdpSocket::bind(from(0)).unwrap();
        gcs.set_read_timeout(Some(Duration::from_millis(200)))
            .unwrap();
        let (link, info) = peers.add_udp(0, gcs.local_addr().unwrap(), true);
        core.add_link_with(link, info);
        let mut v = vehicle();
        // Two seconds of telemetry queued, polled every 10 ms, then one flush.
        while v.time().as_micros() < 2_000_000 {
            v.step();
            if v.time().as_micros().is_multiple_of(10_000) {
                core.poll(&mut v);
            }
        }
        // Let the runtime see the socket writable (as the loop's waits do), or sends would drop.
        tokio::time::sleep(Duration::from_millis(5)).await;
        peers.flush(&mut core, &mut None, v.time());
        let mut buf = [0u8; 65_536];
        let mut sizes = Vec::new();
        let mut sequence = Vec::new();
        while let Ok(n) = gcs.recv(&mut buf) {
            let frames = split_datagram(&buf[..n]);
            assert_eq!(
                frames.iter().map(|f| f.raw.len()).sum::<usize>(),
                n,
                "whole frames"
            );
            sequence.extend(frames.iter().map(|f| f.raw[4]));
            sizes.push(n);
        }
        assert!(sizes.len() > 2, "{sizes:?}");
        assert!(sizes.iter().all(|n| *n <= DATAGRAM_MAX), "{sizes:?}");
        // Packed: each datagram but the last is too full to take the next frame whole.
        assert!(
            sizes[..sizes.len() - 1]
                .iter()
                .all(|n| *n > DATAGRAM_MAX - 280),
            "{sizes:?}"
        );
        for w in sequence.windows(2) {
            assert_eq!(w[1], w[0].wrapping_add(1), "in the order made");
        }
    }
}
