//! The plant against the paper's equations (transcribed here in the paper's z-up frames) and
//! against conservation laws.

mod common;

use common::{Rng, published};
use firedrone_sitl::control::{Setpoint, YawTarget};
use firedrone_sitl::dynamics::{BodyState, ExternalWrench, Plant, rotor_wrench};
use firedrone_sitl::frames::{paper_body_from_frd, paper_euler_from_attitude, paper_from_ned};
use firedrone_sitl::sim::World;
use nalgebra::{UnitQuaternion, Vector3, Vector4};

const G: f64 = 9.80665;

fn plant_at(state: BodyState) -> Plant {
    let c = published();
    Plant::new(c.airframe, c.environment, state)
}

fn flying(position: Vector3<f64>, rate: Vector3<f64>, rotor: Vector4<f64>) -> BodyState {
    BodyState {
        position,
        velocity: Vector3::zeros(),
        attitude: UnitQuaternion::identity(),
        rate,
        rotor_speed: rotor,
    }
}

#[test]
fn hover_speed_and_zero_acceleration() {
    let c = published();
    let w_h = c.airframe.hover_omega(c.environment.gravity);
    assert!((w_h - 125.1).abs() < 0.05, "ω_h = {w_h}");
    let expected = (7.34 * G / (4.0 * 1.15e-3)).sqrt();
    assert!((w_h - expected).abs() < 1e-12);
    let rotors = Vector4::repeat(w_h);
    let plant = plant_at(flying(
        Vector3::new(0.0, 0.0, -10.0),
        Vector3::zeros(),
        rotors,
    ));
    let a = plant.accelerations(&rotors, &ExternalWrench::default());
    assert!(a.linear_ned.norm() < 1e-9, "{}", a.linear_ned);
    assert!(a.angular_frd.norm() < 1e-9, "{}", a.angular_frd);
}

/// Eq 7 as printed (paper frames): U1..U4 from rotor speeds.
fn eq7(ct: f64, cq: f64, l: f64, w: &Vector4<f64>) -> [f64; 4] {
    let s = w.map(|x| x * x);
    let a = l * std::f64::consts::FRAC_1_SQRT_2;
    [
        ct * (s[0] + s[1] + s[2] + s[3]),
        ct * a * (-s[0] + s[1] + s[2] - s[3]),
        ct * a * (-s[0] - s[1] + s[2] + s[3]),
        cq * (-s[0] + s[1] - s[2] + s[3]),
    ]
}

#[test]
fn mixer_matches_eq7_and_allocation_round_trips() {
    let c = published();
    let af = c.airframe;
    let mut rng = Rng(7);
    let allocator = firedrone_sitl::control::Allocator::new(&af, 0.0);
    for _ in 0..100 {
        let w = Vector4::from_fn(|_, _| rng.range(60.0, 170.0));
        let u = eq7(af.thrust_coefficient, af.torque_coefficient, 0.35, &w);
        let (force, torque) = rotor_wrench(&af, &w);
        let force_paper = paper_body_from_frd(force);
        let torque_paper = paper_body_from_frd(torque);
        assert!((force_paper - Vector3::new(0.0, 0.0, u[0])).norm() < 1e-9 * u[0]);
        let want = Vector3::new(u[1], u[2], u[3]);
        assert!(
            (torque_paper - want).norm() < 1e-12,
            "{torque_paper} vs {want}"
        );
        // The matrix form the plant integrates with is the same map.
        let b = af.effectiveness() * w.map(|x| x * x);
        assert!(
            (b[0] - u[0]).abs() < 1e-9 && (Vector3::new(b[1], b[2], b[3]) - torque).norm() < 1e-12
        );
        // Allocation inverts eq 7 exactly when nothing saturates.
        let alloc = allocator.allocate(u[0], torque);
        assert!(
            (alloc.rotor_speed - w).norm() < 1e-9,
            "{} vs {}",
            alloc.rotor_speed,
            w
        );
    }
}

/// Eq 14, eq 23 and the corrected eq 17/22 (errata 3 and 6) agree with the model along a
/// random closed-loop manoeuvre.
#[test]
fn paper_equations_agree_along_a_random_manoeuvre() {
    let c = published();
    let af = c.airframe;
    let (ixx, iyy, izz) = (af.inertia[(0, 0)], af.inertia[(1, 1)], af.inertia[(2, 2)]);
    let mut world = World::new(c, BodyState::at_rest(Vector3::zeros(), 0.0));
    world.arm();
    let mut rng = Rng(42);
    let mut checked = 0;
    let mut max_tilt: f64 = 0.0;
    for leg in 0..12 {
        let target = Vector3::new(
            rng.range(-15.0, 15.0),
            rng.range(-15.0, 15.0),
            -rng.range(5.0, 30.0),
        );
        world.set_setpoint(Setpoint::Position {
            position: target,
            velocity: Vector3::zeros(),
            yaw: YawTarget::Heading(rng.range(-3.0, 3.0)),
        });
        for _ in 0..40 {
            world.run_for(100_000);
            let s = *world.plant().state();
            if s.position.z > -1.0 {
                continue; // on or near the ground: contact forces are not in the paper's equations
            }
            let a = world
                .plant()
                .accelerations(&s.rotor_speed, &ExternalWrench::default());
            let e = paper_euler_from_attitude(&s.attitude);
            let (ph, th, ps) = (e.roll, e.pitch, e.yaw);
            max_tilt = max_tilt.max(ph.abs()).max(th.abs());
            let u = eq7(
                af.thrust_coefficient,
                af.torque_coefficient,
                0.35,
                &s.rotor_speed,
            );
            let m = af.mass;
            // Eq 14 (inertial frame, z up).
            let eq14 = Vector3::new(
                u[0] / m * (ph.sin() * ps.sin() + ph.cos() * ps.cos() * th.sin()),
                u[0] / m * (ph.cos() * ps.sin() * th.sin() - ps.cos() * ph.sin()),
                -G + u[0] / m * ph.cos() * th.cos(),
            );
            let model = paper_from_ned(a.linear_ned);
            assert!(
                (model - eq14).norm() < 1e-9,
                "leg {leg}: eq14 {eq14} vs model {model}"
            );
            // Eq 23 (body frame, F_ms = 0).
            let vb = paper_body_from_frd(s.attitude.inverse() * s.velocity);
            let w = paper_body_from_frd(s.rate);
            let (uu, vv, ww) = (vb.x, vb.y, vb.z);
            let (p, q, r) = (w.x, w.y, w.z);
            let eq23 = Vector3::new(
                G * th.sin() - q * ww + r * vv,
                -G * ph.sin() * th.cos() - r * uu + p * ww,
                -G * ph.cos() * th.cos() + u[0] / m - p * vv + q * uu,
            );
            let body_accel_frd = s.attitude.inverse() * a.linear_ned
                - s.rate.cross(&(s.attitude.inverse() * s.velocity));
            let model23 = paper_body_from_frd(body_accel_frd);
            assert!(
                (model23 - eq23).norm() < 1e-9,
                "leg {leg}: eq23 {eq23} vs model {model23}"
            );
            // Eq 17/22, corrected: q̇ has p·r (erratum 3) and the gyroscopic signs of erratum 6.
            let wr = s.rotor_speed[0] - s.rotor_speed[1] + s.rotor_speed[2] - s.rotor_speed[3];
            let jr = af.rotor_inertia;
            let eq17 = Vector3::new(
                (iyy - izz) / ixx * q * r - jr * wr * q / ixx + u[1] / ixx,
                (izz - ixx) / iyy * p * r + jr * wr * p / iyy + u[2] / iyy,
                (ixx - iyy) / izz * p * q + u[3] / izz,
            );
            let model17 = paper_body_from_frd(a.angular_frd);
            assert!(
                (model17 - eq17).norm() < 1e-9,
                "leg {leg}: eq17 {eq17} vs model {model17}"
            );
            checked += 1;
        }
    }
    assert!(checked > 300, "only {checked} samples in flight");
    assert!(
        max_tilt > 0.1,
        "the manoeuvre must tilt the vehicle (max {max_tilt} rad)"
    );
}

#[test]
fn erratum3_pitch_euler_term_uses_p_r() {
    // Pure p and r, rotors stopped: q̇ = (Izz − Ixx)/Iyy · p·r (paper frame), not ·q·r.
    let (p, r) = (0.7, -1.3);
    let rate_frd = firedrone_sitl::frames::frd_from_paper_body(Vector3::new(p, 0.0, r));
    let plant = plant_at(flying(
        Vector3::new(0.0, 0.0, -50.0),
        rate_frd,
        Vector4::zeros(),
    ));
    let a = plant.accelerations(&Vector4::zeros(), &ExternalWrench::default());
    let q_dot = paper_body_from_frd(a.angular_frd).y;
    let want = (0.332 - 0.161) / 0.308 * p * r;
    assert!((q_dot - want).abs() < 1e-12, "q̇ = {q_dot}, want {want}");
    assert!(want.abs() > 0.4, "the test must not be trivially zero");
}

#[test]
fn erratum6_gyroscopic_sign() {
    // Rotors 1 and 3 (counter-clockwise) faster: ω_r > 0. With q ≠ 0 (p = r = 0) the paper-frame
    // ṗ gets −J_r ω_r q / Ixx; with p ≠ 0, q̇ gets +J_r ω_r p / Iyy.
    let c = published();
    let jr = c.airframe.rotor_inertia;
    let rotors = Vector4::new(150.0, 100.0, 150.0, 100.0);
    let wr = 100.0;
    let q = 0.8;
    let rate = firedrone_sitl::frames::frd_from_paper_body(Vector3::new(0.0, q, 0.0));
    let plant = plant_at(flying(Vector3::new(0.0, 0.0, -50.0), rate, rotors));
    let p_dot = paper_body_from_frd(
        plant
            .accelerations(&rotors, &ExternalWrench::default())
            .angular_frd,
    )
    .x;
    let want = -jr * wr * q / 0.161;
    assert!((p_dot - want).abs() < 1e-12, "ṗ = {p_dot}, want {want}");
    let p = 0.8;
    let rate = firedrone_sitl::frames::frd_from_paper_body(Vector3::new(p, 0.0, 0.0));
    let plant = plant_at(flying(Vector3::new(0.0, 0.0, -50.0), rate, rotors));
    let q_dot = paper_body_from_frd(
        plant
            .accelerations(&rotors, &ExternalWrench::default())
            .angular_frd,
    )
    .y;
    let want = jr * wr * p / 0.308;
    assert!((q_dot - want).abs() < 1e-12, "q̇ = {q_dot}, want {want}");
}

#[test]
fn free_fall_matches_half_g_t_squared() {
    let mut plant = plant_at(flying(
        Vector3::new(0.0, 0.0, -2000.0),
        Vector3::zeros(),
        Vector4::zeros(),
    ));
    for _ in 0..10_000 {
        plant.step(1e-3, &Vector4::zeros(), &ExternalWrench::default());
    }
    let t: f64 = 10.0;
    let fallen = plant.state().position.z + 2000.0;
    assert!((fallen - 0.5 * G * t * t).abs() < 1e-9, "fell {fallen} m");
    assert!((plant.state().velocity.z - G * t).abs() < 1e-9);
}

fn tumble(h: f64, seconds: f64) -> BodyState {
    // Near the intermediate axis (Iyy): unstable, the body flips.
    let rate = Vector3::new(0.02, 3.0, 0.02);
    let mut plant = plant_at(flying(
        Vector3::new(0.0, 0.0, -1.0e6),
        rate,
        Vector4::zeros(),
    ));
    let n = (seconds / h).round() as usize;
    for _ in 0..n {
        plant.step(h, &Vector4::zeros(), &ExternalWrench::default());
    }
    *plant.state()
}

#[test]
fn torque_free_tumbling_conserves_energy_and_momentum() {
    let c = published();
    let inertia = c.airframe.inertia;
    let start = Vector3::new(0.02, 3.0, 0.02);
    let energy = |w: &Vector3<f64>| 0.5 * w.dot(&(inertia * w));
    let e0 = energy(&start);
    let l0 = inertia * start; // world frame = body frame at t = 0 (identity attitude)
    let mut plant = plant_at(flying(
        Vector3::new(0.0, 0.0, -1.0e6),
        start,
        Vector4::zeros(),
    ));
    let mut flipped = false;
    for _ in 0..20_000 {
        plant.step(1e-3, &Vector4::zeros(), &ExternalWrench::default());
        let s = plant.state();
        flipped |= s.rate.y < 0.0;
        assert!((s.attitude.quaternion().norm() - 1.0).abs() < 1e-12);
    }
    let s = plant.state();
    let e = energy(&s.rate);
    let l = s.attitude * (inertia * s.rate);
    assert!(flipped, "a spin about the intermediate axis must flip");
    assert!(
        ((e - e0) / e0).abs() < 1e-8,
        "energy drift {}",
        (e - e0) / e0
    );
    assert!(
        (l - l0).norm() / l0.norm() < 1e-8,
        "momentum drift {}",
        (l - l0).norm() / l0.norm()
    );
}

#[test]
fn halving_the_step_cuts_the_error_sixteen_fold() {
    let reference = tumble(1.25e-4, 2.0);
    let err = |h: f64| {
        let s = tumble(h, 2.0);
        (s.attitude.inverse() * reference.attitude).angle() + (s.rate - reference.rate).norm()
    };
    let (e1, e2) = (err(0.01), err(0.005));
    let ratio = e1 / e2;
    assert!(
        (12.0..20.0).contains(&ratio),
        "error ratio {ratio} ({e1} / {e2})"
    );
}

#[test]
fn rests_on_the_ground_without_sinking_or_jitter() {
    let c = published();
    let idle = Vector4::repeat(c.control.limits.omega_spin_armed);
    let mut plant = Plant::new(
        c.airframe,
        c.environment,
        BodyState::at_rest(Vector3::zeros(), 0.3),
    );
    for _ in 0..10_000 {
        plant.step(1e-3, &idle, &ExternalWrench::default());
        let s = plant.state();
        assert_eq!(s.position, Vector3::zeros());
        assert_eq!(s.velocity, Vector3::zeros());
        assert_eq!(s.rate, Vector3::zeros());
    }
}

#[test]
fn lifts_off_when_thrust_exceeds_weight_and_lands_without_bouncing() {
    let c = published();
    let w_h = c.airframe.hover_omega(c.environment.gravity);
    let mut plant = Plant::new(
        c.airframe,
        c.environment,
        BodyState::at_rest(Vector3::zeros(), 0.0),
    );
    // Slightly below the weight: stays.
    for _ in 0..2000 {
        plant.step(
            1e-3,
            &Vector4::repeat(0.99 * w_h),
            &ExternalWrench::default(),
        );
    }
    assert_eq!(plant.state().position.z, 0.0);
    // Above it: climbs.
    for _ in 0..2000 {
        plant.step(
            1e-3,
            &Vector4::repeat(1.05 * w_h),
            &ExternalWrench::default(),
        );
    }
    assert!(
        -plant.state().position.z > 0.1,
        "climbed {} m",
        -plant.state().position.z
    );
    let mut height: f64 = 0.0;
    // Cut the motors: falls, hits the ground, stays on it.
    let mut hit = false;
    for _ in 0..5000 {
        plant.step(1e-3, &Vector4::zeros(), &ExternalWrench::default());
        let s = plant.state();
        assert!(s.position.z <= 0.0, "below the ground: {}", s.position.z);
        height = height.max(-s.position.z);
        if hit {
            assert_eq!(s.position.z, 0.0, "bounced");
            assert_eq!(s.velocity, Vector3::zeros());
        }
        hit |= s.position.z == 0.0;
    }
    assert!(hit);
    let v = plant.last_touchdown_speed().expect("touched down");
    // No faster than a free fall from the top of the hop (the spinning-down rotors brake a
    // little), give or take the one step that ends below the ground (g · 1 ms).
    let free_fall = (2.0 * G * height).sqrt();
    assert!(
        v <= free_fall + G * 1e-3 && v > 0.95 * free_fall,
        "touchdown {v} m/s, free fall from {height} m gives {free_fall}"
    );
}

#[test]
fn quadratic_drag_gives_terminal_speed_and_acts_relative_to_the_wind() {
    let mut c = published();
    let k = 0.5;
    c.airframe.drag_coefficient = k;
    // Free fall with drag: terminal speed sqrt(m g / k).
    let mut plant = Plant::new(
        c.airframe,
        c.environment,
        flying(
            Vector3::new(0.0, 0.0, -1.0e5),
            Vector3::zeros(),
            Vector4::zeros(),
        ),
    );
    for _ in 0..30_000 {
        plant.step(1e-3, &Vector4::zeros(), &ExternalWrench::default());
    }
    let terminal = (7.34 * G / k).sqrt();
    assert!(
        (plant.state().velocity.z - terminal).abs() < 1e-3 * terminal,
        "{} vs {terminal}",
        plant.state().velocity.z
    );
    // Hovering thrust in a 5 m/s east wind: pushed east at k·25/m, nothing else.
    let mut env = c.environment;
    env.wind_ned = Vector3::new(0.0, 5.0, 0.0);
    let w_h = c.airframe.hover_omega(G);
    let rotors = Vector4::repeat(w_h);
    let plant = Plant::new(
        c.airframe,
        env,
        flying(Vector3::new(0.0, 0.0, -10.0), Vector3::zeros(), rotors),
    );
    let a = plant
        .accelerations(&rotors, &ExternalWrench::default())
        .linear_ned;
    assert!(
        (a - Vector3::new(0.0, k * 25.0 / 7.34, 0.0)).norm() < 1e-9,
        "{a}"
    );
    // Default parameters: drag off, the paper's equations hold exactly (tested above).
    assert_eq!(published().airframe.drag_coefficient, 0.0);
}
