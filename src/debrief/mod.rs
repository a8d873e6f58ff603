//! The debrief of a recorded session: its data (`model`), how it is put together from the
//! session's journal and flight log and scored (`build`), and the self-contained page
//! (`html`). Pure: the recorder (`crate::record`) and `firedrone-sitl debrief` do the I/O.

pub mod build;
pub mod html;
pub mod model;

pub use model::*;

/// A recorded session's video (the aiming camera's stream), which the page links to when the
/// folder has it.
pub const FLIGHT_VIDEO: &str = "flight.mp4";
