//! What a sweep's rows add up to, and summary.json.
//!
//! Everything here is a function of the rows sorted by run (sums in run order, fixed 6-decimal
//! printing, a fixed field order), so shards merged give the bytes one machine gives.

use std::fmt::Write as _;

use super::meta::SweepMeta;
use super::row::{RUN_RESULTS, Row, RunResult, fixed};
use crate::sim::scenario::{Dist, Vary};

/// z of a two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;
/// Bins per parameter for uniform and normal draws.
const BINS: usize = 10;

/// The Wilson score interval (95 %) of `hits` successes in `n` trials; None for n = 0.
pub fn wilson(hits: u64, n: u64) -> Option<(f64, f64)> {
    if n == 0 {
        return None;
    }
    let (h, n) = (hits as f64, n as f64);
    let p = h / n;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    Some(((centre - half).max(0.0), (centre + half).min(1.0)))
}

/// Mean, standard deviation and percentiles of a sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Stats {
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (n − 1); None below 2 values.
    pub sd: Option<f64>,
    pub p50: f64,
    pub p90: f64,
    pub p95: f64,
    pub p99: f64,
}

impl Stats {
    /// None for an empty sample. Percentiles interpolate linearly between order statistics
    /// (numpy's default).
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n as f64;
        let sd = (n >= 2).then(|| {
            (values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        });
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let pct = |p: f64| {
            let pos = p * (n - 1) as f64;
            let lo = pos.floor() as usize;
            let hi = (lo + 1).min(n - 1);
            sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
        };
        Some(Self {
            n,
            mean,
            sd,
            p50: pct(0.50),
            p90: pct(0.90),
            p95: pct(0.95),
            p99: pct(0.99),
        })
    }
}

/// The runs whose value of one parameter falls in [low, high] (high included in the last bin).
#[derive(Clone, Debug, PartialEq)]
pub struct Bin {
    pub low: f64,
    pub high: f64,
    pub runs: u64,
    pub hits: u64,
}

/// The hit rate against one varied parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct ByParameter {
    pub name: String,
    pub bins: Vec<Bin>,
}

/// A sweep's (or a shard's) figures.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSummary {
    pub runs: u64,
    pub counts: Vec<(RunResult, u64)>,
    pub crashed: u64,
    pub errors: u64,
    pub hits: u64,
    pub miss: Option<Stats>,
    pub by_parameter: Vec<ByParameter>,
    /// Something was varied, there are two rows or more, and every row came out the same
    /// ([`Row::same_outcome`]): the draws changed nothing.
    pub identical: bool,
}

/// The bins of one varied parameter: one per distinct value for `values:`, otherwise
/// [`BINS`] equal bins over [A, B] (uniform) or the range's part of MEAN ± 3 SD (normal).
fn bin_edges(vary: &Vary) -> Vec<(f64, f64)> {
    let (low, high) = match &vary.dist {
        Dist::Values(values) => {
            let mut seen: Vec<f64> = Vec::new();
            for v in values {
                if !seen.iter().any(|s| s.to_bits() == v.to_bits()) {
                    seen.push(*v);
                }
            }
            return seen.into_iter().map(|v| (v, v)).collect();
        }
        Dist::Uniform { low, high } => (*low, *high),
        Dist::Normal { mean, sd } => {
            let (lo, hi) = vary.range();
            ((mean - 3.0 * sd).max(lo), (mean + 3.0 * sd).min(hi))
        }
    };
    // Edges to 12 significant digits (0.6, not 0.6000000000000001); the ends exactly.
    let edge = |k: usize| match k {
        0 => low,
        BINS => high,
        _ => {
            let x = low + (high - low) * k as f64 / BINS as f64;
            format!("{x:.11e}").parse().unwrap_or(x)
        }
    };
    (0..BINS).map(|k| (edge(k), edge(k + 1))).collect()
}

fn bin_of(edges: &[(f64, f64)], v: f64, discrete: bool) -> Option<usize> {
    if discrete {
        return edges.iter().position(|(a, _)| a.to_bits() == v.to_bits());
    }
    let last = edges.len().checked_sub(1)?;
    Some(
        edges
            .iter()
            .position(|&(_, b)| v < b)
            .unwrap_or(last)
            .min(last),
    )
}

impl SweepSummary {
    /// From rows sorted by run.
    pub fn of(vary: &[Vary], rows: &[Row]) -> Self {
        let count = |r: RunResult| rows.iter().filter(|row| row.result == r).count() as u64;
        let counts: Vec<(RunResult, u64)> = RUN_RESULTS.iter().map(|&r| (r, count(r))).collect();
        let misses: Vec<f64> = rows.iter().filter_map(|r| r.miss_m).collect();
        let by_parameter = vary
            .iter()
            .enumerate()
            .map(|(k, v)| {
                let edges = bin_edges(v);
                let discrete = matches!(v.dist, Dist::Values(_));
                let mut bins: Vec<Bin> = edges
                    .iter()
                    .map(|&(low, high)| Bin {
                        low,
                        high,
                        runs: 0,
                        hits: 0,
                    })
                    .collect();
                for row in rows {
                    if let Some(b) = row.values.get(k).and_then(|&x| bin_of(&edges, x, discrete)) {
                        bins[b].runs += 1;
                        bins[b].hits += u64::from(row.result == RunResult::ThroughWindow);
                    }
                }
                ByParameter {
                    name: v.name.clone(),
                    bins,
                }
            })
            .collect();
        Self {
            runs: rows.len() as u64,
            hits: count(RunResult::ThroughWindow),
            counts,
            crashed: rows.iter().filter(|r| r.crashed).count() as u64,
            errors: rows.iter().filter(|r| !r.error.is_empty()).count() as u64,
            miss: Stats::of(&misses),
            by_parameter,
            identical: !vary.is_empty()
                && rows.len() >= 2
                && rows.windows(2).all(|w| w[0].same_outcome(&w[1])),
        }
    }

    /// What to say when [`SweepSummary::identical`] holds, else None.
    pub fn identical_warning(&self) -> Option<String> {
        self.identical.then(|| {
            format!(
                "every one of the {} runs came out identical: the varied parameters changed \
                 nothing in this scenario's world, so the hit-rate chart is flat by construction",
                self.runs
            )
        })
    }

    pub fn hit_rate(&self) -> Option<f64> {
        (self.runs > 0).then(|| self.hits as f64 / self.runs as f64)
    }

    /// summary.json.
    pub fn to_json(&self, meta: &SweepMeta) -> String {
        let num = |x: Option<f64>| x.map_or("null".to_string(), fixed);
        let pair = |x: Option<(f64, f64)>| {
            x.map_or("null".to_string(), |(a, b)| {
                format!("[{}, {}]", fixed(a), fixed(b))
            })
        };
        let mut s = String::from("{\n");
        let _ = writeln!(s, "  \"scenario\": {},", json_string(&meta.scenario));
        let _ = writeln!(s, "  \"seed\": {},", meta.seed);
        let _ = writeln!(s, "  \"sweep_runs\": {},", meta.runs);
        let _ = writeln!(
            s,
            "  \"shard\": {},",
            meta.shard
                .map_or("null".to_string(), |sh| json_string(&sh.to_string()))
        );
        let vary: Vec<String> = meta.vary.iter().map(|v| json_string(v)).collect();
        let _ = writeln!(s, "  \"vary\": [{}],", vary.join(", "));
        let _ = writeln!(s, "  \"runs\": {},", self.runs);
        s += "  \"counts\": {";
        let counts: Vec<String> = self
            .counts
            .iter()
            .map(|(r, n)| format!("\"{}\": {n}", r.word()))
            .collect();
        s += &counts.join(", ");
        s += "},\n";
        let _ = writeln!(s, "  \"crashed\": {},", self.crashed);
        let _ = writeln!(s, "  \"errors\": {},", self.errors);
        let _ = writeln!(s, "  \"hit_rate\": {},", num(self.hit_rate()));
        let _ = writeln!(
            s,
            "  \"hit_rate_ci95\": {},",
            pair(wilson(self.hits, self.runs))
        );
        match &self.miss {
            None => s += "  \"miss_m\": null,\n",
            Some(m) => {
                let _ = writeln!(
                    s,
                    "  \"miss_m\": {{\"n\": {}, \"mean\": {}, \"sd\": {}, \"p50\": {}, \"p90\": {}, \"p95\": {}, \"p99\": {}}},",
                    m.n,
                    fixed(m.mean),
                    num(m.sd),
                    fixed(m.p50),
                    fixed(m.p90),
                    fixed(m.p95),
                    fixed(m.p99)
                );
            }
        }
        let _ = writeln!(s, "  \"identical_rows\": {},", self.identical);
        s += "  \"by_parameter\": [";
        for (k, p) in self.by_parameter.iter().enumerate() {
            s += if k == 0 { "\n" } else { ",\n" };
            let _ = writeln!(s, "    {{\"name\": {}, \"bins\": [", json_string(&p.name));
            for (j, b) in p.bins.iter().enumerate() {
                let rate = (b.runs > 0).then(|| b.hits as f64 / b.runs as f64);
                let _ = write!(
                    s,
                    "      {{\"low\": {}, \"high\": {}, \"runs\": {}, \"hits\": {}, \"hit_rate\": {}, \"ci95\": {}}}{}",
                    b.low,
                    b.high,
                    b.runs,
                    b.hits,
                    num(rate),
                    pair(wilson(b.hits, b.runs)),
                    if j + 1 < p.bins.len() { ",\n" } else { "\n" }
                );
            }
            s += "    ]}";
        }
        if !self.by_parameter.is_empty() {
            s += "\n  ";
        }
        s += "]\n}\n";
        s
    }
}

/// A JSON string literal.
pub(crate) fn json_string(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_known_values() {
        // 8 of 10: Wilson 95 % is [0.4902, 0.9433].
        let (lo, hi) = wilson(8, 10).unwrap();
        assert!(
            (lo - 0.4902).abs() < 1e-4 && (hi - 0.9433).abs() < 1e-4,
            "{lo} {hi}"
        );
        let (lo, hi) = wilson(0, 20).unwrap();
        assert_eq!(lo, 0.0);
        assert!((hi - 0.1611).abs() < 1e-4, "{hi}");
        assert_eq!(wilson(0, 0), None);
    }

    #[test]
    fn percentiles_interpolate() {
        let s = Stats::of(&[4.0, 1.0, 3.0, 2.0, 5.0]).unwrap();
        assert_eq!((s.mean, s.p50), (3.0, 3.0));
        assert!((s.p90 - 4.6).abs() < 1e-12);
        assert!((s.sd.unwrap() - 2.5f64.sqrt()).abs() < 1e-12);
    }
}
