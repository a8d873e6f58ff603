//! Text on the page: HTML escaping, numbers, times and labels.

use super::ABSURD;
use crate::vocab::ShotResult;

/// HTML-escape `&<>"'`.
pub(super) fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// `x` with at most `dp` decimals, trailing zeros dropped; "n/a" when not finite.
pub(super) fn num(x: f64, dp: usize) -> String {
    if !x.is_finite() {
        return "n/a".into();
    }
    let mut s = format!("{x:.dp$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" { "0".into() } else { s }
}

pub(super) fn opt_num(x: Option<f64>, dp: usize, unit: &str) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{}{unit}", num(v, dp)),
        _ => "—".into(),
    }
}

/// Seconds as mm:ss.s (minutes not wrapped into hours).
pub(super) fn fmt_time(t: f64) -> String {
    if !t.is_finite() || t.abs() >= ABSURD {
        return "--:--.-".into();
    }
    let tenths = (t.abs() * 10.0).round() as u64;
    let sign = if t < 0.0 && tenths > 0 { "-" } else { "" };
    let (m, rest) = (tenths / 600, tenths % 600);
    format!("{sign}{m:02}:{:02}.{}", rest / 10, rest % 10)
}

/// Seconds to minutes: the time axes are in minutes, so that plotters' 1-2-5 ticks fall on
/// 30 s, 1 min, 2 min, 5 min, … rather than on 50 s.
pub(super) fn minutes(t: f64) -> f64 {
    t / 60.0
}

/// A time axis label: mm:ss, with the tenth only when there is one.
pub(super) fn fmt_clock(t: f64) -> String {
    let s = fmt_time(t);
    s.strip_suffix(".0").map(str::to_owned).unwrap_or(s)
}

/// At most `n` characters, with an ellipsis when cut.
pub(super) fn short(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_owned()
    } else {
        let mut out: String = s.chars().take(n.saturating_sub(1)).collect();
        out.push('…');
        out
    }
}

/// A shot's result as the timeline plot labels it ("R1 window").
pub(super) fn result_label(result: ShotResult) -> &'static str {
    match result {
        ShotResult::ThroughWindow => "window",
        ShotResult::HitWall => "wall",
        other => other.word(),
    }
}

/// A value a plot can show: finite and not absurdly large.
pub(super) fn finite(v: f64) -> bool {
    v.is_finite() && v.abs() < ABSURD
}
