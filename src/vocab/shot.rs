//! What became of a shot: the rocket's flight (`Outcome`), the scorer's word for a shot or a
//! run (`ShotResult`), and the vehicle's sentences about it (`ShotText`).

/// Where a rocket went (`crate::dynamics::fly`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Outcome {
    /// Went through the window.
    ThroughWindow,
    /// Hit the wall beside the window.
    HitWall,
    /// Came down before reaching the wall.
    HitGround,
    /// Flew away from the wall, or too long.
    Missed,
}

impl Outcome {
    pub const ALL: [Outcome; 4] = [
        Outcome::ThroughWindow,
        Outcome::HitWall,
        Outcome::HitGround,
        Outcome::Missed,
    ];

    /// The scorer's word (`ShotResult`).
    pub fn word(self) -> &'static str {
        ShotResult::from(self).word()
    }

    /// In a sentence: the scenario summary's "rocket through the window, …" and the vehicle's
    /// STATUSTEXT.
    pub fn phrase(self) -> &'static str {
        match self {
            Outcome::ThroughWindow => "through the window",
            Outcome::HitWall => "hit the wall",
            Outcome::HitGround => "fell short",
            Outcome::Missed => "missed",
        }
    }
}

words! {
    /// The scorer's word for a shot (debrief.json, session.jsonl) or a sweep's run (runs.csv,
    /// summary.json).
    pub enum ShotResult {
        ThroughWindow = "through_window",
        HitWall = "hit_wall",
        /// The rocket came down before the wall (`Outcome::HitGround`).
        Short = "short",
        /// The rocket flew away from the wall, or for too long.
        Missed = "missed",
        /// Fired with no site to score it against.
        NotScored = "not_scored",
        /// No rocket left: a sweep's vehicle never got steady at the launch point, crashed,
        /// or could not fly the drawn parameters.
        NotFired = "not_fired",
    }
}

impl From<Outcome> for ShotResult {
    fn from(outcome: Outcome) -> Self {
        match outcome {
            Outcome::ThroughWindow => ShotResult::ThroughWindow,
            Outcome::HitWall => ShotResult::HitWall,
            Outcome::HitGround => ShotResult::Short,
            Outcome::Missed => ShotResult::Missed,
        }
    }
}

/// What the vehicle says when a rocket was fired without a site to score it.
pub const NOT_SCORED_TEXT: &str = "No target facade defined: impact not scored";

/// A shot's STATUSTEXT, as the simulated vehicle says it (`sentence`) and as a tlog reader
/// reads it back (`parse`): the two sides of one format, kept together.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShotText {
    /// "Rocket {round} fired, {loaded} left" (a vehicle may say less after "fired").
    Fired { round: u32, loaded: Option<u32> },
    /// "Rocket {round}: …": through the window or on the wall with the distance from the
    /// window's centre (2 decimals), fell short, or missed the building.
    Result {
        round: u32,
        outcome: Outcome,
        miss_m: Option<f64>,
    },
    /// [`NOT_SCORED_TEXT`].
    NotScored,
}

impl ShotText {
    /// The sentence. A result through the window or on the wall without a distance is said
    /// as a miss (the scorer always gives one).
    pub fn sentence(&self) -> String {
        match *self {
            ShotText::Fired {
                round,
                loaded: Some(loaded),
            } => format!("Rocket {round} fired, {loaded} left"),
            ShotText::Fired {
                round,
                loaded: None,
            } => format!("Rocket {round} fired"),
            ShotText::Result {
                round,
                outcome,
                miss_m,
            } => {
                let said = match (outcome, miss_m) {
                    (Outcome::ThroughWindow, Some(m)) => {
                        format!("{}, {m:.2} m from centre", outcome.phrase())
                    }
                    (Outcome::HitWall, Some(m)) => {
                        format!("{} {m:.2} m from window centre", outcome.phrase())
                    }
                    (Outcome::HitGround, _) => format!("{} (ground)", outcome.phrase()),
                    _ => format!("{} the building", Outcome::Missed.phrase()),
                };
                format!("Rocket {round}: {said}")
            }
            ShotText::NotScored => NOT_SCORED_TEXT.into(),
        }
    }

    /// What a STATUSTEXT says about a shot; None when it says nothing about one.
    pub fn parse(text: &str) -> Option<ShotText> {
        // Up to the colon: what follows may be worded differently.
        let not_scored = NOT_SCORED_TEXT
            .split_once(':')
            .map_or("", |(start, _)| start);
        if text.starts_with(not_scored) {
            return Some(ShotText::NotScored);
        }
        let rest = text.strip_prefix("Rocket ")?;
        let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
        let round: u32 = rest[..digits].parse().ok()?;
        let rest = &rest[digits..];
        if let Some(fired) = rest.strip_prefix(" fired") {
            let loaded = fired
                .trim_start_matches(',')
                .split_whitespace()
                .next()
                .and_then(|n| n.parse().ok());
            return Some(ShotText::Fired { round, loaded });
        }
        let rest = rest.strip_prefix(": ")?;
        let metres = |s: &str| {
            s.split_whitespace()
                .next()
                .and_then(|m| m.parse::<f64>().ok())
                .filter(|m| m.is_finite())
        };
        let after = |outcome: Outcome, sep: &str| {
            rest.strip_prefix(outcome.phrase())
                .and_then(|r| r.strip_prefix(sep))
        };
        let (outcome, miss_m) = if let Some(r) = after(Outcome::ThroughWindow, ", ") {
            (Outcome::ThroughWindow, metres(r))
        } else if let Some(r) = after(Outcome::HitWall, " ") {
            (Outcome::HitWall, metres(r))
        } else if rest.starts_with(Outcome::HitGround.phrase()) {
            (Outcome::HitGround, None)
        } else if rest.starts_with(Outcome::Missed.phrase()) {
            (Outcome::Missed, None)
        } else {
            return None;
        };
        Some(ShotText::Result {
            round,
            outcome,
            miss_m,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_sentence_the_vehicle_says_parses_back_to_itself() {
        let said = [
            (
                ShotText::Fired {
                    round: 1,
                    loaded: Some(0),
                },
                "Rocket 1 fired, 0 left",
            ),
            (
                ShotText::Fired {
                    round: 12,
                    loaded: None,
                },
                "Rocket 12 fired",
            ),
            (
                ShotText::Result {
                    round: 1,
                    outcome: Outcome::ThroughWindow,
                    miss_m: Some(0.18),
                },
                "Rocket 1: through the window, 0.18 m from centre",
            ),
            (
                ShotText::Result {
                    round: 2,
                    outcome: Outcome::HitWall,
                    miss_m: Some(2.41),
                },
                "Rocket 2: hit the wall 2.41 m from window centre",
            ),
            (
                ShotText::Result {
                    round: 3,
                    outcome: Outcome::HitGround,
                    miss_m: None,
                },
                "Rocket 3: fell short (ground)",
            ),
            (
                ShotText::Result {
                    round: 4,
                    outcome: Outcome::Missed,
                    miss_m: None,
                },
                "Rocket 4: missed the building",
            ),
            (ShotText::NotScored, NOT_SCORED_TEXT),
        ];
        for (shot, text) in said {
            assert_eq!(shot.sentence(), text);
            assert_eq!(ShotText::parse(text), Some(shot), "{text}");
        }
    }

    #[test]
    fn distances_are_said_to_the_centimetre_and_odd_results_as_a_miss() {
        let shot = ShotText::Result {
            round: 5,
            outcome: Outcome::HitWall,
            miss_m: Some(1.234_567),
        };
        assert_eq!(
            ShotText::parse(&shot.sentence()),
            Some(ShotText::Result {
                round: 5,
                outcome: Outcome::HitWall,
                miss_m: Some(1.23),
            })
        );
        let no_distance = ShotText::Result {
            round: 6,
            outcome: Outcome::ThroughWindow,
            miss_m: None,
        };
        assert_eq!(no_distance.sentence(), "Rocket 6: missed the building");
    }

    #[test]
    fn other_texts_say_nothing_about_a_shot() {
        for text in [
            "",
            "Rocket",
            "Rocket x fired",
            "Rocket 99999999999 fired",
            "Rocket 1: exploded",
            "Rocket 1 - through the window",
            "Fire: moving at 2.49 m/s (LNCH_MAX_SPD 0.50)",
            "Launcher armed",
        ] {
            assert_eq!(ShotText::parse(text), None, "{text:?}");
        }
        // A result without a readable distance keeps its outcome.
        assert_eq!(
            ShotText::parse("Rocket 2: hit the wall far from window centre"),
            Some(ShotText::Result {
                round: 2,
                outcome: Outcome::HitWall,
                miss_m: None
            })
        );
    }

    #[test]
    fn outcomes_have_the_scorers_words_and_results_round_trip() {
        let words: Vec<&str> = Outcome::ALL.iter().map(|o| o.word()).collect();
        assert_eq!(words, ["through_window", "hit_wall", "short", "missed"]);
        for &r in ShotResult::ALL {
            assert_eq!(ShotResult::from_word(r.word()), Some(r));
            let json = serde_json::to_string(&r).unwrap();
            assert_eq!(json, format!("\"{r}\""));
            assert_eq!(serde_json::from_str::<ShotResult>(&json).unwrap(), r);
        }
        let err = serde_json::from_str::<ShotResult>("\"bullseye\"").unwrap_err();
        assert!(err.to_string().contains("through_window"), "{err}");
        assert!(ShotResult::Short == "short" && ShotResult::NotFired != "short");
    }
}
