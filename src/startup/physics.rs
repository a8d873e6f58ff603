//! `physics`: the command line's options → a `PhysicsPlan` (plain data, decided:
//! `plan_physics`), then the world a real ArduCopter drives and what is recorded of it
//! (`prepare_physics`: the files read, nothing written yet).
//!
//! The checks in order: `--listen` (UDP only, loopback unless `--allow-remote`), the parameter
//! files, `--scenario`, `--record`'s folder; the remote warning last. Nothing listens and no
//! folder is made here: `link::physics::serve` binds first and only then starts the recording.

use std::net::SocketAddr;
use std::path::PathBuf;

use nalgebra::Vector3;

use crate::ardupilot_json::PhysicsCore;
use crate::builtin::Shipped;
use crate::dynamics::BodyState;
use crate::frames::{ned_from_paper, ned_heading_from_paper_yaw};
use crate::link::Endpoint;
use crate::params::{ParamSet, VehicleConfig};
use crate::record::{PhysicsRecordPlan, SHOTS};
use crate::sim::ExternalWorld;
use crate::sim::scenario::Scenario;

/// Where ArduPilot's JSON backend sends its servo packets (SIM_JSON's default; ArduPilot's
/// `-I N` adds 10·N, and so does `--instance N` here).
pub const JSON_PHYSICS_PORT: u16 = 9002;

/// `physics`'s options as given (main's clap struct fills this in).
#[derive(Clone, Debug)]
pub struct PhysicsArgs {
    /// `--listen udp:HOST:PORT`; None: 127.0.0.1:9002 + 10·instance.
    pub listen: Option<Endpoint>,
    pub instance: u16,
    pub allow_remote: bool,
    /// The site (building, window, launch point) and the start point.
    pub scenario: Option<String>,
    pub base_params: PathBuf,
    pub params: Vec<PathBuf>,
    pub record: Option<PathBuf>,
}

impl Default for PhysicsArgs {
    /// The command line's defaults.
    fn default() -> Self {
        PhysicsArgs {
            listen: None,
            instance: 0,
            allow_remote: false,
            scenario: None,
            base_params: crate::builtin::DEFAULT_PARAMS.into(),
            params: Vec::new(),
            record: None,
        }
    }
}

/// A physics start, decided.
#[derive(Clone, Debug, PartialEq)]
pub struct PhysicsPlan {
    pub listen: SocketAddr,
    /// Other hosts can reach the port (allowed by `--allow-remote`).
    pub remote: bool,
    /// The base parameter file, then the overlays.
    pub param_files: Vec<PathBuf>,
    pub scenario: Option<String>,
    /// The session folder (`--record`).
    pub record: Option<PathBuf>,
    /// Where each shot is written as a JSON line: `DIR/shots.jsonl` with `--record`, else
    /// `shots.jsonl` in the current folder (appended to, never overwritten).
    pub shots: PathBuf,
}

/// `physics`'s options, checked and decided (reads no file).
pub fn plan_physics(args: &PhysicsArgs) -> Result<PhysicsPlan, String> {
    let listen = match args.listen {
        None => SocketAddr::from((
            [127, 0, 0, 1],
            JSON_PHYSICS_PORT.wrapping_add(10u16.wrapping_mul(args.instance)),
        )),
        Some(Endpoint::Udp(a)) => a,
        Some(e @ Endpoint::Tcp(_)) => {
            return Err(format!(
                "--listen {e}: ArduPilot's JSON physics interface is UDP; give udp:HOST:PORT"
            ));
        }
    };
    let remote = !listen.ip().is_loopback();
    if remote && !args.allow_remote {
        return Err(format!(
            "refusing to listen on {listen}: other hosts could drive the physics; pass --allow-remote"
        ));
    }
    let mut param_files = vec![args.base_params.clone()];
    param_files.extend(args.params.iter().cloned());
    let shots = match &args.record {
        Some(dir) => dir.join(SHOTS),
        None => PathBuf::from(SHOTS),
    };
    Ok(PhysicsPlan {
        listen,
        remote,
        param_files,
        scenario: args.scenario.clone(),
        record: args.record.clone(),
        shots,
    })
}

/// What `link::physics::serve` takes.
pub struct PreparedPhysics {
    pub listen: SocketAddr,
    pub core: PhysicsCore,
    pub recording: PhysicsRecordPlan,
}

/// The vehicle at rest at the scenario's start (paper frame → NED; facing its yaw), else at
/// home facing north.
fn start_state(scenario: Option<&Scenario>) -> BodyState {
    match scenario {
        Some(s) => {
            let at = ned_from_paper(Vector3::new(s.start.x_m, s.start.y_m, s.start.z_m));
            BodyState::at_rest(at, ned_heading_from_paper_yaw(s.start.yaw_deg.to_radians()))
        }
        None => BodyState::at_rest(Vector3::zeros(), 0.0),
    }
}

/// Loads the parameters and the scenario, builds the world at the start point and plans the
/// recording. `say` hears what the operator is told (the world, the site, the folder).
pub fn prepare_physics(
    plan: PhysicsPlan,
    say: &mut dyn FnMut(&str),
) -> Result<PreparedPhysics, Box<dyn std::error::Error>> {
    let params = ParamSet::load(&plan.param_files)?;
    let config = VehicleConfig::from_params(&params)?;
    let scenario = match &plan.scenario {
        Some(name) => Some(Scenario::load(&Shipped::Scenario.find(name)?)?),
        None => None,
    };
    let facade = scenario.as_ref().and_then(Scenario::facade);
    let site = scenario.as_ref().and_then(|s| {
        facade?;
        Some(crate::training::site_of(
            s.target?,
            s.launch_point?,
            s.window?,
        ))
    });
    let launch_point = scenario
        .as_ref()
        .and_then(|s| s.launch_point)
        .map(|p| ned_from_paper(Vector3::new(p.x_m, p.y_m, p.z_m)));
    let start = start_state(scenario.as_ref());
    let wind = config.wind;
    say(&format!(
        "the world: our wind {:.1} m/s from {:.0}°, turbulence {:.2} m/s (SIM_WIND_* of our \
         parameter files; ArduPilot's act only on its own models)",
        wind.speed,
        wind.from_direction.to_degrees(),
        wind.turbulence
    ));
    match (&scenario, &facade) {
        (Some(s), Some(_)) => say(&format!(
            "site: scenario {}: shots are scored against its window; the vehicle starts at \
             ({}, {}, {}) m, yaw {}° (paper frame)",
            s.name, s.start.x_m, s.start.y_m, s.start.z_m, s.start.yaw_deg
        )),
        (Some(s), None) => say(&format!(
            "scenario {}: no building (target, launch_point and window): shots are not scored",
            s.name
        )),
        (None, _) => {
            say("no --scenario: the vehicle starts at home facing north; shots are not scored")
        }
    }
    if let Some(dir) = &plan.record {
        crate::record::check_folder(dir)?;
        say(&format!("recording the session in {}", dir.display()));
    }
    if plan.remote {
        say(&format!(
            "warning: listening on {}: any host that reaches it can drive the physics \
             (ArduPilot's JSON interface has no authentication)",
            plan.listen
        ));
    }
    let defaults = ParamSet::load(&[crate::builtin::DEFAULT_PARAMS])?;
    let recording = PhysicsRecordPlan {
        dir: plan.record,
        shots: plan.shots,
        site,
        facade,
        launch_point,
        params_changed: crate::training::params_changed(&params, &defaults),
    };
    Ok(PreparedPhysics {
        listen: plan.listen,
        core: PhysicsCore::new(ExternalWorld::new(config, start, facade)),
        recording,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn udp(text: &str) -> Endpoint {
        format!("udp:{text}").parse().unwrap()
    }

    #[test]
    fn the_port_is_ardupilots_per_instance_and_udp_only() {
        let first = plan_physics(&PhysicsArgs::default()).unwrap();
        assert_eq!(first.listen, "127.0.0.1:9002".parse().unwrap());
        assert!(!first.remote);
        assert_eq!(first.shots, PathBuf::from("shots.jsonl"));
        assert_eq!(
            first.param_files,
            vec![PathBuf::from(crate::builtin::DEFAULT_PARAMS)]
        );
        let third = plan_physics(&PhysicsArgs {
            instance: 2,
            params: vec!["windy.toml".into()],
            ..PhysicsArgs::default()
        })
        .unwrap();
        assert_eq!(third.listen.port(), 9022, "ArduPilot's -I 2");
        assert_eq!(third.param_files.len(), 2);
        let given = plan_physics(&PhysicsArgs {
            instance: 2,
            listen: Some(udp("127.0.0.1:9100")),
            ..PhysicsArgs::default()
        })
        .unwrap();
        assert_eq!(given.listen.port(), 9100, "--listen wins over --instance");
        assert_eq!(
            plan_physics(&PhysicsArgs {
                listen: Some("tcp:127.0.0.1:9002".parse().unwrap()),
                ..PhysicsArgs::default()
            })
            .unwrap_err(),
            "--listen tcp:127.0.0.1:9002: ArduPilot's JSON physics interface is UDP; give \
             udp:HOST:PORT"
        );
        // A far instance wraps rather than panics.
        assert!(
            plan_physics(&PhysicsArgs {
                instance: u16::MAX,
                ..PhysicsArgs::default()
            })
            .is_ok()
        );
    }

    #[test]
    fn other_hosts_only_with_allow_remote() {
        let remote = PhysicsArgs {
            listen: Some(udp("0.0.0.0:9002")),
            ..PhysicsArgs::default()
        };
        assert_eq!(
            plan_physics(&remote).unwrap_err(),
            "refusing to listen on 0.0.0.0:9002: other hosts could drive the physics; pass \
             --allow-remote"
        );
        let allowed = plan_physics(&PhysicsArgs {
            allow_remote: true,
            ..remote
        })
        .unwrap();
        assert!(allowed.remote);
        let mut said = Vec::new();
        prepare_physics(allowed, &mut |l| said.push(l.to_string())).unwrap();
        assert!(
            said.last()
                .unwrap()
                .starts_with("warning: listening on 0.0.0.0:9002"),
            "{said:?}"
        );
    }

    #[test]
    fn record_puts_the_shots_in_the_session_folder_and_refuses_a_used_one() {
        let dir = tempfile::tempdir().unwrap();
        let session = dir.path().join("session");
        let plan = plan_physics(&PhysicsArgs {
            record: Some(session.clone()),
            ..PhysicsArgs::default()
        })
        .unwrap();
        assert_eq!(plan.shots, session.join("shots.jsonl"));
        std::fs::create_dir_all(&session).unwrap();
        std::fs::write(session.join("flight.csv"), "x").unwrap();
        let err = prepare_physics(plan, &mut |_| {})
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("is not empty"), "{err}");
    }

    #[test]
    fn the_scenario_gives_the_site_and_the_start_point() {
        let plan = plan_physics(&PhysicsArgs {
            scenario: Some("paper".into()),
            ..PhysicsArgs::default()
        })
        .unwrap();
        let mut said = Vec::new();
        let p = prepare_physics(plan, &mut |l| said.push(l.to_string())).unwrap();
        let site = p.recording.site.expect("the paper's site");
        assert_eq!((site.target.y_m, site.target.z_m), (3.0, 32.0));
        assert_eq!(
            p.recording.launch_point,
            Some(Vector3::new(0.0, 0.0, -32.0)),
            "NED"
        );
        assert!(p.recording.facade.is_some());
        assert_eq!(p.core.world().facade(), p.recording.facade.as_ref());
        assert_eq!(p.core.world().state().position, Vector3::zeros());
        assert!(
            said.iter().any(|l| l.starts_with("site: scenario paper")),
            "{said:?}"
        );
        // A missing scenario names what exists.
        let plan = plan_physics(&PhysicsArgs {
            scenario: Some("nowhere".into()),
            ..PhysicsArgs::default()
        })
        .unwrap();
        let err = prepare_physics(plan, &mut |_| {})
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("nowhere"), "{err}");
    }
}
