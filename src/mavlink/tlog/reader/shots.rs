//! Shots: from the vehicle's shot texts (`ShotText`), or from a LAUNCHER_STATUS that tells of
//! a launch no text told; each written as a fire entry and a shot, dated at the launch.

use super::{Reader, SAME_EVENT_S};
use crate::debrief::{JournalLine, Shot};
use crate::mavlink::dialect::LAUNCHER_STATUS_DATA;
use crate::mavlink::tlog::text::status_result;
use crate::vocab::{ShotResult, ShotText, TimelineKind};

impl Reader {
    pub(super) fn shot_text(&mut self, t_s: f64, shot: ShotText) {
        let last_shot = self.last_shot;
        let written = |round| last_shot.is_some_and(|(r, t)| r == round && t_s - t <= SAME_EVENT_S);
        match shot {
            ShotText::Fired { round, loaded } => {
                if written(round) || self.pending_shot.as_ref().is_some_and(|s| s.round == round) {
                    return;
                }
                self.write_pending_shot();
                self.pending_shot = Some(self.new_shot(round, t_s, self.speed_mps, self.tilt_deg));
                self.text_fire_since_status = true;
                if loaded == Some(0) {
                    // The launcher goes safe after its last round.
                    self.set_launcher(t_s, false);
                }
            }
            ShotText::Result {
                round,
                outcome,
                miss_m,
            } => {
                let mut shot = match self.pending_shot.take() {
                    Some(s) if s.round == round => s,
                    other => {
                        self.pending_shot = other;
                        if written(round) {
                            return;
                        }
                        // Its "fired" text was lost: the launch was about now.
                        self.write_pending_shot();
                        self.text_fire_since_status = true;
                        self.new_shot(round, t_s, self.speed_mps, self.tilt_deg)
                    }
                };
                shot.result = outcome.into();
                shot.miss_m = miss_m;
                self.write_shot(shot, t_s);
            }
            ShotText::NotScored => self.write_pending_shot(),
        }
    }

    pub(super) fn new_shot(&mut self, round: u32, t_s: f64, speed_mps: f64, tilt_deg: f64) -> Shot {
        self.highest_round = self.highest_round.max(round);
        Shot {
            round,
            t_s,
            result: ShotResult::NotScored,
            miss_m: None,
            impact_right_m: None,
            impact_up_m: None,
            speed_mps,
            tilt_deg,
            from_launch_point_m: None,
            launch_frame: None,
        }
    }

    /// A fired rocket whose result never came is written as not scored.
    pub(super) fn write_pending_shot(&mut self) {
        if let Some(shot) = self.pending_shot.take() {
            let t = shot.t_s;
            self.write_shot(shot, t);
        }
    }

    /// The fire entry (with its result, as the session recorder writes it) and the shot.
    pub(super) fn write_shot(&mut self, shot: Shot, said_at: f64) {
        self.last_shot = Some((shot.round, said_at));
        let text = format!("Rocket {} fired: {}", shot.round, shot.result);
        self.timeline(shot.t_s, TimelineKind::Fire, text);
        self.lines.push(JournalLine::Shot(shot));
    }

    /// LAUNCHER_STATUS: the launcher's state, and a launch no STATUSTEXT told of.
    pub(super) fn launcher_status(&mut self, s: &LAUNCHER_STATUS_DATA) {
        let previous = self.last_launch_usec.replace(s.last_launch_usec);
        let launched = previous.is_some_and(|p| p != s.last_launch_usec) && s.last_launch_usec != 0;
        if launched && !self.text_fire_since_status {
            // Dated by the vehicle's boot clock, within the time since the last status.
            let at = self
                .boot_at_s
                .map_or(self.t_s, |boot| boot + s.last_launch_usec as f64 * 1e-6);
            let at = if at.is_finite() {
                at.clamp(self.last_status_t_s, self.t_s)
            } else {
                self.t_s
            };
            let (speed, tilt) = self.state_at(at);
            let round = self.highest_round.saturating_add(1);
            self.write_pending_shot();
            let mut shot = self.new_shot(round, at, speed, tilt);
            let (result, miss_m) = status_result(s);
            shot.result = result;
            shot.miss_m = miss_m;
            self.write_shot(shot, self.t_s);
        }
        self.text_fire_since_status = false;
        self.last_status_t_s = self.t_s;
        self.set_launcher(self.t_s, s.armed != 0);
    }

    /// Speed and tilt in the last sample at or before `t_s` (the latest known without one).
    pub(super) fn state_at(&self, t_s: f64) -> (f64, f64) {
        let i = self.fixes.partition_point(|f| f.t_s <= t_s);
        if let Some(f) = i.checked_sub(1).map(|i| &self.fixes[i]) {
            return (f.speed_mps, f.tilt_deg);
        }
        let i = self.local.partition_point(|s| s.t_s <= t_s);
        match i.checked_sub(1).map(|i| &self.local[i]) {
            Some(s) => (s.speed_mps, s.tilt_deg),
            None => (self.speed_mps, self.tilt_deg),
        }
    }
}
