//! What a frame is drawn from, as plain data: the site (fixed for a run) and a snapshot of the
//! simulated state (one per frame). The caller fills them from the simulation; nothing here
//! reads the simulation itself.

use nalgebra::{UnitQuaternion, Vector3};

use crate::dynamics::{Facade, Outcome, Shot};
use crate::time::SimTime;

/// The site a scene is built from: the building's wall with the target window, exactly as the
/// scorer sees it (`dynamics::Facade`), and the launch point. NED, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    pub facade: Facade,
    pub launch_point: Vector3<f64>,
}

/// A rocket that left the tube: drawn in flight along `dynamics::in_flight`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Launch {
    /// When it left the muzzle.
    pub time: SimTime,
    /// The rocket at the muzzle, as the scorer flies it.
    pub shot: Shot,
    /// Its length, m (`rocket.length_m`).
    pub length_m: f64,
}

/// Where a rocket ended: a flash there for a moment, and a scorch mark that stays where it
/// struck the wall (or the ground).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactMark {
    pub time: SimTime,
    /// NED, m.
    pub point: Vector3<f64>,
    pub outcome: Outcome,
}

/// What the head-up display shows besides what the camera measures itself (the range).
#[derive(Clone, Debug, PartialEq)]
pub struct HudData {
    /// The flight mode's name, e.g. "GUIDED".
    pub mode: String,
    /// Altitude above home, m.
    pub altitude_m: f64,
    /// Heading, degrees clockwise from north.
    pub heading_deg: f64,
    pub launcher_armed: bool,
    pub rounds_left: u32,
    /// The interlock that would refuse a fire now, with its value ("TILT 12° > 10°"); None
    /// when a fire would be accepted.
    pub interlock: Option<String>,
    /// Where a rocket fired now would strike, NED (the scorer's model: tilt, speed and wind).
    pub predicted_impact: Option<Vector3<f64>>,
}

impl Default for HudData {
    fn default() -> Self {
        Self {
            mode: String::new(),
            altitude_m: 0.0,
            heading_deg: 0.0,
            launcher_armed: false,
            rounds_left: 0,
            interlock: None,
            predicted_impact: None,
        }
    }
}

/// The simulated state one frame shows.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Simulated time: animates the fire and smoke, ages the flashes, places the rockets.
    pub time: SimTime,
    /// `SIM_SEED`: the fire's and the textures' randomness.
    pub seed: u64,
    /// The vehicle's centre of gravity, NED, m, and attitude, body FRD → NED.
    pub position: Vector3<f64>,
    pub attitude: UnitQuaternion<f64>,
    /// A point of the launcher tube's axis (the rocket's seat) from the centre of gravity,
    /// body FRD, m. The tube points along body x.
    pub tube_frd: Vector3<f64>,
    pub launches: Vec<Launch>,
    pub impacts: Vec<ImpactMark>,
    pub hud: HudData,
}

impl Snapshot {
    /// The vehicle at `position` with `attitude` at `time`, nothing fired, an empty HUD.
    pub fn new(
        time: SimTime,
        seed: u64,
        position: Vector3<f64>,
        attitude: UnitQuaternion<f64>,
    ) -> Self {
        Self {
            time,
            seed,
            position,
            attitude,
            tube_frd: Vector3::zeros(),
            launches: Vec::new(),
            impacts: Vec::new(),
            hud: HudData::default(),
        }
    }

    /// Seconds from `earlier` to this frame (negative if it is later).
    pub(crate) fn seconds_since(&self, earlier: SimTime) -> f64 {
        self.time.as_secs_f64() - earlier.as_secs_f64()
    }
}
