//! ArduPilot's JSON physics interface (libraries/SITL/SIM_JSON.cpp), sans-IO: the real
//! ArduCopter flies the paper's vehicle. ArduCopter sends its servo outputs each frame
//! (`packet`); the outputs drive the ESCs and the launcher (`servos`); the world runs one frame
//! without our autopilot (`sim::ExternalWorld`) and the state goes back as one line of JSON
//! (`reply`), in lockstep (`lockstep`). `parm` derives ArduCopter's parameters for the airframe.
//!
//! A wire protocol at the level of `mavlink`, above `sim`. No sockets and no clock here: the
//! UDP endpoint feeds datagrams to `PhysicsCore::handle` and sends back what it returns.

mod lockstep;
mod packet;
pub mod parm;
mod reply;
mod servos;

pub use lockstep::{Event, PhysicsCore, Stats};
pub use packet::{LEN_16, LEN_32, MAGIC_16, MAGIC_32, Malformed, ServoPacket};
pub use reply::{NO_ECHO_M, SensorReply};
pub use servos::{
    ESC_PWM_MAX, ESC_PWM_MIN, LAUNCHER_ARM_ABOVE_US, LAUNCHER_ARM_OUTPUT, LAUNCHER_FIRE_ABOVE_US,
    LAUNCHER_FIRE_OUTPUT, LauncherWires, esc_fraction, esc_pwm, rotor_commands,
};
