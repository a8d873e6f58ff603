//! Pictures to H.264: the `openh264` encoder (Constrained Baseline), a key frame at least every
//! second of the frames' own (wall-clock) times, SPS and PPS before it, so that a receiver
//! joining late has a picture within a second even when frames were skipped.

use std::time::Duration;

use openh264::OpenH264API;
use openh264::encoder::{
    BitRate, Complexity, Encoder, EncoderConfig, FrameRate, FrameType, IntraFramePeriod, Profile,
    RateControlMode, SpsPpsStrategy, UsageType,
};
use openh264::formats::{RgbSliceU8, YUVBuffer};

use crate::camera::Image;

/// One encoded picture: its NAL units in Annex-B form (start codes), and whether it is a key
/// frame (an IDR, which openh264 precedes with SPS and PPS).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AccessUnit {
    pub annex_b: Vec<u8>,
    pub key: bool,
}

/// An H.264 encoder for pictures of one size.
pub struct H264 {
    encoder: Encoder,
    yuv: YUVBuffer,
    size: (usize, usize),
    /// Half a frame period: a key frame is due this early rather than one frame late.
    half_frame: Duration,
    /// The last key frame's time.
    last_key: Option<Duration>,
}

/// No two key frames are farther apart than this.
pub const KEY_EVERY: Duration = Duration::from_secs(1);

impl H264 {
    /// `width` × `height` (even) at `fps`, aiming at `bitrate_bps`.
    pub fn new(width: u32, height: u32, fps: f64, bitrate_bps: u32) -> Result<Self, String> {
        let config = EncoderConfig::new()
            .profile(Profile::Baseline)
            .usage_type(UsageType::CameraVideoRealTime)
            .rate_control_mode(RateControlMode::Bitrate)
            .bitrate(BitRate::from_bps(bitrate_bps))
            .max_frame_rate(FrameRate::from_hz(fps as f32))
            // Key frames come by the frames' times (`encode`), not by their count.
            .intra_frame_period(IntraFramePeriod::from_num_frames(0))
            .sps_pps_strategy(SpsPpsStrategy::ConstantId)
            // openh264 holds the bitrate only if it may skip a frame (an empty access unit),
            // which the stream then sends nothing for.
            .skip_frames(true)
            // The stream's own thread is the one the scheduler is told of (nice, see worker).
            .num_threads(1)
            // 2.4 ms a frame instead of 3.0 at 640×360 with no loss of bitrate here: the
            // pictures are flat-shaded, the motion search has little to find.
            .complexity(Complexity::Low);
        let encoder = Encoder::with_api_config(OpenH264API::from_source(), config)
            .map_err(|e| format!("the H.264 encoder: {e}"))?;
        let size = (width as usize, height as usize);
        Ok(Self {
            encoder,
            yuv: YUVBuffer::new(size.0, size.1),
            size,
            half_frame: Duration::from_secs_f64(0.5 / fps),
            last_key: None,
        })
    }

    /// The next key frame comes at once (a new receiver, a capture starting).
    pub fn force_key_frame(&mut self) {
        self.encoder.force_intra_frame();
    }

    /// `image` (of the encoder's size), the frame of time `at`, encoded (a key frame when one
    /// is due); `out` is reused, and left empty when the rate control skipped the frame.
    pub fn encode(
        &mut self,
        image: &Image,
        at: Duration,
        out: &mut AccessUnit,
    ) -> Result<(), String> {
        let size = (image.width() as usize, image.height() as usize);
        if size != self.size {
            return Err(format!(
                "a {}×{} picture for a {}×{} encoder",
                size.0, size.1, self.size.0, self.size.1
            ));
        }
        if self
            .last_key
            .is_none_or(|k| at + self.half_frame >= k + KEY_EVERY)
        {
            self.encoder.force_intra_frame();
        }
        self.yuv.read_rgb8(RgbSliceU8::new(image.as_bytes(), size));
        let stream = self
            .encoder
            .encode(&self.yuv)
            .map_err(|e| format!("H.264 encoding: {e}"))?;
        out.annex_b.clear();
        stream.write_vec(&mut out.annex_b);
        out.key = matches!(stream.frame_type(), FrameType::IDR);
        if out.key {
            self.last_key = Some(at);
        }
        Ok(())
    }
}

/// The NAL units of an Annex-B stream, start codes (3 or 4 bytes) removed.
pub fn nal_units(annex_b: &[u8]) -> impl Iterator<Item = &[u8]> {
    let mut starts = Vec::new();
    let mut i = 0;
    while i + 3 <= annex_b.len() {
        if annex_b[i] == 0 && annex_b[i + 1] == 0 && annex_b[i + 2] == 1 {
            starts.push((i, i + 3));
            i += 3;
        } else {
            i += 1;
        }
    }
    let ends: Vec<usize> = starts
        .iter()
        .skip(1)
        .map(|&(code, _)| code)
        .chain(std::iter::once(annex_b.len()))
        .collect();
    starts.into_iter().zip(ends).map(move |((_, from), to)| {
        // A 4-byte start code's leading zero belongs to no unit (trailing zeros are not data).
        let mut to = to;
        while to > from && annex_b[to - 1] == 0 {
            to -= 1;
        }
        &annex_b[from..to]
    })
}

/// The type of a NAL unit (its header's low 5 bits): 5 IDR slice, 7 SPS, 8 PPS, 1 slice.
pub fn nal_type(unit: &[u8]) -> u8 {
    unit.first().map_or(0, |h| h & 0x1f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn annex_b_splits_on_three_and_four_byte_start_codes() {
        let stream = [
            0, 0, 0, 1, 0x67, 1, 2, 0, 0, 1, 0x68, 3, 0, 0, 0, 1, 0x65, 4, 5, 6,
        ];
        let units: Vec<&[u8]> = nal_units(&stream).collect();
        assert_eq!(units, vec![&[0x67, 1, 2][..], &[0x68, 3], &[0x65, 4, 5, 6]]);
        assert_eq!(
            units.iter().map(|u| nal_type(u)).collect::<Vec<_>>(),
            [7, 8, 5]
        );
        assert_eq!(nal_units(&[1, 2, 3]).count(), 0);
    }

    #[test]
    fn a_key_frame_every_second_of_frame_time_with_sps_and_pps_before_it() {
        let (w, h, fps) = (64, 48, 10.0);
        let mut encoder = H264::new(w, h, fps, 200_000).unwrap();
        let mut image = Image::new(w, h);
        let mut unit = AccessUnit::default();
        let mut keys = Vec::new();
        // 10 fps, but frames 12 to 17 skipped: the key frames keep to the times.
        let times = (0..32u64).filter(|f| !(12..18).contains(f));
        for frame in times {
            let at = Duration::from_millis(100 * frame);
            for y in 0..h {
                for (x, b) in image.row_mut(y).iter_mut().enumerate() {
                    *b = ((x as u64 * 3 + u64::from(y) + frame * 7) % 251) as u8;
                }
            }
            encoder.encode(&image, at, &mut unit).unwrap();
            let types: Vec<u8> = nal_units(&unit.annex_b).map(nal_type).collect();
            assert!(!types.is_empty(), "frame {frame} encoded to nothing");
            if unit.key {
                keys.push(frame);
                assert_eq!(&types[..3], &[7, 8, 5], "frame {frame}: {types:?}");
            } else {
                assert!(!types.contains(&5) && !types.contains(&7), "{types:?}");
            }
        }
        assert_eq!(keys, vec![0, 10, 20, 30]);
        // Constrained Baseline: profile_idc 66 with constraint_set1 in the SPS.
        encoder.force_key_frame();
        encoder
            .encode(&image, Duration::from_millis(3150), &mut unit)
            .unwrap();
        let sps = nal_units(&unit.annex_b).find(|u| nal_type(u) == 7).unwrap();
        assert_eq!(sps[1], 66);
        assert!(unit.key);
    }
}
