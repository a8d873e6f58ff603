//! What the aiming camera is shown of the simulation: a `camera::Snapshot`, plain data taken
//! from the vehicle at its current time and owning everything it holds (`Send + Clone`), so a
//! video thread can render it while the simulation flies on.
//!
//! The picture is the truth (where the airframe really is, as a camera sees it); the HUD's
//! numbers are the autopilot's (its estimate, its mode, its launcher), as an overlay from
//! telemetry would be. The interlock is the launcher's own check and the predicted impact the
//! scorer's own flight of the shot `World::fire` would make now: nothing is decided twice.

use nalgebra::Vector3;

use super::sim_vehicle::{FiredRound, SimVehicle};
use super::world::World;
use crate::camera::{HudData, ImpactMark, Launch, Snapshot};
use crate::dynamics::{Facade, Outcome, fly};
use crate::time::SimTime;
use crate::vehicle::Interlock;

/// The vehicle as its camera sees it now.
pub fn snapshot(vehicle: &SimVehicle) -> Snapshot {
    let autopilot = vehicle.autopilot();
    let launcher = autopilot.launcher();
    let hud = hud_data(
        vehicle.world(),
        vehicle.facade(),
        autopilot.mode().name().into(),
        autopilot.home().z,
        LauncherView {
            armed: launcher.is_armed(),
            rounds_left: launcher.loaded(),
            interlock: vehicle.fire_interlock(),
        },
    );
    of_world(
        vehicle.world(),
        vehicle.launches().map(|(time, round)| (*time, round)),
        hud,
    )
}

/// The launcher as the HUD shows it.
pub(crate) struct LauncherView {
    pub armed: bool,
    pub rounds_left: u32,
    /// The interlock that would refuse a fire now.
    pub interlock: Option<Interlock>,
}

/// The HUD's numbers: `mode`, the altitude above `home_z` (NED down, m), the heading from the
/// estimate, the launcher, and, while a round is left, where it would strike `facade`.
pub(crate) fn hud_data(
    world: &World,
    facade: Option<&Facade>,
    mode: String,
    home_z: f64,
    launcher: LauncherView,
) -> HudData {
    let estimate = world.estimate();
    HudData {
        mode,
        altitude_m: home_z - estimate.position.z,
        heading_deg: estimate.heading().to_degrees().rem_euclid(360.0),
        launcher_armed: launcher.armed,
        rounds_left: launcher.rounds_left,
        interlock: launcher.interlock.map(|i| i.hud_text()),
        predicted_impact: facade
            .filter(|_| launcher.rounds_left > 0)
            .and_then(|f| predicted_impact(world, f)),
    }
}

/// The world's true pose and time, the rounds that left (launch time, round), and `hud`.
pub(crate) fn of_world<'a>(
    world: &World,
    rounds: impl IntoIterator<Item = (SimTime, &'a FiredRound)>,
    hud: HudData,
) -> Snapshot {
    let state = world.plant().state();
    let config = world.config();
    let mut s = Snapshot::new(
        world.time(),
        config.wind.seed,
        state.position,
        state.attitude,
    );
    s.tube_frd = world.next_rocket().position_frd;
    for (time, round) in rounds {
        s.launches.push(Launch {
            time,
            shot: round.shot,
            length_m: config.rocket.rocket.length,
        });
        if let Some(mark) = impact_mark(time, round) {
            s.impacts.push(mark);
        }
    }
    s.hud = hud;
    s
}

/// Where and when the round launched at `launched` struck (or went through the window);
/// None if it was not scored or flew on past the time limit.
pub(crate) fn impact_mark(launched: SimTime, round: &FiredRound) -> Option<ImpactMark> {
    let impact = round.impact.filter(|i| i.outcome != Outcome::Missed)?;
    Some(ImpactMark {
        time: launched.after_micros((impact.time * 1e6).round() as u64),
        point: impact.point,
        outcome: impact.outcome,
    })
}

/// Where a rocket fired now would end against `facade`: the shot `World::fire` would make
/// (tilt, the vehicle's motion and the wind included), flown by the scorer's `fly`. None when
/// nothing could be fired or the rocket would fly on past the time limit.
pub fn predicted_impact(world: &World, facade: &Facade) -> Option<Vector3<f64>> {
    let (_, shot) = world.muzzle_shot().ok()?;
    let impact = fly(&shot, facade);
    (impact.outcome != Outcome::Missed).then_some(impact.point)
}

// The video thread's contract, checked by the compiler: a snapshot is taken on the
// simulation's thread and moved to another.
const _: fn() = || {
    fn sendable<T: Send + Clone + 'static>() {}
    sendable::<Snapshot>();
};
