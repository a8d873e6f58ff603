//! ArduPilot's JSON physics, sans-IO: the time from a servo packet to its reply (parse, launcher
//! wires, the world for one frame at the physics rate, the JSON), so lockstep frames per second
//! on one core. Run: cargo bench --bench ardupilot_json
//!
//! The vehicle hovers open-loop on the hover PWM in turbulent wind; the frame count goes back
//! to 0 every 10 simulated seconds, so ArduPilot "restarts" and the vehicle starts again in
//! place (that reset is part of the average, as it would be).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use firedrone_sitl::ardupilot_json::{PhysicsCore, ServoPacket, esc_fraction, esc_pwm};
use firedrone_sitl::dynamics::BodyState;
use firedrone_sitl::params::VehicleConfig;
use firedrone_sitl::sim::ExternalWorld;
use nalgebra::{UnitQuaternion, Vector3, Vector4};

/// Frames before the frame count starts again (10 s at 400 Hz).
const FRAMES_PER_FLIGHT: u32 = 4000;

fn hovering_core() -> (PhysicsCore, u16) {
    let mut config = VehicleConfig::load(&["params/firedrone.toml"]).expect("params load");
    config.wind.speed = 8.0;
    config.wind.turbulence = 1.0;
    let af = config.airframe;
    let pwm = esc_pwm(af.hover_omega(config.environment.gravity) / af.omega_max).round() as u16;
    let start = BodyState {
        position: Vector3::new(0.0, 0.0, -30.0),
        velocity: Vector3::zeros(),
        attitude: UnitQuaternion::identity(),
        rate: Vector3::zeros(),
        rotor_speed: Vector4::repeat(esc_fraction(pwm) * af.omega_max),
    };
    (
        PhysicsCore::new(ExternalWorld::new(config, start, None)),
        pwm,
    )
}

fn frames(c: &mut Criterion) {
    let mut group = c.benchmark_group("ardupilot_json");
    group.throughput(Throughput::Elements(1));
    for (rate, label) in [
        (
            400u16,
            "frame at 400 Hz: packet to reply (2.5 ms of physics at 1 kHz)",
        ),
        (
            1200,
            "frame at 1200 Hz: packet to reply (0.83 ms of physics)",
        ),
    ] {
        let (mut core, hover) = hovering_core();
        let mut packet = ServoPacket {
            frame_rate: rate,
            frame_count: 0,
            pwm: [1000; 32],
            channels: 16,
        };
        packet.pwm[..4].fill(hover);
        let mut n = 0u32;
        group.bench_function(label, |b| {
            b.iter(|| {
                packet.frame_count = n % FRAMES_PER_FLIGHT;
                n = n.wrapping_add(1);
                let bytes = packet.to_bytes();
                black_box(core.handle(&bytes).map(<[u8]>::len))
            })
        });
    }
    let (mut core, hover) = hovering_core();
    let mut packet = ServoPacket {
        frame_rate: 400,
        frame_count: 0,
        pwm: [1000; 32],
        channels: 16,
    };
    packet.pwm[..4].fill(hover);
    let bytes = packet.to_bytes();
    core.handle(&bytes).expect("a servo packet");
    group.bench_function("re-sent frame: the last reply again", |b| {
        b.iter(|| black_box(core.handle(&bytes).map(<[u8]>::len)))
    });
    group.finish();
}

criterion_group!(benches, frames);
criterion_main!(benches);
