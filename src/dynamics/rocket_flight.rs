//! The rocket after it leaves the tube: a ballistic point mass (gravity, optional quadratic
//! drag) flown until it reaches a building's facade, the ground, or a time limit; and the score
//! against a window in that facade. Pure and deterministic.

use nalgebra::Vector3;

/// Where the rocket went: a word of the house's vocabulary (the debrief and the sweeps score
/// with it), re-exported here for the physics' callers.
pub use crate::vocab::Outcome;

/// A vertical wall with a rectangular window, in NED.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Facade {
    /// Any point of the wall, m.
    pub point: Vector3<f64>,
    /// Unit normal pointing out of the building, towards where the vehicle is (horizontal).
    pub normal: Vector3<f64>,
    /// Centre of the window (on the wall), m.
    pub window_centre: Vector3<f64>,
    /// Window width (horizontal, along the wall) and height, m.
    pub window_width: f64,
    pub window_height: f64,
}

/// The rocket at the muzzle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shot {
    /// NED, m.
    pub position: Vector3<f64>,
    /// NED, m/s.
    pub velocity: Vector3<f64>,
    /// Quadratic drag per unit mass, k/m in a = −(k/m)|v|v, 1/m (0: none).
    pub drag_per_mass: f64,
    /// m/s², down.
    pub gravity: f64,
    /// The wind the rocket flies through (held over its short flight), NED m/s: drag acts on
    /// the velocity relative to the air.
    pub wind: Vector3<f64>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact {
    pub outcome: Outcome,
    /// Where it ended (on the wall, on the ground, or where it was at the time limit), NED, m.
    pub point: Vector3<f64>,
    /// Flight time, s.
    pub time: f64,
    /// Distance from the window's centre, in the wall's plane where it reached it, m.
    pub miss_distance: Option<f64>,
}

/// Integration step, s (the crossing itself is interpolated, so this only bounds drag error).
const STEP: f64 = 1e-3;
/// A rocket still flying after this long has missed, s.
const MAX_FLIGHT: f64 = 30.0;

fn accel(v: &Vector3<f64>, shot: &Shot) -> Vector3<f64> {
    let air = v - shot.wind;
    Vector3::new(0.0, 0.0, shot.gravity) - air * (shot.drag_per_mass * air.norm())
}

/// One RK4 step of `STEP` on (position, velocity).
fn rk4(p: &Vector3<f64>, v: &Vector3<f64>, shot: &Shot) -> (Vector3<f64>, Vector3<f64>) {
    let k1v = accel(v, shot);
    let k1p = *v;
    let k2v = accel(&(v + k1v * (STEP / 2.0)), shot);
    let k2p = v + k1v * (STEP / 2.0);
    let k3v = accel(&(v + k2v * (STEP / 2.0)), shot);
    let k3p = v + k2v * (STEP / 2.0);
    let k4v = accel(&(v + k3v * STEP), shot);
    let k4p = v + k3v * STEP;
    (
        p + (k1p + (k2p + k3p) * 2.0 + k4p) * (STEP / 6.0),
        v + (k1v + (k2v + k3v) * 2.0 + k4v) * (STEP / 6.0),
    )
}

/// The same flight as [`fly`] computes, sampled every `every_s` (a whole number of its 1 ms
/// steps, at least one) from the muzzle until `until_s`, the ground or the time limit:
/// (time since the muzzle s, position NED m, velocity NED m/s). For logs and plots.
pub fn sample_flight(
    shot: &Shot,
    until_s: f64,
    every_s: f64,
) -> Vec<(f64, Vector3<f64>, Vector3<f64>)> {
    let every = ((every_s / STEP).round() as usize).max(1);
    let end = until_s.min(MAX_FLIGHT);
    let (mut p, mut v) = (shot.position, shot.velocity);
    let mut samples = vec![(0.0, p, v)];
    let mut step = 0usize;
    while (step as f64 + 1.0) * STEP <= end + 1e-12 && p.z < 0.0 {
        (p, v) = rk4(&p, &v, shot);
        step += 1;
        if step.is_multiple_of(every) && p.z < 0.0 {
            samples.push((step as f64 * STEP, p, v));
        }
    }
    samples
}

/// Signed distance of `p` in front of the wall (positive on the vehicle's side).
fn in_front(facade: &Facade, p: &Vector3<f64>) -> f64 {
    (p - facade.point).dot(&facade.normal)
}

/// How one integration step ended the flight, if it did: the fraction of the step at which.
#[derive(Clone, Copy, Debug)]
enum StepEnd {
    Wall(f64),
    Ground(f64),
}

/// One integration step of a flight: from `from` at `start` to `to` one `STEP` later.
#[derive(Clone, Copy, Debug)]
struct Segment {
    start: f64,
    from: Vector3<f64>,
    to: Vector3<f64>,
    from_velocity: Vector3<f64>,
    to_velocity: Vector3<f64>,
    end: Option<StepEnd>,
}

/// The flight step by step, ending with the step that reaches the wall or the ground, or at
/// `MAX_FLIGHT`. `fly` and `in_flight` both walk it, so the rocket drawn in flight is the one
/// the scorer flew.
struct Flight<'a> {
    shot: &'a Shot,
    facade: &'a Facade,
    p: Vector3<f64>,
    v: Vector3<f64>,
    t: f64,
    ended: bool,
}

impl<'a> Flight<'a> {
    fn new(shot: &'a Shot, facade: &'a Facade) -> Self {
        Self {
            shot,
            facade,
            p: shot.position,
            v: shot.velocity,
            t: 0.0,
            ended: false,
        }
    }
}

impl Iterator for Flight<'_> {
    type Item = Segment;

    fn next(&mut self) -> Option<Segment> {
        if self.ended || self.t >= MAX_FLIGHT {
            return None;
        }
        let (p, v, shot) = (self.p, self.v, self.shot);
        let (p_next, v_next) = rk4(&p, &v, shot);
        let (d0, d1) = (in_front(self.facade, &p), in_front(self.facade, &p_next));
        let end = if d0 > 0.0 && d1 <= 0.0 {
            // Crossed the wall within this step.
            Some(StepEnd::Wall(d0 / (d0 - d1)))
        } else if p_next.z >= 0.0 {
            Some(StepEnd::Ground(if p_next.z > p.z {
                -p.z / (p_next.z - p.z)
            } else {
                1.0
            }))
        } else {
            None
        };
        let segment = Segment {
            start: self.t,
            from: p,
            to: p_next,
            from_velocity: v,
            to_velocity: v_next,
            end,
        };
        self.ended = end.is_some();
        self.p = p_next;
        self.v = v_next;
        self.t += STEP;
        Some(segment)
    }
}

/// Flies `shot` until it meets `facade` or the ground (z = 0).
pub fn fly(shot: &Shot, facade: &Facade) -> Impact {
    let (mut point, mut time) = (shot.position, 0.0);
    for s in Flight::new(shot, facade) {
        match s.end {
            // Interpolated to the crossing.
            Some(StepEnd::Wall(f)) => {
                return score(facade, s.from + (s.to - s.from) * f, s.start + STEP * f);
            }
            Some(StepEnd::Ground(f)) => {
                return Impact {
                    outcome: Outcome::HitGround,
                    point: s.from + (s.to - s.from) * f,
                    time: s.start + STEP * f,
                    miss_distance: None,
                };
            }
            None => (point, time) = (s.to, s.start + STEP),
        }
    }
    Impact {
        outcome: Outcome::Missed,
        point,
        time,
        miss_distance: None,
    }
}

fn score(facade: &Facade, hit: Vector3<f64>, time: f64) -> Impact {
    let along = Vector3::z().cross(&facade.normal).normalize(); // horizontal, in the wall
    let off = hit - facade.window_centre;
    let (u, w) = (off.dot(&along), off.z);
    let inside = u.abs() <= facade.window_width / 2.0 && w.abs() <= facade.window_height / 2.0;
    Impact {
        outcome: if inside {
            Outcome::ThroughWindow
        } else {
            Outcome::HitWall
        },
        point: hit,
        time,
        miss_distance: Some((u * u + w * w).sqrt()),
    }
}

/// Where a rocket is at one moment of its flight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InFlight {
    /// NED, m.
    pub position: Vector3<f64>,
    /// NED, m/s.
    pub velocity: Vector3<f64>,
}

/// The rocket of `shot` at `t` seconds after it left the muzzle, along the very integration
/// `fly` scores (linear between its steps); None before launch and once it has reached the
/// wall or the ground or flown `MAX_FLIGHT`. For drawing it (the camera); costs t / 1 ms steps.
pub fn in_flight(shot: &Shot, facade: &Facade, t: f64) -> Option<InFlight> {
    if t.is_nan() || t < 0.0 {
        return None;
    }
    for s in Flight::new(shot, facade) {
        let f = (t - s.start) / STEP;
        let ends_at = match s.end {
            Some(StepEnd::Wall(e) | StepEnd::Ground(e)) => e,
            None => 1.0,
        };
        if f <= ends_at {
            return Some(InFlight {
                position: s.from + (s.to - s.from) * f,
                velocity: s.from_velocity + (s.to_velocity - s.from_velocity) * f,
            });
        }
        if s.end.is_some() {
            return None;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wall 3 m north of the origin facing south, window 1.2 m × 1.0 m centred at 32 m up.
    fn wall() -> Facade {
        Facade {
            point: Vector3::new(3.0, 0.0, 0.0),
            normal: Vector3::new(-1.0, 0.0, 0.0),
            window_centre: Vector3::new(3.0, 0.0, -32.0),
            window_width: 1.2,
            window_height: 1.0,
        }
    }

    #[test]
    fn sampled_flight_follows_the_parabola_up_to_the_wall() {
        let shot = Shot {
            position: Vector3::new(-27.0, 0.0, -32.0),
            velocity: Vector3::new(30.0, 0.0, 0.0),
            drag_per_mass: 0.0,
            wind: Vector3::zeros(),
            gravity: 9.80665,
        };
        let hit = fly(&shot, &wall());
        let samples = sample_flight(&shot, hit.time, 0.02);
        // 1 s to the wall: the muzzle and a sample every 20 ms up to it.
        assert_eq!(samples.len(), 51, "{}", samples.len());
        for (t, p, v) in &samples {
            assert!((p.x - (-27.0 + 30.0 * t)).abs() < 1e-9, "{t}: {p}");
            assert!(
                (p.z - (-32.0 + 0.5 * 9.80665 * t * t)).abs() < 1e-9,
                "{t}: {p}"
            );
            assert!((v.z - 9.80665 * t).abs() < 1e-9);
        }
        assert!(samples.last().unwrap().0 <= hit.time + 1e-9);
    }

    #[test]
    fn level_shot_without_drag_matches_the_parabola() {
        let shot = Shot {
            position: Vector3::new(0.0, 0.0, -32.0),
            velocity: Vector3::new(30.0, 0.0, 0.0),
            drag_per_mass: 0.0,
            wind: Vector3::zeros(),
            gravity: 9.80665,
        };
        let hit = fly(&shot, &wall());
        let t = 3.0 / 30.0;
        assert!((hit.time - t).abs() < 1e-9, "{}", hit.time);
        let drop = 0.5 * 9.80665 * t * t;
        assert!((hit.point.z - (-32.0 + drop)).abs() < 1e-6, "{}", hit.point);
        assert_eq!(hit.outcome, Outcome::ThroughWindow);
        assert!((hit.miss_distance.unwrap() - drop).abs() < 1e-6);
    }

    #[test]
    fn misses_are_scored() {
        let aimed = |vy: f64, vz: f64| Shot {
            position: Vector3::new(0.0, 0.0, -32.0),
            velocity: Vector3::new(30.0, vy, vz),
            drag_per_mass: 0.0,
            wind: Vector3::zeros(),
            gravity: 9.80665,
        };
        let beside = fly(&aimed(9.0, 0.0), &wall()); // 0.9 m to the side at the wall
        assert_eq!(beside.outcome, Outcome::HitWall);
        assert!(
            (beside.miss_distance.unwrap() - 0.9).abs() < 0.01,
            "{:?}",
            beside.miss_distance
        );
        let away = fly(
            &aimed(0.0, 0.0).with_velocity(Vector3::new(-30.0, 0.0, -5.0)),
            &wall(),
        );
        assert_eq!(away.outcome, Outcome::HitGround);
        // Drag slows it: it arrives later and lower than without.
        let mut dragged = aimed(0.0, 0.0);
        dragged.drag_per_mass = 0.05;
        let (a, b) = (fly(&aimed(0.0, 0.0), &wall()), fly(&dragged, &wall()));
        assert!(b.time > a.time && b.point.z > a.point.z);
    }

    impl Shot {
        fn with_velocity(mut self, v: Vector3<f64>) -> Self {
            self.velocity = v;
            self
        }
    }
}
