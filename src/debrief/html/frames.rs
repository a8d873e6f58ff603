//! The camera's frame at each shot's launch, embedded in the page as a PNG data URI (the page
//! stays one self-contained file), captioned with the shot it shows.

use std::fmt::Write as _;

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD;

use super::text::{esc, fmt_time};
use super::{Frames, MAX_SHOT_PANELS};
use crate::debrief::model::Debrief;

/// The launch frames of the first `MAX_SHOT_PANELS` shots that have one in `frames`; nothing
/// when none has.
pub(super) fn launch_frames(page: &mut String, d: &Debrief, frames: &Frames) {
    let shown: Vec<_> = d
        .shots
        .iter()
        .take(MAX_SHOT_PANELS)
        .filter_map(|s| Some((s, frames.get(s.launch_frame.as_deref()?)?)))
        .collect();
    if shown.is_empty() {
        return;
    }
    page.push_str("<div id=\"launch-frames\" class=\"pair\">\n");
    for (shot, png) in shown {
        let file = esc(shot.launch_frame.as_deref().unwrap_or_default());
        w!(
            page,
            "<figure class=\"launch-frame\" id=\"launch-frame-{n}\">\
             <img src=\"data:image/png;base64,{data}\" alt=\"The camera at round {n}'s launch\" \
             style=\"max-width:100%;height:auto\">\n<figcaption>Round {n} at {t}: {r}; the \
             camera's view at the launch, its HUD as it was ({file}).</figcaption>\n</figure>\n",
            n = shot.round,
            data = STANDARD.encode(png),
            t = fmt_time(shot.t_s),
            r = esc(shot.result.word()),
        );
    }
    page.push_str("</div>\n");
}
