//! The autopilot above the controller: arming, flight modes, guided targets, take-off, land,
//! RTL, brake and auto-disarm, with ArduCopter's behaviour. Sans-IO and deterministic: time is
//! passed in, the result is a setpoint, and what an operator should hear is queued as events.

mod auto;
mod failsafe;
mod health;
mod pilot;

use nalgebra::{Vector2, Vector3};

use self::auto::AutoRun;
use self::failsafe::FailsafeState;
pub use self::failsafe::{ActiveFailsafes, BatteryReading};
use self::health::HealthState;
pub use self::health::{FlightSample, Health};
use self::pilot::PilotInput;
pub use self::pilot::Sticks;
use super::geo::{GeoPoint, LocalFrame};
use super::launcher::Launcher;
use super::mode::FlightMode;
use crate::control::{Estimate, Setpoint, YawTarget};
use crate::params::{
    AutopilotConfig, FailsafeConfig, FenceConfig, LandingConfig, PilotConfig, VehicleConfig,
};
use crate::time::SimTime;

/// Why a request was refused, in words an operator understands.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Refusal(pub String);

impl Refusal {
    fn new(s: impl Into<String>) -> Self {
        Self(s.into())
    }
}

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

/// What GUIDED is flying to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GuidedTarget {
    /// Hold or go to a point; heading None keeps the current heading target.
    Position {
        position: Vector3<f64>,
        heading: f64,
    },
    /// Fly a velocity (refreshed by the GCS), with a position feed-forward target if given.
    Velocity {
        velocity: Vector3<f64>,
        yaw: YawTarget,
        received: SimTime,
    },
    /// Position with a velocity feed-forward.
    PositionVelocity {
        position: Vector3<f64>,
        velocity: Vector3<f64>,
        heading: f64,
    },
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum RtlPhase {
    Climb { altitude_down: f64 },
    Return { altitude_down: f64 },
    Land,
}

/// Horizontal speed below which BRAKE turns into a position hold, m/s.
const BRAKE_STOP_SPEED: f64 = 0.3;
/// Horizontal distance at which RTL's return leg counts as arrived, m.
const RTL_ARRIVAL_M: f64 = 1.0;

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
        }
    }

    /// New parameters (set live).
    pub fn set_config(&mut self, config: &VehicleConfig) {
        self.config = config.autopilot;
        self.landing = config.landing;
        self.speed_down = config.control.limits.speed_down;
        self.launcher.set_config(config.launcher);
        self.pilot = config.pilot;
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
        self.launcher.fire(now, estimate, range)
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
        }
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
                let altitude_down = (self.home.z - self.config.rtl_alt).min(here.z);
                self.rtl = if landed {
                    RtlPhase::Land
                } else {
                    RtlPhase::Climb { altitude_down }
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

    /// GUIDED take-off to `altitude` m above home.
    pub fn takeoff(
        &mut self,
        altitude: f64,
        estimate: &Estimate,
        landed: bool,
    ) -> Result<(), Refusal> {
        if self.mode != FlightMode::Guided {
            return Err(Refusal::new(format!(
                "Takeoff: not in GUIDED (mode {})",
                self.mode.name()
            )));
        }
        if !self.armed {
            return Err(Refusal::new("Takeoff: motors not armed"));
        }
        if !landed {
            return Err(Refusal::new("Takeoff: already flying"));
        }
        let altitude = if altitude > 0.0 {
            altitude
        } else {
            self.config.takeoff_alt
        };
        if !(altitude.is_finite() && altitude > 0.0 && altitude <= 1000.0) {
            return Err(Refusal::new(format!(
                "Takeoff: altitude {altitude} m out of range (0, 1000]"
            )));
        }
        let mut target = estimate.position;
        target.z = self.home.z - altitude;
        self.guided = GuidedTarget::Position {
            position: target,
            heading: estimate.heading(),
        };
        self.takeoff_pending = true;
        self.say(Severity::Info, format!("Takeoff to {altitude:.1} m"));
        Ok(())
    }

    fn require_guided(&self, what: &str) -> Result<(), Refusal> {
        if self.mode == FlightMode::Guided {
            Ok(())
        } else {
            Err(Refusal::new(format!(
                "{what}: not in GUIDED (mode {})",
                self.mode.name()
            )))
        }
    }

    /// A guided target needs GUIDED, a vehicle in the air (or taking off) and finite numbers.
    fn check_guided_target(
        &self,
        what: &str,
        landed: bool,
        vectors: &[&Vector3<f64>],
    ) -> Result<(), Refusal> {
        self.require_guided(what)?;
        if landed && !self.takeoff_pending {
            return Err(Refusal::new(format!(
                "{what}: vehicle is on the ground (take off first)"
            )));
        }
        if vectors.iter().all(|v| v.iter().all(|x| x.is_finite())) {
            Ok(())
        } else {
            Err(Refusal::new(format!("{what}: not a finite number")))
        }
    }

    /// GUIDED: go to a local NED point; `heading` None keeps the current heading target.
    pub fn goto(
        &mut self,
        position: Vector3<f64>,
        heading: Option<f64>,
        landed: bool,
    ) -> Result<(), Refusal> {
        self.check_guided_target("Guided target", landed, &[&position])?;
        self.check_fence("Guided target", &position)?;
        let heading = heading.unwrap_or(self.current_heading_target());
        self.guided = GuidedTarget::Position { position, heading };
        Ok(())
    }

    /// GUIDED: fly a velocity until it is not refreshed for the velocity timeout.
    pub fn fly_velocity(
        &mut self,
        velocity: Vector3<f64>,
        yaw: Option<YawTarget>,
        now: SimTime,
        landed: bool,
    ) -> Result<(), Refusal> {
        self.check_guided_target("Guided velocity", landed, &[&velocity])?;
        let yaw = yaw.unwrap_or(YawTarget::Heading(self.current_heading_target()));
        self.guided = GuidedTarget::Velocity {
            velocity,
            yaw,
            received: now,
        };
        Ok(())
    }

    /// GUIDED: position with a velocity feed-forward.
    pub fn fly_position_velocity(
        &mut self,
        position: Vector3<f64>,
        velocity: Vector3<f64>,
        heading: Option<f64>,
        landed: bool,
    ) -> Result<(), Refusal> {
        self.check_guided_target("Guided target", landed, &[&position, &velocity])?;
        self.check_fence("Guided target", &position)?;
        let heading = heading.unwrap_or(self.current_heading_target());
        self.guided = GuidedTarget::PositionVelocity {
            position,
            velocity,
            heading,
        };
        Ok(())
    }

    /// CONDITION_YAW: turn to `heading` (rad) in GUIDED, keeping the position target.
    pub fn set_heading(&mut self, heading: f64) -> Result<(), Refusal> {
        self.require_guided("Yaw")?;
        if !heading.is_finite() {
            return Err(Refusal::new("Yaw: heading is not a number"));
        }
        match &mut self.guided {
            GuidedTarget::Position { heading: h, .. }
            | GuidedTarget::PositionVelocity { heading: h, .. } => *h = heading,
            GuidedTarget::Velocity { yaw, .. } => *yaw = YawTarget::Heading(heading),
        }
        Ok(())
    }

    fn current_heading_target(&self) -> f64 {
        match self.guided {
            GuidedTarget::Position { heading, .. }
            | GuidedTarget::PositionVelocity { heading, .. } => heading,
            GuidedTarget::Velocity {
                yaw: YawTarget::Heading(h),
                ..
            } => h,
            GuidedTarget::Velocity { .. } => self.heading,
        }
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

    fn landing_checks(&mut self, now: SimTime, landed: bool) {
        if !landed {
            self.landed_since = None;
            if self.was_landed && self.armed {
                self.takeoff_pending = false;
            }
            self.was_landed = false;
            return;
        }
        self.was_landed = true;
        if self.launcher.is_armed() {
            self.launcher.on_landed();
            self.say(Severity::Notice, "Launcher safe (landed)");
        }
        if !self.armed {
            return;
        }
        let since = *self.landed_since.get_or_insert(now);
        let auto_landing = self.mode == FlightMode::Auto && self.auto_landing();
        if matches!(self.mode, FlightMode::Land)
            || matches!(self.mode, FlightMode::Rtl) && self.rtl == RtlPhase::Land
            || auto_landing
        {
            if self.takeoff_pending {
                return;
            }
            self.armed = false;
            self.say(Severity::Info, "Landed: disarming motors");
            if auto_landing {
                let here = self.hold;
                self.auto_landed(here);
            }
            return;
        }
        if self.takeoff_pending {
            return;
        }
        if self.config.disarm_delay > 0.0
            && now.micros_since(since) as f64 >= self.config.disarm_delay * 1e6
        {
            self.armed = false;
            self.say(Severity::Info, "Auto disarmed (landed)");
        }
    }

    fn guided_setpoint(&mut self, now: SimTime, estimate: &Estimate) -> Setpoint {
        match self.guided {
            GuidedTarget::Position { position, heading } => hold(position, heading),
            GuidedTarget::PositionVelocity {
                position,
                velocity,
                heading,
            } => Setpoint::Position {
                position,
                velocity,
                yaw: YawTarget::Heading(heading),
            },
            GuidedTarget::Velocity {
                velocity,
                yaw,
                received,
            } => {
                if now.micros_since(received) as f64 > self.config.velocity_timeout * 1e6 {
                    // Stale velocity: stop and hold where we are (ArduCopter's guided timeout).
                    let heading = estimate.heading();
                    self.guided = GuidedTarget::Position {
                        position: estimate.position,
                        heading,
                    };
                    self.say(Severity::Warning, "Guided velocity timed out: holding");
                    hold(estimate.position, heading)
                } else {
                    Setpoint::Velocity { velocity, yaw }
                }
            }
        }
    }

    fn land_setpoint(&self, estimate: &Estimate, north_east: Vector2<f64>) -> Setpoint {
        let height = self.home.z - estimate.position.z;
        let rate = if height > self.landing.alt_low {
            self.speed_down
        } else {
            self.landing.speed
        };
        Setpoint::HorizontalClimb {
            north_east,
            climb_rate: -rate,
            yaw: YawTarget::Heading(self.heading),
        }
    }

    fn rtl_setpoint(&mut self, estimate: &Estimate) -> Setpoint {
        let here = estimate.position;
        match self.rtl {
            RtlPhase::Climb { altitude_down } => {
                if here.z <= altitude_down + 0.5 {
                    self.rtl = RtlPhase::Return { altitude_down };
                }
                hold(
                    Vector3::new(self.hold.x, self.hold.y, altitude_down),
                    self.heading,
                )
            }
            RtlPhase::Return { altitude_down } => {
                let target = Vector3::new(self.home.x, self.home.y, altitude_down);
                if (here.xy() - target.xy()).norm() < RTL_ARRIVAL_M
                    && estimate.velocity.norm() < 0.5
                {
                    self.rtl = RtlPhase::Land;
                    self.hold = target;
                }
                hold(target, self.heading)
            }
            RtlPhase::Land => self.land_setpoint(estimate, self.home.xy()),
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
