//! Speed of one step of the full model (physics, wind, sensors, estimator, controller), of each
//! part alone, and of the headless paper scenario. Run: cargo bench --bench step

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use firedrone_sitl::control::{Setpoint, YawTarget};
use firedrone_sitl::dynamics::{BodyState, ExternalWrench};
use firedrone_sitl::params::VehicleConfig;
use firedrone_sitl::sim::World;
use firedrone_sitl::sim::scenario::{Scenario, run};
use nalgebra::Vector3;

/// The default world (drag, sensors, estimator) with `files` on top.
fn hovering_world(overlays: &[&str]) -> World {
    let mut files = vec!["params/firedrone.toml"];
    files.extend_from_slice(overlays);
    let config = VehicleConfig::load(&files).expect("params load");
    let mut world = World::new(config, BodyState::at_rest(Vector3::zeros(), 0.0));
    world.arm();
    world.set_setpoint(Setpoint::Position {
        position: Vector3::new(1.0, 2.0, -10.0),
        velocity: Vector3::zeros(),
        yaw: YawTarget::Heading(0.5),
    });
    world.run_for(20_000_000);
    world
}

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("world");
    group.throughput(Throughput::Elements(1));
    // The whole world as the live vehicle flies it: turbulent wind, noisy sensors, estimator.
    let mut windy = hovering_world(&[]);
    let mut cfg = *windy.config();
    cfg.wind.speed = 8.0;
    cfg.wind.turbulence = 1.0;
    cfg.sensors.gps.noise_m = 0.5;
    cfg.sensors.imu.gyro_noise = 0.01;
    cfg.sensors.imu.accel_noise = 0.1;
    windy.apply_config(cfg);
    group.bench_function(
        "full step: physics+wind+sensors+estimator+controller (hover, 1 kHz)",
        |b| {
            b.iter(|| {
                windy.step();
                black_box(windy.plant().state().position)
            })
        },
    );
    // The paper's world: no drag, the controller on the true state.
    let mut world = hovering_world(&["params/paper-exact.toml"]);
    group.bench_function("physics+controller step (hover, 1 kHz)", |b| {
        b.iter(|| {
            world.step();
            black_box(world.plant().state().position)
        })
    });
    let state = *world.plant().state();
    let mut plant = world.plant().clone();
    let command = world.control_output().expect("armed").rotor_speed;
    group.bench_function("physics step only (RK4)", |b| {
        b.iter(|| {
            plant.step(1e-3, black_box(&command), &ExternalWrench::default());
            plant.set_state(black_box(state));
        })
    });
    let mut controller = world.controller().clone();
    let estimate = world.estimate();
    let setpoint = *world.setpoint();
    group.bench_function("controller update only", |b| {
        b.iter(|| black_box(controller.update(black_box(&estimate), &setpoint, false, 1e-3)))
    });
    group.finish();

    let scenario = Scenario::load("params/scenarios/paper.toml".as_ref()).expect("scenario");
    let params = scenario.param_set(&[]).expect("params");
    let mut group = c.benchmark_group("scenario");
    group.sample_size(20);
    group.bench_function("paper scenario, no log", |b| {
        b.iter(|| black_box(run::<std::io::Sink>(&scenario, &params, None).expect("run")))
    });
    group.bench_function("paper scenario, CSV to memory", |b| {
        b.iter(|| {
            let mut log = firedrone_sitl::sim::FlightLog::new(Vec::with_capacity(2 << 20)).unwrap();
            black_box(run(&scenario, &params, Some(&mut log)).expect("run"));
            black_box(log.finish().unwrap().len())
        })
    });
    group.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
