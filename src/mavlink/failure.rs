//! MAV_CMD_INJECT_FAILURE (420, common.xml; what MAVSDK's Failure plugin sends): FAILURE_UNIT
//! and FAILURE_TYPE numbers to the vehicle's `InjectedFaults`. Sensors take OK, OFF, STUCK and
//! WRONG; the battery OK, OFF and WRONG; motors OK and OFF; anything else is UNSUPPORTED.

use crate::faults::{InjectedFaults, SensorFault};

/// Why a failure cannot be injected, as the command's result: UNSUPPORTED or DENIED.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Refused {
    Unsupported(String),
    Denied(String),
}

const UNITS: [(u32, &str); 7] = [
    (0, "gyro"),
    (1, "accel"),
    (2, "mag"),
    (3, "baro"),
    (4, "GPS"),
    (100, "battery"),
    (101, "motor"),
];
const TYPES: [&str; 8] = [
    "OK",
    "OFF",
    "STUCK",
    "GARBAGE",
    "WRONG",
    "SLOW",
    "DELAYED",
    "INTERMITTENT",
];

/// The faults after applying (param1 unit, param2 type, param3 instance) to `current`.
pub fn apply(
    unit: f32,
    kind: f32,
    instance: f32,
    current: InjectedFaults,
) -> Result<(InjectedFaults, String), Refused> {
    let whole = |x: f32| (x.is_finite() && x >= 0.0 && x.fract() == 0.0).then_some(x as u32);
    let (Some(unit), Some(kind), Some(instance)) = (whole(unit), whole(kind), whole(instance))
    else {
        return Err(Refused::Denied(format!(
            "Inject failure: unit {unit}, type {kind}, instance {instance} must be whole numbers"
        )));
    };
    let unit_name = UNITS
        .iter()
        .find(|(u, _)| *u == unit)
        .map(|(_, n)| *n)
        .ok_or_else(|| {
            Refused::Unsupported(format!("Inject failure: unit {unit} not simulated"))
        })?;
    let type_name = TYPES
        .get(kind as usize)
        .copied()
        .ok_or_else(|| Refused::Unsupported(format!("Inject failure: type {kind} unknown")))?;
    let fault = match kind {
        0 => SensorFault::Ok,
        1 => SensorFault::Off,
        2 => SensorFault::Stuck,
        4 => SensorFault::Wrong,
        _ => {
            return Err(Refused::Unsupported(format!(
                "Inject failure: {unit_name} {type_name} not simulated"
            )));
        }
    };
    let mut f = current;
    match unit {
        0 => f.gyro = fault,
        1 => f.accel = fault,
        2 => f.mag = fault,
        3 => f.baro = fault,
        4 => f.gps = fault,
        100 => {
            if fault == SensorFault::Stuck {
                return Err(Refused::Unsupported(
                    "Inject failure: battery STUCK not simulated".into(),
                ));
            }
            f.battery = fault;
        }
        _ => {
            // Motors: instance 1–4 is the ArduCopter output, 0 every motor.
            let bits = match instance {
                0 => 0b1111,
                1..=4 => 1u8 << (instance - 1),
                _ => {
                    return Err(Refused::Denied(format!(
                        "Inject failure: no motor {instance} (1-4, 0 all)"
                    )));
                }
            };
            match fault {
                SensorFault::Ok => f.motors_off &= !bits,
                SensorFault::Off => f.motors_off |= bits,
                _ => {
                    return Err(Refused::Unsupported(format!(
                        "Inject failure: motor {type_name} not simulated"
                    )));
                }
            }
        }
    }
    let what = if unit == 101 && instance > 0 {
        format!("{unit_name} {instance}")
    } else {
        unit_name.to_string()
    };
    Ok((f, format!("Failure injected: {what} {type_name}")))
}
