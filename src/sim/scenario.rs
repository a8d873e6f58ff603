//! Headless scenarios: a TOML file of steps (arm, go to, hold, face the target, land) flown by
//! the onboard controller as fast as the machine allows, logged and summarised.
//!
//! Scenario files speak the paper's frame (z up, yaw counter-clockwise from x, degrees);
//! conversion to NED happens here through `crate::frames`, nowhere else.

use std::io::Write;
use std::path::{Path, PathBuf};

use nalgebra::{Vector2, Vector3};
use serde::Deserialize;

use super::SimTime;
use super::flight_log::{FlightLog, LOG_INTERVAL_US, LoggedTarget};
use super::world::World;
use crate::control::{Setpoint, YawTarget, wrap_pi};
use crate::dynamics::{BodyState, Facade, Impact, Outcome, fly};
use crate::frames::{
    ned_from_paper, ned_heading_from_paper_yaw, paper_euler_from_attitude, paper_from_ned,
    paper_yaw_from_ned_heading,
};
use crate::params::{ParamSet, VehicleConfig};

/// A point in the paper's world frame (z up), m.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Point {
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
}

impl Point {
    fn paper(&self) -> Vector3<f64> {
        Vector3::new(self.x_m, self.y_m, self.z_m)
    }
}

/// Where the vehicle starts: on the ground unless z_m > 0, level, facing yaw_deg.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Start {
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    #[serde(default)]
    pub yaw_deg: f64,
}

impl Start {
    fn paper(&self) -> Vector3<f64> {
        Vector3::new(self.x_m, self.y_m, self.z_m)
    }
}

fn default_tolerance_m() -> f64 {
    0.3
}
fn default_tolerance_deg() -> f64 {
    1.0
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "do", rename_all = "snake_case", deny_unknown_fields)]
pub enum Step {
    /// Arm the motors (they spin at the armed idle).
    Arm,
    /// Fly to a point (paper frame) and arrive within `tolerance_m`; yaw_deg (paper) if given.
    Goto {
        x_m: f64,
        y_m: f64,
        z_m: f64,
        yaw_deg: Option<f64>,
        #[serde(default = "default_tolerance_m")]
        tolerance_m: f64,
    },
    /// Hold the current target for a time.
    Hold { seconds: f64 },
    /// Turn to face the scenario's `target`, within `tolerance_deg`.
    FaceTarget {
        #[serde(default = "default_tolerance_deg")]
        tolerance_deg: f64,
    },
    /// Turn to a yaw (paper frame, degrees).
    Yaw {
        yaw_deg: f64,
        #[serde(default = "default_tolerance_deg")]
        tolerance_deg: f64,
    },
    /// Fire a rocket at the target once the vehicle is steady (LNCH_MAX_SPD, LNCH_MAX_TILT).
    Fire,
    /// Descend where the vehicle is, touch down, disarm.
    Land,
}

impl Step {
    pub fn label(&self) -> String {
        match self {
            Step::Arm => "arm".into(),
            Step::Goto { x_m, y_m, z_m, .. } => format!("goto ({x_m}, {y_m}, {z_m})"),
            Step::Hold { seconds } => format!("hold {seconds} s"),
            Step::FaceTarget { .. } => "face target".into(),
            Step::Yaw { yaw_deg, .. } => format!("yaw {yaw_deg}°"),
            Step::Fire => "fire".into(),
            Step::Land => "land".into(),
        }
    }
}

/// A scenario as written in its file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Parameter files, relative to the scenario file: a base, then overlays.
    pub params: Vec<PathBuf>,
    /// Simulated time after which the run stops, finished or not, s.
    pub max_duration_s: f64,
    pub start: Start,
    /// What the launcher aims at (paper frame).
    pub target: Option<Point>,
    /// Where the summary measures arrival, overshoot and hold error (paper frame).
    pub launch_point: Option<Point>,
    /// A window centred on `target` in the building's wall, which is the vertical plane through
    /// the target facing the launch point.
    pub window: Option<Window>,
    pub steps: Vec<Step>,
    /// Parameter changes at given simulated times: wind, sensor faults, motor faults…
    #[serde(default)]
    pub events: Vec<ScheduledEvent>,
    /// What `firedrone-sitl sweep` draws when flying this scenario many times (`[sweep]`).
    #[serde(default)]
    pub sweep: Option<crate::sweep::SweepTable>,
}

/// `[[events]] at_s = 30.0, set = { SIM_WIND_SPD = 8, SIM_GPS1_ENABLE = 0 }`: at `at_s`
/// simulated seconds, set parameters (by MAVLink name in MAVLink units, or by file key).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScheduledEvent {
    pub at_s: f64,
    pub set: toml::Table,
}

impl ScheduledEvent {
    /// The changes as (registry index, value in file units), checked against each range.
    pub fn changes(&self) -> Result<Vec<(usize, f64)>, String> {
        parameter_changes(&self.set)
    }
}

/// `{ SIM_WIND_SPD = 8, … }` as (registry index, value in file units), each name resolved (a
/// MAVLink name in MAVLink units, or a file key) and each value checked against its range.
pub fn parameter_changes(set: &toml::Table) -> Result<Vec<(usize, f64)>, String> {
    let mut out = Vec::new();
    for (name, value) in set {
        let (i, to_file) =
            crate::params::resolve(name).ok_or_else(|| format!("`{name}` is not a parameter"))?;
        let v = match value {
            toml::Value::Integer(n) => *n as f64,
            toml::Value::Float(x) => *x,
            other => return Err(format!("`{name}` = {other}: not a number")),
        };
        let file_value = v * to_file;
        crate::params::PARAMS[i]
            .check(file_value)
            .map_err(|reason| format!("`{name}` = {v}: {reason}"))?;
        out.push((i, file_value));
    }
    Ok(out)
}

/// The window's size, m.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Window {
    pub width_m: f64,
    pub height_m: f64,
}

/// The building's wall (the vertical plane through `target`, facing `launch_point`) with the
/// window centred on the target, in the local NED frame whose origin is the paper frame's.
/// None when the two points are one above the other (the wall has no direction).
pub fn facade_of(target: Point, launch_point: Point, window: Window) -> Option<Facade> {
    let aim = ned_from_paper(target.paper());
    let launch = ned_from_paper(launch_point.paper());
    let mut normal = launch - aim;
    normal.z = 0.0;
    normal.try_normalize(1e-9).map(|normal| Facade {
        point: aim,
        normal,
        window_centre: aim,
        window_width: window.width_m,
        window_height: window.height_m,
    })
}

#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        source: std::io::Error,
    },
    #[error("{file}: {message}")]
    Invalid { file: PathBuf, message: String },
    #[error(transparent)]
    Params(#[from] crate::params::ParamError),
}

impl Scenario {
    /// The building (see `facade_of`). None unless target, launch point and window are given.
    pub fn facade(&self) -> Option<Facade> {
        facade_of(self.target?, self.launch_point?, self.window?)
    }

    /// Reads and checks a scenario file. Parameter paths are made relative to its folder.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = crate::builtin::read(path).map_err(|source| ScenarioError::Io {
            file: path.into(),
            source,
        })?;
        let invalid = |message: String| ScenarioError::Invalid {
            file: path.into(),
            message,
        };
        let mut s: Scenario = toml::from_str(&text).map_err(|e| invalid(e.to_string()))?;
        s.params = s
            .params
            .iter()
            .map(|p| crate::builtin::resolve(path, p))
            .collect();
        s.check().map_err(invalid)?;
        Ok(s)
    }

    fn check(&self) -> Result<(), String> {
        let finite = |key: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(format!("key `{key}` = {v}: must be finite"))
            }
        };
        if self.params.is_empty() {
            return Err("key `params` = []: needs at least the base parameter file".into());
        }
        if let Some(sweep) = &self.sweep {
            crate::sweep::SweepSpec::from_table(sweep).map_err(|m| format!("key `sweep`: {m}"))?;
        }
        for (i, e) in self.events.iter().enumerate() {
            if !(e.at_s.is_finite() && e.at_s >= 0.0) {
                return Err(format!(
                    "key `events[{i}].at_s` = {}: must be ≥ 0 s",
                    e.at_s
                ));
            }
            e.changes()
                .map_err(|m| format!("key `events[{i}].set`: {m}"))?;
        }
        if !(self.max_duration_s > 0.0 && self.max_duration_s <= 86_400.0) {
            return Err(format!(
                "key `max_duration_s` = {}: must be in (0, 86400] s",
                self.max_duration_s
            ));
        }
        let s = &self.start;
        for (k, v) in [
            ("start.x_m", s.x_m),
            ("start.y_m", s.y_m),
            ("start.z_m", s.z_m),
            ("start.yaw_deg", s.yaw_deg),
        ] {
            finite(k, v)?;
        }
        if s.z_m < 0.0 {
            return Err(format!(
                "key `start.z_m` = {}: the ground is at z = 0",
                s.z_m
            ));
        }
        if let Some(w) = self.window
            && !(w.width_m > 0.0
                && w.height_m > 0.0
                && w.width_m.is_finite()
                && w.height_m.is_finite())
        {
            return Err(format!(
                "key `window` = {} × {} m: both must be > 0",
                w.width_m, w.height_m
            ));
        }
        for (name, p) in [("target", self.target), ("launch_point", self.launch_point)] {
            if let Some(p) = p {
                for (axis, v) in [("x_m", p.x_m), ("y_m", p.y_m), ("z_m", p.z_m)] {
                    finite(&format!("{name}.{axis}"), v)?;
                }
            }
        }
        for (i, step) in self.steps.iter().enumerate() {
            let key = |k: &str| format!("steps[{i}].{k}");
            match *step {
                Step::Goto {
                    x_m,
                    y_m,
                    z_m,
                    yaw_deg,
                    tolerance_m,
                } => {
                    for (k, v) in [
                        ("x_m", x_m),
                        ("y_m", y_m),
                        ("z_m", z_m),
                        ("yaw_deg", yaw_deg.unwrap_or(0.0)),
                    ] {
                        finite(&key(k), v)?;
                    }
                    if !(tolerance_m > 0.0 && tolerance_m.is_finite()) {
                        return Err(format!(
                            "key `{}` = {tolerance_m}: must be > 0",
                            key("tolerance_m")
                        ));
                    }
                }
                Step::Hold { seconds } if !(seconds >= 0.0 && seconds.is_finite()) => {
                    return Err(format!("key `{}` = {seconds}: must be ≥ 0", key("seconds")));
                }
                Step::Fire
                    if self.target.is_none()
                        || self.window.is_none()
                        || self.launch_point.is_none() =>
                {
                    return Err(format!(
                        "key `{}` = \"fire\": the scenario needs a [target], a [window] and a [launch_point]",
                        key("do")
                    ));
                }
                Step::FaceTarget { .. } if self.target.is_none() => {
                    return Err(format!(
                        "key `{}` = \"face_target\": the scenario has no [target]",
                        key("do")
                    ));
                }
                Step::FaceTarget { tolerance_deg } | Step::Yaw { tolerance_deg, .. }
                    if !(tolerance_deg > 0.0 && tolerance_deg.is_finite()) =>
                {
                    return Err(format!(
                        "key `{}` = {tolerance_deg}: must be > 0",
                        key("tolerance_deg")
                    ));
                }
                Step::Yaw { yaw_deg, .. } => finite(&key("yaw_deg"), yaw_deg)?,
                _ => {}
            }
        }
        Ok(())
    }

    /// The vehicle configuration from the scenario's parameter files plus `extra` overlays.
    pub fn vehicle_config(&self, extra: &[PathBuf]) -> Result<VehicleConfig, ScenarioError> {
        Ok(VehicleConfig::from_params(&self.param_set(extra)?)?)
    }

    /// The scenario's parameter files and `extra` overlays, loaded.
    pub fn param_set(&self, extra: &[PathBuf]) -> Result<ParamSet, ScenarioError> {
        let files: Vec<&PathBuf> = self.params.iter().chain(extra).collect();
        Ok(ParamSet::load(&files)?)
    }
}

/// Duration of one step of the run.
#[derive(Clone, Debug, PartialEq)]
pub struct StepReport {
    pub label: String,
    pub start_s: f64,
    pub end_s: Option<f64>,
}

/// What the run measured. Distances in m, angles in degrees, times in s of simulated time.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub name: String,
    pub completed: bool,
    pub duration_s: f64,
    pub launch_point_reached_s: Option<f64>,
    pub overshoot_m: Option<f64>,
    pub hold_error_m: Option<f64>,
    pub yaw_turn_s: Vec<f64>,
    pub max_tilt_deg: f64,
    pub max_abs_roll_deg: f64,
    pub max_abs_pitch_deg: f64,
    pub touchdown_speed_mps: Option<f64>,
    pub launch: Option<LaunchReport>,
    pub steps: Vec<StepReport>,
    /// The vehicle came down tilted and lies where it fell; the run ended there.
    pub crashed: bool,
}

/// What the launch did to the vehicle and where the rocket went.
#[derive(Clone, Debug, PartialEq)]
pub struct LaunchReport {
    pub time_s: f64,
    pub impact: Impact,
    /// Distance from the hold point when the rocket left (true position), m.
    pub hold_error_m: f64,
    /// Tilt when the rocket left (true attitude), degrees.
    pub tilt_deg: f64,
    /// Largest altitude error from the hold point after the launch, m.
    pub altitude_excursion_m: f64,
    /// Largest |pitch| after the launch (paper frame), degrees.
    pub pitch_transient_deg: f64,
    /// Time after the launch when the vehicle was last more than 0.1 m from the hold point, s.
    pub recovered_s: f64,
}

/// Distance from the hold point that counts as recovered after the launch, m.
const RECOVERED_M: f64 = 0.1;

/// Distance from the launch point that counts as having reached it, m.
const ARRIVAL_RADIUS_M: f64 = 0.3;
/// Yaw rate below which a turn counts as finished, rad/s.
const TURN_DONE_RATE: f64 = 0.01;

/// Flies `scenario` with `config`, writing a row every 10 ms to `log` if given.
pub fn run<W: Write>(
    scenario: &Scenario,
    params: &ParamSet,
    mut log: Option<&mut FlightLog<W>>,
) -> std::io::Result<Summary> {
    let mut params = params.clone();
    let config =
        VehicleConfig::from_params(&params).map_err(|e| std::io::Error::other(e.to_string()))?;
    let mut events: Vec<&ScheduledEvent> = scenario.events.iter().collect();
    events.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
    let mut events = events.into_iter().peekable();
    let start = ned_from_paper(scenario.start.paper());
    let heading0 = ned_heading_from_paper_yaw(scenario.start.yaw_deg.to_radians());
    let mut world = World::new(config, BodyState::at_rest(start, heading0));
    let launch = scenario.launch_point.map(|p| ned_from_paper(p.paper()));
    let aim = scenario.target.map(|p| ned_from_paper(p.paper()));
    let approach = launch.and_then(|l| (l - start).try_normalize(1e-9));
    let end = SimTime::from_micros((scenario.max_duration_s * 1e6) as u64);

    let mut target = start;
    let mut heading = heading0;
    let mut index = 0;
    let mut step_start = SimTime::ZERO;
    let mut next_log = SimTime::ZERO;
    let mut at_launch_since: Option<SimTime> = None;
    let mut summary = Summary {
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
    };
    let mut step_entered = false;
    let mut launched: Option<(SimTime, Vector3<f64>)> = None;
    let facade = scenario.facade();

    loop {
        let now = world.time();
        // Scheduled parameter changes, live, as a PARAM_SET would make them.
        while let Some(e) = events.next_if(|e| now.as_secs_f64() >= e.at_s) {
            let origin = std::path::Path::new("<scenario event>");
            for (i, v) in e.changes().map_err(std::io::Error::other)? {
                params.set(i, v, origin).map_err(std::io::Error::other)?;
            }
            let config = VehicleConfig::from_params(&params)
                .map_err(|err| std::io::Error::other(format!("event at {} s: {err}", e.at_s)))?;
            world.apply_config(config);
        }
        // Enter the current step.
        let Some(step) = scenario.steps.get(index) else {
            summary.completed = true;
            break;
        };
        if !step_entered {
            step_entered = true;
            step_start = now;
            summary.steps.push(StepReport {
                label: step.label(),
                start_s: now.as_secs_f64(),
                end_s: None,
            });
            match *step {
                Step::Arm => world.arm(),
                Step::Goto {
                    x_m,
                    y_m,
                    z_m,
                    yaw_deg,
                    ..
                } => {
                    target = ned_from_paper(Vector3::new(x_m, y_m, z_m));
                    if let Some(y) = yaw_deg {
                        heading = ned_heading_from_paper_yaw(y.to_radians());
                    }
                    at_launch_since = None;
                }
                Step::FaceTarget { .. } => {
                    let to = aim.unwrap_or(target) - target;
                    heading = to.y.atan2(to.x);
                }
                Step::Yaw { yaw_deg, .. } => {
                    heading = ned_heading_from_paper_yaw(yaw_deg.to_radians())
                }
                Step::Land => at_launch_since = None,
                Step::Hold { .. } | Step::Fire => {}
            }
        }

        // Choose the setpoint for this step.
        let estimate = world.estimate();
        let setpoint = if matches!(step, Step::Land) {
            let height = -estimate.position.z;
            let rate = if height > world.config().landing.alt_low {
                world.config().control.limits.speed_down
            } else {
                world.config().landing.speed
            };
            Setpoint::HorizontalClimb {
                north_east: Vector2::new(target.x, target.y),
                climb_rate: -rate,
                yaw: YawTarget::Heading(heading),
            }
        } else {
            Setpoint::Position {
                position: target,
                velocity: Vector3::zeros(),
                yaw: YawTarget::Heading(heading),
            }
        };
        world.set_setpoint(setpoint);

        // Has the step finished?
        let done = match *step {
            Step::Arm => true,
            Step::Goto { tolerance_m, .. } => {
                (estimate.position - target).norm() <= tolerance_m && estimate.velocity.norm() < 0.2
            }
            Step::Hold { seconds } => now.micros_since(step_start) as f64 >= seconds * 1e6,
            Step::FaceTarget { tolerance_deg } | Step::Yaw { tolerance_deg, .. } => {
                wrap_pi(heading - estimate.heading()).abs() <= tolerance_deg.to_radians()
                    && estimate.rate.z.abs() < TURN_DONE_RATE
            }
            Step::Fire => {
                // An operator fires once the vehicle is steady.
                let lim = world.config().launcher;
                let steady =
                    estimate.velocity.norm() <= lim.max_speed && estimate.tilt() <= lim.max_tilt;
                if steady && let Some(facade) = facade {
                    let truth = world.truth();
                    let (_, shot) = world
                        .fire()
                        .map_err(|e| std::io::Error::other(e.to_string()))?;
                    summary.launch = Some(LaunchReport {
                        time_s: now.as_secs_f64(),
                        impact: fly(&shot, &facade),
                        hold_error_m: (truth.position - target).norm(),
                        tilt_deg: truth.tilt().to_degrees(),
                        altitude_excursion_m: 0.0,
                        pitch_transient_deg: 0.0,
                        recovered_s: 0.0,
                    });
                    launched = Some((now, target));
                }
                steady
            }
            Step::Land => {
                if world.is_landed() {
                    world.disarm();
                }
                !world.is_armed()
            }
        };
        if done {
            if matches!(step, Step::FaceTarget { .. } | Step::Yaw { .. }) {
                summary
                    .yaw_turn_s
                    .push(now.micros_since(step_start) as f64 * 1e-6);
            }
            if let (Step::Goto { .. }, Some(l)) = (step, launch)
                && (target - l).norm() < 1e-9
            {
                at_launch_since = Some(now);
            }
            if let Some(r) = summary.steps.last_mut() {
                r.end_s = Some(now.as_secs_f64());
            }
            index += 1;
            step_entered = false;
            continue;
        }

        if now >= end || summary.crashed {
            break;
        }
        if now >= next_log {
            if let Some(log) = log.as_deref_mut() {
                let logged = LoggedTarget {
                    position_paper: paper_from_ned(target),
                    yaw_paper_deg: paper_yaw_from_ned_heading(heading).to_degrees(),
                };
                log.row(&world, &logged)?;
            }
            next_log = next_log.after_micros(LOG_INTERVAL_US);
            // Roll and pitch at the log rate (each is bounded by the tilt, measured every step).
            let e = paper_euler_from_attitude(&world.plant().state().attitude);
            summary.max_abs_roll_deg = summary.max_abs_roll_deg.max(e.roll.to_degrees().abs());
            summary.max_abs_pitch_deg = summary.max_abs_pitch_deg.max(e.pitch.to_degrees().abs());
        }
        world.step();
        summary.crashed = world.plant().crashed();

        // Measurements after the step.
        if matches!(step, Step::Land)
            && let Some(v) = world.plant().last_touchdown_speed()
        {
            let worst = summary.touchdown_speed_mps.get_or_insert(v);
            *worst = worst.max(v);
        }
        let s = world.plant().state();
        if let (Some((at, hold)), Some(report)) = (launched, summary.launch.as_mut())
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
        if let Some(l) = launch {
            let off = s.position - l;
            if summary.launch_point_reached_s.is_none() && off.norm() <= ARRIVAL_RADIUS_M {
                summary.launch_point_reached_s = Some(world.time().as_secs_f64());
            }
            // Overshoot of the approach: up to the launch (its kick is reported on its own).
            if !matches!(step, Step::Land)
                && launched.is_none()
                && let (Some(d), Some(o)) = (approach, summary.overshoot_m.as_mut())
            {
                *o = o.max(off.dot(&d));
            }
            if at_launch_since.is_some() {
                let h = summary.hold_error_m.get_or_insert(0.0);
                *h = h.max(off.norm());
            }
        }
    }
    summary.duration_s = world.time().as_secs_f64();
    Ok(summary)
}

impl Summary {
    /// Human-readable report, one figure per line.
    pub fn render(&self) -> String {
        let opt =
            |v: Option<f64>, unit: &str| v.map_or("n/a".to_string(), |x| format!("{x:.3} {unit}"));
        let mut s = String::new();
        s += &format!(
            "scenario {}: {}\n",
            self.name,
            if self.completed {
                "completed"
            } else if self.crashed {
                "NOT completed (crashed)"
            } else {
                "NOT completed (time limit)"
            }
        );
        s += &format!("  simulated time          {:.2} s\n", self.duration_s);
        s += &format!(
            "  launch point reached at {}\n",
            opt(self.launch_point_reached_s, "s")
        );
        s += &format!("  overshoot               {}\n", opt(self.overshoot_m, "m"));
        s += &format!(
            "  hold error (max)        {}\n",
            opt(self.hold_error_m, "m")
        );
        for t in &self.yaw_turn_s {
            s += &format!("  yaw turn                {t:.2} s\n");
        }
        s += &format!(
            "  max tilt                {:.2} deg (|roll| ≤ {:.2}, |pitch| ≤ {:.2})\n",
            self.max_tilt_deg, self.max_abs_roll_deg, self.max_abs_pitch_deg
        );
        s += &format!(
            "  touchdown speed         {}\n",
            opt(self.touchdown_speed_mps, "m/s")
        );
        if let Some(l) = &self.launch {
            let outcome = match l.impact.outcome {
                Outcome::ThroughWindow => "through the window",
                Outcome::HitWall => "hit the wall",
                Outcome::HitGround => "fell short",
                Outcome::Missed => "missed",
            };
            s += &format!("  launch at               {:.2} s\n", l.time_s);
            s += &format!(
                "  rocket                  {outcome}, {} from the window centre, after {:.3} s\n",
                opt(l.impact.miss_distance, "m"),
                l.impact.time
            );
            s += &format!(
                "  launch transient        altitude {:.3} m, pitch {:.2} deg, within 0.1 m after {:.2} s\n",
                l.altitude_excursion_m, l.pitch_transient_deg, l.recovered_s
            );
        }
        s += "  steps:\n";
        for r in &self.steps {
            let end = r.end_s.map_or("—".to_string(), |e| format!("{e:.2}"));
            s += &format!("    {:>8.2} → {:>8} s  {}\n", r.start_s, end, r.label);
        }
        s
    }
}
