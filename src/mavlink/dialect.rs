//! The firedrone dialect (`mavlink/firedrone.xml`: ardupilotmega.xml plus the rocket launcher's
//! commands and LAUNCHER_STATUS), generated in the `firedrone-dialect` crate. Every MAVLink
//! message and enum this crate uses comes from here.

pub use firedrone_dialect::*;
