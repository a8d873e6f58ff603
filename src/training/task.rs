//! A training task (`--training FILE`): the site, the time limit, the instructor's scheduled
//! events and the procedure rules with their penalties. Checked completely at start: a bad
//! file names the file, the key and the value, and nothing starts.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::debrief::{RuleInfo, Site, SitePoint, TaskInfo};
use crate::dynamics::Facade;
use crate::sim::scenario::{Point, Window, facade_of, parameter_changes};
pub use crate::vocab::RuleKind;

/// "At the launch point" means within this distance of it unless the task says otherwise, m.
const DEFAULT_LAUNCH_RADIUS_M: f64 = 1.0;

/// What a scheduled event waits for, besides a time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Trigger {
    /// The vehicle first leaves the ground.
    Airborne,
    /// The launcher is first armed.
    LauncherArmed,
    /// The first rocket leaves.
    Fired,
    /// The vehicle first comes within `launch_point_radius_m` of the launch point.
    AtLaunchPoint,
}

impl Trigger {
    pub const ALL: [Trigger; 4] = [
        Trigger::Airborne,
        Trigger::LauncherArmed,
        Trigger::Fired,
        Trigger::AtLaunchPoint,
    ];

    pub fn word(self) -> &'static str {
        match self {
            Trigger::Airborne => "airborne",
            Trigger::LauncherArmed => "launcher_armed",
            Trigger::Fired => "fired",
            Trigger::AtLaunchPoint => "at_launch_point",
        }
    }
}

/// What each rule asks of the operator, in the task's words (the rule's word is the house's
/// vocabulary: `crate::vocab::RuleKind`).
impl RuleKind {
    /// What the rule asks of the operator.
    pub fn text(self, radius_m: f64) -> String {
        match self {
            RuleKind::LauncherArmedAway => {
                format!("arm the launcher only within {radius_m} m of the launch point")
            }
            RuleKind::FireRefused => "fire only when the interlocks allow it".into(),
            RuleKind::FenceBreach => "stay inside the fence".into(),
            RuleKind::Failsafe => "fly without triggering a failsafe".into(),
            RuleKind::TimeLimit => "finish within the time limit".into(),
            RuleKind::MissedShot => "put every rocket through the window".into(),
            RuleKind::NotFired => "fire the rocket".into(),
            RuleKind::Crash => "do not crash".into(),
        }
    }
}

/// `[[rules]]` as written.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct RuleEntry {
    rule: String,
    penalty: f64,
}

/// `[[events]]` as written.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct EventEntry {
    at_s: Option<f64>,
    when: Option<String>,
    #[serde(default)]
    delay_s: f64,
    #[serde(default)]
    note: String,
    set: toml::Table,
}

/// The file as written.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct TaskFile {
    name: String,
    #[serde(default)]
    description: String,
    time_limit_s: f64,
    target: Point,
    launch_point: Point,
    window: Window,
    launch_point_radius_m: Option<f64>,
    #[serde(default)]
    events: Vec<EventEntry>,
    #[serde(default)]
    rules: Vec<RuleEntry>,
}

/// When a scheduled event happens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Schedule {
    /// Simulated seconds from the start of the session.
    At(f64),
    /// This long after the trigger first happens, s.
    After(Trigger, f64),
}

/// A scheduled instructor event: parameter changes at a time or after a trigger.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskEvent {
    pub schedule: Schedule,
    pub note: String,
    /// (registry index, value in file units), checked.
    pub changes: Vec<(usize, f64)>,
    /// The same by the name the file used, in the file's units (for the debrief).
    pub named: Vec<(String, f64)>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rule {
    pub kind: RuleKind,
    pub penalty: f64,
}

/// A checked training task.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainingTask {
    pub file: PathBuf,
    pub name: String,
    pub description: String,
    pub time_limit_s: f64,
    pub target: Point,
    pub launch_point: Point,
    pub window: Window,
    pub launch_point_radius_m: f64,
    pub facade: Facade,
    pub events: Vec<TaskEvent>,
    pub rules: Vec<Rule>,
}

/// A training file that cannot be used: which file, and what in it.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct TaskError {
    pub file: PathBuf,
    pub message: String,
}

impl TrainingTask {
    /// Reads and checks a training file (a path, or `builtin:params/training/…`).
    pub fn load(path: &Path) -> Result<Self, TaskError> {
        let text = crate::builtin::read(path).map_err(|e| TaskError {
            file: path.into(),
            message: format!("cannot read: {e}"),
        })?;
        Self::parse(path, &text)
    }

    pub fn parse(path: &Path, text: &str) -> Result<Self, TaskError> {
        let invalid = |message: String| TaskError {
            file: path.into(),
            message,
        };
        let f: TaskFile = toml::from_str(text).map_err(|e| invalid(e.to_string()))?;
        check(f, path).map_err(invalid)
    }

    pub fn rule(&self, kind: RuleKind) -> Option<&Rule> {
        self.rules.iter().find(|r| r.kind == kind)
    }

    /// The task as the debrief records it.
    pub fn info(&self) -> TaskInfo {
        TaskInfo {
            name: self.name.clone(),
            description: self.description.clone(),
            file: self.file.display().to_string(),
            time_limit_s: self.time_limit_s,
            rules: self
                .rules
                .iter()
                .map(|r| RuleInfo {
                    rule: r.kind.word().into(),
                    penalty: r.penalty,
                    text: r.kind.text(self.launch_point_radius_m),
                })
                .collect(),
        }
    }

    pub fn site(&self) -> Site {
        site_of(self.target, self.launch_point, self.window)
    }
}

/// A site as a debrief records it (paper frame, origin at home), from a task's or a
/// scenario's target, launch point and window.
pub fn site_of(target: Point, launch_point: Point, window: Window) -> Site {
    let p = |p: Point| SitePoint {
        x_m: p.x_m,
        y_m: p.y_m,
        z_m: p.z_m,
    };
    Site {
        target: p(target),
        launch_point: p(launch_point),
        width_m: window.width_m,
        height_m: window.height_m,
    }
}

/// The one of `all` whose word is `word`; else every word, for the error.
fn by_word<T: Copy>(all: &[T], name: fn(T) -> &'static str, word: &str) -> Result<T, String> {
    all.iter()
        .copied()
        .find(|&x| name(x) == word)
        .ok_or_else(|| all.iter().map(|&x| name(x)).collect::<Vec<_>>().join(", "))
}

fn finite_point(key: &str, p: Point) -> Result<(), String> {
    for (axis, v) in [("x_m", p.x_m), ("y_m", p.y_m), ("z_m", p.z_m)] {
        if !v.is_finite() {
            return Err(format!("key `{key}.{axis}` = {v}: must be finite"));
        }
    }
    Ok(())
}

fn check(f: TaskFile, path: &Path) -> Result<TrainingTask, String> {
    if f.name.trim().is_empty() {
        return Err("key `name` = \"\": needs a name".into());
    }
    if !(f.time_limit_s > 0.0 && f.time_limit_s <= 86_400.0) {
        return Err(format!(
            "key `time_limit_s` = {}: must be in (0, 86400] s",
            f.time_limit_s
        ));
    }
    finite_point("target", f.target)?;
    finite_point("launch_point", f.launch_point)?;
    let w = f.window;
    if !(w.width_m > 0.0 && w.height_m > 0.0 && w.width_m.is_finite() && w.height_m.is_finite()) {
        return Err(format!(
            "key `window` = {} × {} m: both must be > 0",
            w.width_m, w.height_m
        ));
    }
    let facade = facade_of(f.target, f.launch_point, f.window).ok_or_else(|| {
        "key `launch_point`: directly above or below the target, so the wall has no direction"
            .to_string()
    })?;
    let radius = f.launch_point_radius_m.unwrap_or(DEFAULT_LAUNCH_RADIUS_M);
    if !(radius > 0.0 && radius.is_finite()) {
        return Err(format!(
            "key `launch_point_radius_m` = {radius}: must be > 0 m"
        ));
    }
    let mut events = Vec::new();
    for (i, e) in f.events.iter().enumerate() {
        let key = |k: &str| format!("events[{i}].{k}");
        let schedule = match (e.at_s, &e.when) {
            (Some(t), None) if t.is_finite() && t >= 0.0 => Schedule::At(t),
            (Some(t), None) => return Err(format!("key `{}` = {t}: must be ≥ 0 s", key("at_s"))),
            (None, Some(w)) => {
                let trigger = by_word(&Trigger::ALL, Trigger::word, w).map_err(|names| {
                    format!("key `{}` = \"{w}\": not a trigger ({names})", key("when"))
                })?;
                Schedule::After(trigger, e.delay_s)
            }
            (Some(_), Some(_)) => {
                return Err(format!(
                    "key `{}`: give `at_s` or `when`, not both",
                    format_args!("events[{i}]")
                ));
            }
            (None, None) => {
                return Err(format!(
                    "key `events[{i}]`: needs `at_s = SECONDS` or `when = \"airborne\" | \"launcher_armed\" | \"fired\" | \"at_launch_point\"`"
                ));
            }
        };
        if !(e.delay_s.is_finite() && e.delay_s >= 0.0) {
            return Err(format!(
                "key `{}` = {}: must be ≥ 0 s",
                key("delay_s"),
                e.delay_s
            ));
        }
        if e.at_s.is_some() && e.delay_s != 0.0 {
            return Err(format!(
                "key `{}` = {}: only with `when` (add it to `at_s`)",
                key("delay_s"),
                e.delay_s
            ));
        }
        if e.set.is_empty() {
            return Err(format!("key `{}` = {{}}: sets nothing", key("set")));
        }
        let changes =
            parameter_changes(&e.set).map_err(|m| format!("key `{}`: {m}", key("set")))?;
        let named = e
            .set
            .iter()
            .map(|(k, v)| {
                (
                    k.clone(),
                    v.as_float()
                        .or(v.as_integer().map(|n| n as f64))
                        .unwrap_or(f64::NAN),
                )
            })
            .collect();
        events.push(TaskEvent {
            schedule,
            note: e.note.clone(),
            changes,
            named,
        });
    }
    let mut rules: Vec<Rule> = Vec::new();
    for (i, r) in f.rules.iter().enumerate() {
        let kind = by_word(RuleKind::ALL, RuleKind::word, &r.rule).map_err(|names| {
            format!(
                "key `rules[{i}].rule` = \"{}\": not a rule (one of {names})",
                r.rule
            )
        })?;
        if rules.iter().any(|x| x.kind == kind) {
            return Err(format!(
                "key `rules[{i}].rule` = \"{}\": given twice",
                r.rule
            ));
        }
        if !(0.0..=100.0).contains(&r.penalty) {
            return Err(format!(
                "key `rules[{i}].penalty` = {}: must be 0–100 points",
                r.penalty
            ));
        }
        rules.push(Rule {
            kind,
            penalty: r.penalty,
        });
    }
    Ok(TrainingTask {
        file: path.into(),
        name: f.name,
        description: f.description,
        time_limit_s: f.time_limit_s,
        target: f.target,
        launch_point: f.launch_point,
        window: f.window,
        launch_point_radius_m: radius,
        facade,
        events,
        rules,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
name = "t"
time_limit_s = 100
launch_point = { x_m = 0, y_m = 0, z_m = 32 }
target = { x_m = 0, y_m = 3, z_m = 32 }
window = { width_m = 1.2, height_m = 1.0 }

[[events]]
when = "at_launch_point"
delay_s = 2
set = { SIM_WIND_SPD = 4 }

[[events]]
at_s = 30
set = { SIM_GPS1_ENABLE = 0 }

[[rules]]
rule = "missed_shot"
penalty = 40
"#;

    fn parse(text: &str) -> Result<TrainingTask, String> {
        TrainingTask::parse(Path::new("task.toml"), text).map_err(|e| e.to_string())
    }

    /// GOOD with `from` replaced by `to`; the error it gives.
    fn refused(from: &str, to: &str) -> String {
        assert!(GOOD.contains(from), "{from}");
        parse(&GOOD.replace(from, to)).expect_err("refused")
    }

    #[test]
    fn a_good_task_parses_with_its_schedule_and_rules() {
        let t = parse(GOOD).unwrap();
        assert_eq!(t.launch_point_radius_m, 1.0);
        assert_eq!(
            t.events[0].schedule,
            Schedule::After(Trigger::AtLaunchPoint, 2.0)
        );
        assert_eq!(t.events[1].schedule, Schedule::At(30.0));
        let (i, v) = t.events[0].changes[0];
        assert_eq!(
            (crate::params::PARAMS[i].mav_name, v),
            ("SIM_WIND_SPD", 4.0)
        );
        assert_eq!(t.rule(RuleKind::MissedShot).unwrap().penalty, 40.0);
        assert!(t.rule(RuleKind::Crash).is_none());
        // The wall faces the launch point: its normal points east (NED y +), away from the
        // window 3 m west.
        assert!((t.facade.normal - nalgebra::Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn every_bad_value_is_refused_with_the_file_key_and_value() {
        for (from, to, wants) in [
            (
                "time_limit_s = 100",
                "time_limit_s = -5",
                "`time_limit_s` = -5",
            ),
            ("penalty = 40", "penalty = 140", "`rules[0].penalty` = 140"),
            (
                "rule = \"missed_shot\"",
                "rule = \"speeding\"",
                "`rules[0].rule` = \"speeding\"",
            ),
            (
                "when = \"at_launch_point\"",
                "when = \"landed\"",
                "`events[0].when` = \"landed\"",
            ),
            (
                "SIM_WIND_SPD = 4",
                "SIM_WIND_SPEED = 4",
                "`events[0].set`: `SIM_WIND_SPEED`",
            ),
            (
                "SIM_WIND_SPD = 4",
                "SIM_WIND_SPD = 400",
                "`SIM_WIND_SPD` = 400",
            ),
            ("delay_s = 2", "delay_s = -1", "`events[0].delay_s` = -1"),
            ("at_s = 30", "at_s = -30", "`events[1].at_s` = -30"),
            ("width_m = 1.2", "width_m = 0", "`window` = 0 × 1 m"),
            ("y_m = 3, z_m = 32", "y_m = 0, z_m = 40", "`launch_point`"),
        ] {
            let e = refused(from, to);
            assert!(e.starts_with("task.toml: "), "{e}");
            assert!(e.contains(wants), "{to}: {e}");
        }
        // Unknown keys and wrong types: toml names the key and shows the value.
        let e = refused("time_limit_s = 100", "time_limit = 100");
        assert!(e.contains("time_limit"), "{e}");
        let e = refused("time_limit_s = 100", "time_limit_s = \"long\"");
        assert!(e.contains("time_limit_s") && e.contains("\"long\""), "{e}");
        // Both or neither of at_s and when.
        let e = refused("at_s = 30", "at_s = 30\nwhen = \"fired\"");
        assert!(e.contains("`events[1]`") && e.contains("not both"), "{e}");
        let e = refused("at_s = 30", "note = \"x\"");
        assert!(e.contains("`events[1]`") && e.contains("at_s"), "{e}");
        let e = refused(
            "[[rules]]\nrule = \"missed_shot\"",
            "[[rules]]\nrule = \"crash\"\npenalty = 1\n[[rules]]\nrule = \"crash\"",
        );
        assert!(e.contains("given twice"), "{e}");
    }

    #[test]
    fn the_shipped_tasks_load() {
        for name in crate::builtin::training_names() {
            let t = TrainingTask::load(&crate::builtin::training(name)).unwrap();
            assert_eq!(t.name, name);
            assert!(
                t.rules.len() == RuleKind::ALL.len(),
                "{name}: every rule priced"
            );
            assert!(!t.events.is_empty(), "{name}: an instructor event");
        }
    }
}
