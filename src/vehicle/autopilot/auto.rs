//! AUTO: flies the mission's tasks one after another. Navigation tasks (take-off, waypoint,
//! loiter, land, RTL) hold the mission until done; the others are done on the spot. A condition
//! (delay, yaw) holds position until it is met. As ArduCopter's do-command queue runs them, the
//! DO items right after a navigation item (DO_SET_SERVO, DO_CHANGE_SPEED, DO_SET_HOME, the
//! launcher's arming) start as soon as that navigation item starts, not when it ends. A
//! condition (delay, yaw), a jump or the fire item still waits for the navigation before it:
//! the fire item holds the vehicle still to settle, which it cannot do on the way.

use nalgebra::Vector3;

use super::{Action, Autopilot, RtlPhase, Severity, hold};
use crate::control::{Estimate, Setpoint, wrap_pi};
use crate::time::SimTime;
use crate::vehicle::geo::GeoPoint;
use crate::vehicle::mission::{Altitude, MissionState, Place, Plan, Task};
use crate::vehicle::refusal::Refusal;

/// Tasks done on the spot per update at most (a DO_JUMP loop with no navigation must not hang).
const MAX_TASKS_PER_UPDATE: usize = 32;
/// Take-off counts as done this close to its altitude, m.
const TAKEOFF_DONE_M: f64 = 0.3;
/// A turn counts as done this close to its heading, rad.
const YAW_DONE_RAD: f64 = 0.035;
/// A turn gives up after this long (the published airframe turns slowly), s.
const YAW_TIMEOUT_S: f64 = 60.0;
/// Before a mission launch the vehicle holds this long within half the launcher's limits, s.
const SETTLE_S: f64 = 1.0;
/// ... and fires anyway (the interlocks still apply) after this long, s.
const SETTLE_TIMEOUT_S: f64 = 20.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum AutoPhase {
    /// Start the task at `seq`.
    Begin,
    Climb {
        target: Vector3<f64>,
    },
    Fly {
        target: Vector3<f64>,
        radius: f64,
        hold_s: f64,
    },
    /// At the target (or waiting: CONDITION_DELAY); `until` None holds for ever
    /// (LOITER_UNLIM).
    Hold {
        target: Vector3<f64>,
        until: Option<SimTime>,
    },
    Land {
        target: Vector3<f64>,
    },
    Rtl,
    Turn {
        target: Vector3<f64>,
        started: SimTime,
    },
    Settle {
        target: Vector3<f64>,
        started: SimTime,
        steady_since: Option<SimTime>,
    },
    /// The mission is over: hold here (or stay landed).
    Done {
        target: Vector3<f64>,
    },
}

/// Where AUTO is in the plan.
#[derive(Clone, Debug)]
pub(super) struct AutoRun {
    pub(super) plan: Plan,
    pub(super) seq: usize,
    pub(super) phase: AutoPhase,
    /// Repeats left per DO_JUMP (by sequence number), set when first reached.
    jumps_left: Vec<Option<i32>>,
    pub(super) state: MissionState,
    /// Paused: braking (None) or holding where it stopped.
    paused_at: Option<Option<Vector3<f64>>>,
    /// Sequence numbers reached since the last `take_reached`.
    pub(super) reached: Vec<u16>,
    /// DO items already run alongside the navigation item before them (sequence numbers).
    ran_ahead: std::ops::Range<usize>,
}

impl AutoRun {
    pub(super) fn new(plan: Plan) -> Self {
        let n = plan.tasks.len();
        Self {
            state: if plan.is_empty() {
                MissionState::NoMission
            } else {
                MissionState::NotStarted
            },
            plan,
            seq: 1,
            phase: AutoPhase::Begin,
            jumps_left: vec![None; n],
            paused_at: None,
            reached: Vec::new(),
            ran_ahead: 0..0,
        }
    }

    fn restart(&mut self) {
        *self = Self::new(std::mem::take(&mut self.plan));
    }
}

impl Autopilot {
    /// The mission AUTO flies. Replacing it while flying one continues at the same sequence
    /// number in the new plan.
    pub fn set_mission(&mut self, plan: Plan) {
        let seq = self.auto.seq;
        let was_active = matches!(self.auto.state, MissionState::Active | MissionState::Paused);
        self.auto = AutoRun::new(plan);
        if was_active && self.mode == crate::vehicle::FlightMode::Auto {
            self.auto.seq = seq.clamp(1, self.auto.plan.tasks.len().max(2) - 1);
            self.auto.state = MissionState::Active;
        }
    }

    pub fn mission(&self) -> &Plan {
        &self.auto.plan
    }

    /// The task AUTO is on (or will start at).
    pub fn mission_seq(&self) -> usize {
        self.auto.seq
    }

    pub fn mission_state(&self) -> MissionState {
        self.auto.state
    }

    /// Sequence numbers completed since the last call (MISSION_ITEM_REACHED).
    pub fn take_reached(&mut self) -> Vec<u16> {
        std::mem::take(&mut self.auto.reached)
    }

    /// MISSION_SET_CURRENT: continue at `seq` (at once if flying the mission).
    pub fn set_mission_seq(&mut self, seq: usize) -> Result<(), Refusal> {
        if seq == 0 || seq >= self.auto.plan.tasks.len() {
            return Err(Refusal::new(format!(
                "Mission: no item {seq} (1-{})",
                self.auto.plan.len()
            )));
        }
        self.auto.seq = seq;
        self.auto.phase = AutoPhase::Begin;
        self.auto.ran_ahead = 0..0;
        if self.auto.state == MissionState::Complete {
            self.auto.state = MissionState::NotStarted;
        }
        Ok(())
    }

    /// MAV_CMD_DO_PAUSE_CONTINUE in AUTO: hold where the vehicle is, or go on.
    pub fn pause_mission(&mut self, pause: bool) -> Result<(), Refusal> {
        if self.mode != crate::vehicle::FlightMode::Auto {
            return Err(Refusal::new(if pause {
                "Failed to pause: not in AUTO"
            } else {
                "Failed to resume: not in AUTO"
            }));
        }
        if pause {
            if self.auto.paused_at.is_none() {
                self.auto.paused_at = Some(None);
                self.auto.state = MissionState::Paused;
                self.say(Severity::Info, "Mission paused");
            }
        } else if self.auto.paused_at.take().is_some() {
            self.auto.state = MissionState::Active;
            self.say(Severity::Info, "Mission resumed");
        }
        Ok(())
    }

    /// Checks for entering AUTO: a mission, and a take-off first when starting on the ground.
    pub(super) fn enter_auto(&mut self, landed: bool) -> Result<(), Refusal> {
        if self.auto.plan.is_empty() {
            return Err(Refusal::new("AUTO: no mission loaded"));
        }
        if self.auto.state == MissionState::Complete {
            self.auto.restart();
        }
        if landed && self.armed {
            let first_nav = self.auto.plan.tasks[self.auto.seq..]
                .iter()
                .find(|t| t.is_navigation());
            if !matches!(first_nav, Some(Task::Takeoff { .. })) {
                return Err(Refusal::new("Auto: Missing Takeoff Cmd"));
            }
        }
        self.auto.phase = AutoPhase::Begin;
        self.auto.paused_at = None;
        self.auto.state = MissionState::Active;
        Ok(())
    }

    /// Leaving AUTO: the mission is kept where it was, to resume on re-entry.
    pub(super) fn leave_auto(&mut self) {
        if matches!(self.auto.state, MissionState::Active | MissionState::Paused) {
            self.auto.state = MissionState::NotStarted;
        }
        self.auto.paused_at = None;
        self.auto.phase = AutoPhase::Begin;
    }

    /// Whether AUTO is landing (a LAND task, or an RTL task's final descent).
    pub(super) fn auto_landing(&self) -> bool {
        match self.auto.phase {
            AutoPhase::Land { .. } => true,
            AutoPhase::Rtl => self.rtl == RtlPhase::Land,
            _ => false,
        }
    }

    /// AUTO landed and disarmed: the mission is complete.
    pub(super) fn auto_landed(&mut self, here: Vector3<f64>) {
        self.finish_task();
        self.auto.phase = AutoPhase::Done { target: here };
        self.auto.seq = self.auto.plan.tasks.len().saturating_sub(1).max(1);
        self.auto.state = MissionState::Complete;
    }

    pub(super) fn auto_setpoint(
        &mut self,
        now: SimTime,
        estimate: &Estimate,
        landed: bool,
    ) -> Setpoint {
        let here = estimate.position;
        match self.auto.paused_at {
            Some(Some(at)) => return hold(at, self.heading),
            Some(None) => {
                // Brake to a stop first, as BRAKE does, then hold there.
                if estimate.velocity.xy().norm() < super::BRAKE_STOP_SPEED {
                    self.auto.paused_at = Some(Some(here));
                }
                return Setpoint::Velocity {
                    velocity: Vector3::zeros(),
                    yaw: crate::control::YawTarget::Heading(self.heading),
                };
            }
            None => {}
        }
        if !self.armed {
            // Disarmed in AUTO (landed, or never armed): nothing to fly.
            return hold(here, self.heading);
        }
        for _ in 0..MAX_TASKS_PER_UPDATE {
            match self.auto.phase {
                AutoPhase::Begin => {
                    if !self.begin_task(now, estimate, landed) {
                        return hold(here, self.heading);
                    }
                }
                AutoPhase::Climb { target } => {
                    if !landed {
                        self.takeoff_pending = false;
                    }
                    if (here.z - target.z).abs() < TAKEOFF_DONE_M {
                        self.next_task();
                        continue;
                    }
                    return hold(target, self.heading);
                }
                AutoPhase::Fly {
                    target,
                    radius,
                    hold_s,
                } => {
                    if (here - target).norm() <= radius {
                        self.auto.phase = AutoPhase::Hold {
                            target,
                            until: Some(now.after_micros((hold_s * 1e6) as u64)),
                        };
                        continue;
                    }
                    return hold(target, self.heading);
                }
                AutoPhase::Hold { target, until } => {
                    if until.is_some_and(|t| now >= t) {
                        self.next_task();
                        continue;
                    }
                    return hold(target, self.heading);
                }
                AutoPhase::Turn { target, started } => {
                    let error = wrap_pi(self.heading - estimate.heading()).abs();
                    if error < YAW_DONE_RAD
                        || now.micros_since(started) as f64 > YAW_TIMEOUT_S * 1e6
                    {
                        self.next_task();
                        continue;
                    }
                    return hold(target, self.heading);
                }
                AutoPhase::Settle {
                    target,
                    started,
                    steady_since,
                } => {
                    let limits = self.launcher.limits();
                    let steady = estimate.velocity.norm() < 0.5 * limits.0
                        && estimate.tilt() < 0.5 * limits.1;
                    let since = if steady {
                        Some(steady_since.unwrap_or(now))
                    } else {
                        None
                    };
                    let settled =
                        since.is_some_and(|s| now.micros_since(s) as f64 >= SETTLE_S * 1e6);
                    if settled || now.micros_since(started) as f64 > SETTLE_TIMEOUT_S * 1e6 {
                        self.push_action(Action::FireRocket);
                        self.next_task();
                        continue;
                    }
                    self.auto.phase = AutoPhase::Settle {
                        target,
                        started,
                        steady_since: since,
                    };
                    return hold(target, self.heading);
                }
                AutoPhase::Land { target } => {
                    return self.land_setpoint(estimate, target.xy());
                }
                AutoPhase::Rtl => return self.rtl_setpoint(estimate),
                AutoPhase::Done { target } => {
                    return if landed {
                        hold(here, self.heading)
                    } else {
                        hold(target, self.heading)
                    };
                }
            }
        }
        hold(here, self.heading)
    }

    /// Starts the task at `seq`. Returns false if the vehicle must wait (nothing to fly yet).
    fn begin_task(&mut self, now: SimTime, estimate: &Estimate, landed: bool) -> bool {
        let here = estimate.position;
        let Some(&task) = self.auto.plan.tasks.get(self.auto.seq) else {
            self.mission_complete(here);
            return true;
        };
        if self.auto.ran_ahead.contains(&self.auto.seq) {
            // Done while the navigation item before it flew: only its report is left.
            self.next_task();
            return true;
        }
        if self.start_task(task, now, estimate, landed).is_none() {
            return false;
        }
        if task.is_navigation() {
            self.run_do_items_after(self.auto.seq, here, landed);
        }
        true
    }

    /// The DO items right after the navigation item at `nav`, started with it as ArduCopter's
    /// do-command queue starts them (up to the next item that is not an immediate DO).
    fn run_do_items_after(&mut self, nav: usize, here: Vector3<f64>, landed: bool) {
        let mut end = nav + 1;
        while let Some(&task) = self.auto.plan.tasks.get(end) {
            if !self.run_do_item(task, here, landed) {
                break;
            }
            end += 1;
        }
        self.auto.ran_ahead = nav + 1..end;
    }

    /// Runs `task` if it is a DO item done on the spot; false (nothing done) otherwise.
    fn run_do_item(&mut self, task: Task, here: Vector3<f64>, landed: bool) -> bool {
        match task {
            Task::ChangeSpeed { speed } => self.push_action(Action::SetSpeed(speed)),
            Task::SetHome { at } => {
                let home = at.unwrap_or_else(|| self.frame.to_geo(&here));
                if let Err(r) = self.set_home(home) {
                    self.say(Severity::Warning, r.0);
                }
            }
            Task::ArmLauncher { on } => {
                if let Err(r) = self.arm_launcher(on, landed) {
                    self.say(Severity::Warning, r.0);
                }
            }
            Task::SetServo { channel, pwm } => self.push_action(Action::SetServo { channel, pwm }),
            _ => return false,
        }
        true
    }

    /// Starts `task` (the one at `seq`). None if the vehicle must wait (nothing to fly yet).
    fn start_task(
        &mut self,
        task: Task,
        now: SimTime,
        estimate: &Estimate,
        landed: bool,
    ) -> Option<()> {
        let here = estimate.position;
        match task {
            Task::Home => self.next_task(),
            Task::Takeoff { altitude } => {
                let mut target = here;
                target.z = self.altitude_down(altitude);
                if landed {
                    self.takeoff_pending = true;
                }
                self.hold = target;
                self.auto.phase = AutoPhase::Climb { target };
            }
            Task::Waypoint {
                place,
                hold_s,
                radius_m,
                heading,
            } => {
                if landed {
                    self.say(
                        Severity::Warning,
                        "Auto: waypoint on the ground, take off first",
                    );
                    self.mission_complete(here);
                    return None;
                }
                if let Some(h) = heading {
                    self.heading = h;
                }
                let target = self.place_ned(&place, here);
                self.hold = target;
                self.auto.phase = AutoPhase::Fly {
                    target,
                    radius: radius_m.unwrap_or(self.config.wp_radius),
                    hold_s,
                };
            }
            Task::LoiterTime { place, seconds } => {
                let target = self.place_ned(&place, here);
                self.hold = target;
                self.auto.phase = AutoPhase::Fly {
                    target,
                    radius: self.config.wp_radius,
                    hold_s: seconds,
                };
            }
            Task::LoiterUnlimited { place } => {
                let target = self.place_ned(&place, here);
                self.hold = target;
                self.auto.phase = AutoPhase::Hold {
                    target,
                    until: None,
                };
            }
            Task::Land { place } => {
                let target = self.place_ned(&place, here);
                self.hold = target;
                self.auto.phase = AutoPhase::Land { target };
            }
            Task::ReturnToLaunch => {
                self.hold = here;
                self.rtl = self.rtl_climb(&here);
                self.auto.phase = AutoPhase::Rtl;
            }
            Task::Delay { seconds } => {
                self.auto.phase = AutoPhase::Hold {
                    target: self.hold,
                    until: Some(now.after_micros((seconds.max(0.0) * 1e6) as u64)),
                };
            }
            Task::Yaw {
                angle,
                relative,
                direction,
            } => {
                self.heading = if relative {
                    wrap_pi(self.heading + direction.signum() * angle)
                } else {
                    wrap_pi(angle)
                };
                self.auto.phase = AutoPhase::Turn {
                    target: self.hold,
                    started: now,
                };
            }
            Task::Jump { to, repeat } => {
                let left = self.auto.jumps_left[self.auto.seq].get_or_insert(repeat);
                if *left != 0 {
                    if *left > 0 {
                        *left -= 1;
                    }
                    // Not reported as reached (ArduPilot consumes a jump silently).
                    self.auto.seq = to as usize;
                    self.auto.ran_ahead = 0..0;
                    self.auto.phase = AutoPhase::Begin;
                } else {
                    self.auto.seq += 1;
                    self.auto.phase = AutoPhase::Begin;
                }
            }
            Task::FireRocket => {
                self.auto.phase = AutoPhase::Settle {
                    target: self.hold,
                    started: now,
                    steady_since: None,
                };
            }
            Task::ChangeSpeed { .. }
            | Task::SetHome { .. }
            | Task::ArmLauncher { .. }
            | Task::SetServo { .. } => {
                self.run_do_item(task, here, landed);
                self.next_task();
            }
        }
        Some(())
    }

    /// The current task is done: report it and go on to the next.
    fn next_task(&mut self) {
        self.finish_task();
        self.auto.seq += 1;
        self.auto.phase = AutoPhase::Begin;
    }

    fn finish_task(&mut self) {
        let seq = self.auto.seq;
        let Some(task) = self.auto.plan.tasks.get(seq) else {
            return;
        };
        if matches!(task, Task::Home) {
            return;
        }
        if task.is_navigation() {
            self.say(Severity::Info, format!("Reached command #{seq}"));
        }
        if self.auto.reached.len() < 64 {
            self.auto.reached.push(seq as u16);
        }
    }

    fn mission_complete(&mut self, here: Vector3<f64>) {
        if self.auto.state != MissionState::Complete {
            self.say(Severity::Info, "Mission complete: holding");
        }
        self.auto.seq = self.auto.plan.tasks.len().saturating_sub(1).max(1);
        self.auto.state = MissionState::Complete;
        self.hold = here;
        self.auto.phase = AutoPhase::Done { target: here };
    }

    /// NED down coordinate of an altitude.
    fn altitude_down(&self, altitude: Altitude) -> f64 {
        match altitude {
            Altitude::AboveHome(h) => self.home.z - h,
            Altitude::Amsl(a) => self.frame.origin.alt_m - a,
        }
    }

    /// A mission place in local NED (`here` gives the horizontal position if it has none).
    fn place_ned(&self, place: &Place, here: Vector3<f64>) -> Vector3<f64> {
        let z = self.altitude_down(place.altitude);
        match place.lat_lon {
            Some((lat_deg, lon_deg)) => {
                let p = self.frame.to_ned(&GeoPoint {
                    lat_deg,
                    lon_deg,
                    alt_m: 0.0,
                });
                Vector3::new(p.x, p.y, z)
            }
            None => Vector3::new(here.x, here.y, z),
        }
    }
}
