//! The simulated vehicle: airframe, environment and state, advanced one step at a time.

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

use super::airframe::Airframe;
use super::environment::{Environment, GROUND_DOWN_M};
use super::ground::{TipOver, Touchdown, Wreck, WreckCause, level, touch_down};
use super::integrator::rk4_step;
use super::rigid_body::{Inputs, Reciprocals, Stage, derivative};
use super::state::{BodyState, ExternalWrench};

#[derive(Clone, Debug)]
pub struct Plant {
    airframe: Airframe,
    inertia_inverse: Matrix3<f64>,
    effectiveness: Matrix4<f64>,
    spin_up: Vector4<f64>,
    environment: Environment,
    state: BodyState,
    /// Touchdowns since the plant was made or reset, and the latest one.
    touchdowns: u64,
    last_touchdown: Option<Touchdown>,
    /// Wrecked: propellers broken, lying where it fell, until reset.
    wreck: Option<Wreck>,
    /// A wreck still falling over onto its side.
    tipping: Option<TipOver>,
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
            touchdowns: 0,
            last_touchdown: None,
            wreck: None,
            tipping: None,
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

    /// Replaces the airframe and environment (a parameter change), keeping the state (and a
    /// wreck: new parameters mend no propeller).
    pub fn set_model(&mut self, airframe: Airframe, environment: Environment) {
        let kept = self.clone();
        *self = Self::new(airframe, environment, kept.state);
        self.touchdowns = kept.touchdowns;
        self.last_touchdown = kept.last_touchdown;
        self.wreck = kept.wreck;
        self.tipping = kept.tipping;
    }

    pub fn set_wind(&mut self, wind_ned: Vector3<f64>) {
        self.environment.wind_ned = wind_ned;
    }

    /// Replaces the state (a reset, or a test's initial condition); a wreck is forgotten.
    pub fn set_state(&mut self, state: BodyState) {
        self.state = state;
        self.wreck = None;
        self.tipping = None;
    }

    /// Whether the vehicle is a wreck (see `wreck`).
    pub fn crashed(&self) -> bool {
        self.wreck.is_some()
    }

    /// The wreck, if a touchdown wrecked the vehicle (harder than its landing gear takes, or
    /// tilted past its tip-over angle) or the model diverged: no rotor thrust until reset.
    pub fn wreck(&self) -> Option<&Wreck> {
        self.wreck.as_ref()
    }

    /// Speed at the most recent touchdown, m/s.
    pub fn last_touchdown_speed(&self) -> Option<f64> {
        self.last_touchdown.map(|t| t.speed)
    }

    /// The most recent touchdown.
    pub fn last_touchdown(&self) -> Option<&Touchdown> {
        self.last_touchdown.as_ref()
    }

    /// How many touchdowns (arrivals from the air) there have been.
    pub fn touchdowns(&self) -> u64 {
        self.touchdowns
    }

    /// Advances by `h` seconds with the rotors commanded to `rotor_command` (rad/s).
    pub fn step(&mut self, h: f64, rotor_command: &Vector4<f64>, external: &ExternalWrench) {
        if let Some(tip) = self.tipping.as_mut() {
            // Falling over: the ground turns the body; the motors spin up or down meanwhile.
            let k = 1.0 - (-h / self.airframe.motor_time_constant.max(1e-6)).exp();
            let w = &mut self.state.rotor_speed;
            *w += (rotor_command.map(|c| c.clamp(0.0, self.airframe.omega_max)) - *w) * k;
            if tip.advance(&mut self.state, h) {
                self.tipping = None;
            }
            return;
        }
        let inputs = self.inputs(rotor_command, external);
        let mut next = rk4_step(&self.state, &inputs, h);
        if !state_is_finite(&next) {
            // Parameters set live can make the model blow up (a vanishing inertia, say): the
            // vehicle is lost, as a wreck, and nothing that is not a number leaves the physics.
            self.wreck.get_or_insert(Wreck {
                cause: WreckCause::Diverged,
                touchdown: None,
            });
            self.state.velocity = Vector3::zeros();
            self.state.rate = Vector3::zeros();
            return;
        }
        // Resting on the ground, every step presses the body into it again: only an arrival
        // from the air is a touchdown (ArduPilot SITL's "was not on the ground").
        let arriving = self.state.position.z < GROUND_DOWN_M;
        if let Some(touchdown) = touch_down(&mut next) {
            if arriving {
                self.touchdowns += 1;
                self.last_touchdown = Some(touchdown);
                if self.wreck.is_none() {
                    self.wreck = self.airframe.gear.wreck(&touchdown);
                    self.tipping = self.wreck.and_then(|_| TipOver::from(&next.attitude));
                }
            }
            if self.wreck.is_none() {
                level(&mut next);
            }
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
            props_broken: self.wreck.is_some(),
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
