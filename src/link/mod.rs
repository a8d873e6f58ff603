//! The only socket code: UDP and TCP endpoints, the peer table, fan-out, and the real-time loop
//! that paces the simulation and hands frames to the sans-IO MAVLink core.
//!
//! Untrusted input is bounded everywhere: channels have fixed capacity (a full one drops),
//! a stream buffer is capped in `codec`, and each loop turn handles a bounded number of frames
//! before the simulation steps again, so a flood slows nothing but itself.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, UdpSocket};
use tokio::sync::mpsc;

use crate::files::{write_atomically, write_private};
use crate::mavlink::codec::{Frame, FrameSplitter, split_datagram};
use crate::mavlink::{LinkId, LinkInfo, MavlinkVehicle};
use crate::record::{EndReason, Plan as RecordPlan, Recorder};
use crate::sim::SimVehicle;
use crate::time::SimTime;
use crate::vehicle::Severity;

/// A request to stop the vehicle cleanly (Ctrl-C, SIGTERM), from any task.
#[derive(Debug, Default)]
pub struct Stop {
    requested: std::sync::atomic::AtomicBool,
    notify: tokio::sync::Notify,
}

impl Stop {
    pub fn request(&self) {
        self.requested
            .store(true, std::sync::atomic::Ordering::SeqCst);
        // Stores a permit if the loop is not waiting: it wakes at its next wait.
        self.notify.notify_one();
    }

    fn is_requested(&self) -> bool {
        self.requested.load(std::sync::atomic::Ordering::SeqCst)
    }
}

/// Where to send or listen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Endpoint {
    Udp(SocketAddr),
    Tcp(SocketAddr),
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Endpoint::Udp(a) => write!(f, "udp:{a}"),
            Endpoint::Tcp(a) => write!(f, "tcp:{a}"),
        }
    }
}

impl std::str::FromStr for Endpoint {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (kind, addr) = s
            .split_once(':')
            .ok_or_else(|| format!("`{s}`: expected udp:HOST:PORT or tcp:HOST:PORT"))?;
        let addr: SocketAddr = addr.parse().map_err(|e| format!("`{s}`: {e}"))?;
        match kind {
            "udp" => Ok(Endpoint::Udp(addr)),
            "tcp" => Ok(Endpoint::Tcp(addr)),
            _ => Err(format!("`{s}`: expected udp: or tcp:")),
        }
    }
}

/// Simulated seconds per wall second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Speedup {
    Factor(f64),
    Max,
}

impl Speedup {
    /// SIM_SPEEDUP's value for this speedup (0 = as fast as possible).
    pub fn as_param(self) -> f64 {
        match self {
            Speedup::Factor(f) => f,
            Speedup::Max => 0.0,
        }
    }

    /// The speedup to plan telemetry with before one is measured (`max` is measured each second).
    fn expected(self) -> f64 {
        match self {
            Speedup::Factor(f) => f,
            Speedup::Max => 1000.0,
        }
    }

    fn from_param(x: f64) -> Self {
        if x > 0.0 {
            Speedup::Factor(x)
        } else {
            Speedup::Max
        }
    }
}

impl std::str::FromStr for Speedup {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "max" {
            return Ok(Speedup::Max);
        }
        match s.parse::<f64>() {
            Ok(f) if f.is_finite() && f > 0.0 && f <= 100_000.0 => Ok(Speedup::Factor(f)),
            _ => Err(format!("`{s}`: a factor in (0, 100000] or `max`")),
        }
    }
}

pub struct RunOptions {
    /// UDP targets the vehicle sends to first.
    pub outs: Vec<SocketAddr>,
    pub listens: Vec<Endpoint>,
    /// Wall-clock Unix time at simulated zero, µs.
    pub unix_epoch_us: u64,
    /// A signing key to start with (`--signing-key`), persisted like one set over MAVLink.
    pub signing_key: Option<[u8; 32]>,
    /// Endpoints (of `outs` and `listens`) whose peers may send unsigned frames while keyed.
    pub accept_unsigned: Vec<Endpoint>,
    /// Where the signing key and timestamp persist (mode 0600).
    pub signing_file: Option<std::path::PathBuf>,
    /// Set to end the run cleanly.
    pub stop: Arc<Stop>,
}

/// Whether signing is (or will be at start) on: a key given, or one stored.
pub fn signing_configured(options: &RunOptions) -> bool {
    options.signing_key.is_some() || options.signing_file.as_ref().is_some_and(|f| f.exists())
}

/// A UDP peer heard on a listening socket is forgotten after this much silence.
const PEER_TIMEOUT: Duration = Duration::from_secs(10);
/// UDP peers (over all sockets) at most; datagrams from further new addresses are ignored.
const MAX_UDP_PEERS: usize = 64;
/// TCP clients at most; further connections are closed at once.
const MAX_TCP_CLIENTS: u64 = 64;
/// Frames handled per loop turn before the simulation steps again.
const FRAMES_PER_TURN: usize = 2000;
/// Longest stretch of simulated time stepped in one turn, µs (keeps the loop responsive).
const MAX_SIM_PER_TURN_US: u64 = 20_000;
const CHANNEL: usize = 4096;

enum Inbound {
    Datagram {
        socket: usize,
        from: SocketAddr,
        data: Vec<u8>,
    },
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

enum Peer {
    Udp {
        socket: usize,
        addr: SocketAddr,
        fixed: bool,
        last: Instant,
    },
    Tcp {
        writer: mpsc::Sender<Vec<u8>>,
    },
}

/// Runs the vehicle until it is stopped (`options.stop`), shut down over MAVLink, or, when
/// recording, its training session is over or it is rebooted. A recorder sees every frame in
/// and out and every physics step, and is finished (its debrief written) at the end.
pub async fn run(
    mut vehicle: SimVehicle,
    options: RunOptions,
    recording: Option<RecordPlan>,
) -> std::io::Result<EndReason> {
    let (tx, mut rx) = mpsc::channel::<Inbound>(CHANNEL);
    let mut sockets: Vec<Arc<UdpSocket>> = Vec::new();
    let mut core = MavlinkVehicle::new(options.unix_epoch_us);
    if let Some(file) = &options.signing_file
        && file.exists()
    {
        // A key from an earlier run: a file that cannot be read stops the start, since running
        // unsigned would silently open the vehicle.
        let text = std::fs::read_to_string(file)
            .map_err(|e| std::io::Error::other(format!("{}: cannot read: {e}", file.display())))?;
        core.restore_signing(&text)
            .map_err(|e| std::io::Error::other(format!("{}: {e}", file.display())))?;
        tracing::info!("{}: signing key restored", file.display());
    }
    if let Some(key) = options.signing_key {
        core.provision_key(key);
    }
    let trusted = |e: Endpoint| options.accept_unsigned.contains(&e);
    let mut trusted_sockets: std::collections::HashSet<usize> = Default::default();
    if let Some(file) = vehicle.mission_file()
        && file.exists()
    {
        // A mission from an earlier run; one that cannot be read is reported and ignored.
        match std::fs::read_to_string(&file)
            .map_err(|e| e.to_string())
            .and_then(|text| core.restore_mission(&text, &mut vehicle))
        {
            Ok(n) => tracing::info!("{}: mission of {n} items restored", file.display()),
            Err(e) => tracing::warn!("{}: mission not restored: {e}", file.display()),
        }
    }
    let mut peers: HashMap<LinkId, Peer> = HashMap::new();
    let mut udp_links: HashMap<(usize, SocketAddr), LinkId> = HashMap::new();
    let mut next_link = 0u64;
    let mut new_link = || {
        next_link += 1;
        LinkId(next_link)
    };

    for addr in &options.outs {
        let bind: SocketAddr = if addr.ip().is_loopback() {
            "127.0.0.1:0"
        } else {
            "0.0.0.0:0"
        }
        .parse()
        .expect("literal");
        let socket = Arc::new(UdpSocket::bind(bind).await?);
        let index = sockets.len();
        sockets.push(socket.clone());
        spawn_udp_reader(index, socket, tx.clone());
        if trusted(Endpoint::Udp(*addr)) {
            trusted_sockets.insert(index);
        }
        let link = new_link();
        udp_links.insert((index, *addr), link);
        peers.insert(
            link,
            Peer::Udp {
                socket: index,
                addr: *addr,
                fixed: true,
                last: Instant::now(),
            },
        );
        core.add_link_with(
            link,
            LinkInfo {
                loopback: addr.ip().is_loopback(),
                trusted: trusted_sockets.contains(&index),
            },
        );
        tracing::info!("sending to udp:{addr}");
    }
    let tcp_ids = Arc::new(std::sync::atomic::AtomicU64::new(1 << 32));
    for endpoint in &options.listens {
        match *endpoint {
            Endpoint::Udp(addr) => {
                let socket = Arc::new(
                    UdpSocket::bind(addr)
                        .await
                        .map_err(|e| with_addr(e, "udp", addr))?,
                );
                let index = sockets.len();
                sockets.push(socket.clone());
                spawn_udp_reader(index, socket, tx.clone());
                if trusted(Endpoint::Udp(addr)) {
                    trusted_sockets.insert(index);
                }
                tracing::info!("listening on udp:{addr}");
            }
            Endpoint::Tcp(addr) => {
                let listener = TcpListener::bind(addr)
                    .await
                    .map_err(|e| with_addr(e, "tcp", addr))?;
                tracing::info!("listening on tcp:{addr}");
                let (tx, ids) = (tx.clone(), tcp_ids.clone());
                let open = Arc::new(std::sync::atomic::AtomicU64::new(0));
                let listener_trusted = trusted(Endpoint::Tcp(addr));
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
                        if open.load(std::sync::atomic::Ordering::Relaxed) >= MAX_TCP_CLIENTS {
                            tracing::warn!(
                                "tcp client {from} refused: {MAX_TCP_CLIENTS} connected"
                            );
                            continue; // dropping the stream closes it
                        }
                        let _ = stream.set_nodelay(true);
                        let link = LinkId(ids.fetch_add(1, std::sync::atomic::Ordering::Relaxed));
                        tracing::info!("tcp client {from}");
                        let info = LinkInfo {
                            loopback: from.ip().is_loopback(),
                            trusted: listener_trusted,
                        };
                        spawn_tcp_client(link, info, stream, tx.clone(), open.clone());
                    }
                });
            }
        }
    }
    drop(tx);

    // Every link is up: only now does a recording start (a failed start leaves no folder).
    let mut recorder = match recording {
        Some(plan) => Some(
            Recorder::create(&plan.dir, plan.task, &mut vehicle, plan.clock)
                .map_err(std::io::Error::other)?,
        ),
        None => None,
    };

    let mut wall0 = Instant::now();
    let mut sim0 = vehicle.time();
    let mut speedup = Speedup::from_param(vehicle.config().sim.speedup);
    core.set_wall_speedup(speedup.expected());
    let mut last_aging = Instant::now();
    let end = loop {
        // 1. Frames that have arrived (bounded per turn).
        let mut handled = 0;
        while handled < FRAMES_PER_TURN {
            let Ok(msg) = rx.try_recv() else { break };
            handled += 1;
            let frames = handle_inbound(
                msg,
                &mut core,
                &mut vehicle,
                &mut peers,
                &mut udp_links,
                &mut new_link,
                &trusted_sockets,
            );
            record_frames(&mut recorder, &frames, vehicle.time());
            flush(&mut core, &peers, &sockets, &mut recorder, vehicle.time());
        }

        // 2. Simulated time catches up with the wall clock (or runs flat out). SIM_SPEEDUP
        //    may change at any time: time is then measured afresh from here.
        let wanted = Speedup::from_param(vehicle.config().sim.speedup);
        if wanted != speedup {
            speedup = wanted;
            wall0 = Instant::now();
            sim0 = vehicle.time();
            core.set_wall_speedup(speedup.expected());
        }
        let target = match speedup {
            Speedup::Factor(f) => {
                sim0.after_micros((wall0.elapsed().as_secs_f64() * f * 1e6) as u64)
            }
            Speedup::Max => vehicle.time().after_micros(MAX_SIM_PER_TURN_US),
        };
        let limit = vehicle.time().after_micros(MAX_SIM_PER_TURN_US);
        while vehicle.time() < target.min(limit) {
            vehicle.step();
            if let Some(r) = recorder.as_mut() {
                r.after_step(&mut vehicle);
            }
        }
        if matches!(speedup, Speedup::Factor(_)) && target > limit {
            // Falling behind: do not try to catch up in a burst later.
            wall0 = Instant::now();
            sim0 = vehicle.time();
        }
        let unix_us = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_micros() as u64);
        core.set_wall_clock(unix_us, vehicle.autopilot().sysid());
        core.poll(&mut vehicle);
        flush(&mut core, &peers, &sockets, &mut recorder, vehicle.time());
        if let Some(r) = recorder.as_mut() {
            r.flush();
        }

        // 3. Housekeeping: persistence, reboot, silent UDP peers.
        if let Some(stored) = core.take_signing_to_persist()
            && let Some(file) = &options.signing_file
        {
            let result = match stored {
                Some(text) => write_private(file, &text),
                None if file.exists() => std::fs::remove_file(file),
                None => Ok(()),
            };
            if let Err(e) = result {
                tracing::warn!("{}: cannot save the signing key: {e}", file.display());
            }
        }
        if let Some((file, text)) = vehicle.take_param_overlay()
            && let Err(e) = write_atomically(&file, &text)
        {
            tracing::warn!("{}: cannot save parameters: {e}", file.display());
        }
        if let Some(text) = core.take_mission_to_persist()
            && let Some(file) = vehicle.mission_file()
            && let Err(e) = write_atomically(&file, &text)
        {
            tracing::warn!("{}: cannot save the mission: {e}", file.display());
        }
        if options.stop.is_requested() {
            break EndReason::Signal;
        }
        if core.take_shutdown_request() {
            break EndReason::Shutdown;
        }
        if recorder.as_ref().is_some_and(Recorder::is_over) {
            break EndReason::SessionOver;
        }
        if core.take_reboot_request() {
            if recorder.is_some() {
                // The recorded session ends with the vehicle's power.
                break EndReason::Reboot;
            }
            match vehicle.rebooted() {
                Ok(v) => {
                    vehicle = v;
                    core.install_mission(&mut vehicle);
                    tracing::info!("rebooted");
                }
                Err(e) => tracing::warn!("reboot failed, keeping the running vehicle: {e}"),
            }
        }
        if last_aging.elapsed() > Duration::from_secs(1) {
            last_aging = Instant::now();
            let wall = wall0.elapsed().as_secs_f64();
            let sim = vehicle.time().micros_since(sim0) as f64 * 1e-6;
            tracing::debug!(
                "simulated {sim:.1} s in {wall:.1} s wall ({:.0}x)",
                sim / wall.max(1e-9)
            );
            let stale: Vec<LinkId> = peers
                .iter()
                .filter(|(_, p)| matches!(p, Peer::Udp { fixed: false, last, .. } if last.elapsed() > PEER_TIMEOUT))
                .map(|(l, _)| *l)
                .collect();
            for link in stale {
                peers.remove(&link);
                udp_links.retain(|_, l| *l != link);
                core.remove_link(link);
            }
        }

        // 4. Wait for the next step or the next frame.
        match speedup {
            Speedup::Max => tokio::task::yield_now().await,
            Speedup::Factor(f) => {
                let step = Duration::from_micros(vehicle.config().sim.step_us)
                    .div_f64(f)
                    .max(Duration::from_micros(200));
                tokio::select! {
                    msg = rx.recv() => {
                        if let Some(msg) = msg {
                            let frames = handle_inbound(msg, &mut core, &mut vehicle, &mut peers, &mut udp_links, &mut new_link, &trusted_sockets);
                            record_frames(&mut recorder, &frames, vehicle.time());
                            flush(&mut core, &peers, &sockets, &mut recorder, vehicle.time());
                        }
                    }
                    _ = tokio::time::sleep(step) => {}
                    _ = options.stop.notify.notified() => {}
                }
            }
        }
    };

    // A clean end: the operator hears why, the record is closed and its debrief written.
    if recorder.is_some() {
        let text = match end {
            EndReason::SessionOver => "Training session over: writing the debrief",
            _ => "Session recorded: writing the debrief",
        };
        vehicle.autopilot_mut().notify(Severity::Notice, text);
    }
    core.poll(&mut vehicle);
    flush(&mut core, &peers, &sockets, &mut recorder, vehicle.time());
    if let Some(r) = recorder.take() {
        let dir = r.dir().to_path_buf();
        match r.finish(&vehicle, end) {
            Ok(page) => tracing::info!(
                "session recorded in {}: debrief {}",
                dir.display(),
                page.display()
            ),
            Err(e) => tracing::error!("{}: debrief not written: {e}", dir.display()),
        }
    }
    // The TCP writers are tasks of this runtime: give them a moment to send the last frames.
    tokio::time::sleep(Duration::from_millis(200)).await;
    Ok(end)
}

/// Frames that came in, into the tlog.
fn record_frames(recorder: &mut Option<Recorder>, frames: &[Frame], now: SimTime) {
    if let Some(r) = recorder.as_mut() {
        for f in frames {
            r.frame(&f.raw, now);
        }
    }
}

fn with_addr(e: std::io::Error, kind: &str, addr: SocketAddr) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("cannot listen on {kind}:{addr}: {e}"))
}

fn handle_inbound(
    msg: Inbound,
    core: &mut MavlinkVehicle,
    vehicle: &mut SimVehicle,
    peers: &mut HashMap<LinkId, Peer>,
    udp_links: &mut HashMap<(usize, SocketAddr), LinkId>,
    new_link: &mut impl FnMut() -> LinkId,
    trusted_sockets: &std::collections::HashSet<usize>,
) -> Vec<Frame> {
    match msg {
        Inbound::Datagram { socket, from, data } => {
            let frames = split_datagram(&data);
            let link = match udp_links.get(&(socket, from)) {
                Some(link) => *link,
                // A new peer needs a valid frame, and there is room for only so many: a flood of
                // garbage or of spoofed sources cannot grow the peer table.
                None if frames.is_empty() || udp_links.len() >= MAX_UDP_PEERS => return Vec::new(),
                None => {
                    let link = new_link();
                    udp_links.insert((socket, from), link);
                    let last = Instant::now();
                    peers.insert(
                        link,
                        Peer::Udp {
                            socket,
                            addr: from,
                            fixed: false,
                            last,
                        },
                    );
                    core.add_link_with(
                        link,
                        LinkInfo {
                            loopback: from.ip().is_loopback(),
                            trusted: trusted_sockets.contains(&socket),
                        },
                    );
                    link
                }
            };
            if let Some(Peer::Udp { last, .. }) = peers.get_mut(&link) {
                *last = Instant::now();
            }
            for frame in &frames {
                core.handle(link, frame, vehicle);
            }
            frames
        }
        Inbound::TcpOpen { link, writer, info } => {
            peers.insert(link, Peer::Tcp { writer });
            core.add_link_with(link, info);
            Vec::new()
        }
        Inbound::TcpData { link, frames } => {
            for frame in &frames {
                core.handle(link, frame, vehicle);
            }
            frames
        }
        Inbound::TcpClosed { link } => {
            peers.remove(&link);
            core.remove_link(link);
            Vec::new()
        }
    }
}

/// Largest datagram the vehicle sends: frames to one UDP peer are packed up to this size
/// (every client here reads several frames from one datagram), keeping syscalls few.
const DATAGRAM_MAX: usize = 1200;

fn flush(
    core: &mut MavlinkVehicle,
    peers: &HashMap<LinkId, Peer>,
    sockets: &[Arc<UdpSocket>],
    recorder: &mut Option<Recorder>,
    now: SimTime,
) {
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
        match peers.get(&link) {
            Some(Peer::Udp { socket, addr, .. }) => {
                // Non-blocking: a full socket buffer drops the datagram, never stalls the loop.
                let _ = sockets[*socket].try_send_to(&bytes, *addr);
            }
            Some(Peer::Tcp { writer }) => {
                // A full queue (a client that does not read) drops, never stalls the loop.
                let _ = writer.try_send(bytes);
            }
            None => {}
        }
    }
}

fn spawn_udp_reader(index: usize, socket: Arc<UdpSocket>, tx: mpsc::Sender<Inbound>) {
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

fn spawn_tcp_client(
    link: LinkId,
    info: LinkInfo,
    stream: tokio::net::TcpStream,
    tx: mpsc::Sender<Inbound>,
    open: Arc<std::sync::atomic::AtomicU64>,
) {
    open.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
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
        if tx
            .send(Inbound::TcpOpen {
                link,
                writer: out_tx,
                info,
            })
            .await
            .is_err()
        {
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
        open.fetch_sub(1, std::sync::atomic::Ordering::Relaxed);
    });
}
