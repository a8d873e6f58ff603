//! The only socket code: UDP and TCP endpoints, the peer table, fan-out, and the real-time loop
//! that paces the simulation and hands frames to the sans-IO MAVLink core.
//!
//! Untrusted input is bounded everywhere: channels have fixed capacity (a full one drops),
//! a stream buffer is capped in `codec`, and each loop turn handles a bounded number of frames
//! before the simulation steps again, so a flood slows nothing but itself.
//!
//! The rooms: `endpoint` (what the command line names), `udp` and `tcp` (an endpoint kind
//! each: binding, reader and writer tasks, how a peer is reached), `inbound` (what those tasks
//! send the loop), `peers` (the link table: what arrives delivered to the core, what the core
//! queued fanned out, silent peers forgotten), `pacer` (simulated time against the wall
//! clock), `persist` (the state folder: restored, saved, a failed save told to the GCS),
//! `physics` (ArduPilot's JSON physics: a lockstep loop of its own, one reply per servo packet),
//! `video` (the live streams started, fed a snapshot when they ask, a recording's flight.mp4),
//! `camera` and `photos` (the camera component's edge: photos rendered and written by a worker
//! thread, video capture handed to the live video's MP4 writer, the photos folder's free space).
//! `start` restores and binds (its `StartReport` is the banner's), `Link::run` below is the
//! loop; each part of a turn is a method of `Running`. An endpoint of a new kind is a file of
//! its own, bound in `bind` (which adds its `Bound` line to the report), with an `Inbound`
//! variant if it hears anything.

mod camera;
mod endpoint;
mod inbound;
mod pacer;
mod peers;
mod persist;
mod photos;
pub mod physics;
mod tcp;
mod udp;
mod video;

pub use camera::VideoCaptureSink;
pub use endpoint::{Bound, Direction, Endpoint, Speedup};
pub use persist::{KeyOrigin, Restored, SAVE_WARNING_EVERY};

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use tokio::sync::mpsc;

use crate::log_files::{LOGS_DIR, VehicleLogs};
use crate::mavlink::CameraSetup;
use crate::mavlink::MavlinkVehicle;
use crate::mavlink::codec::Frame;
use crate::record::{EndReason, Plan as RecordPlan, Recorder};
use crate::sim::SimVehicle;
use crate::vehicle::Severity;

use inbound::Inbound;
use pacer::Pacer;
use peers::Peers;
use persist::FailedSaves;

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

    pub fn is_requested(&self) -> bool {
        self.requested.load(std::sync::atomic::Ordering::SeqCst)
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
    /// Where the DataFlash logs go (the state folder's `logs/`).
    pub logs_dir: Option<std::path::PathBuf>,
    /// Where the camera's photos go (the state folder's `photos/`; a recording's own
    /// `photos/` while recording). None: photos are refused.
    pub photos_dir: Option<std::path::PathBuf>,
    /// Set to end the run cleanly.
    pub stop: Arc<Stop>,
    /// The training session's end ends the run (`--exit-at-end`, for scripts); otherwise the
    /// debrief is written and the vehicle runs on until stopped.
    pub exit_at_end: bool,
    /// The live video streams (`--video`, `--thermal`); none: no video.
    pub video: crate::video::VideoPlan,
}

/// The photos' folder, in the state folder and in a recording's.
pub const PHOTOS_DIR: &str = "photos";

/// Frames handled per loop turn before the simulation steps again.
const FRAMES_PER_TURN: usize = 2000;
/// Capacity of every channel: endpoint tasks → loop, loop → each TCP writer.
const CHANNEL: usize = 4096;
/// How often silent UDP peers are looked for (and the achieved speedup logged).
const AGEING_PERIOD: Duration = Duration::from_secs(1);

/// What the start found and bound, for the start-up banner.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StartReport {
    /// Every endpoint bound, in the order bound: the `--out` targets, then each `--listen`.
    pub endpoints: Vec<Bound>,
    /// What the state folder gave back.
    pub restored: Restored,
}

/// A vehicle with its state restored and its links up, not yet running.
pub struct Link {
    running: Running,
    rx: mpsc::Receiver<Inbound>,
    options: RunOptions,
    report: StartReport,
}

/// Restores the state folder, binds every endpoint and starts the recording (only once every
/// link is up, so a failed start leaves no folder).
pub async fn start(
    mut vehicle: SimVehicle,
    options: RunOptions,
    recording: Option<RecordPlan>,
) -> std::io::Result<Link> {
    let mut core = MavlinkVehicle::new(options.unix_epoch_us);
    let restored = persist::restore(&options, &mut core, &mut vehicle)?;
    let (tx, rx) = mpsc::channel::<Inbound>(CHANNEL);
    let (peers, mut endpoints) = bind(&options, &mut core, tx).await?;
    // The state folder's logs, and the session's too.
    let log_dirs = options.logs_dir.iter().cloned();
    let log_dirs = log_dirs.chain(recording.as_ref().map(|plan| plan.dir.join(LOGS_DIR)));
    let logs = VehicleLogs::new(log_dirs.collect(), &vehicle);
    let photos_dir = match &recording {
        Some(plan) => Some(plan.dir.join(PHOTOS_DIR)),
        None => options.photos_dir.clone(),
    };
    // Every link is up: only now does a recording start (a failed start leaves no folder).
    let recorder = match recording {
        Some(plan) => Some(
            Recorder::create(&plan.dir, plan.task, &mut vehicle, plan.clock)
                .map_err(std::io::Error::other)?,
        ),
        None => None,
    };
    // After the recording: a training task brings its site (what the camera films).
    let (video, video_lines) = video::start(&options.video, &vehicle)?;
    let video = video.map(Arc::new);
    endpoints.extend(video_lines);
    if let Some(r) = &recorder {
        video::start_capture(video.as_deref(), r.dir());
    }
    // The camera component announces the streams that run, and records the aiming one on
    // request into the photos' folder.
    let sink = video::capture_sink(video.as_ref(), photos_dir.clone());
    core.set_camera(CameraSetup {
        streams: video.as_deref().map(video::announced).unwrap_or_default(),
        video_capture: sink.is_some(),
    });
    let camera = camera::CameraEdge::start(photos_dir, sink)?;
    camera.measure_storage(&mut core);
    Ok(Link {
        running: Running {
            core,
            vehicle,
            peers,
            recorder,
            logs,
            camera,
            failed_saves: FailedSaves::default(),
            video,
        },
        rx,
        options,
        report: StartReport {
            endpoints,
            restored,
        },
    })
}

/// `start`, then `Link::run` with nothing said.
pub async fn run(
    vehicle: SimVehicle,
    options: RunOptions,
    recording: Option<RecordPlan>,
) -> std::io::Result<EndReason> {
    start(vehicle, options, recording)
        .await?
        .run(&mut |_| {})
        .await
}

impl Link {
    pub fn report(&self) -> &StartReport {
        &self.report
    }

    /// Runs the vehicle until it is stopped (`options.stop`) or shut down over MAVLink; with a
    /// recording, also when rebooted, and at the training session's end with `exit_at_end`.
    /// Without it the session's end writes the debrief and the vehicle runs on, unrecorded. A
    /// recorder sees every frame in and out and every physics step; `say` hears (a line each)
    /// where its debrief went.
    pub async fn run(self, say: &mut dyn FnMut(&str)) -> std::io::Result<EndReason> {
        let Link {
            mut running,
            mut rx,
            options,
            ..
        } = self;
        let mut pacer = Pacer::new(
            Speedup::from_param(running.vehicle.config().sim.speedup),
            Instant::now(),
            running.vehicle.time(),
        );
        running.core.set_wall_speedup(pacer.speedup().expected());
        let mut last_ageing = Instant::now();
        let end = loop {
            running.take_arrived(&mut rx);
            running.advance(&mut pacer);
            running.feed_video();
            running.send_telemetry();
            running.save(&options);
            match running.end_or_reboot(&options.stop) {
                Some(EndReason::SessionOver) if !options.exit_at_end => {
                    running.close_recording(EndReason::SessionOver, say);
                    say(KEEPS_RUNNING);
                }
                Some(end) => break end,
                None => {}
            }
            if last_ageing.elapsed() > AGEING_PERIOD {
                last_ageing = Instant::now();
                running.age(&pacer);
            }
            running.wait(&mut rx, &pacer, &options.stop).await;
        };
        running.finish(end, say).await;
        Ok(end)
    }
}

/// What the console hears when a training session is over and the vehicle runs on.
const KEEPS_RUNNING: &str = "The vehicle keeps running, disarmed and no longer recorded: \
     Ctrl-C to exit (--exit-at-end exits when the session is over)";

/// Binds every endpoint: the `--out` targets, then each `--listen`, in order; each one bound
/// is a line of the banner. `tx` goes to their tasks only, so the loop's channel closes when
/// they all end.
async fn bind(
    options: &RunOptions,
    core: &mut MavlinkVehicle,
    tx: mpsc::Sender<Inbound>,
) -> std::io::Result<(Peers, Vec<Bound>)> {
    let trusted = |e: Endpoint| options.accept_unsigned.contains(&e);
    let mavlink = |direction, address: String, trusted: bool| Bound {
        carries: "MAVLink",
        direction,
        address,
        note: if trusted {
            "unsigned accepted (--accept-unsigned)".into()
        } else {
            String::new()
        },
    };
    let mut peers = Peers::default();
    let mut bound = Vec::new();
    for addr in &options.outs {
        let trusted = trusted(Endpoint::Udp(*addr));
        let socket = udp::Socket::sending_to(*addr, trusted).await?;
        let index = peers.add_socket(socket, &tx);
        let (link, info) = peers.add_udp(index, *addr, true);
        core.add_link_with(link, info);
        tracing::info!("sending to udp:{addr}");
        bound.push(mavlink(Direction::SendsTo, format!("udp:{addr}"), trusted));
    }
    let tcp_ids = tcp::LinkIds::default();
    for endpoint in &options.listens {
        let trusted = trusted(*endpoint);
        let local = match *endpoint {
            Endpoint::Udp(addr) => {
                let socket = udp::Socket::listening(addr, trusted).await?;
                let local = Endpoint::Udp(socket.local_addr().unwrap_or(addr));
                peers.add_socket(socket, &tx);
                tracing::info!("listening on {local}");
                local
            }
            Endpoint::Tcp(addr) => Endpoint::Tcp(tcp::listen(addr, trusted, &tcp_ids, &tx).await?),
        };
        bound.push(mavlink(Direction::ListensOn, local.to_string(), trusted));
    }
    Ok((peers, bound))
}

fn cannot_listen(e: std::io::Error, kind: &str, addr: SocketAddr) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("cannot listen on {kind}:{addr}: {e}"))
}

/// The loop's state between turns.
struct Running {
    core: MavlinkVehicle,
    vehicle: SimVehicle,
    peers: Peers,
    recorder: Option<Recorder>,
    failed_saves: FailedSaves,
    logs: VehicleLogs,
    /// The live video's streams, if any (they run on threads of their own; shared with the
    /// camera's video-capture sink).
    video: Option<Arc<crate::video::Video>>,
    camera: camera::CameraEdge,
}

impl Running {
    /// The one inbound path: to the core, into the tlog, and the replies out at once.
    fn inbound(&mut self, msg: Inbound) {
        let frames = self.peers.deliver(msg, &mut self.core, &mut self.vehicle);
        self.record(&frames);
        self.flush();
    }

    /// Frames that came in, into the tlog.
    fn record(&mut self, frames: &[Frame]) {
        if let Some(r) = self.recorder.as_mut() {
            for f in frames {
                r.frame(&f.raw, self.vehicle.time());
            }
        }
    }

    /// The camera's requests carried out and its photos reported, then everything queued out.
    fn flush(&mut self) {
        let sysid = self.vehicle.autopilot().sysid();
        self.camera.serve(&mut self.core, sysid);
        let now = self.vehicle.time();
        self.peers.flush(&mut self.core, &mut self.recorder, now);
    }

    /// 1. The frames that have arrived, at most `FRAMES_PER_TURN`.
    fn take_arrived(&mut self, rx: &mut mpsc::Receiver<Inbound>) {
        for _ in 0..FRAMES_PER_TURN {
            let Ok(msg) = rx.try_recv() else { break };
            self.inbound(msg);
        }
    }

    /// 2. Simulated time catches up with the wall clock (or runs a turn flat out).
    fn advance(&mut self, pacer: &mut Pacer) {
        let wanted = Speedup::from_param(self.vehicle.config().sim.speedup);
        if pacer.follow(wanted, Instant::now(), self.vehicle.time()) {
            self.core.set_wall_speedup(wanted.expected());
        }
        let turn = pacer.turn(Instant::now(), self.vehicle.time());
        while self.vehicle.time() < turn.until {
            self.vehicle.step();
            self.logs.after_step(&self.vehicle);
            if let Some(r) = self.recorder.as_mut() {
                r.after_step(&mut self.vehicle);
            }
        }
        if turn.behind {
            pacer.restart(Instant::now(), self.vehicle.time());
        }
    }

    /// 2b. A snapshot for a video stream that asked for one (one flag's load otherwise).
    fn feed_video(&self) {
        video::feed(self.video.as_deref(), &self.vehicle);
    }

    /// The core's telemetry for the new time and the log protocol's answers, out; the logs
    /// and the recorder's files flushed.
    fn send_telemetry(&mut self) {
        let unix_us = crate::wall_clock::unix_micros();
        self.core
            .set_wall_clock(unix_us, self.vehicle.autopilot().sysid());
        self.core.poll(&mut self.vehicle);
        self.core.serve_logs(self.logs.store(), &self.vehicle);
        let busy = self.core.log_transfer_busy();
        self.logs
            .after_turn(&self.vehicle, self.core.mission_items(), busy);
        self.flush();
        if let Some(r) = self.recorder.as_mut() {
            r.flush();
        }
    }

    /// What changed, saved in the state folder.
    fn save(&mut self, options: &RunOptions) {
        persist::save(
            options,
            &mut self.core,
            &mut self.vehicle,
            &mut self.failed_saves,
            Instant::now(),
        );
    }

    /// 3. Why the run ends, if it does; a reboot without a recording replaces the vehicle.
    fn end_or_reboot(&mut self, stop: &Stop) -> Option<EndReason> {
        if stop.is_requested() {
            return Some(EndReason::Signal);
        }
        if self.core.take_shutdown_request() {
            return Some(EndReason::Shutdown);
        }
        if self.recorder.as_ref().is_some_and(Recorder::is_over) {
            return Some(EndReason::SessionOver);
        }
        if self.core.take_reboot_request() {
            if self.recorder.is_some() {
                // The recorded session ends with the vehicle's power.
                return Some(EndReason::Reboot);
            }
            match self.vehicle.rebooted() {
                Ok(v) => {
                    self.logs.restart(&self.vehicle, &v);
                    self.vehicle = v;
                    self.core.install_mission(&mut self.vehicle);
                    tracing::info!("rebooted");
                }
                Err(e) => tracing::warn!("reboot failed, keeping the running vehicle: {e}"),
            }
        }
        None
    }

    /// Silent UDP peers forgotten; the achieved speedup logged.
    fn age(&mut self, pacer: &Pacer) {
        let (sim, wall) = pacer.progress(Instant::now(), self.vehicle.time());
        tracing::debug!(
            "simulated {sim:.1} s in {wall:.1} s wall ({:.0}x)",
            sim / wall.max(1e-9)
        );
        self.peers.forget_silent(Instant::now(), &mut self.core);
        self.camera.measure_storage(&mut self.core);
    }

    /// 4. Waits for the next step, a frame (handled at once) or a stop.
    async fn wait(&mut self, rx: &mut mpsc::Receiver<Inbound>, pacer: &Pacer, stop: &Stop) {
        let Some(step) = pacer.wait(self.vehicle.config().sim.step_us) else {
            tokio::task::yield_now().await;
            return;
        };
        tokio::select! {
            msg = rx.recv() => {
                if let Some(msg) = msg {
                    self.inbound(msg);
                }
            }
            _ = tokio::time::sleep(step) => {}
            _ = stop.notify.notified() => {}
        }
    }

    /// The recording closed with its debrief written; the GCS and `say` hear where it is.
    fn close_recording(&mut self, end: EndReason, say: &mut dyn FnMut(&str)) {
        let Some(r) = self.recorder.take() else {
            return;
        };
        video::stop_capture(self.video.as_deref());
        let dir = std::path::absolute(r.dir()).unwrap_or_else(|_| r.dir().to_path_buf());
        let headline = match end {
            EndReason::SessionOver => "Training session over",
            _ => "Session recorded",
        };
        let (gcs, console) = match r.finish(&self.vehicle, end) {
            Ok(page) => (
                format!("{headline}: debrief in {}", dir.display()),
                format!("{headline} ({}): debrief {}", end.word(), page.display()),
            ),
            Err(e) => {
                let text = format!("{headline}: debrief not written: {e}");
                tracing::error!("{}: {text}", dir.display());
                (text.clone(), format!("{}: {text}", dir.display()))
            }
        };
        self.vehicle.autopilot_mut().notify(Severity::Notice, gcs);
        self.core.poll(&mut self.vehicle);
        self.flush();
        say(&console);
    }

    /// A clean end: a recording closed (the operator hears where its debrief is), the last
    /// frames given time to leave.
    async fn finish(mut self, end: EndReason, say: &mut dyn FnMut(&str)) {
        self.logs.finish(&self.vehicle);
        self.close_recording(end, say);
        // The TCP writers are tasks of this runtime: give them a moment to send the last frames.
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}
