//! Fixed-step classical Runge–Kutta (RK4). Inputs are held over the step; the step's end is
//! where any discontinuity (a command change, the launch pulse) may take place.

use super::rigid_body::{Inputs, Stage, derivative};
use super::state::BodyState;

/// Advances `state` by `h` seconds.
pub(crate) fn rk4_step(state: &BodyState, inputs: &Inputs<'_>, h: f64) -> BodyState {
    let y = Stage::from_state(state);
    let k1 = derivative(&y, inputs);
    let k2 = derivative(&y.advanced(&k1, 0.5 * h), inputs);
    let k3 = derivative(&y.advanced(&k2, 0.5 * h), inputs);
    let k4 = derivative(&y.advanced(&k3, h), inputs);
    y.advanced(&Stage::rk4_combine(&k1, &k2, &k3, &k4), h)
        .into_state()
}
