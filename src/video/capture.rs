//! A stream's access units into an MP4 file (the `mp4` crate's writer: one AVC track, 90 kHz).
//! The file is created when asked, so a bad path is refused at once; the track starts at the
//! next key frame (its SPS and PPS are the track's configuration); samples are length-prefixed
//! NAL units; each sample lasts until the next one's wall-clock time, so the file's duration is
//! the time it covers, skipped frames included.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::Duration;

use bytes::Bytes;
use mp4::{
    AvcConfig, FourCC, MediaConfig, Mp4Config, Mp4Sample, Mp4Writer, TrackConfig, TrackType,
};

use super::encoder::{AccessUnit, nal_type, nal_units};
use super::rtp::CLOCK_HZ;

/// NAL unit types (H.264 Table 7-1).
const SPS: u8 = 7;
const PPS: u8 = 8;

/// What a finished capture wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct CaptureSummary {
    pub path: PathBuf,
    /// Frames written.
    pub frames: u64,
    /// The time the file covers, s.
    pub duration_s: f64,
    pub bytes: u64,
}

/// A capture that could not start or end: the file and why.
#[derive(Debug, thiserror::Error)]
#[error("{}: {reason}", path.display())]
pub struct CaptureError {
    pub path: PathBuf,
    pub reason: String,
}

/// An MP4 file being written.
pub struct Capture {
    path: PathBuf,
    size: (u16, u16),
    state: State,
}

enum State {
    /// Created, waiting for the first key frame.
    Waiting(BufWriter<File>),
    Writing(Track),
    /// A write failed: nothing more is written; the error is told at the end.
    Failed(String),
}

struct Track {
    writer: Mp4Writer<BufWriter<File>>,
    /// The frame written when the next one comes (its duration is known then).
    pending: Option<(Duration, Mp4Sample)>,
    /// The first frame's time.
    origin: Duration,
    frames: u64,
}

impl Capture {
    /// An MP4 of `width` × `height` pictures at `path` (created, or emptied).
    pub fn create(path: &Path, width: u32, height: u32) -> Result<Self, CaptureError> {
        let refuse = |reason: String| CaptureError {
            path: path.to_path_buf(),
            reason,
        };
        let size = (
            u16::try_from(width).map_err(|_| refuse("too wide for MP4".into()))?,
            u16::try_from(height).map_err(|_| refuse("too tall for MP4".into()))?,
        );
        let file = File::create(path).map_err(|e| refuse(format!("cannot create: {e}")))?;
        Ok(Self {
            path: path.to_path_buf(),
            size,
            state: State::Waiting(BufWriter::new(file)),
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the file still waits for a key frame to begin.
    pub fn waits_for_key(&self) -> bool {
        matches!(self.state, State::Waiting(_))
    }

    /// `unit`, encoded at wall-clock time `at` (since any fixed origin), into the file.
    pub fn add(&mut self, unit: &AccessUnit, at: Duration) {
        let state = std::mem::replace(&mut self.state, State::Failed(String::new()));
        self.state = match state {
            State::Waiting(file) if unit.key => match self.begin(file, unit, at) {
                Ok(track) => State::Writing(track),
                Err(e) => State::Failed(e),
            },
            State::Writing(mut track) => match track.add(unit, at) {
                Ok(()) => State::Writing(track),
                Err(e) => State::Failed(e),
            },
            other => other,
        };
    }

    fn begin(
        &self,
        file: BufWriter<File>,
        unit: &AccessUnit,
        at: Duration,
    ) -> Result<Track, String> {
        let find = |kind| nal_units(&unit.annex_b).find(|u| nal_type(u) == kind);
        let (Some(sps), Some(pps)) = (find(SPS), find(PPS)) else {
            return Err("a key frame without SPS and PPS".into());
        };
        let config = Mp4Config {
            major_brand: FourCC::from(*b"isom"),
            minor_version: 512,
            compatible_brands: [*b"isom", *b"iso2", *b"avc1", *b"mp41"]
                .map(FourCC::from)
                .to_vec(),
            timescale: 1000,
        };
        let mut writer = Mp4Writer::write_start(file, &config).map_err(|e| e.to_string())?;
        writer
            .add_track(&TrackConfig {
                track_type: TrackType::Video,
                timescale: CLOCK_HZ,
                language: "und".into(),
                media_conf: MediaConfig::AvcConfig(AvcConfig {
                    width: self.size.0,
                    height: self.size.1,
                    seq_param_set: sps.to_vec(),
                    pic_param_set: pps.to_vec(),
                }),
            })
            .map_err(|e| e.to_string())?;
        let mut track = Track {
            writer,
            pending: None,
            origin: at,
            frames: 0,
        };
        track.add(unit, at)?;
        Ok(track)
    }

    /// The file finished (its index written); `frame` is the stream's frame period, the last
    /// frame's duration.
    pub fn finish(self, frame: Duration) -> Result<CaptureSummary, CaptureError> {
        let path = self.path;
        let refuse = |reason: String| CaptureError {
            path: path.clone(),
            reason,
        };
        let track = match self.state {
            State::Writing(track) => track,
            State::Waiting(_) => return Err(refuse("no key frame came: nothing recorded".into())),
            State::Failed(e) => return Err(refuse(e)),
        };
        let (frames, duration_s) = track.close(frame).map_err(refuse)?;
        let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        Ok(CaptureSummary {
            path,
            frames,
            duration_s,
            bytes,
        })
    }
}

impl Track {
    fn add(&mut self, unit: &AccessUnit, at: Duration) -> Result<(), String> {
        let mut bytes = Vec::with_capacity(unit.annex_b.len());
        // MP4 carries parameter sets in the track's header, and NAL units length-prefixed.
        for nal in nal_units(&unit.annex_b).filter(|u| !matches!(nal_type(u), SPS | PPS)) {
            bytes.extend_from_slice(&(nal.len() as u32).to_be_bytes());
            bytes.extend_from_slice(nal);
        }
        let sample = Mp4Sample {
            start_time: ticks(at.saturating_sub(self.origin)),
            duration: 0,
            rendering_offset: 0,
            is_sync: unit.key,
            bytes: Bytes::from(bytes),
        };
        self.write_pending(at)?;
        self.pending = Some((at, sample));
        Ok(())
    }

    /// The pending frame, lasting until `until`.
    fn write_pending(&mut self, until: Duration) -> Result<(), String> {
        if let Some((at, mut sample)) = self.pending.take() {
            sample.duration = ticks(until.saturating_sub(at)).max(1) as u32;
            self.writer
                .write_sample(1, &sample)
                .map_err(|e| e.to_string())?;
            self.frames += 1;
        }
        Ok(())
    }

    fn close(mut self, frame: Duration) -> Result<(u64, f64), String> {
        let end = self.pending.as_ref().map(|(at, _)| *at + frame);
        if let Some(end) = end {
            self.write_pending(end)?;
        }
        self.writer.write_end().map_err(|e| e.to_string())?;
        let covered = end.map_or(Duration::ZERO, |e| e.saturating_sub(self.origin));
        use std::io::Write;
        self.writer
            .into_writer()
            .flush()
            .map_err(|e| e.to_string())?;
        Ok((self.frames, covered.as_secs_f64()))
    }
}

/// 90 kHz ticks in `d`.
fn ticks(d: Duration) -> u64 {
    (d.as_micros() * u128::from(CLOCK_HZ) / 1_000_000) as u64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Image;
    use crate::video::encoder::H264;

    #[test]
    fn a_capture_starts_at_a_key_frame_and_lasts_the_time_it_covers() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("clip.mp4");
        let (w, h, fps) = (64, 48, 10.0);
        let mut encoder = H264::new(w, h, fps, 200_000).unwrap();
        let mut capture = Capture::create(&path, w, h).unwrap();
        let image = Image::new(w, h);
        let mut unit = AccessUnit::default();
        // Five frames before the first key frame are not written: the encoder's first is one,
        // so skip it and start mid-stream.
        for i in 0..25u64 {
            let at = Duration::from_millis(100 * i);
            encoder.encode(&image, at, &mut unit).unwrap();
            if i >= 5 {
                capture.add(&unit, at);
                assert_eq!(capture.waits_for_key(), i < 10, "frame {i}");
            }
        }
        let summary = capture.finish(Duration::from_millis(100)).unwrap();
        assert_eq!(summary.frames, 15);
        assert!(
            (summary.duration_s - 1.5).abs() < 1e-9,
            "{}",
            summary.duration_s
        );
        // The file reads back: one H.264 track of the size, 15 samples, 1.5 s.
        let file = File::open(&path).unwrap();
        let size = file.metadata().unwrap().len();
        assert_eq!(size, summary.bytes);
        let reader = mp4::Mp4Reader::read_header(std::io::BufReader::new(file), size).unwrap();
        let track = reader.tracks().get(&1).unwrap();
        assert_eq!((track.width(), track.height()), (64, 48));
        assert_eq!(track.sample_count(), 15);
        assert_eq!(track.duration(), Duration::from_millis(1500));
    }

    #[test]
    fn a_capture_without_a_key_frame_or_a_writable_folder_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let bad = dir.path().join("no-such-folder/clip.mp4");
        let e = Capture::create(&bad, 64, 48).err().unwrap();
        assert!(
            e.to_string()
                .contains("no-such-folder/clip.mp4: cannot create"),
            "{e}"
        );
        let capture = Capture::create(&dir.path().join("empty.mp4"), 64, 48).unwrap();
        let e = capture.finish(Duration::from_millis(100)).unwrap_err();
        assert!(
            e.to_string()
                .ends_with("no key frame came: nothing recorded"),
            "{e}"
        );
    }
}
