//! A stream's thread: at each frame time of the camera's rate (wall clock), it asks the link
//! loop for the state through its `Feed`, renders the snapshot, encodes it, sends its packets
//! to every destination and, while capturing, writes it to the MP4. A frame whose snapshot has
//! not come within a frame period, or whose time has passed while the last one was being made,
//! is skipped: the stream keeps its rate and the simulation never waits.

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::StreamKind;
use super::capture::Capture;
use super::encoder::{AccessUnit, H264};
use super::rtp::{RtpStream, rtp_time};
use crate::camera::{Image, Renderer, Snapshot};

/// What a stream's thread and the link loop share.
#[derive(Default)]
pub(super) struct Feed {
    /// Raised by the thread when it wants the state; lowered by the loop when it leaves one.
    wanted: AtomicBool,
    slot: Mutex<Option<Snapshot>>,
    stop: AtomicBool,
    force_key: AtomicBool,
    capture: Mutex<Option<Capture>>,
    sent: AtomicU64,
    skipped: AtomicU64,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panicked holder left plain data behind: still usable.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Feed {
    pub fn wants(&self) -> bool {
        self.wanted.load(Ordering::Acquire)
    }

    /// The loop's side: `snapshot` left in the slot if this stream asked for one. The thread
    /// is not woken: a thread the loop wakes may preempt the loop on its core and hold it
    /// there for a whole frame while the other core idles (measured on Linux 6.18: the
    /// loop runnable 4.4 ms behind a frame, an ACK p95 of 2.5 ms). The thread looks instead.
    pub fn offer(&self, snapshot: &Snapshot) {
        if self.wanted.swap(false, Ordering::AcqRel) {
            *lock(&self.slot) = Some(snapshot.clone());
        }
    }

    /// The thread's side: asks, then looks for the snapshot every `LOOK_EVERY`, at most
    /// `patience`.
    fn ask(&self, patience: Duration) -> Option<Snapshot> {
        let asked = Instant::now();
        *lock(&self.slot) = None;
        self.wanted.store(true, Ordering::Release);
        loop {
            std::thread::sleep(LOOK_EVERY);
            if let Some(snapshot) = lock(&self.slot).take() {
                return Some(snapshot);
            }
            if self.stop.load(Ordering::Acquire) || asked.elapsed() >= patience {
                self.wanted.store(false, Ordering::Release);
                return None;
            }
        }
    }

    pub fn force_key_frame(&self) {
        self.force_key.store(true, Ordering::Release);
    }

    pub fn capture(&self) -> MutexGuard<'_, Option<Capture>> {
        lock(&self.capture)
    }

    /// Frames sent, frames skipped.
    pub fn counts(&self) -> (u64, u64) {
        (
            self.sent.load(Ordering::Relaxed),
            self.skipped.load(Ordering::Relaxed),
        )
    }
}

/// How often a stream's thread looks for the snapshot it asked for (the link loop turns at
/// least every 2.5 ms of wall time at speedup 1, continuously faster).
const LOOK_EVERY: Duration = Duration::from_micros(250);

/// A UDP socket per destination, connected to it.
pub(super) fn sockets(destinations: &[SocketAddr]) -> std::io::Result<Vec<UdpSocket>> {
    destinations
        .iter()
        .map(|d| {
            let local: SocketAddr = if d.is_ipv4() {
                ([0, 0, 0, 0], 0).into()
            } else {
                (std::net::Ipv6Addr::UNSPECIFIED, 0).into()
            };
            let socket = UdpSocket::bind(local)?;
            socket.connect(d)?;
            Ok(socket)
        })
        .collect()
}

/// A stream's thread, and its feed.
pub(super) struct Worker {
    pub feed: Arc<Feed>,
    thread: Option<JoinHandle<()>>,
}

/// What a stream's thread owns.
struct Stream {
    renderer: Renderer,
    encoder: H264,
    sockets: Vec<UdpSocket>,
    rtp: RtpStream,
    feed: Arc<Feed>,
    image: Image,
    unit: AccessUnit,
}

impl Worker {
    pub fn spawn(
        kind: StreamKind,
        renderer: Renderer,
        encoder: H264,
        sockets: Vec<UdpSocket>,
    ) -> Result<Self, String> {
        let feed = Arc::<Feed>::default();
        let config = *renderer.config();
        let stream = Stream {
            image: Image::new(config.width_px, config.height_px),
            renderer,
            encoder,
            sockets,
            rtp: RtpStream::random(),
            feed: Arc::clone(&feed),
            unit: AccessUnit::default(),
        };
        let period = Duration::from_secs_f64(1.0 / config.fps);
        let thread = std::thread::Builder::new()
            .name(format!("video-{}", kind.name().to_lowercase()))
            .spawn(move || {
                yield_to_the_simulation();
                stream.run(period)
            })
            .map_err(|e| format!("the {} stream's thread: {e}", kind.name()))?;
        Ok(Self {
            feed,
            thread: Some(thread),
        })
    }

    /// Stops the thread and waits for it (at most a frame's work).
    pub fn stop(&mut self) {
        self.feed.stop.store(true, Ordering::Release);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// How much nicer than the simulation a video thread is (Linux nice values are per thread):
/// on a busy machine the scheduler then runs the simulation loop and the links first, so the
/// video costs them little (its frames are skipped instead).
const VIDEO_NICENESS: i32 = 5;

/// Lowers the calling thread's priority by `VIDEO_NICENESS` (where the OS allows it).
fn yield_to_the_simulation() {
    #[cfg(target_os = "linux")]
    {
        let tid = rustix::thread::gettid();
        let now = rustix::process::getpriority_process(Some(tid)).unwrap_or(0);
        if let Err(e) = rustix::process::setpriority_process(Some(tid), now + VIDEO_NICENESS) {
            tracing::debug!("video: the thread's priority stays: {e}");
        }
    }
}

impl Stream {
    fn run(mut self, period: Duration) {
        let start = Instant::now();
        let origin = rand::random::<u32>();
        let mut frame: u32 = 0;
        while !self.feed.stop.load(Ordering::Acquire) {
            let due = start + period * frame;
            if let Some(wait) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
            match self.feed.ask(period) {
                Some(snapshot) => {
                    let at = due.duration_since(start);
                    self.frame(&snapshot, at, rtp_time(origin, at));
                }
                None => {
                    self.feed.skipped.fetch_add(1, Ordering::Relaxed);
                }
            }
            // The next frame time still ahead; those passed while this one was made are skipped.
            let late = Instant::now().duration_since(start).as_nanos() / period.as_nanos().max(1);
            let next = (late as u32).max(frame + 1);
            self.feed
                .skipped
                .fetch_add(u64::from(next - frame - 1), Ordering::Relaxed);
            frame = next;
        }
    }

    /// One frame: rendered, encoded, sent, captured.
    fn frame(&mut self, snapshot: &Snapshot, at: Duration, timestamp: u32) {
        self.renderer.render_into(snapshot, &mut self.image);
        let capturing = {
            let capture = self.feed.capture();
            capture.as_ref().map(Capture::waits_for_key)
        };
        if self.feed.force_key.swap(false, Ordering::AcqRel) || capturing == Some(true) {
            self.encoder.force_key_frame();
        }
        if let Err(e) = self.encoder.encode(&self.image, at, &mut self.unit) {
            tracing::warn!("video: {e}");
        }
        if self.unit.annex_b.is_empty() {
            self.feed.skipped.fetch_add(1, Ordering::Relaxed);
            return;
        }
        for packet in self.rtp.packets(&self.unit.annex_b, timestamp) {
            for socket in &self.sockets {
                // Nobody listening (a refused port) or a full buffer loses this packet only.
                let _ = socket.send(&packet);
            }
        }
        if capturing.is_some()
            && let Some(c) = self.feed.capture().as_mut()
        {
            c.add(&self.unit, at);
        }
        self.feed.sent.fetch_add(1, Ordering::Relaxed);
    }
}
