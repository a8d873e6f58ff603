//! A recorded session's launch frames: at the physics step a round leaves the tube, the
//! camera's view with its HUD as it was then (`sim::camera_view::snapshot`), rendered by the
//! pure renderer and written here, at the edge, as `launch-N.png` (N the round, named as
//! `scenario --frames` names it). Between launches a step costs one comparison.

use std::path::Path;

use crate::camera::{Image, Renderer};
use crate::sim::SimVehicle;
use crate::sim::camera_view::snapshot;
use crate::sim::scenario::FrameKind;
use crate::time::SimTime;

/// The camera of a recording, and which launches it has filmed.
pub(super) struct LaunchFrames {
    renderer: Renderer,
    /// Reused between launches.
    image: Image,
    /// The launch time of the last round filmed or already gone when recording began (None:
    /// no round yet); every launch after it is filmed.
    filmed_until: Option<SimTime>,
}

impl LaunchFrames {
    /// The camera over `vehicle`'s site; None when there is no building to film.
    pub fn new(vehicle: &SimVehicle) -> Result<Option<Self>, String> {
        let Some(site) = vehicle.site() else {
            return Ok(None);
        };
        let camera = vehicle.config().camera;
        let renderer =
            Renderer::new(&site, camera).map_err(|e| format!("the launch frames' camera: {e}"))?;
        Ok(Some(Self {
            renderer,
            image: Image::new(camera.width_px, camera.height_px),
            filmed_until: last_launch(vehicle),
        }))
    }

    /// After a physics step: a frame of each round launched since the last look, into `dir`.
    /// Errors name the file.
    pub fn after_step(
        &mut self,
        vehicle: &SimVehicle,
        dir: &Path,
    ) -> Result<(), (String, std::io::Error)> {
        let last = last_launch(vehicle);
        if last <= self.filmed_until {
            return Ok(());
        }
        let since = self.filmed_until;
        self.filmed_until = last;
        // One picture serves every round of this step (rounds of one step share the moment).
        self.renderer
            .render_into(&snapshot(vehicle), &mut self.image);
        let png = self
            .image
            .to_png()
            .map_err(|e| ("a launch frame".to_string(), std::io::Error::other(e)))?;
        for (_, round) in vehicle.launches().filter(|(t, _)| Some(*t) > since) {
            let name = FrameKind::Launch(round.round).file_name();
            std::fs::write(dir.join(&name), &png).map_err(|e| (name, e))?;
        }
        Ok(())
    }
}

/// When the newest round left (the vehicle keeps its launches oldest first).
fn last_launch(vehicle: &SimVehicle) -> Option<SimTime> {
    vehicle.launches().last().map(|(t, _)| *t)
}
