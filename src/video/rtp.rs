//! H.264 access units to RTP packets as RFC 6184 has them: the `rtp` crate's payloader (single
//! NAL units, FU-A fragments, SPS and PPS aggregated as a STAP-A ahead of the key frame they
//! describe, which GStreamer's rtph264depay takes), under our header: payload type 96, the
//! 90 kHz clock from the frame's wall-clock time, the marker on an access unit's last packet,
//! one random SSRC, sequence numbers continuous across frames.

use bytes::Bytes;
use rtp::codecs::h264::H264Payloader;
use rtp::header::Header;
use rtp::packet::Packet;
use rtp::packetizer::Payloader;
use webrtc_util::marshal::Marshal;

/// The dynamic payload type QGroundControl's and GStreamer's receivers expect for H.264.
pub const PAYLOAD_TYPE: u8 = 96;
/// The RTP clock of video, Hz.
pub const CLOCK_HZ: u32 = 90_000;
/// The largest packet sent, header included, bytes: under a 1,500-byte Ethernet MTU with room
/// for IP, UDP and a tunnel's headers.
pub const MAX_PACKET: usize = 1200;
/// The fixed RTP header (no CSRC, no extension), bytes.
const HEADER: usize = 12;

/// One RTP stream (one SSRC): access units in, packets out.
#[derive(Debug)]
pub struct RtpStream {
    payloader: H264Payloader,
    ssrc: u32,
    next_sequence: u16,
}

impl RtpStream {
    /// A stream with SSRC `ssrc` whose first packet carries sequence number `first_sequence`
    /// (both random in use: RFC 3550 §5.1).
    pub fn new(ssrc: u32, first_sequence: u16) -> Self {
        Self {
            payloader: H264Payloader::default(),
            ssrc,
            next_sequence: first_sequence,
        }
    }

    /// A stream with a random SSRC and first sequence number.
    pub fn random() -> Self {
        Self::new(rand::random(), rand::random())
    }

    pub fn ssrc(&self) -> u32 {
        self.ssrc
    }

    /// The packets of one access unit (Annex-B, start codes and all) at RTP time `timestamp`.
    pub fn packets(&mut self, annex_b: &[u8], timestamp: u32) -> Vec<Vec<u8>> {
        let payloads = self
            .payloader
            .payload(MAX_PACKET - HEADER, &Bytes::copy_from_slice(annex_b))
            .unwrap_or_default();
        let last = payloads.len().saturating_sub(1);
        let mut packets = Vec::with_capacity(payloads.len());
        for (i, payload) in payloads.into_iter().enumerate() {
            let packet = Packet {
                header: Header {
                    version: 2,
                    marker: i == last,
                    payload_type: PAYLOAD_TYPE,
                    sequence_number: self.next_sequence,
                    timestamp,
                    ssrc: self.ssrc,
                    ..Default::default()
                },
                payload,
            };
            self.next_sequence = self.next_sequence.wrapping_add(1);
            if let Ok(bytes) = packet.marshal() {
                packets.push(bytes.to_vec());
            }
        }
        packets
    }
}

/// RTP time (90 kHz, wrapping) of a frame `elapsed` after the stream's start at `origin`.
pub fn rtp_time(origin: u32, elapsed: std::time::Duration) -> u32 {
    let ticks = elapsed.as_micros() * u128::from(CLOCK_HZ) / 1_000_000;
    origin.wrapping_add(ticks as u32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rtp::codecs::h264::H264Packet;
    use rtp::packetizer::Depacketizer;
    use webrtc_util::marshal::Unmarshal;

    fn annex_b(units: &[Vec<u8>]) -> Vec<u8> {
        units
            .iter()
            .flat_map(|u| [&[0, 0, 0, 1][..], u].concat())
            .collect()
    }

    fn unit(kind: u8, len: usize) -> Vec<u8> {
        let mut u = vec![0x60 | kind];
        u.extend((1..len).map(|i| (i % 250 + 1) as u8));
        u
    }

    fn parse(packet: &[u8]) -> Packet {
        Packet::unmarshal(&mut &packet[..]).unwrap()
    }

    #[test]
    fn a_key_frame_is_a_stap_a_of_sps_and_pps_then_fu_a_fragments_under_the_limit() {
        let (sps, pps, idr) = (unit(7, 12), unit(8, 4), unit(5, 5000));
        let mut stream = RtpStream::new(0xdead_beef, 65_534);
        let packets = stream.packets(&annex_b(&[sps.clone(), pps.clone(), idr.clone()]), 9000);
        // STAP-A + ceil(4999 / (1188 - 2)) fragments.
        assert_eq!(packets.len(), 1 + 5);
        let parsed: Vec<Packet> = packets.iter().map(|p| parse(p)).collect();
        for (i, (raw, p)) in packets.iter().zip(&parsed).enumerate() {
            assert!(raw.len() <= MAX_PACKET && raw.len() < 1400, "{}", raw.len());
            assert_eq!(p.header.version, 2);
            assert_eq!(p.header.payload_type, 96);
            assert_eq!(p.header.ssrc, 0xdead_beef);
            assert_eq!(p.header.timestamp, 9000);
            assert_eq!(p.header.marker, i == packets.len() - 1);
            // Continuous through the 16-bit wrap.
            assert_eq!(p.header.sequence_number, 65_534u16.wrapping_add(i as u16));
        }
        assert_eq!(parsed[0].payload[0] & 0x1f, 24, "STAP-A first");
        let fu: Vec<(u8, u8)> = parsed[1..]
            .iter()
            .map(|p| (p.payload[0] & 0x1f, p.payload[1]))
            .collect();
        assert!(fu.iter().all(|&(t, h)| t == 28 && h & 0x1f == 5));
        assert_eq!(fu[0].1 & 0xc0, 0x80, "start bit on the first fragment");
        assert_eq!(fu[4].1 & 0xc0, 0x40, "end bit on the last");
        assert!(fu[1..4].iter().all(|&(_, h)| h & 0xc0 == 0));
        // The depacketizer gives back the units, in Annex-B.
        let mut depay = H264Packet::default();
        let mut out = Vec::new();
        for p in &parsed {
            out.extend_from_slice(&depay.depacketize(&p.payload).unwrap());
        }
        assert_eq!(out, annex_b(&[sps, pps, idr]));
    }

    #[test]
    fn small_units_go_whole_and_the_sequence_runs_on_across_frames() {
        let mut stream = RtpStream::new(7, 100);
        let first = stream.packets(&annex_b(&[unit(1, 300), unit(1, 200)]), 0);
        let second = stream.packets(&annex_b(&[unit(1, 1188)]), 3000);
        assert_eq!((first.len(), second.len()), (2, 1));
        let p: Vec<Packet> = first.iter().chain(&second).map(|p| parse(p)).collect();
        let seq: Vec<u16> = p.iter().map(|p| p.header.sequence_number).collect();
        assert_eq!(seq, [100, 101, 102]);
        let marks: Vec<bool> = p.iter().map(|p| p.header.marker).collect();
        assert_eq!(marks, [false, true, true]);
        assert_eq!(p[0].payload.len(), 300);
        assert_eq!(
            second[0].len(),
            MAX_PACKET,
            "a unit that fits exactly goes whole"
        );
        assert_eq!(p[2].header.timestamp, 3000);
        assert!(stream.packets(&[], 6000).is_empty());
    }

    #[test]
    fn rtp_time_counts_90_khz_from_its_origin_and_wraps() {
        use std::time::Duration;
        assert_eq!(rtp_time(10, Duration::from_millis(1000)), 90_010);
        assert_eq!(rtp_time(10, Duration::from_micros(33_333)), 10 + 2999);
        assert_eq!(rtp_time(u32::MAX, Duration::from_secs(1)), 89_999);
        // 13.25 hours of 90 kHz wrap the 32 bits.
        let wrap = Duration::from_micros(4_294_967_296u64 * 1_000_000 / 90_000 + 1);
        assert!(rtp_time(0, wrap) < 90);
    }
}
