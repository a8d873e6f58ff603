//! The wind: ArduPilot SITL's mean wind (SIM_WIND_SPD, _DIR, _DIR_Z, _TC, _T, _T_ALT, _T_COEF)
//! plus Dryden turbulence (SIM_WIND_TURB, see [`super::turbulence`]). Pure and deterministic:
//! time enters as [`SimTime`], randomness as [`SimRng`] stream [`stream::TURBULENCE`].
//!
//! The mean, in NED: the air moves TO `SIM_WIND_DIR + 180°` (the parameter is where it comes
//! FROM, clockwise from north), horizontally at `speed·cos(DIR_Z)` and vertically at
//! `−speed·sin(DIR_Z)` (NED down is +, so DIR_Z 90° is a pure updraft). This is the vector
//! ArduPilot builds in `libraries/SITL/SIM_Aircraft.cpp`, `Aircraft::update_wind()`, before
//! negating it.
//!
//! The time constant: like ArduPilot (which low-passes `wind_speed_active`,
//! `wind_direction_active` and `wind_dir_z_active` separately), the speed, the direction and the
//! vertical angle each follow their parameter through a first-order lag of time constant
//! SIM_WIND_TC; the direction turns the short way round. The lag is stepped exactly
//! (`x += (target − x)(1 − e^{−Δt/TC})`) on the turbulence's 10 ms tick. TC 0 applies a change at
//! once. [`Wind::new`] starts at the configured wind (no ramp from calm).
//!
//! The height profile (after the lag, at the vehicle's current height, as ArduPilot's
//! `libraries/AP_HAL_SITL/SITL_State.cpp`, `SITL_State::_simulator_servos()`, does with the
//! barometric altitude): see [`WindProfile::apply`].
//!
//! Turbulence (see [`super::turbulence`] for the model and its discretisation):
//! - it runs on a fixed 100 Hz clock, ticks at whole multiples of [`TURBULENCE_TICK_US`], and
//!   holds between ticks (zero-order hold), so the wind at a tick time is the same whether
//!   [`Wind::advance`] is called every 1 ms, every 4 ms or once per 50 ms; the ticks done in one
//!   call use that call's height, so with a changing height the independence is up to where the
//!   height was sampled;
//! - the Dryden axes: u along the mean horizontal wind's direction, which is the lagged
//!   SIM_WIND_DIR + 180° (so it stays defined, and does not jump, when the mean speed is zero:
//!   north at the default SIM_WIND_DIR of 180°), v 90° clockwise of u, w down;
//! - the airspeed in the shaping filters is the (profiled) mean wind speed at the vehicle,
//!   floored at [`super::turbulence::MIN_AIRSPEED`] (1 m/s): a hovering vehicle's airspeed is the
//!   wind, and the floor keeps the time constants L/V finite in calm air;
//! - it does not know whether the vehicle is on the ground: ArduPilot adds its turbulence only
//!   when airborne, and the caller applies wind only then.

use nalgebra::Vector3;

use super::turbulence::Dryden;
use crate::rng::{SimRng, stream};
use crate::time::SimTime;

/// The turbulence's fixed clock: one tick every 10 ms (100 Hz), at whole multiples of this from
/// time zero. The mean's lag is stepped on the same ticks.
pub const TURBULENCE_TICK_US: u64 = 10_000;

const TICK_S: f64 = TURBULENCE_TICK_US as f64 * 1e-6;

/// SIM_WIND_T: how the wind grows with height above ground.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WindProfile {
    /// SIM_WIND_T 0 (ArduPilot's default, `WIND_TYPE_SQRT`).
    SquareLaw,
    /// SIM_WIND_T 1 (`WIND_TYPE_NO_LIMIT`): the same wind at every height.
    Uniform,
    /// SIM_WIND_T 2 (`WIND_TYPE_COEF`).
    Linear,
}

impl WindProfile {
    /// SIM_WIND_T 0 (square law), 1 (none), 2 (linear); anything else is `None`.
    pub fn from_ardupilot(v: f64) -> Option<Self> {
        if v == 0.0 {
            Some(Self::SquareLaw)
        } else if v == 1.0 {
            Some(Self::Uniform)
        } else if v == 2.0 {
            Some(Self::Linear)
        } else {
            None
        }
    }

    /// The ArduPilot SIM_WIND_T value.
    pub fn to_ardupilot(self) -> f64 {
        match self {
            Self::SquareLaw => 0.0,
            Self::Uniform => 1.0,
            Self::Linear => 2.0,
        }
    }

    /// The speed at `height` m above the ground for a full-strength `speed`, as ArduPilot's
    /// `SITL_State::_simulator_servos()` (libraries/AP_HAL_SITL/SITL_State.cpp) computes it:
    /// - square law (`WIND_TYPE_SQRT`): below `alt` the speed is scaled by `√(height/alt)`,
    ///   full strength at and above it (0 at the ground);
    /// - uniform (`WIND_TYPE_NO_LIMIT`): unchanged;
    /// - linear (`WIND_TYPE_COEF`): `speed + (height − alt)·coef` — an offset in m/s, not a
    ///   factor: below `alt` the wind is weaker, above it *stronger*, by `coef` m/s per metre.
    ///   It is not limited at `alt`, and it acts even with a zero speed.
    ///
    /// In every case the result is then floored at 0 ("never allow negative wind velocity").
    pub fn apply(self, speed: f64, height: f64, alt: f64, coef: f64) -> f64 {
        let s = match self {
            // height ≥ 0 here, so height < alt implies alt > 0: the division is safe.
            Self::SquareLaw if height < alt => speed * (height / alt).max(0.0).sqrt(),
            Self::SquareLaw | Self::Uniform => speed,
            Self::Linear => speed + (height - alt) * coef,
        };
        s.max(0.0)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindConfig {
    /// SIM_WIND_SPD, m/s (mean speed at full strength).
    pub speed: f64,
    /// SIM_WIND_DIR, rad, the direction the wind comes FROM, clockwise from north
    /// (default 180° = from the south).
    pub from_direction: f64,
    /// SIM_WIND_DIR_Z, rad: 0 horizontal, +90° pure updraft (air moving up, i.e. negative NED z).
    pub vertical_angle: f64,
    /// SIM_WIND_TURB, m/s: the Dryden vertical intensity σ_w.
    pub turbulence: f64,
    /// SIM_WIND_TC, s: changes of the mean take effect over this (first-order lag); 0 = at once.
    pub time_constant: f64,
    /// SIM_WIND_T.
    pub profile: WindProfile,
    /// SIM_WIND_T_ALT, m (default 60).
    pub profile_alt: f64,
    /// SIM_WIND_T_COEF (default 0.01).
    pub profile_coef: f64,
    /// SIM_SEED.
    pub seed: u64,
}

impl Default for WindConfig {
    /// ArduPilot's defaults (libraries/SITL/SITL.cpp).
    fn default() -> Self {
        Self {
            speed: 0.0,
            from_direction: core::f64::consts::PI,
            vertical_angle: 0.0,
            turbulence: 0.0,
            time_constant: 5.0,
            profile: WindProfile::SquareLaw,
            profile_alt: 60.0,
            profile_coef: 0.01,
            seed: 0,
        }
    }
}

/// The wind at the vehicle, advanced with simulated time.
#[derive(Clone, Debug)]
pub struct Wind {
    config: WindConfig,
    /// Per-tick lag factor `1 − e^{−Δt/TC}` (1: at once).
    alpha: f64,
    /// The lagged full-strength mean: speed m/s, from-direction rad, vertical angle rad.
    speed: f64,
    from_direction: f64,
    vertical_angle: f64,
    /// cos/sin of the lagged from-direction and vertical angle.
    from_cos: f64,
    from_sin: f64,
    z_cos: f64,
    z_sin: f64,
    /// Ticks done: the state is that of time `ticks · TURBULENCE_TICK_US`.
    ticks: u64,
    height: f64,
    mean: Vector3<f64>,
    turbulence: Vector3<f64>,
    dryden: Dryden,
}

impl Wind {
    pub fn new(config: WindConfig) -> Self {
        let mut wind = Self {
            config,
            alpha: lag_factor(config.time_constant),
            speed: config.speed,
            from_direction: config.from_direction,
            vertical_angle: config.vertical_angle,
            from_cos: 0.0,
            from_sin: 0.0,
            z_cos: 0.0,
            z_sin: 0.0,
            ticks: 0,
            height: 0.0,
            mean: Vector3::zeros(),
            turbulence: Vector3::zeros(),
            dryden: Dryden::new(SimRng::new(config.seed, stream::TURBULENCE), TICK_S),
        };
        wind.update_trig();
        wind.mean = wind.mean_at(wind.height);
        wind
    }

    /// A live parameter change: the new mean is approached over time_constant; the turbulence
    /// generator keeps its state (re-seeded only if the seed changed).
    pub fn set_config(&mut self, config: WindConfig) {
        if config.seed != self.config.seed {
            self.dryden
                .reseed(SimRng::new(config.seed, stream::TURBULENCE));
        }
        self.config = config;
        self.alpha = lag_factor(config.time_constant);
        if self.alpha >= 1.0 {
            self.speed = config.speed;
            self.from_direction = config.from_direction;
            self.vertical_angle = config.vertical_angle;
            self.update_trig();
        }
        if config.turbulence.is_nan() || config.turbulence <= 0.0 {
            self.turbulence = Vector3::zeros();
        }
        self.mean = self.mean_at(self.height);
    }

    pub fn config(&self) -> &WindConfig {
        &self.config
    }

    /// Advances the wind to simulated time `now` for a vehicle `height` m above the ground
    /// (clamped at >= 0). Turbulence runs on its own fixed 100 Hz clock (whole ticks up to
    /// `now`), so the wind at a given time does not depend on how often or with what step this
    /// is called. Ticks done in this call use this call's height; between ticks the mean
    /// follows the height of each call (the profile has no state) and the turbulence holds.
    pub fn advance(&mut self, now: SimTime, height: f64) {
        // f64::max returns the other operand for NaN: a NaN height counts as the ground.
        let h = height.max(0.0);
        let due = now.as_micros() / TURBULENCE_TICK_US;
        while self.ticks < due {
            self.ticks += 1;
            self.tick(h);
        }
        self.height = h;
        self.mean = self.mean_at(h);
    }

    /// Air velocity relative to the ground, NED, m/s, after the last advance: the mean (with the
    /// height profile and the TC lag) plus turbulence.
    pub fn velocity_ned(&self) -> Vector3<f64> {
        self.mean + self.turbulence
    }

    /// The mean part only (no turbulence), NED m/s.
    pub fn mean_ned(&self) -> Vector3<f64> {
        self.mean
    }

    /// The turbulence part only, NED m/s (constant between 10 ms ticks).
    pub fn turbulence_ned(&self) -> Vector3<f64> {
        self.turbulence
    }

    /// The turbulence in the Dryden axes, m/s: u along the mean horizontal wind's direction
    /// (the lagged SIM_WIND_DIR + 180°), v 90° clockwise of it (to its right), w down.
    pub fn turbulence_uvw(&self) -> Vector3<f64> {
        if self.config.turbulence > 0.0 {
            Vector3::from(self.dryden.uvw())
        } else {
            Vector3::zeros()
        }
    }

    /// The time up to which the turbulence clock has run.
    pub fn tick_time(&self) -> SimTime {
        SimTime::from_micros(self.ticks * TURBULENCE_TICK_US)
    }

    fn tick(&mut self, h: f64) {
        let c = self.config;
        let a = self.alpha;
        let mut turned = false;
        if self.speed != c.speed {
            self.speed = lag(self.speed, c.speed, a);
        }
        let diff = wrap_pi(c.from_direction - self.from_direction);
        if diff != 0.0 {
            self.from_direction = if a >= 1.0 || (diff * (1.0 - a)).abs() <= SNAP {
                c.from_direction
            } else {
                (self.from_direction + diff * a).rem_euclid(core::f64::consts::TAU)
            };
            turned = true;
        }
        if self.vertical_angle != c.vertical_angle {
            self.vertical_angle = lag(self.vertical_angle, c.vertical_angle, a);
            turned = true;
        }
        if turned {
            self.update_trig();
        }

        if c.turbulence.is_nan() || c.turbulence <= 0.0 {
            self.dryden.step(h, 0.0, 0.0);
            self.turbulence = Vector3::zeros();
            return;
        }
        // V in the shaping filters: the mean wind speed at the vehicle (a hovering vehicle's
        // airspeed is the wind); Dryden floors it at MIN_AIRSPEED.
        let airspeed = self.mean_at(h).norm();
        self.dryden.step(h, airspeed, c.turbulence);
        let [u, v, w] = self.dryden.uvw();
        // The u axis points downwind: (cos ψ, sin ψ) with ψ = from + 180°; v is ψ + 90°.
        let (cu, su) = (-self.from_cos, -self.from_sin);
        self.turbulence = Vector3::new(u * cu - v * su, u * su + v * cu, w);
    }

    fn update_trig(&mut self) {
        (self.from_sin, self.from_cos) = self.from_direction.sin_cos();
        (self.z_sin, self.z_cos) = self.vertical_angle.sin_cos();
    }

    fn mean_at(&self, h: f64) -> Vector3<f64> {
        let c = &self.config;
        let s = c
            .profile
            .apply(self.speed, h, c.profile_alt, c.profile_coef);
        let horizontal = s * self.z_cos;
        // Toward from + 180°: (cos, sin)(from + π) = −(cos, sin)(from).
        Vector3::new(
            -horizontal * self.from_cos,
            -horizontal * self.from_sin,
            -s * self.z_sin,
        )
    }
}

/// `1 − e^{−Δt/TC}` for one tick; 1 (at once) for TC 0, negative or NaN.
fn lag_factor(time_constant: f64) -> f64 {
    if time_constant > 0.0 {
        -(-TICK_S / time_constant).exp_m1()
    } else {
        1.0
    }
}

/// One tick of the first-order lag; within [`SNAP`] of the target it lands on it exactly, so a
/// settled mean stops changing (and its trigonometry is no longer recomputed).
fn lag(x: f64, target: f64, alpha: f64) -> f64 {
    let next = x + (target - x) * alpha;
    if alpha >= 1.0 || (target - next).abs() <= SNAP {
        target
    } else {
        next
    }
}

/// How close (m/s or rad) a lagged value must come to its target to be set to it.
const SNAP: f64 = 1e-12;

/// The angle in (−π, π].
fn wrap_pi(a: f64) -> f64 {
    use core::f64::consts::{PI, TAU};
    let r = a.rem_euclid(TAU);
    if r > PI { r - TAU } else { r }
}
