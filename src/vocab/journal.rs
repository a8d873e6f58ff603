//! The words of a session's journal (session.jsonl) and its debrief (debrief.json): what kind
//! an entry is, which failsafe an event is, and why the record ended.

words! {
    /// What a timeline entry is.
    pub enum TimelineKind {
        /// A flight mode, the first one included.
        Mode = "mode",
        Armed = "armed",
        Disarmed = "disarmed",
        /// Took off.
        Airborne = "airborne",
        Landed = "landed",
        LauncherArmed = "launcher_armed",
        LauncherSafe = "launcher_safe",
        /// A rocket left (the text names its result).
        Fire = "fire",
        /// A fire command refused, with the reason.
        FireRefused = "fire_refused",
        Crash = "crash",
        /// The external autopilot started again (`physics`: ArduCopter's frame count went
        /// back) and the world with it.
        Restart = "restart",
    }
}

words! {
    /// What an event is.
    pub enum EventKind {
        /// Scheduled in the training file.
        Instructor = "instructor",
        /// A SIM_* PARAM_SET (or a failure injected) from a GCS during the session.
        InstructorLive = "instructor_live",
        /// A failsafe started (its text is a `Failsafe`'s).
        Failsafe = "failsafe",
    }
}

words! {
    /// A training task's rule (`[[rules]]` in the training file; a violation's and a
    /// deduction's `rule`). Each breach costs the rule's penalty.
    pub enum RuleKind {
        /// The launcher armed farther than `launch_point_radius_m` from the launch point.
        LauncherArmedAway = "launcher_armed_away",
        /// A fire command refused by an interlock (each one).
        FireRefused = "fire_refused",
        /// A fence breached (each breach).
        FenceBreach = "fence_breach",
        /// A GCS, battery or EKF failsafe (each one; fence breaches are their own rule).
        Failsafe = "failsafe",
        /// The session still going when the time limit passes.
        TimeLimit = "time_limit",
        /// A rocket that did not go through the window (each one).
        MissedShot = "missed_shot",
        /// The session ended without a rocket fired (judged at the end, by the debrief).
        NotFired = "not_fired",
        /// The vehicle crashed (the crash check disarmed it, or it hit the ground).
        Crash = "crash",
    }
}

words! {
    /// Why a record ends.
    pub enum EndReason {
        /// Ctrl-C or SIGTERM.
        Signal = "signal",
        /// The training session is over (the vehicle flew, landed and disarmed).
        SessionOver = "session_over",
        /// PREFLIGHT_REBOOT_SHUTDOWN: shut down.
        Shutdown = "shutdown",
        /// PREFLIGHT_REBOOT_SHUTDOWN: reboot (a recorded session ends with the vehicle's power).
        Reboot = "reboot",
        /// No end line: the process was killed, and the debrief was rebuilt from what was on
        /// disk. Only a debrief says this; a journal never does.
        Incomplete = "incomplete",
    }
}

/// A failsafe as a failsafe event says it (the session recorder, and the tlog reader from
/// the vehicle's STATUSTEXT).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Failsafe {
    Gcs,
    Radio,
    Battery,
    Ekf,
    Fence,
}

impl Failsafe {
    /// The event's text.
    pub fn text(self) -> &'static str {
        match self {
            Failsafe::Gcs => "GCS failsafe",
            Failsafe::Radio => "Radio failsafe",
            Failsafe::Battery => "Battery failsafe",
            Failsafe::Ekf => "EKF failsafe",
            Failsafe::Fence => "Fence breached",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_are_their_words_in_json_and_unknown_words_are_refused() {
        assert_eq!(
            serde_json::to_string(&[TimelineKind::LauncherArmed, TimelineKind::FireRefused])
                .unwrap(),
            r#"["launcher_armed","fire_refused"]"#
        );
        for &k in TimelineKind::ALL {
            let back: TimelineKind = serde_json::from_str(&format!("\"{k}\"")).unwrap();
            assert_eq!(back, k);
        }
        for &k in EventKind::ALL {
            assert_eq!(EventKind::from_word(k.word()), Some(k));
        }
        let words: Vec<&str> = EndReason::ALL.iter().map(|r| r.word()).collect();
        assert_eq!(
            words,
            ["signal", "session_over", "shutdown", "reboot", "incomplete"]
        );
        let err = serde_json::from_str::<EventKind>("\"weather\"").unwrap_err();
        assert!(err.to_string().contains("instructor_live"), "{err}");
        assert!(serde_json::from_str::<EndReason>("3").is_err());
        assert!(EventKind::Failsafe == "failsafe" && EventKind::Instructor != "failsafe");
    }
}
