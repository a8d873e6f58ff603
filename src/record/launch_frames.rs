//! A recorded session's launch frames: at the physics step a round leaves the tube, the
//! camera's view with its HUD as it was then (`sim::camera_view::snapshot`), rendered by the
//! pure renderer and written as `launch-N.png` (N the round, named as `scenario --frames`
//! names it) on a thread of its own: a frame costs milliseconds the link loop must not pay.
//! Between launches a step costs one comparison; a launch, a snapshot sent.

use std::path::Path;
use std::sync::mpsc::{SyncSender, TryRecvError, sync_channel};
use std::thread::JoinHandle;
use std::time::Duration;

use crate::camera::{Renderer, Snapshot};
use crate::sim::SimVehicle;
use crate::sim::camera_view::snapshot;
use crate::sim::scenario::FrameKind;
use crate::time::SimTime;

/// A file that could not be written, and why.
type Failure = (String, std::io::Error);

/// How often the thread looks for a launch to film.
const LOOK_EVERY: Duration = Duration::from_millis(10);

/// The moment of a step's launches and the files its picture goes to (rounds of one step
/// share the moment).
struct Job {
    snapshot: Snapshot,
    names: Vec<String>,
}

/// The camera of a recording, and which launches it has filmed.
pub(super) struct LaunchFrames {
    /// To the thread that renders and writes (None once finished).
    tx: Option<SyncSender<Job>>,
    thread: Option<JoinHandle<Result<(), Failure>>>,
    /// The launch time of the last round filmed or already gone when recording began (None:
    /// no round yet); every launch after it is filmed.
    filmed_until: Option<SimTime>,
}

impl LaunchFrames {
    /// The camera over `vehicle`'s site, its frames written into `dir`; None when there is
    /// no building to film.
    pub fn new(vehicle: &SimVehicle, dir: &Path) -> Result<Option<Self>, String> {
        let Some(site) = vehicle.site() else {
            return Ok(None);
        };
        let camera = vehicle.config().camera;
        let renderer =
            Renderer::new(&site, camera).map_err(|e| format!("the launch frames' camera: {e}"))?;
        // A bounded queue: should rounds come faster than frames are made, the loop waits
        // rather than the queue growing.
        let (tx, rx) = sync_channel::<Job>(8);
        let dir = dir.to_path_buf();
        let thread = std::thread::Builder::new()
            .name("launch-frames".into())
            .spawn(move || {
                loop {
                    // The thread looks for work rather than being woken by the loop's send: a
                    // thread the loop wakes preempts it on its core (see `video::worker`), and a
                    // launch is the moment the operator waits for the fire command's answer.
                    match rx.try_recv() {
                        Ok(job) => film(&renderer, &dir, job)?,
                        Err(TryRecvError::Empty) => std::thread::sleep(LOOK_EVERY),
                        Err(TryRecvError::Disconnected) => return Ok(()),
                    }
                }
            })
            .map_err(|e| format!("cannot start the launch frames' writer: {e}"))?;
        Ok(Some(Self {
            tx: Some(tx),
            thread: Some(thread),
            filmed_until: last_launch(vehicle),
        }))
    }

    /// After a physics step: a frame of each round launched since the last look, sent to be
    /// made. An earlier frame that could not be written is told here (or by `finish`).
    pub fn after_step(&mut self, vehicle: &SimVehicle) -> Result<(), Failure> {
        let last = last_launch(vehicle);
        if last <= self.filmed_until {
            return Ok(());
        }
        let since = self.filmed_until;
        self.filmed_until = last;
        let names = vehicle
            .launches()
            .filter(|(t, _)| Some(*t) > since)
            .map(|(_, round)| FrameKind::Launch(round.round).file_name())
            .collect();
        let job = Job {
            snapshot: snapshot(vehicle),
            names,
        };
        if self.tx.as_ref().is_some_and(|tx| tx.send(job).is_ok()) {
            return Ok(());
        }
        // The thread stopped: on a failed write, which it returns.
        self.finish()
    }

    /// Every frame sent is written; the first that could not be, if any.
    pub fn finish(&mut self) -> Result<(), Failure> {
        self.tx = None;
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            Some(Err(_)) => Err((
                "a launch frame".into(),
                std::io::Error::other("the launch frames' writer panicked"),
            )),
            None => Ok(()),
        }
    }
}

impl Drop for LaunchFrames {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

/// One picture of `job`'s moment, written to each of its files in `dir`.
fn film(renderer: &Renderer, dir: &Path, job: Job) -> Result<(), Failure> {
    let png = renderer
        .render(&job.snapshot)
        .to_png()
        .map_err(|e| ("a launch frame".to_string(), std::io::Error::other(e)))?;
    for name in job.names {
        // Whole or not at all: a reader (the debrief, a test) never sees half a picture.
        let part = dir.join(format!("{name}.part"));
        std::fs::write(&part, &png)
            .and_then(|()| std::fs::rename(&part, dir.join(&name)))
            .map_err(|e| {
                let _ = std::fs::remove_file(&part);
                (name, e)
            })?;
    }
    Ok(())
}

/// When the newest round left (the vehicle keeps its launches oldest first).
fn last_launch(vehicle: &SimVehicle) -> Option<SimTime> {
    vehicle.launches().last().map(|(t, _)| *t)
}
