//! The world without our autopilot: an external flight controller (ArduCopter through its JSON
//! physics interface) commands the rotors, and this carries out the rest exactly as for the
//! built-in vehicle. The plant, wind and turbulence, SIM_ENGINE_FAIL and the launch pulse are
//! `World`'s own (`World::step_with_rotors`); a launch is `World::fire` and its score
//! `dynamics::fly` against the site's facade, as `SimVehicle::fire_rocket` does them.
//!
//! What is not here is what belongs to the external autopilot: arming, modes, failsafes, the
//! launcher's firing interlocks (speed, tilt, range). The launcher here is the airframe's:
//! a magazine, which fires whenever it is told to while a round is left.

use nalgebra::{Vector3, Vector4};

use super::sim_vehicle::{FireAttempt, FiredRound};
use super::world::World;
use crate::dynamics::{BodyState, Facade, fly};
use crate::params::VehicleConfig;
use crate::time::SimTime;

#[derive(Clone, Debug)]
pub struct ExternalWorld {
    config: VehicleConfig,
    /// Where the vehicle starts, and starts again after a reset.
    initial: BodyState,
    /// The building the launcher aims at (None: shots are not scored, the rangefinder sees
    /// nothing).
    facade: Option<Facade>,
    world: World,
    /// Rounds in the magazine.
    loaded: u32,
    /// Rounds launched since this world was made (numbers the rounds; a reset keeps counting).
    launched: u32,
    /// Fire attempts since this world was made (`FireAttempt::seq`).
    attempts: u64,
}

impl ExternalWorld {
    /// The vehicle of `config` in `initial` state (usually at rest at home), the magazine full.
    pub fn new(config: VehicleConfig, initial: BodyState, facade: Option<Facade>) -> Self {
        Self {
            world: World::new(config, initial),
            loaded: config.launcher.rounds,
            launched: 0,
            attempts: 0,
            config,
            initial,
            facade,
        }
    }

    /// The vehicle back where it started, at time zero, with a full magazine (the external
    /// autopilot restarted). Round and attempt numbers go on counting.
    pub fn reset(&mut self) {
        self.world = World::new(self.config, self.initial);
        self.loaded = self.config.launcher.rounds;
    }

    /// `duration_us` of physics with the rotors commanded to `rotor_speed` (rad/s, paper
    /// order), cut into physics steps.
    pub fn step(&mut self, rotor_speed: &Vector4<f64>, duration_us: u64) {
        self.world.step_with_rotors(rotor_speed, duration_us);
    }

    pub fn time(&self) -> SimTime {
        self.world.time()
    }

    /// The true state (NED, FRD): what the external autopilot's sensors are simulated from.
    pub fn state(&self) -> &BodyState {
        self.world.plant().state()
    }

    /// Mean specific force over the last `step`, body FRD, m/s² (≈ [0, 0, −g] at rest).
    pub fn specific_force(&self) -> Vector3<f64> {
        self.world.specific_force()
    }

    pub fn config(&self) -> &VehicleConfig {
        &self.config
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn facade(&self) -> Option<&Facade> {
        self.facade.as_ref()
    }

    /// Rounds left in the magazine.
    pub fn loaded(&self) -> u32 {
        self.loaded
    }

    /// Launches the next round now, if there is one: the separation and the friction pulse act
    /// on the vehicle from this instant, and the rocket is flown to the facade and scored.
    pub fn fire(&mut self) -> FireAttempt {
        self.attempts += 1;
        let time = self.world.time();
        let result = self.launch();
        FireAttempt {
            seq: self.attempts,
            time,
            result,
        }
    }

    fn launch(&mut self) -> Result<FiredRound, String> {
        if self.loaded == 0 {
            return Err("Fire: magazine empty".into());
        }
        // The round leaves from the vehicle as it was the instant before the separation.
        let truth = self.world.truth();
        let (_, shot) = self.world.fire().map_err(|e| format!("Fire: {e}"))?;
        self.loaded -= 1;
        self.launched += 1;
        Ok(FiredRound {
            round: self.launched,
            position: truth.position,
            speed: truth.velocity.norm(),
            tilt: truth.tilt(),
            impact: self.facade.map(|facade| fly(&shot, &facade)),
            shot,
        })
    }

    /// Distance from the centre of gravity along the body's x axis (the launcher's boresight)
    /// to the facade's plane, m; None when there is no facade or the boresight does not meet
    /// it in front of the vehicle.
    pub fn boresight_range(&self) -> Option<f64> {
        let facade = self.facade.as_ref()?;
        let s = self.state();
        let direction = s.attitude * Vector3::x();
        // The normal points out of the building: a ray towards the wall runs against it.
        let closing = -direction.dot(&facade.normal);
        let ahead = (s.position - facade.point).dot(&facade.normal);
        (closing > 1e-9 && ahead >= 0.0).then(|| ahead / closing)
    }
}
