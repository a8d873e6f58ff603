//! A test-side ArduPilot, written from libraries/SITL/SIM_JSON.cpp and SIM_JSON.h: it builds
//! servo packets byte by byte and reads replies the way ArduPilot's parser does (newlines to
//! string ends, the last complete line, `strstr` for `section` then `key`, a skip of the quote
//! and colon, atof for scalars and `sscanf("[%f, %f, %f]")` for vectors into floats; position
//! into doubles). A reply it accepts counts the frame, as ArduPilot's `frame_counter++`.

/// SIM_JSON.h's magic numbers.
pub const MAGIC_16: u16 = 18458;
pub const MAGIC_32: u16 = 29569;

/// What ArduPilot keeps of an accepted reply (its `state`), in its own types.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    pub timestamp_s: f64,
    pub gyro: [f32; 3],
    pub accel_body: [f32; 3],
    pub position: [f64; 3],
    pub velocity: [f32; 3],
    /// q1..q4 = w, x, y, z.
    pub quaternion: [f32; 4],
    pub rng_1: Option<f32>,
}

impl State {
    /// Heading (yaw of the quaternion), rad, clockwise from north.
    pub fn yaw(&self) -> f64 {
        let [w, x, y, z] = self.quaternion.map(f64::from);
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
    }
    pub fn roll(&self) -> f64 {
        let [w, x, y, z] = self.quaternion.map(f64::from);
        (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y))
    }
    pub fn pitch(&self) -> f64 {
        let [w, x, y, z] = self.quaternion.map(f64::from);
        (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin()
    }
}

pub struct ArduPilot {
    pub frame_rate: u16,
    pub frame_count: u32,
    /// 16 or 32.
    pub channels: usize,
    /// SERVO1..SERVO32, µs.
    pub pwm: [u16; 32],
    /// The receive buffer (`sensor_buffer`): bytes after the last parsed line stay in it.
    buffer: Vec<u8>,
}

impl ArduPilot {
    /// 400 Hz, 16 channels, every output at 1000 µs (ArduCopter disarmed).
    pub fn new() -> Self {
        Self {
            frame_rate: 400,
            frame_count: 0,
            channels: 16,
            pwm: [1000; 32],
            buffer: Vec::new(),
        }
    }

    /// `output_servos`: the packet as it goes on the wire.
    pub fn packet(&self) -> Vec<u8> {
        let magic = if self.channels == 32 {
            MAGIC_32
        } else {
            MAGIC_16
        };
        let mut out = Vec::new();
        out.extend_from_slice(&magic.to_le_bytes());
        out.extend_from_slice(&self.frame_rate.to_le_bytes());
        out.extend_from_slice(&self.frame_count.to_le_bytes());
        for p in &self.pwm[..self.channels] {
            out.extend_from_slice(&p.to_le_bytes());
        }
        out
    }

    /// `recv_fdm`: takes one datagram; Some(state) when it completes a line with every
    /// mandatory field (the frame then counts).
    pub fn receive(&mut self, datagram: &[u8]) -> Option<State> {
        self.buffer
            .extend(datagram.iter().map(|&b| if b == b'\n' { 0 } else { b }));
        let p2 = self.buffer.iter().rposition(|&b| b == 0)?;
        if p2 == 0 {
            return None;
        }
        let p1 = self.buffer[..p2].iter().rposition(|&b| b == 0)?;
        let line = String::from_utf8_lossy(&self.buffer[p1 + 1..p2]).into_owned();
        self.buffer.drain(..p2);
        let state = parse_sensors(&line)?;
        self.frame_count += 1;
        Some(state)
    }
}

/// `strstr` from `from`: the byte offset of `needle` at or after it.
fn strstr(text: &str, from: usize, needle: &str) -> Option<usize> {
    text.get(from..)?.find(needle).map(|i| from + i)
}

/// Where a key's value starts, as `parse_sensors` finds it: the section, one past its length,
/// the key, then two past the key's length (the closing quote and the colon).
fn value_at<'a>(json: &'a str, section: &str, key: &str) -> Option<&'a str> {
    let p = strstr(json, 0, section)? + section.len() + 1;
    let p = strstr(json, p, key)? + key.len() + 2;
    json.get(p..)
}

/// The longest prefix of `s` that C's strtod reads as a number, and what follows.
fn strtod(s: &str) -> Option<(f64, &str)> {
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() && b[i].is_ascii_whitespace() {
        i += 1;
    }
    let start = i;
    if i < b.len() && (b[i] == b'-' || b[i] == b'+') {
        i += 1;
    }
    let digits = |i: &mut usize| {
        let s = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i > s
    };
    let mut any = digits(&mut i);
    if i < b.len() && b[i] == b'.' {
        i += 1;
        any |= digits(&mut i);
    }
    if !any {
        return None;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'-' || b[j] == b'+') {
            j += 1;
        }
        if digits(&mut j) {
            i = j;
        }
    }
    Some((s[start..i].parse().ok()?, &s[i..]))
}

fn atof(s: &str) -> f64 {
    strtod(s).map_or(0.0, |(x, _)| x)
}

/// `sscanf(p, "[%f, %f, ...]")`: how many conversions succeed decides acceptance.
fn scan_vector<const N: usize>(s: &str) -> Option<[f64; N]> {
    let mut rest = s.strip_prefix('[')?;
    let mut out = [0.0; N];
    for (i, slot) in out.iter_mut().enumerate() {
        let (x, after) = strtod(rest)?;
        *slot = x;
        rest = after;
        if i + 1 < N {
            // ", " in the format: the comma, then any white space (or none).
            rest = rest.strip_prefix(',')?.trim_start();
        }
    }
    Some(out)
}

/// `parse_sensors` for the keys the physics sends; None if a mandatory one is missing or a
/// vector fails to parse, or without an attitude.
pub fn parse_sensors(json: &str) -> Option<State> {
    let f3 = |v: [f64; 3]| v.map(|x| x as f32);
    let timestamp_s = atof(value_at(json, "", "timestamp")?);
    let gyro = f3(scan_vector::<3>(value_at(json, "imu", "gyro")?)?);
    let accel_body = f3(scan_vector::<3>(value_at(json, "imu", "accel_body")?)?);
    let position = value_at(json, "", "position").map_or(Some([0.0; 3]), scan_vector::<3>)?;
    let quaternion = scan_vector::<4>(value_at(json, "", "quaternion")?)?.map(|x| x as f32);
    let velocity = f3(scan_vector::<3>(value_at(json, "", "velocity")?)?);
    let rng_1 = value_at(json, "", "rng_1").map(|v| atof(v) as f32);
    Some(State {
        timestamp_s,
        gyro,
        accel_body,
        position,
        velocity,
        quaternion,
        rng_1,
    })
}

/// AP_MotorsMulticopter's output chain for one motor: thrust demand t (0..1) linearised with
/// MOT_THST_EXPO into a throttle ratio, then MOT_SPIN_MIN..MAX of MOT_PWM_MIN..MAX.
pub fn thrust_to_pwm(t: f64, expo: f64, spin_min: f64, spin_max: f64) -> u16 {
    let t = t.clamp(0.0, 1.0);
    let a = if expo == 0.0 {
        t
    } else {
        ((expo - 1.0) + ((1.0 - expo).powi(2) + 4.0 * expo * t).sqrt()) / (2.0 * expo)
    };
    let actuator = spin_min + (spin_max - spin_min) * a;
    (1000.0 + 1000.0 * actuator).round() as u16
}

/// ArduCopter's QUAD/X factors (AP_MotorsMatrix, normalised to 0.5) for outputs 1–4:
/// (roll, pitch, yaw). Positive roll is right wing down, pitch nose up, yaw clockwise.
pub const QUAD_X_FACTORS: [(f64, f64, f64); 4] = [
    (-0.5, 0.5, 0.5),   // 1 front-right, CCW
    (0.5, -0.5, 0.5),   // 2 rear-left, CCW
    (0.5, 0.5, -0.5),   // 3 front-left, CW
    (-0.5, -0.5, -0.5), // 4 rear-right, CW
];
