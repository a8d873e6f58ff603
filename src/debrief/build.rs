//! From a session's journal to its debrief, scored. A pure function of the journal lines, so
//! the debrief written at the end of a session and the one `firedrone-sitl debrief` rebuilds
//! from the files are the same.

use std::collections::BTreeMap;

use super::model::*;
use crate::vocab::{EndReason, RuleKind};

/// What `build` needs besides the journal.
pub struct Sources {
    /// The files the debrief was built from.
    pub files: Vec<String>,
    /// The record's length when the journal has no end line (from the flight log or tlog), s.
    pub duration_s: Option<f64>,
}

/// The debrief of a journal. Without a start line (a foreign tlog gives one; an empty journal
/// does not) the session is described as unknown. Scoring: 100 less each violation's penalty,
/// never below 0; `not_fired` is judged here, at the end, from the shots.
pub fn build(lines: &[JournalLine], sources: Sources) -> Debrief {
    let mut start = None;
    let mut end = None;
    let (mut shots, mut events, mut violations, mut timeline) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut last_t: f64 = 0.0;
    for line in lines {
        match line {
            JournalLine::Start(s) => start = Some(s.clone()),
            JournalLine::Timeline(e) => {
                last_t = last_t.max(e.t_s);
                timeline.push(e.clone())
            }
            JournalLine::Event(e) => {
                last_t = last_t.max(e.t_s);
                events.push(e.clone())
            }
            JournalLine::Shot(s) => {
                last_t = last_t.max(s.t_s);
                shots.push(s.clone())
            }
            JournalLine::Violation(v) => {
                last_t = last_t.max(v.t_s);
                violations.push(v.clone())
            }
            JournalLine::End { t_s, reason } => end = Some((*t_s, *reason)),
        }
    }
    let start = start.unwrap_or_else(|| JournalStart {
        start_utc: String::new(),
        start_unix_us: 0,
        vehicle: VehicleInfo {
            sysid: 0,
            software: "unknown".into(),
            autopilot: "unknown".into(),
        },
        task: None,
        site: None,
        params_changed: Vec::new(),
    });
    let duration_s = match &end {
        Some((t, _)) => *t,
        None => sources.duration_s.unwrap_or(last_t).max(last_t),
    };
    if let Some(task) = &start.task
        && shots.is_empty()
        && let Some(rule) = task
            .rules
            .iter()
            .find(|r| r.rule == RuleKind::NotFired.word())
        && !violations
            .iter()
            .any(|v| v.rule == RuleKind::NotFired.word())
    {
        violations.push(Violation {
            t_s: duration_s,
            rule: rule.rule.clone(),
            text: "the session ended without a rocket fired".into(),
            penalty: rule.penalty,
        });
    }
    let by_time = |a: &f64, b: &f64| a.total_cmp(b);
    timeline.sort_by(|a, b| by_time(&a.t_s, &b.t_s));
    events.sort_by(|a, b| by_time(&a.t_s, &b.t_s));
    violations.sort_by(|a, b| by_time(&a.t_s, &b.t_s));
    shots.sort_by(|a, b| by_time(&a.t_s, &b.t_s));
    let score = start.task.as_ref().map(|task| score(task, &violations));
    Debrief {
        schema: SCHEMA.into(),
        session: SessionInfo {
            start_utc: start.start_utc,
            start_unix_us: start.start_unix_us,
            duration_s,
            vehicle: start.vehicle,
            task: start.task,
            site: start.site,
            params_changed: start.params_changed,
            end: end.map_or(EndReason::Incomplete, |(_, r)| r),
            sources: sources.files,
        },
        score,
        shots,
        events,
        violations,
        timeline,
    }
}

/// The score: one deduction per rule broken, in the task's rule order.
fn score(task: &TaskInfo, violations: &[Violation]) -> Score {
    let mut by_rule: BTreeMap<&str, (u32, f64, f64, Vec<String>)> = BTreeMap::new();
    for v in violations {
        let e = by_rule
            .entry(v.rule.as_str())
            .or_insert((0, v.penalty, 0.0, Vec::new()));
        e.0 += 1;
        e.2 += v.penalty;
        e.3.push(format!("{} at {}", v.text, clock(v.t_s)));
    }
    let order = |rule: &str| {
        task.rules
            .iter()
            .position(|r| r.rule == rule)
            .unwrap_or(usize::MAX)
    };
    let mut deductions: Vec<Deduction> = by_rule
        .into_iter()
        .map(|(rule, (count, each, points, what))| {
            let asked = task
                .rules
                .iter()
                .find(|r| r.rule == rule)
                .map_or(String::new(), |r| format!("{}: ", r.text));
            Deduction {
                rule: rule.into(),
                count,
                penalty_each: each,
                points,
                reason: format!("{asked}{}", what.join("; ")),
            }
        })
        .collect();
    deductions.sort_by_key(|d| order(&d.rule));
    let lost: f64 = deductions.iter().map(|d| d.points).sum();
    Score {
        points: (100.0 - lost).clamp(0.0, 100.0),
        max: 100.0,
        deductions,
    }
}

/// Seconds as m:ss.s.
pub fn clock(t_s: f64) -> String {
    if !t_s.is_finite() || t_s < 0.0 {
        return format!("{t_s}");
    }
    let tenths = (t_s * 10.0).round() as u64;
    format!("{}:{:02}.{}", tenths / 600, (tenths / 10) % 60, tenths % 10)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vocab::ShotResult;

    fn task() -> TaskInfo {
        TaskInfo {
            name: "t".into(),
            description: String::new(),
            file: "t.toml".into(),
            time_limit_s: 100.0,
            rules: vec![
                RuleInfo {
                    rule: "missed_shot".into(),
                    penalty: 40.0,
                    text: "put every rocket through the window".into(),
                },
                RuleInfo {
                    rule: "fire_refused".into(),
                    penalty: 10.0,
                    text: "fire only when the interlocks allow it".into(),
                },
                RuleInfo {
                    rule: "not_fired".into(),
                    penalty: 60.0,
                    text: "fire the rocket".into(),
                },
            ],
        }
    }

    fn start() -> JournalLine {
        JournalLine::Start(JournalStart {
            start_utc: "2026-12-15T00:00:00.000Z".into(),
            start_unix_us: 1,
            vehicle: VehicleInfo {
                sysid: 1,
                software: "x".into(),
                autopilot: "y".into(),
            },
            task: Some(task()),
            site: None,
            params_changed: vec![],
        })
    }

    fn violation(t_s: f64, rule: &str, penalty: f64) -> JournalLine {
        JournalLine::Violation(Violation {
            t_s,
            rule: rule.into(),
            text: format!("{rule} happened"),
            penalty,
        })
    }

    fn no_sources() -> Sources {
        Sources {
            files: vec![],
            duration_s: None,
        }
    }

    #[test]
    fn each_violation_costs_its_penalty_and_is_explained() {
        let shot = JournalLine::Shot(Shot {
            round: 1,
            t_s: 50.0,
            result: ShotResult::HitWall,
            miss_m: Some(0.8),
            impact_right_m: Some(0.8),
            impact_up_m: Some(0.0),
            speed_mps: 0.1,
            tilt_deg: 2.0,
            from_launch_point_m: Some(0.2),
            launch_frame: None,
        });
        let lines = vec![
            start(),
            violation(40.0, "fire_refused", 10.0),
            violation(45.0, "fire_refused", 10.0),
            shot,
            violation(50.0, "missed_shot", 40.0),
            JournalLine::End {
                t_s: 90.0,
                reason: EndReason::SessionOver,
            },
        ];
        let d = build(&lines, no_sources());
        let s = d.score.expect("a task is scored");
        assert_eq!(s.points, 40.0);
        assert_eq!(s.deductions.len(), 2);
        // In the task's rule order: missed_shot first.
        assert_eq!(s.deductions[0].rule, "missed_shot");
        assert_eq!(s.deductions[1].count, 2);
        assert_eq!(s.deductions[1].points, 20.0);
        assert!(
            s.deductions[1].reason.contains("0:40.0"),
            "{}",
            s.deductions[1].reason
        );
        assert_eq!(d.session.duration_s, 90.0);
        assert_eq!(d.session.end, "session_over");
    }

    #[test]
    fn no_shot_is_judged_at_the_end_and_the_score_never_goes_below_zero() {
        let lines = vec![
            start(),
            violation(10.0, "fire_refused", 10.0),
            violation(11.0, "fire_refused", 10.0),
            violation(12.0, "fire_refused", 10.0),
            violation(13.0, "fire_refused", 10.0),
            violation(14.0, "fire_refused", 10.0),
        ];
        let d = build(
            &lines,
            Sources {
                files: vec!["session.jsonl".into()],
                duration_s: Some(120.0),
            },
        );
        let s = d.score.unwrap();
        assert_eq!(s.points, 0.0, "110 points lost, the score stops at 0");
        let not_fired = d.violations.iter().find(|v| v.rule == "not_fired").unwrap();
        assert_eq!(not_fired.t_s, 120.0);
        assert_eq!(d.session.end, "incomplete");
    }

    #[test]
    fn without_a_task_nothing_is_scored() {
        let d = build(&[], no_sources());
        assert!(d.score.is_none());
        assert_eq!(d.schema, SCHEMA);
        assert_eq!(d.session.vehicle.software, "unknown");
    }

    #[test]
    fn clock_format() {
        assert_eq!(clock(0.0), "0:00.0");
        assert_eq!(clock(75.44), "1:15.4");
        assert_eq!(clock(3599.96), "60:00.0");
    }
}
