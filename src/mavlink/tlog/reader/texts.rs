//! The vehicle's texts: STATUSTEXT chunks put together and read (shots, refusals, crashes,
//! the launcher, failsafes), and a refused fire's COMMAND_ACK waiting for its reason.

use std::collections::BTreeMap;

use super::{FAILSAFE_EPISODE_S, MAX_TEXT_CHUNKS, REASON_WAIT_S, Reader, SAME_EVENT_S, TextChunks};
use crate::mavlink::dialect::{COMMAND_ACK_DATA, MavCmd, MavResult};
use crate::mavlink::tlog::text::failsafe_of;
use crate::vocab::{EventKind, ShotText, TimelineKind};

impl Reader {
    pub(super) fn command_ack(&mut self, ack: &COMMAND_ACK_DATA) {
        if ack.command != MavCmd::MAV_CMD_DO_FIRE_ROCKET
            || matches!(
                ack.result,
                MavResult::MAV_RESULT_ACCEPTED | MavResult::MAV_RESULT_IN_PROGRESS
            )
        {
            return;
        }
        let reason_came = self
            .last_text_refusal
            .as_ref()
            .is_some_and(|(t, _)| self.t_s - t <= SAME_EVENT_S);
        if !reason_came && self.ack_refusal.is_none() {
            let result = format!("{:?}", ack.result);
            let text = format!("Fire refused: {}", result.trim_start_matches("MAV_RESULT_"));
            self.ack_refusal = Some((self.t_s, text));
        }
    }

    /// A refused fire's COMMAND_ACK whose STATUSTEXT reason did not come in time stands alone.
    pub(super) fn expire_ack_refusal(&mut self) {
        if let Some((t, _)) = &self.ack_refusal
            && self.t_s - t > REASON_WAIT_S
        {
            self.flush_ack_refusal();
        }
    }

    pub(super) fn flush_ack_refusal(&mut self) {
        if let Some((t, text)) = self.ack_refusal.take() {
            self.timeline(t, TimelineKind::FireRefused, text);
        }
    }

    /// Puts STATUSTEXT chunks together (a text of at most 50 characters is one chunk, id 0).
    pub(super) fn text_chunk(&mut self, id: u16, seq: u8, text: String, complete: bool) {
        let continues = self
            .chunks
            .as_ref()
            .is_some_and(|c| id != 0 && c.id == id && c.next_seq == seq);
        if !continues && let Some(c) = self.chunks.take() {
            self.status_text(c.t_s, &c.text);
        }
        if id == 0 {
            self.status_text(self.t_s, &text);
            return;
        }
        let t_s = self.t_s;
        let c = self.chunks.get_or_insert_with(|| TextChunks {
            id,
            next_seq: seq,
            chunks: 0,
            t_s,
            text: String::new(),
        });
        c.text.push_str(&text);
        c.next_seq = seq.wrapping_add(1);
        c.chunks += 1;
        if (complete || c.chunks >= MAX_TEXT_CHUNKS)
            && let Some(c) = self.chunks.take()
        {
            self.status_text(c.t_s, &c.text);
        }
    }

    /// What a whole STATUSTEXT from the vehicle means.
    pub(super) fn status_text(&mut self, t_s: f64, text: &str) {
        if self.banner.is_none()
            && (text.starts_with("Ardu") || text.starts_with("PX4"))
            && text.contains(" V")
        {
            self.banner = Some(text.to_string());
        }
        if let Some(shot) = ShotText::parse(text) {
            self.shot_text(t_s, shot);
        } else if text.starts_with("Fire: ") {
            self.text_refusal(t_s, text);
        } else if text.starts_with("Crash") {
            self.timeline(t_s, TimelineKind::Crash, "Crashed");
        } else if text == "Launcher armed" {
            self.set_launcher(t_s, true);
        } else if text.starts_with("Launcher safe") {
            self.set_launcher(t_s, false);
        } else if let Some(failsafe) = failsafe_of(text) {
            let repeat = self
                .failsafe_at
                .get(&failsafe)
                .is_some_and(|t| t_s - t <= FAILSAFE_EPISODE_S);
            self.failsafe_at.insert(failsafe, t_s);
            if !repeat {
                let text = failsafe.text().into();
                self.event(t_s, EventKind::Failsafe, text, BTreeMap::new());
            }
        } else if text.contains("Failsafe Cleared") {
            // The next failsafe of that kind is a new episode, however soon.
            if let Some(failsafe) = failsafe_of(&text.replace(" Cleared", "")) {
                self.failsafe_at.remove(&failsafe);
            }
        }
    }

    pub(super) fn text_refusal(&mut self, t_s: f64, text: &str) {
        let repeat = self
            .last_text_refusal
            .as_ref()
            .is_some_and(|(t, said)| said == text && t_s - t <= 0.1);
        self.ack_refusal = None; // its reason came
        self.last_text_refusal = Some((t_s, text.to_string()));
        if !repeat {
            self.timeline(t_s, TimelineKind::FireRefused, text);
        }
    }
}
