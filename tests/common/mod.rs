//! Shared set-up for the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use firedrone_sitl::dynamics::Facade;
use firedrone_sitl::params::VehicleConfig;
use nalgebra::Vector3;

pub mod gcs;
pub mod sitl;

pub fn repo_path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The published vehicle (Table 1 plus the documented assumptions) in the paper's world: no
/// drag, the controller on the true state (`params/paper-exact.toml`).
pub fn published() -> VehicleConfig {
    VehicleConfig::load(&[
        repo_path("params/firedrone.toml"),
        repo_path("params/paper-exact.toml"),
    ])
    .expect("params/firedrone.toml + paper-exact.toml load")
}

/// The published vehicle in the default (real) world: body drag, sensors, the estimator.
pub fn real_world() -> VehicleConfig {
    VehicleConfig::load(&[repo_path("params/firedrone.toml")]).expect("params/firedrone.toml loads")
}

/// The same vehicle with a physically typical c_q (not from the paper), in the paper's world.
pub fn typical_cq() -> VehicleConfig {
    VehicleConfig::load(&[
        repo_path("params/firedrone.toml"),
        repo_path("params/paper-exact.toml"),
        repo_path("params/firedrone-typical-cq.toml"),
    ])
    .expect("typical-cq overlay loads")
}

/// A 1.2 m × 1.0 m window `ahead` m north of home, centred `height` m up, in a wall facing
/// south (the paper's case turned to face north).
pub fn window_north(ahead: f64, height: f64) -> Facade {
    Facade {
        point: Vector3::new(ahead, 0.0, 0.0),
        normal: Vector3::new(-1.0, 0.0, 0.0),
        window_centre: Vector3::new(ahead, 0.0, -height),
        window_width: 1.2,
        window_height: 1.0,
    }
}

/// A small deterministic pseudo-random sequence (xorshift), so tests need no seed crate.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}
