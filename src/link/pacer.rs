//! Simulated time against the wall clock at a speedup: how far the simulation may run this
//! turn, how long to wait before the next, and a fresh start when SIM_SPEEDUP changes or the
//! machine falls behind (never a burst to catch up). The wall time is passed in, so the
//! arithmetic is tested without sleeping.

use std::time::{Duration, Instant};

use super::Speedup;
use crate::time::SimTime;

/// Longest stretch of simulated time stepped in one turn, µs (keeps the loop responsive).
pub(super) const MAX_SIM_PER_TURN_US: u64 = 20_000;
/// Shortest wait between turns at a finite speedup.
const MIN_WAIT: Duration = Duration::from_micros(200);

#[derive(Debug)]
pub(super) struct Pacer {
    speedup: Speedup,
    /// The wall and simulated times that the current stretch is measured from.
    wall0: Instant,
    sim0: SimTime,
}

/// How far to step this turn.
#[derive(Debug, PartialEq)]
pub(super) struct Turn {
    /// Step while the simulated time is before this.
    pub until: SimTime,
    /// The wall clock wanted more than a turn may give: start measuring afresh afterwards.
    pub behind: bool,
}

impl Pacer {
    pub fn new(speedup: Speedup, wall: Instant, sim: SimTime) -> Self {
        Pacer {
            speedup,
            wall0: wall,
            sim0: sim,
        }
    }

    pub fn speedup(&self) -> Speedup {
        self.speedup
    }

    /// Follows SIM_SPEEDUP, which may change at any time: time is then measured afresh from
    /// here. True when it changed.
    pub fn follow(&mut self, wanted: Speedup, wall: Instant, sim: SimTime) -> bool {
        if wanted == self.speedup {
            return false;
        }
        self.speedup = wanted;
        self.restart(wall, sim);
        true
    }

    /// Where simulated time should be by `wall`, at most one turn's stretch past `sim`.
    pub fn turn(&self, wall: Instant, sim: SimTime) -> Turn {
        let limit = sim.after_micros(MAX_SIM_PER_TURN_US);
        match self.speedup {
            Speedup::Factor(f) => {
                let elapsed = wall.saturating_duration_since(self.wall0).as_secs_f64();
                let target = self.sim0.after_micros((elapsed * f * 1e6) as u64);
                Turn {
                    until: target.min(limit),
                    behind: target > limit,
                }
            }
            Speedup::Max => Turn {
                until: limit,
                behind: false,
            },
        }
    }

    /// Measures from (`wall`, `sim`) on: after falling behind, do not catch up in a burst later.
    pub fn restart(&mut self, wall: Instant, sim: SimTime) {
        self.wall0 = wall;
        self.sim0 = sim;
    }

    /// How long to wait for a frame before the next turn, for a physics step of `step_us`;
    /// None: do not wait, only let the other tasks run (`max`).
    pub fn wait(&self, step_us: u64) -> Option<Duration> {
        match self.speedup {
            Speedup::Max => None,
            Speedup::Factor(f) => Some(Duration::from_micros(step_us).div_f64(f).max(MIN_WAIT)),
        }
    }

    /// Simulated and wall seconds since the current stretch began.
    pub fn progress(&self, wall: Instant, sim: SimTime) -> (f64, f64) {
        let wall_s = wall.saturating_duration_since(self.wall0).as_secs_f64();
        (sim.micros_since(self.sim0) as f64 * 1e-6, wall_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: Duration = Duration::from_millis(1);

    #[test]
    fn at_a_factor_simulated_time_follows_the_wall_clock() {
        let wall0 = Instant::now();
        let sim0 = SimTime::ZERO.after_micros(5_000_000);
        let pacer = Pacer::new(Speedup::Factor(2.0), wall0, sim0);
        // 4 ms of wall time at 2x: 8 ms simulated.
        assert_eq!(
            pacer.turn(wall0 + 4 * MS, sim0),
            Turn {
                until: sim0.after_micros(8_000),
                behind: false
            }
        );
        // Already there: nothing to step.
        let at = sim0.after_micros(8_000);
        assert_eq!(pacer.turn(wall0 + 4 * MS, at).until, at);
        // 15 ms wall = 30 ms simulated, more than a turn's 20 ms: capped, and behind.
        assert_eq!(
            pacer.turn(wall0 + 15 * MS, sim0),
            Turn {
                until: sim0.after_micros(MAX_SIM_PER_TURN_US),
                behind: true
            }
        );
        assert_eq!(pacer.progress(wall0 + 15 * MS, at), (0.008, 0.015));
    }

    #[test]
    fn max_runs_a_whole_turn_and_never_waits() {
        let wall0 = Instant::now();
        let sim = SimTime::ZERO.after_micros(1_000);
        let pacer = Pacer::new(Speedup::Max, wall0, SimTime::ZERO);
        assert_eq!(
            pacer.turn(wall0, sim),
            Turn {
                until: sim.after_micros(MAX_SIM_PER_TURN_US),
                behind: false
            }
        );
        assert_eq!(pacer.wait(1000), None);
    }

    #[test]
    fn a_speedup_change_or_falling_behind_measures_afresh() {
        let wall0 = Instant::now();
        let mut pacer = Pacer::new(Speedup::Factor(1.0), wall0, SimTime::ZERO);
        let sim = SimTime::ZERO.after_micros(3_000);
        assert!(!pacer.follow(Speedup::Factor(1.0), wall0 + 10 * MS, sim));
        // Unchanged: still measured from the start (10 ms wall → 10 ms simulated).
        assert_eq!(
            pacer.turn(wall0 + 10 * MS, sim).until,
            SimTime::ZERO.after_micros(10_000)
        );
        assert!(pacer.follow(Speedup::Factor(4.0), wall0 + 10 * MS, sim));
        assert_eq!(pacer.speedup(), Speedup::Factor(4.0));
        // From (10 ms, 3 ms) on: 1 ms wall later is 4 ms simulated later.
        assert_eq!(
            pacer.turn(wall0 + 11 * MS, sim).until,
            sim.after_micros(4_000)
        );
        pacer.restart(wall0 + 50 * MS, sim);
        assert_eq!(pacer.turn(wall0 + 50 * MS, sim).until, sim);
    }

    #[test]
    fn the_wait_is_a_physics_step_of_wall_time_but_not_less_than_200_us() {
        let pacer = Pacer::new(Speedup::Factor(2.0), Instant::now(), SimTime::ZERO);
        assert_eq!(pacer.wait(1000), Some(Duration::from_micros(500)));
        let fast = Pacer::new(Speedup::Factor(100.0), Instant::now(), SimTime::ZERO);
        assert_eq!(fast.wait(1000), Some(MIN_WAIT));
    }
}
