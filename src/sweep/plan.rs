//! A sweep made ready from what the command line gives: the scenario, its parameters, the
//! spec (its `[sweep]` table with `--runs`, `--seed`, `--vary` on top) and the shard's runs.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::sim::scenario::{Scenario, SweepSpec};

use super::flight::Prepared;
use super::meta::{Shard, SweepMeta};
use super::row::fixed;
use super::summary::{SweepSummary, wilson};

/// Everything needed to fly a sweep (or one shard of it) and write its folder.
#[derive(Clone, Debug)]
pub struct Plan {
    pub prepared: Prepared,
    pub meta: SweepMeta,
    /// The run indices this machine flies.
    pub runs: Vec<u64>,
}

impl Plan {
    /// `scenario_arg` as given, `file` its path (or built-in path), `extra` the `--params`
    /// overlays. Refuses a bad spec with the reason; nothing has flown then.
    pub fn new(
        scenario_arg: &str,
        file: &Path,
        extra: &[PathBuf],
        runs: Option<u64>,
        seed: Option<u64>,
        vary: &[String],
        shard: Option<Shard>,
    ) -> Result<Self, String> {
        let scenario = Scenario::load(file).map_err(|e| e.to_string())?;
        // The table as written was checked when the scenario loaded (its errors name the file
        // and the key); what the command line adds is checked here.
        let table = scenario.sweep.clone().unwrap_or_default();
        let spec = SweepSpec::build(&table, runs, seed, vary)?;
        let base = scenario.param_set(extra).map_err(|e| e.to_string())?;
        let meta = SweepMeta::new(scenario_arg, &scenario, file, extra, &spec, shard)?;
        let runs = Shard::runs(shard, spec.runs);
        let prepared = Prepared::new(&scenario, base, spec)?;
        Ok(Self {
            prepared,
            meta,
            runs,
        })
    }
}

/// What `sweep` and `sweep-merge` print: the counts, the hit rate with its interval and the
/// miss distance.
pub fn render(meta: &SweepMeta, summary: &SweepSummary) -> String {
    let mut s = String::new();
    let what = match meta.shard {
        Some(sh) => format!("shard {sh}, {} of {} runs", summary.runs, meta.runs),
        None => format!("{} runs", summary.runs),
    };
    let _ = writeln!(
        s,
        "sweep {} (seed {}): {what}",
        meta.scenario_name, meta.seed
    );
    for v in &meta.vary {
        let _ = writeln!(s, "  vary                {v}");
    }
    let counts: Vec<String> = summary
        .counts
        .iter()
        .map(|(r, n)| format!("{} {n}", r.word()))
        .collect();
    let _ = writeln!(s, "  results             {}", counts.join(", "));
    if summary.crashed > 0 {
        let _ = writeln!(s, "  crashed             {}", summary.crashed);
    }
    if summary.errors > 0 {
        let _ = writeln!(
            s,
            "  could not fly       {} (the reason is in runs.csv's error column)",
            summary.errors
        );
    }
    if let Some(warning) = summary.identical_warning() {
        let _ = writeln!(s, "  warning             {warning}");
    }
    if let (Some(rate), Some((lo, hi))) = (summary.hit_rate(), wilson(summary.hits, summary.runs)) {
        let _ = writeln!(
            s,
            "  hit rate            {:.1} % (95 % Wilson {:.1}–{:.1} %)",
            rate * 100.0,
            lo * 100.0,
            hi * 100.0
        );
    }
    if let Some(m) = &summary.miss {
        let _ = writeln!(
            s,
            "  miss distance       mean {} m, sd {} m, p50 {} / p90 {} / p95 {} / p99 {} m (n {})",
            fixed(m.mean),
            m.sd.map_or("n/a".into(), fixed),
            fixed(m.p50),
            fixed(m.p90),
            fixed(m.p95),
            fixed(m.p99),
            m.n
        );
    }
    s
}
