//! The command protocol, for any of our components: COMMAND_LONG and COMMAND_INT read into one
//! `Command`, each executed once (a retransmission is answered from memory), and exactly one
//! COMMAND_ACK per command, sent before anything the command causes (the requested message, a
//! refusal's STATUSTEXT), as ArduPilot and the command protocol order them. What a command does
//! is the component's own table (`autopilot` for component 1).

use std::collections::VecDeque;

use mavlink::MessageData;

use crate::mavlink::dialect::{COMMAND_INT_DATA, COMMAND_LONG_DATA, MavCmd, MavFrame, MavResult};
use crate::mavlink::outbox::{Outbox, Peer};
use crate::time::SimTime;

pub mod autopilot;

/// Commands remembered to answer retransmissions.
const RECENT_COMMANDS: usize = 32;
/// A retransmission older than this is executed again, µs.
const RETRANSMIT_WINDOW_US: u64 = 5_000_000;

/// A command as both COMMAND_LONG and COMMAND_INT carry it.
#[derive(Clone, Copy, Debug)]
pub struct Command {
    pub id: u16,
    pub p: [f32; 4],
    /// COMMAND_LONG params 5–7 as given; for COMMAND_INT, x and y scaled to degrees (e7).
    pub x: f64,
    pub y: f64,
    pub z: f32,
    /// COMMAND_INT's frame (None for COMMAND_LONG).
    pub frame: Option<MavFrame>,
    pub confirmation: u8,
}

impl Command {
    pub fn from_long(c: &COMMAND_LONG_DATA) -> Self {
        Self {
            id: c.command as u16,
            p: [c.param1, c.param2, c.param3, c.param4],
            x: c.param5 as f64,
            y: c.param6 as f64,
            z: c.param7,
            frame: None,
            confirmation: c.confirmation,
        }
    }

    pub fn from_int(c: &COMMAND_INT_DATA) -> Self {
        Self {
            id: c.command as u16,
            p: [c.param1, c.param2, c.param3, c.param4],
            x: c.x as f64 * 1e-7,
            y: c.y as f64 * 1e-7,
            z: c.z,
            frame: Some(c.frame),
            confirmation: 0,
        }
    }

    /// A COMMAND_LONG or COMMAND_INT whose command id the dialect does not define, read by
    /// offset from the zero-filled payload, with its (target system, target component). None
    /// for any other message or a short payload.
    pub fn from_raw(message_id: u32, p: &[u8]) -> Option<(Self, (u8, u8))> {
        let f32_at = |i: usize| f32::from_le_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]]);
        let i32_at = |i: usize| i32::from_le_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]]);
        let command = match message_id {
            COMMAND_LONG_DATA::ID if p.len() >= COMMAND_LONG_DATA::ENCODED_LEN => Self {
                id: u16::from_le_bytes([p[28], p[29]]),
                p: [f32_at(0), f32_at(4), f32_at(8), f32_at(12)],
                x: f32_at(16) as f64,
                y: f32_at(20) as f64,
                z: f32_at(24),
                frame: None,
                confirmation: p[32],
            },
            COMMAND_INT_DATA::ID if p.len() >= COMMAND_INT_DATA::ENCODED_LEN => Self {
                id: u16::from_le_bytes([p[28], p[29]]),
                p: [f32_at(0), f32_at(4), f32_at(8), f32_at(12)],
                x: i32_at(16) as f64 * 1e-7,
                y: i32_at(20) as f64 * 1e-7,
                z: f32_at(24),
                frame: None,
                confirmation: 0,
            },
            _ => return None,
        };
        Some((command, (p[30], p[31])))
    }

    /// The command's name in the dialect (None: an id it does not define).
    pub fn name(&self) -> Option<MavCmd> {
        <MavCmd as num_traits::FromPrimitive>::from_u16(self.id)
    }
}

/// A command already executed, remembered to answer retransmissions without re-executing.
#[derive(Clone, Copy, Debug)]
struct Executed {
    sender: (u8, u8),
    command: u16,
    result: MavResult,
    at: SimTime,
}

/// The commands one component executed lately (bounded).
#[derive(Clone, Debug, Default)]
pub struct CommandLedger {
    recent: VecDeque<Executed>,
}

impl CommandLedger {
    /// Answers `cmd` from `peer`: a retransmission (confirmation > 0) of a command executed in
    /// the last 5 s gets the remembered result again; any other runs `execute` once, ACKed
    /// before whatever it sent.
    pub fn answer(
        &mut self,
        peer: Peer,
        cmd: &Command,
        now: SimTime,
        out: &mut Outbox,
        execute: impl FnOnce(&mut Outbox) -> MavResult,
    ) {
        let sender = peer.ids();
        if cmd.confirmation > 0
            && let Some(done) = self
                .recent
                .iter()
                .rev()
                .find(|e| e.sender == sender && e.command == cmd.id)
            && now.micros_since(done.at) < RETRANSMIT_WINDOW_US
        {
            out.command_ack(peer, cmd.id, done.result);
            return;
        }
        let result = acknowledged(peer, cmd.id, out, execute);
        if self.recent.len() >= RECENT_COMMANDS {
            self.recent.pop_front();
        }
        self.recent.push_back(Executed {
            sender,
            command: cmd.id,
            result,
            at: now,
        });
    }
}

/// Runs `execute` and queues the COMMAND_ACK for `command` before everything `execute` queued.
pub fn acknowledged(
    peer: Peer,
    command: u16,
    out: &mut Outbox,
    execute: impl FnOnce(&mut Outbox) -> MavResult,
) -> MavResult {
    let mut later = out.later();
    let result = execute(&mut later);
    out.command_ack(peer, command, result);
    out.append(later);
    result
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;

    use super::*;
    use crate::mavlink::outbox::{Body, LinkId, Sent, To};
    use crate::vehicle::Severity;

    const PEER: Peer = Peer {
        link: LinkId(3),
        system: 255,
        component: 190,
    };

    fn command(id: u16, confirmation: u8) -> Command {
        Command {
            id,
            p: [0.0; 4],
            x: 0.0,
            y: 0.0,
            z: 0.0,
            frame: None,
            confirmation,
        }
    }

    /// What each queued item is, in order.
    fn describe(items: &[Sent]) -> Vec<String> {
        items
            .iter()
            .map(|s| match &s.body {
                Body::CommandAck {
                    command, result, ..
                } => format!("ack {command} {result:?}"),
                Body::Text(_, t) => format!("text {t}"),
                Body::Message(_) => "message".into(),
            })
            .collect()
    }

    #[test]
    fn the_ack_goes_before_what_the_command_sent() {
        let mut out = Outbox::new(1, 1);
        out.text(Severity::Info, "before");
        let result = acknowledged(PEER, 400, &mut out, |out| {
            out.text(Severity::Warning, "why");
            MavResult::MAV_RESULT_DENIED
        });
        assert_eq!(result, MavResult::MAV_RESULT_DENIED);
        let items = out.into_items();
        assert_eq!(
            describe(&items),
            ["text before", "ack 400 MAV_RESULT_DENIED", "text why"]
        );
        assert_eq!(items[1].to, To::Link(LinkId(3)));
        assert_eq!(items[2].to, To::All);
    }

    #[test]
    fn a_retransmission_is_answered_from_memory_within_five_seconds() {
        let mut ledger = CommandLedger::default();
        let runs = Cell::new(0);
        let mut answer = |cmd: Command, at_us: u64| {
            let mut out = Outbox::new(1, 1);
            ledger.answer(PEER, &cmd, SimTime::from_micros(at_us), &mut out, |_| {
                runs.set(runs.get() + 1);
                MavResult::MAV_RESULT_ACCEPTED
            });
            describe(&out.into_items())
        };
        let ack = ["ack 22 MAV_RESULT_ACCEPTED"];
        assert_eq!(answer(command(22, 0), 0), ack);
        assert_eq!(runs.get(), 1);
        // confirmation 1: the same command again, answered but not executed again
        assert_eq!(answer(command(22, 1), 4_999_999), ack);
        assert_eq!(runs.get(), 1);
        // confirmation 0 is a new command; after 5 s a retransmission runs again too
        assert_eq!(answer(command(22, 0), 5_000_000), ack);
        assert_eq!(answer(command(22, 1), 10_000_001), ack);
        assert_eq!(runs.get(), 3);
    }

    #[test]
    fn the_ledger_is_bounded() {
        let mut ledger = CommandLedger::default();
        for id in 0..100 {
            let mut out = Outbox::new(1, 1);
            ledger.answer(PEER, &command(id, 0), SimTime::ZERO, &mut out, |_| {
                MavResult::MAV_RESULT_ACCEPTED
            });
        }
        assert_eq!(ledger.recent.len(), RECENT_COMMANDS);
    }

    #[test]
    fn commands_are_named_by_the_dialect() {
        assert_eq!(
            command(400, 0).name(),
            Some(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM)
        );
        assert_eq!(command(31999, 0).name(), None);
    }
}
