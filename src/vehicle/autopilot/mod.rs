//! The autopilot above the controller, with ArduCopter's behaviour: arming, flight modes, BRAKE
//! and the step that turns the mode into a setpoint. Its rooms: `guided` (GUIDED's targets and
//! the take-off), `landing` (LAND, RTL, the disarm once landed), `auto` (missions), `pilot`
//! (sticks), `failsafe` and `health`. Sans-IO and deterministic: time is passed in, the result
//! is a setpoint, and what an operator should hear is queued as events.

mod auto;
mod failsafe;
mod guided;
mod health;
mod landing;
mod pilot;

use nalgebra::Vector3;

use self::auto::AutoRun;
use self::failsafe::FailsafeState;
pub use self::failsafe::{ActiveFailsafes, BatteryReading};
pub use self::guided::GuidedTarget;
use self::health::HealthState;
pub use self::health::{FlightSample, Health};
use self::landing::RtlPhase;
use self::pilot::PilotInput;
pub use self::pilot::Sticks;
use super::geo::{GeoPoint, LocalFrame};
use super::interlock::Interlock;
use super::launcher::Launcher;
use super::mode::FlightMode;
use super::refusal::Refusal;
use crate::control::{Estimate, Setpoint, YawTarget};
use crate::params::{
    AutopilotConfig, FailsafeConfig, FenceConfig, LandingConfig, PilotConfig, RcConfig,
    VehicleConfig,
};
use crate::time::SimTime;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    Emergency,
    Critical,
    Error,
    Warning,
    Notice,
    Info,
}

/// Something an operator should see (sent as STATUSTEXT).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Event {
    pub severity: Severity,
    pub text: String,
}

/// Something the autopilot asks of the simulated vehicle around it (a mission's DO items).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    FireRocket,
    SetServo {
        channel: u16,
        pwm: u16,
    },
    /// Horizontal speed limit, m/s.
    SetSpeed(f64),
}

/// Horizontal speed below which BRAKE turns into a position hold, m/s.
const BRAKE_STOP_SPEED: f64 = 0.3;

/// On the ground before a take-off, the hold target is this far below the vehicle (m, down).
const GROUND_IDLE_DEPTH_M: f64 = 1.0;

#[derive(Clone, Debug)]
pub struct Autopilot {
    config: AutopilotConfig,
    landing: LandingConfig,
    speed_down: f64,
    mode: FlightMode,
    armed: bool,
    /// The local frame's origin: where the vehicle was switched on.
    frame: LocalFrame,
    /// Home (where RTL returns), local NED.
    home: Vector3<f64>,
    guided: GuidedTarget,
    /// Position and heading a hold mode keeps (LOITER, BRAKE after stopping, LAND's x-y).
    hold: Vector3<f64>,
    heading: f64,
    braking: bool,
    rtl: RtlPhase,
    takeoff_pending: bool,
    landed_since: Option<SimTime>,
    was_landed: bool,
    launcher: Launcher,
    pilot: PilotConfig,
    /// The radio's calibration, stick channels and flight-mode switch.
    rc: RcConfig,
    pilot_input: PilotInput,
    /// Collective thrust that carries the weight, as a fraction of the maximum (STABILIZE's
    /// mid-stick).
    hover_thrust: f64,
    /// WPNAV_SPEED: the horizontal speed limit outside LOITER, m/s.
    speed_xy: f64,
    failsafe: FailsafeConfig,
    fence: FenceConfig,
    failsafe_state: FailsafeState,
    health_state: HealthState,
    /// The last update's time (arming checks need it).
    now: SimTime,
    auto: AutoRun,
    actions: Vec<Action>,
    events: Vec<Event>,
    /// Events queued since the vehicle started (observers that do not take them count them).
    events_said: u64,
}

/// Events kept at most (a slow reader must not make the queue grow without bound).
const MAX_EVENTS: usize = 64;

impl Autopilot {
    /// A disarmed vehicle in STABILIZE at `origin` (home) with heading `heading` (rad).
    pub fn new(config: &VehicleConfig, origin: GeoPoint, heading: f64) -> Self {
        Self {
            config: config.autopilot,
            landing: config.landing,
            speed_down: config.control.limits.speed_down,
            mode: FlightMode::Stabilize,
            armed: false,
            frame: LocalFrame { origin },
            home: Vector3::zeros(),
            guided: GuidedTarget::Position {
                position: Vector3::zeros(),
                heading,
            },
            hold: Vector3::zeros(),
            heading,
            braking: false,
            rtl: RtlPhase::Land,
            takeoff_pending: false,
            landed_since: None,
            was_landed: true,
            launcher: Launcher::new(config.launcher),
            pilot: config.pilot,
            rc: config.rc,
            pilot_input: PilotInput::default(),
            hover_thrust: hover_thrust(config),
            speed_xy: config.control.limits.speed_xy,
            failsafe: config.failsafe,
            fence: config.fence,
            failsafe_state: FailsafeState::default(),
            health_state: HealthState::default(),
            now: SimTime::ZERO,
            auto: AutoRun::new(Default::default()),
            actions: Vec::new(),
            events: Vec::new(),
            events_said: 0,
        }
    }

    /// New parameters (set live).
    pub fn set_config(&mut self, config: &VehicleConfig) {
        self.config = config.autopilot;
        self.landing = config.landing;
        self.speed_down = config.control.limits.speed_down;
        self.launcher.set_config(config.launcher);
        self.pilot = config.pilot;
        self.rc = config.rc;
        self.hover_thrust = hover_thrust(config);
        self.speed_xy = config.control.limits.speed_xy;
        self.failsafe = config.failsafe;
        self.fence = config.fence;
    }

    pub fn launcher(&self) -> &Launcher {
        &self.launcher
    }

    /// LNCH_ROUNDS set on the ground: the magazine now holds `rounds`.
    pub fn reload_launcher(&mut self, rounds: u32) {
        self.launcher.reload(rounds);
        let noun = if rounds == 1 { "round" } else { "rounds" };
        self.say(
            Severity::Notice,
            format!("Launcher: {rounds} {noun} loaded"),
        );
    }

    /// MAV_CMD_DO_ARM_LAUNCHER: arm (`on`) or make safe.
    pub fn arm_launcher(&mut self, on: bool, landed: bool) -> Result<(), Refusal> {
        self.launcher.arm(on, self.armed, landed)?;
        self.say(
            Severity::Notice,
            if on {
                "Launcher armed"
            } else {
                "Launcher safe"
            },
        );
        Ok(())
    }

    /// MAV_CMD_DO_FIRE_ROCKET's interlocks: on success one round is used (its number is
    /// returned) and the caller carries out the launch.
    pub fn fire(
        &mut self,
        now: SimTime,
        estimate: &Estimate,
        range: Option<f64>,
    ) -> Result<u32, Refusal> {
        self.launcher
            .fire(now, estimate.velocity.norm(), estimate.tilt(), range)
    }

    /// The interlock that would refuse MAV_CMD_DO_FIRE_ROCKET now (None: it would fire): the
    /// checks `fire` makes, on the same estimate and range, without firing.
    pub fn fire_interlock(&self, estimate: &Estimate, range: Option<f64>) -> Option<Interlock> {
        self.launcher
            .interlock(estimate.velocity.norm(), estimate.tilt(), range)
    }

    /// Tells the operator something (a STATUSTEXT).
    pub fn notify(&mut self, severity: Severity, text: impl Into<String>) {
        self.say(severity, text);
    }

    pub fn mode(&self) -> FlightMode {
        self.mode
    }
    pub fn is_armed(&self) -> bool {
        self.armed
    }
    pub fn frame(&self) -> &LocalFrame {
        &self.frame
    }
    /// Home in local NED.
    pub fn home(&self) -> Vector3<f64> {
        self.home
    }
    pub fn home_geo(&self) -> GeoPoint {
        self.frame.to_geo(&self.home)
    }
    pub fn guided_target(&self) -> GuidedTarget {
        self.guided
    }
    pub fn sysid(&self) -> u8 {
        self.config.sysid
    }

    /// Events since the last call.
    pub fn take_events(&mut self) -> Vec<Event> {
        std::mem::take(&mut self.events)
    }

    /// Requests for the simulated vehicle since the last call.
    pub fn take_actions(&mut self) -> Vec<Action> {
        std::mem::take(&mut self.actions)
    }

    fn push_action(&mut self, action: Action) {
        if self.actions.len() < MAX_EVENTS {
            self.actions.push(action);
        }
    }

    fn say(&mut self, severity: Severity, text: impl Into<String>) {
        if self.events.len() < MAX_EVENTS {
            self.events.push(Event {
                severity,
                text: text.into(),
            });
            self.events_said += 1;
        }
    }

    /// Events queued and not yet taken, oldest first (for observers that must not take them:
    /// the newest `events_said() − n` of them are the ones since an observer saw `n`).
    pub fn pending_events(&self) -> &[Event] {
        &self.events
    }

    /// How many events have been queued since the vehicle started.
    pub fn events_said(&self) -> u64 {
        self.events_said
    }

    /// Switches mode. Entering a mode starts from where the vehicle is.
    pub fn set_mode(
        &mut self,
        mode: FlightMode,
        estimate: &Estimate,
        landed: bool,
    ) -> Result<(), Refusal> {
        if mode == self.mode {
            return Ok(());
        }
        if mode.requires_position() && !self.has_position() {
            return Err(Refusal::new(format!(
                "Flight mode change failed: {} requires position",
                mode.name()
            )));
        }
        self.enter_mode(mode, estimate, landed)
    }

    /// Changes mode for a failsafe (LAND and ALT_HOLD need no position); whether it changed.
    fn force_mode(&mut self, mode: FlightMode, estimate: &Estimate, landed: bool) -> bool {
        self.enter_mode(mode, estimate, landed).is_ok()
    }

    fn enter_mode(
        &mut self,
        mode: FlightMode,
        estimate: &Estimate,
        landed: bool,
    ) -> Result<(), Refusal> {
        if mode == FlightMode::Auto {
            self.enter_auto(landed)?;
        } else if self.mode == FlightMode::Auto {
            self.leave_auto();
        }
        let here = estimate.position;
        self.heading = estimate.heading();
        self.hold = here;
        self.braking = false;
        match mode {
            FlightMode::Guided => {
                self.guided = GuidedTarget::Position {
                    position: here,
                    heading: self.heading,
                };
            }
            FlightMode::Brake => self.braking = true,
            FlightMode::Loiter | FlightMode::AltHold | FlightMode::Stabilize => {
                self.enter_stick_mode(mode)
            }
            FlightMode::Rtl => {
                self.rtl = if landed {
                    RtlPhase::Land
                } else {
                    self.rtl_climb(&here)
                };
            }
            _ => {}
        }
        if self.mode == FlightMode::Loiter && mode != FlightMode::Loiter {
            self.push_action(Action::SetSpeed(self.speed_xy));
        }
        self.takeoff_pending = false;
        self.mode = mode;
        self.say(Severity::Info, format!("Mode {}", mode.name()));
        Ok(())
    }

    /// Arms the motors. `force` skips the pre-arm checks (ArduPilot's magic 2989).
    pub fn arm(&mut self, force: bool, landed: bool) -> Result<(), Refusal> {
        if self.armed {
            return Ok(());
        }
        if !force {
            if !self.mode.armable() {
                return Err(Refusal::new(format!(
                    "Arm: Mode {} not armable",
                    self.mode.name()
                )));
            }
            if !landed {
                return Err(Refusal::new("Arm: vehicle is not on the ground"));
            }
            self.throttle_check(self.now)?;
            self.prearm_sensor_checks()?;
        }
        self.armed = true;
        self.landed_since = None;
        self.say(Severity::Info, "Arming motors");
        Ok(())
    }

    /// Disarms. In flight only with `force` (ArduPilot's magic 21196).
    pub fn disarm(&mut self, force: bool, landed: bool) -> Result<(), Refusal> {
        if !self.armed {
            return Ok(());
        }
        if !landed && !force {
            return Err(Refusal::new(
                "Disarm: vehicle is flying (use force to disarm in flight)",
            ));
        }
        self.armed = false;
        self.takeoff_pending = false;
        self.say(Severity::Info, "Disarming motors");
        Ok(())
    }

    /// Moves home (where RTL returns) to `home` (geodetic).
    pub fn set_home(&mut self, home: GeoPoint) -> Result<(), Refusal> {
        if !home.is_valid() {
            return Err(Refusal::new("Set home: invalid location"));
        }
        self.home = self.frame.to_ned(&home);
        self.say(
            Severity::Info,
            format!(
                "Home set to {:.7}, {:.7}, {:.1} m",
                home.lat_deg, home.lon_deg, home.alt_m
            ),
        );
        Ok(())
    }

    /// One autopilot step: the setpoint for the controller. Disarms after landing.
    pub fn update(&mut self, now: SimTime, estimate: &Estimate, landed: bool) -> Setpoint {
        self.now = now;
        self.read_mode_switch(now);
        self.landing_checks(now, landed);
        self.failsafe_checks(now, estimate, landed);
        self.health_checks(now, estimate, landed);
        let here = estimate.position;
        if landed
            && self.armed
            && !self.takeoff_pending
            && matches!(self.mode, FlightMode::Guided | FlightMode::Brake)
        {
            // ArduCopter idles on the ground in GUIDED until a take-off: no position hold that
            // the estimate's noise could turn into a hop. The target sits below the ground, so
            // the loops ask for less than the weight and the motors stay at ground idle.
            return hold(
                here + Vector3::new(0.0, 0.0, GROUND_IDLE_DEPTH_M),
                self.heading,
            );
        }
        match self.mode {
            FlightMode::Guided => self.guided_setpoint(now, estimate),
            FlightMode::Auto => self.auto_setpoint(now, estimate, landed),
            FlightMode::Loiter | FlightMode::AltHold | FlightMode::Stabilize => {
                self.stick_setpoint(now, estimate, landed)
            }
            FlightMode::Brake => {
                if self.braking {
                    if estimate.velocity.xy().norm() < BRAKE_STOP_SPEED {
                        self.braking = false;
                        self.hold = here;
                    }
                    Setpoint::Velocity {
                        velocity: Vector3::zeros(),
                        yaw: YawTarget::Heading(self.heading),
                    }
                } else {
                    hold(self.hold, self.heading)
                }
            }
            FlightMode::Land => self.land_setpoint(estimate, self.hold.xy()),
            FlightMode::Rtl => self.rtl_setpoint(estimate),
        }
    }
}

/// Collective thrust that carries the weight, as a fraction of the rotors' maximum.
fn hover_thrust(config: &VehicleConfig) -> f64 {
    let af = &config.airframe;
    let max = 4.0 * af.thrust_coefficient * af.omega_max * af.omega_max;
    af.mass * config.environment.gravity / max
}

fn hold(position: Vector3<f64>, heading: f64) -> Setpoint {
    Setpoint::Position {
        position,
        velocity: Vector3::zeros(),
        yaw: YawTarget::Heading(heading),
    }
}
