//! The words the house shares: what became of a shot, what a journal entry is, which rule was
//! broken, why a record ended. Each is an enum with one spelling per variant (`word()`, which
//! is also its serde name), so training, sweeps, the tlog reader, the debrief and the scenario
//! summary say the same thing the same way. The vehicle's shot sentences (STATUSTEXT) are formatted and parsed
//! side by side here (`ShotText`). Plain data at the bottom of the house, like `time.rs`:
//! it imports nothing of the crate.

/// An enum whose variants each have one word: `word()`, `from_word()`, `ALL`, `Display`, serde
/// as that word (an unknown word is refused, naming the ones expected), and comparison with a
/// `&str` (a kind equals its word).
macro_rules! words {
    (
        $(#[$meta:meta])*
        pub enum $name:ident {
            $($(#[$vmeta:meta])* $variant:ident = $word:literal,)+
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum $name {
            $($(#[$vmeta])* $variant,)+
        }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];

            /// The one spelling: in files, on the wire, in reports.
            pub fn word(self) -> &'static str {
                match self {
                    $($name::$variant => $word,)+
                }
            }

            pub fn from_word(word: &str) -> Option<Self> {
                Self::ALL.iter().copied().find(|v| v.word() == word)
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.word())
            }
        }

        impl PartialEq<&str> for $name {
            fn eq(&self, other: &&str) -> bool {
                self.word() == *other
            }
        }

        impl PartialEq<str> for $name {
            fn eq(&self, other: &str) -> bool {
                self.word() == other
            }
        }

        impl serde::Serialize for $name {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.word())
            }
        }

        impl<'de> serde::Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let word = String::deserialize(d)?;
                Self::from_word(&word).ok_or_else(|| {
                    serde::de::Error::unknown_variant(&word, &[$($word),+])
                })
            }
        }
    };
}

mod journal;
mod shot;

pub use journal::{EndReason, EventKind, Failsafe, RuleKind, TimelineKind};
pub use shot::{NOT_SCORED_TEXT, Outcome, ShotResult, ShotText};
