//! What the DataFlash logger costs the vehicle: one simulated second of the live vehicle
//! (1,000 steps, armed and hovering at 10 m in GUIDED in the default world) without a log,
//! with ArduCopter's default LOG_BITMASK (about 220 rows a second), and with the fast
//! attitude and fast IMU bits as well (about 1,400 rows a second, ANG, RATE and IMU at
//! 400 Hz). The bytes go to a Vec cleared every second, as a buffered file would take them.
//! Run: cargo bench --bench dataflash

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use firedrone_sitl::dataflash::{DataflashLogger, LogOptions};
use firedrone_sitl::params::Key;
use firedrone_sitl::sim::SimVehicle;
use firedrone_sitl::vehicle::{FlightMode, GeoPoint};

const HOME: GeoPoint = GeoPoint {
    lat_deg: -35.363261,
    lon_deg: 149.16523,
    alt_m: 584.0,
};

/// Armed and hovering at 10 m, with `bitmask`.
fn hovering(bitmask: f64) -> SimVehicle {
    let mut v = SimVehicle::new(vec!["params/firedrone.toml".into()], None, HOME, 0.0)
        .expect("params load");
    v.set_param(Key::LOG_BITMASK.index(), bitmask)
        .expect("LOG_BITMASK");
    for _ in 0..2000 {
        v.step();
    }
    let (e, landed) = (v.estimate(), v.is_landed());
    let ap = v.autopilot_mut();
    ap.set_mode(FlightMode::Guided, &e, landed).expect("GUIDED");
    ap.arm(false, landed).expect("arms");
    ap.takeoff(10.0, &e, landed).expect("takes off");
    for _ in 0..20_000 {
        v.step();
    }
    v
}

fn one_second(v: &mut SimVehicle, log: Option<&mut DataflashLogger>, out: &mut Vec<u8>) {
    out.clear();
    match log {
        None => (0..1000).for_each(|_| v.step()),
        Some(log) => {
            for i in 0..1000 {
                v.step();
                log.after_step(v, out).expect("a Vec takes every byte");
                if i % 10 == 0 {
                    v.autopilot_mut().take_events();
                }
            }
        }
    }
}

fn dataflash(c: &mut Criterion) {
    let mut group = c.benchmark_group("dataflash");
    group.throughput(Throughput::Elements(1));
    group.sample_size(30);
    let mut out = Vec::with_capacity(1 << 20);
    let mut plain = hovering(176_126.0);
    group.bench_function("one simulated second, no log", |b| {
        b.iter(|| one_second(black_box(&mut plain), None, &mut out))
    });
    for (name, bitmask) in [
        ("one simulated second, default LOG_BITMASK", 176_126.0),
        (
            "one simulated second, fast attitude and IMU",
            176_126.0 + 1.0 + f64::from(1u32 << 18),
        ),
    ] {
        let mut v = hovering(bitmask);
        let mut log = DataflashLogger::new(LogOptions::default());
        one_second(&mut v, Some(&mut log), &mut out); // the header
        group.bench_function(name, |b| {
            b.iter(|| one_second(black_box(&mut v), Some(&mut log), &mut out))
        });
        eprintln!("{name}: {} bytes per simulated second", out.len());
    }
    group.finish();
}

criterion_group!(benches, dataflash);
criterion_main!(benches);
