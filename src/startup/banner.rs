//! The start-up banner: what the vehicle is, every endpoint it sends to and listens on, what
//! its state folder gave back, where it is and how fast it runs — the lines ArduPilot SITL's
//! console prints, so a newcomer sees what a run will do without `RUST_LOG`. Plain text, a
//! line each; `main` prints it (and emphasises the SIGNING ACTIVE line on a terminal).
//!
//! Built from what `prepare` decided (`StartFacts`) and what `link::start` found and bound
//! (`StartReport`): a new kind of endpoint adds its `link::Bound` there and gets its line here.

use std::path::{Path, PathBuf};

use crate::link::{Bound, KeyOrigin, Speedup, StartReport};
use crate::sim::SimVehicle;

use super::{Home, StateDir};

/// Restored parameters listed by name; past this many, a count.
pub const LISTED_PARAMS: usize = 10;
/// The first word of the line that says unsigned commands are dropped.
pub const SIGNING_ACTIVE: &str = "SIGNING ACTIVE";
/// Where the text after a label starts (the widest label, `MAVLink listens on`, and a space).
const LABEL: usize = 19;

/// A parameter the state folder set to another value than the parameter files: its MAVLink
/// name and value (MAVLink units), as `param show` would print it.
#[derive(Clone, Debug, PartialEq)]
pub struct RestoredParam {
    pub name: &'static str,
    pub value: f64,
}

impl RestoredParam {
    /// What `vehicle`'s state folder changed (call before the command line sets anything).
    pub fn of(vehicle: &SimVehicle) -> Vec<RestoredParam> {
        vehicle
            .restored_params()
            .into_iter()
            .map(|(def, value)| RestoredParam {
                name: def.mav_name,
                value: value * def.mav_scale,
            })
            .collect()
    }
}

/// Which building rockets are scored against.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Site {
    None,
    /// Neither `--scenario` nor `--training`: the paper's site, so a newcomer's shot is scored.
    Default(String),
    /// `--scenario NAME`.
    Scenario(String),
    /// `--training NAME`: the task's own site.
    Training(String),
}

/// What the start decided, for the banner.
#[derive(Clone, Debug, PartialEq)]
pub struct StartFacts {
    pub sysid: u8,
    pub state: StateDir,
    /// `--wipe` forgot what was saved.
    pub wiped: bool,
    pub restored: Vec<RestoredParam>,
    pub home: Home,
    pub site: Site,
    pub speedup: Speedup,
    /// `--signing-key` as given.
    pub signing_key_file: Option<PathBuf>,
    /// The recording's folder.
    pub recording: Option<PathBuf>,
    pub exit_at_end: bool,
}

/// The banner, a line each (no colour, no trailing newline).
pub fn banner(facts: &StartFacts, link: &StartReport) -> Vec<String> {
    let mut lines = vec![format!(
        "firedrone-sitl {}: ArduCopter-compatible MAVLink 2 vehicle, system id {}",
        env!("CARGO_PKG_VERSION"),
        facts.sysid
    )];
    lines.extend(link.endpoints.iter().map(endpoint_line));
    lines.extend(state_lines(facts, link));
    if let Some(origin) = &link.restored.signing {
        lines.push(signing_active(origin, facts));
    }
    lines.push(labelled("home", &home_text(&facts.home)));
    lines.push(labelled("site", &site_text(&facts.site)));
    lines.push(labelled("speedup", &speedup_text(facts.speedup)));
    if let Some(dir) = &facts.recording {
        lines.push(labelled("recording", &recording_text(dir, facts)));
    }
    lines
}

/// `label` padded to the column, then at least one space, then `text`.
fn labelled(label: &str, text: &str) -> String {
    format!("{label:<width$} {text}", width = LABEL - 1)
}

/// `MAVLink sends to   udp:127.0.0.1:14550`: a line per endpoint, whatever it carries.
fn endpoint_line(b: &Bound) -> String {
    let label = format!("{} {}", b.carries, b.direction.words());
    if b.note.is_empty() {
        labelled(&label, &b.address)
    } else {
        labelled(&label, &format!("{} ({})", b.address, b.note))
    }
}

/// The state folder, then what each of its files gave back.
fn state_lines(facts: &StartFacts, link: &StartReport) -> Vec<String> {
    let folder = facts.state.0.display();
    let stored_key = matches!(link.restored.signing, Some(KeyOrigin::Stored(_)));
    let nothing = facts.restored.is_empty() && link.restored.mission.is_none() && !stored_key;
    let head = match (facts.wiped, nothing) {
        (true, _) => format!("{folder} (wiped by --wipe: nothing restored)"),
        (false, true) => format!("{folder} (nothing restored)"),
        (false, false) => format!("{folder} (restored: --wipe forgets it)"),
    };
    let mut lines = vec![labelled("state folder", &head)];
    if !facts.restored.is_empty() {
        lines.extend(param_lines(&facts.restored, &facts.state.params_file()));
    }
    match &link.restored.mission {
        Some(Ok(n)) => lines.push(labelled(
            "  mission",
            &format!("{n} item{} (mission.toml)", plural(*n)),
        )),
        Some(Err(e)) => lines.push(labelled("  mission", &format!("not restored: {e}"))),
        None => {}
    }
    if stored_key {
        lines.push(labelled("  signing key", "signing.toml"));
    }
    lines
}

/// `  parameters  2 differ from the defaults (params.toml):`, then `name = value` each, up to
/// `LISTED_PARAMS`, then how many more.
fn param_lines(restored: &[RestoredParam], file: &Path) -> Vec<String> {
    let n = restored.len();
    let mut lines = vec![labelled(
        "  parameters",
        &format!(
            "{n} differ{} from the defaults (params.toml):",
            if n == 1 { "s" } else { "" }
        ),
    )];
    lines.extend(
        restored
            .iter()
            .take(LISTED_PARAMS)
            .map(|p| format!("    {} = {}", p.name, crate::params::format_number(p.value))),
    );
    if n > LISTED_PARAMS {
        lines.push(format!(
            "    … and {} more (firedrone-sitl params --params {} lists them all)",
            n - LISTED_PARAMS,
            file.display()
        ));
    }
    lines
}

/// The one unmissable line of a keyed start.
fn signing_active(origin: &KeyOrigin, facts: &StartFacts) -> String {
    let from = match (origin, &facts.signing_key_file) {
        (KeyOrigin::Stored(file), _) => format!("{}, stored by an earlier run", file.display()),
        (KeyOrigin::CommandLine, Some(file)) => format!("--signing-key {}", file.display()),
        (KeyOrigin::CommandLine, None) => "--signing-key".into(),
    };
    format!(
        "{SIGNING_ACTIVE}: unsigned commands are dropped (key from {from}; --wipe or a zero key \
         turns it off)"
    )
}

fn home_text(home: &Home) -> String {
    format!(
        "{}, {}, {} m above sea level, heading {}°",
        home.origin.lat_deg, home.origin.lon_deg, home.origin.alt_m, home.heading_deg
    )
}

fn site_text(site: &Site) -> String {
    match site {
        Site::None => "no building: shots are not scored (--scenario NAME scores them)".into(),
        Site::Default(name) => format!(
            "scenario {name}'s building (the default; --scenario NAME for another): shots are scored"
        ),
        Site::Scenario(name) => format!("scenario {name}'s building: shots are scored"),
        Site::Training(name) => format!("training task {name}'s building: shots are scored"),
    }
}

fn speedup_text(speedup: Speedup) -> String {
    match speedup {
        Speedup::Factor(1.0) => "1 (real time)".into(),
        Speedup::Factor(f) => format!("{f} (simulated seconds per wall second)"),
        Speedup::Max => "max (as fast as the machine runs)".into(),
    }
}

fn recording_text(dir: &Path, facts: &StartFacts) -> String {
    let end = match (&facts.site, facts.exit_at_end) {
        (Site::Training(_), false) => {
            "; at the session's end the debrief is written and the vehicle runs on"
        }
        (Site::Training(_), true) => "; the process exits at the session's end (--exit-at-end)",
        _ => "; the debrief is written at Ctrl-C",
    };
    format!("{}{end}", dir.display())
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::{Direction, Restored};

    fn facts() -> StartFacts {
        StartFacts {
            sysid: 1,
            state: StateDir("sitl-state/instance-0".into()),
            wiped: false,
            restored: Vec::new(),
            home: Home::parse(super::super::DEFAULT_HOME).unwrap(),
            site: Site::None,
            speedup: Speedup::Factor(1.0),
            signing_key_file: None,
            recording: None,
            exit_at_end: false,
        }
    }

    fn mavlink(direction: Direction, address: &str) -> Bound {
        Bound {
            carries: "MAVLink",
            direction,
            address: address.into(),
            note: String::new(),
        }
    }

    fn default_link() -> StartReport {
        StartReport {
            endpoints: vec![
                mavlink(Direction::SendsTo, "udp:127.0.0.1:14550"),
                mavlink(Direction::ListensOn, "tcp:127.0.0.1:5760"),
            ],
            restored: Restored::default(),
        }
    }

    #[test]
    fn a_fresh_start_says_what_it_is_where_it_talks_and_that_nothing_was_restored() {
        let lines = banner(&facts(), &default_link());
        assert_eq!(
            lines,
            vec![
                format!(
                    "firedrone-sitl {}: ArduCopter-compatible MAVLink 2 vehicle, system id 1",
                    env!("CARGO_PKG_VERSION")
                ),
                "MAVLink sends to   udp:127.0.0.1:14550".to_string(),
                "MAVLink listens on tcp:127.0.0.1:5760".into(),
                "state folder       sitl-state/instance-0 (nothing restored)".into(),
                "home               -35.363261, 149.16523, 584 m above sea level, heading 353°"
                    .into(),
                "site               no building: shots are not scored (--scenario NAME scores \
                 them)"
                    .into(),
                "speedup            1 (real time)".into(),
            ]
        );
    }

    #[test]
    fn every_endpoint_gets_a_line_of_its_own_with_its_note() {
        let mut link = default_link();
        link.endpoints.push(Bound {
            carries: "video",
            direction: Direction::SendsTo,
            address: "udp:127.0.0.1:5600".into(),
            note: "RTP".into(),
        });
        link.endpoints.push(Bound {
            note: "unsigned accepted (--accept-unsigned)".into(),
            ..mavlink(Direction::ListensOn, "udp:127.0.0.1:14551")
        });
        let lines = banner(&facts(), &link);
        assert_eq!(lines[1], "MAVLink sends to   udp:127.0.0.1:14550");
        assert_eq!(lines[2], "MAVLink listens on tcp:127.0.0.1:5760");
        assert_eq!(lines[3], "video sends to     udp:127.0.0.1:5600 (RTP)");
        assert_eq!(
            lines[4],
            "MAVLink listens on udp:127.0.0.1:14551 (unsigned accepted (--accept-unsigned))"
        );
        assert!(lines[5].starts_with("state folder"));
    }

    #[test]
    fn restored_parameters_are_listed_up_to_ten_then_counted() {
        let names = [
            "LNCH_ROUNDS",
            "SIM_WIND_SPD",
            "SIM_WIND_DIR",
            "SIM_WIND_TURB",
            "SIM_GPS_DISABLE",
            "SIM_BARO_RND",
            "SIM_GPS_NOISE",
            "SIM_ACC_RND",
            "SIM_GYR_RND",
            "SIM_MAG_RND",
            "WPNAV_SPEED",
            "RTL_ALT",
        ];
        let mut f = facts();
        f.restored = names[..2]
            .iter()
            .zip([2.0, 7.5])
            .map(|(&name, value)| RestoredParam { name, value })
            .collect();
        let lines = banner(&f, &default_link());
        assert_eq!(
            lines[3..7],
            [
                "state folder       sitl-state/instance-0 (restored: --wipe forgets it)",
                "  parameters       2 differ from the defaults (params.toml):",
                "    LNCH_ROUNDS = 2",
                "    SIM_WIND_SPD = 7.5",
            ]
        );
        assert!(lines[7].starts_with("home "), "{}", lines[7]);
        f.restored = names
            .iter()
            .map(|&name| RestoredParam { name, value: 1.0 })
            .collect();
        let lines = banner(&f, &default_link());
        assert_eq!(
            lines[4],
            "  parameters       12 differ from the defaults (params.toml):"
        );
        assert_eq!(lines[5], "    LNCH_ROUNDS = 1");
        assert_eq!(lines[14], "    SIM_MAG_RND = 1");
        assert_eq!(
            lines[15],
            "    … and 2 more (firedrone-sitl params --params \
             sitl-state/instance-0/params.toml lists them all)"
        );
        assert!(lines[16].starts_with("home"));
    }

    #[test]
    fn a_stored_mission_and_key_are_listed_and_the_key_gets_the_signing_active_line() {
        let mut link = default_link();
        link.restored = Restored {
            signing: Some(KeyOrigin::Stored(
                "sitl-state/instance-0/signing.toml".into(),
            )),
            mission: Some(Ok(5)),
        };
        let lines = banner(&facts(), &link);
        assert_eq!(
            lines[3..7],
            [
                "state folder       sitl-state/instance-0 (restored: --wipe forgets it)",
                "  mission          5 items (mission.toml)",
                "  signing key      signing.toml",
                "SIGNING ACTIVE: unsigned commands are dropped (key from \
                 sitl-state/instance-0/signing.toml, stored by an earlier run; --wipe or a zero \
                 key turns it off)",
            ]
        );
        // One SIGNING ACTIVE line, never more.
        assert_eq!(
            lines.iter().filter(|l| l.contains(SIGNING_ACTIVE)).count(),
            1
        );
        link.restored.mission = Some(Err("item 3: bad frame".into()));
        assert_eq!(
            banner(&facts(), &link)[4],
            "  mission          not restored: item 3: bad frame"
        );
    }

    #[test]
    fn a_key_from_the_command_line_names_its_file_and_lists_nothing_restored() {
        let mut f = facts();
        f.signing_key_file = Some("key.txt".into());
        let mut link = default_link();
        link.restored.signing = Some(KeyOrigin::CommandLine);
        let lines = banner(&f, &link);
        assert_eq!(
            lines[3],
            "state folder       sitl-state/instance-0 (nothing restored)"
        );
        assert_eq!(
            lines[4],
            "SIGNING ACTIVE: unsigned commands are dropped (key from --signing-key key.txt; \
             --wipe or a zero key turns it off)"
        );
    }

    #[test]
    fn no_key_no_signing_line_and_a_wipe_says_so() {
        let mut f = facts();
        f.wiped = true;
        let lines = banner(&f, &default_link());
        assert!(
            lines.iter().all(|l| !l.contains(SIGNING_ACTIVE)),
            "{lines:?}"
        );
        assert_eq!(
            lines[3],
            "state folder       sitl-state/instance-0 (wiped by --wipe: nothing restored)"
        );
    }

    #[test]
    fn the_site_the_speedup_and_a_recording_are_said() {
        let mut f = facts();
        f.home = Home::parse("51.5,-0.1,20,90").unwrap();
        f.site = Site::Training("paper".into());
        f.speedup = Speedup::Factor(10.0);
        f.recording = Some("sessions/paper-20240101T000000Z".into());
        let lines = banner(&f, &default_link());
        let tail: Vec<&str> = lines[lines.len() - 4..]
            .iter()
            .map(String::as_str)
            .collect();
        assert_eq!(
            tail,
            [
                "home               51.5, -0.1, 20 m above sea level, heading 90°",
                "site               training task paper's building: shots are scored",
                "speedup            10 (simulated seconds per wall second)",
                "recording          sessions/paper-20240101T000000Z; at the session's end the \
                 debrief is written and the vehicle runs on",
            ]
        );
        f.exit_at_end = true;
        f.speedup = Speedup::Max;
        f.site = Site::Scenario("paper".into());
        let lines = banner(&f, &default_link());
        let n = lines.len();
        assert_eq!(
            lines[n - 3],
            "site               scenario paper's building: shots are scored"
        );
        assert_eq!(
            lines[n - 2],
            "speedup            max (as fast as the machine runs)"
        );
        assert_eq!(
            lines[n - 1],
            "recording          sessions/paper-20240101T000000Z; the debrief is written at Ctrl-C"
        );
    }

    #[test]
    fn no_line_carries_a_control_character() {
        let mut f = facts();
        f.restored = vec![RestoredParam {
            name: "LNCH_ROUNDS",
            value: 2.0,
        }];
        let mut link = default_link();
        link.restored.signing = Some(KeyOrigin::CommandLine);
        for line in banner(&f, &link) {
            assert!(!line.chars().any(char::is_control), "{line:?}");
        }
    }
}
