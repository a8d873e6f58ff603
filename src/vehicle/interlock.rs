//! The firing interlocks, as data: which one would refuse a fire and with what values. The
//! launcher asks `Interlock::first` before every fire and refuses with its `refusal`; a HUD
//! asks the same function at any moment and shows its `hud_text`. One set of rules, two
//! wordings.

use super::refusal::Refusal;
use crate::params::LauncherConfig;

/// The first firing interlock that does not hold, with the values that broke it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Interlock {
    /// The launcher is safe.
    NotArmed,
    MagazineEmpty,
    /// Moving faster than the limit, m/s.
    Speed {
        speed: f64,
        max: f64,
    },
    /// Tilted more than the limit, rad.
    Tilt {
        tilt: f64,
        max: f64,
    },
    /// A range limit is set but there is no target to measure against.
    NoTarget,
    /// The target window is nearer than the minimum range, m.
    TooNear {
        range: f64,
        min: f64,
    },
    /// The target window is farther than the maximum range, m.
    TooFar {
        range: f64,
        max: f64,
    },
}

/// What the interlocks look at, now.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FireConditions {
    pub armed: bool,
    pub loaded: u32,
    /// The vehicle's speed, m/s, and tilt, rad (the autopilot's estimate).
    pub speed: f64,
    pub tilt: f64,
    /// Distance to the target window, m, if there is a target.
    pub range: Option<f64>,
}

impl Interlock {
    /// The first interlock of `config` that `now` breaks, in the order a fire checks them;
    /// None when a fire would be accepted.
    pub fn first(config: &LauncherConfig, now: &FireConditions) -> Option<Interlock> {
        if !now.armed {
            return Some(Interlock::NotArmed);
        }
        if now.loaded == 0 {
            return Some(Interlock::MagazineEmpty);
        }
        if now.speed > config.max_speed {
            return Some(Interlock::Speed {
                speed: now.speed,
                max: config.max_speed,
            });
        }
        if now.tilt > config.max_tilt {
            return Some(Interlock::Tilt {
                tilt: now.tilt,
                max: config.max_tilt,
            });
        }
        let (min, max) = (config.range_min, config.range_max);
        if min > 0.0 || max > 0.0 {
            let Some(range) = now.range else {
                return Some(Interlock::NoTarget);
            };
            if range < min {
                return Some(Interlock::TooNear { range, min });
            }
            if max > 0.0 && range > max {
                return Some(Interlock::TooFar { range, max });
            }
        }
        None
    }

    /// The steadiness interlocks alone (speed, then tilt): what a scenario's fire step waits
    /// for, and what it says when it never came.
    pub fn unsteady(config: &LauncherConfig, speed: f64, tilt: f64) -> Option<Interlock> {
        let ready = FireConditions {
            armed: true,
            loaded: 1,
            speed,
            tilt,
            range: None,
        };
        let steadiness_only = LauncherConfig {
            range_min: 0.0,
            range_max: 0.0,
            ..*config
        };
        Interlock::first(&steadiness_only, &ready)
    }

    /// The operator's sentence when a fire is refused (COMMAND_ACK's STATUSTEXT).
    pub fn refusal(&self) -> Refusal {
        Refusal(format!("Fire: {}", self.reason()))
    }

    /// Why, in the operator's words: "tilted 12.0 deg (LNCH_MAX_TILT 10.0)".
    pub fn reason(&self) -> String {
        match *self {
            Interlock::NotArmed => "launcher not armed".into(),
            Interlock::MagazineEmpty => "magazine empty".into(),
            Interlock::Speed { speed, max } => {
                format!("moving at {speed:.2} m/s (LNCH_MAX_SPD {max:.2})")
            }
            Interlock::Tilt { tilt, max } => format!(
                "tilted {:.1} deg (LNCH_MAX_TILT {:.1})",
                tilt.to_degrees(),
                max.to_degrees()
            ),
            Interlock::NoTarget => "range check on but no target".into(),
            Interlock::TooNear { range, min } => {
                format!("target {range:.1} m, nearer than LNCH_RNG_MIN {min:.1}")
            }
            Interlock::TooFar { range, max } => {
                format!("target {range:.1} m, beyond LNCH_RNG_MAX {max:.1}")
            }
        }
    }

    /// The same, as a head-up display says it: short, the value against its limit.
    pub fn hud_text(&self) -> String {
        match *self {
            Interlock::NotArmed => "LAUNCHER SAFE".into(),
            Interlock::MagazineEmpty => "MAGAZINE EMPTY".into(),
            Interlock::Speed { speed, max } => format!("SPEED {speed:.1} > {max:.1} m/s"),
            Interlock::Tilt { tilt, max } => {
                format!("TILT {:.0}° > {:.0}°", tilt.to_degrees(), max.to_degrees())
            }
            Interlock::NoTarget => "RANGE: NO TARGET".into(),
            Interlock::TooNear { range, min } => format!("RANGE {range:.1} m < {min:.1} m"),
            Interlock::TooFar { range, max } => format!("RANGE {range:.1} m > {max:.1} m"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> LauncherConfig {
        LauncherConfig {
            rounds: 1,
            max_speed: 0.5,
            max_tilt: 10f64.to_radians(),
            range_min: 1.0,
            range_max: 5.0,
            servo_channel: 9,
            servo_fire_pwm: 1800,
        }
    }

    fn ready() -> FireConditions {
        FireConditions {
            armed: true,
            loaded: 1,
            speed: 0.1,
            tilt: 2f64.to_radians(),
            range: Some(3.0),
        }
    }

    /// A change to the ready conditions.
    type Change = fn(&mut FireConditions);

    #[test]
    fn each_interlock_in_the_order_a_fire_checks_them() {
        let c = config();
        assert_eq!(Interlock::first(&c, &ready()), None);
        let with = |f: fn(&mut FireConditions)| {
            let mut now = ready();
            f(&mut now);
            Interlock::first(&c, &now).expect("refused")
        };
        let cases: [(Change, &str, &str); 7] = [
            (
                |n| {
                    n.armed = false;
                    n.tilt = 1.0;
                },
                "LAUNCHER SAFE",
                "Fire: launcher not armed",
            ),
            (|n| n.loaded = 0, "MAGAZINE EMPTY", "Fire: magazine empty"),
            (
                |n| {
                    n.speed = 1.26;
                    n.tilt = 1.0;
                },
                "SPEED 1.3 > 0.5 m/s",
                "Fire: moving at 1.26 m/s (LNCH_MAX_SPD 0.50)",
            ),
            (
                |n| n.tilt = 12f64.to_radians(),
                "TILT 12° > 10°",
                "Fire: tilted 12.0 deg (LNCH_MAX_TILT 10.0)",
            ),
            (
                |n| n.range = None,
                "RANGE: NO TARGET",
                "Fire: range check on but no target",
            ),
            (
                |n| n.range = Some(0.5),
                "RANGE 0.5 m < 1.0 m",
                "Fire: target 0.5 m, nearer than LNCH_RNG_MIN 1.0",
            ),
            (
                |n| n.range = Some(7.1),
                "RANGE 7.1 m > 5.0 m",
                "Fire: target 7.1 m, beyond LNCH_RNG_MAX 5.0",
            ),
        ];
        for (change, hud, sentence) in cases {
            let i = with(change);
            assert_eq!(i.hud_text(), hud);
            assert_eq!(i.refusal().0, sentence);
        }
        // No range limit: no target is needed.
        let open = LauncherConfig {
            range_min: 0.0,
            range_max: 0.0,
            ..c
        };
        let far = FireConditions {
            range: None,
            ..ready()
        };
        assert_eq!(Interlock::first(&open, &far), None);
    }
}
