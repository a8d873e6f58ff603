//! What the servo outputs drive on this airframe: the four ESCs and the launcher's two wires.
//!
//! ESCs: ArduCopter's QUAD/X outputs 1–4 (`frames.rs` maps them onto the paper's rotors, whose
//! spin directions agree). An ESC holds its rotor at a speed proportional to the pulse above
//! MOT_PWM_MIN: ω = ω_max (pwm − 1000)/1000, stopped at or below 1000 µs, ω_max from 2000 µs
//! (the map SERVO_OUTPUT_RAW already reports in, and ArduPilot's 0–1 actuator range). The
//! plant then applies the paper's thrust law c_t ω² and the motor lag, so thrust is close to
//! quadratic in the pulse: MOT_THST_EXPO in `parm.rs` is fitted to that.
//!
//! Launcher: output 9 above 1500 µs arms it; a rising edge above 1800 µs on output 10 fires
//! while it is armed (SERVO9/SERVO10, so pwm[8] and pwm[9] of the packet). No other interlock:
//! the speed, tilt and range checks belong to the autopilot flying it.

use nalgebra::Vector4;

use crate::frames::arducopter_output_of_rotor;

/// Pulse at which an ESC stops its rotor (MOT_PWM_MIN), µs.
pub const ESC_PWM_MIN: u16 = 1000;
/// Pulse at which an ESC gives the rotor's top speed (MOT_PWM_MAX), µs.
pub const ESC_PWM_MAX: u16 = 2000;
/// The output that arms the launcher, and the pulse it must exceed, µs.
pub const LAUNCHER_ARM_OUTPUT: usize = 9;
pub const LAUNCHER_ARM_ABOVE_US: u16 = 1500;
/// The output that fires, and the pulse a rising edge must cross, µs.
pub const LAUNCHER_FIRE_OUTPUT: usize = 10;
pub const LAUNCHER_FIRE_ABOVE_US: u16 = 1800;

/// An ESC's pulse as a fraction of the rotor's top speed, 0..=1.
pub fn esc_fraction(pwm: u16) -> f64 {
    let span = f64::from(ESC_PWM_MAX - ESC_PWM_MIN);
    ((f64::from(pwm) - f64::from(ESC_PWM_MIN)) / span).clamp(0.0, 1.0)
}

/// The pulse that holds a rotor at `fraction` of its top speed, µs (the inverse of
/// `esc_fraction`, not rounded).
pub fn esc_pwm(fraction: f64) -> f64 {
    f64::from(ESC_PWM_MIN) + f64::from(ESC_PWM_MAX - ESC_PWM_MIN) * fraction.clamp(0.0, 1.0)
}

/// Rotor speed commands (rad/s, paper order) from the outputs (`output(n)` is SERVOn, µs).
pub fn rotor_commands(output: impl Fn(usize) -> u16, omega_max: f64) -> Vector4<f64> {
    Vector4::from_fn(|rotor, _| {
        let n = usize::from(arducopter_output_of_rotor(rotor));
        esc_fraction(output(n)) * omega_max
    })
}

/// The launcher's arming and trigger wires.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LauncherWires {
    /// The trigger has been seen at or below its threshold since it was last high: the next
    /// crossing is a rising edge. False at power-up, so a trigger already high when the first
    /// packet comes does not fire.
    trigger_low_seen: bool,
}

impl LauncherWires {
    /// Reads this frame's two pulses; true when they fire a round.
    pub fn update(&mut self, arm_us: u16, fire_us: u16) -> bool {
        let high = fire_us > LAUNCHER_FIRE_ABOVE_US;
        let rising = high && self.trigger_low_seen;
        self.trigger_low_seen = !high;
        rising && arm_us > LAUNCHER_ARM_ABOVE_US
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::rotor_of_arducopter_output;

    #[test]
    fn escs_map_outputs_onto_rotors() {
        assert_eq!(esc_fraction(0), 0.0);
        assert_eq!(esc_fraction(1000), 0.0);
        assert_eq!(esc_fraction(1500), 0.5);
        assert_eq!(esc_fraction(2000), 1.0);
        assert_eq!(esc_fraction(2200), 1.0);
        assert_eq!(esc_pwm(esc_fraction(1707)), 1707.0);
        // Only output 3 (front-left, paper rotor 2 of 1..4, index 1) at full speed.
        let w = rotor_commands(|n| if n == 3 { 2000 } else { 1000 }, 177.0);
        assert_eq!(rotor_of_arducopter_output(3), Some(1));
        assert_eq!(w, Vector4::new(0.0, 177.0, 0.0, 0.0));
    }

    #[test]
    fn only_a_rising_edge_on_an_armed_launcher_fires() {
        let mut wires = LauncherWires::default();
        assert!(!wires.update(1900, 1900), "high at power-up is no edge");
        assert!(!wires.update(1900, 1900));
        assert!(!wires.update(1900, 1800), "1800 is not above 1800");
        assert!(wires.update(1900, 1801), "the edge fires");
        assert!(!wires.update(1900, 2000), "held high fires once");
        assert!(!wires.update(1500, 1000));
        assert!(!wires.update(1500, 1900), "1500 does not arm");
        assert!(!wires.update(1501, 1000));
        assert!(wires.update(1501, 1900));
    }
}
