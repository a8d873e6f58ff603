//! Sweeps: reproducible on any number of threads, shards that merge into the whole, `values:`
//! cycling, bad `--vary` refused with the reason, a crash that is a row and not an abort, and
//! the binary's `sweep` and `sweep-merge`.
//!
//! Flights are short (a shot from a hover at 10 m, 3 s simulated) so the suite stays fast in
//! the debug profile.

use std::path::{Path, PathBuf};
use std::process::Command;

use firedrone_sitl::sweep::{
    Plan, RunResult, Shard, SweepSpec, SweepTable, draws, fly_runs, merge, write_csv, write_dir,
};

/// Hover at 10 m facing a window 3 m ahead, settle 2 s, fire, hold 1 s. The default world
/// (sensors, estimator, drag), so the seed matters.
const SHORT: &str = r#"
name = "short-shot"
params = ["builtin:params/firedrone.toml"]
max_duration_s = 30.0
start = { x_m = 0.0, y_m = 0.0, z_m = 10.0, yaw_deg = 90.0 }
launch_point = { x_m = 0.0, y_m = 0.0, z_m = 10.0 }
target = { x_m = 0.0, y_m = 3.0, z_m = 10.0 }
window = { width_m = 1.2, height_m = 1.0 }

[[steps]]
do = "arm"

[[steps]]
do = "goto"
x_m = 0.0
y_m = 0.0
z_m = 10.0

[[steps]]
do = "hold"
seconds = 2.0

[[steps]]
do = "fire"

[[steps]]
do = "hold"
seconds = 1.0
"#;

fn scenario_file(dir: &Path, extra: &str) -> PathBuf {
    let path = dir.join("short.toml");
    std::fs::write(&path, format!("{SHORT}\n{extra}")).unwrap();
    path
}

fn plan(file: &Path, runs: u64, vary: &[&str], shard: Option<Shard>) -> Result<Plan, String> {
    let vary: Vec<String> = vary.iter().map(|s| s.to_string()).collect();
    Plan::new("short.toml", file, &[], Some(runs), Some(7), &vary, shard)
}

fn names(plan: &Plan) -> Vec<String> {
    plan.prepared.names()
}

const WINDY: [&str; 2] = ["SIM_WIND_SPD=uniform:0:10", "SIM_WIND_TURB=normal:1.5:0.5"];

#[test]
fn same_seed_same_bytes_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let file = scenario_file(dir.path(), "");
    let p = plan(&file, 6, &WINDY, None).unwrap();
    let one = write_csv(&names(&p), &fly_runs(&p.prepared, &p.runs, 1, &|_| {}));
    let two = write_csv(&names(&p), &fly_runs(&p.prepared, &p.runs, 2, &|_| {}));
    assert_eq!(one, two);
    // The order the runs are given in does not matter either.
    let reversed: Vec<u64> = p.runs.iter().rev().copied().collect();
    let back = write_csv(&names(&p), &fly_runs(&p.prepared, &reversed, 2, &|_| {}));
    assert_eq!(one, back);
    assert_eq!(one.lines().count(), 7, "{one}");
    // Another seed draws other winds.
    let other = Plan::new(
        "short.toml",
        &file,
        &[],
        Some(6),
        Some(8),
        &WINDY.map(String::from),
        None,
    )
    .unwrap();
    let rows = fly_runs(&other.prepared, &other.runs, 2, &|_| {});
    assert_ne!(one, write_csv(&names(&other), &rows));
}

#[test]
fn two_shards_merged_equal_the_whole() {
    let dir = tempfile::tempdir().unwrap();
    let file = scenario_file(dir.path(), "");
    let whole = plan(&file, 5, &WINDY, None).unwrap();
    let rows = fly_runs(&whole.prepared, &whole.runs, 2, &|_| {});
    write_dir(&dir.path().join("whole"), &whole.meta, &rows).unwrap();
    let mut shard_dirs = Vec::new();
    for index in 0..2 {
        let shard = Shard { index, count: 2 };
        let p = plan(&file, 5, &WINDY, Some(shard)).unwrap();
        assert!(p.runs.iter().all(|r| r % 2 == index));
        let rows = fly_runs(&p.prepared, &p.runs, 1, &|_| {});
        let d = dir.path().join(format!("shard-{index}"));
        write_dir(&d, &p.meta, &rows).unwrap();
        shard_dirs.push(d);
    }
    // Given in any order.
    shard_dirs.reverse();
    let merged = dir.path().join("merged");
    merge(&shard_dirs, &merged).unwrap();
    for f in [
        "runs.csv",
        "summary.json",
        "sweep.json",
        "hit_rate.svg",
        "impacts.svg",
    ] {
        let a = std::fs::read(dir.path().join("whole").join(f)).unwrap();
        let b = std::fs::read(merged.join(f)).unwrap();
        assert!(a == b, "{f} differs after the merge");
    }

    // Shards that do not belong together, or an incomplete set, are refused with the reason.
    let err = merge(&shard_dirs[..1], &dir.path().join("m1")).unwrap_err();
    assert!(err.contains("shard 0/2 is missing"), "{err}");
    let err = merge(
        &[shard_dirs[0].clone(), shard_dirs[0].clone()],
        &dir.path().join("m2"),
    )
    .unwrap_err();
    assert!(err.contains("are both shard 1/2"), "{err}");
    let p = Plan::new(
        "short.toml",
        &file,
        &[],
        Some(5),
        Some(99),
        &WINDY.map(String::from),
        Some(Shard { index: 0, count: 2 }),
    )
    .unwrap();
    let d = dir.path().join("other-seed");
    write_dir(&d, &p.meta, &fly_runs(&p.prepared, &p.runs, 2, &|_| {})).unwrap();
    let err = merge(&[shard_dirs[0].clone(), d], &dir.path().join("m3")).unwrap_err();
    assert!(
        err.contains("not a shard of the same sweep") && err.contains("--seed 99 ≠ 7"),
        "{err}"
    );
    // A shard cut short (a row lost) is refused.
    let csv = shard_dirs[1].join("runs.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let cut: Vec<&str> = text.lines().take(2).collect();
    std::fs::write(&csv, cut.join("\n") + "\n").unwrap();
    let err = merge(&shard_dirs, &dir.path().join("m4")).unwrap_err();
    assert!(
        err.contains("(missing: run 2, 4): an unfinished shard?"),
        "{err}"
    );
}

#[test]
fn values_cycle_as_documented() {
    let vary = [
        "SIM_WIND_SPD=values:0,4,8".to_string(),
        "SIM_WIND_TURB=uniform:0:1".to_string(),
        "SIM_WIND_DIR=values:90,270".to_string(),
    ];
    let spec = SweepSpec::build(&SweepTable::default(), Some(12), Some(3), &vary).unwrap();
    let rows: Vec<Vec<f64>> = (0..12).map(|i| draws(&spec, i)).collect();
    // The first values: list cycles with the run: run i takes values[i mod 3].
    let wind: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(wind, [0., 4., 8., 0., 4., 8., 0., 4., 8., 0., 4., 8.]);
    // The next advances once the first has gone round: a full grid every 6 runs.
    let dir: Vec<f64> = rows.iter().map(|r| r[2]).collect();
    assert_eq!(
        dir,
        [
            90., 90., 90., 270., 270., 270., 90., 90., 90., 270., 270., 270.
        ]
    );
    // Random draws stay in range, differ between runs, and depend on (seed, run) alone:
    // not on the other varied parameters.
    assert!(rows.iter().all(|r| (0.0..1.0).contains(&r[1])));
    assert_ne!(rows[0][1], rows[1][1]);
    let alone = SweepSpec::build(
        &SweepTable::default(),
        Some(12),
        Some(3),
        &["SIM_WIND_TURB=uniform:0:1".to_string()],
    )
    .unwrap();
    assert_eq!(draws(&alone, 5)[0], rows[5][1]);

    // In a real sweep the column shows the same cycle.
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario_file(tmp.path(), "");
    let p = plan(&file, 4, &["LNCH_MAX_TILT=values:5,7.5"], None).unwrap();
    let csv = write_csv(&names(&p), &fly_runs(&p.prepared, &p.runs, 2, &|_| {}));
    let col: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap())
        .collect();
    assert_eq!(col, ["5", "7.5", "5", "7.5"]);
}

#[test]
fn bad_vary_is_refused_with_the_reason() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario_file(tmp.path(), "");
    let refused = |arg: &str| plan(&file, 2, &[arg], None).unwrap_err();
    for (arg, reason) in [
        (
            "SIM_WIND_SPEED=uniform:0:8",
            "unknown parameter `SIM_WIND_SPEED`",
        ),
        ("SIM_WIND_SPEED=uniform:0:8", "did you mean `SIM_WIND_SPD`?"),
        ("SIM_WIND_SPD", "expected NAME=DIST"),
        ("SIM_WIND_SPD=gauss:0:8", "unknown kind `gauss`"),
        ("SIM_WIND_SPD=uniform:8", "uniform takes two numbers"),
        ("SIM_WIND_SPD=uniform:8:2", "A must be below B"),
        ("SIM_WIND_SPD=uniform:0:x", "B `x` is not a number"),
        ("SIM_WIND_SPD=normal:5:0", "SD must be > 0"),
        ("SIM_WIND_SPD=values:", "value `` is not a number"),
        ("SIM_WIND_SPD=uniform:0:150", "out of range: B = 150"),
        ("SIM_WIND_SPD=uniform:-1:5", "out of range: A = -1"),
        ("SIM_WIND_SPD=normal:-2:1", "out of range: MEAN = -2"),
        (
            "SIM_WIND_SPD=normal:0:10000",
            "only 0.40 % of normal:0:10000",
        ),
        ("SIM_WIND_SPD=values:4,200", "out of range: value 2 = 200"),
        // MAVLink units: WPNAV_SPEED is cm/s, its range in the file is m/s.
        (
            "WPNAV_SPEED=uniform:100:6000",
            "B = 6000 (60 m/s in the file's units)",
        ),
        // Whole numbers and cross-parameter rules, found before anything flies.
        ("SIM_ENGINE_FAIL=uniform:0:15", "must be a whole number"),
        ("FD_RKT_MASS=uniform:1:7", "would be most of the"),
        ("SIM_SEED=values:1,2", "SIM_SEED is not varied"),
    ] {
        let err = refused(arg);
        assert!(err.contains(reason), "--vary {arg}: {err}");
    }
    let err = plan(
        &file,
        2,
        &["SIM_GPS1_NOISE=values:1", "SIM_GPS_NOISE=values:2"],
        None,
    )
    .unwrap_err();
    assert!(err.contains("varied twice"), "{err}");
    // The same draws in the scenario's [sweep] table are checked when it loads.
    let bad = scenario_file(
        tmp.path(),
        "[sweep]\nvary = [\"SIM_WIND_SPD=uniform:0:150\"]\n",
    );
    let err = plan(&bad, 2, &[], None).unwrap_err();
    assert!(
        err.contains("key `sweep`") && err.contains("out of range"),
        "{err}"
    );
}

#[test]
fn the_sweep_table_gives_the_defaults_and_the_command_line_wins() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario_file(
        tmp.path(),
        "[sweep]\nruns = 3\nseed = 11\nvary = [\"SIM_WIND_SPD=values:2,4\", \"SIM_WIND_TURB=uniform:0:1\"]\n",
    );
    let p = Plan::new("short.toml", &file, &[], None, None, &[], None).unwrap();
    assert_eq!((p.meta.runs, p.meta.seed), (3, 11));
    assert_eq!(
        p.meta.vary,
        ["SIM_WIND_SPD=values:2,4", "SIM_WIND_TURB=uniform:0:1"]
    );
    let p = Plan::new(
        "short.toml",
        &file,
        &[],
        Some(2),
        None,
        &[
            "SIM_WIND_SPD=values:6".into(),
            "SIM_WIND_DIR=values:0".into(),
        ],
        None,
    )
    .unwrap();
    assert_eq!((p.meta.runs, p.meta.seed), (2, 11));
    assert_eq!(
        p.meta.vary,
        [
            "SIM_WIND_SPD=values:6",
            "SIM_WIND_TURB=uniform:0:1",
            "SIM_WIND_DIR=values:0"
        ]
    );
}

#[test]
fn a_crash_is_a_row_not_an_abort() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario_file(tmp.path(), "");
    // Motor 1 dead (SIM_ENGINE_FAIL 1, SIM_ENGINE_MUL 0) every other run: it falls and crashes.
    let p = plan(
        &file,
        4,
        &["SIM_ENGINE_FAIL=values:1", "SIM_ENGINE_MUL=values:1,0"],
        None,
    )
    .unwrap();
    let rows = fly_runs(&p.prepared, &p.runs, 2, &|_| {});
    assert_eq!(rows.len(), 4);
    for r in &rows {
        if r.run % 2 == 1 {
            assert!(r.crashed && !r.completed, "{r:?}");
            assert_eq!(r.result, RunResult::NotFired);
            assert_eq!(r.miss_m, None);
        } else {
            assert!(!r.crashed && r.completed, "{r:?}");
            assert_ne!(r.result, RunResult::NotFired);
        }
    }
    let summary = write_dir(&tmp.path().join("out"), &p.meta, &rows).unwrap();
    assert_eq!(summary.crashed, 2);
    let json = std::fs::read_to_string(tmp.path().join("out/summary.json")).unwrap();
    assert!(
        json.contains("\"not_fired\": 2") && json.contains("\"crashed\": 2"),
        "{json}"
    );

    // The same fault from a scheduled event instead of a draw.
    let evented = scenario_file(
        tmp.path(),
        "[[events]]\nat_s = 0.0\nset = { SIM_ENGINE_FAIL = 1, SIM_ENGINE_MUL = 0 }\n",
    );
    let p = plan(&evented, 2, &["SIM_WIND_TURB=uniform:0:1"], None).unwrap();
    let rows = fly_runs(&p.prepared, &p.runs, 2, &|_| {});
    assert!(
        rows.iter()
            .all(|r| r.crashed && r.result == RunResult::NotFired),
        "{rows:?}"
    );
}

#[test]
fn a_draw_replaces_what_the_scenarios_events_set_at_the_start() {
    let tmp = tempfile::tempdir().unwrap();
    // The scenario raises the wind to 20 m/s at 0 s (as paper-wind sets its 8 m/s); the
    // drawn wind replaces it, and the draw decides whether the vehicle can hold to fire.
    let file = scenario_file(
        tmp.path(),
        "[[events]]\nat_s = 0.0\nset = { SIM_WIND_SPD = 20, SIM_WIND_T = 1 }\n",
    );
    let p = plan(&file, 1, &["SIM_WIND_SPD=values:0"], None).unwrap();
    let rows = fly_runs(&p.prepared, &p.runs, 1, &|_| {});
    assert_eq!(rows[0].result, RunResult::ThroughWindow, "{rows:?}");
    assert!(p.prepared.notes.is_empty());
    // A later event still applies, with a note.
    let file = scenario_file(
        tmp.path(),
        "[[events]]\nat_s = 1.0\nset = { SIM_WIND_SPD = 3 }\n",
    );
    let p = plan(&file, 1, &["SIM_WIND_SPD=values:0"], None).unwrap();
    assert_eq!(p.prepared.notes.len(), 1, "{:?}", p.prepared.notes);
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_firedrone-sitl"))
}

#[test]
fn binary_sweep_shards_and_merge() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario_file(tmp.path(), "");
    let args = |out: &Path| {
        let mut c = bin();
        c.arg("sweep")
            .arg(&file)
            .args([
                "--runs",
                "4",
                "--seed",
                "5",
                "--vary",
                "SIM_WIND_SPD=uniform:0:6",
            ])
            .args(["--vary", "SIM_WIND_TURB=values:0,1"])
            .arg("--out")
            .arg(out);
        c
    };
    let whole = tmp.path().join("whole");
    let out = args(&whole).args(["--threads", "2"]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("sweep short-shot (seed 5): 4 runs") && stdout.contains("hit rate"),
        "{stdout}"
    );
    // Not a terminal: no progress bar on stderr.
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut shards = Vec::new();
    for i in 0..2 {
        let d = tmp.path().join(format!("shard-{i}"));
        let out = args(&d)
            .args(["--shard", &format!("{i}/2"), "--threads", "1"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        shards.push(d);
    }
    let merged = tmp.path().join("merged");
    let out = bin()
        .arg("sweep-merge")
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "runs.csv",
        "summary.json",
        "sweep.json",
        "hit_rate.svg",
        "impacts.svg",
    ] {
        assert_eq!(
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(merged.join(f)).unwrap(),
            "{f}"
        );
    }
    let svg = std::fs::read_to_string(merged.join("impacts.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("window 1.2 m × 1 m"),
        "{svg}"
    );

    // A bad --vary: refused with the reason, exit 2, nothing flown or written.
    let bad = tmp.path().join("bad");
    let out = bin()
        .arg("sweep")
        .arg(&file)
        .args(["--vary", "SIM_WIND_SPD=uniform:0:500", "--out"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("out of range: B = 500"), "{err}");
    assert!(!bad.exists());
    // A bad shard.
    let out = args(&bad).args(["--shard", "2/2"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("0 ≤ I < K"));
}

/// The YAML literal block (`- |`) after the line containing `marker`, unindented.
fn yaml_script(yaml: &str, marker: &str) -> String {
    let mut lines = yaml
        .lines()
        .skip_while(|l| !l.contains(marker))
        .skip_while(|l| !l.trim_end().ends_with("- |"))
        .skip(1);
    let first = lines.next().expect("script after the marker");
    let indent = first.len() - first.trim_start().len();
    std::iter::once(first)
        .chain(
            lines.take_while(|l| l.len() - l.trim_start().len() >= indent || l.trim().is_empty()),
        )
        .map(|l| l.get(indent..).unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// `value` of the env entry `name` in a manifest.
fn yaml_env(yaml: &str, name: &str) -> String {
    let mut lines = yaml
        .lines()
        .skip_while(|l| !l.contains(&format!("name: {name}")));
    lines.next().expect("env entry");
    let value = lines.next().unwrap().trim();
    value
        .strip_prefix("value: ")
        .unwrap()
        .trim_matches('"')
        .to_string()
}

#[test]
fn the_cluster_jobs_run_their_shards_and_merge_without_a_cluster() {
    let tmp = tempfile::tempdir().unwrap();
    let file = scenario_file(tmp.path(), "");
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_firedrone-sitl"));
    let path = format!(
        "{}:{}",
        exe.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let cluster = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/cluster");
    let vary = "SIM_WIND_SPD=uniform:0:6 SIM_WIND_TURB=values:0,1";
    let whole = tmp.path().join("whole");
    let out = bin()
        .arg("sweep")
        .arg(&file)
        .args([
            "--runs",
            "5",
            "--seed",
            "3",
            "--vary",
            "SIM_WIND_SPD=uniform:0:6",
        ])
        .args(["--vary", "SIM_WIND_TURB=values:0,1", "--out"])
        .arg(&whole)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let same = |merged: &Path| {
        for f in ["runs.csv", "summary.json", "hit_rate.svg", "impacts.svg"] {
            assert_eq!(
                std::fs::read(whole.join(f)).unwrap(),
                std::fs::read(merged.join(f)).unwrap(),
                "{f} of {}",
                merged.display()
            );
        }
    };
    let sweep_env = |c: &mut Command| {
        c.env("PATH", &path)
            .env("SWEEP_SCENARIO", &file)
            .env("SWEEP_RUNS", "5")
            .env("SWEEP_SEED", "3")
            .env("SWEEP_VARY", vary);
    };

    // Slurm: an array of 3 tasks numbered from 1, then the merge.
    let slurm = tmp.path().join("slurm");
    for task in 1..=3 {
        let mut c = Command::new("bash");
        c.arg(cluster.join("slurm-sweep.sh"));
        sweep_env(&mut c);
        let out = c
            .env("SWEEP_DIR", &slurm)
            .env("SLURM_ARRAY_TASK_ID", task.to_string())
            .env("SLURM_ARRAY_TASK_MIN", "1")
            .env("SLURM_ARRAY_TASK_COUNT", "3")
            .env("SLURM_CPUS_PER_TASK", "1")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let out = Command::new("bash")
        .arg(cluster.join("slurm-merge.sh"))
        .env("PATH", &path)
        .env("SWEEP_DIR", &slurm)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    same(&slurm.join("merged"));

    // Kubernetes: the Indexed Job's own shell command for each completion index, then the
    // merge Job's.
    let job = std::fs::read_to_string(cluster.join("k8s-sweep-job.yaml")).unwrap();
    assert!(job.contains("completionMode: Indexed"));
    let completions = job
        .lines()
        .find_map(|l| l.trim().strip_prefix("completions: "))
        .unwrap();
    assert_eq!(
        yaml_env(&job, "SHARD_COUNT"),
        completions,
        "SHARD_COUNT ≠ completions"
    );
    let script = yaml_script(&job, "args:");
    assert!(
        script.contains("--shard \"$JOB_COMPLETION_INDEX/$SHARD_COUNT\""),
        "{script}"
    );
    let k8s = tmp.path().join("k8s");
    std::fs::create_dir_all(&k8s).unwrap();
    for index in 0..2 {
        let mut c = Command::new("sh");
        c.arg("-c").arg(&script);
        sweep_env(&mut c);
        let out = c
            .env("JOB_COMPLETION_INDEX", index.to_string())
            .env("SHARD_COUNT", "2")
            .env("THREADS", "2")
            .env("RESULTS", &k8s)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let merge_job = std::fs::read_to_string(cluster.join("k8s-merge-job.yaml")).unwrap();
    let out = Command::new("sh")
        .arg("-c")
        .arg(yaml_script(&merge_job, "args:"))
        .env("PATH", &path)
        .env("RESULTS", &k8s)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    same(&k8s.join("merged"));
}
