//! The lockstep with ArduPilot, sans-IO: a datagram in, the reply to send back out.
//!
//! ArduPilot sends its servo outputs for the next frame and waits for the state at the frame's
//! end; it counts a frame only once it has accepted the reply (SIM_JSON.cpp). So:
//! - a new frame count: fire if the launcher wires say so, step the world 1/frame_rate, reply;
//! - the same count again: ArduPilot lost the reply or gave up waiting: the same bytes again,
//!   without stepping;
//! - a lower count: a new ArduPilot process: the world starts again, then the frame is stepped;
//! - anything that is not a servo packet: counted and ignored (no reply).

use std::collections::VecDeque;

use super::packet::{Malformed, ServoPacket};
use super::reply::{NO_ECHO_M, SensorReply};
use super::servos::{LAUNCHER_ARM_OUTPUT, LAUNCHER_FIRE_OUTPUT, LauncherWires, rotor_commands};
use crate::sim::{ExternalWorld, FireAttempt};
use crate::time::SimTime;

/// Events kept for the caller between polls; older ones are dropped (and counted) beyond this.
const EVENT_QUEUE_LEN: usize = 64;

/// What happened that the caller may want to print or record.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// The trigger fired: the round and its score, or why nothing left the tube.
    Fire {
        frame_count: u32,
        /// Simulated time since the core was made, restarts included (`session_time`).
        session_time: SimTime,
        /// Boxed: a fired round carries its shot, much larger than a restart.
        attempt: Box<FireAttempt>,
    },
    /// ArduPilot started again (its frame count went back): the world was reset.
    Restart {
        last_frame: u32,
        frame_count: u32,
        session_time: SimTime,
    },
}

/// Counts since the core was made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// New frames stepped and answered.
    pub frames: u64,
    /// Re-sent frames answered again without stepping.
    pub repeats: u64,
    /// Resets after ArduPilot restarted.
    pub restarts: u64,
    /// Frame counts that never arrived (a jump forward); the next frame is stepped as usual.
    pub skipped: u64,
    /// Datagrams that were not servo packets.
    pub malformed: u64,
    /// Events dropped because nobody polled them.
    pub events_dropped: u64,
}

/// Frame lengths in whole microseconds whose sum never drifts from frames/frame_rate: the
/// fraction of a microsecond left over is carried to the next frame (at 400 Hz every frame is
/// 2500 µs; at 1200 Hz they are 833, 833 and 834 µs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct FrameClock {
    rate: u32,
    /// Carried time, in 1/rate µs (less than one µs).
    carry: u64,
}

impl FrameClock {
    fn next_frame_us(&mut self, frame_rate: u16) -> u64 {
        let rate = u32::from(frame_rate).max(1);
        if rate != self.rate {
            // Re-express the carried fraction in the new rate's units (below 1 µs either way).
            self.carry = match self.rate {
                0 => 0,
                old => self.carry * u64::from(rate) / u64::from(old),
            };
            self.rate = rate;
        }
        let total = 1_000_000 + self.carry;
        self.carry = total % u64::from(rate);
        total / u64::from(rate)
    }
}

/// ArduPilot's physics: the world, the wires from its outputs and the lockstep state.
#[derive(Clone, Debug)]
pub struct PhysicsCore {
    world: ExternalWorld,
    clock: FrameClock,
    wires: LauncherWires,
    last_frame: Option<u32>,
    /// Simulated time of the worlds before the last restart, µs.
    before_restart_us: u64,
    reply: String,
    stats: Stats,
    events: VecDeque<Event>,
}

impl PhysicsCore {
    pub fn new(world: ExternalWorld) -> Self {
        Self {
            world,
            clock: FrameClock::default(),
            wires: LauncherWires::default(),
            last_frame: None,
            before_restart_us: 0,
            reply: String::with_capacity(320),
            stats: Stats::default(),
            events: VecDeque::new(),
        }
    }

    /// Takes one datagram from ArduPilot; returns the reply to send to its source, or why the
    /// datagram was ignored.
    pub fn handle(&mut self, datagram: &[u8]) -> Result<&[u8], Malformed> {
        let packet = match ServoPacket::parse(datagram) {
            Ok(p) => p,
            Err(e) => {
                self.stats.malformed += 1;
                return Err(e);
            }
        };
        let count = packet.frame_count;
        match self.last_frame {
            Some(last) if count == last => {
                self.stats.repeats += 1;
                return Ok(self.reply.as_bytes());
            }
            Some(last) if count < last => self.restart(last, count),
            Some(last) => self.stats.skipped += u64::from(count - last - 1),
            None => {}
        }
        self.frame(&packet);
        self.last_frame = Some(count);
        self.stats.frames += 1;
        Ok(self.reply.as_bytes())
    }

    fn restart(&mut self, last_frame: u32, frame_count: u32) {
        self.before_restart_us += self.world.time().as_micros();
        self.world.reset();
        self.clock = FrameClock::default();
        self.wires = LauncherWires::default();
        self.stats.restarts += 1;
        self.push_event(Event::Restart {
            last_frame,
            frame_count,
            session_time: self.session_time(),
        });
    }

    /// A new frame: the launcher acts at the frame's start, then the world runs to its end.
    fn frame(&mut self, packet: &ServoPacket) {
        let arm = packet.output(LAUNCHER_ARM_OUTPUT);
        let fire = packet.output(LAUNCHER_FIRE_OUTPUT);
        if self.wires.update(arm, fire) {
            let attempt = self.world.fire();
            self.push_event(Event::Fire {
                frame_count: packet.frame_count,
                session_time: self.session_time(),
                attempt: Box::new(attempt),
            });
        }
        let omega_max = self.world.config().airframe.omega_max;
        let command = rotor_commands(|n| packet.output(n), omega_max);
        let duration_us = self.clock.next_frame_us(packet.frame_rate);
        self.world.step(&command, duration_us);
        self.sensor_reply().write(&mut self.reply);
    }

    /// The state the reply reports now.
    pub fn sensor_reply(&self) -> SensorReply {
        let s = self.world.state();
        SensorReply {
            time: self.world.time(),
            gyro_frd: s.rate,
            accel_frd: self.world.specific_force(),
            position_ned: s.position,
            velocity_ned: s.velocity,
            attitude: s.attitude,
            range_m: self.world.boresight_range().unwrap_or(NO_ECHO_M),
        }
    }

    fn push_event(&mut self, event: Event) {
        if self.events.len() == EVENT_QUEUE_LEN {
            self.events.pop_front();
            self.stats.events_dropped += 1;
        }
        self.events.push_back(event);
    }

    /// The oldest event not yet taken.
    pub fn poll_event(&mut self) -> Option<Event> {
        self.events.pop_front()
    }

    /// The last reply sent (None before the first frame).
    pub fn last_reply(&self) -> Option<&[u8]> {
        self.last_frame.map(|_| self.reply.as_bytes())
    }

    pub fn stats(&self) -> Stats {
        self.stats
    }

    pub fn world(&self) -> &ExternalWorld {
        &self.world
    }

    /// Simulated time since the core was made: the world's own clock starts again at each
    /// restart (ArduPilot's does too), this one goes on, for logs that span restarts.
    pub fn session_time(&self) -> SimTime {
        SimTime::from_micros(self.before_restart_us + self.world.time().as_micros())
    }

    /// The frame count of the last frame stepped.
    pub fn last_frame(&self) -> Option<u32> {
        self.last_frame
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_lengths_sum_exactly() {
        let mut clock = FrameClock::default();
        assert!((0..400).all(|_| clock.next_frame_us(400) == 2500));
        let us: Vec<u64> = (0..1200).map(|_| clock.next_frame_us(1200)).collect();
        assert_eq!(us.iter().sum::<u64>(), 1_000_000);
        assert_eq!(&us[..3], &[833, 833, 834]);
        // A rate change keeps less than a microsecond of carry.
        clock.next_frame_us(1200);
        let after = clock.next_frame_us(7);
        assert_eq!(after, 142_857);
    }
}
