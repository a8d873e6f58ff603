//! ArduPilot's JSON physics on a UDP socket: a lockstep loop of its own. Each servo packet is
//! handed to the sans-IO `PhysicsCore` and its reply goes straight back to the sender, as fast
//! as packets come: no pacing and no wall clock in the world (ArduPilot paces itself). The
//! wall clock here only ages the sender, times the reports and the recorder's flushes.
//!
//! One ArduPilot at a time: the first sender of a valid packet is served until it has been
//! silent `PEER_SILENT`; packets from others meanwhile are counted and ignored (a second
//! ArduCopter on the same port would otherwise restart the world at every packet). What is
//! not a servo packet is counted and ignored, never answered; both counts are reported every
//! `REPORT_EVERY`. After the recorder, `FrameWatcher`s see every frame: the hook for the camera.

use std::net::{SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::Stop;
use crate::ardupilot_json::{Event, Malformed, PhysicsCore, ServoPacket, Stats};
use crate::record::{PhysicsRecordPlan, PhysicsRecorder};
use crate::time::SimTime;
use crate::vocab::ShotText;

/// The sender served is given up after this much silence (a running ArduCopter sends every
/// frame; a restarted one comes from a new port and is served once the old one is this quiet).
pub const PEER_SILENT: Duration = Duration::from_millis(500);
/// ArduPilot silent this long is reported (paused, stopped, or its process ended).
const SILENCE_NOTICE: Duration = Duration::from_secs(2);
/// Ignored datagrams are reported at most this often.
pub const REPORT_EVERY: Duration = Duration::from_secs(5);
/// How long a receive waits before the loop looks at the stop flag, reports and flushes.
const POLL: Duration = Duration::from_millis(50);
/// The receive buffer: servo packets are 40 or 72 bytes; anything longer is malformed.
const DATAGRAM_MAX: usize = 2048;

/// What else watches the world frame by frame, on the loop's thread: the hook through which
/// a camera stream takes its snapshots (the vehicle's state, time and shots are the core's).
/// Called after the recorder; keep it cheap or hand the work to a thread of its own.
pub trait FrameWatcher: Send {
    /// After each servo packet answered (a re-sent one too: the time then has not moved).
    fn after_frame(&mut self, core: &PhysicsCore);
    /// A shot or a restart, before `after_frame` of the same packet.
    fn event(&mut self, _core: &PhysicsCore, _event: &Event) {}
}

/// Which sender is served (wall time passed in, so it is tested without sleeping).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PeerGate {
    peer: Option<(SocketAddr, Instant)>,
}

impl PeerGate {
    /// Whether a packet from `from` may be handled now: from the sender served, or from
    /// anyone when that one has been silent `PEER_SILENT`.
    pub fn admits(&self, from: SocketAddr, now: Instant) -> bool {
        match self.peer {
            Some((peer, heard)) => peer == from || now.duration_since(heard) >= PEER_SILENT,
            None => true,
        }
    }

    /// `from` sent a valid packet at `now`; true when it is a new sender.
    pub fn heard(&mut self, from: SocketAddr, now: Instant) -> bool {
        let new = self.peer.is_none_or(|(peer, _)| peer != from);
        self.peer = Some((from, now));
        new
    }

    /// When the sender served was last heard.
    pub fn last_heard(&self) -> Option<Instant> {
        self.peer.map(|(_, heard)| heard)
    }
}

/// How a physics session ended.
#[derive(Clone, Debug)]
pub struct PhysicsEnd {
    pub stats: Stats,
    /// Packets from other senders while one was served.
    pub foreign: u64,
    /// Replies the socket refused to send.
    pub send_errors: u64,
    pub session_time: SimTime,
    /// Wall time from the first valid packet to the last (None: none came).
    pub wall_served: Option<Duration>,
    pub shots: PathBuf,
    /// debrief.html with `--record`.
    pub debrief: Option<PathBuf>,
}

impl PhysicsEnd {
    /// The closing lines: what was served, how fast (`build`: the binary's profile, since a
    /// debug build is several times slower), what was ignored, where the files are.
    pub fn summary(&self, build: &str) -> Vec<String> {
        let s = &self.stats;
        let rate = self.wall_served.map_or(String::new(), |w| {
            format!(
                ", {:.0} frames per wall second served ({build})",
                s.frames as f64 / w.as_secs_f64().max(1e-9)
            )
        });
        let mut lines = vec![format!(
            "stopped: {} frames ({} of simulated time){rate}; {} re-sent, {} restarts, {} \
             malformed, {} from other senders, {} replies not sent",
            s.frames,
            self.session_time,
            s.repeats,
            s.restarts,
            s.malformed,
            self.foreign,
            self.send_errors
        )];
        lines.push(format!("shots in {}", self.shots.display()));
        if let Some(html) = &self.debrief {
            lines.push(format!("session ended: {}", html.display()));
        }
        lines
    }
}

/// Ignored datagrams since the last report.
#[derive(Default)]
struct Ignored {
    malformed: u64,
    last_malformed: Option<Malformed>,
    foreign: u64,
    send_errors: u64,
}

struct Serving<'a> {
    socket: UdpSocket,
    core: PhysicsCore,
    recorder: PhysicsRecorder,
    watchers: Vec<Box<dyn FrameWatcher>>,
    gate: PeerGate,
    ignored: Ignored,
    totals: Ignored,
    last_report: Instant,
    silence_told: bool,
    /// When the first and the last valid packet came.
    served: Option<(Instant, Instant)>,
    say: &'a mut dyn FnMut(&str),
}

/// Binds `listen`, starts the recording (only once the socket is up: a failed start leaves
/// no folder) and serves ArduPilot until `stop` is requested; then the recording is finished
/// (its debrief written).
pub fn serve(
    listen: SocketAddr,
    core: PhysicsCore,
    recording: PhysicsRecordPlan,
    watchers: Vec<Box<dyn FrameWatcher>>,
    stop: Arc<Stop>,
    say: &mut dyn FnMut(&str),
) -> std::io::Result<PhysicsEnd> {
    let socket = UdpSocket::bind(listen).map_err(|e| {
        std::io::Error::new(
            e.kind(),
            format!(
                "cannot listen on udp:{listen}: {e} (another physics on this port? \
                 --instance N or --listen udp:HOST:PORT)"
            ),
        )
    })?;
    socket.set_read_timeout(Some(POLL))?;
    let recorder = PhysicsRecorder::create(recording).map_err(std::io::Error::other)?;
    say(&format!(
        "listening on udp:{} for ArduPilot's servo packets (arducopter --model JSON:{}); \
         shots to {}",
        socket.local_addr()?,
        listen.ip(),
        recorder.shots_path().display()
    ));
    let mut s = Serving {
        socket,
        core,
        recorder,
        watchers,
        gate: PeerGate::default(),
        ignored: Ignored::default(),
        totals: Ignored::default(),
        last_report: Instant::now(),
        silence_told: false,
        served: None,
        say,
    };
    let mut buf = [0u8; DATAGRAM_MAX];
    while !stop.is_requested() {
        match s.socket.recv_from(&mut buf) {
            Ok((n, from)) => s.datagram(&buf[..n], from),
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(e) => tracing::warn!("physics socket: {e}"),
        }
        s.housekeeping();
    }
    s.finish()
}

impl Serving<'_> {
    /// One datagram: handled and answered if it is a servo packet from the sender served.
    fn datagram(&mut self, datagram: &[u8], from: SocketAddr) {
        let now = Instant::now();
        if !self.gate.admits(from, now) {
            self.ignored.foreign += 1;
            return;
        }
        let reply = match self.core.handle(datagram) {
            Ok(reply) => reply,
            Err(e) => {
                self.ignored.malformed += 1;
                self.ignored.last_malformed = Some(e);
                return;
            }
        };
        if self.socket.send_to(reply, from).is_err() {
            self.ignored.send_errors += 1;
        }
        if self.gate.heard(from, now) {
            self.connected(datagram, from);
        } else if std::mem::take(&mut self.silence_told) {
            (self.say)(&format!("ArduPilot at {from} is sending again"));
        }
        self.served = Some((self.served.map_or(now, |(first, _)| first), now));
        while let Some(event) = self.core.poll_event() {
            self.event(&event);
        }
        self.recorder.after_frame(&self.core);
        for w in &mut self.watchers {
            w.after_frame(&self.core);
        }
    }

    fn connected(&mut self, datagram: &[u8], from: SocketAddr) {
        self.silence_told = false;
        if let Ok(p) = ServoPacket::parse(datagram) {
            (self.say)(&format!(
                "ArduPilot connected from {from}: {} channels at {} Hz, frame {}",
                p.channels, p.frame_rate, p.frame_count
            ));
        }
    }

    fn event(&mut self, event: &Event) {
        let shot = self.recorder.event(event);
        for w in &mut self.watchers {
            w.event(&self.core, event);
        }
        let line = match (event, shot) {
            (
                Event::Fire {
                    frame_count,
                    session_time,
                    attempt,
                },
                Some(shot),
            ) => {
                let result = match attempt.result.as_ref().ok().and_then(|r| r.impact) {
                    Some(impact) => ShotText::Result {
                        round: shot.round,
                        outcome: impact.outcome,
                        miss_m: impact.miss_distance,
                    }
                    .sentence(),
                    None => ShotText::NotScored.sentence(),
                };
                format!(
                    "shot at {session_time} (frame {frame_count}): {}; {result} (speed {:.2} \
                     m/s, tilt {:.1}°)",
                    ShotText::Fired {
                        round: shot.round,
                        loaded: Some(self.core.world().loaded()),
                    }
                    .sentence(),
                    shot.speed_mps,
                    shot.tilt_deg
                )
            }
            (
                Event::Fire {
                    frame_count,
                    session_time,
                    attempt,
                },
                None,
            ) => format!(
                "trigger at {session_time} (frame {frame_count}): {}",
                attempt.result.as_ref().err().map_or("", String::as_str)
            ),
            (
                Event::Restart {
                    last_frame,
                    frame_count,
                    ..
                },
                _,
            ) => format!(
                "ArduPilot restarted (frame {last_frame} → {frame_count}): the world starts \
                 again at the start point, the magazine full"
            ),
        };
        (self.say)(&line);
    }

    /// Between datagrams: the recorder's flush, ArduPilot's silence, the ignored report.
    fn housekeeping(&mut self) {
        self.recorder.flush();
        let now = Instant::now();
        if let Some(heard) = self.gate.last_heard()
            && !self.silence_told
            && now.duration_since(heard) >= SILENCE_NOTICE
        {
            self.silence_told = true;
            (self.say)(&format!(
                "ArduPilot silent for {} s at frame {} (paused or stopped): the world waits",
                SILENCE_NOTICE.as_secs(),
                self.core.last_frame().unwrap_or(0)
            ));
        }
        if now.duration_since(self.last_report) >= REPORT_EVERY {
            self.last_report = now;
            self.report();
        }
    }

    /// What was ignored since the last report, if anything.
    fn report(&mut self) {
        let i = std::mem::take(&mut self.ignored);
        self.totals.malformed += i.malformed;
        self.totals.foreign += i.foreign;
        self.totals.send_errors += i.send_errors;
        if let Some(text) = ignored_text(&i, REPORT_EVERY) {
            (self.say)(&text);
        }
    }

    fn finish(mut self) -> std::io::Result<PhysicsEnd> {
        self.report();
        let shots = self.recorder.shots_path().to_path_buf();
        let debrief = self
            .recorder
            .finish(&self.core)
            .map_err(std::io::Error::other)?;
        Ok(PhysicsEnd {
            stats: self.core.stats(),
            foreign: self.totals.foreign,
            send_errors: self.totals.send_errors,
            session_time: self.core.session_time(),
            wall_served: self.served.map(|(first, last)| last - first),
            shots,
            debrief,
        })
    }
}

/// The report of what was ignored over `period`; None when nothing was.
fn ignored_text(i: &Ignored, period: Duration) -> Option<String> {
    let mut parts = Vec::new();
    if i.malformed > 0 {
        let last = i
            .last_malformed
            .map_or(String::new(), |e| format!(" (last: {e})"));
        parts.push(format!("{} malformed datagrams{last}", i.malformed));
    }
    if i.foreign > 0 {
        parts.push(format!(
            "packets from other senders while one ArduPilot is served: {}",
            i.foreign
        ));
    }
    if i.send_errors > 0 {
        parts.push(format!(
            "{} replies the socket would not send",
            i.send_errors
        ));
    }
    (!parts.is_empty()).then(|| {
        format!(
            "ignored in the last {} s: {}",
            period.as_secs(),
            parts.join(", ")
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sender_is_served_until_it_falls_silent() {
        let a: SocketAddr = "127.0.0.1:40000".parse().unwrap();
        let b: SocketAddr = "127.0.0.1:40001".parse().unwrap();
        let t0 = Instant::now();
        let mut gate = PeerGate::default();
        assert!(gate.admits(b, t0), "anyone first");
        assert!(gate.heard(a, t0), "a new sender");
        assert!(!gate.heard(a, t0 + Duration::from_millis(2)));
        let soon = t0 + Duration::from_millis(400);
        assert!(gate.admits(a, soon));
        assert!(!gate.admits(b, soon), "a second ArduPilot is ignored");
        let later = t0 + Duration::from_millis(2) + PEER_SILENT;
        assert!(gate.admits(b, later), "a restarted ArduPilot on a new port");
        assert!(gate.heard(b, later));
        assert!(!gate.admits(a, later + Duration::from_millis(1)));
        assert_eq!(gate.last_heard(), Some(later));
    }

    #[test]
    fn the_report_names_what_was_ignored() {
        assert_eq!(ignored_text(&Ignored::default(), REPORT_EVERY), None);
        let i = Ignored {
            malformed: 3,
            last_malformed: Some(Malformed::TooShort { len: 3 }),
            foreign: 2,
            send_errors: 0,
        };
        assert_eq!(
            ignored_text(&i, REPORT_EVERY).unwrap(),
            "ignored in the last 5 s: 3 malformed datagrams (last: 3 bytes: too short for a \
             servo packet), packets from other senders while one ArduPilot is served: 2"
        );
    }
}
