//! The look the SVG figures share (the debrief's page, a sweep's plots, a scenario's figures): one palette, one
//! font family, the colour of each shot result, and how a plotters error reads. Text is left
//! to the viewer's fonts (plotters' SVG backend), so nothing needs a font at build or run time.

use plotters::style::{BLACK, FontDesc, IntoFont, RGBColor, TextStyle};

use crate::vocab::ShotResult;

/// Through the window.
pub const HIT: RGBColor = RGBColor(0x1b, 0x9e, 0x77);
/// On the wall beside the window.
pub const WALL: RGBColor = RGBColor(0xd9, 0x5f, 0x02);
/// Tracks and series.
pub const LINE: RGBColor = RGBColor(0x33, 0x55, 0x99);
/// An instructor event.
pub const EVENT: RGBColor = RGBColor(0x75, 0x70, 0xb3);
pub const FAILSAFE: RGBColor = RGBColor(0xe7, 0x29, 0x8a);
/// A rule broken (and a shot that missed the building).
pub const VIOLATION: RGBColor = RGBColor(0xd6, 0x27, 0x28);
/// A shot that fell short (and the ground).
pub const SHORT: RGBColor = RGBColor(0x8c, 0x56, 0x4b);
pub const GREY: RGBColor = RGBColor(0x88, 0x88, 0x88);
pub const LIGHT: RGBColor = RGBColor(0xdd, 0xdd, 0xdd);
pub const WINDOW: RGBColor = RGBColor(0x1f, 0x77, 0xb4);

/// The font family of every figure's text.
pub const FAMILY: &str = "sans-serif";

/// Text of `size` px in the family, black.
pub fn font(size: u32) -> TextStyle<'static> {
    face(size).color(&BLACK)
}

/// The family at `size` px (a title, a caption).
pub fn face(size: u32) -> FontDesc<'static> {
    (FAMILY, size).into_font()
}

/// The colour a shot of this result has on every figure.
pub fn result_color(result: ShotResult) -> RGBColor {
    match result {
        ShotResult::ThroughWindow => HIT,
        ShotResult::HitWall => WALL,
        ShotResult::Short => SHORT,
        ShotResult::Missed => VIOLATION,
        ShotResult::NotScored | ShotResult::NotFired => GREY,
    }
}

/// The ranges `x` and `y` widened (about their centres) so that a metre is as long across as up
/// on a plotting area of `px` pixels.
pub fn equal_aspect(x: (f64, f64), y: (f64, f64), px: (u32, u32)) -> ((f64, f64), (f64, f64)) {
    let (pw, ph) = (f64::from(px.0.max(1)), f64::from(px.1.max(1)));
    let scale = ((x.1 - x.0) / pw).max((y.1 - y.0) / ph);
    let (cx, cy) = ((x.0 + x.1) / 2.0, (y.0 + y.1) / 2.0);
    let (hw, hh) = (scale * pw / 2.0, scale * ph / 2.0);
    ((cx - hw, cx + hw), (cy - hh, cy + hh))
}

/// A plotters error as the figure's error.
pub fn plot_err<E: std::fmt::Debug>(e: E) -> String {
    format!("plot: {e:?}")
}
