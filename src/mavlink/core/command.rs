//! The command microservice: COMMAND_LONG and COMMAND_INT (and the SET_MODE message) executed
//! once each, retransmissions answered from memory, and exactly one COMMAND_ACK per command, sent
//! before anything the command causes (the requested message, a refusal's STATUSTEXT).

use super::*;

/// The longest message interval a client may ask for (an hour), µs.
const MAX_INTERVAL_US: f64 = 3_600_000_000.0;
pub(super) const RECENT_COMMANDS: usize = 32;

/// A retransmission older than this is executed again, µs.
pub(super) const RETRANSMIT_WINDOW_US: u64 = 5_000_000;

/// Largest horizontal speed a command may ask for (WPNAV_SPEED's range), m/s.
pub(super) const MAX_COMMANDED_SPEED: f64 = 50.0;

/// A command as both COMMAND_LONG and COMMAND_INT carry it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Command {
    pub(super) id: u16,
    pub(super) p: [f32; 4],
    /// COMMAND_LONG params 5–7 as given; for COMMAND_INT, x and y scaled to degrees (e7).
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) z: f32,
    /// COMMAND_INT's frame (None for COMMAND_LONG).
    pub(super) frame: Option<MavFrame>,
    pub(super) confirmation: u8,
}

/// A command already executed, remembered to answer retransmissions without re-executing.
#[derive(Clone, Copy, Debug)]
pub(super) struct Executed {
    pub(super) sender: (u8, u8),
    pub(super) command: u16,
    pub(super) result: MavResult,
    pub(super) at: SimTime,
}

impl Command {
    pub(super) fn from_long(c: &COMMAND_LONG_DATA) -> Self {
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

    pub(super) fn from_int(c: &COMMAND_INT_DATA) -> Self {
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
    /// offset from the zero-filled payload (None for any other message or a short payload).
    pub(super) fn from_raw(message_id: u32, p: &[u8]) -> Option<Self> {
        let f32_at = |i: usize| f32::from_le_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]]);
        let i32_at = |i: usize| i32::from_le_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]]);
        Some(match message_id {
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
        })
    }
}

impl MavlinkVehicle {
    /// Runs `execute` (a command) and sends its COMMAND_ACK before anything `execute` sent: the
    /// requested message, a STATUSTEXT giving the reason for a refusal.
    pub(super) fn acknowledged(
        &mut self,
        link: LinkId,
        sender: (u8, u8),
        command: u16,
        sysid: u8,
        execute: impl FnOnce(&mut Self) -> MavResult,
    ) -> MavResult {
        self.deferred = Some(Vec::new());
        let result = execute(self);
        let later = self.deferred.take().unwrap_or_default();
        self.ack(link, sender, command, result, sysid);
        for (to, sysid, msg) in later {
            match to {
                Some(link) => self.send(link, sysid, &msg),
                None => self.broadcast(sysid, &msg),
            }
        }
        result
    }

    pub(super) fn ack(
        &mut self,
        link: LinkId,
        sender: (u8, u8),
        command: u16,
        result: MavResult,
        sysid: u8,
    ) {
        let ack = COMMAND_ACK_DATA {
            command: MavCmd::MAV_CMD_NAV_WAYPOINT,
            result,
            progress: 0,
            result_param2: 0,
            target_system: sender.0,
            target_component: sender.1,
        };
        self.push(link, |seq| {
            encode_command_ack(sysid, AUTOPILOT_COMPONENT, seq, command, &ack)
        });
    }

    pub(super) fn command(
        &mut self,
        link: LinkId,
        sender: (u8, u8),
        cmd: Command,
        v: &mut SimVehicle,
    ) {
        let now = v.time();
        let sysid = v.autopilot().sysid();
        if cmd.confirmation > 0
            && let Some(done) = self
                .recent
                .iter()
                .rev()
                .find(|e| e.sender == sender && e.command == cmd.id)
            && now.micros_since(done.at) < RETRANSMIT_WINDOW_US
        {
            let result = done.result;
            self.ack(link, sender, cmd.id, result, sysid);
            return;
        }
        let result = self.acknowledged(link, sender, cmd.id, sysid, |core| {
            match core.execute(link, &cmd, v) {
                Ok(r) => r,
                Err(refusal) => {
                    core.status_text(sysid, Severity::Warning, &refusal.0);
                    MavResult::MAV_RESULT_DENIED
                }
            }
        });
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

    pub(super) fn execute(
        &mut self,
        link: LinkId,
        c: &Command,
        v: &mut SimVehicle,
    ) -> Result<MavResult, Refusal> {
        const ACCEPTED: MavResult = MavResult::MAV_RESULT_ACCEPTED;
        let landed = v.is_landed();
        let estimate = v.estimate();
        let now = v.time();
        let sysid = v.autopilot().sysid();
        let p = c.p;
        let finite = |x: f32, what: &str| {
            if x.is_finite() {
                Ok(x as f64)
            } else {
                Err(Refusal(format!("{what} is not a number")))
            }
        };
        match c.id {
            400 => {
                // COMPONENT_ARM_DISARM
                let ap = v.autopilot_mut();
                if p[0] == 1.0 {
                    ap.arm(p[1] == 2989.0, landed)?;
                } else if p[0] == 0.0 {
                    ap.disarm(p[1] == 21196.0, landed)?;
                } else {
                    return Err(Refusal(format!("Arm: param1 {} must be 0 or 1", p[0])));
                }
                Ok(ACCEPTED)
            }
            176 => {
                let (base, custom) = (finite(p[0], "Base mode")?, finite(p[1], "Custom mode")?);
                Ok(self.set_mode_numbers(base as u32, custom as u32, v))
            }
            22 => {
                // NAV_TAKEOFF: param7 altitude above home
                let alt = finite(c.z, "Takeoff altitude")?;
                v.autopilot_mut().takeoff(alt, &estimate, landed)?;
                Ok(ACCEPTED)
            }
            21 => {
                v.autopilot_mut()
                    .set_mode(FlightMode::Land, &estimate, landed)?;
                Ok(ACCEPTED)
            }
            20 => {
                v.autopilot_mut()
                    .set_mode(FlightMode::Rtl, &estimate, landed)?;
                Ok(ACCEPTED)
            }
            192 => {
                // DO_REPOSITION: p1 speed, p2 flags (1 = switch to GUIDED), p4 yaw deg, lat/lon/alt
                if v.autopilot().mode() != FlightMode::Guided {
                    if p[1] as u32 & 1 == 0 {
                        return Err(Refusal(
                            "Reposition: not in GUIDED (set the CHANGE_MODE flag)".into(),
                        ));
                    }
                    v.autopilot_mut()
                        .set_mode(FlightMode::Guided, &estimate, landed)?;
                }
                let frame = c.frame.unwrap_or(MavFrame::MAV_FRAME_GLOBAL);
                let target = self.global_to_ned(frame, c.x, c.y, c.z as f64, v)?;
                let heading = p[3].is_finite().then(|| (p[3] as f64).to_radians());
                if p[0] > 0.0 && p[0].is_finite() {
                    v.set_speed_xy((p[0] as f64).min(MAX_COMMANDED_SPEED));
                }
                v.autopilot_mut().goto(target, heading, landed)?;
                Ok(ACCEPTED)
            }
            178 => {
                // DO_CHANGE_SPEED: p1 type (0/1 horizontal), p2 speed m/s
                if p[0] as i32 > 1 {
                    return Err(Refusal(format!(
                        "Change speed: speed type {} not supported (0, 1)",
                        p[0]
                    )));
                }
                let speed = finite(p[1], "Speed")?;
                if speed > 0.0 {
                    v.set_speed_xy(speed.min(MAX_COMMANDED_SPEED));
                }
                Ok(ACCEPTED)
            }
            115 => {
                // CONDITION_YAW: p1 angle deg, p3 direction, p4 1 = relative
                let angle = finite(p[0], "Yaw angle")?.to_radians();
                let heading = if p[3] != 0.0 {
                    let dir = if p[2] < 0.0 { -1.0 } else { 1.0 };
                    estimate.heading() + dir * angle
                } else {
                    angle
                };
                v.autopilot_mut().set_heading(heading)?;
                Ok(ACCEPTED)
            }
            179 => {
                // DO_SET_HOME: p1 1 = here, else lat/lon/alt
                let home = if p[0] == 1.0 {
                    v.autopilot().frame().to_geo(&estimate.position)
                } else {
                    GeoPoint {
                        lat_deg: c.x,
                        lon_deg: c.y,
                        alt_m: c.z as f64,
                    }
                };
                v.autopilot_mut().set_home(home)?;
                Ok(ACCEPTED)
            }
            512 => {
                // REQUEST_MESSAGE
                let id = finite(p[0], "Message id")? as u32;
                match telemetry::build(id, v, self.unix_epoch_us) {
                    Some(msg) => {
                        self.send(link, sysid, &msg);
                        Ok(ACCEPTED)
                    }
                    None => Err(Refusal(format!("Request message: id {id} not available"))),
                }
            }
            520 => {
                let msg = telemetry::autopilot_version(v);
                self.send(link, sysid, &msg);
                Ok(ACCEPTED)
            }
            519 => {
                self.send(link, sysid, &telemetry::protocol_version());
                Ok(ACCEPTED)
            }
            511 => {
                // SET_MESSAGE_INTERVAL: p1 id, p2 µs (−1 stop, 0 default)
                let id = finite(p[0], "Message id")? as u32;
                let us = finite(p[1], "Interval")?;
                if telemetry::build(id, v, self.unix_epoch_us).is_none() {
                    return Err(Refusal(format!("Message interval: id {id} not available")));
                }
                if us > MAX_INTERVAL_US {
                    return Err(Refusal(format!(
                        "Message interval: {us} us is longer than an hour"
                    )));
                }
                let interval = if us < 0.0 {
                    None
                } else if us == 0.0 {
                    default_interval(id).or(Some(1_000_000))
                } else {
                    Some(us as u64)
                };
                if let Some(l) = self.links.get_mut(&link) {
                    l.schedule.set_interval(id, interval, now);
                }
                Ok(ACCEPTED)
            }
            510 => {
                let id = finite(p[0], "Message id")? as u32;
                let interval_us = if telemetry::build(id, v, self.unix_epoch_us).is_none() {
                    -1
                } else {
                    self.links
                        .get(&link)
                        .and_then(|l| l.schedule.interval(id))
                        .map_or(0, |us| us as i32)
                };
                let msg = MavMessage::MESSAGE_INTERVAL(MESSAGE_INTERVAL_DATA {
                    interval_us,
                    message_id: id as u16,
                });
                self.send(link, sysid, &msg);
                Ok(ACCEPTED)
            }
            246 => {
                // PREFLIGHT_REBOOT_SHUTDOWN: p1 1 = reboot the autopilot, 2 = shut it down
                match p[0] as i32 {
                    0 => Ok(ACCEPTED),
                    1 => {
                        if v.autopilot().is_armed() {
                            return Err(Refusal("Reboot: disarm first".into()));
                        }
                        self.reboot_requested = true;
                        Ok(ACCEPTED)
                    }
                    2 => {
                        if v.autopilot().is_armed() {
                            return Err(Refusal("Shutdown: disarm first".into()));
                        }
                        self.shutdown_requested = true;
                        Ok(ACCEPTED)
                    }
                    _ => Ok(MavResult::MAV_RESULT_UNSUPPORTED),
                }
            }
            300 => {
                // MISSION_START: p1 first item, p2 last (0, 0: the whole mission)
                if p[0] != 0.0 || p[1] != 0.0 {
                    if !(p[0] >= 1.0 && p[0].fract() == 0.0) {
                        return Err(Refusal(format!("Mission start: first item {}", p[0])));
                    }
                    v.autopilot_mut().set_mission_seq(p[0] as usize)?;
                }
                v.autopilot_mut()
                    .set_mode(FlightMode::Auto, &estimate, landed)?;
                Ok(ACCEPTED)
            }
            193 => {
                // DO_PAUSE_CONTINUE: p1 0 pause, 1 continue
                let pause = match p[0] {
                    0.0 => true,
                    1.0 => false,
                    x => return Err(Refusal(format!("Pause/continue: param1 {x} (0 or 1)"))),
                };
                v.autopilot_mut().pause_mission(pause)?;
                Ok(ACCEPTED)
            }
            183 => {
                // DO_SET_SERVO: p1 output, p2 PWM µs (the launcher's trigger output fires)
                let channel = finite(p[0], "Servo output")?;
                let pwm = finite(p[1], "PWM")?;
                if !(0.0..=u16::MAX as f64).contains(&pwm) || channel.fract() != 0.0 {
                    return Err(Refusal(format!(
                        "Set servo: output {channel} PWM {pwm} invalid"
                    )));
                }
                v.set_servo(channel as u16, pwm as u16)?;
                Ok(ACCEPTED)
            }
            209 => {
                // DO_MOTOR_TEST: p1 motor (ArduCopter test sequence, 1-based), p2 throttle type
                // (0 percent, 1 PWM), p3 throttle, p4 seconds, p5 motor count
                let throttle = match p[1] as i32 {
                    0 => TestThrottle::Percent(finite(p[2], "Throttle")?),
                    1 => TestThrottle::Pwm(finite(p[2], "Throttle")?),
                    t => {
                        return Err(Refusal(format!(
                            "Motor Test: throttle type {t} not supported (0 percent, 1 PWM)"
                        )));
                    }
                };
                let seconds = finite(p[3], "Timeout")?;
                v.motor_test(p[0] as f64, throttle, seconds, c.x)?;
                Ok(ACCEPTED)
            }
            420 => {
                // INJECT_FAILURE: p1 unit, p2 type, p3 instance
                use crate::mavlink::failure::{Refused, apply};
                match apply(p[0], p[1], p[2], v.injected_faults()) {
                    Ok((faults, text)) => {
                        v.set_injected_faults(faults);
                        self.status_text(sysid, Severity::Warning, &text);
                        Ok(ACCEPTED)
                    }
                    Err(Refused::Unsupported(reason)) => {
                        self.status_text(sysid, Severity::Warning, &reason);
                        Ok(MavResult::MAV_RESULT_UNSUPPORTED)
                    }
                    Err(Refused::Denied(reason)) => Err(Refusal(reason)),
                }
            }
            MAV_CMD_DO_ARM_LAUNCHER => {
                let on = if p[0] == 1.0 {
                    true
                } else if p[0] == 0.0 {
                    false
                } else {
                    return Err(Refusal(format!(
                        "Launcher: param1 {} must be 1 (arm) or 0 (safe)",
                        p[0]
                    )));
                };
                v.autopilot_mut().arm_launcher(on, landed)?;
                Ok(ACCEPTED)
            }
            MAV_CMD_DO_FIRE_ROCKET => {
                if p[0] != 0.0 {
                    return Err(Refusal(format!(
                        "Fire: tube {} (only 0, the next loaded, is supported)",
                        p[0]
                    )));
                }
                v.fire_rocket()?;
                Ok(ACCEPTED)
            }
            _ => Ok(MavResult::MAV_RESULT_UNSUPPORTED),
        }
    }

    pub(super) fn set_mode_numbers(
        &mut self,
        base_mode: u32,
        custom_mode: u32,
        v: &mut SimVehicle,
    ) -> MavResult {
        let sysid = v.autopilot().sysid();
        if base_mode & MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.bits() as u32 == 0 {
            self.status_text(
                sysid,
                Severity::Warning,
                "Mode change: only custom modes are supported",
            );
            return MavResult::MAV_RESULT_DENIED;
        }
        let Some(mode) = mode_from_arducopter_number(custom_mode) else {
            self.status_text(
                sysid,
                Severity::Warning,
                &format!("Mode change: unknown mode {custom_mode}"),
            );
            return MavResult::MAV_RESULT_DENIED;
        };
        let (estimate, landed) = (v.estimate(), v.is_landed());
        match v.autopilot_mut().set_mode(mode, &estimate, landed) {
            Ok(()) => MavResult::MAV_RESULT_ACCEPTED,
            Err(r) => {
                self.status_text(sysid, Severity::Warning, &r.0);
                MavResult::MAV_RESULT_DENIED
            }
        }
    }
}
