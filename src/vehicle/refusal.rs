//! Why the vehicle refused a request: shared by the autopilot and the launcher (below both).

/// Why a request was refused, in words an operator understands.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Refusal(pub String);

impl Refusal {
    pub(super) fn new(s: impl Into<String>) -> Self {
        Self(s.into())
    }
}
