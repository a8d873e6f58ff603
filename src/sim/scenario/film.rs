//! The camera over a headless run: which frames are due when (so many per simulated second,
//! and the moment of each launch and each impact), handed as snapshots to whoever renders and
//! keeps them (`Filming`, at the edge: no picture is drawn or written here).

use crate::camera::Snapshot;
use crate::sim::FiredRound;
use crate::sim::camera_view::impact_mark;
use crate::time::SimTime;

/// Which frame a snapshot is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// The k-th periodic frame, at k / fps simulated seconds.
    Every(u64),
    /// The moment round n left the tube.
    Launch(u32),
    /// The moment round n struck (or went through the window).
    Impact(u32),
}

impl FrameKind {
    /// The file the frame goes to: `frame-000123.png`, `launch-N.png`, `impact-N.png` (the
    /// names `scenario --frames` and a `--record` session's launch frames share).
    pub fn file_name(self) -> String {
        match self {
            FrameKind::Every(k) => format!("frame-{k:06}.png"),
            FrameKind::Launch(n) => format!("launch-{n}.png"),
            FrameKind::Impact(n) => format!("impact-{n}.png"),
        }
    }
}

/// Takes a run's frames: renders and keeps them.
pub trait Filming {
    /// Periodic frames per simulated second.
    fn fps(&self) -> f64;
    fn frame(&mut self, kind: FrameKind, snapshot: Snapshot) -> std::io::Result<()>;
}

/// What has been filmed so far.
pub(super) struct Film<'c> {
    camera: &'c mut dyn Filming,
    /// The next periodic frame's number.
    next: u64,
    /// Rounds whose launch, and whose impact, were looked at.
    launches: usize,
    impacts: usize,
}

impl<'c> Film<'c> {
    pub fn new(camera: &'c mut dyn Filming) -> Self {
        Self {
            camera,
            next: 0,
            launches: 0,
            impacts: 0,
        }
    }

    /// The time of periodic frame `k`.
    fn time_of(&self, k: u64) -> SimTime {
        SimTime::from_micros((k as f64 * 1e6 / self.camera.fps()).round() as u64)
    }

    /// The frames due `now`, given the rounds fired so far (with their launch times): each
    /// launch, each impact once its time has come, then the periodic frame (one, however many
    /// came due since the last look). `snapshot` makes the picture of now.
    pub fn shoot(
        &mut self,
        now: SimTime,
        fired: &[(SimTime, FiredRound)],
        snapshot: impl Fn() -> Snapshot,
    ) -> std::io::Result<()> {
        while let Some((_, round)) = fired.get(self.launches) {
            self.camera
                .frame(FrameKind::Launch(round.round), snapshot())?;
            self.launches += 1;
        }
        while let Some((launched, round)) = fired.get(self.impacts) {
            if let Some(mark) = impact_mark(*launched, round) {
                if mark.time > now {
                    break;
                }
                self.camera
                    .frame(FrameKind::Impact(round.round), snapshot())?;
            }
            self.impacts += 1;
        }
        if self.time_of(self.next) <= now {
            self.camera.frame(FrameKind::Every(self.next), snapshot())?;
            while self.time_of(self.next) <= now {
                self.next += 1;
            }
        }
        Ok(())
    }
}
