//! A sweep folder: runs.csv, summary.json, sweep.json, hit_rate.svg (when something is
//! varied), impacts.svg; and merging shard folders into the folder one machine would have
//! written.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::meta::{Shard, SweepMeta};
use super::plot::{hit_rate_svg, impacts_svg};
use super::row::{Row, parse_csv, write_csv};
use super::summary::SweepSummary;
use crate::sim::scenario::Vary;

/// Writes `path` whole or not at all (`files::write_atomically`), so that a shard cut off
/// mid-write never leaves a runs.csv that looks finished.
pub(super) fn write_atomic(path: &Path, text: &str) -> Result<(), String> {
    crate::files::write_atomically(path, text)
        .map_err(|e| format!("{}: cannot write: {e}", path.display()))
}

/// The varied parameters recorded in sweep.json, parsed again.
fn vary_of(meta: &SweepMeta) -> Result<Vec<Vary>, String> {
    meta.vary.iter().map(|v| Vary::parse(v)).collect()
}

/// Writes the sweep folder `dir` for `rows` (sorted by run) of the sweep `meta` describes;
/// returns the summary.
pub fn write_dir(dir: &Path, meta: &SweepMeta, rows: &[Row]) -> Result<SweepSummary, String> {
    let vary = vary_of(meta)?;
    let names: Vec<String> = vary.iter().map(|v| v.name.clone()).collect();
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let summary = SweepSummary::of(&vary, rows);
    let title = match meta.shard {
        Some(s) => format!("{} (seed {}, shard {s})", meta.scenario_name, meta.seed),
        None => format!(
            "{} (seed {}, {} runs)",
            meta.scenario_name,
            meta.seed,
            rows.len()
        ),
    };
    write_atomic(&dir.join("sweep.json"), &meta.to_json())?;
    write_atomic(&dir.join("summary.json"), &summary.to_json(meta))?;
    let hit_rate = dir.join("hit_rate.svg");
    if summary.by_parameter.is_empty() {
        // Nothing varied: no chart, and none left from an earlier sweep into this folder.
        if let Err(e) = std::fs::remove_file(&hit_rate)
            && e.kind() != std::io::ErrorKind::NotFound
        {
            return Err(format!("{}: cannot remove: {e}", hit_rate.display()));
        }
    } else {
        write_atomic(&hit_rate, &hit_rate_svg(&summary, &title)?)?;
    }
    write_atomic(
        &dir.join("impacts.svg"),
        &impacts_svg(rows, meta.window, &meta.scenario_name)?,
    )?;
    // Last: a folder with runs.csv is a finished one.
    write_atomic(&dir.join("runs.csv"), &write_csv(&names, rows))?;
    Ok(summary)
}

fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            format!("{}: missing: not a finished sweep folder", path.display())
        } else {
            format!("{}: cannot read: {e}", path.display())
        }
    })
}

/// Joins the shard folders `dirs` of one sweep into `out`, as one machine flying every run
/// would have written it (runs.csv and summary.json byte for byte; the plots drawn again from
/// the merged rows). Refuses folders of different sweeps, a shard given twice, a missing shard
/// and a shard with runs missing, saying which.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(SweepMeta, Vec<Row>, SweepSummary), String> {
    let first = dirs.first().ok_or("sweep-merge: no folders given")?;
    let mut metas = Vec::new();
    for d in dirs {
        if d == out {
            return Err(format!(
                "{}: is both an input and --out: merge into a new folder",
                d.display()
            ));
        }
        let meta = SweepMeta::from_json(&read(&d.join("sweep.json"))?)
            .map_err(|e| format!("{}: {e}", d.join("sweep.json").display()))?;
        metas.push(meta);
    }
    let m0 = &metas[0];
    for (d, m) in dirs.iter().zip(&metas).skip(1) {
        if let Some(why) = m0.mismatch(m) {
            return Err(format!(
                "{} is not a shard of the same sweep as {}: {why}",
                d.display(),
                first.display()
            ));
        }
    }
    // Which shard each folder is; all K of them, once each.
    let count = m0.shard.map_or(1, |s| s.count);
    let mut by_index: BTreeMap<u64, &PathBuf> = BTreeMap::new();
    for (d, m) in dirs.iter().zip(&metas) {
        let s = m.shard.unwrap_or(Shard { index: 0, count: 1 });
        if s.count != count {
            return Err(format!(
                "{} is shard {s} but {} is one of {count}: shards of different splits",
                d.display(),
                first.display()
            ));
        }
        if let Some(other) = by_index.insert(s.index, d) {
            return Err(format!(
                "{} and {} are both shard {s}",
                other.display(),
                d.display()
            ));
        }
    }
    if let Some(missing) = (0..count).find(|i| !by_index.contains_key(i)) {
        return Err(format!(
            "shard {missing}/{count} is missing (given: {})",
            by_index
                .keys()
                .map(|i| format!("{i}/{count}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let vary = vary_of(m0)?;
    let names: Vec<String> = vary.iter().map(|v| v.name.clone()).collect();
    let mut rows = Vec::new();
    for (d, m) in dirs.iter().zip(&metas) {
        let csv = d.join("runs.csv");
        let mut got =
            parse_csv(&names, &read(&csv)?).map_err(|e| format!("{}: {e}", csv.display()))?;
        let expected = Shard::runs(m.shard, m0.runs);
        got.sort_by_key(|r| r.run);
        let runs: Vec<u64> = got.iter().map(|r| r.run).collect();
        if runs != expected {
            let all_missing: Vec<u64> = expected
                .iter()
                .copied()
                .filter(|i| runs.binary_search(i).is_err())
                .collect();
            let mut missing: Vec<String> = all_missing.iter().take(5).map(u64::to_string).collect();
            if all_missing.len() > 5 {
                missing.push("…".into());
            }
            let shard = m
                .shard
                .map_or("the whole sweep".to_string(), |s| format!("shard {s}"));
            return Err(format!(
                "{}: has {} rows, {shard} has {} runs{}",
                csv.display(),
                runs.len(),
                expected.len(),
                if missing.is_empty() {
                    " (rows of other runs, or a run twice)".to_string()
                } else {
                    format!(
                        " (missing: run {}): an unfinished shard?",
                        missing.join(", ")
                    )
                }
            ));
        }
        rows.extend(got);
    }
    rows.sort_by_key(|r| r.run);
    let meta = SweepMeta {
        shard: None,
        ..m0.clone()
    };
    let summary = write_dir(out, &meta, &rows)?;
    Ok((meta, rows, summary))
}
