//! UDP endpoints: `--out` targets (an ephemeral socket that sends first and answers whoever
//! replies) and `--listen udp:` sockets (a peer per source address heard).

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use tokio::net::UdpSocket;
use tokio::sync::mpsc;

use super::inbound::Inbound;

/// A UDP peer heard on a listening socket is forgotten after this much silence.
const PEER_TIMEOUT: Duration = Duration::from_secs(10);

/// A bound socket.
pub(super) struct Socket {
    socket: Arc<UdpSocket>,
    /// Its peers may send unsigned frames while keyed (`--accept-unsigned`).
    pub trusted: bool,
}

impl Socket {
    /// For `--out addr`: a socket of its own, on loopback for a loopback target.
    pub async fn sending_to(addr: SocketAddr, trusted: bool) -> std::io::Result<Self> {
        let bind: SocketAddr = if addr.ip().is_loopback() {
            "127.0.0.1:0"
        } else {
            "0.0.0.0:0"
        }
        .parse()
        .expect("literal");
        Ok(Self::of(UdpSocket::bind(bind).await?, trusted))
    }

    /// `--listen udp:addr`.
    pub async fn listening(addr: SocketAddr, trusted: bool) -> std::io::Result<Self> {
        let socket = UdpSocket::bind(addr)
            .await
            .map_err(|e| super::cannot_listen(e, "udp", addr))?;
        Ok(Self::of(socket, trusted))
    }

    /// The address bound (port 0 becomes the port the system chose).
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    fn of(socket: UdpSocket, trusted: bool) -> Self {
        Socket {
            socket: Arc::new(socket),
            trusted,
        }
    }

    /// Every datagram, to the loop as socket `index`'s.
    pub fn spawn_reader(&self, index: usize, tx: mpsc::Sender<Inbound>) {
        let socket = self.socket.clone();
        tokio::spawn(async move {
            let mut buf = vec![0u8; 65_536];
            loop {
                match socket.recv_from(&mut buf).await {
                    Ok((n, from)) => {
                        let msg = Inbound::Datagram {
                            socket: index,
                            from,
                            data: buf[..n].to_vec(),
                        };
                        if tx.send(msg).await.is_err() {
                            return;
                        }
                    }
                    // ICMP port unreachable from a peer that went away: keep listening.
                    Err(_) => tokio::time::sleep(Duration::from_millis(1)).await,
                }
            }
        });
    }
}

/// A peer's address and the socket that reaches it.
pub(super) struct Peer {
    socket: Arc<UdpSocket>,
    addr: SocketAddr,
    /// A `--out` target: never forgotten.
    fixed: bool,
    last: Instant,
}

impl Peer {
    pub fn new(socket: &Socket, addr: SocketAddr, fixed: bool) -> Self {
        Peer {
            socket: socket.socket.clone(),
            addr,
            fixed,
            last: Instant::now(),
        }
    }

    /// Non-blocking: a full socket buffer drops the datagram, never stalls the loop.
    pub fn send(&self, bytes: &[u8]) {
        let _ = self.socket.try_send_to(bytes, self.addr);
    }

    pub fn heard(&mut self, now: Instant) {
        self.last = now;
    }

    /// A source heard, silent for longer than the timeout at `now`.
    pub fn is_silent(&self, now: Instant) -> bool {
        !self.fixed && now.saturating_duration_since(self.last) > PEER_TIMEOUT
    }
}
