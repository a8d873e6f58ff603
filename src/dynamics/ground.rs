//! Touching the ground: a touchdown the landing gear survives, and one that wrecks the vehicle.
//!
//! A touchdown is fully inelastic. The gear survives one no faster than
//! `LandingGear::max_descent_speed` (vertically) at a tilt within `LandingGear::tip_over_angle`:
//! the gear then levels the body, keeping its heading. Anything harder wrecks it: the
//! propellers break (the plant makes no more rotor thrust or torque) and the airframe tips
//! over onto its side, a rotation the gyros see, and lies there until it is reset.

use nalgebra::{Unit, UnitQuaternion, Vector3};

use super::environment::GROUND_DOWN_M;
use super::state::BodyState;

/// A wreck tips over until it lies on its side (or stays as it fell if it came down further
/// over than that), rad.
const REST_TILT: f64 = std::f64::consts::FRAC_PI_2;
/// How long the airframe takes to fall over onto its side (about the time a body of this
/// size takes to topple from its gear), s.
const TIP_OVER_S: f64 = 0.3;

/// What the landing gear survives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LandingGear {
    /// Fastest vertical touchdown the gear takes, m/s.
    pub max_descent_speed: f64,
    /// Tilt at touchdown beyond which the vehicle tips over, rad.
    pub tip_over_angle: f64,
}

/// One touchdown, as the ground felt it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Touchdown {
    /// Speed at impact, m/s.
    pub speed: f64,
    /// Its vertical part, downwards, m/s (what ArduPilot SITL's "SIM Hit ground" reports).
    pub descent_speed: f64,
    /// Angle between the body's z axis and the vertical, rad.
    pub tilt: f64,
}

/// Why the vehicle is a wreck.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WreckCause {
    /// It came down faster than the landing gear survives.
    HitTooHard,
    /// It came down tilted past its tip-over angle.
    TippedOver,
    /// The model stopped giving numbers (parameters set live that make it blow up).
    Diverged,
}

/// A wrecked vehicle: its propellers broken, until it is reset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wreck {
    pub cause: WreckCause,
    /// The touchdown that wrecked it (None when the model diverged).
    pub touchdown: Option<Touchdown>,
}

impl LandingGear {
    /// What a touchdown does to the vehicle: None if the gear takes it.
    pub fn wreck(&self, touchdown: &Touchdown) -> Option<Wreck> {
        let cause = if touchdown.descent_speed > self.max_descent_speed {
            WreckCause::HitTooHard
        } else if touchdown.tilt > self.tip_over_angle {
            WreckCause::TippedOver
        } else {
            return None;
        };
        Some(Wreck {
            cause,
            touchdown: Some(*touchdown),
        })
    }
}

/// Tilt of the body's z axis from the vertical, rad.
pub fn tilt_of(attitude: &UnitQuaternion<f64>) -> f64 {
    (attitude * Vector3::z()).z.clamp(-1.0, 1.0).acos()
}

/// After a step: a body that went below the ground is put back on it and stopped there.
/// Returns the touchdown if it was moving down into the ground.
pub(crate) fn touch_down(s: &mut BodyState) -> Option<Touchdown> {
    if s.position.z < GROUND_DOWN_M {
        return None;
    }
    s.position.z = GROUND_DOWN_M;
    if s.velocity.z <= 0.0 {
        return None;
    }
    let touchdown = Touchdown {
        speed: s.velocity.norm(),
        descent_speed: s.velocity.z,
        tilt: tilt_of(&s.attitude),
    };
    s.velocity = Vector3::zeros();
    s.rate = Vector3::zeros();
    Some(touchdown)
}

/// The landing gear stands the body level, keeping its heading.
pub(crate) fn level(s: &mut BodyState) {
    let (_, _, heading) = s.attitude.euler_angles();
    s.attitude = UnitQuaternion::from_euler_angles(0.0, 0.0, heading);
}

/// A wreck falling over onto its side: a turn at a steady rate about a horizontal axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TipOver {
    /// The axis it turns about, NED.
    axis: Unit<Vector3<f64>>,
    /// rad/s.
    rate: f64,
    /// s still to turn.
    remaining: f64,
}

impl TipOver {
    /// The fall from `attitude` to the side in the direction it leans (a level body falls to
    /// its right); None if it already lies at least that far over.
    pub(crate) fn from(attitude: &UnitQuaternion<f64>) -> Option<Self> {
        let tilt = tilt_of(attitude);
        if tilt >= REST_TILT {
            return None;
        }
        let body_down = attitude * Vector3::z();
        // Turning about down × body_down takes body_down further from the vertical.
        let axis = Unit::try_new(Vector3::z().cross(&body_down), 1e-9)
            .unwrap_or_else(|| Unit::new_normalize(attitude * Vector3::x()));
        Some(Self {
            axis,
            rate: (REST_TILT - tilt) / TIP_OVER_S,
            remaining: TIP_OVER_S,
        })
    }

    /// Turns the body for `h` seconds (or what is left of the fall); true once it lies still.
    pub(crate) fn advance(&mut self, s: &mut BodyState, h: f64) -> bool {
        let dt = h.min(self.remaining);
        self.remaining -= dt;
        s.velocity = Vector3::zeros();
        s.attitude = UnitQuaternion::from_axis_angle(&self.axis, self.rate * dt) * s.attitude;
        let done = self.remaining <= 0.0;
        // The gyros see the fall while it lasts.
        s.rate = if done {
            Vector3::zeros()
        } else {
            s.attitude.inverse() * (self.axis.into_inner() * self.rate)
        };
        done
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn falling(descent: f64, roll: f64) -> BodyState {
        let mut s = BodyState::at_rest(Vector3::new(0.0, 0.0, 0.001), 0.4);
        s.velocity = Vector3::new(1.0, 0.0, descent);
        s.attitude = UnitQuaternion::from_euler_angles(roll, 0.0, 0.4);
        s
    }

    const GEAR: LandingGear = LandingGear {
        max_descent_speed: 3.0,
        tip_over_angle: std::f64::consts::FRAC_PI_4,
    };

    #[test]
    fn the_gear_takes_what_is_within_both_limits_and_nothing_more() {
        let cases = [
            (2.99, 0.0, None),
            (3.01, 0.0, Some(WreckCause::HitTooHard)),
            (0.5, 0.78, None),
            (0.5, 0.79, Some(WreckCause::TippedOver)),
            (5.0, 1.2, Some(WreckCause::HitTooHard)),
        ];
        for (descent, roll, cause) in cases {
            let mut s = falling(descent, roll);
            let td = touch_down(&mut s).expect("a touchdown");
            assert_eq!(td.descent_speed, descent);
            assert!((td.speed - (descent * descent + 1.0).sqrt()).abs() < 1e-12);
            assert!((td.tilt - roll).abs() < 1e-9, "{td:?}");
            assert_eq!(s.velocity, Vector3::zeros());
            assert_eq!(s.position.z, GROUND_DOWN_M);
            assert_eq!(GEAR.wreck(&td).map(|w| w.cause), cause, "{descent} {roll}");
        }
    }

    #[test]
    fn moving_up_or_above_the_ground_is_no_touchdown() {
        let mut s = falling(-1.0, 0.0);
        assert_eq!(touch_down(&mut s), None);
        let mut s = falling(2.0, 0.0);
        s.position.z = -0.01;
        assert_eq!(touch_down(&mut s), None);
    }

    #[test]
    fn a_wreck_falls_onto_its_side_in_the_direction_it_leans_keeping_its_heading() {
        for roll in [0.0, 0.3, -0.6] {
            let mut s = falling(10.0, roll);
            touch_down(&mut s);
            let mut tip = TipOver::from(&s.attitude).expect("falls over");
            let mut t = 0.0;
            while !tip.advance(&mut s, 1e-3) {
                t += 1e-3;
                assert!(s.rate.norm() > 0.0, "the gyros see it");
            }
            assert!((t - TIP_OVER_S).abs() < 2e-3, "{t}");
            assert_eq!(s.rate, Vector3::zeros());
            assert!((tilt_of(&s.attitude) - REST_TILT).abs() < 1e-9);
            let (r, p, y) = s.attitude.euler_angles();
            let side = if roll < 0.0 { -1.0 } else { 1.0 };
            assert!((r - side * REST_TILT).abs() < 1e-6, "roll {r}");
            assert!(p.abs() < 1e-6 && (y - 0.4).abs() < 1e-6, "{p} {y}");
        }
        let upside_down = UnitQuaternion::from_euler_angles(2.5, 0.0, 0.0);
        assert_eq!(TipOver::from(&upside_down), None, "lies as it fell");
    }
}
