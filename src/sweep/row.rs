//! One run's result, and runs.csv.
//!
//! Columns: `run`, `seed` (the run's SIM_SEED), each varied parameter under the name given
//! (the value flown, exactly), `result`, `crashed` (0/1), `completed` (0/1: every step done
//! within max_duration_s), `miss_m` (distance from the window centre in the wall's plane),
//! `impact_right_m`, `impact_up_m` (where it met the wall, from the window centre, right and up
//! as seen from the vehicle), `hold_error_m` and `tilt_deg` at the launch, the launch transient
//! (`altitude_excursion_m`, `pitch_transient_deg`, `recovered_s`), `launch_s`, `sim_s`
//! (simulated time flown), `error` (why a run could not fly; empty otherwise) and
//! `not_fired_reason` (why no rocket left, for a `not_fired` row: the scenario's words, e.g. the
//! launcher's refusal at the moment closest to steady; added last so that the columns before
//! it read as they always did). Measured figures have 6 decimals; an empty field is "none" (no
//! shot, or the shot never met the wall).

use std::fmt::Write as _;

/// A run's result: the scorer's word for its shot, or `not_fired` when no rocket left (the
/// vehicle never got steady at the launch point, crashed, or could not fly the drawn
/// parameters).
pub use crate::vocab::ShotResult as RunResult;

/// The results a run can have, in the order the summary counts them (a sweep always has a
/// site: no shot of it is `not_scored`).
pub const RUN_RESULTS: [RunResult; 5] = [
    RunResult::ThroughWindow,
    RunResult::HitWall,
    RunResult::Short,
    RunResult::Missed,
    RunResult::NotFired,
];

/// One run. Measured figures are rounded to 6 decimals (what runs.csv holds), so that rows
/// read back from a file are equal to the rows that wrote it.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub run: u64,
    pub seed: u32,
    /// The varied parameters' values, in the spec's order and the names' units.
    pub values: Vec<f64>,
    pub result: RunResult,
    pub crashed: bool,
    pub completed: bool,
    pub miss_m: Option<f64>,
    pub impact_right_m: Option<f64>,
    pub impact_up_m: Option<f64>,
    pub hold_error_m: Option<f64>,
    pub tilt_deg: Option<f64>,
    pub altitude_excursion_m: Option<f64>,
    pub pitch_transient_deg: Option<f64>,
    pub recovered_s: Option<f64>,
    pub launch_s: Option<f64>,
    pub sim_s: f64,
    pub error: String,
    /// Why no rocket left (empty when one did).
    pub not_fired_reason: String,
}

/// The measured columns after the varied parameters, in order.
pub const MEASURED: [&str; 15] = [
    "result",
    "crashed",
    "completed",
    "miss_m",
    "impact_right_m",
    "impact_up_m",
    "hold_error_m",
    "tilt_deg",
    "altitude_excursion_m",
    "pitch_transient_deg",
    "recovered_s",
    "launch_s",
    "sim_s",
    "error",
    "not_fired_reason",
];

/// The header row's names.
pub fn header(names: &[String]) -> Vec<String> {
    let mut h = vec!["run".to_string(), "seed".to_string()];
    h.extend(names.iter().cloned());
    h.extend(MEASURED.iter().map(|c| c.to_string()));
    h
}

/// `x` with 6 decimals, as runs.csv and summary.json print it (no "-0.000000").
pub(crate) fn fixed(x: f64) -> String {
    let s = format!("{x:.6}");
    if s == "-0.000000" {
        "0.000000".into()
    } else {
        s
    }
}

/// `x` rounded to what [`fixed`] prints.
pub(crate) fn q(x: f64) -> f64 {
    fixed(x).parse().unwrap_or(x)
}

pub(crate) fn q_opt(x: Option<f64>) -> Option<f64> {
    x.filter(|v| v.is_finite()).map(q)
}

fn opt(x: Option<f64>) -> String {
    x.map(fixed).unwrap_or_default()
}

/// A CSV field, quoted when it must be (RFC 4180).
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

impl Row {
    /// Run `run` (flown with `seed` and the varied `values`) before it flies: no rocket left,
    /// nothing measured.
    pub fn new(run: u64, seed: u32, values: Vec<f64>) -> Row {
        Row {
            run,
            seed,
            values,
            result: RunResult::NotFired,
            crashed: false,
            completed: false,
            miss_m: None,
            impact_right_m: None,
            impact_up_m: None,
            hold_error_m: None,
            tilt_deg: None,
            altitude_excursion_m: None,
            pitch_transient_deg: None,
            recovered_s: None,
            launch_s: None,
            sim_s: 0.0,
            error: String::new(),
            not_fired_reason: String::new(),
        }
    }

    /// The figures that may be missing, in runs.csv's order (`miss_m` to `launch_s`).
    /// Whether two runs came out the same: every measured column equal (the run, its seed and
    /// its draws aside).
    pub fn same_outcome(&self, other: &Row) -> bool {
        let bare = |r: &Row| Row {
            run: 0,
            seed: 0,
            values: Vec::new(),
            ..r.clone()
        };
        bare(self) == bare(other)
    }

    fn optional(&self) -> [Option<f64>; 9] {
        [
            self.miss_m,
            self.impact_right_m,
            self.impact_up_m,
            self.hold_error_m,
            self.tilt_deg,
            self.altitude_excursion_m,
            self.pitch_transient_deg,
            self.recovered_s,
            self.launch_s,
        ]
    }

    /// [`Row::optional`], to fill in.
    fn optional_mut(&mut self) -> [&mut Option<f64>; 9] {
        [
            &mut self.miss_m,
            &mut self.impact_right_m,
            &mut self.impact_up_m,
            &mut self.hold_error_m,
            &mut self.tilt_deg,
            &mut self.altitude_excursion_m,
            &mut self.pitch_transient_deg,
            &mut self.recovered_s,
            &mut self.launch_s,
        ]
    }

    fn csv_line(&self, out: &mut String) {
        let _ = write!(out, "{},{}", self.run, self.seed);
        for v in &self.values {
            let _ = write!(out, ",{v}");
        }
        let b = |x: bool| if x { "1" } else { "0" };
        let _ = write!(
            out,
            ",{},{},{}",
            self.result.word(),
            b(self.crashed),
            b(self.completed)
        );
        for x in self.optional() {
            let _ = write!(out, ",{}", opt(x));
        }
        let _ = writeln!(
            out,
            ",{},{},{}",
            fixed(self.sim_s),
            field(&self.error),
            field(&self.not_fired_reason)
        );
    }
}

/// runs.csv: the header, then `rows` sorted by run.
pub fn write_csv(names: &[String], rows: &[Row]) -> String {
    let mut out = header(names).join(",");
    out.push('\n');
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by_key(|r| r.run);
    for r in sorted {
        r.csv_line(&mut out);
    }
    out
}

/// Splits one CSV record (quoted fields allowed); returns the fields and the rest of the text.
fn record(text: &str) -> Result<(Vec<String>, &str), String> {
    let mut fields = Vec::new();
    let mut cur = String::new();
    let mut chars = text.char_indices().peekable();
    let mut quoted = false;
    while let Some((i, c)) = chars.next() {
        if quoted {
            match c {
                '"' if chars.peek().is_some_and(|&(_, n)| n == '"') => {
                    cur.push('"');
                    chars.next();
                }
                '"' => quoted = false,
                c => cur.push(c),
            }
            continue;
        }
        match c {
            '"' if cur.is_empty() => quoted = true,
            ',' => fields.push(std::mem::take(&mut cur)),
            '\n' => {
                fields.push(cur);
                return Ok((fields, &text[i + 1..]));
            }
            '\r' => {}
            c => cur.push(c),
        }
    }
    if quoted {
        return Err("a quoted field is not closed".into());
    }
    fields.push(cur);
    Ok((fields, ""))
}

/// Reads runs.csv written by [`write_csv`] for a sweep varying `names`.
pub fn parse_csv(names: &[String], text: &str) -> Result<Vec<Row>, String> {
    let (head, mut rest) = record(text)?;
    let want = header(names);
    if head != want {
        return Err(format!(
            "the header is `{}`, expected `{}`",
            head.join(","),
            want.join(",")
        ));
    }
    let mut rows = Vec::new();
    let mut line = 1;
    while !rest.is_empty() {
        line += 1;
        let (f, next) = record(rest)?;
        rest = next;
        let bad = |m: String| format!("line {line}: {m}");
        if f.len() != want.len() {
            return Err(bad(format!("{} fields, expected {}", f.len(), want.len())));
        }
        let num = |k: usize| -> Result<f64, String> {
            f[k].parse::<f64>()
                .map_err(|_| bad(format!("`{}` = `{}` is not a number", want[k], f[k])))
        };
        let opt = |k: usize| -> Result<Option<f64>, String> {
            if f[k].is_empty() {
                Ok(None)
            } else {
                num(k).map(Some)
            }
        };
        let flag = |k: usize| -> Result<bool, String> {
            match f[k].as_str() {
                "0" => Ok(false),
                "1" => Ok(true),
                other => Err(bad(format!("`{}` = `{other}`: expected 0 or 1", want[k]))),
            }
        };
        let m = 2 + names.len();
        let mut row = Row::new(
            f[0].parse()
                .map_err(|_| bad(format!("run `{}` is not a run number", f[0])))?,
            f[1].parse()
                .map_err(|_| bad(format!("seed `{}` is not a seed", f[1])))?,
            (2..m).map(num).collect::<Result<_, _>>()?,
        );
        row.result = RunResult::from_word(&f[m])
            .filter(|r| RUN_RESULTS.contains(r))
            .ok_or_else(|| bad(format!("result `{}` is not a result", f[m])))?;
        row.crashed = flag(m + 1)?;
        row.completed = flag(m + 2)?;
        for (k, x) in row.optional_mut().into_iter().enumerate() {
            *x = opt(m + 3 + k)?;
        }
        row.sim_s = num(m + 12)?;
        row.error = f[m + 13].clone();
        row.not_fired_reason = f[m + 14].clone();
        rows.push(row);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip() {
        let row = Row {
            run: 3,
            seed: 123,
            values: vec![4.5, 0.000_001_234_56],
            result: RunResult::HitWall,
            crashed: false,
            completed: true,
            miss_m: Some(0.7),
            impact_right_m: Some(-0.5),
            impact_up_m: Some(q(0.123_456_78)),
            hold_error_m: Some(0.01),
            tilt_deg: Some(7.5),
            altitude_excursion_m: None,
            pitch_transient_deg: None,
            recovered_s: None,
            launch_s: Some(45.59),
            sim_s: 86.01,
            error: "a, \"quoted\"\nreason".into(),
            not_fired_reason: "tilted 11.2 deg (LNCH_MAX_TILT 10.0)".into(),
        };
        let names = vec!["SIM_WIND_SPD".to_string(), "FD_CQ".to_string()];
        let text = write_csv(&names, std::slice::from_ref(&row));
        assert_eq!(parse_csv(&names, &text).unwrap(), vec![row]);
        assert_eq!(fixed(-0.000_000_1), "0.000000");
    }
}
