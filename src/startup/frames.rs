//! `scenario NAME --frames DIR`: the aiming camera's frames of a headless run, rendered and
//! written as PNG files (the edge: the run hands snapshots, the renderer draws, this writes).

use std::path::{Path, PathBuf};

use crate::camera::{Image, Renderer, Site};
use crate::params::VehicleConfig;
use crate::sim::scenario::{Filming, FrameKind};

/// Periodic frames per simulated second when `--frames-fps` is not given.
pub const DEFAULT_FRAMES_FPS: f64 = 5.0;

/// A folder the frames go into: `frame-000123.png` at each periodic frame, `launch-N.png` and
/// `impact-N.png` at round N's launch and impact.
pub struct FrameFolder {
    renderer: Renderer,
    dir: PathBuf,
    fps: f64,
    /// Reused between frames (no allocation per frame).
    image: Image,
    /// How many files were written.
    pub written: usize,
}

impl FrameFolder {
    /// Frames of `site` through `config`'s camera at `fps` per simulated second into `dir`
    /// (created if missing). A rate that is not above 0 is refused with its value.
    pub fn create(
        dir: &Path,
        fps: f64,
        site: &Site,
        config: &VehicleConfig,
    ) -> Result<Self, Box<dyn std::error::Error>> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(format!("--frames-fps {fps}: must be a number above 0").into());
        }
        let renderer = Renderer::new(site, config.camera)?;
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
        Ok(Self {
            renderer,
            dir: dir.to_path_buf(),
            fps,
            image: Image::new(config.camera.width_px, config.camera.height_px),
            written: 0,
        })
    }
}

impl Filming for FrameFolder {
    fn fps(&self) -> f64 {
        self.fps
    }

    fn frame(&mut self, kind: FrameKind, snapshot: crate::camera::Snapshot) -> std::io::Result<()> {
        self.renderer.render_into(&snapshot, &mut self.image);
        let png = self.image.to_png().map_err(std::io::Error::other)?;
        let path = self.dir.join(kind.file_name());
        std::fs::write(&path, png)
            .map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
        self.written += 1;
        Ok(())
    }
}
