//! ArduCopter's motor test (MAV_CMD_DO_MOTOR_TEST, QGroundControl's Motors page): on the
//! ground and disarmed, one motor spins at a given throttle for a given time; with a count
//! above one the next motors of the test sequence follow, each for that time.
//!
//! Motors are named as ArduCopter names them: `seq` is the position in its test sequence
//! (clockwise from the front-right, `frames::ARDUCOPTER_TEST_SEQUENCE`).

use super::refusal::Refusal;
use crate::frames::{ARDUCOPTER_TEST_SEQUENCE, rotor_of_arducopter_output};
use crate::time::SimTime;

/// ArduCopter's longest test (MOTOR_TEST_TIMEOUT_SEC), s.
pub const MAX_SECONDS: f64 = 600.0;

/// How the throttle is given (MOTOR_TEST_THROTTLE_TYPE).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TestThrottle {
    /// 0–100 %.
    Percent(f64),
    /// An output pulse, µs (1000 = stopped, 2000 = full).
    Pwm(f64),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorTest {
    /// First motor, by test sequence (1-based).
    first_seq: u8,
    count: u8,
    /// 0..=1 of the largest rotor speed.
    fraction: f64,
    per_motor_us: u64,
    started: SimTime,
}

impl MotorTest {
    /// Checks a request; `armed`/`landed` are the vehicle's state.
    pub fn start(
        seq: f64,
        throttle: TestThrottle,
        seconds: f64,
        count: f64,
        now: SimTime,
        (armed, landed): (bool, bool),
    ) -> Result<Self, Refusal> {
        if armed {
            return Err(Refusal("Must be disarmed for motor test".into()));
        }
        if !landed {
            return Err(Refusal("Motor Test: vehicle not landed".into()));
        }
        let motors = ARDUCOPTER_TEST_SEQUENCE.len() as f64;
        if !(seq >= 1.0 && seq <= motors && seq.fract() == 0.0) {
            return Err(Refusal(format!("Motor Test: no motor {seq} (1-4)")));
        }
        let fraction = match throttle {
            TestThrottle::Percent(p) if (0.0..=100.0).contains(&p) => p / 100.0,
            TestThrottle::Pwm(us) if (800.0..=2200.0).contains(&us) => {
                ((us - 1000.0) / 1000.0).clamp(0.0, 1.0)
            }
            TestThrottle::Percent(p) => {
                return Err(Refusal(format!("Motor Test: throttle {p} % (0-100)")));
            }
            TestThrottle::Pwm(us) => {
                return Err(Refusal(format!("Motor Test: PWM {us} (800-2200)")));
            }
        };
        if !(seconds > 0.0 && seconds.is_finite()) {
            return Err(Refusal(format!("Motor Test: timeout {seconds} s")));
        }
        let count = if count.is_finite() && count >= 1.0 {
            count.min(motors) as u8
        } else {
            1
        };
        Ok(Self {
            first_seq: seq as u8,
            count,
            fraction,
            per_motor_us: (seconds.min(MAX_SECONDS) * 1e6) as u64,
            started: now,
        })
    }

    /// The rotor (paper order) spinning now and its speed as a fraction of the largest, or None
    /// when the test is over.
    pub fn output(&self, now: SimTime) -> Option<(usize, f64)> {
        let n = now.micros_since(self.started) / self.per_motor_us.max(1);
        if n >= u64::from(self.count) {
            return None;
        }
        let len = ARDUCOPTER_TEST_SEQUENCE.len();
        let index = (usize::from(self.first_seq) - 1 + n as usize) % len;
        let rotor = rotor_of_arducopter_output(ARDUCOPTER_TEST_SEQUENCE[index])?;
        Some((rotor, self.fraction))
    }
}
