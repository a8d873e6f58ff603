//! debrief.html: one self-contained page (no network), plots inline as SVG.
//!
//! The page is a pure function of the debrief and the samples: no clock, no randomness, no
//! hash-ordered maps, so the same input gives the same bytes. Nothing on it loads anything:
//! the CSS is in a `<style>`, the plots are inline SVG drawn with plotters (SVG backend only,
//! text left to the viewer's fonts), and there is no script. Every text that comes from the
//! data (names, texts, rules, a foreign log's strings) is HTML-escaped; plotters escapes what
//! it writes into the SVG itself.
//!
//! In order, with the ids a test (or `tools/check-debrief-page`) looks for:
//! 1. `header`: task, start, duration, vehicle, and the score (`score`) with its deductions
//!    (`deductions`);
//! 2. the timeline: a plot with one lane per kind (`timeline-plot`) and a table merging the
//!    timeline, the events, the rules broken and the shots, by time (`timeline`);
//! 3. the track (`track`): plan view (`track-plan`) and elevation (`track-elevation`);
//! 4. altitude, speed and tilt against time (`time-plots`);
//! 5. each shot against the window (`shots`), and the camera's frame at its launch when the
//!    session kept one (`launch-frames`, a PNG data URI each);
//! 6. the parameters changed from their defaults (`params`), the events (`events`), the rules
//!    broken (`violations`) and the sources (`sources`).
//!
//! Samples that are not finite (or absurdly large, |v| ≥ 1e9) are skipped, series are
//! thinned to at most [`MAX_POINTS`] points (every k-th sample, and the last), and missing
//! pieces (no samples, no site, no task, no shots) give a sentence or an empty plot, never an
//! error.
//!
//! The rooms: `text.rs` (escaping and number formats), `prepare.rs` (the samples and the site
//! made ready for plotting), `sections.rs` (the HTML around the plots: header, tables, legends,
//! CSS), `frames.rs` (the launch frames), `plot/` (the five SVG figures: `timeline.rs`, `track.rs` (plan and elevation),
//! `series.rs` (altitude, speed, tilt), `shots.rs`). Colours and fonts are `crate::svg_style`'s.

use std::fmt::Write as _;

use plotters::style::{BLACK, RGBColor};

use crate::svg_style::{EVENT, FAILSAFE, GREY, LINE, SHORT, VIOLATION, WINDOW};

use super::model::{Debrief, Sample};
use plot::{elevation_svg, plan_svg, time_svg, timeline_svg};
use prepare::Prepared;
use sections::{figure_key, head, header, shots_section, tail_sections, timeline_table};

/// The session's launch frames the page embeds: a shot's `launch_frame` file name → its PNG.
pub type Frames = std::collections::BTreeMap<String, Vec<u8>>;

/// The most points a plotted series keeps (the page stays small however long the flight).
pub const MAX_POINTS: usize = 2000;
/// Shots drawn one panel each; any beyond are in the table only.
const MAX_SHOT_PANELS: usize = 24;
/// Values this large (or not finite) are treated as missing.
const ABSURD: f64 = 1e9;

/// `write!` to a String cannot fail.
macro_rules! w {
    ($dst:expr, $($arg:tt)*) => {{
        let _ = write!($dst, $($arg)*);
    }};
}

mod frames;
mod plot;
mod prepare;
mod sections;
#[cfg(test)]
pub mod tests;
mod text;

/// The track figures' key: (colour, glyph, what).
const TRACK_KEY: [(RGBColor, &str, &str); 8] = [
    (GREY, "━", "wall"),
    (WINDOW, "▬", "window"),
    (LINE, "─", "track"),
    (BLACK, "○", "home"),
    (BLACK, "▲", "launch point"),
    (GREY, "◯", "vehicle at launch"),
    (GREY, "✕", "impact"),
    (SHORT, "─", "ground (elevation)"),
];

/// The time plots' key.
const TIME_KEY: [(RGBColor, &str, &str); 5] = [
    (LINE, "─", "altitude, speed, tilt"),
    (WINDOW, "┄", "window centre altitude"),
    (EVENT, "│", "instructor event"),
    (FAILSAFE, "│", "failsafe"),
    (VIOLATION, "│", "rule broken"),
];

/// The page for `debrief` with plots of `samples` and the shots' launch `frames`.
pub fn render(debrief: &Debrief, samples: &[Sample], frames: &Frames) -> Result<String, String> {
    let data = Prepared::new(debrief, samples);
    let mut page = String::with_capacity(256 * 1024);
    head(&mut page, debrief);
    header(&mut page, debrief);

    page.push_str("<section id=\"timeline-section\">\n<h2>Timeline</h2>\n");
    page.push_str("<figure id=\"timeline-plot\">\n");
    page.push_str(&timeline_svg(debrief, &data)?);
    page.push_str(
        "<figcaption>One lane per kind; bars: flight mode (alternating shades), armed (light) \
         and airborne (dark), launcher armed. Shots are coloured by result.</figcaption>\n\
         </figure>\n",
    );
    timeline_table(&mut page, debrief);
    page.push_str("</section>\n");

    page.push_str("<section id=\"track\">\n<h2>Track</h2>\n<div class=\"pair\">\n");
    page.push_str("<figure id=\"track-plan\">\n");
    page.push_str(&plan_svg(debrief, &data)?);
    page.push_str(
        "<figcaption>Plan view, east against north from home, equal scales.</figcaption>\n\
         </figure>\n<figure id=\"track-elevation\">\n",
    );
    page.push_str(&elevation_svg(debrief, &data)?);
    let elevation_caption = if data.geom.is_some() {
        "Elevation along the line from the launch point to the target (cross-track distance \
         is in the plan view)."
    } else {
        "Elevation, north against up (no site: no launch line to project on)."
    };
    w!(
        page,
        "<figcaption>{elevation_caption}</figcaption>\n</figure>\n</div>\n"
    );
    figure_key(&mut page, &TRACK_KEY);
    if data.track.is_empty() {
        page.push_str("<p class=\"note\">No flight samples: no track to draw.</p>\n");
    } else if data.track.len() < data.samples_in {
        w!(
            page,
            "<p class=\"note\">{} of {} samples had no usable position and were skipped.</p>\n",
            data.samples_in - data.track.len(),
            data.samples_in
        );
    }
    page.push_str("</section>\n");

    page.push_str("<section id=\"time-plots\">\n<h2>Altitude, speed and tilt</h2>\n<figure>\n");
    page.push_str(&time_svg(&data)?);
    page.push_str(
        "<figcaption>Altitude is above home. Vertical lines mark the events, rules broken and \
         shots (labelled on the altitude panel).</figcaption>\n</figure>\n",
    );
    figure_key(&mut page, &TIME_KEY);
    page.push_str("</section>\n");

    page.push_str("<section id=\"shots\">\n<h2>Shots</h2>\n");
    shots_section(&mut page, debrief, &data)?;
    frames::launch_frames(&mut page, debrief, frames);
    page.push_str("</section>\n");

    tail_sections(&mut page, debrief);
    page.push_str("</body>\n</html>\n");
    Ok(page)
}
