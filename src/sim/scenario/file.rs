//! The scenario file as written: its schema (every table `deny_unknown_fields`), loading
//! (parameter paths made relative to the file), and the building it describes.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::Deserialize;

use crate::dynamics::Facade;
use crate::frames::ned_from_paper;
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
    pub(super) fn paper(&self) -> Vector3<f64> {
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
    pub(super) fn paper(&self) -> Vector3<f64> {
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
    /// What `firedrone-sitl sweep` draws when flying this scenario many times (`[sweep]`):
    /// plain data here; the sweep checks it (`crate::sweep::SweepSpec`).
    #[serde(default)]
    pub sweep: Option<SweepTable>,
}

/// ```toml
/// [sweep]
/// runs = 400
/// seed = 1
/// vary = ["SIM_WIND_SPD=values:0,4,8,12", "SIM_WIND_TURB=uniform:0:2"]
/// ```
/// The same words as the sweep's command line: `--runs`, `--seed` override `runs` and `seed`;
/// `--vary` adds to `vary`, and replaces the entry of a parameter varied in both.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SweepTable {
    pub runs: Option<u64>,
    pub seed: Option<u64>,
    #[serde(default)]
    pub vary: Vec<String>,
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

    /// The building and the launch point, as the camera draws them (None without a building).
    pub fn site(&self) -> Option<crate::camera::Site> {
        Some(crate::camera::Site {
            facade: self.facade()?,
            launch_point: ned_from_paper(self.launch_point?.paper()),
        })
    }

    /// Reads and checks a scenario file. Parameter paths are made relative to its folder, and
    /// each must exist (a missing one is named with the `builtin:` path of a shipped file of
    /// that name).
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
        // The file's own words first: an error in them is the file's, whatever it includes.
        s.check().map_err(invalid)?;
        s.params = s
            .params
            .iter()
            .map(|p| crate::builtin::include(path, p).map_err(|e| invalid(format!("params: {e}"))))
            .collect::<Result<_, _>>()?;
        Ok(s)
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

#[cfg(test)]
impl Scenario {
    /// A scenario for unit tests: the built-in parameters, the start at the origin, a window
    /// 3 m to the left of a launch point 6 m up (the paper's site, lower), and `steps`.
    pub(super) fn for_tests(steps: Vec<Step>, max_duration_s: f64) -> Scenario {
        let p = |x_m, y_m, z_m| Point { x_m, y_m, z_m };
        Scenario {
            name: "unit".into(),
            description: String::new(),
            params: vec![crate::builtin::DEFAULT_PARAMS.into()],
            max_duration_s,
            start: Start {
                x_m: 0.0,
                y_m: 0.0,
                z_m: 0.0,
                yaw_deg: 0.0,
            },
            target: Some(p(0.0, 3.0, 6.0)),
            launch_point: Some(p(0.0, 0.0, 6.0)),
            window: Some(Window {
                width_m: 1.2,
                height_m: 1.0,
            }),
            steps,
            events: vec![],
            sweep: None,
        }
    }
}
