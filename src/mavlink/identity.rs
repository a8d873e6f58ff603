//! How the vehicle presents itself: ArduCopter's identity and mode numbers. The one place that
//! maps `FlightMode` to `custom_mode` (a PX4 profile would be a second table here).

use crate::vehicle::FlightMode;

/// ArduCopter's custom_mode numbers.
pub fn arducopter_mode_number(mode: FlightMode) -> u32 {
    match mode {
        FlightMode::Stabilize => 0,
        FlightMode::AltHold => 2,
        FlightMode::Auto => 3,
        FlightMode::Guided => 4,
        FlightMode::Loiter => 5,
        FlightMode::Rtl => 6,
        FlightMode::Land => 9,
        FlightMode::Brake => 17,
    }
}

/// The mode for an ArduCopter custom_mode number, if this vehicle has it.
pub fn mode_from_arducopter_number(number: u32) -> Option<FlightMode> {
    FlightMode::ALL
        .into_iter()
        .find(|m| arducopter_mode_number(*m) == number)
}

/// The component id of the autopilot.
pub const AUTOPILOT_COMPONENT: u8 = 1;

/// Version reported in AUTOPILOT_VERSION: major.minor.patch, release type "official" (0xff).
pub const FLIGHT_SW_VERSION: u32 = (4 << 24) | (5 << 16) | 0xff; // 4.5.0, patch 0

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_and_match_arducopter() {
        for m in FlightMode::ALL {
            assert_eq!(
                mode_from_arducopter_number(arducopter_mode_number(m)),
                Some(m)
            );
        }
        assert_eq!(arducopter_mode_number(FlightMode::Guided), 4);
        assert_eq!(arducopter_mode_number(FlightMode::Brake), 17);
        assert_eq!(mode_from_arducopter_number(1), None); // ACRO is not offered
    }
}
