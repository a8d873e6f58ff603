//! The binary runs from any folder: the default parameters and the shipped scenarios are
//! compiled in (the same bytes as `params/`), scenarios are named, `params` prints the table.

mod common;

use std::io::Read;
use std::net::TcpStream;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::repo_path;
use common::sitl::{Sitl, free_port};
use firedrone_sitl::builtin;
use firedrone_sitl::params::{PARAMS, ParamSet};
use firedrone_sitl::sim::scenario::Scenario;

fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_firedrone-sitl"))
}

#[test]
fn built_in_files_are_the_bytes_of_params() {
    let names = builtin::names();
    assert!(names.contains(&"params/firedrone.toml"));
    assert!(names.contains(&"params/scenarios/paper.toml"));
    for name in names {
        let embedded = builtin::read(Path::new(&format!("builtin:{name}"))).unwrap();
        let on_disk = std::fs::read_to_string(repo_path(name)).unwrap();
        assert!(embedded == on_disk, "builtin:{name} differs from {name}");
    }
    // Every file under params/ is built in (a new one must be added to builtin.rs).
    let mut files = Vec::new();
    let mut dirs = vec![repo_path("params")];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(dir).unwrap() {
            let p = entry.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|e| e == "toml") {
                files.push(p);
            }
        }
    }
    for f in files {
        let rel = f.strip_prefix(repo_path("")).unwrap().to_str().unwrap();
        assert!(builtin::names().contains(&rel), "{rel} is not built in");
    }
    let err = builtin::read(Path::new("builtin:params/nope.toml")).unwrap_err();
    assert!(err.to_string().contains("params/nope.toml"), "{err}");
}

#[test]
fn the_default_parameters_are_the_built_in_file() {
    let builtin = ParamSet::load(&[builtin::DEFAULT_PARAMS]).unwrap();
    let disk = ParamSet::load(&[repo_path("params/firedrone.toml")]).unwrap();
    let values = |s: &ParamSet| s.iter().map(|(_, v)| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(values(&builtin), values(&disk));
    assert_eq!(builtin.iter().count(), PARAMS.len());
}

#[test]
fn shipped_scenarios_load_by_name_and_find_their_built_in_parameters() {
    assert!(builtin::scenario_names().contains(&"paper"));
    let path = builtin::scenario("paper");
    assert_eq!(path, Path::new("builtin:params/scenarios/paper.toml"));
    let s = Scenario::load(&path).unwrap();
    assert_eq!(s.name, "paper");
    assert_eq!(
        s.params,
        vec![
            Path::new("builtin:params/firedrone.toml"),
            Path::new("builtin:params/paper-exact.toml")
        ]
    );
    s.vehicle_config(&[]).unwrap();
    // A path is still a path.
    let on_disk = repo_path("params/scenarios/paper.toml");
    assert_eq!(builtin::scenario(on_disk.to_str().unwrap()), on_disk);
}

#[test]
fn in_an_empty_folder_the_binary_flies_the_paper_scenario_by_name() {
    let cwd = tempfile::tempdir().unwrap();
    let out = binary()
        .current_dir(cwd.path())
        .args(["scenario", "paper", "--out", "paper"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("through the window"), "{stdout}");
    assert!(cwd.path().join("paper/flight.csv").is_file());
    // The output folder `paper` does not hide the shipped scenario `paper`.
    let again = binary()
        .current_dir(cwd.path())
        .args(["scenario", "paper", "--out", "paper"])
        .output()
        .unwrap();
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );

    let out = binary()
        .current_dir(cwd.path())
        .args(["scenario", "no-such-scenario"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr.contains("no-such-scenario") && stderr.contains("shipped: paper"),
        "{stderr}"
    );
}

#[test]
fn params_prints_name_value_unit_range_and_meaning() {
    let cwd = tempfile::tempdir().unwrap();
    let out = binary()
        .current_dir(cwd.path())
        .arg("params")
        .output()
        .unwrap();
    assert!(out.status.success());
    let table = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), PARAMS.len() + 1, "a header and a row each");
    assert!(lines[0].starts_with("NAME") && lines[0].contains("RANGE"));
    let mass = lines.iter().find(|l| l.starts_with("FD_MASS ")).unwrap();
    for part in [
        "airframe.mass_kg",
        "7.34",
        "kg",
        "(0, 1000]",
        "take-off mass",
    ] {
        assert!(mass.contains(part), "{part} in {mass}");
    }
    let speed = lines
        .iter()
        .find(|l| l.starts_with("WPNAV_SPEED "))
        .unwrap();
    assert!(speed.contains("×100 on MAVLink"), "{speed}");

    // --base-params still overrides, and a bad file is refused with file, key and value.
    let bad = cwd.path().join("bad.toml");
    std::fs::write(&bad, "[airframe]\nmass_kg = -1\n").unwrap();
    let out = binary()
        .current_dir(cwd.path())
        .args(["params", "--params"])
        .arg(&bad)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr.contains("bad.toml") && stderr.contains("airframe.mass_kg") && stderr.contains("-1"),
        "{stderr}"
    );
}

#[test]
fn in_an_empty_folder_the_binary_starts_a_vehicle() {
    let cwd = tempfile::tempdir().unwrap();
    let port = free_port();
    let _sitl = Sitl(
        binary()
            .current_dir(cwd.path())
            .args([
                "--out",
                "none",
                "--listen",
                &format!("tcp:127.0.0.1:{port}"),
            ])
            .args(["--scenario", "paper"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut stream = loop {
        match TcpStream::connect(("127.0.0.1", port)) {
            Ok(s) => break s,
            Err(e) if Instant::now() < deadline => {
                let _ = e;
                std::thread::sleep(Duration::from_millis(50));
            }
            Err(e) => panic!("no vehicle on port {port}: {e}"),
        }
    };
    stream
        .set_read_timeout(Some(Duration::from_secs(5)))
        .unwrap();
    // A MAVLink 2 HEARTBEAT from system 1, component 1: STX 0xFD, message id 0.
    let mut bytes = Vec::new();
    let mut buf = [0u8; 512];
    let found = loop {
        let n = stream.read(&mut buf).unwrap();
        assert!(n > 0, "connection closed");
        bytes.extend_from_slice(&buf[..n]);
        let heartbeat = bytes
            .windows(10)
            .any(|w| w[0] == 0xFD && w[5] == 1 && w[6] == 1 && w[7..10] == [0, 0, 0]);
        if heartbeat || bytes.len() > 20_000 {
            break heartbeat;
        }
    };
    assert!(found, "no heartbeat in {} bytes", bytes.len());
}

#[test]
fn the_readme_parameter_table_is_the_registry() {
    let out = binary().args(["params", "--markdown"]).output().unwrap();
    assert!(out.status.success());
    let table = String::from_utf8(out.stdout).unwrap();
    let readme = std::fs::read_to_string(repo_path("README.md")).unwrap();
    assert!(
        readme.contains(&table),
        "README.md's parameter table differs from `firedrone-sitl params --markdown`: paste it again"
    );
    assert_eq!(table.lines().count(), PARAMS.len() + 2);
}
