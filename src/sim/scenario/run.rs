//! The step runner: each physics step, the scheduled parameter changes that are due, the
//! current step entered, its setpoint, whether it is done; then the log row, the step, and
//! the measurements.

use std::io::Write;
use std::iter::Peekable;

use nalgebra::{Vector2, Vector3};

use super::file::{Scenario, ScheduledEvent, Step};
use super::film::{Film, Filming};
use super::summary::{LaunchReport, StepReport, Summary};
use crate::camera::{HudData, Snapshot};
use crate::control::{Estimate, Setpoint, YawTarget, wrap_pi};
use crate::dynamics::{BodyState, Facade, fly};
use crate::frames::{
    ned_from_paper, ned_heading_from_paper_yaw, paper_euler_from_attitude, paper_from_ned,
    paper_yaw_from_ned_heading,
};
use crate::params::{LauncherConfig, ParamSet, VehicleConfig};
use crate::sim::FiredRound;
use crate::sim::camera_view::{LauncherView, hud_data, of_world};
use crate::sim::flight_log::{FlightLog, LOG_INTERVAL_US, LoggedTarget};
use crate::sim::world::World;
use crate::time::SimTime;
use crate::vehicle::{FireConditions, Interlock};

/// Distance from the hold point that counts as recovered after the launch, m.
const RECOVERED_M: f64 = 0.1;

/// Distance from the launch point that counts as having reached it, m.
const ARRIVAL_RADIUS_M: f64 = 0.3;
/// Yaw rate below which a turn counts as finished, rad/s.
const TURN_DONE_RATE: f64 = 0.01;
/// Speed below which a goto counts as settled at its point, m/s.
const GOTO_SETTLED_SPEED: f64 = 0.2;

/// Flies `scenario` with `config`, writing a row every 10 ms to `log` if given.
pub fn run<W: Write>(
    scenario: &Scenario,
    params: &ParamSet,
    log: Option<&mut FlightLog<W>>,
) -> std::io::Result<Summary> {
    run_filmed(scenario, params, log, None)
}

/// `run`, with the aiming camera's frames handed to `camera` as they come due.
pub fn run_filmed<W: Write>(
    scenario: &Scenario,
    params: &ParamSet,
    mut log: Option<&mut FlightLog<W>>,
    camera: Option<&mut dyn Filming>,
) -> std::io::Result<Summary> {
    let mut film = camera.map(Film::new);
    let mut f = Flight::new(scenario, params)?;
    let end = SimTime::from_micros((scenario.max_duration_s * 1e6) as u64);
    loop {
        let now = f.world.time();
        f.apply_due_events(now)?;
        let Some(step) = scenario.steps.get(f.index) else {
            f.summary.completed = true;
            break;
        };
        if !f.step_entered {
            f.enter(step, now);
        }
        let estimate = f.world.estimate();
        let setpoint = f.setpoint(step, &estimate);
        f.world.set_setpoint(setpoint);
        if f.is_done(step, now, &estimate)? {
            f.next_step(step, now);
            continue;
        }
        if now >= end || f.summary.crashed {
            break;
        }
        if now >= f.next_log {
            f.log_row(log.as_deref_mut())?;
        }
        if let Some(film) = film.as_mut() {
            film.shoot(now, &f.fired, || f.snapshot(step))?;
        }
        f.world.step();
        f.summary.crashed = f.world.plant().crashed();
        f.measure(step);
    }
    f.summary.duration_s = f.world.time().as_secs_f64();
    f.summary.not_fired = f.not_fired_reason(scenario);
    Ok(f.summary)
}

/// A run under way.
struct Flight<'a> {
    params: ParamSet,
    world: World,
    /// The scheduled parameter changes not yet made, by time.
    events: Peekable<std::vec::IntoIter<&'a ScheduledEvent>>,
    /// The launch point and the target (NED), and the unit vector from the start to the launch
    /// point (the approach the overshoot is measured along).
    launch: Option<Vector3<f64>>,
    aim: Option<Vector3<f64>>,
    approach: Option<Vector3<f64>>,
    facade: Option<Facade>,
    /// What the vehicle is told to hold (NED) and to face.
    target: Vector3<f64>,
    heading: f64,
    /// The current step, whether it has been entered, and since when.
    index: usize,
    step_entered: bool,
    step_start: SimTime,
    next_log: SimTime,
    /// Since when the vehicle has held the launch point (the hold error is measured then).
    at_launch_since: Option<SimTime>,
    /// When the rocket left and the point held then.
    launched: Option<(SimTime, Vector3<f64>)>,
    /// While the fire step waits: the moment closest to steady (the larger of speed and tilt
    /// as a share of its limit, the speed, the tilt, the limits then), to say why it never fired.
    closest_to_steady: Option<(f64, f64, f64, LauncherConfig)>,
    /// The rounds that left, with their launch times (for the camera).
    fired: Vec<(SimTime, FiredRound)>,
    /// Where the run started (its altitude is the HUD's zero).
    start: Vector3<f64>,
    /// The HUD as it was when the last round was fired, and when.
    launch_hud: Option<(SimTime, HudData)>,
    summary: Summary,
}

impl<'a> Flight<'a> {
    fn new(scenario: &'a Scenario, params: &ParamSet) -> std::io::Result<Self> {
        let params = params.clone();
        let config = VehicleConfig::from_params(&params)
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        let mut events: Vec<&ScheduledEvent> = scenario.events.iter().collect();
        events.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        let start = ned_from_paper(scenario.start.paper());
        let heading = ned_heading_from_paper_yaw(scenario.start.yaw_deg.to_radians());
        let launch = scenario.launch_point.map(|p| ned_from_paper(p.paper()));
        Ok(Flight {
            params,
            world: World::new(config, BodyState::at_rest(start, heading)),
            events: events.into_iter().peekable(),
            launch,
            aim: scenario.target.map(|p| ned_from_paper(p.paper())),
            approach: launch.and_then(|l| (l - start).try_normalize(1e-9)),
            facade: scenario.facade(),
            target: start,
            heading,
            index: 0,
            step_entered: false,
            step_start: SimTime::ZERO,
            next_log: SimTime::ZERO,
            at_launch_since: None,
            launched: None,
            closest_to_steady: None,
            fired: Vec::new(),
            start,
            launch_hud: None,
            summary: Summary {
                name: scenario.name.clone(),
                completed: false,
                duration_s: 0.0,
                launch_point_reached_s: None,
                overshoot_m: launch.map(|_| 0.0),
                hold_error_m: None,
                yaw_turn_s: Vec::new(),
                max_tilt_deg: 0.0,
                max_abs_roll_deg: 0.0,
                max_abs_pitch_deg: 0.0,
                touchdown_speed_mps: None,
                launch: None,
                steps: Vec::new(),
                crashed: false,
                not_fired: None,
            },
        })
    }

    /// Scheduled parameter changes, live, as a PARAM_SET would make them.
    fn apply_due_events(&mut self, now: SimTime) -> std::io::Result<()> {
        while let Some(e) = self.events.next_if(|e| now.as_secs_f64() >= e.at_s) {
            let origin = std::path::Path::new("<scenario event>");
            for (i, v) in e.changes().map_err(std::io::Error::other)? {
                self.params
                    .set(i, v, origin)
                    .map_err(std::io::Error::other)?;
            }
            let config = VehicleConfig::from_params(&self.params)
                .map_err(|err| std::io::Error::other(format!("event at {} s: {err}", e.at_s)))?;
            self.world.apply_config(config);
        }
        Ok(())
    }

    /// Enters `step`: its report starts, and the target or heading it sets.
    fn enter(&mut self, step: &Step, now: SimTime) {
        self.step_entered = true;
        self.step_start = now;
        self.summary.steps.push(StepReport {
            label: step.label(),
            start_s: now.as_secs_f64(),
            end_s: None,
        });
        match *step {
            Step::Arm => self.world.arm(),
            Step::Goto {
                x_m,
                y_m,
                z_m,
                yaw_deg,
                ..
            } => {
                self.target = ned_from_paper(Vector3::new(x_m, y_m, z_m));
                if let Some(y) = yaw_deg {
                    self.heading = ned_heading_from_paper_yaw(y.to_radians());
                }
                self.at_launch_since = None;
            }
            Step::FaceTarget { .. } => {
                let to = self.aim.unwrap_or(self.target) - self.target;
                self.heading = to.y.atan2(to.x);
            }
            Step::Yaw { yaw_deg, .. } => {
                self.heading = ned_heading_from_paper_yaw(yaw_deg.to_radians())
            }
            Step::Land => self.at_launch_since = None,
            Step::Hold { .. } | Step::Fire => {}
        }
    }

    /// The setpoint for this step: down where the vehicle is when landing, else the target.
    fn setpoint(&self, step: &Step, estimate: &Estimate) -> Setpoint {
        if matches!(step, Step::Land) {
            let height = -estimate.position.z;
            let config = self.world.config();
            let rate = if height > config.landing.alt_low {
                config.control.limits.speed_down
            } else {
                config.landing.speed
            };
            Setpoint::HorizontalClimb {
                north_east: Vector2::new(self.target.x, self.target.y),
                climb_rate: -rate,
                yaw: YawTarget::Heading(self.heading),
            }
        } else {
            Setpoint::Position {
                position: self.target,
                velocity: Vector3::zeros(),
                yaw: YawTarget::Heading(self.heading),
            }
        }
    }

    /// Whether `step` has finished; a `fire` step fires once the vehicle is steady.
    fn is_done(&mut self, step: &Step, now: SimTime, estimate: &Estimate) -> std::io::Result<bool> {
        Ok(match *step {
            Step::Arm => true,
            Step::Goto { tolerance_m, .. } => {
                (estimate.position - self.target).norm() <= tolerance_m
                    && estimate.velocity.norm() < GOTO_SETTLED_SPEED
            }
            Step::Hold { seconds } => now.micros_since(self.step_start) as f64 >= seconds * 1e6,
            Step::FaceTarget { tolerance_deg } | Step::Yaw { tolerance_deg, .. } => {
                wrap_pi(self.heading - estimate.heading()).abs() <= tolerance_deg.to_radians()
                    && estimate.rate.z.abs() < TURN_DONE_RATE
            }
            Step::Fire => {
                // An operator fires once the vehicle is steady.
                let lim = self.world.config().launcher;
                let (speed, tilt) = (estimate.velocity.norm(), estimate.tilt());
                let steady = Interlock::unsteady(&lim, speed, tilt).is_none();
                let share = (speed / lim.max_speed).max(tilt / lim.max_tilt);
                if !steady && self.closest_to_steady.is_none_or(|(best, ..)| share < best) {
                    self.closest_to_steady = Some((share, speed, tilt, lim));
                }
                if steady && let Some(facade) = self.facade {
                    self.fire(now, &facade)?;
                }
                steady
            }
            Step::Land => {
                if self.world.is_landed() {
                    self.world.disarm();
                }
                !self.world.is_armed()
            }
        })
    }

    /// Why no rocket left, when none did: the run ended before the fire step, the fire step
    /// never saw the vehicle steady (the launcher's refusal at the closest moment), or there
    /// was nothing to fire at.
    fn not_fired_reason(&self, scenario: &Scenario) -> Option<String> {
        if self.summary.launch.is_some() {
            return None;
        }
        let Some(fire) = scenario.steps.iter().position(|s| matches!(s, Step::Fire)) else {
            return Some("the scenario has no fire step".into());
        };
        if self.index > fire {
            return Some("the fire step had no window to fire at (no target and window)".into());
        }
        let now = self.world.time().as_secs_f64();
        let stopped = if self.summary.crashed {
            format!("crashed at {now:.2} s")
        } else {
            format!("max_duration_s {} s ran out", scenario.max_duration_s)
        };
        if self.index < fire {
            let step = &scenario.steps[self.index];
            // A goto that never settled: how far off and how fast at the end.
            let off = match *step {
                Step::Goto { tolerance_m, .. } => {
                    let e = self.world.estimate();
                    format!(
                        ": {:.2} m from it (tolerance_m {tolerance_m}), moving {:.2} m/s \
                         (settled below {GOTO_SETTLED_SPEED})",
                        (e.position - self.target).norm(),
                        e.velocity.norm()
                    )
                }
                _ => String::new(),
            };
            return Some(format!(
                "{stopped} in step {} ({}), before the fire step{off}",
                self.index + 1,
                step.label()
            ));
        }
        let waited = now - self.step_start.as_secs_f64();
        let closest = self
            .closest_to_steady
            .and_then(|(_, speed, tilt, lim)| Interlock::unsteady(&lim, speed, tilt))
            .map(|why| why.reason())
            .map_or(String::new(), |why| format!(": at best {why}"));
        Some(format!(
            "no steady moment in {waited:.1} s at the fire step ({stopped}){closest}"
        ))
    }

    /// The rocket leaves: where it goes, and the vehicle at that moment.
    fn fire(&mut self, now: SimTime, facade: &Facade) -> std::io::Result<()> {
        let truth = self.world.truth();
        self.launch_hud = Some((now, self.hud(Step::Fire.label().to_uppercase())));
        let (_, shot) = self
            .world
            .fire()
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        let impact = fly(&shot, facade);
        self.fired.push((
            now,
            FiredRound {
                round: self.fired.len() as u32 + 1,
                position: truth.position,
                speed: truth.velocity.norm(),
                tilt: truth.tilt(),
                impact: Some(impact),
                shot,
            },
        ));
        self.summary.launch = Some(LaunchReport {
            time_s: now.as_secs_f64(),
            impact,
            hold_error_m: (truth.position - self.target).norm(),
            tilt_deg: truth.tilt().to_degrees(),
            altitude_excursion_m: 0.0,
            pitch_transient_deg: 0.0,
            recovered_s: 0.0,
        });
        self.launched = Some((now, self.target));
        Ok(())
    }

    /// What the camera sees now, during `step`. At a launch the HUD is the one of the moment
    /// the operator fired (armed, the round still counted, its predicted impact).
    fn snapshot(&self, step: &Step) -> Snapshot {
        let now = self.world.time();
        let hud = match &self.launch_hud {
            Some((at, hud)) if *at == now => hud.clone(),
            _ => self.hud(step.label().to_uppercase()),
        };
        of_world(&self.world, self.fired.iter().map(|(t, r)| (*t, r)), hud)
    }

    /// The HUD now, showing `mode`: the launcher armed with the vehicle while a round is left,
    /// and the launcher's own interlock on the estimate (a headless operator fires on
    /// steadiness alone).
    fn hud(&self, mode: String) -> HudData {
        let world = &self.world;
        let estimate = world.estimate();
        let config = world.config().launcher;
        let loaded = config.rounds.saturating_sub(self.fired.len() as u32);
        let armed = world.is_armed() && loaded > 0;
        let conditions = FireConditions {
            armed,
            loaded,
            speed: estimate.velocity.norm(),
            tilt: estimate.tilt(),
            range: self
                .facade
                .map(|f| (f.window_centre - estimate.position).norm()),
        };
        let launcher = LauncherView {
            armed,
            rounds_left: loaded,
            interlock: Interlock::first(&config, &conditions),
        };
        hud_data(world, self.facade.as_ref(), mode, self.start.z, launcher)
    }

    /// `step` is done: its end, the turn it took, and whether the launch point is now held.
    fn next_step(&mut self, step: &Step, now: SimTime) {
        if matches!(step, Step::FaceTarget { .. } | Step::Yaw { .. }) {
            self.summary
                .yaw_turn_s
                .push(now.micros_since(self.step_start) as f64 * 1e-6);
        }
        if let (Step::Goto { .. }, Some(l)) = (step, self.launch)
            && (self.target - l).norm() < 1e-9
        {
            self.at_launch_since = Some(now);
        }
        if let Some(r) = self.summary.steps.last_mut() {
            r.end_s = Some(now.as_secs_f64());
        }
        self.index += 1;
        self.step_entered = false;
    }

    /// A row of the log (when there is one), and roll and pitch at the log's rate (each is
    /// bounded by the tilt, measured every step).
    fn log_row<W: Write>(&mut self, log: Option<&mut FlightLog<W>>) -> std::io::Result<()> {
        if let Some(log) = log {
            let logged = LoggedTarget {
                position_paper: paper_from_ned(self.target),
                yaw_paper_deg: paper_yaw_from_ned_heading(self.heading).to_degrees(),
            };
            log.row(&self.world, &logged)?;
        }
        self.next_log = self.next_log.after_micros(LOG_INTERVAL_US);
        let e = paper_euler_from_attitude(&self.world.plant().state().attitude);
        let s = &mut self.summary;
        s.max_abs_roll_deg = s.max_abs_roll_deg.max(e.roll.to_degrees().abs());
        s.max_abs_pitch_deg = s.max_abs_pitch_deg.max(e.pitch.to_degrees().abs());
        Ok(())
    }

    /// Measurements after a physics step: touchdown, the launch transient, tilt, arrival,
    /// overshoot and hold error.
    fn measure(&mut self, step: &Step) {
        let world = &self.world;
        let summary = &mut self.summary;
        if matches!(step, Step::Land)
            && let Some(v) = world.plant().last_touchdown_speed()
        {
            let worst = summary.touchdown_speed_mps.get_or_insert(v);
            *worst = worst.max(v);
        }
        let s = world.plant().state();
        if let (Some((at, hold)), Some(report)) = (self.launched, summary.launch.as_mut())
            && !matches!(step, Step::Land)
        {
            let off = s.position - hold;
            report.altitude_excursion_m = report.altitude_excursion_m.max(off.z.abs());
            let pitch = paper_euler_from_attitude(&s.attitude)
                .pitch
                .to_degrees()
                .abs();
            report.pitch_transient_deg = report.pitch_transient_deg.max(pitch);
            if off.norm() > RECOVERED_M {
                report.recovered_s = world.time().micros_since(at) as f64 * 1e-6;
            }
        }
        summary.max_tilt_deg = summary
            .max_tilt_deg
            .max(world.estimate().tilt().to_degrees());
        if let Some(l) = self.launch {
            let off = s.position - l;
            if summary.launch_point_reached_s.is_none() && off.norm() <= ARRIVAL_RADIUS_M {
                summary.launch_point_reached_s = Some(world.time().as_secs_f64());
            }
            // Overshoot of the approach: up to the launch (its kick is reported on its own).
            if !matches!(step, Step::Land)
                && self.launched.is_none()
                && let (Some(d), Some(o)) = (self.approach, summary.overshoot_m.as_mut())
            {
                *o = o.max(off.dot(&d));
            }
            if self.at_launch_since.is_some() {
                let h = summary.hold_error_m.get_or_insert(0.0);
                *h = h.max(off.norm());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(steps: Vec<Step>, max_duration_s: f64) -> Scenario {
        Scenario::for_tests(steps, max_duration_s)
    }

    fn up_to(z_m: f64) -> Step {
        Step::Goto {
            x_m: 0.0,
            y_m: 0.0,
            z_m,
            yaw_deg: None,
            tolerance_m: 0.05,
        }
    }

    fn fly(s: &Scenario) -> Summary {
        let params = s.param_set(&[]).expect("the built-in parameters load");
        run(s, &params, None::<&mut FlightLog<std::io::Sink>>).expect("flies")
    }

    #[test]
    fn steps_follow_one_another_to_a_landing() {
        let s = scenario(
            vec![
                Step::Arm,
                up_to(6.0),
                Step::Hold { seconds: 2.0 },
                Step::Land,
            ],
            120.0,
        );
        let summary = fly(&s);
        assert!(
            summary.completed && !summary.crashed,
            "{}",
            summary.render()
        );
        let labels: Vec<&str> = summary.steps.iter().map(|r| r.label.as_str()).collect();
        assert_eq!(labels, ["arm", "goto (0, 0, 6)", "hold 2 s", "land"]);
        // Each step starts when the one before ends; the hold lasts its 2 s.
        for pair in summary.steps.windows(2) {
            assert_eq!(pair[0].end_s, Some(pair[1].start_s));
        }
        let hold = &summary.steps[2];
        assert!((hold.end_s.unwrap() - hold.start_s - 2.0).abs() < 1e-9);
        // Arrived within 5 cm at the launch point, held it, came down at LAND_SPEED.
        assert!(summary.launch_point_reached_s.unwrap() < summary.steps[1].end_s.unwrap());
        assert!(
            summary.hold_error_m.unwrap() < 0.1,
            "{:?}",
            summary.hold_error_m
        );
        let touchdown = summary.touchdown_speed_mps.expect("touched down");
        assert!((0.4..=0.6).contains(&touchdown), "{touchdown} m/s");
        assert!(summary.launch.is_none() && summary.yaw_turn_s.is_empty());
        assert_eq!(summary.duration_s, summary.steps[3].end_s.unwrap());
        // Deterministic: the same run again is the same summary.
        assert_eq!(fly(&s), summary);
    }

    #[test]
    fn the_time_limit_ends_a_run_unfinished() {
        let summary = fly(&scenario(vec![Step::Arm, up_to(40.0)], 3.0));
        assert!(!summary.completed && !summary.crashed);
        assert!(
            (summary.duration_s - 3.0).abs() < 1e-9,
            "{}",
            summary.duration_s
        );
        assert_eq!(summary.steps.len(), 2);
        assert_eq!(summary.steps[1].end_s, None, "the climb never finished");
        assert!(summary.render().contains("NOT completed (time limit)"));
    }

    #[test]
    fn a_fire_step_fires_once_steady_and_the_transient_is_measured() {
        let s = scenario(
            vec![
                Step::Arm,
                up_to(6.0),
                Step::Hold { seconds: 3.0 },
                Step::FaceTarget { tolerance_deg: 1.0 },
                Step::Hold { seconds: 2.0 },
                Step::Fire,
                Step::Hold { seconds: 3.0 },
                Step::Land,
            ],
            180.0,
        );
        let summary = fly(&s);
        assert!(summary.completed, "{}", summary.render());
        assert_eq!(summary.yaw_turn_s.len(), 1);
        let fire = &summary.steps[5];
        let launch = summary.launch.as_ref().expect("fired");
        assert_eq!(Some(launch.time_s), fire.end_s, "fired as the step ended");
        assert!(
            launch.hold_error_m < 0.1 && launch.tilt_deg < 5.0,
            "{launch:?}"
        );
        assert!(launch.altitude_excursion_m > 0.0 && launch.altitude_excursion_m < 0.5);
        assert!(launch.impact.time > 0.0);
        let report = summary.render();
        assert!(
            report.contains(&format!(
                "rocket                  {}",
                launch.impact.outcome.phrase()
            )),
            "{report}"
        );
    }

    #[test]
    fn a_scheduled_event_the_vehicle_refuses_stops_the_run_with_its_time() {
        let mut s = scenario(vec![Step::Arm, up_to(6.0)], 60.0);
        s.events.push(ScheduledEvent {
            at_s: 1.5,
            set: toml::from_str("FD_RKT_MASS = 7").unwrap(),
        });
        let params = s.param_set(&[]).unwrap();
        let err = run(&s, &params, None::<&mut FlightLog<std::io::Sink>>).unwrap_err();
        assert!(err.to_string().starts_with("event at 1.5 s: "), "{err}");
    }
}
