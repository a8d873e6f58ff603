//! ArduPilot's JSON physics interface, sans-IO: a test-side ArduPilot (tests/common/ardupilot.rs,
//! written from SIM_JSON.cpp) drives `PhysicsCore` at 400 Hz. Hover, the spin directions, the
//! launcher on outputs 9 and 10, the lockstep (timestamps, repeats, restarts, garbage),
//! determinism, both packet sizes, and the shipped .parm against the parameter registry.
//! Figures are printed (cargo test --test ardupilot_json -- --nocapture).

#[path = "common/ardupilot.rs"]
mod ardupilot;
mod common;

use ardupilot::{ArduPilot, QUAD_X_FACTORS, State, parse_sensors, thrust_to_pwm};
use common::{Rng, real_world, repo_path, window_north};
use firedrone_sitl::ardupilot_json::{Event, PhysicsCore, esc_fraction, esc_pwm, parm};
use firedrone_sitl::dynamics::{BodyState, Facade, Outcome};
use firedrone_sitl::params::VehicleConfig;
use firedrone_sitl::sim::ExternalWorld;
use firedrone_sitl::sim::scenario::Scenario;
use nalgebra::{UnitQuaternion, Vector3, Vector4};

/// The vehicle hovering at `position` (NED), facing `heading`, rotors at `omega`.
fn hovering(position: Vector3<f64>, heading: f64, omega: f64) -> BodyState {
    BodyState {
        position,
        velocity: Vector3::zeros(),
        attitude: UnitQuaternion::from_euler_angles(0.0, 0.0, heading),
        rate: Vector3::zeros(),
        rotor_speed: Vector4::repeat(omega),
    }
}

/// The PWM that holds a rotor at the paper's hover speed, rounded to the µs a packet carries.
fn hover_pwm(c: &VehicleConfig) -> u16 {
    let omega_h = c.airframe.hover_omega(c.environment.gravity);
    esc_pwm(omega_h / c.airframe.omega_max).round() as u16
}

/// A core whose vehicle hovers at `position` on the hover PWM's rotor speed.
fn core_hovering(
    c: VehicleConfig,
    position: Vector3<f64>,
    heading: f64,
    facade: Option<Facade>,
) -> PhysicsCore {
    let omega = esc_fraction(hover_pwm(&c)) * c.airframe.omega_max;
    PhysicsCore::new(ExternalWorld::new(
        c,
        hovering(position, heading, omega),
        facade,
    ))
}

/// The vehicle hovering `height` m above home facing north, and an ArduPilot sending the hover
/// PWM.
fn hover_at(height: f64) -> (VehicleConfig, PhysicsCore, ArduPilot) {
    let c = real_world();
    let core = core_hovering(c, Vector3::new(0.0, 0.0, -height), 0.0, None);
    let mut ap = ArduPilot::new();
    set_motors(&mut ap, [hover_pwm(&c); 4]);
    (c, core, ap)
}

/// One frame: ArduPilot's packet in, the reply checked for form and parsed as ArduPilot does.
fn exchange(ap: &mut ArduPilot, core: &mut PhysicsCore) -> (State, String) {
    let reply = core.handle(&ap.packet()).expect("a servo packet").to_vec();
    let text = String::from_utf8(reply.clone()).expect("ASCII");
    let state = ap.receive(&reply).expect("ArduPilot accepts the reply");
    (state, text)
}

fn run(ap: &mut ArduPilot, core: &mut PhysicsCore, frames: usize) -> State {
    let mut last = None;
    for _ in 0..frames {
        last = Some(exchange(ap, core).0);
    }
    last.expect("at least one frame")
}

/// The reply's timestamp as sent, µs (exact: six decimals).
fn timestamp_us(reply: &str) -> u64 {
    let v = reply.split("\"timestamp\":").nth(1).unwrap();
    let v = &v[..v.find(',').unwrap()];
    let (s, us) = v.split_once('.').unwrap();
    assert_eq!(us.len(), 6, "{v}");
    s.parse::<u64>().unwrap() * 1_000_000 + us.parse::<u64>().unwrap()
}

fn set_motors(ap: &mut ArduPilot, pwm: [u16; 4]) {
    ap.pwm[..4].copy_from_slice(&pwm);
}

/// Hover PWM plus `delta` µs on the outputs whose ArduCopter factor (`pick`) is positive, less
/// on the others: what ArduCopter's mixer does for a positive roll, pitch or yaw demand.
fn differential(hover: u16, delta: u16, pick: impl Fn((f64, f64, f64)) -> f64) -> [u16; 4] {
    QUAD_X_FACTORS.map(|f| {
        if pick(f) > 0.0 {
            hover + delta
        } else {
            hover - delta
        }
    })
}

#[test]
fn the_rangefinder_sees_the_facade_along_the_boresight_only() {
    let c = real_world();
    let at = |heading_deg: f64| {
        let s = BodyState::at_rest(Vector3::new(0.0, 0.0, -10.0), heading_deg.to_radians());
        ExternalWorld::new(c, s, Some(window_north(3.0, 10.0))).boresight_range()
    };
    assert!((at(0.0).unwrap() - 3.0).abs() < 1e-12);
    assert!((at(60.0).unwrap() - 6.0).abs() < 1e-9, "3 m / cos 60°");
    assert_eq!(at(180.0), None, "facing away");
    assert_eq!(at(90.0), None, "parallel");
    let nothing = ExternalWorld::new(c, BodyState::at_rest(Vector3::zeros(), 0.0), None);
    assert_eq!(nothing.boresight_range(), None);
}

#[test]
fn the_magazine_empties_and_a_reset_refills_it() {
    let c = real_world();
    let s = BodyState::at_rest(Vector3::new(0.0, 0.0, -10.0), 0.0);
    let mut w = ExternalWorld::new(c, s, Some(window_north(3.0, 10.0)));
    assert_eq!(w.loaded(), 1);
    let first = w.fire();
    let round = first.result.expect("a round is loaded");
    assert_eq!((first.seq, round.round), (1, 1));
    assert!(round.impact.is_some(), "scored against the wall");
    assert!(
        (w.world().plant().airframe().mass - (c.airframe.mass - c.rocket.rocket.mass)).abs()
            < 1e-12
    );
    let second = w.fire();
    assert_eq!(second.seq, 2);
    assert_eq!(second.result, Err("Fire: magazine empty".into()));
    w.reset();
    assert_eq!(w.loaded(), 1);
    assert_eq!(w.time().as_micros(), 0);
    assert_eq!(w.world().plant().airframe().mass, c.airframe.mass);
    assert_eq!(
        w.fire().result.unwrap().round,
        2,
        "rounds keep their numbers"
    );
}

#[test]
fn replies_are_compact_json_that_arducopters_parser_reads() {
    let (_, mut core, mut ap) = hover_at(10.0);
    let (state, text) = exchange(&mut ap, &mut core);
    assert!(text.starts_with("\n{") && text.ends_with("}\n"), "{text:?}");
    assert!(
        !text.contains(": ") && !text.contains(" :"),
        "nothing around a colon: {text}"
    );
    let json: serde_json::Value = serde_json::from_str(text.trim()).expect("valid JSON");
    let keys = [
        "timestamp",
        "imu",
        "gyro",
        "accel_body",
        "position",
        "velocity",
        "quaternion",
        "rng_1",
    ];
    for k in keys {
        assert_eq!(text.matches(&format!("\"{k}\":")).count(), 1, "{k} once");
        for other in keys.iter().filter(|o| **o != k) {
            assert!(
                !other.contains(k),
                "{k} inside {other}: strstr would find the wrong one"
            );
        }
    }
    // ArduPilot's other keys must not be found in ours by its substring search.
    for absent in [
        "attitude",
        "latitude",
        "altitude",
        "velocity_wind",
        "windvane",
        "airspeed",
        "\"rc\"",
        "battery",
        "no_time_sync",
        "no_lockstep",
    ] {
        assert!(!text.contains(absent), "{absent} in {text}");
    }
    assert_eq!(json["imu"]["gyro"].as_array().unwrap().len(), 3);
    assert_eq!(json["quaternion"].as_array().unwrap().len(), 4);
    // At rest in the sense of an IMU: the specific force is −g along body z (hovering, the
    // rotors carry the weight).
    assert!(
        (state.accel_body[2] + 9.80665).abs() < 0.02,
        "{:?}",
        state.accel_body
    );
    assert_eq!(state.quaternion, [1.0, 0.0, 0.0, 0.0]);
    assert_eq!(state.position, [0.0, 0.0, -10.0]);
    assert_eq!(state.rng_1, Some(10_000.0), "no facade: out of range high");
    // A space after a colon is exactly what ArduPilot's parser cannot read.
    assert!(parse_sensors(&text.trim().replace("\"gyro\":", "\"gyro\": ")).is_none());
}

#[test]
fn at_rest_on_the_ground_the_imu_reads_minus_g() {
    let c = real_world();
    let start = BodyState::at_rest(Vector3::zeros(), 0.3);
    let mut core = PhysicsCore::new(ExternalWorld::new(c, start, None));
    let mut ap = ArduPilot::new(); // every output at 1000 µs: disarmed
    let s = run(&mut ap, &mut core, 400);
    assert_eq!(
        s.accel_body.map(|a| (a * 1e4).round() / 1e4),
        [0.0, 0.0, -9.8067]
    );
    assert_eq!(s.position, [0.0, 0.0, 0.0]);
    assert!((s.yaw() - 0.3).abs() < 1e-6);
}

#[test]
fn the_hover_pwm_from_the_papers_thrust_holds_altitude() {
    let c = real_world();
    let pwm = hover_pwm(&c);
    // ω_h = sqrt(m g / 4 c_t) = 125.09 rad/s of ω_max 177: 1706.7 µs, sent as 1707.
    assert_eq!(pwm, 1707);
    let (_, mut core, mut ap) = hover_at(20.0);
    let seconds = 10.0;
    let s = run(&mut ap, &mut core, (seconds * 400.0) as usize);
    // The 0.3 µs of rounding leaves a thrust surplus: (ω/ω_h)² − 1 of the weight.
    let omega = esc_fraction(pwm) * c.airframe.omega_max;
    let surplus = (omega / c.airframe.hover_omega(c.environment.gravity)).powi(2) - 1.0;
    let predicted = 0.5 * c.environment.gravity * surplus * seconds * seconds;
    let climb = -(s.position[2] + 20.0);
    println!(
        "hover at {pwm} us for {seconds} s: climbed {climb:.4} m (predicted {predicted:.4} m from a \
         {:.3} % thrust surplus), horizontal drift {:.2e} m",
        surplus * 100.0,
        s.position[0].hypot(s.position[1])
    );
    assert!((climb - predicted).abs() < 0.01, "{climb} vs {predicted}");
    assert!(climb.abs() < 0.5);
    assert!(s.position[0].hypot(s.position[1]) < 1e-6);
    assert!(s.roll().abs() < 1e-9 && s.pitch().abs() < 1e-9);
    assert!(s.gyro.iter().all(|g| g.abs() < 1e-6), "{:?}", s.gyro);
}

#[test]
fn roll_pitch_and_yaw_differentials_turn_the_right_way_in_ned() {
    let c = real_world();
    let hover = hover_pwm(&c);
    let start = || core_hovering(c, Vector3::new(0.0, 0.0, -20.0), 0.0, None);
    let fly = |pwm: [u16; 4], frames: usize| {
        let mut core = start();
        let mut ap = ArduPilot::new();
        set_motors(&mut ap, pwm);
        run(&mut ap, &mut core, frames)
    };
    let omega = |p: u16| esc_fraction(p) * c.airframe.omega_max;
    let (fast, slow) = (omega(hover + 20), omega(hover - 20));
    let lever = c.airframe.motors[0].position_frd.y.abs();
    let inertia = c.airframe.inertia.diagonal();
    let tau = c.airframe.motor_time_constant;
    // Roll right: ArduCopter speeds up its left motors (outputs 2 and 3).
    let roll = fly(differential(hover, 20, |f| f.0), 80);
    let alpha =
        2.0 * lever * c.airframe.thrust_coefficient * (fast * fast - slow * slow) / inertia.x;
    let want = alpha * (0.2 - tau);
    println!(
        "roll: p = {:.3} rad/s after 0.2 s (about {want:.3}), roll {:.2} deg",
        roll.gyro[0],
        roll.roll().to_degrees()
    );
    assert!(
        roll.gyro[0] > 0.0 && roll.roll() > 0.0,
        "right wing down: {roll:?}"
    );
    assert!((f64::from(roll.gyro[0]) - want).abs() < 0.15 * want);
    assert!(
        roll.gyro[1].abs() < 1e-3 && roll.gyro[2].abs() < 1e-3,
        "{:?}",
        roll.gyro
    );
    let drifting = fly(differential(hover, 20, |f| f.0), 240);
    assert!(
        drifting.velocity[1] > 0.0,
        "tilted right it drifts east: {:?}",
        drifting.velocity
    );
    // Pitch up: the front motors (outputs 1 and 3).
    let pitch = fly(differential(hover, 20, |f| f.1), 80);
    assert!(
        pitch.gyro[1] > 0.0 && pitch.pitch() > 0.0,
        "nose up: {pitch:?}"
    );
    assert!(pitch.gyro[0].abs() < 1e-3 && pitch.gyro[2].abs() < 1e-3);
    let back = fly(differential(hover, 20, |f| f.1), 240);
    assert!(
        back.velocity[0] < 0.0,
        "nose up it drifts back (south): {:?}",
        back.velocity
    );
    // Yaw right (clockwise from above): the counter-clockwise motors (1 and 2) speed up.
    // The published c_q makes it slow: r = 4 c_q (ω₊² − ω₋²)/2 / Izz · (t − τ).
    let (fast, slow) = (omega(hover + 50), omega(hover - 50));
    let yaw = fly(differential(hover, 50, |f| f.2), 800);
    let alpha = 2.0 * c.airframe.torque_coefficient * (fast * fast - slow * slow) / inertia.z;
    let want = alpha * (2.0 - tau);
    println!(
        "yaw: r = {:.5} rad/s after 2 s at +-50 us (predicted {want:.5}), heading {:.3} deg",
        yaw.gyro[2],
        yaw.yaw().to_degrees()
    );
    assert!(yaw.gyro[2] > 0.0 && yaw.yaw() > 0.0, "clockwise: {yaw:?}");
    assert!((f64::from(yaw.gyro[2]) - want).abs() < 0.02 * want);
    assert!(
        yaw.gyro[0].abs() < 1e-5 && yaw.gyro[1].abs() < 1e-5,
        "{:?}",
        yaw.gyro
    );
}

/// The paper's building: a window 3 m west of the launch point, 32 m up.
fn paper_facade() -> Facade {
    let scenario =
        Scenario::load(std::path::Path::new("builtin:params/scenarios/paper.toml")).unwrap();
    scenario
        .facade()
        .expect("the paper's scenario has a window")
}

/// The paper's site: hovering at the launch point (NED (0, 0, −32)), facing the target 3 m west.
fn at_the_window() -> (VehicleConfig, PhysicsCore) {
    let c = real_world();
    let heading = -std::f64::consts::FRAC_PI_2;
    (
        c,
        core_hovering(
            c,
            Vector3::new(0.0, 0.0, -32.0),
            heading,
            Some(paper_facade()),
        ),
    )
}

#[test]
fn the_fire_channel_fires_the_recoil_shows_and_the_shot_is_scored() {
    let (c, mut core) = at_the_window();
    let mut ap = ArduPilot::new();
    set_motors(&mut ap, [hover_pwm(&c); 4]);
    let s = run(&mut ap, &mut core, 40);
    let range = s.rng_1.unwrap();
    println!("rng_1 at the launch point: {range} m");
    assert!((range - 3.0).abs() < 1e-3, "the facade 3 m ahead: {range}");
    // A trigger with the launcher safe does nothing.
    ap.pwm[9] = 1900;
    run(&mut ap, &mut core, 20);
    assert_eq!(core.poll_event(), None);
    // Armed, the trigger released, then pulled: one round.
    ap.pwm[8] = 1900;
    ap.pwm[9] = 1000;
    let before = run(&mut ap, &mut core, 20);
    assert!(
        before.gyro.iter().all(|g| g.abs() < 1e-4),
        "{:?}",
        before.gyro
    );
    ap.pwm[9] = 1900;
    let fire_frame = ap.frame_count;
    let (kick, _) = exchange(&mut ap, &mut core);
    let (after, _) = exchange(&mut ap, &mut core);
    let Some(Event::Fire {
        frame_count,
        session_time,
        attempt,
    }) = core.poll_event()
    else {
        panic!("no fire event")
    };
    assert_eq!(frame_count, fire_frame);
    // No restart yet: the session's clock is the world's.
    assert_eq!(session_time, attempt.time);
    let round = attempt.result.expect("a round was loaded");
    let impact = round.impact.expect("scored against the facade");
    println!(
        "shot: round {}, {:?}, {:.3} m from the window's centre after {:.3} s; recoil: q {:.4} then \
         {:.4} rad/s, accel x {:.2} m/s^2 in the firing frame",
        round.round,
        impact.outcome,
        impact.miss_distance.unwrap(),
        impact.time,
        kick.gyro[1],
        after.gyro[1],
        kick.accel_body[0]
    );
    assert_eq!(impact.outcome, Outcome::ThroughWindow);
    // The launcher sits 0.15 m below the centre of gravity and the round drops ½ g t² on the
    // way: that is the miss.
    let below = c.rocket.rocket.position_frd.z;
    let drop = 0.5 * c.environment.gravity * impact.time.powi(2);
    assert!(
        (impact.miss_distance.unwrap() - (below + drop)).abs() < 0.01,
        "{below} + {drop}"
    );
    assert!(round.speed < 0.01 && round.tilt < 1e-6, "{round:?}");
    // The pulse (M_ms 2 N·m for 5 ms over Iyy 0.308) and the friction push (40 N back).
    assert!(
        kick.gyro[1].abs() > 0.01 && after.gyro[1].abs() > 0.02,
        "{:?} {:?}",
        kick.gyro,
        after.gyro
    );
    assert!(
        kick.accel_body[0] < -3.0,
        "pushed back: {:?}",
        kick.accel_body
    );
    assert_eq!(core.world().loaded(), 0);
    assert!(core.world().world().plant().airframe().mass < c.airframe.mass - 1.0);
    // Held high it does not fire again; released and pulled again the magazine is empty.
    run(&mut ap, &mut core, 10);
    assert_eq!(core.poll_event(), None);
    ap.pwm[9] = 1000;
    run(&mut ap, &mut core, 2);
    ap.pwm[9] = 1900;
    run(&mut ap, &mut core, 1);
    match core.poll_event() {
        Some(Event::Fire { attempt, .. }) => {
            assert_eq!(attempt.seq, 2);
            assert_eq!(attempt.result, Err("Fire: magazine empty".to_string()));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn timestamps_advance_by_exactly_one_frame() {
    let (_, mut core, mut ap) = hover_at(20.0);
    let mut stamps = Vec::new();
    for (rate, frames) in [(400u16, 400), (1200, 1200), (500, 50), (1200, 7)] {
        ap.frame_rate = rate;
        for _ in 0..frames {
            let (state, text) = exchange(&mut ap, &mut core);
            let us = timestamp_us(&text);
            assert_eq!(us, core.world().time().as_micros());
            assert!((state.timestamp_s - us as f64 * 1e-6).abs() < 1e-12);
            stamps.push((rate, us));
        }
    }
    let steps: Vec<(u16, u64)> = stamps
        .windows(2)
        .map(|w| (w[1].0, w[1].1 - w[0].1))
        .collect();
    assert_eq!(stamps[0].1, 2500, "the first frame ends 1/400 s in");
    assert!(steps[..399].iter().all(|&(_, d)| d == 2500));
    assert!(steps[399..1599].iter().all(|&(_, d)| d == 833 || d == 834));
    // 1200 frames at 1200 Hz are exactly one second.
    assert_eq!(stamps[1599].1 - stamps[399].1, 1_000_000);
    assert!(steps[1599..1649].iter().all(|&(_, d)| d == 2000));
    println!(
        "timestamps: 400 frames of 2500 us, 1200 of 833/834 us summing to 1.000000 s, 50 of 2000 us"
    );
}

#[test]
fn repeats_restarts_and_garbage_are_handled() {
    let (c, mut core) = at_the_window();
    let mut ap = ArduPilot::new();
    set_motors(&mut ap, [hover_pwm(&c); 4]);
    ap.pwm[8] = 1900;
    run(&mut ap, &mut core, 50);
    ap.pwm[9] = 1900; // fire, so that the restart has a magazine to refill
    run(&mut ap, &mut core, 50);
    assert!(matches!(core.poll_event(), Some(Event::Fire { .. })));
    assert_eq!(core.world().loaded(), 0);
    // A reply lost: ArduPilot sends the same frame again and gets the same bytes, unstepped.
    let first = core.handle(&ap.packet()).unwrap().to_vec();
    let time = core.world().time();
    let again = core.handle(&ap.packet()).unwrap().to_vec();
    assert_eq!(first, again);
    assert_eq!(core.world().time(), time);
    assert_eq!(core.stats().repeats, 1);
    ap.receive(&again).unwrap();
    // Garbage: each refused with its reason, nothing stepped, the last reply kept.
    let valid = ap.packet();
    let mut magic32_short = valid.clone();
    magic32_short[..2].copy_from_slice(&ardupilot::MAGIC_32.to_le_bytes());
    let mut zero_rate = valid.clone();
    zero_rate[2..4].fill(0);
    let mut long = valid.clone();
    long.push(0);
    let garbage: Vec<Vec<u8>> = vec![
        vec![],
        vec![0x1a],
        valid[..7].to_vec(),
        valid[..39].to_vec(),
        long,
        magic32_short,
        zero_rate,
        b"hello, physics".to_vec(),
        vec![0xff; 65_507],
    ];
    let before = core.last_reply().unwrap().to_vec();
    for g in &garbage {
        assert!(core.handle(g).is_err(), "{} bytes accepted", g.len());
        assert_eq!(core.last_reply().unwrap(), &before[..]);
        assert_eq!(core.world().time(), time);
    }
    assert_eq!(core.stats().malformed, garbage.len() as u64);
    // Random bytes and damaged packets: never a panic; everything is a frame or refused.
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut sent = 0u64;
    for i in 0..20_000 {
        let mut d = if i % 2 == 0 {
            let len = (rng.next_f64() * 90.0) as usize;
            (0..len)
                .map(|_| (rng.next_f64() * 256.0) as u8)
                .collect::<Vec<u8>>()
        } else {
            ap.packet()
        };
        if i % 2 == 1 {
            let at = (rng.next_f64() * d.len() as f64) as usize;
            d[at] ^= 1 << (rng.next_f64() * 8.0) as u32;
        }
        let _ = core.handle(&d);
        sent += 1;
    }
    let s = core.stats();
    assert_eq!(
        s.frames + s.repeats + s.malformed,
        100 + 2 + garbage.len() as u64 + sent
    );
    // A new ArduPilot process starts again at frame 0: the world starts again.
    let mut fresh = ArduPilot::new();
    set_motors(&mut fresh, [hover_pwm(&c); 4]);
    let restarts = core.stats().restarts;
    let (s, text) = exchange(&mut fresh, &mut core);
    assert_eq!(core.stats().restarts, restarts + 1);
    assert_eq!(timestamp_us(&text), 2500);
    assert!(
        (s.position[2] + 32.0).abs() < 1e-3,
        "back at the start: {:?}",
        s.position
    );
    assert_eq!(
        core.world().loaded(),
        c.launcher.rounds,
        "magazine refilled"
    );
    // The damaged packets restarted the world too (a frame count gone back): the last
    // restart is the new process's.
    let mut restart = None;
    while let Some(e) = core.poll_event() {
        if let Event::Restart {
            frame_count,
            session_time,
            ..
        } = e
        {
            restart = Some((frame_count, session_time));
        }
    }
    let (frame_count, session_time) = restart.expect("a restart event");
    assert_eq!(frame_count, 0);
    // The session's clock goes on over the restart: one frame since.
    assert!(session_time.as_micros() > 2500);
    assert_eq!(
        core.session_time().as_micros(),
        session_time.as_micros() + 2500
    );
    println!("stats after garbage and a restart: {:?}", core.stats());
}

/// A servo stream with everything in it: changing motors, the launcher, a re-sent frame and
/// a restart. Returns every reply's bytes.
fn fly_stream(c: VehicleConfig, channels: usize) -> Vec<u8> {
    let mut core = core_hovering(c, Vector3::new(0.0, 0.0, -32.0), -1.5, Some(paper_facade()));
    let mut ap = ArduPilot::new();
    ap.channels = channels;
    let mut junk = Rng(7);
    let hover = hover_pwm(&c);
    let mut out = Vec::new();
    for i in 0..3000u32 {
        for (n, p) in ap.pwm[..4].iter_mut().enumerate() {
            let wobble = ((i * (n as u32 + 3)) % 61) as i32 - 30;
            *p = (i32::from(hover) + wobble) as u16;
        }
        ap.pwm[8] = if i > 1000 { 1900 } else { 1000 };
        ap.pwm[9] = if (1200..1300).contains(&i) {
            1900
        } else {
            1000
        };
        // Outputs a 16-channel packet does not carry, and unused ones: noise.
        for p in &mut ap.pwm[10..] {
            *p = 900 + (junk.next_f64() * 1200.0) as u16;
        }
        if i == 2000 {
            ap.frame_count = 0;
        }
        let packet = ap.packet();
        let reply = core.handle(&packet).unwrap().to_vec();
        if i == 500 {
            out.extend_from_slice(core.handle(&packet).unwrap());
        }
        ap.receive(&reply).unwrap();
        out.extend_from_slice(&reply);
    }
    assert_eq!(core.stats().restarts, 1);
    out
}

#[test]
fn the_same_servo_stream_gives_the_same_bytes_and_both_packet_sizes_agree() {
    let mut windy = real_world();
    windy.wind.speed = 6.0;
    windy.wind.turbulence = 3.0;
    let a = fly_stream(windy, 16);
    let b = fly_stream(windy, 16);
    assert!(a == b, "replies differ between identical runs");
    let wide = fly_stream(windy, 32);
    assert!(a == wide, "32-channel packets fly differently");
    // The turbulence is real: another seed gives other replies.
    let mut other = windy;
    other.wind.seed = 99;
    assert!(fly_stream(other, 16) != a);
    println!(
        "3001 replies, {} bytes, identical on 16 and 32 channels",
        a.len()
    );
}

/// A test-side ArduCopter rate loop (AC_PID: P, I, D on the error, D filtered at FLTD, the gyro
/// at INS_GYRO_FILTER) with the shipped .parm's gains, its QUAD/X mixer and thrust
/// linearisation: a roll-rate step settles without ringing.
#[test]
fn the_parms_rate_gains_give_a_clean_roll_rate_step() {
    let file = std::fs::read_to_string(repo_path("params/ardupilot/firedrone.parm")).unwrap();
    let p = parm::parse(&file).unwrap();
    let get = |name: &str| {
        p.iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("{name}"))
            .1
    };
    let (_, mut core, mut ap) = hover_at(20.0);
    let dt = 1.0 / f64::from(ap.frame_rate);
    let lpf = |hz: f64| 1.0 - (-2.0 * std::f64::consts::PI * hz * dt).exp();
    let (k_gyro, k_d) = (lpf(get("INS_GYRO_FILTER")), lpf(get("ATC_RAT_RLL_FLTD")));
    let axes = [("RLL", 0usize), ("PIT", 1)];
    let mut gyro = [0.0f64; 3];
    let mut integ = [0.0f64; 2];
    let mut last_err = [0.0f64; 2];
    let mut d_filt = [0.0f64; 2];
    let mut response = Vec::new();
    let mut state = exchange(&mut ap, &mut core).0;
    for i in 0..400 {
        let target = if (40..240).contains(&i) { 0.5 } else { 0.0 };
        for (g, m) in gyro.iter_mut().zip(state.gyro) {
            *g += (f64::from(m) - *g) * k_gyro;
        }
        let mut out = [0.0; 2];
        for (axis, k) in axes {
            let err = if k == 0 { target } else { 0.0 } - gyro[k];
            integ[k] = (integ[k] + err * get(&format!("ATC_RAT_{axis}_I")) * dt).clamp(-0.5, 0.5);
            d_filt[k] += ((err - last_err[k]) / dt - d_filt[k]) * k_d;
            last_err[k] = err;
            out[k] = get(&format!("ATC_RAT_{axis}_P")) * err
                + integ[k]
                + get(&format!("ATC_RAT_{axis}_D")) * d_filt[k];
        }
        for (n, f) in QUAD_X_FACTORS.iter().enumerate() {
            let t = get("MOT_THST_HOVER") + f.0 * out[0] + f.1 * out[1];
            ap.pwm[n] = thrust_to_pwm(
                t,
                get("MOT_THST_EXPO"),
                get("MOT_SPIN_MIN"),
                get("MOT_SPIN_MAX"),
            );
        }
        state = exchange(&mut ap, &mut core).0;
        response.push(f64::from(state.gyro[0]));
    }
    let step = &response[40..240];
    let peak = step.iter().cloned().fold(f64::MIN, f64::max);
    let rise = step.iter().position(|&p| p >= 0.45).expect("reaches 90 %") as f64 * dt;
    let settled = step[160..].iter().all(|p| (p - 0.5).abs() < 0.025);
    println!(
        "roll-rate step 0.5 rad/s with the .parm's gains: 90 % in {:.0} ms, peak {:.3} rad/s \
         ({:.1} % overshoot), within 5 % from {:.2} s",
        rise * 1000.0,
        peak,
        (peak / 0.5 - 1.0) * 100.0,
        160.0 * dt
    );
    assert!(rise < 0.25, "{rise}");
    assert!(peak < 0.5 * 1.2, "{peak}");
    assert!(settled, "{:?}", &step[160..]);
}

/// The .parm holds exactly what `parm::derive` makes of the parameter set, one NAME VALUE a
/// line under a comment; ArduPilot's own formulas confirm the motor model. With
/// FIREDRONE_WRITE_PARM set the file is written instead.
#[test]
fn the_parm_file_matches_the_parameter_set() {
    let c = real_world();
    let path = repo_path("params/ardupilot/firedrone.parm");
    let entries = parm::derive(&c);
    if std::env::var_os("FIREDRONE_WRITE_PARM").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        // Atomically: other tests read the file meanwhile.
        firedrone_sitl::files::write_atomically(&path, &parm::render(&entries)).unwrap();
    }
    let text = std::fs::read_to_string(&path).expect("params/ardupilot/firedrone.parm");
    let lines: Vec<&str> = text.lines().collect();
    let mut read = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        if line.trim().is_empty() || line.starts_with('#') {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(
            words.len(),
            2,
            "line {}: MAVProxy reads exactly NAME VALUE: {line}",
            i + 1
        );
        assert!(
            words[0].len() <= 16,
            "{}: longer than ArduPilot's 16",
            words[0]
        );
        let comment = lines[..i].last().unwrap();
        assert!(
            comment.starts_with("# ") && comment.len() > 6,
            "{}: no comment above",
            words[0]
        );
        read.push((words[0], words[1].parse::<f64>().unwrap()));
    }
    assert_eq!(
        read.len(),
        entries.len(),
        "FIREDRONE_WRITE_PARM=1 cargo test --test ardupilot_json rewrites it"
    );
    for ((name, value), e) in read.iter().zip(&entries) {
        assert_eq!(*name, e.name);
        let half_unit = 0.5 * 10f64.powi(-(e.decimals as i32)) + 1e-12;
        assert!(
            (value - e.value).abs() <= half_unit,
            "{name} {value}, derived {}",
            e.value
        );
    }
    assert_eq!(parm::parse(&text).unwrap().len(), entries.len());
    let get = |n: &str| read.iter().find(|(k, _)| *k == n).unwrap().1;
    assert_eq!((get("FRAME_CLASS"), get("FRAME_TYPE")), (1.0, 1.0));
    // The registry's values, in ArduCopter's units.
    let l = c.control.limits;
    let wmax = c.airframe.omega_max;
    assert!((get("MOT_SPIN_ARM") * wmax - l.omega_spin_armed).abs() < 0.1);
    assert!((get("MOT_SPIN_MIN") * wmax - l.omega_min).abs() < 0.1);
    assert_eq!(get("ANGLE_MAX"), (l.tilt_max.to_degrees() * 100.0).round());
    assert_eq!(get("WPNAV_SPEED"), l.speed_xy * 100.0);
    assert_eq!(get("WPNAV_SPEED_UP"), l.speed_up * 100.0);
    assert_eq!(get("WPNAV_SPEED_DN"), l.speed_down * 100.0);
    // MOT_THST_EXPO: the closed form equals a numeric least-squares fit of ArduCopter's curve
    // to the plant's thrust over the throttle ratio.
    let (s0, s1, e) = (
        get("MOT_SPIN_MIN"),
        get("MOT_SPIN_MAX"),
        get("MOT_THST_EXPO"),
    );
    let grid: Vec<f64> = (0..=1000).map(|i| i as f64 / 1000.0).collect();
    let plant = |a: f64| ((s0 + (s1 - s0) * a) / s1).powi(2);
    let (num, den) = grid.iter().fold((0.0, 0.0), |(n, d), &a| {
        let g = a * a - a;
        (n + (plant(a) - a) * g, d + g * g)
    });
    assert!(
        (num / den - e).abs() < 2e-3,
        "numeric fit {} vs {e}",
        num / den
    );
    let worst = grid
        .iter()
        .map(|&a| (parm::modelled_thrust(e, a) - plant(a)).abs())
        .fold(0.0, f64::max);
    // MOT_THST_HOVER through ArduCopter's output chain gives the paper's hover speed.
    let pwm = thrust_to_pwm(get("MOT_THST_HOVER"), e, s0, s1);
    let omega_h = c.airframe.hover_omega(c.environment.gravity);
    let omega = esc_fraction(pwm) * wmax;
    println!(
        "MOT_THST_EXPO {e}: worst thrust error {:.1} % of full thrust (at spin-up); MOT_THST_HOVER \
         {} -> {pwm} us -> {omega:.2} rad/s against w_h {omega_h:.2}",
        worst * 100.0,
        get("MOT_THST_HOVER")
    );
    assert!(worst < 0.06);
    assert!((omega / omega_h - 1.0).abs() < 2e-3);
}
