//! A short scenario for sweep tests: a hover at 10 m, a shot at a window 3 m away, 12 s at
//! most (the suite stays fast in the test profile). Shared with `#[path]` by the test files
//! that fly it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// Starts in a hover at 10 m facing the window; settles 2 s, fires, holds 1 s. `{world}` is
/// replaced by the parameter files.
pub const HOVER_SHOT: &str = r#"
name = "hover-shot"
params = [{world}]
max_duration_s = 12.0
start = { x_m = 0.0, y_m = 0.0, z_m = 10.0, yaw_deg = 90.0 }
launch_point = { x_m = 0.0, y_m = 0.0, z_m = 10.0 }
target = { x_m = 0.0, y_m = 3.0, z_m = 10.0 }
window = { width_m = 1.2, height_m = 1.0 }

[[steps]]
do = "arm"

[[steps]]
do = "hold"
seconds = 2.0

[[steps]]
do = "fire"

[[steps]]
do = "hold"
seconds = 1.0
"#;

/// The default world (drag, sensors, estimator).
pub const DEFAULT_WORLD: &str = r#""builtin:params/firedrone.toml""#;
/// The paper's world: no drag, the controller on the true state.
pub const PAPER_WORLD: &str =
    r#""builtin:params/firedrone.toml", "builtin:params/paper-exact.toml""#;

pub fn scenario(dir: &Path, world: &str, extra: &str) -> PathBuf {
    let path = dir.join("hover-shot.toml");
    let text = HOVER_SHOT.replace("{world}", world);
    std::fs::write(&path, format!("{text}\n{extra}")).unwrap();
    path
}
