//! One simulated vehicle: plant, wind, sensors, estimator, controller and land detector
//! advanced together on the simulated clock. The controller flies on the estimate (the true
//! state only with AHRS_EKF_TYPE 10); faults from `SIM_*` parameters and injected ones act here.

use nalgebra::Vector4;

use crate::control::{ControlOutput, Estimate, FlightController, Setpoint, YawTarget};
use crate::dynamics::Wind;
use crate::dynamics::{
    BodyState, ExternalWrench, LaunchPulse, Plant, Rocket, Separation, SeparationError, Shot,
    separate,
};
use crate::estimator::{Estimator, EstimatorStatus};
use crate::faults::InjectedFaults;
use crate::frames::arducopter_output_of_rotor;
use crate::params::VehicleConfig;
use crate::sensors::{Sensors, Truth};
use crate::time::SimTime;
use crate::vehicle::LandDetector;

#[derive(Clone, Debug)]
pub struct World {
    config: VehicleConfig,
    plant: Plant,
    controller: FlightController,
    land_detector: LandDetector,
    time: SimTime,
    armed: bool,
    setpoint: Setpoint,
    output: Option<ControlOutput>,
    /// The launch pulse's wrench and when it ends, while the rocket is in the tube.
    pulse: Option<(ExternalWrench, SimTime)>,
    /// How far launches have moved the centre of gravity, body FRD (every round sits where
    /// the first did, so later rounds are that much further from it).
    cg_shift: nalgebra::Vector3<f64>,
    /// Rotor speeds a motor test commands while disarmed, rad/s.
    motor_test: Option<Vector4<f64>>,
    wind: Wind,
    sensors: Sensors,
    estimator: Estimator,
    injected: InjectedFaults,
    /// A SIM_SHOVE in progress: its acceleration (body FRD, m/s²) and when it ends.
    shove: Option<(nalgebra::Vector3<f64>, SimTime)>,
    /// The specific force of the last step, body FRD (what a perfect accelerometer read).
    specific_force: nalgebra::Vector3<f64>,
}

impl World {
    /// A disarmed vehicle in `initial` state (usually at rest on the ground).
    pub fn new(config: VehicleConfig, initial: BodyState) -> Self {
        let setpoint = Setpoint::Position {
            position: initial.position,
            velocity: nalgebra::Vector3::zeros(),
            yaw: YawTarget::Heading(initial.attitude.euler_angles().2),
        };
        let truth = Estimate {
            position: initial.position,
            velocity: initial.velocity,
            attitude: initial.attitude,
            rate: initial.rate,
        };
        Self {
            plant: Plant::new(config.airframe, config.environment, initial),
            wind: Wind::new(config.wind),
            sensors: Sensors::new(config.sensors),
            estimator: Estimator::new(config.estimator, &truth),
            injected: InjectedFaults::default(),
            shove: None,
            specific_force: initial.attitude.inverse()
                * nalgebra::Vector3::new(0.0, 0.0, -config.environment.gravity),
            controller: FlightController::new(config.control),
            land_detector: LandDetector::landed(),
            time: SimTime::ZERO,
            armed: false,
            setpoint,
            output: None,
            pulse: None,
            cg_shift: nalgebra::Vector3::zeros(),
            motor_test: None,
            config,
        }
    }

    pub fn config(&self) -> &VehicleConfig {
        &self.config
    }
    pub fn time(&self) -> SimTime {
        self.time
    }
    pub fn plant(&self) -> &Plant {
        &self.plant
    }
    pub fn plant_mut(&mut self) -> &mut Plant {
        &mut self.plant
    }
    pub fn controller(&self) -> &FlightController {
        &self.controller
    }
    pub fn is_armed(&self) -> bool {
        self.armed
    }
    pub fn is_landed(&self) -> bool {
        self.land_detector.is_landed()
    }
    pub fn setpoint(&self) -> &Setpoint {
        &self.setpoint
    }
    /// The controller's most recent output (None while disarmed).
    pub fn control_output(&self) -> Option<&ControlOutput> {
        self.output.as_ref()
    }

    pub fn arm(&mut self) {
        if !self.armed {
            self.controller.reset();
            self.armed = true;
            self.motor_test = None;
        }
    }

    /// Spins `rotor` (paper order) at `fraction` of the largest rotor speed while disarmed (a
    /// motor test), or stops it (None). Arming ends it.
    pub fn set_motor_test(&mut self, test: Option<(usize, f64)>) {
        self.motor_test = test.filter(|(r, _)| *r < 4).map(|(rotor, fraction)| {
            let mut w = Vector4::zeros();
            w[rotor] = fraction.clamp(0.0, 1.0) * self.config.airframe.omega_max;
            w
        });
    }

    /// Whether a motor test is spinning a rotor.
    pub fn motor_test_running(&self) -> bool {
        self.motor_test.is_some()
    }

    pub fn disarm(&mut self) {
        self.armed = false;
        self.output = None;
    }

    /// Applies a changed configuration (parameters set live), keeping the flight state.
    pub fn apply_config(&mut self, config: VehicleConfig) {
        self.plant.set_model(config.airframe, config.environment);
        self.controller.set_config(config.control);
        self.wind.set_config(config.wind);
        self.sensors.set_config(config.sensors);
        self.estimator.set_config(config.estimator);
        self.config = config;
    }

    /// Starts a SIM_SHOVE: `accel` (body FRD, m/s²) for `seconds` from now.
    pub fn shove(&mut self, accel: nalgebra::Vector3<f64>, seconds: f64) {
        let us = (seconds.max(0.0) * 1e6) as u64;
        self.shove = (us > 0).then(|| (accel, self.time.after_micros(us)));
    }

    /// Whether a shove is acting.
    pub fn shoving(&self) -> bool {
        self.shove.is_some()
    }

    /// Faults injected with MAV_CMD_INJECT_FAILURE.
    pub fn injected_faults(&self) -> &InjectedFaults {
        &self.injected
    }

    pub fn set_injected_faults(&mut self, faults: InjectedFaults) {
        self.injected = faults;
    }

    pub fn wind(&self) -> &Wind {
        &self.wind
    }

    pub fn sensors(&self) -> &Sensors {
        &self.sensors
    }

    pub fn estimator_status(&self) -> &EstimatorStatus {
        self.estimator.status()
    }

    /// The true state (SIMSTATE, the flight log), as the controller would see it with a
    /// perfect estimator.
    pub fn truth(&self) -> Estimate {
        let s = self.plant.state();
        Estimate {
            position: s.position,
            velocity: s.velocity,
            attitude: s.attitude,
            rate: s.rate,
        }
    }

    /// What an accelerometer without noise or bias reads, body FRD, m/s².
    pub fn specific_force(&self) -> nalgebra::Vector3<f64> {
        self.specific_force
    }

    /// Limits the horizontal speed below the configured one (DO_CHANGE_SPEED), m/s.
    pub fn set_speed_xy(&mut self, speed: f64) {
        let mut c = *self.controller.config();
        c.limits.speed_xy = speed;
        self.controller.set_config(c);
    }

    pub fn set_setpoint(&mut self, setpoint: Setpoint) {
        self.setpoint = setpoint;
    }

    /// The controller's view of the vehicle: the estimator's.
    pub fn estimate(&self) -> Estimate {
        self.estimator.estimate()
    }

    /// Thrust factors per rotor (paper order) from SIM_ENGINE_FAIL/MUL and injected motor
    /// failures: a rotor's speed is scaled by the square root, so its thrust by the factor.
    fn motor_factors(&self) -> Option<Vector4<f64>> {
        let f = &self.config.faults;
        if f.engine_fail == 0 && self.injected.motors_off == 0 {
            return None;
        }
        Some(Vector4::from_fn(|r, _| {
            let bit = 1u8 << (arducopter_output_of_rotor(r) - 1);
            if self.injected.motors_off & bit != 0 {
                0.0
            } else if f.engine_fail & bit != 0 {
                f.engine_mul.clamp(0.0, 1.0).sqrt()
            } else {
                1.0
            }
        }))
    }

    /// One physics step: controller (if armed) at the start of the step, then RK4 over it.
    pub fn step(&mut self) {
        let dt_us = self.config.sim.step_us;
        let dt = dt_us as f64 * 1e-6;
        let estimate = self.estimate();
        let command = if self.armed {
            let out = self
                .controller
                .update(&estimate, &self.setpoint, self.is_landed(), dt);
            let weight = self.controller.config().airframe.mass * self.config.environment.gravity;
            self.land_detector
                .update(self.time, &estimate, out.thrust_demand, weight);
            self.output = Some(out);
            out.rotor_speed
        } else {
            self.motor_test.unwrap_or_else(Vector4::zeros)
        };
        let velocity_before = self.plant.state().velocity;
        self.advance(&command, dt_us);
        self.sense(velocity_before, dt);
    }

    /// The physics of one step of `dt_us` with the rotors commanded to `command` (rad/s,
    /// paper order) whoever commands them: motor faults, wind, a shove and the launch pulse
    /// act; the plant integrates; the clock advances.
    fn advance(&mut self, command: &Vector4<f64>, dt_us: u64) {
        let command = match self.motor_factors() {
            Some(k) => command.component_mul(&k),
            None => *command,
        };
        let height = (-self.plant.state().position.z).max(0.0);
        self.wind.advance(self.time, height);
        self.plant.set_wind(self.wind.velocity_ned());
        let shove = match self.shove {
            Some((accel, end)) if end > self.time => ExternalWrench {
                force_frd: accel * self.plant.airframe().mass,
                torque_frd: nalgebra::Vector3::zeros(),
            },
            _ => {
                self.shove = None;
                ExternalWrench::default()
            }
        };
        // The step is split where the launch pulse ends, so that its effect does not depend
        // on the step length (the pulse is a discontinuity).
        let mut remaining = dt_us;
        while remaining > 0 {
            let (pulse, chunk) = match self.pulse {
                Some((w, end)) if end > self.time => {
                    (w, remaining.min(end.micros_since(self.time)))
                }
                _ => (ExternalWrench::default(), remaining),
            };
            let wrench = ExternalWrench {
                force_frd: pulse.force_frd + shove.force_frd,
                torque_frd: pulse.torque_frd + shove.torque_frd,
            };
            self.plant.step(chunk as f64 * 1e-6, &command, &wrench);
            self.time = self.time.after_micros(chunk);
            remaining -= chunk;
            if self.pulse.is_some_and(|(_, end)| end <= self.time) {
                self.pulse = None;
            }
        }
    }

    /// The sensors sample the step's outcome; the estimator fuses what they read.
    fn sense(&mut self, velocity_before: nalgebra::Vector3<f64>, dt: f64) {
        self.measure_specific_force(velocity_before, dt);
        let s = *self.plant.state();
        let truth = Truth {
            position: s.position,
            velocity: s.velocity,
            attitude: s.attitude,
            rate: s.rate,
            specific_force: self.specific_force,
        };
        let motors = s.rotor_speed.max() / self.config.airframe.omega_max;
        let readings = self
            .sensors
            .sample(self.time, &truth, motors, &self.injected);
        let truth_estimate = self.truth();
        self.estimator
            .update(self.time, dt, &readings, &truth_estimate);
    }

    /// The mean acceleration since the velocity was `velocity_before`, `dt` seconds ago, less
    /// gravity, in the body: what an IMU integrating over that time reads.
    fn measure_specific_force(&mut self, velocity_before: nalgebra::Vector3<f64>, dt: f64) {
        let s = self.plant.state();
        let gravity = nalgebra::Vector3::new(0.0, 0.0, self.config.environment.gravity);
        let accel = (s.velocity - velocity_before) / dt;
        self.specific_force = s.attitude.inverse() * (accel - gravity);
    }

    /// Fires `rocket`: the separation takes effect now (mass, centre of gravity, inertia,
    /// rotor arms; the controller is told, as a real autopilot would be), and the friction
    /// pulse acts for its duration from now.
    pub fn launch(
        &mut self,
        rocket: &Rocket,
        pulse: &LaunchPulse,
    ) -> Result<Separation, SeparationError> {
        let sep = separate(self.plant.airframe(), self.plant.state(), rocket)?;
        self.separate_now(&sep, pulse);
        Ok(sep)
    }

    /// `sep` takes effect now, and `pulse` from now.
    fn separate_now(&mut self, sep: &Separation, pulse: &LaunchPulse) {
        self.plant
            .set_model(sep.airframe, *self.plant.environment());
        self.plant.set_state(sep.state);
        self.controller.set_airframe(sep.airframe);
        self.config.airframe = sep.airframe;
        self.config.control.airframe = sep.airframe;
        self.pulse = (pulse.duration_us > 0)
            .then(|| (pulse.wrench(), self.time.after_micros(pulse.duration_us)));
        self.cg_shift += sep.cg_shift_frd;
    }

    /// The magazine was loaded again: new rounds sit where the first one did.
    pub fn reload(&mut self) {
        self.cg_shift = nalgebra::Vector3::zeros();
    }

    /// The next round (`VehicleConfig::rocket`) where it sits now: every round sits where the
    /// first did, so later rounds are measured from the centre of gravity as it has moved.
    pub fn next_rocket(&self) -> Rocket {
        let rc = self.config.rocket.rocket;
        Rocket {
            position_frd: rc.position_frd - self.cg_shift,
            ..rc
        }
    }

    /// What firing now would do, without firing: the separation, and the rocket as it leaves
    /// the muzzle at the muzzle speed along x_b, in the wind of the moment. The one place a
    /// `Shot` is made from the vehicle: `fire` flies this, a HUD predicts with it.
    pub fn muzzle_shot(&self) -> Result<(Separation, Shot), SeparationError> {
        let rc = self.config.rocket;
        let state = self.plant.state();
        let sep = separate(self.plant.airframe(), state, &self.next_rocket())?;
        let shot = Shot {
            position: sep.rocket_position_ned,
            velocity: sep.rocket_velocity_ned
                + state.attitude * nalgebra::Vector3::new(rc.muzzle_speed, 0.0, 0.0),
            drag_per_mass: rc.drag_per_mass,
            wind: self.wind.velocity_ned(),
            gravity: self.config.environment.gravity,
        };
        Ok((sep, shot))
    }

    /// Fires the configured rocket: `muzzle_shot`'s separation takes effect now, with the
    /// friction pulse, and its shot is returned.
    pub fn fire(&mut self) -> Result<(Separation, Shot), SeparationError> {
        let (sep, shot) = self.muzzle_shot()?;
        let pulse = self.config.rocket.pulse;
        self.separate_now(&sep, &pulse);
        Ok((sep, shot))
    }

    /// Steps until `duration_us` of simulated time has passed.
    pub fn run_for(&mut self, duration_us: u64) {
        let end = self.time.after_micros(duration_us);
        while self.time < end {
            self.step();
        }
    }

    /// `duration_us` of physics with the rotors commanded from outside (an external autopilot
    /// flying the vehicle): no controller, land detector, sensors or estimator run, but motor
    /// faults, wind and turbulence, a shove and the launch pulse act exactly as in `step`.
    /// The time is cut into physics steps of at most `sim.step_us`; `specific_force` is then
    /// the mean over the whole duration (what an IMU sampled once per frame reads).
    pub fn step_with_rotors(&mut self, command: &Vector4<f64>, duration_us: u64) {
        if duration_us == 0 {
            return;
        }
        let velocity_before = self.plant.state().velocity;
        let step_us = self.config.sim.step_us.max(1);
        let mut remaining = duration_us;
        while remaining > 0 {
            let chunk = remaining.min(step_us);
            self.advance(command, chunk);
            remaining -= chunk;
        }
        self.measure_specific_force(velocity_before, duration_us as f64 * 1e-6);
    }
}
