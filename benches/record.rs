//! What recording a session costs the vehicle: one simulated second of the live vehicle
//! (1,000 steps, hovering in the default world) with and without a recorder attached as the
//! link loop attaches it (after every step; 100 flight.csv rows and training-session looks per
//! simulated second; 60 frames into the tlog, about what a GCS's default streams send; a flush
//! every 20 ms, as a loop turn at full speed). Run: cargo bench --bench record

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use firedrone_sitl::mavlink::codec::encode;
use firedrone_sitl::mavlink::dialect::{HEARTBEAT_DATA, MavMessage};
use firedrone_sitl::record::{Recorder, TlogClock};
use firedrone_sitl::sim::SimVehicle;
use firedrone_sitl::vehicle::GeoPoint;

const HOME: GeoPoint = GeoPoint {
    lat_deg: -35.363261,
    lon_deg: 149.16523,
    alt_m: 584.0,
};

fn vehicle() -> SimVehicle {
    let mut v = SimVehicle::new(vec!["params/firedrone.toml".into()], None, HOME, 0.0)
        .expect("params load");
    for _ in 0..2000 {
        v.step();
    }
    v
}

fn one_second(v: &mut SimVehicle, mut recorder: Option<&mut Recorder>, frame: &[u8]) {
    for i in 0..1000 {
        v.step();
        if let Some(r) = recorder.as_deref_mut() {
            r.after_step(v);
            if i % 16 == 0 {
                r.frame(frame, v.time());
            }
            if i % 20 == 0 {
                r.flush();
            }
        }
    }
}

fn record(c: &mut Criterion) {
    let mut group = c.benchmark_group("record");
    group.throughput(Throughput::Elements(1));
    group.sample_size(30);
    let frame = encode(1, 1, 0, &MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()));
    let mut plain = vehicle();
    group.bench_function("one simulated second, not recording", |b| {
        b.iter(|| one_second(black_box(&mut plain), None, &frame))
    });
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut v = vehicle();
    let mut recorder = Recorder::create(&dir.path().join("session"), None, &mut v, TlogClock::Wall)
        .expect("recorder starts");
    group.bench_function("one simulated second, recording", |b| {
        b.iter(|| one_second(black_box(&mut v), Some(&mut recorder), &frame))
    });
    group.finish();
}

criterion_group!(benches, record);
criterion_main!(benches);
