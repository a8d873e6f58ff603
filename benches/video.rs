//! Speed of the live video's work per frame at 640×360 (the default stream): H.264 encoding
//! of a rendered frame, and render + encode together (what a stream's thread does 30 times a
//! second). The fire moves from frame to frame (each iteration is 1/30 s later), so the
//! encoder codes real change. One core. Run: cargo bench --bench video

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use firedrone_sitl::camera::{CameraConfig, Image, Renderer, Site, Snapshot};
use firedrone_sitl::frames::{PaperEuler, attitude_from_paper_euler};
use firedrone_sitl::time::SimTime;
use firedrone_sitl::video::{AccessUnit, H264};

#[path = "../tests/common/paper_site.rs"]
mod paper_site;
use paper_site::paper_site;

/// Facing the window from 8 m out, `frame` thirtieths of a second into the flight.
fn facing_the_window(site: &Site, frame: u64) -> Snapshot {
    let attitude = attitude_from_paper_euler(PaperEuler {
        roll: 0.0,
        pitch: 0.0,
        yaw: 90f64.to_radians(),
    });
    let position = site.launch_point + site.facade.normal * 8.0;
    let time = SimTime::from_micros(20_000_000 + frame * 33_333);
    Snapshot::new(time, 1, position, attitude)
}

fn video(c: &mut Criterion) {
    let site = paper_site();
    let config = CameraConfig::default();
    let renderer = Renderer::new(&site, config).unwrap();
    let mut encoder = H264::new(config.width_px, config.height_px, config.fps, 2_000_000).unwrap();
    let mut image = Image::new(config.width_px, config.height_px);
    let mut unit = AccessUnit::default();
    let mut frame = 0u64;
    let mut group = c.benchmark_group("video_frame_640x360");
    let rendered: Vec<Image> = (0..30)
        .map(|f| renderer.render(&facing_the_window(&site, f)))
        .collect();
    group.bench_function("encode", |b| {
        b.iter(|| {
            frame += 1;
            let at = Duration::from_micros(frame * 33_333);
            encoder
                .encode(&rendered[(frame % 30) as usize], at, &mut unit)
                .unwrap();
            black_box(unit.annex_b.len())
        })
    });
    group.bench_function("render_and_encode", |b| {
        b.iter(|| {
            frame += 1;
            renderer.render_into(&facing_the_window(&site, frame), &mut image);
            let at = Duration::from_micros(frame * 33_333);
            encoder.encode(&image, at, &mut unit).unwrap();
            black_box(unit.annex_b.len())
        })
    });
    group.finish();
}

criterion_group!(benches, video);
criterion_main!(benches);
