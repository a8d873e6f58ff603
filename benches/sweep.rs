//! Sweep throughput: runs per second of the paper's shot in wind (`paper-wind`, turbulence
//! σ_w 1 m/s, every run its own SIM_SEED) on 1 and 2 threads. Criterion reports the rate as
//! elements (runs) per second; the scaling ratio is the 2-thread rate over the 1-thread rate.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

use firedrone_sitl::builtin;
use firedrone_sitl::sweep::{Plan, fly_runs};

const RUNS: u64 = 48;

fn sweep(c: &mut Criterion) {
    let file = builtin::scenario("paper-wind");
    let vary = ["SIM_WIND_TURB=values:1".to_string()];
    let plan = Plan::new("paper-wind", &file, &[], Some(RUNS), Some(1), &vary, None)
        .expect("paper-wind sweeps");
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    g.throughput(Throughput::Elements(RUNS));
    for threads in [1, 2] {
        g.bench_function(format!("paper-wind {RUNS} runs, {threads} threads"), |b| {
            b.iter(|| fly_runs(&plan.prepared, &plan.runs, threads, &|_| {}))
        });
    }
    g.finish();
}

criterion_group!(benches, sweep);
criterion_main!(benches);
