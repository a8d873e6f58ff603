//! A mission as the autopilot flies it: a list of typed tasks, index = mission sequence number
//! (0 is home, as in ArduPilot). `crate::mavlink::services::mission` translates MISSION_ITEMs into these;
//! `autopilot::auto` executes them in AUTO.

use super::geo::GeoPoint;

/// Altitude of a mission point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Altitude {
    /// m above home (MAV_FRAME_GLOBAL_RELATIVE_ALT).
    AboveHome(f64),
    /// m above mean sea level (MAV_FRAME_GLOBAL).
    Amsl(f64),
}

/// Where a navigation task goes. `lat_lon` None: where the vehicle is when the task starts
/// (ArduPilot's convention for a zero latitude and longitude).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Place {
    pub lat_lon: Option<(f64, f64)>,
    pub altitude: Altitude,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Task {
    /// Item 0: home, never executed.
    Home,
    /// Climb to the altitude above where the vehicle is (arms nothing: the vehicle must be armed).
    Takeoff {
        altitude: Altitude,
    },
    /// Fly to `place`, arrive within `radius_m` (None: WPNAV_RADIUS), hold `hold_s`, face
    /// `heading` (rad; None keeps the current heading).
    Waypoint {
        place: Place,
        hold_s: f64,
        radius_m: Option<f64>,
        heading: Option<f64>,
    },
    LoiterTime {
        place: Place,
        seconds: f64,
    },
    LoiterUnlimited {
        place: Place,
    },
    /// Descend and land at `place` (horizontal only), then disarm.
    Land {
        place: Place,
    },
    ReturnToLaunch,
    /// Wait `seconds` before the next task, holding position.
    Delay {
        seconds: f64,
    },
    /// Turn to `angle` (rad): absolute, or relative in `direction` (+1 clockwise, −1 counter).
    Yaw {
        angle: f64,
        relative: bool,
        direction: f64,
    },
    /// Continue at `to`, `repeat` more times (−1: for ever).
    Jump {
        to: u16,
        repeat: i32,
    },
    ChangeSpeed {
        speed: f64,
    },
    /// Move home here (None) or to a point.
    SetHome {
        at: Option<GeoPoint>,
    },
    ArmLauncher {
        on: bool,
    },
    /// Fire where the vehicle is, once it has settled.
    FireRocket,
    SetServo {
        channel: u16,
        pwm: u16,
    },
}

impl Task {
    /// Whether the task moves the vehicle (the rest are done on the spot and the mission goes on).
    pub fn is_navigation(&self) -> bool {
        matches!(
            self,
            Task::Takeoff { .. }
                | Task::Waypoint { .. }
                | Task::LoiterTime { .. }
                | Task::LoiterUnlimited { .. }
                | Task::Land { .. }
                | Task::ReturnToLaunch
        )
    }
}

/// The mission's progress, as MISSION_CURRENT reports it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MissionState {
    NoMission,
    NotStarted,
    Active,
    Paused,
    Complete,
}

/// A validated mission: `tasks[0]` is home.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Plan {
    pub tasks: Vec<Task>,
}

impl Plan {
    /// Tasks after home.
    pub fn len(&self) -> usize {
        self.tasks.len().saturating_sub(1)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
