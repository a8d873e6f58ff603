//! One complete simulated vehicle as the outside world sees it: physics and controller (the
//! world), the autopilot's modes, the parameter set and a battery. The MAVLink layer talks to
//! this and to nothing below it. Sans-IO: persistence is a request the caller carries out.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use super::world::World;
use crate::camera::Site;
use crate::control::Estimate;
use crate::dynamics::{BodyState, Facade, Impact, Rocket, Shot, fly, separate};
use crate::faults::{InjectedFaults, SensorFault};
use crate::params::{PARAMS, ParamError, ParamSet, VehicleConfig};
use crate::time::SimTime;
use crate::vehicle::{
    Action, Autopilot, BatteryReading, FlightSample, GeoPoint, Health, Interlock, MotorTest,
    Override, Refusal, Severity, Sticks, TestThrottle,
};
use crate::vocab::ShotText;

/// Air density for the battery's induced-power estimate, kg/m³.
const AIR_DENSITY: f64 = 1.225;
/// Rotor disc radius for the same estimate (15-inch propellers), m.
const ROTOR_RADIUS: f64 = 0.19;

/// The parameter that loads the launcher's magazine (LNCH_ROUNDS).
const ROUNDS_KEY: crate::params::Key = crate::params::Key::LAUNCHER_ROUNDS;
/// Setting SIM_SHOVE_TIME starts a shove; it returns to 0 when the shove is over.
const SHOVE_TIME_KEY: crate::params::Key = crate::params::Key::FAULTS_SHOVE_TIME_MS;
/// What an injected WRONG battery fault makes the monitor read, as a fraction of the truth.
const WRONG_BATTERY_FACTOR: f64 = 0.7;

/// The configuration with what depends on where home is (metres per degree of longitude).
fn located(mut config: VehicleConfig, origin: GeoPoint) -> VehicleConfig {
    config.sensors.gps.cos_lat = origin.lat_deg.to_radians().cos();
    config
}

/// Fire attempts kept for observers (a flood of refused commands must not grow memory).
const FIRE_JOURNAL_LEN: usize = 32;
/// ArduPilot SITL reports a touchdown only this long after the last one it reported, µs.
const HIT_GROUND_QUIET_US: u64 = 1_000_000;
/// Rounds that left, kept for the camera (in flight, then their scorch marks): a magazine
/// holds at most 16, so this is several reloads' worth.
const LAUNCHES_KEPT: usize = 64;

/// A fire command (MAVLink, mission or servo trigger) and what came of it. The training
/// recorder reads these; `seq` counts every attempt since the vehicle started.
#[derive(Clone, Debug, PartialEq)]
pub struct FireAttempt {
    pub seq: u64,
    pub time: SimTime,
    pub result: Result<FiredRound, String>,
}

/// A round that left: the vehicle's true state at the launch and where the rocket went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FiredRound {
    pub round: u32,
    /// Local NED, m; m/s; rad.
    pub position: Vector3<f64>,
    pub speed: f64,
    pub tilt: f64,
    /// None when no facade is defined (the shot is not scored).
    pub impact: Option<Impact>,
    /// The rocket as it left the muzzle (what its flight was computed from).
    pub shot: Shot,
}

/// Battery state (a simple coulomb counter).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Battery {
    pub consumed_mah: f64,
    pub current_a: f64,
    pub voltage_v: f64,
    /// 0..=100.
    pub remaining_pct: f64,
}

#[derive(Clone, Debug)]
pub struct SimVehicle {
    files: Vec<PathBuf>,
    base: ParamSet,
    params: ParamSet,
    config: VehicleConfig,
    world: World,
    autopilot: Autopilot,
    origin: GeoPoint,
    heading: f64,
    battery: Battery,
    /// Where changed parameters persist (None: nowhere).
    state_file: Option<PathBuf>,
    params_dirty: bool,
    /// The building the launcher aims at, if one is defined (scenarios define it), and where
    /// the operator is meant to launch from (for the camera's scene), if known.
    facade: Option<Facade>,
    launch_point: Option<Vector3<f64>>,
    /// The last LAUNCHES_KEPT rounds that left, with their launch times, oldest first.
    launches: std::collections::VecDeque<(SimTime, FiredRound)>,
    last_impact: Option<Impact>,
    motor_test: Option<MotorTest>,
    /// A SIM_SHOVE was started and SIM_SHOVE_TIME is to return to 0 when it ends.
    shove_started: bool,
    /// The last FIRE_JOURNAL_LEN fire attempts, and how many there have been.
    fire_journal: std::collections::VecDeque<FireAttempt>,
    fire_attempts: u64,
    /// Parameters a training task set: in force, but persisted with the value they had before
    /// (registry index → that value), until a GCS sets them.
    transient: std::collections::BTreeMap<usize, f64>,
    /// Parameters changed other than by a GCS's PARAM_SET, for the MAVLink layer to announce
    /// (as ArduPilot sends PARAM_VALUE on every change). Registry indices, each at most once.
    to_announce: Vec<usize>,
    /// When "SIM Hit ground" was last said.
    last_hit_ground: Option<SimTime>,
}

impl SimVehicle {
    /// A vehicle at rest at `origin` (home), facing `heading` (rad). `files` are the parameter
    /// files (base first); `state_overlay` a persisted overlay read after them, if present.
    pub fn new(
        files: Vec<PathBuf>,
        state_file: Option<PathBuf>,
        origin: GeoPoint,
        heading: f64,
    ) -> Result<Self, ParamError> {
        let base = ParamSet::load(&files)?;
        let mut all = files.clone();
        if let Some(f) = &state_file
            && f.exists()
        {
            all.push(f.clone());
        }
        let params = ParamSet::load(&all)?;
        let config = located(VehicleConfig::from_params(&params)?, origin);
        let world = World::new(config, BodyState::at_rest(Vector3::zeros(), heading));
        let autopilot = Autopilot::new(&config, origin, heading);
        let battery = Battery {
            consumed_mah: 0.0,
            current_a: 0.0,
            voltage_v: config.battery.voltage_full,
            remaining_pct: 100.0,
        };
        Ok(Self {
            files,
            base,
            params,
            config,
            world,
            autopilot,
            origin,
            heading,
            battery,
            state_file,
            params_dirty: false,
            facade: None,
            launch_point: None,
            launches: Default::default(),
            last_impact: None,
            motor_test: None,
            shove_started: false,
            fire_journal: Default::default(),
            fire_attempts: 0,
            transient: Default::default(),
            to_announce: Vec::new(),
            last_hit_ground: None,
        })
    }

    /// The same vehicle switched off and on again: parameters re-read, on the ground at home,
    /// at the same site (the building does not move).
    pub fn rebooted(&self) -> Result<Self, ParamError> {
        let mut v = Self::new(
            self.files.clone(),
            self.state_file.clone(),
            self.origin,
            self.heading,
        )?;
        v.facade = self.facade;
        v.launch_point = self.launch_point;
        Ok(v)
    }

    pub fn time(&self) -> SimTime {
        self.world.time()
    }
    pub fn world(&self) -> &World {
        &self.world
    }
    pub fn autopilot(&self) -> &Autopilot {
        &self.autopilot
    }
    pub fn autopilot_mut(&mut self) -> &mut Autopilot {
        &mut self.autopilot
    }
    pub fn config(&self) -> &VehicleConfig {
        &self.config
    }
    pub fn params(&self) -> &ParamSet {
        &self.params
    }
    pub fn battery(&self) -> &Battery {
        &self.battery
    }
    pub fn estimate(&self) -> Estimate {
        self.world.estimate()
    }
    pub fn is_landed(&self) -> bool {
        self.world.is_landed()
    }

    /// A training task's instructor event: `set_param`, but persisted with the value before
    /// the session (the task's weather is not the vehicle's), and announced to the GCSes.
    pub fn set_param_for_session(&mut self, index: usize, value: f64) -> Result<(), String> {
        for i in self.set_param_unsaved(index, value)? {
            self.announce(i);
        }
        Ok(())
    }

    /// `set_param`, but persisted with the value before: what the command line sets for one
    /// run (`--speedup`, `--instance`) is not the vehicle's memory. Returns the registry
    /// indices set (the parameter, and its ArduPilot 4.6 partner).
    pub fn set_param_unsaved(&mut self, index: usize, value: f64) -> Result<Vec<usize>, String> {
        let partner = crate::params::linked(index, value).map(|(j, _)| j);
        // What persists for each: the value kept for it already (a second event on the same
        // parameter), else its value now.
        let kept: Vec<(usize, f64)> = std::iter::once(index)
            .chain(partner)
            .filter(|&i| i < PARAMS.len())
            .map(|i| {
                let now = self.params.value(i);
                (i, self.transient.get(&i).copied().unwrap_or(now))
            })
            .collect();
        let was_dirty = self.params_dirty;
        self.set_param(index, value)?;
        for &(i, v) in &kept {
            self.transient.insert(i, v);
        }
        // What persists is unchanged: nothing new to write (an unwritable state folder is not
        // told of a change it never had to hold).
        self.params_dirty = was_dirty;
        Ok(kept.into_iter().map(|(i, _)| i).collect())
    }

    /// The parameters the state folder's overlay set to other values than the parameter
    /// files (registry order): what a start restored.
    pub fn restored_params(&self) -> Vec<(&'static crate::params::ParamDef, f64)> {
        self.params
            .iter()
            .enumerate()
            .filter(|&(i, (_, v))| v.to_bits() != self.base.value(i).to_bits())
            .map(|(_, item)| item)
            .collect()
    }

    fn announce(&mut self, index: usize) {
        if !self.to_announce.contains(&index) {
            self.to_announce.push(index);
        }
    }

    /// Parameters changed since the last call other than by PARAM_SET (registry indices).
    pub fn take_param_announcements(&mut self) -> Vec<usize> {
        std::mem::take(&mut self.to_announce)
    }

    /// Sets parameter `index` (registry order) to `value` (file units), as a GCS sets it. On
    /// success the configuration takes effect at once and the change is queued for persistence.
    pub fn set_param(&mut self, index: usize, value: f64) -> Result<(), String> {
        let result = self.apply_param(index, value);
        if result.is_ok() {
            // Set by a GCS: the value is the vehicle's now, persisted as it is.
            let partner = crate::params::linked(index, value).map(|(j, _)| j);
            for i in std::iter::once(index).chain(partner) {
                if self.transient.remove(&i).is_some() {
                    self.params_dirty = true;
                }
            }
        }
        result
    }

    fn apply_param(&mut self, index: usize, value: f64) -> Result<(), String> {
        // LNCH_ROUNDS loads the magazine, which only a ground crew can do.
        let reload = PARAMS.get(index).is_some_and(|d| d.key == ROUNDS_KEY);
        let unchanged =
            index < PARAMS.len() && value.to_bits() == self.params.value(index).to_bits();
        if reload && (self.autopilot.is_armed() || !self.world.is_landed()) {
            if unchanged {
                return Ok(());
            }
            return Err("cannot reload the launcher in flight: land and disarm first".into());
        }
        if unchanged && !reload {
            return Ok(());
        }
        let origin = self
            .state_file
            .clone()
            .unwrap_or_else(|| PathBuf::from("<mavlink>"));
        let mut next = self.params.clone();
        next.set(index, value, &origin)?;
        let config = VehicleConfig::from_params(&next).map_err(|e| match e {
            ParamError::Invalid { key, reason, .. } => format!("{key}: {reason}"),
            other => other.to_string(),
        })?;
        let config = located(config, self.origin);
        if PARAMS[index].key == SHOVE_TIME_KEY && value > 0.0 {
            self.world
                .shove(config.faults.shove, config.faults.shove_time);
            self.shove_started = true;
        }
        self.params = next;
        self.config = config;
        if reload {
            self.autopilot.reload_launcher(config.launcher.rounds);
            self.world.reload();
        }
        // Rockets already fired stay fired: re-derive the airframe without them.
        let mut applied = config;
        applied.airframe = self.airframe_after_launches(&config)?;
        applied.control.airframe = applied.airframe;
        self.world.apply_config(applied);
        self.autopilot.set_config(&config);
        self.params_dirty = true;
        Ok(())
    }

    /// The airframe of `config` with the rockets fired so far removed.
    fn airframe_after_launches(
        &self,
        config: &VehicleConfig,
    ) -> Result<crate::dynamics::Airframe, String> {
        let mut airframe = config.airframe;
        let mut shift = Vector3::zeros();
        let at_rest = BodyState::at_rest(Vector3::zeros(), 0.0);
        for _ in 0..self.autopilot.launcher().spent() {
            let rocket = Rocket {
                position_frd: config.rocket.rocket.position_frd - shift,
                ..config.rocket.rocket
            };
            let sep = separate(&airframe, &at_rest, &rocket).map_err(|e| e.to_string())?;
            airframe = sep.airframe;
            shift += sep.cg_shift_frd;
        }
        Ok(airframe)
    }

    /// The building the launcher aims at (None: impacts are not scored), with no launch
    /// point (`set_site` gives one).
    pub fn set_facade(&mut self, facade: Option<Facade>) {
        self.facade = facade;
        self.launch_point = None;
    }

    /// The site: the building the launcher aims at and the launch point (None: no building,
    /// impacts are not scored).
    pub fn set_site(&mut self, site: Option<Site>) {
        self.facade = site.map(|s| s.facade);
        self.launch_point = site.map(|s| s.launch_point);
    }

    /// The site the camera draws, if there is a building. Without a known launch point the
    /// window's centre stands in for it (it only places the neighbouring buildings).
    pub fn site(&self) -> Option<Site> {
        self.facade.map(|facade| Site {
            facade,
            launch_point: self.launch_point.unwrap_or(facade.window_centre),
        })
    }

    /// The building the launcher aims at, if any.
    pub fn facade(&self) -> Option<&Facade> {
        self.facade.as_ref()
    }

    /// The rounds that left (at most the last 64), with their launch times, oldest first.
    pub fn launches(&self) -> impl Iterator<Item = &(SimTime, FiredRound)> {
        self.launches.iter()
    }

    /// The interlock that would refuse MAV_CMD_DO_FIRE_ROCKET now, from the same estimate and
    /// range `fire_rocket` checks (None: it would fire).
    pub fn fire_interlock(&self) -> Option<Interlock> {
        let estimate = self.world.estimate();
        self.autopilot
            .fire_interlock(&estimate, self.target_range(&estimate))
    }

    /// What the range interlock measures: from the estimated position to the window's centre.
    fn target_range(&self, estimate: &Estimate) -> Option<f64> {
        self.facade
            .map(|f| (f.window_centre - estimate.position).norm())
    }

    /// Where the last rocket went.
    pub fn last_impact(&self) -> Option<&Impact> {
        self.last_impact.as_ref()
    }

    /// The last fire attempts, oldest first (at most 32; `seq` numbers every attempt).
    pub fn fire_journal(&self) -> impl Iterator<Item = &FireAttempt> {
        self.fire_journal.iter()
    }

    /// MAV_CMD_DO_FIRE_ROCKET: checks the interlocks, then separates the rocket (mass, centre
    /// of gravity, inertia; the controller is told), starts the friction pulse, and flies the
    /// rocket from the muzzle to the facade to score it.
    pub fn fire_rocket(&mut self) -> Result<(), Refusal> {
        let result = self.try_fire();
        self.fire_attempts += 1;
        if self.fire_journal.len() == FIRE_JOURNAL_LEN {
            self.fire_journal.pop_front();
        }
        self.fire_journal.push_back(FireAttempt {
            seq: self.fire_attempts,
            time: self.world.time(),
            result: result.as_ref().copied().map_err(|e| e.0.clone()),
        });
        result.map(|_| ())
    }

    fn try_fire(&mut self) -> Result<FiredRound, Refusal> {
        let truth = *self.world.plant().state();
        let estimate = self.world.estimate();
        let range = self.target_range(&estimate);
        let round = self.autopilot.fire(self.world.time(), &estimate, range)?;
        let (_, shot) = self
            .world
            .fire()
            .map_err(|e| Refusal(format!("Fire: {e}")))?;
        let fired = FiredRound {
            round,
            position: truth.position,
            speed: truth.velocity.norm(),
            tilt: (truth.attitude * Vector3::z()).z.clamp(-1.0, 1.0).acos(),
            impact: None,
            shot,
        };
        let loaded = self.autopilot.launcher().loaded();
        let fired_text = ShotText::Fired {
            round,
            loaded: Some(loaded),
        };
        self.autopilot
            .notify(Severity::Notice, fired_text.sentence());
        if let Some(facade) = self.facade {
            let impact = fly(&shot, &facade);
            let result = ShotText::Result {
                round,
                outcome: impact.outcome,
                miss_m: impact.miss_distance,
            };
            self.autopilot.notify(Severity::Notice, result.sentence());
            self.last_impact = Some(impact);
        } else {
            self.autopilot
                .notify(Severity::Info, ShotText::NotScored.sentence());
        }
        let fired = FiredRound {
            impact: self.facade.and(self.last_impact),
            ..fired
        };
        if self.launches.len() == LAUNCHES_KEPT {
            self.launches.pop_front();
        }
        self.launches.push_back((self.world.time(), fired));
        Ok(fired)
    }

    /// MAV_CMD_DO_SET_SERVO: on the launcher's output at or above its PWM threshold this fires
    /// (so that stock mission items can launch); motor outputs, and outputs whose
    /// SERVOn_FUNCTION gives them another use, are refused; other outputs are not simulated and
    /// are accepted.
    pub fn set_servo(&mut self, channel: u16, pwm: u16) -> Result<(), Refusal> {
        if (1..=4).contains(&channel) {
            return Err(Refusal(format!("Set servo: output {channel} is a motor")));
        }
        if !(1..=16).contains(&channel) {
            return Err(Refusal(format!("Set servo: no output {channel} (1-16)")));
        }
        if self.autopilot.launcher().is_fire_trigger(channel, pwm) {
            return self.fire_rocket();
        }
        if !self.config.outputs.settable(channel) {
            let function = self.config.outputs.functions[usize::from(channel) - 1];
            return Err(Refusal(format!(
                "Set servo: output {channel} is in use (SERVO{channel}_FUNCTION {function})"
            )));
        }
        Ok(())
    }

    /// MAV_CMD_DO_MOTOR_TEST: spins the motor at test-sequence position `seq` (ArduCopter's
    /// numbering) on the ground, disarmed, for `seconds`; `count` motors one after another.
    pub fn motor_test(
        &mut self,
        seq: f64,
        throttle: TestThrottle,
        seconds: f64,
        count: f64,
    ) -> Result<(), Refusal> {
        let state = (self.autopilot.is_armed(), self.world.is_landed());
        let test = MotorTest::start(seq, throttle, seconds, count, self.world.time(), state)?;
        if self.motor_test.is_none() {
            self.autopilot.notify(Severity::Info, "starting motor test");
        }
        self.motor_test = Some(test);
        Ok(())
    }

    /// Where the mission persists: next to the parameters (None: nowhere).
    pub fn mission_file(&self) -> Option<PathBuf> {
        Some(self.state_file.as_ref()?.with_file_name("mission.toml"))
    }

    /// The overlay to persist, if parameters changed since the last call.
    pub fn take_param_overlay(&mut self) -> Option<(PathBuf, String)> {
        if !std::mem::take(&mut self.params_dirty) {
            return None;
        }
        let file = self.state_file.clone()?;
        let mut persisted = self.params.clone();
        for (&i, &v) in &self.transient {
            // A value that was in force once is valid; a failure would only keep the new one.
            let _ = persisted.set(i, v, Path::new("<before the session>"));
        }
        Some((file, persisted.overlay_against(&self.base)))
    }

    pub fn param_count(&self) -> usize {
        PARAMS.len()
    }

    /// The parameters as the vehicle's files set them, before changes made since (the
    /// defaults a DataFlash log's PARM rows carry).
    pub fn default_params(&self) -> &ParamSet {
        &self.base
    }

    /// ArduCopter output `output`'s PWM, µs: 1000 at rest, 2000 at the largest rotor speed on
    /// a motor (QUAD/X order), 1000 on an output that is not a motor.
    pub fn output_pwm(&self, output: u8) -> u16 {
        let spinning = self.world.is_armed() || self.world.motor_test_running();
        match crate::frames::rotor_of_arducopter_output(output) {
            Some(r) if spinning => {
                let w = self.world.plant().state().rotor_speed[r];
                let fraction = (w / self.config.airframe.omega_max).clamp(0.0, 1.0);
                (1000.0 + 1000.0 * fraction).round() as u16
            }
            _ => 1000,
        }
    }

    /// Limits horizontal speed (DO_CHANGE_SPEED), m/s.
    pub fn set_speed_xy(&mut self, speed: f64) {
        self.world.set_speed_xy(speed);
    }

    /// The battery as its monitor reads it: SIM_BATT_VOLTAGE, an injected fault, or the model.
    /// None when the monitor is off (MAV_CMD_INJECT_FAILURE BATTERY OFF).
    pub fn battery_monitor(&self) -> Option<Battery> {
        if !self.config.battery.monitored {
            return None; // BATT_MONITOR 0
        }
        let mut b = self.battery;
        if let Some(v) = self.config.faults.battery_voltage {
            b.voltage_v = v;
        }
        match self.world.injected_faults().battery {
            SensorFault::Off => return None,
            SensorFault::Wrong => {
                b.voltage_v *= WRONG_BATTERY_FACTOR;
                b.remaining_pct *= WRONG_BATTERY_FACTOR;
            }
            _ => {}
        }
        Some(b)
    }

    /// Faults injected with MAV_CMD_INJECT_FAILURE.
    pub fn injected_faults(&self) -> InjectedFaults {
        *self.world.injected_faults()
    }

    /// MAV_CMD_INJECT_FAILURE: takes effect at once.
    pub fn set_injected_faults(&mut self, faults: InjectedFaults) {
        self.world.set_injected_faults(faults);
    }

    /// RC override channels from the ground station (its joystick's axes arrive as overrides
    /// of the stick channels), through the simulated radio: SIM_RC_FAIL 1 loses them, 2 gives
    /// neutral sticks with the throttle low instead.
    pub fn rc_override(&mut self, overrides: &[Override], now: SimTime) -> Result<(), Refusal> {
        match self.config.faults.rc_fail {
            0 => self.autopilot.rc_override(overrides, now),
            _ => self.set_sticks(Sticks::CENTRED, now),
        }
    }

    /// Sticks from the ground station, through the simulated radio (SIM_RC_FAIL).
    pub fn set_sticks(&mut self, sticks: Sticks, now: SimTime) -> Result<(), Refusal> {
        match self.config.faults.rc_fail {
            1 => Ok(()), // no pulses: the sticks never arrive
            2 => self.autopilot.set_sticks(
                Sticks {
                    throttle: 0.0,
                    ..Sticks::CENTRED
                },
                now,
            ),
            _ => self.autopilot.set_sticks(sticks, now),
        }
    }

    /// What the autopilot is told of its sensors and estimator.
    fn health(&self) -> Health {
        let fix = self.world.sensors().last_fix();
        Health {
            ekf: *self.world.estimator_status(),
            gps_3d_fix: self.world.sensors().health().gps,
            satellites: fix.map_or(0, |f| f.satellites),
        }
    }

    /// What the crash and thrust-loss checks read, from the controller's last output.
    fn flight_sample(&self) -> Option<FlightSample> {
        let out = self.world.control_output()?;
        let e = self.world.estimate();
        let wmax = self.config.airframe.omega_max;
        let (rotor, fastest) = out
            .rotor_speed
            .iter()
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (i, w)| if *w > best.1 { (i, *w) } else { best },
            );
        let target_tilt = (out.attitude_target * Vector3::z())
            .z
            .clamp(-1.0, 1.0)
            .acos();
        let gravity = Vector3::new(0.0, 0.0, self.config.environment.gravity);
        // ArduCopter's attitude error here is the thrust vector's: between the body z axes.
        let z_target = out.attitude_target * Vector3::z();
        let z_now = e.attitude * Vector3::z();
        Some(FlightSample {
            attitude_error: z_target.angle(&z_now),
            target_tilt,
            acceleration: e.attitude * self.world.specific_force() + gravity,
            saturated_rotor: (fastest >= 0.999 * wmax).then_some(rotor),
            climb_down: e.velocity.z,
        })
    }

    /// One physics step with the autopilot in the loop.
    pub fn step(&mut self) {
        let estimate = self.world.estimate();
        let landed = self.world.is_landed();
        let health = self.health();
        self.autopilot.set_health(health);
        if let Some(b) = self.battery_monitor() {
            let reading = BatteryReading {
                voltage: b.voltage_v,
                consumed_mah: b.consumed_mah,
                capacity_mah: self.config.battery.capacity_mah,
            };
            self.autopilot
                .battery_reading(self.world.time(), reading, &estimate, landed);
        }
        let setpoint = self.autopilot.update(self.world.time(), &estimate, landed);
        self.world.set_setpoint(setpoint);
        for action in self.autopilot.take_actions() {
            let result = match action {
                Action::FireRocket => self.fire_rocket(),
                Action::SetServo { channel, pwm } => self.set_servo(channel, pwm),
                Action::SetSpeed(speed) => {
                    self.set_speed_xy(speed);
                    Ok(())
                }
            };
            if let Err(refusal) = result {
                self.autopilot.notify(Severity::Warning, refusal.0);
            }
        }
        match (self.autopilot.is_armed(), self.world.is_armed()) {
            (true, false) => self.world.arm(),
            (false, true) => self.world.disarm(),
            _ => {}
        }
        if let Some(test) = self.motor_test {
            let output = (!self.autopilot.is_armed())
                .then(|| test.output(self.world.time()))
                .flatten();
            self.world.set_motor_test(output);
            if output.is_none() {
                self.motor_test = None;
                self.autopilot.notify(Severity::Info, "finished motor test");
            }
        }
        let touchdowns = self.world.plant().touchdowns();
        self.world.step();
        self.report_touchdown(touchdowns);
        self.drain_battery();
        if let Some(sample) = self.flight_sample() {
            let dt = self.config.sim.step_us as f64 * 1e-6;
            let (now, landed) = (self.world.time(), self.world.is_landed());
            self.autopilot.flight_checks(now, &sample, landed, dt);
        }
        if self.shove_started && !self.world.shoving() {
            self.shove_started = false;
            let i = SHOVE_TIME_KEY.index();
            let _ = self.set_param(i, 0.0);
            self.announce(i);
        }
    }

    /// ArduPilot SITL's words for a touchdown after `before` of them: its vertical speed, as
    /// printf's %f writes it, at most once a second.
    fn report_touchdown(&mut self, before: u64) {
        let plant = self.world.plant();
        let now = self.world.time();
        let Some(touchdown) = plant
            .last_touchdown()
            .filter(|_| plant.touchdowns() > before)
        else {
            return;
        };
        if self
            .last_hit_ground
            .is_some_and(|t| now.micros_since(t) <= HIT_GROUND_QUIET_US)
        {
            return;
        }
        self.last_hit_ground = Some(now);
        let text = format!("SIM Hit ground at {:.6} m/s", touchdown.descent_speed);
        self.autopilot.notify(Severity::Info, text);
    }

    fn drain_battery(&mut self) {
        let s = self.world.plant().state();
        let af = self.world.plant().airframe();
        let area = std::f64::consts::PI * ROTOR_RADIUS * ROTOR_RADIUS;
        let induced: f64 = s
            .rotor_speed
            .iter()
            .map(|w| {
                let thrust = af.thrust_coefficient * w * w;
                thrust * thrust.sqrt()
            })
            .sum::<f64>()
            / (2.0 * AIR_DENSITY * area).sqrt();
        let b = &self.config.battery;
        let power = induced / b.efficiency;
        let voltage = b.voltage_empty
            + (b.voltage_full - b.voltage_empty) * self.battery.remaining_pct / 100.0;
        let current = power / voltage.max(1e-3);
        let dt_h = self.config.sim.step_us as f64 * 1e-6 / 3600.0;
        self.battery.consumed_mah += current * dt_h * 1000.0;
        self.battery.current_a = current;
        self.battery.voltage_v = voltage;
        self.battery.remaining_pct =
            (100.0 * (1.0 - self.battery.consumed_mah / b.capacity_mah)).clamp(0.0, 100.0);
    }
}
