//! One simulated vehicle: plant, controller and land detector advanced together on the
//! simulated clock. Perfect state estimation (the estimate is the plant's state).

use nalgebra::Vector4;

use super::clock::SimTime;
use crate::control::{ControlOutput, Estimate, FlightController, Setpoint, YawTarget};
use crate::dynamics::{
    BodyState, ExternalWrench, LaunchPulse, Plant, Rocket, Separation, SeparationError, Shot,
    separate,
};
use crate::params::VehicleConfig;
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
}

impl World {
    /// A disarmed vehicle in `initial` state (usually at rest on the ground).
    pub fn new(config: VehicleConfig, initial: BodyState) -> Self {
        let setpoint = Setpoint::Position {
            position: initial.position,
            velocity: nalgebra::Vector3::zeros(),
            yaw: YawTarget::Heading(initial.attitude.euler_angles().2),
        };
        Self {
            plant: Plant::new(config.airframe, config.environment, initial),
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
        self.config = config;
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

    /// The controller's view of the vehicle.
    pub fn estimate(&self) -> Estimate {
        let s = self.plant.state();
        Estimate {
            position: s.position,
            velocity: s.velocity,
            attitude: s.attitude,
            rate: s.rate,
        }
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
        // The step is split where the launch pulse ends, so that its effect does not depend
        // on the step length (the pulse is a discontinuity).
        let mut remaining = dt_us;
        while remaining > 0 {
            let (wrench, chunk) = match self.pulse {
                Some((w, end)) if end > self.time => {
                    (w, remaining.min(end.micros_since(self.time)))
                }
                _ => (ExternalWrench::default(), remaining),
            };
            self.plant.step(chunk as f64 * 1e-6, &command, &wrench);
            self.time = self.time.after_micros(chunk);
            remaining -= chunk;
            if self.pulse.is_some_and(|(_, end)| end <= self.time) {
                self.pulse = None;
            }
        }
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
        self.plant
            .set_model(sep.airframe, *self.plant.environment());
        self.plant.set_state(sep.state);
        self.controller.set_airframe(sep.airframe);
        self.config.airframe = sep.airframe;
        self.config.control.airframe = sep.airframe;
        self.pulse = (pulse.duration_us > 0)
            .then(|| (pulse.wrench(), self.time.after_micros(pulse.duration_us)));
        self.cg_shift += sep.cg_shift_frd;
        Ok(sep)
    }

    /// The magazine was loaded again: new rounds sit where the first one did.
    pub fn reload(&mut self) {
        self.cg_shift = nalgebra::Vector3::zeros();
    }

    /// Fires the configured rocket (`VehicleConfig::rocket`): the launch, and the rocket as it
    /// leaves the muzzle at the muzzle speed along x_b. Every round sits where the first did,
    /// so later rounds are measured from the centre of gravity as it has moved.
    pub fn fire(&mut self) -> Result<(Separation, Shot), SeparationError> {
        let rc = self.config.rocket;
        let rocket = Rocket {
            position_frd: rc.rocket.position_frd - self.cg_shift,
            ..rc.rocket
        };
        let sep = self.launch(&rocket, &rc.pulse)?;
        let attitude = self.plant.state().attitude;
        let shot = Shot {
            position: sep.rocket_position_ned,
            velocity: sep.rocket_velocity_ned
                + attitude * nalgebra::Vector3::new(rc.muzzle_speed, 0.0, 0.0),
            drag_per_mass: rc.drag_per_mass,
            gravity: self.config.environment.gravity,
        };
        Ok((sep, shot))
    }

    /// Steps until `duration_us` of simulated time has passed.
    pub fn run_for(&mut self, duration_us: u64) {
        let end = self.time.after_micros(duration_us);
        while self.time < end {
            self.step();
        }
    }
}
