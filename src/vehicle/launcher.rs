//! The launch procedure operators train: the launcher is armed only with the vehicle armed,
//! airborne and a round loaded; it fires only when armed and with the vehicle steady; it goes
//! safe after the last round and on landing. Each refusal says which condition failed.

use super::interlock::{FireConditions, Interlock};
use super::refusal::Refusal;
use crate::params::LauncherConfig;
use crate::time::SimTime;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Launcher {
    config: LauncherConfig,
    loaded: u32,
    armed: bool,
    /// Launches since the vehicle started.
    fired: u32,
    /// Rounds fired since the magazine was last loaded: they no longer weigh on the airframe.
    spent: u32,
    last_fire: Option<SimTime>,
}

impl Launcher {
    pub fn new(config: LauncherConfig) -> Self {
        Self {
            config,
            loaded: config.rounds,
            armed: false,
            fired: 0,
            spent: 0,
            last_fire: None,
        }
    }

    /// Loads the magazine with `rounds` fresh rounds (on the ground, disarmed: the caller checks).
    pub fn reload(&mut self, rounds: u32) {
        self.loaded = rounds;
        self.spent = 0;
        self.armed = false;
    }

    /// Rounds fired since the last load (the airframe is that much lighter).
    pub fn spent(&self) -> u32 {
        self.spent
    }

    /// New interlock limits (parameters set live); the magazine is not refilled.
    pub fn set_config(&mut self, config: LauncherConfig) {
        self.config = config;
    }

    pub fn loaded(&self) -> u32 {
        self.loaded
    }
    pub fn fired(&self) -> u32 {
        self.fired
    }
    pub fn is_armed(&self) -> bool {
        self.armed
    }
    pub fn last_fire(&self) -> Option<SimTime> {
        self.last_fire
    }

    /// Arms (`on`) or makes safe the launcher.
    pub fn arm(&mut self, on: bool, vehicle_armed: bool, landed: bool) -> Result<(), Refusal> {
        if !on {
            self.armed = false;
            return Ok(());
        }
        if !vehicle_armed {
            return Err(Refusal("Launcher: vehicle not armed".into()));
        }
        if landed {
            return Err(Refusal("Launcher: vehicle not airborne".into()));
        }
        if self.loaded == 0 {
            return Err(Refusal("Launcher: no round loaded".into()));
        }
        self.armed = true;
        Ok(())
    }

    /// What the interlocks see now: the launcher's own state and the vehicle's `speed` (m/s),
    /// `tilt` (rad) and `range` to the target window, if there is a target.
    fn conditions(&self, speed: f64, tilt: f64, range: Option<f64>) -> FireConditions {
        FireConditions {
            armed: self.armed,
            loaded: self.loaded,
            speed,
            tilt,
            range,
        }
    }

    /// The interlock that would refuse a fire now (None: it would be accepted); what `fire`
    /// checks, asked without firing.
    pub fn interlock(&self, speed: f64, tilt: f64, range: Option<f64>) -> Option<Interlock> {
        Interlock::first(&self.config, &self.conditions(speed, tilt, range))
    }

    /// Checks every firing interlock and, if all hold, uses one round. The caller then carries
    /// out the launch. `speed` (m/s) and `tilt` (rad) are the vehicle's; `range` is the distance
    /// to the target window, if there is a target.
    pub fn fire(
        &mut self,
        now: SimTime,
        speed: f64,
        tilt: f64,
        range: Option<f64>,
    ) -> Result<u32, Refusal> {
        if let Some(why) = self.interlock(speed, tilt, range) {
            return Err(why.refusal());
        }
        self.loaded -= 1;
        self.fired += 1;
        self.spent += 1;
        self.last_fire = Some(now);
        if self.loaded == 0 {
            self.armed = false;
        }
        Ok(self.fired)
    }

    /// Whether DO_SET_SERVO to `pwm` µs on output `channel` is the fire trigger.
    pub fn is_fire_trigger(&self, channel: u16, pwm: u16) -> bool {
        self.config.servo_channel != 0
            && channel == self.config.servo_channel
            && pwm >= self.config.servo_fire_pwm
    }

    /// The firing limits: speed (m/s) and tilt (rad).
    pub fn limits(&self) -> (f64, f64) {
        (self.config.max_speed, self.config.max_tilt)
    }

    /// The output the trigger is wired to (0: none).
    pub fn servo_channel(&self) -> u16 {
        self.config.servo_channel
    }

    /// On the ground the launcher is always safe.
    pub fn on_landed(&mut self) {
        self.armed = false;
    }
}
