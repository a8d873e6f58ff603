//! The folder → debrief.json and debrief.html: the journal and flight.csv read as they
//! stream (damaged lines skipped), else what the tlog gives; `firedrone-sitl debrief DIR` and
//! the end of a session both come here.

use std::fs::File;
use std::path::Path;

use nalgebra::Vector3;

use super::{CSV, DEBRIEF_HTML, DEBRIEF_JSON, JOURNAL, TLOG};
use crate::debrief::build::{Sources, build};
use crate::debrief::html::Frames;
use crate::debrief::{Debrief, JournalLine, Sample};
use crate::sim::scenario::FrameKind;

/// Samples kept for the page at most; a longer flight.csv is thinned as it is read (every
/// other sample dropped, then every other row skipped, and so on), so a rebuild of hours of
/// `--speedup max` needs no more memory than a minute's.
const MAX_SAMPLES: usize = 20_000;

/// Each line of `path` (None when there is no such file), read as it streams: bytes that are
/// not UTF-8 are replaced, not an error.
fn for_each_line(path: &Path, mut f: impl FnMut(&str)) -> Result<bool, String> {
    use std::io::BufRead;
    let file = match File::open(path) {
        Ok(file) => file,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(format!("{}: cannot read: {e}", path.display())),
    };
    let mut reader = std::io::BufReader::new(file);
    let mut line = Vec::new();
    loop {
        line.clear();
        let n = reader
            .read_until(b'\n', &mut line)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        if n == 0 {
            return Ok(true);
        }
        f(String::from_utf8_lossy(&line).trim_end());
    }
}

/// The journal's lines; a line that does not parse (the last one of a killed process) is
/// skipped. None when there is no journal or it has no line at all.
fn read_journal(dir: &Path) -> Result<Option<Vec<JournalLine>>, String> {
    let mut lines = Vec::new();
    for_each_line(&dir.join(JOURNAL), |l| {
        if let Ok(line) = serde_json::from_str(l) {
            lines.push(line);
        }
    })?;
    Ok((!lines.is_empty()).then_some(lines))
}

/// flight.csv's rows as samples, thinned to at most `MAX_SAMPLES`. None when there is no
/// flight.csv or no row in it (a process killed before its first rows). Rows that do not
/// parse (a killed process's last) are skipped.
fn read_samples(dir: &Path) -> Result<Option<Vec<Sample>>, String> {
    let path = dir.join(CSV);
    let mut columns: Option<[usize; 9]> = None;
    let mut width = 0;
    let mut bad_header = false;
    let (mut samples, mut stride, mut row) = (Vec::new(), 1usize, 0usize);
    let found = for_each_line(&path, |line| {
        let Some(c) = columns else {
            if !bad_header {
                let header: Vec<&str> = line.split(',').collect();
                let col = |name: &str| header.iter().position(|h| *h == name);
                // t_s, x, y, z, vx, vy, vz, roll, pitch: the log's first nine columns.
                let wanted: [Option<usize>; 9] =
                    std::array::from_fn(|i| col(crate::sim::COLUMNS[i]));
                width = header.len();
                match wanted.iter().copied().collect::<Option<Vec<usize>>>() {
                    Some(v) => columns = v.try_into().ok(),
                    None => bad_header = true,
                }
            }
            return;
        };
        row += 1;
        if row % stride != 0 {
            return;
        }
        let v: Vec<f64> = line
            .split(',')
            .map(|f| f.parse().unwrap_or(f64::NAN))
            .collect();
        if v.len() != width || c.iter().any(|&i| !v[i].is_finite()) {
            return;
        }
        let [t, x, y, z, vx, vy, vz, roll, pitch] = c;
        let (r, p) = (v[roll].to_radians(), v[pitch].to_radians());
        samples.push(Sample {
            t_s: v[t],
            x_m: v[x],
            y_m: v[y],
            z_m: v[z],
            speed_mps: Vector3::new(v[vx], v[vy], v[vz]).norm(),
            tilt_deg: (r.cos() * p.cos()).clamp(-1.0, 1.0).acos().to_degrees(),
        });
        if samples.len() >= MAX_SAMPLES {
            let mut keep = false;
            samples.retain(|_| {
                keep = !keep;
                keep
            });
            stride *= 2;
        }
    })?;
    if found && bad_header {
        tracing::warn!(
            "{}: not a flight log (columns missing); ignored",
            path.display()
        );
    }
    Ok((!samples.is_empty()).then_some(samples))
}

/// The launch frames the recording kept (`launch-N.png`), named on their shots and read for
/// the page; a shot without its file has none.
fn find_launch_frames(dir: &Path, debrief: &mut Debrief) -> Result<Frames, String> {
    let mut frames = Frames::new();
    for shot in &mut debrief.shots {
        let name = FrameKind::Launch(shot.round).file_name();
        let path = dir.join(&name);
        match std::fs::read(&path) {
            Ok(png) => {
                frames.insert(name.clone(), png);
                shot.launch_frame = Some(name);
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(format!("{}: cannot read: {e}", path.display())),
        }
    }
    Ok(frames)
}

/// `firedrone-sitl debrief DIR`: debrief.json and debrief.html from the session's files (the
/// journal and flight.csv; without them, what the tlog gives). Returns the debrief.
pub fn rebuild(dir: &Path) -> Result<crate::debrief::Debrief, String> {
    let mut files = Vec::new();
    let journal = read_journal(dir)?;
    let mut samples = read_samples(dir)?;
    if journal.is_some() {
        files.push(JOURNAL.to_string());
    }
    if samples.is_some() {
        files.push(CSV.to_string());
    }
    let tlog_path = dir.join(TLOG);
    let tlog = if journal.is_none() || samples.is_none() {
        match std::fs::read(&tlog_path) {
            Ok(bytes) => Some(crate::mavlink::tlog::read(&bytes)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(format!("{}: cannot read: {e}", tlog_path.display())),
        }
    } else {
        None
    };
    let (lines, duration) = match (journal, tlog) {
        (Some(lines), tlog) => {
            if samples.is_none()
                && let Some(t) = tlog
            {
                // The tlog's times count from its first frame; the journal's from its start.
                let offset = match (lines.first(), t.lines.first()) {
                    (Some(JournalLine::Start(j)), Some(JournalLine::Start(s))) => {
                        (s.start_unix_us as f64 - j.start_unix_us as f64) * 1e-6
                    }
                    _ => 0.0,
                };
                files.push(TLOG.to_string());
                samples = Some(
                    t.samples
                        .into_iter()
                        .map(|s| Sample {
                            t_s: s.t_s + offset,
                            ..s
                        })
                        .collect(),
                );
            }
            (lines, None)
        }
        (None, Some(t)) => {
            files.push(TLOG.to_string());
            if samples.is_none() {
                samples = Some(t.samples);
            }
            (t.lines, Some(t.duration_s))
        }
        (None, None) => {
            return Err(format!(
                "{}: no recorded session here (no {JOURNAL}, {TLOG} or {CSV})",
                dir.display()
            ));
        }
    };
    let samples = samples.unwrap_or_default();
    if dir.join(super::VIDEO).is_file() {
        files.push(super::VIDEO.to_string());
    }
    let duration_s = duration.or_else(|| samples.last().map(|s| s.t_s));
    let mut debrief = build(&lines, Sources { files, duration_s });
    let frames = find_launch_frames(dir, &mut debrief)?;
    let json = serde_json::to_string_pretty(&debrief).expect("the debrief serialises");
    let html = crate::debrief::html::render(&debrief, &samples, &frames)?;
    for (name, text) in [(DEBRIEF_JSON, json.as_str()), (DEBRIEF_HTML, html.as_str())] {
        crate::files::write_atomically(&dir.join(name), text)
            .map_err(|e| format!("{}: cannot write: {e}", dir.join(name).display()))?;
    }
    Ok(debrief)
}
