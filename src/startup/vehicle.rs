//! `run`: the command line's options → a `VehiclePlan` (plain data, decided: `plan`), then the
//! vehicle and its links' options (`prepare`: the files read and written).
//!
//! The checks come in the order a start has always made them, so that of several mistakes the
//! same one is reported: home, `--out`, `--listen` (and the remote-address rule),
//! `--accept-unsigned`, the key file; then `--wipe`, the parameter files, `--scenario`,
//! `--training`, `--record`'s folder, and last the exposure policy.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::builtin::Shipped;
use crate::link::{Endpoint, RunOptions, Speedup, Stop};
use crate::params::Key;
use crate::record::TlogClock;
use crate::sim::SimVehicle;
use crate::sim::scenario::Scenario;
use crate::training::TrainingTask;
use crate::vehicle::GeoPoint;

use super::Exposure;
use super::banner::{RestoredParam, Site, StartFacts};

/// `--home`'s default: ArduPilot's SITL home (CMAC, Canberra).
pub const DEFAULT_HOME: &str = "-35.363261,149.165230,584,353";
/// Where QGroundControl listens (the default `--out`), + 10 per instance.
const QGC_UDP_PORT: u16 = 14550;
/// ArduPilot SITL's first serial port (the default `--listen`), + 10 per instance.
const SITL_TCP_PORT: u16 = 5760;

/// `run`'s options as given (main's clap struct fills this in).
#[derive(Clone, Debug)]
pub struct VehicleArgs {
    /// `--out` as written: `udp:HOST:PORT` or `none`.
    pub outs: Vec<String>,
    pub listens: Vec<Endpoint>,
    pub speedup: Speedup,
    pub home: String,
    pub instance: u16,
    pub base_params: PathBuf,
    pub params: Vec<PathBuf>,
    pub state_dir: Option<PathBuf>,
    pub wipe: bool,
    pub scenario: Option<String>,
    pub allow_remote: bool,
    pub signing_key: Option<PathBuf>,
    pub accept_unsigned: Vec<Endpoint>,
    pub insecure: bool,
    pub record: Option<PathBuf>,
    pub training: Option<String>,
    /// `--exit-at-end`: the training session's end ends the process (for scripts).
    pub exit_at_end: bool,
    /// `--video` and `--thermal` as written: `udp:HOST:PORT` or `none`.
    pub videos: Vec<String>,
    pub thermals: Vec<String>,
}

impl Default for VehicleArgs {
    /// The command line's defaults.
    fn default() -> Self {
        VehicleArgs {
            outs: Vec::new(),
            listens: Vec::new(),
            speedup: Speedup::Factor(1.0),
            home: DEFAULT_HOME.into(),
            instance: 0,
            base_params: crate::builtin::DEFAULT_PARAMS.into(),
            params: Vec::new(),
            state_dir: None,
            wipe: false,
            scenario: None,
            allow_remote: false,
            signing_key: None,
            accept_unsigned: Vec::new(),
            insecure: false,
            record: None,
            training: None,
            exit_at_end: false,
            videos: Vec::new(),
            thermals: Vec::new(),
        }
    }
}

/// Home: where the vehicle starts, and which way it faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Home {
    pub origin: GeoPoint,
    pub heading_deg: f64,
}

/// `--home`'s four fields: name, allowed range (inclusive) and what the number is.
const HOME_FIELDS: [(&str, f64, f64, &str); 4] = [
    ("latitude", -90.0, 90.0, "degrees, north positive"),
    ("longitude", -180.0, 180.0, "degrees, east positive"),
    // Below the Dead Sea's shore to above Everest.
    ("altitude", -1000.0, 10_000.0, "metres above mean sea level"),
    ("heading", 0.0, 360.0, "degrees clockwise from north"),
];

impl Home {
    /// `LAT,LON,ALT,HEADING` (degrees, metres AMSL, degrees), as `--home` takes it. A refusal
    /// names the field, its value and its range.
    pub fn parse(text: &str) -> Result<Home, String> {
        let fields: Vec<&str> = text.split(',').map(str::trim).collect();
        if fields.len() != HOME_FIELDS.len() {
            return Err(format!(
                "--home {text}: expected LAT,LON,ALT,HEADING (4 numbers, got {})",
                fields.len()
            ));
        }
        let mut values = [0.0; 4];
        for ((value, field), (name, min, max, what)) in
            values.iter_mut().zip(&fields).zip(HOME_FIELDS)
        {
            let x: f64 = field.parse().map_err(|_| {
                format!("--home {text}: the {name} `{field}` is not a number ({what})")
            })?;
            // NaN is in no range.
            if !(min..=max).contains(&x) {
                return Err(format!(
                    "--home {text}: the {name} {field} must be {min}–{max} ({what})"
                ));
            }
            *value = x;
        }
        let [lat_deg, lon_deg, alt_m, heading_deg] = values;
        Ok(Home {
            origin: GeoPoint {
                lat_deg,
                lon_deg,
                alt_m,
            },
            heading_deg,
        })
    }
}

/// The largest `--instance`: its system id, instance + 1, is the last a vehicle may have.
pub const MAX_INSTANCE: u16 = 253;
/// What `--instance` accepts, in its refusals.
pub const INSTANCE_RULE: &str = "must be 0–253 (system id = instance + 1, so 1–254; every \
     default port + 10·instance)";

/// `--instance` as clap reads it: a whole number 0–253, refused with `INSTANCE_RULE`.
pub fn parse_instance(text: &str) -> Result<u16, String> {
    text.trim()
        .parse::<u16>()
        .ok()
        .filter(|&n| n <= MAX_INSTANCE)
        .ok_or_else(|| INSTANCE_RULE.to_string())
}

/// The state folder: what changed over MAVLink persists here.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateDir(pub PathBuf);

impl StateDir {
    /// `--state-dir`, else `sitl-state/instance-N`.
    pub fn of(dir: Option<&Path>, instance: u16) -> Self {
        StateDir(
            dir.map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from(format!("sitl-state/instance-{instance}"))),
        )
    }

    /// The parameter overlay.
    pub fn params_file(&self) -> PathBuf {
        self.0.join("params.toml")
    }

    /// The mission (`SimVehicle::mission_file` finds it beside the parameters).
    pub fn mission_file(&self) -> PathBuf {
        self.0.join("mission.toml")
    }

    /// The signing key and timestamp (mode 0600).
    pub fn signing_file(&self) -> PathBuf {
        self.0.join("signing.toml")
    }

    /// The DataFlash logs, numbered as ArduPilot numbers them (`crate::log_files`).
    pub fn logs_dir(&self) -> PathBuf {
        self.0.join(crate::log_files::LOGS_DIR)
    }

    /// The camera's photos (`link::PHOTOS_DIR`).
    pub fn photos_dir(&self) -> PathBuf {
        self.0.join(crate::link::PHOTOS_DIR)
    }

    /// `--wipe`: forgets everything saved — the parameters, the mission and the signing key —
    /// as ArduPilot's `-w` wipes its whole storage, where its key lives. Anything else in the
    /// folder (logs) stays.
    pub fn wipe(&self) -> Result<(), String> {
        for file in [self.params_file(), self.mission_file(), self.signing_file()] {
            if file.exists() {
                std::fs::remove_file(&file)
                    .map_err(|e| format!("{}: cannot wipe: {e}", file.display()))?;
            }
        }
        Ok(())
    }
}

/// A vehicle start, decided.
#[derive(Clone, Debug)]
pub struct VehiclePlan {
    pub home: Home,
    pub outs: Vec<SocketAddr>,
    pub listens: Vec<Endpoint>,
    pub accept_unsigned: Vec<Endpoint>,
    pub exposure: Exposure,
    pub signing_key: Option<[u8; 32]>,
    pub state: StateDir,
    pub wipe: bool,
    /// The base parameter file, then the overlays.
    pub param_files: Vec<PathBuf>,
    /// `--scenario` and `--training` as given (looked up by `prepare`, after the parameters).
    pub scenario: Option<String>,
    pub training: Option<String>,
    pub speedup: Speedup,
    /// SYSID_THISMAV for an instance past the first (N + 1).
    pub sysid: Option<f64>,
    /// `--record` as given.
    pub record: Option<PathBuf>,
    /// Chosen at the start: a later SIM_SPEEDUP change keeps this clock.
    pub tlog_clock: TlogClock,
    /// `--signing-key` as given (the banner names it).
    pub signing_key_file: Option<PathBuf>,
    pub exit_at_end: bool,
    pub video: crate::video::VideoPlan,
}

/// `run`'s options, checked and decided. Reads the key file and whether a key is stored.
pub fn plan(args: &VehicleArgs) -> Result<VehiclePlan, String> {
    let home = Home::parse(&args.home)?;
    if args.instance > MAX_INSTANCE {
        return Err(format!("--instance {}: {INSTANCE_RULE}", args.instance));
    }
    let port_offset = 10 * args.instance;
    let outs = outs(&args.outs, port_offset)?;
    let listens = if args.listens.is_empty() {
        vec![Endpoint::Tcp(loopback(
            SITL_TCP_PORT.wrapping_add(port_offset),
        ))]
    } else {
        args.listens.clone()
    };
    let mut remote = false;
    for l in &listens {
        let a = l.addr();
        if !a.ip().is_loopback() && !args.allow_remote {
            return Err(format!(
                "refusing to listen on {a}: other hosts could reach the vehicle; pass --allow-remote"
            ));
        }
        remote |= !a.ip().is_loopback();
    }
    remote |= outs.iter().any(|a| !a.ip().is_loopback());
    for e in &args.accept_unsigned {
        if !listens.contains(e) && !matches!(e, Endpoint::Udp(a) if outs.contains(a)) {
            return Err(format!(
                "--accept-unsigned {e}: not one of the --listen or --out endpoints"
            ));
        }
    }
    let state = StateDir::of(args.state_dir.as_deref(), args.instance);
    let signing_key = match &args.signing_key {
        Some(file) => Some(read_key(file)?),
        None => None,
    };
    // `--wipe` forgets a stored key before anything listens.
    let keyed = signing_key.is_some() || (!args.wipe && state.signing_file().exists());
    let mut param_files = vec![args.base_params.clone()];
    param_files.extend(args.params.iter().cloned());
    Ok(VehiclePlan {
        home,
        outs,
        listens,
        accept_unsigned: args.accept_unsigned.clone(),
        exposure: Exposure::decide(remote, keyed, args.insecure),
        signing_key,
        state,
        wipe: args.wipe,
        param_files,
        scenario: args.scenario.clone(),
        training: args.training.clone(),
        speedup: args.speedup,
        sysid: (args.instance > 0).then(|| f64::from(args.instance) + 1.0),
        record: args.record.clone(),
        tlog_clock: if args.speedup == Speedup::Factor(1.0) {
            TlogClock::Wall
        } else {
            TlogClock::Simulated
        },
        signing_key_file: args.signing_key.clone(),
        exit_at_end: args.exit_at_end,
        video: super::video_plan(
            &args.videos,
            &args.thermals,
            args.instance,
            args.allow_remote,
        )?,
    })
}

fn loopback(port: u16) -> SocketAddr {
    SocketAddr::from(([127, 0, 0, 1], port))
}

/// `--out`: UDP targets (`none` skipped); none given: QGroundControl's port.
fn outs(given: &[String], port_offset: u16) -> Result<Vec<SocketAddr>, String> {
    if given.is_empty() {
        return Ok(vec![loopback(QGC_UDP_PORT.wrapping_add(port_offset))]);
    }
    let mut outs = Vec::new();
    for o in given.iter().filter(|o| *o != "none") {
        match o.parse::<Endpoint>()? {
            Endpoint::Udp(a) => outs.push(a),
            Endpoint::Tcp(_) => return Err(format!("--out {o}: only udp: targets")),
        }
    }
    Ok(outs)
}

/// `--signing-key FILE`: 64 hex digits, or a passphrase.
fn read_key(file: &Path) -> Result<[u8; 32], String> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| format!("{}: cannot read: {e}", file.display()))?;
    crate::mavlink::signing::key_from_file_text(&text)
        .map_err(|e| format!("{}: {e}", file.display()))
}

/// Where a recording goes: `--record DIR`, else a training session's own folder, else nowhere.
pub fn record_dir(record: Option<&Path>, task: Option<&str>, unix_us: u64) -> Option<PathBuf> {
    match (record, task) {
        (Some(dir), _) => Some(dir.to_path_buf()),
        (None, Some(name)) => Some(session_dir(name, unix_us)),
        (None, None) => None,
    }
}

/// A training session's default folder: `sessions/NAME-YYYYMMDDTHHMMSSZ` (UTC, to the second).
pub fn session_dir(task: &str, unix_us: u64) -> PathBuf {
    let stamp = crate::time::rfc3339_utc(unix_us).replace([':', '-'], "");
    let seconds = stamp.split('.').next().unwrap_or_default();
    PathBuf::from(format!("sessions/{task}-{seconds}Z"))
}

/// What `link::start` takes, and what the banner says of it.
pub struct Prepared {
    pub vehicle: SimVehicle,
    pub options: RunOptions,
    pub recording: Option<crate::record::Plan>,
    pub banner: StartFacts,
}

/// The shipped scenario whose site a plain run is at.
pub const DEFAULT_SITE_SCENARIO: &str = "paper";

/// Wipes, builds the vehicle, loads the scenario's site (the paper's by default) and the training task, chooses the
/// recording's folder and applies the exposure policy. `say` hears what the operator is told
/// on the way (the recording's folder, the `--insecure` warning).
pub fn prepare(
    plan: VehiclePlan,
    say: &mut dyn FnMut(&str),
) -> Result<Prepared, Box<dyn std::error::Error>> {
    if plan.wipe {
        plan.state.wipe()?;
    }
    let mut vehicle = SimVehicle::new(
        plan.param_files,
        Some(plan.state.params_file()),
        plan.home.origin,
        plan.home.heading_deg.to_radians(),
    )?;
    for warning in vehicle.params().warnings() {
        say(&format!("warning: {warning}"));
    }
    let restored = RestoredParam::of(&vehicle);
    // A plain run (neither --scenario nor --training, whose task brings its own) is at the
    // paper's site, so a newcomer's camera shows the building and a newcomer's shot is scored.
    let site_from = match (&plan.scenario, &plan.training) {
        (Some(name), _) => Some(name.as_str()),
        (None, None) => Some(DEFAULT_SITE_SCENARIO),
        (None, Some(_)) => None,
    };
    if let Some(name) = site_from {
        let file = &Shipped::Scenario.find(name)?;
        let site = Scenario::load(file)?.site().ok_or_else(|| {
            format!(
                "{}: no building to score against (needs target, launch_point and window)",
                file.display()
            )
        })?;
        vehicle.set_site(Some(site));
    }
    // A bad training file stops here, before anything listens.
    let task = match &plan.training {
        Some(name) => {
            let path = Shipped::Training
                .find(name)
                .map_err(|e| format!("--training {e}"))?;
            Some(TrainingTask::load(&path)?)
        }
        None => None,
    };
    // For this run only: the next one starts from its own command line.
    vehicle.set_param_unsaved(Key::SIM_SPEEDUP.index(), plan.speedup.as_param())?;
    if let Some(sysid) = plan.sysid {
        vehicle.set_param_unsaved(Key::VEHICLE_SYSID.index(), sysid)?;
    }
    let unix_epoch_us = crate::wall_clock::unix_micros();
    let dir = record_dir(
        plan.record.as_deref(),
        task.as_ref().map(|t| t.name.as_str()),
        unix_epoch_us,
    );
    let site = match (&task, &plan.scenario) {
        (Some(t), _) => Site::Training(t.name.clone()),
        (None, Some(name)) => Site::Scenario(name.clone()),
        (None, None) => Site::Default(DEFAULT_SITE_SCENARIO.into()),
    };
    let recording = match dir {
        Some(dir) => {
            crate::record::check_folder(&dir)?;
            say(&format!("recording the session in {}", dir.display()));
            Some(crate::record::Plan {
                dir,
                task,
                clock: plan.tlog_clock,
            })
        }
        None => None,
    };
    let banner = StartFacts {
        sysid: vehicle.autopilot().sysid(),
        state: plan.state.clone(),
        wiped: plan.wipe,
        restored,
        home: plan.home,
        site,
        speedup: plan.speedup,
        signing_key_file: plan.signing_key_file.clone(),
        recording: recording.as_ref().map(|r| r.dir.clone()),
        exit_at_end: plan.exit_at_end,
    };
    if let Some(warning) = plan.exposure.check()? {
        say(warning);
        tracing::warn!("insecure: remote links without signing");
    }
    let options = RunOptions {
        outs: plan.outs,
        listens: plan.listens,
        unix_epoch_us,
        signing_key: plan.signing_key,
        accept_unsigned: plan.accept_unsigned,
        signing_file: Some(plan.state.signing_file()),
        logs_dir: Some(plan.state.logs_dir()),
        photos_dir: Some(plan.state.photos_dir()),
        stop: Arc::new(Stop::default()),
        exit_at_end: plan.exit_at_end,
        video: plan.video,
    };
    Ok(Prepared {
        vehicle,
        options,
        recording,
        banner,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn args_in(state: &Path) -> VehicleArgs {
        VehicleArgs {
            state_dir: Some(state.to_path_buf()),
            ..VehicleArgs::default()
        }
    }

    fn tcp(text: &str) -> Endpoint {
        format!("tcp:{text}").parse().unwrap()
    }

    #[test]
    fn home_is_four_numbers_that_make_a_place_and_a_heading() {
        let home = Home::parse(DEFAULT_HOME).unwrap();
        assert_eq!(home.origin.lat_deg, -35.363261);
        assert_eq!(home.origin.lon_deg, 149.165230);
        assert_eq!(home.origin.alt_m, 584.0);
        assert_eq!(home.heading_deg, 353.0);
        assert_eq!(Home::parse(" 1, 2 ,3,4").unwrap().heading_deg, 4.0);
        assert_eq!(
            Home::parse("1,2,3").unwrap_err(),
            "--home 1,2,3: expected LAT,LON,ALT,HEADING (4 numbers, got 3)"
        );
        assert_eq!(
            Home::parse("1,x,3,4").unwrap_err(),
            "--home 1,x,3,4: the longitude `x` is not a number (degrees, east positive)"
        );
        // Each field is named with its range; both ends are allowed.
        for (bad, why) in [
            (
                "95,0,0,0",
                "the latitude 95 must be -90–90 (degrees, north positive)",
            ),
            (
                "0,181,0,0",
                "the longitude 181 must be -180–180 (degrees, east positive)",
            ),
            (
                "0,0,NaN,0",
                "the altitude NaN must be -1000–10000 (metres above mean sea level)",
            ),
            (
                "0,0,0,400",
                "the heading 400 must be 0–360 (degrees clockwise from north)",
            ),
            (
                "0,0,0,-1",
                "the heading -1 must be 0–360 (degrees clockwise from north)",
            ),
            (
                "0,0,0,inf",
                "the heading inf must be 0–360 (degrees clockwise from north)",
            ),
        ] {
            assert_eq!(
                Home::parse(bad).unwrap_err(),
                format!("--home {bad}: {why}")
            );
        }
        for good in ["-90,-180,-1000,0", "90,180,10000,360"] {
            assert!(Home::parse(good).is_ok(), "{good}");
        }
    }

    #[test]
    fn instance_is_0_to_253_and_a_refusal_says_why() {
        assert_eq!(parse_instance("0"), Ok(0));
        assert_eq!(parse_instance("253"), Ok(253));
        for bad in ["254", "6000", "-1", "x", "65536"] {
            assert_eq!(parse_instance(bad).unwrap_err(), INSTANCE_RULE, "{bad}");
        }
        assert!(INSTANCE_RULE.starts_with("must be 0–253 (system id = instance + 1"));
        // The plan refuses it too (a caller other than clap), naming the option.
        assert_eq!(
            plan(&VehicleArgs {
                instance: 6000,
                ..VehicleArgs::default()
            })
            .unwrap_err(),
            format!("--instance 6000: {INSTANCE_RULE}")
        );
        let last = plan(&VehicleArgs {
            instance: MAX_INSTANCE,
            ..VehicleArgs::default()
        })
        .unwrap();
        assert_eq!(last.sysid, Some(254.0));
        assert_eq!(last.outs, vec![loopback(14550 + 2530)]);
    }

    #[test]
    fn each_instance_has_its_own_ports_system_id_and_state() {
        let first = plan(&VehicleArgs::default()).unwrap();
        assert_eq!(first.outs, vec![loopback(14550)]);
        assert_eq!(first.listens, vec![tcp("127.0.0.1:5760")]);
        assert_eq!(first.sysid, None);
        assert_eq!(first.state, StateDir("sitl-state/instance-0".into()));
        assert_eq!(first.exposure, Exposure::Local);
        let third = plan(&VehicleArgs {
            instance: 2,
            ..VehicleArgs::default()
        })
        .unwrap();
        assert_eq!(third.outs, vec![loopback(14570)]);
        assert_eq!(third.listens, vec![tcp("127.0.0.1:5780")]);
        assert_eq!(third.sysid, Some(3.0));
        assert_eq!(third.state.0, PathBuf::from("sitl-state/instance-2"));
        // Given endpoints replace the defaults; `none` sends nowhere.
        let given = plan(&VehicleArgs {
            instance: 2,
            outs: vec!["none".into()],
            listens: vec![tcp("127.0.0.1:6000")],
            state_dir: Some("elsewhere".into()),
            ..VehicleArgs::default()
        })
        .unwrap();
        assert!(given.outs.is_empty());
        assert_eq!(given.listens, vec![tcp("127.0.0.1:6000")]);
        assert_eq!(
            given.state.signing_file(),
            PathBuf::from("elsewhere/signing.toml")
        );
        assert_eq!(
            given.state.params_file(),
            PathBuf::from("elsewhere/params.toml")
        );
    }

    #[test]
    fn out_takes_udp_targets_only() {
        let outs = |o: &[&str]| {
            plan(&VehicleArgs {
                outs: o.iter().map(|s| s.to_string()).collect(),
                ..VehicleArgs::default()
            })
            .map(|p| p.outs)
        };
        assert_eq!(
            outs(&["udp:127.0.0.1:1", "none", "udp:127.0.0.1:2"]).unwrap(),
            vec![loopback(1), loopback(2)]
        );
        assert_eq!(
            outs(&["tcp:127.0.0.1:1"]).unwrap_err(),
            "--out tcp:127.0.0.1:1: only udp: targets"
        );
        assert!(
            outs(&["udp:nowhere"])
                .unwrap_err()
                .starts_with("`udp:nowhere`")
        );
    }

    #[test]
    fn a_vehicle_other_hosts_reach_starts_signed_or_insecure_only() {
        let state = tempfile::tempdir().unwrap();
        let remote = VehicleArgs {
            listens: vec![tcp("0.0.0.0:5999")],
            ..args_in(state.path())
        };
        assert_eq!(
            plan(&remote).unwrap_err(),
            "refusing to listen on 0.0.0.0:5999: other hosts could reach the vehicle; pass \
             --allow-remote"
        );
        let allowed = VehicleArgs {
            allow_remote: true,
            ..remote
        };
        assert_eq!(plan(&allowed).unwrap().exposure, Exposure::RemoteUnsigned);
        let insecure = VehicleArgs {
            insecure: true,
            ..allowed.clone()
        };
        assert_eq!(plan(&insecure).unwrap().exposure, Exposure::RemoteInsecure);
        let key = state.path().join("key.txt");
        std::fs::write(&key, "a passphrase for the crew\n").unwrap();
        let keyed = VehicleArgs {
            signing_key: Some(key),
            ..allowed.clone()
        };
        assert_eq!(plan(&keyed).unwrap().exposure, Exposure::RemoteSigned);
        // A key stored by an earlier run counts as keyed.
        std::fs::write(state.path().join("signing.toml"), "").unwrap();
        assert_eq!(plan(&allowed).unwrap().exposure, Exposure::RemoteSigned);
        // Sending off this machine is being reachable too (no --allow-remote needed to send).
        let elsewhere = tempfile::tempdir().unwrap();
        let sends_away = VehicleArgs {
            outs: vec!["udp:192.0.2.1:14550".into()],
            ..args_in(elsewhere.path())
        };
        assert_eq!(
            plan(&sends_away).unwrap().exposure,
            Exposure::RemoteUnsigned
        );
    }

    #[test]
    fn accept_unsigned_names_one_of_the_endpoints() {
        let listen = tcp("127.0.0.1:6001");
        let out: Endpoint = "udp:127.0.0.1:6002".parse().unwrap();
        let with = |e: Endpoint| {
            plan(&VehicleArgs {
                listens: vec![listen],
                outs: vec![out.to_string()],
                accept_unsigned: vec![e],
                ..VehicleArgs::default()
            })
        };
        assert_eq!(with(listen).unwrap().accept_unsigned, vec![listen]);
        assert_eq!(with(out).unwrap().accept_unsigned, vec![out]);
        assert_eq!(
            with(tcp("127.0.0.1:6002")).unwrap_err(),
            "--accept-unsigned tcp:127.0.0.1:6002: not one of the --listen or --out endpoints"
        );
    }

    #[test]
    fn a_key_file_is_64_hex_digits_or_a_passphrase() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("key");
        let key_of = |text: &str| {
            std::fs::write(&file, text).unwrap();
            plan(&VehicleArgs {
                signing_key: Some(file.clone()),
                ..args_in(dir.path())
            })
            .map(|p| p.signing_key.unwrap())
        };
        let hex = "00112233445566778899aabbccddeeff00112233445566778899AABBCCDDEEFF\n";
        let key = key_of(hex).unwrap();
        assert_eq!(key[..4], [0x00, 0x11, 0x22, 0x33]);
        assert_eq!(key[31], 0xff);
        // SHA-256 of the trimmed passphrase, as MAVProxy derives it.
        assert_eq!(
            key_of("  secret \n").unwrap(),
            crate::mavlink::signing::key_from_passphrase("secret")
        );
        // 63 hex digits are a passphrase, not a short key.
        assert_eq!(
            key_of(&hex[..63]).unwrap(),
            crate::mavlink::signing::key_from_passphrase(&hex[..63])
        );
        let empty = key_of("\n").unwrap_err();
        assert!(empty.starts_with(&file.display().to_string()) && empty.contains("empty"));
        let missing = plan(&VehicleArgs {
            signing_key: Some(dir.path().join("absent")),
            ..args_in(dir.path())
        })
        .unwrap_err();
        assert!(missing.contains("absent: cannot read"), "{missing}");
    }

    #[test]
    fn the_tlog_runs_on_the_wall_clock_only_in_real_time() {
        let clock = |speedup| {
            plan(&VehicleArgs {
                speedup,
                ..VehicleArgs::default()
            })
            .unwrap()
            .tlog_clock
        };
        assert_eq!(clock(Speedup::Factor(1.0)), TlogClock::Wall);
        assert_eq!(clock(Speedup::Factor(2.0)), TlogClock::Simulated);
        assert_eq!(clock(Speedup::Max), TlogClock::Simulated);
    }

    #[test]
    fn a_session_folder_is_named_by_task_and_utc_second() {
        // 2023-11-14T22:13:20.123456Z
        let t = 1_700_000_000_123_456;
        assert_eq!(
            session_dir("paper", t),
            PathBuf::from("sessions/paper-20231114T221320Z")
        );
        assert_eq!(
            record_dir(None, Some("paper"), t),
            Some(PathBuf::from("sessions/paper-20231114T221320Z"))
        );
        assert_eq!(
            record_dir(Some(Path::new("mine")), Some("paper"), t),
            Some(PathBuf::from("mine"))
        );
        assert_eq!(
            record_dir(Some(Path::new("mine")), None, t),
            Some(PathBuf::from("mine"))
        );
        assert_eq!(record_dir(None, None, t), None);
    }

    #[test]
    fn wipe_forgets_parameters_mission_and_key_and_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        let state = StateDir(dir.path().to_path_buf());
        state.wipe().unwrap(); // nothing there yet: fine
        let other = dir.path().join("notes.txt");
        for f in [
            state.params_file(),
            state.mission_file(),
            state.signing_file(),
            other.clone(),
        ] {
            std::fs::write(f, "").unwrap();
        }
        state.wipe().unwrap();
        assert!(!state.params_file().exists());
        assert!(!state.mission_file().exists());
        assert!(!state.signing_file().exists());
        assert!(other.exists());
    }

    #[test]
    fn a_wiped_stored_key_does_not_count_as_keyed() {
        let state = tempfile::tempdir().unwrap();
        std::fs::write(state.path().join("signing.toml"), "").unwrap();
        let remote = VehicleArgs {
            listens: vec![tcp("0.0.0.0:5999")],
            allow_remote: true,
            ..args_in(state.path())
        };
        assert_eq!(plan(&remote).unwrap().exposure, Exposure::RemoteSigned);
        let wiped = VehicleArgs {
            wipe: true,
            ..remote
        };
        assert_eq!(plan(&wiped).unwrap().exposure, Exposure::RemoteUnsigned);
    }

    #[test]
    fn prepare_builds_the_vehicle_the_plan_describes() {
        let dir = tempfile::tempdir().unwrap();
        let stored = dir.path().join("params.toml");
        let args = VehicleArgs {
            instance: 4,
            speedup: Speedup::Factor(3.0),
            ..args_in(dir.path())
        };
        let takeoff_alt = |args: &VehicleArgs| {
            std::fs::write(&stored, "[vehicle]\ntakeoff_alt_m = 7\n").unwrap();
            let mut prepared = prepare(plan(args).unwrap(), &mut |s| panic!("said {s}")).unwrap();
            assert_eq!(prepared.vehicle.autopilot().sysid(), 5);
            assert_eq!(prepared.vehicle.config().sim.speedup, 3.0);
            // The command line's speedup and system id are this run's, never saved.
            assert_eq!(
                prepared.vehicle.take_param_overlay(),
                None,
                "nothing to save"
            );
            assert_eq!(prepared.banner.sysid, 5);
            assert_eq!(prepared.options.outs, vec![loopback(14590)]);
            assert_eq!(
                prepared.options.signing_file,
                Some(dir.path().join("signing.toml"))
            );
            assert!(prepared.recording.is_none());
            prepared.vehicle.params().get(Key::VEHICLE_TAKEOFF_ALT_M)
        };
        // The stored overlay is read after the files; --wipe removes it first.
        assert_eq!(takeoff_alt(&args), 7.0);
        assert!(stored.exists());
        let wiped = takeoff_alt(&VehicleArgs { wipe: true, ..args });
        assert_ne!(wiped, 7.0);
        assert!(!stored.exists());
    }

    #[test]
    fn prepare_refuses_an_unsigned_reachable_vehicle_last_and_makes_no_folder() {
        let dir = tempfile::tempdir().unwrap();
        let session = dir.path().join("session");
        let args = VehicleArgs {
            listens: vec![tcp("0.0.0.0:0")],
            allow_remote: true,
            training: Some("paper".into()),
            record: Some(session.clone()),
            ..args_in(dir.path())
        };
        let mut heard = Vec::new();
        let err = prepare(plan(&args).unwrap(), &mut |s| heard.push(s.to_string()))
            .err()
            .unwrap();
        assert_eq!(err.to_string(), super::super::exposure::REFUSAL);
        assert_eq!(
            heard,
            vec![format!("recording the session in {}", session.display())]
        );
        assert!(!session.exists());
        // --insecure: it starts, warned.
        heard.clear();
        let insecure = VehicleArgs {
            insecure: true,
            ..args
        };
        let prepared =
            prepare(plan(&insecure).unwrap(), &mut |s| heard.push(s.to_string())).unwrap();
        assert_eq!(heard[1], super::super::exposure::INSECURE_WARNING);
        let recording = prepared.recording.unwrap();
        assert_eq!(recording.dir, session);
        assert_eq!(recording.task.unwrap().name, "paper");
    }

    #[test]
    fn a_plain_run_is_at_the_papers_site_and_a_scenario_brings_its_own() {
        let dir = tempfile::tempdir().unwrap();
        let site_of = |scenario: Option<&str>, training: Option<&str>| {
            let args = VehicleArgs {
                scenario: scenario.map(Into::into),
                training: training.map(Into::into),
                ..args_in(dir.path())
            };
            let prepared = prepare(plan(&args).unwrap(), &mut |_| {}).unwrap();
            prepared.vehicle.site()
        };
        let plain = site_of(None, None).expect("the paper's site");
        // The paper: launch point 32 m up over home, the window 3 m west (paper y left).
        assert!((plain.launch_point - Vector3::new(0.0, 0.0, -32.0)).norm() < 1e-9);
        assert!((plain.facade.window_centre - Vector3::new(0.0, -3.0, -32.0)).norm() < 1e-9);
        assert_eq!(site_of(Some("paper-wind"), None), Some(plain));
        assert_eq!(site_of(None, Some("paper")), None, "the task sets it later");
    }

    #[test]
    fn prepare_names_a_missing_scenario_or_task() {
        let dir = tempfile::tempdir().unwrap();
        let with = |scenario: Option<&str>, training: Option<&str>| {
            let args = VehicleArgs {
                scenario: scenario.map(Into::into),
                training: training.map(Into::into),
                ..args_in(dir.path())
            };
            prepare(plan(&args).unwrap(), &mut |_| {})
                .err()
                .unwrap()
                .to_string()
        };
        assert!(
            with(Some("nope"), None).starts_with("nope: no such file, and no shipped scenario")
        );
        assert!(
            with(None, Some("nope"))
                .starts_with("--training nope: no such file, and no shipped training task")
        );
    }
}
