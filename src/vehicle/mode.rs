//! Flight modes as the autopilot knows them. Their numbers on the wire live in
//! `crate::mavlink::identity`, the one place that maps them.

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FlightMode {
    Stabilize,
    AltHold,
    Auto,
    Guided,
    Loiter,
    Rtl,
    Land,
    Brake,
}

impl FlightMode {
    pub const ALL: [FlightMode; 8] = [
        FlightMode::Stabilize,
        FlightMode::AltHold,
        FlightMode::Auto,
        FlightMode::Guided,
        FlightMode::Loiter,
        FlightMode::Rtl,
        FlightMode::Land,
        FlightMode::Brake,
    ];

    pub fn name(self) -> &'static str {
        match self {
            FlightMode::Stabilize => "STABILIZE",
            FlightMode::AltHold => "ALT_HOLD",
            FlightMode::Auto => "AUTO",
            FlightMode::Guided => "GUIDED",
            FlightMode::Loiter => "LOITER",
            FlightMode::Rtl => "RTL",
            FlightMode::Land => "LAND",
            FlightMode::Brake => "BRAKE",
        }
    }

    /// Whether the position controller flies the vehicle in this mode.
    pub fn controls_position(self) -> bool {
        !matches!(self, FlightMode::Stabilize | FlightMode::AltHold)
    }

    /// Whether the mode needs a horizontal position estimate (ArduCopter's requires_GPS).
    pub fn requires_position(self) -> bool {
        matches!(
            self,
            FlightMode::Guided
                | FlightMode::Loiter
                | FlightMode::Auto
                | FlightMode::Rtl
                | FlightMode::Brake
        )
    }

    /// Whether the vehicle may be armed in this mode (ArduCopter refuses RTL, LAND and AUTO).
    pub fn armable(self) -> bool {
        !matches!(self, FlightMode::Rtl | FlightMode::Land | FlightMode::Auto)
    }
}
