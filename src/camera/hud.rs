//! The head-up display over the picture: the reticle where the launcher's axis meets the
//! scene, the predicted impact, the range, the launcher's state and interlock, the flight
//! mode, altitude and heading. Text and shapes are drawn by embedded-graphics (its ISO 8859-1
//! mono fonts, which have the degree sign), each with a dark shadow so it reads on any sky.

use embedded_graphics::mono_font::iso_8859_1::{FONT_7X13, FONT_9X15, FONT_10X20};
use embedded_graphics::mono_font::{MonoFont, MonoTextStyle};
use embedded_graphics::pixelcolor::Rgb888;
use embedded_graphics::prelude::{Drawable, Point, Primitive, Size};
use embedded_graphics::primitives::{Circle, Line, PrimitiveStyle, Rectangle};
use embedded_graphics::text::{Alignment, Baseline, Text, TextStyleBuilder};

use super::image::Image;
use super::projection::ImagePoint;
use super::snapshot::HudData;

/// The HUD's colours. None is fire-coloured, and none has red more than 100 over blue (see
/// `palette`): the warning colour is a rose, not an amber.
pub(crate) const GREEN: Rgb888 = Rgb888::new(64, 255, 112);
pub(crate) const WARNING: Rgb888 = Rgb888::new(255, 70, 160);
pub(crate) const CYAN: Rgb888 = Rgb888::new(80, 220, 255);
const SHADOW: Rgb888 = Rgb888::new(0, 0, 0);

/// What the camera itself adds to the caller's HUD data.
pub(crate) struct Marks {
    /// Where the launcher's axis meets the scene (or points, far off).
    pub reticle: Option<ImagePoint>,
    /// Where a rocket fired now would strike.
    pub predicted: Option<ImagePoint>,
    /// The rangefinder along the launcher's axis, m.
    pub range_m: Option<f64>,
    pub thermal: bool,
    pub time_s: f64,
}

/// A pen for one image size: font, line width and spacing grow with the resolution.
struct Pen {
    font: &'static MonoFont<'static>,
    stroke: u32,
    margin: i32,
}

impl Pen {
    fn for_height(height: u32) -> Self {
        let font = if height >= 700 {
            &FONT_10X20
        } else if height >= 480 {
            &FONT_9X15
        } else {
            &FONT_7X13
        };
        Self {
            font,
            stroke: (height / 360).max(1),
            margin: font.character_size.height as i32 / 2 + 2,
        }
    }

    fn line(&self, image: &mut Image, a: Point, b: Point, colour: Rgb888) {
        for (offset, c) in [(Point::new(1, 1), SHADOW), (Point::zero(), colour)] {
            let _ = Line::new(a + offset, b + offset)
                .into_styled(PrimitiveStyle::with_stroke(c, self.stroke))
                .draw(image);
        }
    }

    fn ring(&self, image: &mut Image, centre: Point, diameter: u32, colour: Rgb888) {
        for (offset, c) in [(Point::new(1, 1), SHADOW), (Point::zero(), colour)] {
            let _ = Circle::with_center(centre + offset, diameter)
                .into_styled(PrimitiveStyle::with_stroke(c, self.stroke))
                .draw(image);
        }
    }

    fn dot(&self, image: &mut Image, centre: Point, colour: Rgb888) {
        let side = self.stroke + 2;
        let _ = Rectangle::with_center(centre, Size::new(side, side))
            .into_styled(PrimitiveStyle::with_fill(colour))
            .draw(image);
    }

    /// `text` with its top at `at.y`, aligned on `at.x`.
    fn text(&self, image: &mut Image, text: &str, at: Point, align: Alignment, colour: Rgb888) {
        let layout = TextStyleBuilder::new()
            .alignment(align)
            .baseline(Baseline::Top)
            .build();
        for (offset, c) in [(Point::new(1, 1), SHADOW), (Point::zero(), colour)] {
            let style = MonoTextStyle::new(self.font, c);
            let _ = Text::with_text_style(text, at + offset, style, layout).draw(image);
        }
    }

    fn line_height(&self) -> i32 {
        self.font.character_size.height as i32 + 2
    }

    /// How many characters fit in `share` of the image's width.
    fn fits(&self, image: &Image, share: u32) -> usize {
        (image.width() / share / self.font.character_size.width).max(4) as usize
    }
}

/// Draws the HUD onto `image`.
pub(crate) fn draw(image: &mut Image, data: &HudData, marks: &Marks) {
    let pen = Pen::for_height(image.height());
    let (w, h) = (image.width() as i32, image.height() as i32);
    let ring = (image.height() / 9).max(12);
    if let Some(at) = marks.reticle.and_then(|p| point(p, image)) {
        reticle(image, &pen, at, ring);
        let range = marks
            .range_m
            .map_or("RNG ---".to_string(), |r| format!("RNG {} m", number(r, 1)));
        let beside = at + Point::new(ring as i32 / 2 + 6, ring as i32 / 4);
        pen.text(image, &range, beside, Alignment::Left, GREEN);
    }
    if let Some(at) = marks.predicted.and_then(|p| point(p, image)) {
        let s = ring as i32 / 5 + 2;
        let corners = [(0, -s), (s, 0), (0, s), (-s, 0)].map(|(x, y)| at + Point::new(x, y));
        for i in 0..4 {
            pen.line(image, corners[i], corners[(i + 1) % 4], CYAN);
        }
        pen.dot(image, at, CYAN);
    }
    let (m, line) = (pen.margin, pen.line_height());
    let mut mode = clip(&data.mode, pen.fits(image, 3));
    if marks.thermal {
        mode.push_str("  IR");
    }
    pen.text(image, &mode, Point::new(m, m), Alignment::Left, GREEN);
    // + 0.0: a heading of −0 reads 0.
    let heading = data.heading_deg.rem_euclid(360.0).round() % 360.0 + 0.0;
    let heading = format!("HDG {}°", number(heading, 0));
    pen.text(
        image,
        &heading,
        Point::new(w / 2, m),
        Alignment::Center,
        GREEN,
    );
    let altitude = format!("ALT {} m", number(data.altitude_m, 1));
    pen.text(
        image,
        &altitude,
        Point::new(w - m, m),
        Alignment::Right,
        GREEN,
    );
    let bottom = h - m - line;
    let (state, colour) = if data.launcher_armed {
        ("ARMED", WARNING)
    } else {
        ("SAFE", GREEN)
    };
    let launcher = format!("{state} {} RND", data.rounds_left);
    pen.text(
        image,
        &launcher,
        Point::new(m, bottom),
        Alignment::Left,
        colour,
    );
    let (interlock, colour) = match &data.interlock {
        Some(why) => (clip(why, pen.fits(image, 2)), WARNING),
        None => ("READY".to_string(), GREEN),
    };
    pen.text(
        image,
        &interlock,
        Point::new(w / 2, bottom),
        Alignment::Center,
        colour,
    );
    let time = format!("T+{} s", number(marks.time_s, 1));
    pen.text(
        image,
        &time,
        Point::new(w - m, bottom),
        Alignment::Right,
        GREEN,
    );
}

/// A ring with four ticks and a centre dot.
fn reticle(image: &mut Image, pen: &Pen, at: Point, ring: u32) {
    pen.ring(image, at, ring, GREEN);
    let (inner, outer) = (ring as i32 / 2 + 3, ring as i32 / 2 + 3 + ring as i32 / 3);
    for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
        let a = at + Point::new(dx * inner, dy * inner);
        let b = at + Point::new(dx * outer, dy * outer);
        pen.line(image, a, b, GREEN);
    }
    pen.dot(image, at, GREEN);
}

/// The pixel of `p` as a drawing point, if it is in the image.
fn point(p: ImagePoint, image: &Image) -> Option<Point> {
    let (x, y) = p.pixel(image.width(), image.height())?;
    Some(Point::new(x as i32, y as i32))
}

fn number(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        format!("{v:.decimals$}")
    } else {
        "---".into()
    }
}

/// At most `n` characters of `text`.
fn clip(text: &str, n: usize) -> String {
    text.chars().take(n).collect()
}
