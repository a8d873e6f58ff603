//! What happened since the last look, found by comparing the simulated vehicle's state with
//! what was seen before (the vehicle is only read): mode changes, arming, landing, failsafes,
//! the crash check, GPS glitches, mission progress, launches and the operator's texts. The
//! numbers are ArduPilot's (AP_Logger.h's LogEvent and LogErrorSubsystem, ModeReason.h).

use nalgebra::{Matrix3, Vector3};

use crate::sim::{FiredRound, SimVehicle};
use crate::time::SimTime;
use crate::vehicle::{ActiveFailsafes, FlightMode};

/// LogEvent.
pub mod event {
    pub const ARMED: u8 = 10;
    pub const DISARMED: u8 = 11;
    pub const LAND_COMPLETE: u8 = 18;
    pub const SET_HOME: u8 = 25;
    pub const NOT_LANDED: u8 = 28;
}

/// LogErrorSubsystem and the codes used with it.
pub mod error {
    pub const FAILSAFE_BATT: u8 = 6;
    pub const FAILSAFE_GCS: u8 = 8;
    pub const FAILSAFE_FENCE: u8 = 9;
    pub const GPS: u8 = 11;
    pub const CRASH_CHECK: u8 = 12;
    pub const EKFCHECK: u8 = 16;
    pub const FAILSAFE_EKFINAV: u8 = 17;
    /// ERROR_RESOLVED / FAILSAFE_RESOLVED / EKFCHECK_VARIANCE_CLEARED.
    pub const RESOLVED: u8 = 0;
    /// FAILSAFE_OCCURRED / CRASH_CHECK_CRASH.
    pub const OCCURRED: u8 = 1;
    /// EKFCHECK_BAD_VARIANCE / GPS_GLITCH.
    pub const BAD: u8 = 2;
}

/// ModeReason.
pub mod reason {
    pub const UNKNOWN: u8 = 0;
    pub const BATTERY_FAILSAFE: u8 = 4;
    pub const GCS_FAILSAFE: u8 = 5;
    pub const EKF_FAILSAFE: u8 = 6;
    pub const FENCE_BREACHED: u8 = 10;
    pub const INITIALISED: u8 = 26;
}

/// Mass and principal inertias, kg and kg·m².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    pub mass: f64,
    pub inertia: Vector3<f64>,
}

impl MassProperties {
    fn of(v: &SimVehicle) -> Self {
        let a = v.world().plant().airframe();
        let i: &Matrix3<f64> = &a.inertia;
        Self {
            mass: a.mass,
            inertia: Vector3::new(i[(0, 0)], i[(1, 1)], i[(2, 2)]),
        }
    }
}

/// One round that left, with the airframe before and after it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Launch {
    pub time: SimTime,
    pub round: FiredRound,
    /// None when more than one round left between two looks: only the first one's "before"
    /// and the last one's "after" are seen.
    pub before: Option<MassProperties>,
    pub after: Option<MassProperties>,
}

/// Something to log.
#[derive(Clone, Debug, PartialEq)]
pub enum Happening {
    Mode {
        mode: FlightMode,
        reason: u8,
    },
    Event(u8),
    Error {
        subsystem: u8,
        code: u8,
    },
    Text(String),
    /// AUTO started mission item `seq`.
    Command(usize),
    Launch(Box<Launch>),
}

/// The state last seen.
#[derive(Clone, Debug)]
pub struct Watch {
    seen: Option<Seen>,
}

#[derive(Clone, Debug)]
struct Seen {
    mode: FlightMode,
    reason: u8,
    armed: bool,
    landed: bool,
    home: Vector3<f64>,
    failsafes: ActiveFailsafes,
    crash_disarms: u32,
    gps_glitching: bool,
    events_said: u64,
    fire_attempts: u64,
    mission_seq: usize,
    mass: MassProperties,
}

impl Seen {
    fn of(v: &SimVehicle) -> Self {
        let ap = v.autopilot();
        Self {
            mode: ap.mode(),
            reason: reason::INITIALISED,
            armed: ap.is_armed(),
            landed: v.is_landed(),
            home: ap.home(),
            failsafes: ap.active_failsafes(),
            crash_disarms: ap.crash_disarms(),
            gps_glitching: v.world().estimator_status().gps_glitching,
            events_said: ap.events_said(),
            fire_attempts: v.fire_journal().last().map_or(0, |a| a.seq),
            mission_seq: ap.mission_seq(),
            mass: MassProperties::of(v),
        }
    }
}

impl Default for Watch {
    fn default() -> Self {
        Self::new()
    }
}

impl Watch {
    pub fn new() -> Self {
        Self { seen: None }
    }

    /// The mode now and why it was entered (INITIALISED before any change was seen).
    pub fn mode(&self, v: &SimVehicle) -> (FlightMode, u8) {
        match &self.seen {
            Some(s) => (s.mode, s.reason),
            None => (v.autopilot().mode(), reason::INITIALISED),
        }
    }

    /// What changed since the last call, in the order ArduPilot would log it. The first call
    /// only takes note.
    pub fn poll(&mut self, v: &SimVehicle, out: &mut Vec<Happening>) {
        let now = Seen::of(v);
        let Some(before) = self.seen.take() else {
            self.seen = Some(now);
            return;
        };
        let mut now = now;
        now.reason = before.reason;
        texts(v, before.events_said, now.events_said, out);
        if now.armed != before.armed {
            out.push(Happening::Event(if now.armed {
                event::ARMED
            } else {
                event::DISARMED
            }));
        }
        failsafes(&before, &now, out);
        if now.mode != before.mode {
            now.reason = mode_reason(&before.failsafes, &now.failsafes);
            out.push(Happening::Mode {
                mode: now.mode,
                reason: now.reason,
            });
        }
        if now.landed != before.landed {
            out.push(Happening::Event(if now.landed {
                event::LAND_COMPLETE
            } else {
                event::NOT_LANDED
            }));
        }
        if now.home != before.home {
            out.push(Happening::Event(event::SET_HOME));
        }
        let in_auto = now.mode == FlightMode::Auto;
        if in_auto && (now.mission_seq != before.mission_seq || before.mode != FlightMode::Auto) {
            out.push(Happening::Command(now.mission_seq));
        }
        launches(v, &before, &now, out);
        self.seen = Some(now);
    }
}

/// The operator's texts queued since the last look (the newest `said − seen` of those pending).
fn texts(v: &SimVehicle, seen: u64, said: u64, out: &mut Vec<Happening>) {
    let pending = v.autopilot().pending_events();
    let new = usize::try_from(said.saturating_sub(seen)).unwrap_or(usize::MAX);
    let from = pending.len().saturating_sub(new);
    out.extend(
        pending[from..]
            .iter()
            .map(|e| Happening::Text(e.text.clone())),
    );
}

fn failsafes(before: &Seen, now: &Seen, out: &mut Vec<Happening>) {
    let code = |on: bool| if on { error::OCCURRED } else { error::RESOLVED };
    let (b, n) = (&before.failsafes, &now.failsafes);
    for (was, is, subsystem) in [
        (b.gcs, n.gcs, error::FAILSAFE_GCS),
        (b.battery, n.battery, error::FAILSAFE_BATT),
        (b.fence, n.fence, error::FAILSAFE_FENCE),
    ] {
        if was != is {
            out.push(Happening::Error {
                subsystem,
                code: code(is),
            });
        }
    }
    if b.ekf != n.ekf {
        // ekf_check.cpp: the variance check, then the failsafe it triggers.
        let variance = if n.ekf { error::BAD } else { error::RESOLVED };
        out.push(Happening::Error {
            subsystem: error::EKFCHECK,
            code: variance,
        });
        out.push(Happening::Error {
            subsystem: error::FAILSAFE_EKFINAV,
            code: code(n.ekf),
        });
    }
    if now.gps_glitching != before.gps_glitching {
        let code = if now.gps_glitching {
            error::BAD
        } else {
            error::RESOLVED
        };
        out.push(Happening::Error {
            subsystem: error::GPS,
            code,
        });
    }
    if now.crash_disarms > before.crash_disarms {
        out.push(Happening::Error {
            subsystem: error::CRASH_CHECK,
            code: error::OCCURRED,
        });
    }
}

/// Why the mode changed, as far as the state shows: a failsafe that began with it.
fn mode_reason(before: &ActiveFailsafes, now: &ActiveFailsafes) -> u8 {
    if now.ekf && !before.ekf {
        reason::EKF_FAILSAFE
    } else if now.gcs && !before.gcs {
        reason::GCS_FAILSAFE
    } else if now.battery && !before.battery {
        reason::BATTERY_FAILSAFE
    } else if now.fence && !before.fence {
        reason::FENCE_BREACHED
    } else {
        reason::UNKNOWN
    }
}

/// Rounds that left since the last look (from the vehicle's fire journal).
fn launches(v: &SimVehicle, before: &Seen, now: &Seen, out: &mut Vec<Happening>) {
    let fired: Vec<_> = v
        .fire_journal()
        .filter(|a| a.seq > before.fire_attempts)
        .filter_map(|a| a.result.as_ref().ok().map(|r| (a.time, *r)))
        .collect();
    let last = fired.len().saturating_sub(1);
    for (i, (time, round)) in fired.into_iter().enumerate() {
        out.push(Happening::Launch(Box::new(Launch {
            time,
            round,
            before: (i == 0).then_some(before.mass),
            after: (i == last).then_some(now.mass),
        })));
    }
}
