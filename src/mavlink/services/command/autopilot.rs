//! The autopilot's commands (component 1): each MAV_CMD it knows, by name, to its call on the
//! vehicle; the message commands go to the stream service. Any other command is UNSUPPORTED;
//! a refusal is DENIED with a STATUSTEXT that says why. Also SET_MODE, the message, which is
//! acknowledged as DO_SET_MODE.

// SET_MODE, REQUEST_AUTOPILOT_CAPABILITIES and REQUEST_PROTOCOL_VERSION are deprecated in the
// XML but still what QGroundControl and MAVProxy send.
#![allow(deprecated)]

use super::{Command, CommandLedger, acknowledged};
use crate::mavlink::dialect::*;
use crate::mavlink::failure::{Refused, apply as inject};
use crate::mavlink::identity::mode_from_arducopter_number;
use crate::mavlink::outbox::{LinkId, Outbox, Peer};
use crate::mavlink::services::camera::CAMERA_MESSAGES;
use crate::mavlink::services::streams::StreamService;
use crate::mavlink::services::{finite, guided};
use crate::mavlink::telemetry;
use crate::sim::SimVehicle;
use crate::vehicle::{FlightMode, GeoPoint, Refusal, Severity, TestThrottle};

/// Largest horizontal speed a command may ask for (WPNAV_SPEED's range), m/s.
const MAX_COMMANDED_SPEED: f64 = 50.0;

const ACCEPTED: Result<MavResult, Refusal> = Ok(MavResult::MAV_RESULT_ACCEPTED);
const UNSUPPORTED: Result<MavResult, Refusal> = Ok(MavResult::MAV_RESULT_UNSUPPORTED);

#[derive(Clone, Debug, Default)]
pub struct AutopilotCommands {
    ledger: CommandLedger,
    requests: Requests,
}

/// What PREFLIGHT_REBOOT_SHUTDOWN asked of the process (the I/O layer carries it out).
#[derive(Clone, Copy, Debug, Default)]
struct Requests {
    reboot: bool,
    shutdown: bool,
}

impl AutopilotCommands {
    /// COMMAND_LONG or COMMAND_INT from `peer`: executed once, ACKed first.
    pub fn command(
        &mut self,
        peer: Peer,
        cmd: Command,
        v: &mut SimVehicle,
        streams: &mut StreamService,
        out: &mut Outbox,
    ) {
        let Self { ledger, requests } = self;
        ledger.answer(peer, &cmd, v.time(), out, |out| {
            match execute(&cmd, peer.link, v, streams, requests, out) {
                Ok(result) => result,
                Err(refusal) => {
                    out.text(Severity::Warning, refusal.0);
                    MavResult::MAV_RESULT_DENIED
                }
            }
        });
    }

    /// SET_MODE (the message): acknowledged as DO_SET_MODE.
    pub fn set_mode_message(
        &mut self,
        peer: Peer,
        m: &SET_MODE_DATA,
        v: &mut SimVehicle,
        out: &mut Outbox,
    ) {
        let command = MavCmd::MAV_CMD_DO_SET_MODE as u16;
        acknowledged(peer, command, out, |out| {
            set_mode_numbers(m.base_mode.bits() as u32, m.custom_mode, v, out)
        });
    }

    /// Whether a client asked for a reboot since the last call.
    pub fn take_reboot_request(&mut self) -> bool {
        std::mem::take(&mut self.requests.reboot)
    }

    /// Whether a client asked for a shutdown since the last call.
    pub fn take_shutdown_request(&mut self) -> bool {
        std::mem::take(&mut self.requests.shutdown)
    }
}

/// The table: a command's name to what it does.
fn execute(
    c: &Command,
    link: LinkId,
    v: &mut SimVehicle,
    streams: &mut StreamService,
    requests: &mut Requests,
    out: &mut Outbox,
) -> Result<MavResult, Refusal> {
    use MavCmd as C;
    let Some(name) = c.name() else {
        return UNSUPPORTED;
    };
    let p = c.p;
    match name {
        C::MAV_CMD_COMPONENT_ARM_DISARM => arm_disarm(c, v),
        C::MAV_CMD_DO_SET_MODE => do_set_mode(c, v, out),
        C::MAV_CMD_NAV_TAKEOFF => takeoff(c, v),
        C::MAV_CMD_NAV_LAND => change_mode(FlightMode::Land, v),
        C::MAV_CMD_NAV_RETURN_TO_LAUNCH => change_mode(FlightMode::Rtl, v),
        C::MAV_CMD_DO_REPOSITION => reposition(c, v),
        C::MAV_CMD_DO_CHANGE_SPEED => change_speed(c, v),
        C::MAV_CMD_CONDITION_YAW => condition_yaw(c, v),
        C::MAV_CMD_DO_SET_HOME => set_home(c, v),
        // The autopilot is no camera: QGroundControl probes it too and must hear so.
        C::MAV_CMD_REQUEST_MESSAGE if CAMERA_MESSAGES.contains(&(p[0] as u32)) => UNSUPPORTED,
        C::MAV_CMD_REQUEST_MESSAGE => streams.request_message(link, p[0], v, out),
        C::MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES => {
            reply(link, telemetry::autopilot_version(v), out)
        }
        C::MAV_CMD_REQUEST_PROTOCOL_VERSION => reply(link, telemetry::protocol_version(), out),
        C::MAV_CMD_SET_MESSAGE_INTERVAL => streams.set_message_interval(link, p[0], p[1], v),
        C::MAV_CMD_GET_MESSAGE_INTERVAL => streams.get_message_interval(link, p[0], v, out),
        C::MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN => reboot_shutdown(c, v, requests),
        C::MAV_CMD_MISSION_START => mission_start(c, v),
        C::MAV_CMD_DO_PAUSE_CONTINUE => pause_continue(c, v),
        C::MAV_CMD_DO_SET_SERVO => set_servo(c, v),
        C::MAV_CMD_DO_MOTOR_TEST => motor_test(c, v),
        C::MAV_CMD_INJECT_FAILURE => inject_failure(c, v, out),
        C::MAV_CMD_DO_ARM_LAUNCHER => arm_launcher(c, v),
        C::MAV_CMD_DO_FIRE_ROCKET => fire_rocket(c, v),
        _ => UNSUPPORTED,
    }
}

/// A command answered with one message to `link`.
fn reply(link: LinkId, msg: MavMessage, out: &mut Outbox) -> Result<MavResult, Refusal> {
    out.send(link, msg);
    ACCEPTED
}

/// COMPONENT_ARM_DISARM: p1 1 arm, 0 disarm; p2 2989 forces arming, 21196 disarming.
fn arm_disarm(c: &Command, v: &mut SimVehicle) -> Result<MavResult, Refusal> {
    let [p1, p2, _, _] = c.p;
    let landed = v.is_landed();
    let ap = v.autopilot_mut();
    if p1 == 1.0 {
        ap.arm(p2 == 2989.0, landed)?;
    } else if p1 == 0.0 {
        ap.disarm(p2 == 21196.0, landed)?;
    } else {
        return Err(Refusal(format!("Arm: param1 {p1} must be 0 or 1")));
    }
    ACCEPTED
}

/// DO_SET_MODE: p1 base mode, p2 ArduCopter's custom mode.
fn do_set_mode(c: &Command, v: &mut SimVehicle, out: &mut Outbox) -> Result<MavResult, Refusal> {
    let (base, custom) = (finite(c.p[0], "Base mode")?, finite(c.p[1], "Custom mode")?);
    Ok(set_mode_numbers(base as u32, custom as u32, v, out))
}

/// A mode by its numbers, as DO_SET_MODE and SET_MODE carry them.
fn set_mode_numbers(
    base_mode: u32,
    custom_mode: u32,
    v: &mut SimVehicle,
    out: &mut Outbox,
) -> MavResult {
    if base_mode & MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.bits() as u32 == 0 {
        out.text(
            Severity::Warning,
            "Mode change: only custom modes are supported",
        );
        return MavResult::MAV_RESULT_DENIED;
    }
    let Some(mode) = mode_from_arducopter_number(custom_mode) else {
        out.text(
            Severity::Warning,
            format!("Mode change: unknown mode {custom_mode}"),
        );
        return MavResult::MAV_RESULT_DENIED;
    };
    match change_mode(mode, v) {
        Ok(result) => result,
        Err(r) => {
            out.text(Severity::Warning, r.0);
            MavResult::MAV_RESULT_DENIED
        }
    }
}

fn change_mode(mode: FlightMode, v: &mut SimVehicle) -> Result<MavResult, Refusal> {
    let (estimate, landed) = (v.estimate(), v.is_landed());
    v.autopilot_mut().set_mode(mode, &estimate, landed)?;
    ACCEPTED
}

/// NAV_TAKEOFF: p7 altitude above home.
fn takeoff(c: &Command, v: &mut SimVehicle) -> Result<MavResult, Refusal> {
    let alt = finite(c.z, "Takeoff altitude")?;
    let (estimate, landed) = (v.estimate(), v.is_landed());
    v.autopilot_mut().takeoff(alt, &estimate, landed)?;
    ACCEPTED
}

/// DO_REPOSITION: p1 speed, p2 flags (1 = switch to GUIDED), p4 yaw deg, lat/lon/alt.
fn reposition(c: &Command, v: &mut SimVehicle) -> Result<MavResult, Refusal> {
    let [speed, flags, _, yaw] = c.p;
    if v.autopilot().mode() != FlightMode::Guided {
        if flags as u32 & 1 == 0 {
            return Err(Refusal(
                "Reposition: not in GUIDED (set the CHANGE_MODE flag)".into(),
            ));
        }
        change_mode(FlightMode::Guided, v)?;
    }
    let frame = c.frame.unwrap_or(MavFrame::MAV_FRAME_GLOBAL);
    let target = guided::global_to_ned(frame, c.x, c.y, c.z as f64, v)?;
    let heading = yaw.is_finite().then(|| (yaw as f64).to_radians());
    if speed > 0.0 && speed.is_finite() {
        v.set_speed_xy((speed as f64).min(MAX_COMMANDED_SPEED));
    }
    let landed = v.is_landed();
    v.autopilot_mut().goto(target, heading, landed)?;
    ACCEPTED
}

/// DO_CHANGE_SPEED: p1 type (0/1 horizontal), p2 speed m/s.
fn change_speed(c: &Command, v: &mut SimVehicle) -> Result<MavResult, Refusal> {
    let [kind, speed, _, _] = c.p;
    if kind as i32 > 1 {
        return Err(Refusal(format!(
            "Change speed: speed type {kind} not supported (0, 1)"
        )));
    }
    let speed = finite(speed, "Speed")?;
    if speed > 0.0 {
        v.set_speed_xy(speed.min(MAX_COMMANDED_SPEED));
    }
    ACCEPTED
}

/// CONDITION_YAW: p1 angle deg, p3 direction, p4 1 = relative.
fn condition_yaw(c: &Command, v: &mut SimVehicle) -> Result<MavResult, Refusal> {
    let [angle, _, direction, relative] = c.p;
    let angle = finite(angle, "Yaw angle")?.to_radians();
    let heading = if relative != 0.0 {
        let dir = if direction < 0.0 { -1.0 } else { 1.0 };
        v.estimate().heading() + dir * angle
    } else {
        angle
    };
    v.autopilot_mut().set_heading(heading)?;
    ACCEPTED
}

/// DO_SET_HOME: p1 1 = here, else lat/lon/alt.
fn set_home(c: &Command, v: &mut SimVehicle) -> Result<MavResult, Refusal> {
    let home = if c.p[0] == 1.0 {
        v.autopilot().frame().to_geo(&v.estimate().position)
    } else {
        GeoPoint {
            lat_deg: c.x,
            lon_deg: c.y,
            alt_m: c.z as f64,
        }
    };
    v.autopilot_mut().set_home(home)?;
    ACCEPTED
}

/// PREFLIGHT_REBOOT_SHUTDOWN: p1 1 = reboot the autopilot, 2 = shut it down (disarmed only).
fn reboot_shutdown(
    c: &Command,
    v: &SimVehicle,
    requests: &mut Requests,
) -> Result<MavResult, Refusal> {
    let armed = v.autopilot().is_armed();
    match c.p[0] as i32 {
        0 => ACCEPTED,
        1 if armed => Err(Refusal("Reboot: disarm first".into())),
        1 => {
            requests.reboot = true;
            ACCEPTED
        }
        2 if armed => Err(Refusal("Shutdown: disarm first".into())),
        2 => {
            requests.shutdown = true;
            ACCEPTED
        }
        _ => UNSUPPORTED,
    }
}

/// MISSION_START: p1 first item, p2 last (0, 0: the whole mission).
fn mission_start(c: &Command, v: &mut SimVehicle) -> Result<MavResult, Refusal> {
    let [first, last, _, _] = c.p;
    if first != 0.0 || last != 0.0 {
        if !(first >= 1.0 && first.fract() == 0.0) {
            return Err(Refusal(format!("Mission start: first item {first}")));
        }
        v.autopilot_mut().set_mission_seq(first as usize)?;
    }
    change_mode(FlightMode::Auto, v)
}

/// DO_PAUSE_CONTINUE: p1 0 pause, 1 continue.
fn pause_continue(c: &Command, v: &mut SimVehicle) -> Result<MavResult, Refusal> {
    let pause = match c.p[0] {
        0.0 => true,
        1.0 => false,
        x => return Err(Refusal(format!("Pause/continue: param1 {x} (0 or 1)"))),
    };
    v.autopilot_mut().pause_mission(pause)?;
    ACCEPTED
}

/// DO_SET_SERVO: p1 output, p2 PWM µs (the launcher's trigger output fires).
fn set_servo(c: &Command, v: &mut SimVehicle) -> Result<MavResult, Refusal> {
    let channel = finite(c.p[0], "Servo output")?;
    let pwm = finite(c.p[1], "PWM")?;
    if !(0.0..=u16::MAX as f64).contains(&pwm) || channel.fract() != 0.0 {
        return Err(Refusal(format!(
            "Set servo: output {channel} PWM {pwm} invalid"
        )));
    }
    v.set_servo(channel as u16, pwm as u16)?;
    ACCEPTED
}

/// DO_MOTOR_TEST: p1 motor (ArduCopter's test sequence, 1-based), p2 throttle type (0 percent,
/// 1 PWM), p3 throttle, p4 seconds, p5 motor count.
fn motor_test(c: &Command, v: &mut SimVehicle) -> Result<MavResult, Refusal> {
    let [motor, kind, throttle, seconds] = c.p;
    let throttle = match kind as i32 {
        0 => TestThrottle::Percent(finite(throttle, "Throttle")?),
        1 => TestThrottle::Pwm(finite(throttle, "Throttle")?),
        t => {
            return Err(Refusal(format!(
                "Motor Test: throttle type {t} not supported (0 percent, 1 PWM)"
            )));
        }
    };
    let seconds = finite(seconds, "Timeout")?;
    v.motor_test(motor as f64, throttle, seconds, c.x)?;
    ACCEPTED
}

/// INJECT_FAILURE: p1 unit, p2 type, p3 instance.
fn inject_failure(c: &Command, v: &mut SimVehicle, out: &mut Outbox) -> Result<MavResult, Refusal> {
    let [unit, kind, instance, _] = c.p;
    match inject(unit, kind, instance, v.injected_faults()) {
        Ok((faults, text)) => {
            v.set_injected_faults(faults);
            out.text(Severity::Warning, text);
            ACCEPTED
        }
        Err(Refused::Unsupported(reason)) => {
            out.text(Severity::Warning, reason);
            UNSUPPORTED
        }
        Err(Refused::Denied(reason)) => Err(Refusal(reason)),
    }
}

/// DO_ARM_LAUNCHER: p1 1 arm, 0 safe.
fn arm_launcher(c: &Command, v: &mut SimVehicle) -> Result<MavResult, Refusal> {
    let on = match c.p[0] {
        1.0 => true,
        0.0 => false,
        x => {
            return Err(Refusal(format!(
                "Launcher: param1 {x} must be 1 (arm) or 0 (safe)"
            )));
        }
    };
    let landed = v.is_landed();
    v.autopilot_mut().arm_launcher(on, landed)?;
    ACCEPTED
}

/// DO_FIRE_ROCKET: p1 0, the next loaded tube.
fn fire_rocket(c: &Command, v: &mut SimVehicle) -> Result<MavResult, Refusal> {
    let tube = c.p[0];
    if tube != 0.0 {
        return Err(Refusal(format!(
            "Fire: tube {tube} (only 0, the next loaded, is supported)"
        )));
    }
    v.fire_rocket()?;
    ACCEPTED
}
