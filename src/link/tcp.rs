//! TCP endpoints: `--listen tcp:` accepts clients (at most `MAX_TCP_CLIENTS`), a link each;
//! every client has a reader task (stream → frames) and a writer task (a bounded queue).

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::mpsc;

use crate::mavlink::codec::FrameSplitter;
use crate::mavlink::{LinkId, LinkInfo};

use super::CHANNEL;
use super::inbound::Inbound;

/// TCP clients at most (per listening address); further connections are closed at once.
const MAX_TCP_CLIENTS: u64 = 64;

/// A client's outgoing queue.
pub(super) struct Peer {
    writer: mpsc::Sender<Vec<u8>>,
}

impl Peer {
    pub fn new(writer: mpsc::Sender<Vec<u8>>) -> Self {
        Peer { writer }
    }

    /// A full queue (a client that does not read) drops, never stalls the loop.
    pub fn send(&self, bytes: Vec<u8>) {
        let _ = self.writer.try_send(bytes);
    }
}

/// Link ids for TCP clients, shared by every listener: from 2³², apart from UDP's.
#[derive(Clone)]
pub(super) struct LinkIds(Arc<AtomicU64>);

impl Default for LinkIds {
    fn default() -> Self {
        LinkIds(Arc::new(AtomicU64::new(1 << 32)))
    }
}

impl LinkIds {
    fn next(&self) -> LinkId {
        LinkId(self.0.fetch_add(1, Ordering::Relaxed))
    }
}

/// `--listen tcp:addr`: binds, then accepts on a task of its own. Returns the address bound
/// (port 0 becomes the port the system chose).
pub(super) async fn listen(
    addr: SocketAddr,
    trusted: bool,
    ids: &LinkIds,
    tx: &mpsc::Sender<Inbound>,
) -> std::io::Result<SocketAddr> {
    let listener = TcpListener::bind(addr)
        .await
        .map_err(|e| super::cannot_listen(e, "tcp", addr))?;
    let local = listener.local_addr().unwrap_or(addr);
    tracing::info!("listening on tcp:{local}");
    let (tx, ids) = (tx.clone(), ids.clone());
    let open = Arc::new(AtomicU64::new(0));
    tokio::spawn(async move {
        loop {
            let (stream, from) = match listener.accept().await {
                Ok(c) => c,
                Err(e) => {
                    // e.g. out of file descriptors: wait rather than spin.
                    tracing::warn!("tcp accept: {e}");
                    tokio::time::sleep(Duration::from_millis(100)).await;
                    continue;
                }
            };
            if open.load(Ordering::Relaxed) >= MAX_TCP_CLIENTS {
                tracing::warn!("tcp client {from} refused: {MAX_TCP_CLIENTS} connected");
                continue; // dropping the stream closes it
            }
            let _ = stream.set_nodelay(true);
            let link = ids.next();
            tracing::info!("tcp client {from}");
            let info = LinkInfo {
                loopback: from.ip().is_loopback(),
                trusted,
            };
            spawn_client(link, info, stream, tx.clone(), open.clone());
        }
    });
    Ok(local)
}

fn spawn_client(
    link: LinkId,
    info: LinkInfo,
    stream: TcpStream,
    tx: mpsc::Sender<Inbound>,
    open: Arc<AtomicU64>,
) {
    open.fetch_add(1, Ordering::Relaxed);
    let (mut reader, mut writer) = stream.into_split();
    let (out_tx, mut out_rx) = mpsc::channel::<Vec<u8>>(CHANNEL);
    tokio::spawn(async move {
        while let Some(mut bytes) = out_rx.recv().await {
            // Whatever else is queued goes in the same write.
            while let Ok(more) = out_rx.try_recv() {
                bytes.extend_from_slice(&more);
            }
            if writer.write_all(&bytes).await.is_err() {
                break;
            }
        }
    });
    tokio::spawn(async move {
        let open_msg = Inbound::TcpOpen {
            link,
            writer: out_tx,
            info,
        };
        if tx.send(open_msg).await.is_err() {
            return;
        }
        let mut splitter = FrameSplitter::default();
        let mut buf = vec![0u8; 4096];
        loop {
            match reader.read(&mut buf).await {
                Ok(0) | Err(_) => break,
                Ok(n) => {
                    let frames = splitter.push(&buf[..n]);
                    if frames.is_empty() {
                        continue;
                    }
                    if tx.send(Inbound::TcpData { link, frames }).await.is_err() {
                        return;
                    }
                }
            }
        }
        let _ = tx.send(Inbound::TcpClosed { link }).await;
        open.fetch_sub(1, Ordering::Relaxed);
    });
}
