//! A recorded session as it happens, sans-IO: each `observe` looks at the vehicle (about every
//! 10 ms of simulated time), plays the scheduled instructor events that are due, and returns
//! what changed as journal lines: mode, arming, launcher, fire commands and shots, failsafes,
//! the instructor's live SIM_* changes, and the rules broken. The scoring itself is
//! `crate::debrief::build`, a function of the journal, so `firedrone-sitl debrief` gives the
//! same answer from the files.

use std::collections::BTreeMap;

use nalgebra::Vector3;

use super::task::{RuleKind, Schedule, TrainingTask, Trigger};
use crate::debrief::{
    EventEntry, JournalLine, JournalStart, ParamChange, Shot, TimelineEntry, VehicleInfo, Violation,
};
use crate::dynamics::{Facade, Impact};
use crate::faults::InjectedFaults;
use crate::frames::ned_from_paper;
use crate::params::{PARAMS, ParamSet};
use crate::sim::scenario::Point;
use crate::sim::{FiredRound, SimVehicle};
use crate::time::SimTime;
use crate::vehicle::{ActiveFailsafes, FlightMode};
use crate::vocab::{EndReason, EventKind, Failsafe, ShotResult, TimelineKind};

/// SIM_SHOVE_TIME returns to 0 by itself when a shove ends: that is not the instructor.
const SHOVE_TIME: &str = "SIM_SHOVE_TIME";
/// A vehicle that flew and has been disarmed this long has ended its flight wherever it is
/// (disarmed in the air, fallen, wrecked: the land detector only judges an armed vehicle), s.
const DISARMED_END_S: f64 = 5.0;

/// The vehicle's state last time, to see what changed.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Seen {
    mode: FlightMode,
    armed: bool,
    airborne: bool,
    launcher_armed: bool,
    failsafes: ActiveFailsafes,
    crash_disarms: u32,
    wrecked: bool,
}

impl Seen {
    fn of(v: &SimVehicle) -> Self {
        let a = v.autopilot();
        Seen {
            mode: a.mode(),
            armed: a.is_armed(),
            airborne: !v.is_landed(),
            launcher_armed: a.launcher().is_armed(),
            failsafes: a.active_failsafes(),
            crash_disarms: a.crash_disarms(),
            wrecked: v.world().plant().crashed(),
        }
    }
}

pub struct Session {
    task: Option<TrainingTask>,
    facade: Option<Facade>,
    launch_point: Option<Vector3<f64>>,
    start: SimTime,
    seen: Seen,
    params: Vec<f64>,
    faults: InjectedFaults,
    fire_seq: u64,
    /// When each trigger first happened, s from the start.
    triggered: BTreeMap<&'static str, f64>,
    events_done: Vec<bool>,
    time_limit_passed: bool,
    flown: bool,
    over: bool,
    /// Nothing observed yet: the first look notes the mode the session starts in.
    first: bool,
    /// Since when the vehicle, having flown, has been disarmed (s from the start).
    disarmed_since: Option<f64>,
    /// A crash was noted in this arming (a wreck is then also disarmed by the crash check:
    /// one crash, not two).
    crashed: bool,
}

/// A timeline entry at `t_s`.
fn timeline(out: &mut Vec<JournalLine>, t_s: f64, kind: TimelineKind, text: String) {
    out.push(JournalLine::Timeline(TimelineEntry { t_s, kind, text }));
}

/// `point` in the local NED frame (the paper frame's origin is home).
fn ned(point: Point) -> Vector3<f64> {
    ned_from_paper(Vector3::new(point.x_m, point.y_m, point.z_m))
}

/// The parameters of `params` that differ from `defaults` (the journal's start line).
pub fn params_changed(params: &ParamSet, defaults: &ParamSet) -> Vec<ParamChange> {
    PARAMS
        .iter()
        .enumerate()
        .filter(|(i, _)| params.value(*i).to_bits() != defaults.value(*i).to_bits())
        .map(|(i, d)| ParamChange {
            name: d.mav_name.into(),
            value: params.value(i) * d.mav_scale,
            default: defaults.value(i) * d.mav_scale,
        })
        .collect()
}

/// A round that left at `t_s`, as a journal says it: the timeline's fire line and the shot,
/// scored against `facade` (where it met the wall, seen from the launch point) and measured
/// from `launch_point` (NED). Also the JSON physics' recorder's, for ArduCopter's shots.
pub fn fired_round(
    t_s: f64,
    round: &FiredRound,
    facade: Option<&Facade>,
    launch_point: Option<Vector3<f64>>,
) -> (JournalLine, Shot) {
    let impact = round.impact.as_ref();
    let wall = |i: &Impact| -> Option<(f64, f64)> {
        let f = facade?;
        i.miss_distance?;
        let offset = i.point - f.window_centre;
        // Seen from the launch point, looking at the wall (along −normal): right and up.
        let up = Vector3::new(0.0, 0.0, -1.0);
        let right = (-f.normal).cross(&up);
        Some((offset.dot(&right), offset.dot(&up)))
    };
    let on_wall = impact.and_then(wall);
    let shot = Shot {
        round: round.round,
        t_s,
        result: impact.map_or(ShotResult::NotScored, |i| i.outcome.into()),
        miss_m: impact.and_then(|i| i.miss_distance),
        impact_right_m: on_wall.map(|w| w.0),
        impact_up_m: on_wall.map(|w| w.1),
        speed_mps: round.speed,
        tilt_deg: round.tilt.to_degrees(),
        from_launch_point_m: launch_point.map(|p| (round.position - p).norm()),
        launch_frame: None,
    };
    let text = format!("Rocket {} fired: {}", round.round, shot.result);
    let line = JournalLine::Timeline(TimelineEntry {
        t_s,
        kind: TimelineKind::Fire,
        text,
    });
    (line, shot)
}

impl Session {
    /// A session starting now on `vehicle`, against `task` if there is one (it then sets the
    /// vehicle's facade). `defaults` is the built-in parameter set the start line compares with.
    pub fn start(
        task: Option<TrainingTask>,
        vehicle: &mut SimVehicle,
        defaults: &ParamSet,
        start_unix_us: u64,
    ) -> (Self, JournalLine) {
        if let Some(t) = &task {
            vehicle.set_site(Some(crate::camera::Site {
                facade: t.facade,
                launch_point: ned(t.launch_point),
            }));
        }
        let params_changed = params_changed(vehicle.params(), defaults);
        let start_line = JournalLine::Start(JournalStart {
            start_utc: crate::time::rfc3339_utc(start_unix_us),
            start_unix_us,
            vehicle: VehicleInfo {
                sysid: vehicle.autopilot().sysid(),
                software: format!("firedrone-sitl {}", env!("CARGO_PKG_VERSION")),
                autopilot: "ArduCopter-compatible".into(),
            },
            task: task.as_ref().map(TrainingTask::info),
            site: task.as_ref().map(TrainingTask::site),
            params_changed,
        });
        let session = Session {
            facade: task.as_ref().map(|t| t.facade),
            launch_point: task.as_ref().map(|t| ned(t.launch_point)),
            events_done: vec![false; task.as_ref().map_or(0, |t| t.events.len())],
            task,
            start: vehicle.time(),
            seen: Seen::of(vehicle),
            params: (0..PARAMS.len())
                .map(|i| vehicle.params().value(i))
                .collect(),
            faults: vehicle.injected_faults(),
            fire_seq: vehicle.fire_journal().last().map_or(0, |a| a.seq),
            triggered: BTreeMap::new(),
            time_limit_passed: false,
            flown: false,
            over: false,
            first: true,
            disarmed_since: None,
            crashed: false,
        };
        (session, start_line)
    }

    /// Whether the training session is over: the vehicle flew and is disarmed, and either
    /// landed or disarmed for 5 s (a crash, a disarm in the air). Only with a task; a plain
    /// recording runs until the process ends.
    pub fn is_over(&self) -> bool {
        self.over
    }

    /// Simulated seconds since the start.
    pub fn elapsed(&self, now: SimTime) -> f64 {
        now.micros_since(self.start) as f64 * 1e-6
    }

    /// The closing line.
    pub fn end(&self, vehicle: &SimVehicle, reason: EndReason) -> JournalLine {
        JournalLine::End {
            t_s: self.elapsed(vehicle.time()),
            reason,
        }
    }

    fn penalty(&self, kind: RuleKind) -> Option<f64> {
        Some(self.task.as_ref()?.rule(kind)?.penalty)
    }

    fn violate(&self, out: &mut Vec<JournalLine>, t_s: f64, kind: RuleKind, text: String) {
        if let Some(penalty) = self.penalty(kind) {
            out.push(JournalLine::Violation(Violation {
                t_s,
                rule: kind.word().into(),
                text,
                penalty,
            }));
        }
    }

    fn trigger(&mut self, trigger: Trigger, t_s: f64) {
        self.triggered.entry(trigger.word()).or_insert(t_s);
    }

    /// Looks at the vehicle, plays due events, and appends what happened to `out`.
    pub fn observe(&mut self, v: &mut SimVehicle, out: &mut Vec<JournalLine>) {
        let t = self.elapsed(v.time());
        let now = Seen::of(v);
        let was = self.seen;
        let truth = v.world().plant().state().position;
        let from_launch_point = self.launch_point.map(|p| (truth - p).norm());
        self.note_states(now, was, t, from_launch_point, out);
        self.note_failsafes(now.failsafes, was.failsafes, t, out);
        self.note_crash(now, was, t, out);
        self.note_fire_attempts(v, t, out);
        // The instructor, live: SIM_* changes from a GCS, and failures injected.
        self.note_live_changes(v, t, out);
        // The instructor, scheduled.
        self.play_due_events(v, t, out);
        self.note_time_limit(t, out);
        self.seen = now;
        self.note_end(now, t);
    }

    /// Mode, arming, take-off and landing, the launcher; the triggers they are.
    fn note_states(
        &mut self,
        now: Seen,
        was: Seen,
        t: f64,
        from_launch_point: Option<f64>,
        out: &mut Vec<JournalLine>,
    ) {
        if std::mem::take(&mut self.first) || now.mode != was.mode {
            timeline(out, t, TimelineKind::Mode, now.mode.name().into());
        }
        if now.armed != was.armed {
            let (kind, text) = if now.armed {
                (TimelineKind::Armed, "Armed")
            } else {
                (TimelineKind::Disarmed, "Disarmed")
            };
            timeline(out, t, kind, text.into());
        }
        if now.airborne != was.airborne {
            if now.airborne {
                self.flown = true;
                self.trigger(Trigger::Airborne, t);
                timeline(out, t, TimelineKind::Airborne, "Took off".into());
            } else {
                timeline(out, t, TimelineKind::Landed, "Landed".into());
            }
        }
        if now.launcher_armed != was.launcher_armed {
            if now.launcher_armed {
                self.trigger(Trigger::LauncherArmed, t);
                let text = match from_launch_point {
                    Some(d) => format!("Launcher armed {d:.1} m from the launch point"),
                    None => "Launcher armed".into(),
                };
                timeline(out, t, TimelineKind::LauncherArmed, text);
                if let (Some(d), Some(task)) = (from_launch_point, &self.task)
                    && d > task.launch_point_radius_m
                {
                    let r = task.launch_point_radius_m;
                    self.violate(
                        out,
                        t,
                        RuleKind::LauncherArmedAway,
                        format!("launcher armed {d:.1} m from the launch point (allowed {r} m)"),
                    );
                }
            } else {
                timeline(out, t, TimelineKind::LauncherSafe, "Launcher safe".into());
            }
        }
        if let Some(d) = from_launch_point
            && let Some(task) = &self.task
            && d <= task.launch_point_radius_m
        {
            self.trigger(Trigger::AtLaunchPoint, t);
        }
    }

    /// Each failsafe as it starts (a fence breach is its own rule).
    fn note_failsafes(
        &self,
        fs: ActiveFailsafes,
        fs_was: ActiveFailsafes,
        t: f64,
        out: &mut Vec<JournalLine>,
    ) {
        for (on, was_on, failsafe, rule) in [
            (fs.gcs, fs_was.gcs, Failsafe::Gcs, RuleKind::Failsafe),
            (
                fs.battery,
                fs_was.battery,
                Failsafe::Battery,
                RuleKind::Failsafe,
            ),
            (fs.ekf, fs_was.ekf, Failsafe::Ekf, RuleKind::Failsafe),
            (
                fs.fence,
                fs_was.fence,
                Failsafe::Fence,
                RuleKind::FenceBreach,
            ),
        ] {
            if on && !was_on {
                out.push(JournalLine::Event(EventEntry {
                    t_s: t,
                    kind: EventKind::Failsafe,
                    text: failsafe.text().into(),
                    set: BTreeMap::new(),
                }));
                let broken = match failsafe {
                    Failsafe::Fence => "fence breached",
                    other => other.text(),
                };
                self.violate(out, t, rule, broken.into());
            }
        }
    }

    /// A crash, once an arming: the crash check's disarm or the vehicle down on its side.
    fn note_crash(&mut self, now: Seen, was: Seen, t: f64, out: &mut Vec<JournalLine>) {
        if now.armed && !was.armed {
            self.crashed = false;
        }
        let crash = now.crash_disarms > was.crash_disarms || (now.wrecked && !was.wrecked);
        if crash && !std::mem::replace(&mut self.crashed, true) {
            timeline(out, t, TimelineKind::Crash, "Crashed".into());
            self.violate(out, t, RuleKind::Crash, "the vehicle crashed".into());
        }
    }

    /// The fire commands since the last look (`SimVehicle::fire_journal`): shots and refusals.
    fn note_fire_attempts(&mut self, v: &SimVehicle, t: f64, out: &mut Vec<JournalLine>) {
        let attempts: Vec<_> = v
            .fire_journal()
            .filter(|a| a.seq > self.fire_seq)
            .cloned()
            .collect();
        if let Some(first) = attempts.first()
            && first.seq > self.fire_seq + 1
        {
            // More attempts than the vehicle keeps arrived between two looks.
            let lost = first.seq - self.fire_seq - 1;
            timeline(
                out,
                t,
                TimelineKind::FireRefused,
                format!("{lost} more fire commands within 10 ms, not recorded one by one"),
            );
        }
        for a in attempts {
            self.fire_seq = a.seq;
            let at = self.elapsed(a.time);
            match a.result {
                Ok(round) => {
                    self.trigger(Trigger::Fired, at);
                    let (fired, shot) =
                        fired_round(at, &round, self.facade.as_ref(), self.launch_point);
                    out.push(fired);
                    if self.facade.is_some() && shot.result != ShotResult::ThroughWindow {
                        let miss = shot
                            .miss_m
                            .map_or(String::new(), |m| format!(", {m:.2} m from the centre"));
                        self.violate(
                            out,
                            at,
                            RuleKind::MissedShot,
                            format!("rocket {}: {}{miss}", round.round, shot.result),
                        );
                    }
                    out.push(JournalLine::Shot(shot));
                }
                Err(reason) => {
                    timeline(out, at, TimelineKind::FireRefused, reason.clone());
                    self.violate(out, at, RuleKind::FireRefused, reason);
                }
            }
        }
    }

    /// Still flying at the time limit: once.
    fn note_time_limit(&mut self, t: f64, out: &mut Vec<JournalLine>) {
        if let Some(task) = &self.task
            && !self.time_limit_passed
            && t > task.time_limit_s
        {
            self.time_limit_passed = true;
            let limit = task.time_limit_s;
            self.violate(
                out,
                t,
                RuleKind::TimeLimit,
                format!("still flying at the time limit ({limit} s)"),
            );
        }
    }

    /// The session is over once the vehicle has flown and is disarmed, landed or for
    /// `DISARMED_END_S` wherever it is.
    fn note_end(&mut self, now: Seen, t: f64) {
        if !self.flown || now.armed {
            self.disarmed_since = None;
        } else {
            let since = *self.disarmed_since.get_or_insert(t);
            if self.task.is_some() && (!now.airborne || t - since >= DISARMED_END_S) {
                self.over = true;
            }
        }
    }

    fn note_live_changes(&mut self, v: &SimVehicle, t: f64, out: &mut Vec<JournalLine>) {
        for (i, def) in PARAMS.iter().enumerate() {
            let value = v.params().value(i);
            if value.to_bits() == self.params[i].to_bits() {
                continue;
            }
            self.params[i] = value;
            // Old and new names of one setting (SIM_GPS_DISABLE, SIM_GPS1_ENABLE) change
            // together: one change, logged once.
            if let Some((j, _)) = crate::params::linked(i, value) {
                self.params[j] = v.params().value(j);
            }
            if !def.mav_name.starts_with("SIM_") || (def.mav_name == SHOVE_TIME && value == 0.0) {
                continue;
            }
            let shown = value * def.mav_scale;
            out.push(JournalLine::Event(EventEntry {
                t_s: t,
                kind: EventKind::InstructorLive,
                text: format!("{} = {}", def.mav_name, crate::params::format_number(shown)),
                set: BTreeMap::from([(def.mav_name.to_string(), shown)]),
            }));
        }
        let faults = v.injected_faults();
        if faults != self.faults {
            self.faults = faults;
            out.push(JournalLine::Event(EventEntry {
                t_s: t,
                kind: EventKind::InstructorLive,
                text: format!("failures injected: {}", faults.describe()),
                set: BTreeMap::new(),
            }));
        }
    }

    fn play_due_events(&mut self, v: &mut SimVehicle, t: f64, out: &mut Vec<JournalLine>) {
        let Some(task) = &self.task else { return };
        let mut played = Vec::new();
        for (k, e) in task.events.iter().enumerate() {
            if self.events_done[k] {
                continue;
            }
            let due = match e.schedule {
                Schedule::At(at) => Some(at),
                Schedule::After(trigger, delay) => {
                    self.triggered.get(trigger.word()).map(|t0| t0 + delay)
                }
            };
            if due.is_some_and(|due| t >= due) {
                played.push(k);
            }
        }
        for k in played {
            self.events_done[k] = true;
            let e = &self.task.as_ref().expect("checked above").events[k];
            let mut refused = Vec::new();
            for &(i, value) in &e.changes {
                if let Err(reason) = v.set_param_for_session(i, value) {
                    refused.push(format!("{}: {reason}", PARAMS[i].mav_name));
                }
            }
            // What the event changed (linked names too) is the instructor's, not a live change.
            for (i, seen) in self.params.iter_mut().enumerate() {
                *seen = v.params().value(i);
            }
            let set_text = e
                .named
                .iter()
                .map(|(n, x)| format!("{n} = {}", crate::params::format_number(*x)))
                .collect::<Vec<_>>()
                .join(", ");
            let when = match e.schedule {
                Schedule::At(at) => format!("at {at} s"),
                Schedule::After(trigger, delay) if delay > 0.0 => {
                    format!("{delay} s after {}", trigger.word())
                }
                Schedule::After(trigger, _) => format!("on {}", trigger.word()),
            };
            let mut text = if e.note.is_empty() {
                format!("{set_text} ({when})")
            } else {
                format!("{}: {set_text} ({when})", e.note)
            };
            if !refused.is_empty() {
                text.push_str(&format!("; refused: {}", refused.join("; ")));
            }
            out.push(JournalLine::Event(EventEntry {
                t_s: t,
                kind: EventKind::Instructor,
                text,
                set: e.named.iter().cloned().collect(),
            }));
        }
    }
}
