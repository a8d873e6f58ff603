//! The paper's site for the camera, read from params/scenarios/paper.toml and converted by
//! `frames` (shared by tests/camera.rs and benches/camera.rs).

use std::path::Path;

use firedrone_sitl::camera::Site;
use firedrone_sitl::frames::ned_from_paper;
use firedrone_sitl::sim::scenario::Scenario;
use nalgebra::Vector3;

pub fn paper_site() -> Site {
    let s = Scenario::load(Path::new("params/scenarios/paper.toml")).expect("paper scenario");
    let p = s.launch_point.expect("a launch point");
    Site {
        facade: s.facade().expect("a facade"),
        launch_point: ned_from_paper(Vector3::new(p.x_m, p.y_m, p.z_m)),
    }
}
