//! The simulated vehicle: airframe, environment and state, advanced one step at a time.

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

use super::airframe::Airframe;
use super::environment::Environment;
use super::integrator::rk4_step;
use super::rigid_body::{Inputs, Reciprocals, Stage, derivative, resolve_ground_contact};
use super::state::{BodyState, ExternalWrench};

#[derive(Clone, Debug)]
pub struct Plant {
    airframe: Airframe,
    inertia_inverse: Matrix3<f64>,
    effectiveness: Matrix4<f64>,
    spin_up: Vector4<f64>,
    environment: Environment,
    state: BodyState,
    last_touchdown_speed: Option<f64>,
    /// Came down on its side or back: it lies there, rotors turning or not, until reset.
    crashed: bool,
}

/// Accelerations of the body at one instant, for checks against the paper's equations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accelerations {
    /// Centre of gravity, NED, m/s².
    pub linear_ned: Vector3<f64>,
    /// Body FRD, rad/s².
    pub angular_frd: Vector3<f64>,
}

impl Plant {
    /// # Panics
    /// If the inertia is singular; parameter loading refuses such an airframe first.
    pub fn new(airframe: Airframe, environment: Environment, state: BodyState) -> Self {
        let inertia_inverse = airframe
            .inertia
            .try_inverse()
            .expect("inertia is validated positive definite");
        let effectiveness = airframe.effectiveness();
        let spin_up = Vector4::from_fn(|i, _| airframe.motors[i].spin.up_sign());
        Self {
            airframe,
            inertia_inverse,
            effectiveness,
            spin_up,
            environment,
            state,
            last_touchdown_speed: None,
            crashed: false,
        }
    }

    pub fn state(&self) -> &BodyState {
        &self.state
    }

    pub fn airframe(&self) -> &Airframe {
        &self.airframe
    }

    pub fn environment(&self) -> &Environment {
        &self.environment
    }

    /// Replaces the airframe and environment (a parameter change), keeping the state.
    pub fn set_model(&mut self, airframe: Airframe, environment: Environment) {
        let state = self.state;
        let (touchdown, crashed) = (self.last_touchdown_speed, self.crashed);
        *self = Self::new(airframe, environment, state);
        self.last_touchdown_speed = touchdown;
        self.crashed = crashed;
    }

    pub fn set_wind(&mut self, wind_ned: Vector3<f64>) {
        self.environment.wind_ned = wind_ned;
    }

    /// Replaces the state (a reset, or a test's initial condition); a crash is forgotten.
    pub fn set_state(&mut self, state: BodyState) {
        self.state = state;
        self.crashed = false;
    }

    /// Whether the vehicle crashed (came down tilted beyond 60°) and lies where it fell.
    pub fn crashed(&self) -> bool {
        self.crashed
    }

    /// Speed at the most recent touchdown, m/s.
    pub fn last_touchdown_speed(&self) -> Option<f64> {
        self.last_touchdown_speed
    }

    /// Advances by `h` seconds with the rotors commanded to `rotor_command` (rad/s).
    pub fn step(&mut self, h: f64, rotor_command: &Vector4<f64>, external: &ExternalWrench) {
        if self.crashed {
            // Wrecked on the ground: only the motors still spin up or down.
            let k = 1.0 - (-h / self.airframe.motor_time_constant.max(1e-6)).exp();
            let w = &mut self.state.rotor_speed;
            *w += (rotor_command - *w) * k;
            return;
        }
        let inputs = self.inputs(rotor_command, external);
        let mut next = rk4_step(&self.state, &inputs, h);
        if !state_is_finite(&next) {
            // Parameters set live can make the model blow up (a vanishing inertia, say): the
            // vehicle is lost, as a wreck, and nothing that is not a number leaves the physics.
            self.crashed = true;
            self.state.velocity = Vector3::zeros();
            self.state.rate = Vector3::zeros();
            return;
        }
        if let Some(touchdown) = resolve_ground_contact(&mut next) {
            self.last_touchdown_speed = Some(touchdown.speed);
            self.crashed = touchdown.crashed;
        }
        self.state = next;
    }

    /// The model's accelerations in the current state for the given command and wrench.
    pub fn accelerations(
        &self,
        rotor_command: &Vector4<f64>,
        external: &ExternalWrench,
    ) -> Accelerations {
        let d = derivative(
            &Stage::from_state(&self.state),
            &self.inputs(rotor_command, external),
        );
        Accelerations {
            linear_ned: d.velocity,
            angular_frd: d.rate,
        }
    }

    fn inputs<'a>(
        &'a self,
        rotor_command: &'a Vector4<f64>,
        external: &'a ExternalWrench,
    ) -> Inputs<'a> {
        Inputs {
            airframe: &self.airframe,
            inertia_inverse: &self.inertia_inverse,
            effectiveness: &self.effectiveness,
            spin_up: &self.spin_up,
            reciprocals: Reciprocals::of(&self.airframe),
            environment: &self.environment,
            rotor_command,
            external,
        }
    }
}

fn state_is_finite(s: &BodyState) -> bool {
    s.position.iter().all(|x| x.is_finite())
        && s.velocity.iter().all(|x| x.is_finite())
        && s.rate.iter().all(|x| x.is_finite())
        && s.rotor_speed.iter().all(|x| x.is_finite())
        && s.attitude.coords.iter().all(|x| x.is_finite())
}
