//! The photos' I/O edge: a worker thread renders the camera's view of each photo the camera
//! service asked for (`camera::Renderer`, ~7 ms) and writes it as `photo-NNNN.png`, off the
//! simulation loop, which only hands it a request and collects what is done. Bounded: a full
//! queue refuses a photo at once (the camera reports it not captured); a number already on
//! disk is never overwritten (numbering goes on from the folder's highest).

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::thread::JoinHandle;

use crate::camera::{CameraConfig, Renderer, Site};
use crate::mavlink::{PhotoRequest, PhotoResult};

/// Photos waiting for the worker, at most.
const QUEUE: usize = 8;

/// The worker and its two channels.
pub struct Photographer {
    jobs: Option<mpsc::SyncSender<PhotoRequest>>,
    done: mpsc::Receiver<(u32, PhotoResult)>,
    worker: Option<JoinHandle<()>>,
}

impl Photographer {
    /// A worker writing into `dir` (created with the first photo).
    pub fn start(dir: PathBuf) -> std::io::Result<Self> {
        let (jobs, queue) = mpsc::sync_channel::<PhotoRequest>(QUEUE);
        let (report, done) = mpsc::channel();
        let worker = std::thread::Builder::new()
            .name("photos".into())
            .spawn(move || {
                let mut darkroom = Darkroom::new(dir);
                for request in queue {
                    let index = request.index;
                    let result = darkroom.develop(&request);
                    if report.send((index, result)).is_err() {
                        break;
                    }
                }
            })?;
        Ok(Self {
            jobs: Some(jobs),
            done,
            worker: Some(worker),
        })
    }

    /// Hands `request` to the worker; a full queue (or a dead worker) refuses it at once.
    pub fn submit(&self, request: PhotoRequest) -> Result<(), (u32, String)> {
        let index = request.index;
        let Some(jobs) = self.jobs.as_ref() else {
            return Err((index, "the photo writer has stopped".into()));
        };
        jobs.try_send(request).map_err(|e| match e {
            mpsc::TrySendError::Full(_) => (index, "the photo writer is behind".into()),
            mpsc::TrySendError::Disconnected(_) => (index, "the photo writer has stopped".into()),
        })
    }

    /// The photos finished since the last call: (index, file URL or why not).
    pub fn finished(&self) -> Vec<(u32, PhotoResult)> {
        self.done.try_iter().collect()
    }
}

impl Drop for Photographer {
    /// The queued photos are written (at most `QUEUE`, tens of ms) before the worker ends.
    fn drop(&mut self) {
        self.jobs = None;
        if let Some(worker) = self.worker.take() {
            let _ = worker.join();
        }
    }
}

/// The worker's side: the renderer (rebuilt only when the site or camera changes) and the
/// folder's numbering.
struct Darkroom {
    dir: PathBuf,
    renderer: Option<(Site, CameraConfig, Renderer)>,
    next_number: u32,
}

impl Darkroom {
    fn new(dir: PathBuf) -> Self {
        let next_number = highest_number(&dir) + 1;
        Self {
            dir,
            renderer: None,
            next_number,
        }
    }

    fn develop(&mut self, request: &PhotoRequest) -> PhotoResult {
        let renderer = self.renderer(request)?;
        let png = renderer
            .render(&request.snapshot)
            .to_png()
            .map_err(|e| format!("cannot encode the PNG: {e}"))?;
        let path = self.write_new(&png)?;
        Ok(file_url(&path))
    }

    fn renderer(&mut self, r: &PhotoRequest) -> Result<&Renderer, String> {
        let stale = !matches!(&self.renderer, Some((s, c, _)) if *s == r.site && *c == r.camera);
        if stale {
            let renderer =
                Renderer::new(&r.site, r.camera).map_err(|e| format!("the camera: {e}"))?;
            self.renderer = Some((r.site, r.camera, renderer));
        }
        Ok(&self.renderer.as_ref().expect("just built").2)
    }

    /// `png` as the next `photo-NNNN.png` not on disk yet; its absolute path.
    fn write_new(&mut self, png: &[u8]) -> Result<PathBuf, String> {
        use std::io::Write;
        let dir = std::path::absolute(&self.dir).unwrap_or_else(|_| self.dir.clone());
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        for _ in 0..1000 {
            let path = dir.join(photo_name(self.next_number));
            self.next_number += 1;
            let file = std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path);
            match file {
                Ok(mut f) => {
                    f.write_all(png)
                        .map_err(|e| format!("{}: {e}", path.display()))?;
                    return Ok(path);
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(format!("{}: {e}", path.display())),
            }
        }
        Err(format!("{}: no free photo number", dir.display()))
    }
}

fn photo_name(number: u32) -> String {
    format!("photo-{number:04}.png")
}

/// The highest N of the `photo-N.png` files in `dir` (0 without any).
fn highest_number(dir: &Path) -> u32 {
    highest_numbered(dir, "photo-", ".png")
}

/// The highest N of the files named `{prefix}N{suffix}` in `dir` (0 without any).
pub(super) fn highest_numbered(dir: &Path, prefix: &str, suffix: &str) -> u32 {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    entries
        .filter_map(|e| {
            let name = e.ok()?.file_name();
            let n = name.to_str()?.strip_prefix(prefix)?.strip_suffix(suffix)?;
            n.parse::<u32>().ok()
        })
        .max()
        .unwrap_or(0)
}

/// `path` (absolute) as a file:// URL, bytes outside RFC 3986's unreserved set and `/`
/// percent-encoded.
pub fn file_url(path: &Path) -> String {
    let mut url = String::from("file://");
    for &b in path.as_os_str().as_encoded_bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            url.push(b as char);
        } else {
            url.push_str(&format!("%{b:02X}"));
        }
    }
    url
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_url_escapes_what_a_url_cannot_hold() {
        assert_eq!(
            file_url(Path::new("/tmp/my photos/photo-0001.png")),
            "file:///tmp/my%20photos/photo-0001.png"
        );
        assert_eq!(file_url(Path::new("/a/é")), "file:///a/%C3%A9");
    }

    #[test]
    fn numbering_goes_on_from_the_highest_photo_in_the_folder() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(highest_number(dir.path()), 0);
        for name in [
            "photo-0003.png",
            "photo-0012.png",
            "photo-x.png",
            "other.png",
        ] {
            std::fs::write(dir.path().join(name), b"").unwrap();
        }
        assert_eq!(highest_number(dir.path()), 12);
        let mut room = Darkroom::new(dir.path().to_path_buf());
        let path = room.write_new(b"png").unwrap();
        assert_eq!(path.file_name().unwrap(), "photo-0013.png");
        // a number taken meanwhile is skipped, never overwritten
        std::fs::write(dir.path().join("photo-0014.png"), b"old").unwrap();
        let path = room.write_new(b"new").unwrap();
        assert_eq!(path.file_name().unwrap(), "photo-0015.png");
        assert_eq!(
            std::fs::read(dir.path().join("photo-0014.png")).unwrap(),
            b"old"
        );
    }
}
