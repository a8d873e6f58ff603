//! ArduPilot's servo packet (libraries/SITL/SIM_JSON.h, `servo_packet_16` / `servo_packet_32`):
//! little-endian and packed, `u16 magic, u16 frame_rate, u32 frame_count, u16 pwm[N]`. The magic
//! number says which size it is; anything else is refused with the reason.

/// Magic of the 16-channel packet (the default).
pub const MAGIC_16: u16 = 18458;
/// Magic of the 32-channel packet (ArduPilot's SERVO_32_ENABLE 1).
pub const MAGIC_32: u16 = 29569;
/// Bytes before the PWM values.
const HEADER_LEN: usize = 8;
/// Sizes of the two packets: 40 and 72 bytes.
pub const LEN_16: usize = HEADER_LEN + 2 * 16;
pub const LEN_32: usize = HEADER_LEN + 2 * 32;

/// One servo packet: ArduPilot's outputs for the frame to come.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ServoPacket {
    /// ArduPilot's physics rate, Hz: the frame lasts 1/frame_rate (never 0).
    pub frame_rate: u16,
    /// Counts the frames ArduPilot has had replies to since it started.
    pub frame_count: u32,
    /// Output i + 1 (SERVOn, n = i + 1), µs; channels the packet does not carry are 0.
    pub pwm: [u16; 32],
    /// 16 or 32.
    pub channels: u8,
}

/// Why a datagram is not a servo packet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Malformed {
    #[error("{len} bytes: too short for a servo packet")]
    TooShort { len: usize },
    #[error("magic {magic}: neither {MAGIC_16} (16 channels) nor {MAGIC_32} (32 channels)")]
    UnknownMagic { magic: u16 },
    #[error("{len} bytes with magic {magic}: that packet has {expected}")]
    WrongLength {
        magic: u16,
        len: usize,
        expected: usize,
    },
    #[error("frame rate 0 Hz")]
    ZeroFrameRate,
}

fn u16_at(bytes: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([bytes[at], bytes[at + 1]])
}

impl ServoPacket {
    /// Reads a datagram; any size or content is safe.
    pub fn parse(datagram: &[u8]) -> Result<Self, Malformed> {
        if datagram.len() < HEADER_LEN {
            return Err(Malformed::TooShort {
                len: datagram.len(),
            });
        }
        let magic = u16_at(datagram, 0);
        let (expected, channels) = match magic {
            MAGIC_16 => (LEN_16, 16),
            MAGIC_32 => (LEN_32, 32),
            magic => return Err(Malformed::UnknownMagic { magic }),
        };
        if datagram.len() != expected {
            return Err(Malformed::WrongLength {
                magic,
                len: datagram.len(),
                expected,
            });
        }
        let frame_rate = u16_at(datagram, 2);
        if frame_rate == 0 {
            return Err(Malformed::ZeroFrameRate);
        }
        let frame_count = u32::from_le_bytes([datagram[4], datagram[5], datagram[6], datagram[7]]);
        let mut pwm = [0u16; 32];
        for (i, value) in pwm.iter_mut().take(channels).enumerate() {
            *value = u16_at(datagram, HEADER_LEN + 2 * i);
        }
        Ok(Self {
            frame_rate,
            frame_count,
            pwm,
            channels: channels as u8,
        })
    }

    /// The packet as ArduPilot sends it (for benches and fakes of ArduPilot).
    pub fn to_bytes(&self) -> Vec<u8> {
        let (magic, n) = if self.channels == 32 {
            (MAGIC_32, 32)
        } else {
            (MAGIC_16, 16)
        };
        let mut out = Vec::with_capacity(HEADER_LEN + 2 * n);
        out.extend_from_slice(&magic.to_le_bytes());
        out.extend_from_slice(&self.frame_rate.to_le_bytes());
        out.extend_from_slice(&self.frame_count.to_le_bytes());
        for value in &self.pwm[..n] {
            out.extend_from_slice(&value.to_le_bytes());
        }
        out
    }

    /// Output `n` (1-based, ArduPilot's SERVOn), µs; 0 for an output the packet does not carry.
    pub fn output(&self, n: usize) -> u16 {
        n.checked_sub(1)
            .and_then(|i| self.pwm.get(i))
            .copied()
            .unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_sizes_round_trip_and_bad_ones_are_named() {
        let mut pwm = [0u16; 32];
        for (i, p) in pwm.iter_mut().enumerate() {
            *p = 1000 + i as u16;
        }
        for channels in [16u8, 32] {
            let mut packet = ServoPacket {
                frame_rate: 400,
                frame_count: 0x0102_0304,
                pwm,
                channels,
            };
            if channels == 16 {
                packet.pwm[16..].fill(0);
            }
            let bytes = packet.to_bytes();
            assert_eq!(bytes.len(), if channels == 16 { 40 } else { 72 });
            assert_eq!(ServoPacket::parse(&bytes), Ok(packet));
            assert_eq!(packet.output(10), 1009);
            assert_eq!(packet.output(0), 0);
            assert_eq!(packet.output(33), 0);
        }
        assert_eq!(
            ServoPacket::parse(&[0x1a, 0x48, 0x90]),
            Err(Malformed::TooShort { len: 3 })
        );
        let mut wrong = vec![0u8; 40];
        wrong[..2].copy_from_slice(&MAGIC_32.to_le_bytes());
        assert_eq!(
            ServoPacket::parse(&wrong),
            Err(Malformed::WrongLength {
                magic: MAGIC_32,
                len: 40,
                expected: 72
            })
        );
        wrong[..2].copy_from_slice(&1234u16.to_le_bytes());
        assert_eq!(
            ServoPacket::parse(&wrong),
            Err(Malformed::UnknownMagic { magic: 1234 })
        );
        wrong[..2].copy_from_slice(&MAGIC_16.to_le_bytes());
        assert_eq!(ServoPacket::parse(&wrong), Err(Malformed::ZeroFrameRate));
    }
}
