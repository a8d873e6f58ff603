//! What the vehicle says without being asked: the autopilot's events as STATUSTEXT, and a
//! HEARTBEAT or the launcher's state at once when they change (between their streamed copies).

use crate::mavlink::outbox::Outbox;
use crate::mavlink::telemetry;
use crate::sim::SimVehicle;
use crate::vehicle::FlightMode;

#[derive(Clone, Debug, Default)]
pub struct Announcements {
    /// Mode and armed state in the last heartbeat: a change is announced at once.
    heartbeat: Option<(FlightMode, bool)>,
    /// Rounds loaded, launcher armed and launches so far, as last sent.
    launcher: Option<(u32, bool, u32)>,
}

impl Announcements {
    /// The autopilot's events since the last poll.
    pub fn autopilot_events(&mut self, v: &mut SimVehicle, out: &mut Outbox) {
        for e in v.autopilot_mut().take_events() {
            out.text(e.severity, e.text);
        }
    }

    /// A HEARTBEAT when the mode or the armed state changed; LAUNCHER_STATUS and the
    /// launcher's NAMED_VALUE_INTs when the launcher's state changed.
    pub fn state_changes(&mut self, v: &SimVehicle, out: &mut Outbox) {
        let state = (v.autopilot().mode(), v.autopilot().is_armed());
        if self.heartbeat.is_some_and(|a| a != state) {
            out.broadcast(telemetry::heartbeat(v));
        }
        self.heartbeat = Some(state);
        let l = v.autopilot().launcher();
        let launcher = (l.loaded(), l.is_armed(), l.fired());
        if self.launcher.is_some_and(|a| a != launcher) {
            out.broadcast(telemetry::launcher_status(v));
            for msg in telemetry::launcher_values(v) {
                out.broadcast(msg);
            }
        }
        self.launcher = Some(launcher);
    }
}
