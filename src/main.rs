//! Command line: parses arguments and hands over to the library. No logic here.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use std::net::SocketAddr;

use firedrone_sitl::builtin;
use firedrone_sitl::link::{self, Endpoint, RunOptions, Speedup};
use firedrone_sitl::params::{ParamSet, VehicleConfig};
use firedrone_sitl::record::TlogClock;
use firedrone_sitl::sim::FlightLog;
use firedrone_sitl::sim::SimVehicle;
use firedrone_sitl::sim::scenario::{Scenario, run};
use firedrone_sitl::vehicle::GeoPoint;

#[derive(Parser)]
#[command(
    name = "firedrone-sitl",
    version,
    about = "Simulated autopilot for the firefighting quadrotor",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    run: RunArgs,
}

/// Run the vehicle: a MAVLink 2 endpoint that QGroundControl, MAVProxy, pymavlink and MAVSDK
/// connect to (the default when no subcommand is given).
#[derive(clap::Args, Clone)]
struct RunArgs {
    /// Send to this UDP address first and answer whoever replies (repeatable; `none` for none).
    /// Default: udp:127.0.0.1:14550 (+10·instance), where QGroundControl listens.
    #[arg(long = "out", value_name = "udp:HOST:PORT")]
    outs: Vec<String>,
    /// Serve every client on this address (repeatable). Default: tcp:127.0.0.1:5760 (+10·instance).
    #[arg(long = "listen", value_name = "udp:HOST:PORT|tcp:HOST:PORT")]
    listens: Vec<Endpoint>,
    /// Simulated seconds per wall second, or `max` (sets SIM_SPEEDUP; 0 there means max).
    #[arg(long, default_value = "1")]
    speedup: Speedup,
    /// Home: latitude, longitude (degrees), altitude AMSL (m), heading (degrees).
    #[arg(
        long,
        default_value = "-35.363261,149.165230,584,353",
        allow_hyphen_values = true
    )]
    home: String,
    /// Instance number: system id N+1, every default port + 10·N.
    #[arg(long, default_value_t = 0)]
    instance: u16,
    /// Base parameter file (default: the built-in params/firedrone.toml, the vehicle of Table 1).
    #[arg(long = "base-params", default_value = firedrone_sitl::builtin::DEFAULT_PARAMS)]
    base_params: PathBuf,
    /// Parameter overlays applied after the base (repeatable).
    #[arg(long = "params")]
    params: Vec<PathBuf>,
    /// Where parameters changed over MAVLink persist. Default: sitl-state/instance-N.
    #[arg(long = "state-dir")]
    state_dir: Option<PathBuf>,
    /// Forget the persisted parameters and mission before starting.
    #[arg(long)]
    wipe: bool,
    /// Score rockets against this scenario's building and window (its target, launch_point and
    /// window; paper frame with its origin at home: x north, y west, z up). A shipped scenario
    /// by name (`paper`) or a file.
    #[arg(long, value_name = "NAME|FILE")]
    scenario: Option<String>,
    /// Allow listening on addresses other than loopback (reachable from other hosts).
    #[arg(long = "allow-remote")]
    allow_remote: bool,
    /// Sign and check every MAVLink 2 frame with this key: a file of 64 hex digits, or a
    /// passphrase (SHA-256 of it is the key, as MAVProxy's `signing setup` makes it).
    #[arg(long = "signing-key", value_name = "FILE")]
    signing_key: Option<PathBuf>,
    /// Accept unsigned frames from the peers of this --listen/--out endpoint while keyed
    /// (like ArduPilot's first serial port; repeatable).
    #[arg(long = "accept-unsigned", value_name = "udp:HOST:PORT|tcp:HOST:PORT")]
    accept_unsigned: Vec<Endpoint>,
    /// With --allow-remote, start even without a signing key (anyone who reaches the port can
    /// arm the vehicle and fire).
    #[arg(long)]
    insecure: bool,
    /// Record the session into this new folder: flight.tlog (every frame, both directions),
    /// flight.csv (100 Hz), session.jsonl; debrief.json and debrief.html at a clean end.
    #[arg(long, value_name = "DIR")]
    record: Option<PathBuf>,
    /// Fly a training task (a shipped one by name, `paper`, or a file): its site, time limit,
    /// instructor events and rules; the session is recorded (into --record DIR, default
    /// sessions/NAME-TIME) and ends when the vehicle has flown, landed and disarmed.
    #[arg(long, value_name = "NAME|FILE", conflicts_with = "scenario")]
    training: Option<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Run the MAVLink vehicle (same as no subcommand).
    Run(RunArgs),
    /// Fly a scenario headless, as fast as the machine allows; write DIR/flight.csv.
    Scenario {
        /// A shipped scenario by name (`paper`) or a scenario file (TOML).
        #[arg(value_name = "NAME|FILE")]
        scenario: String,
        /// Output folder (created if missing).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Extra parameter overlays applied after the scenario's own (repeatable).
        #[arg(long = "params")]
        params: Vec<PathBuf>,
    },
    /// Fly a scenario many times headless with parameters drawn at random, on every core;
    /// write DIR/runs.csv, summary.json, sweep.json, hit_rate.svg and impacts.svg.
    Sweep {
        /// A shipped scenario by name (`paper-wind`) or a scenario file (TOML).
        #[arg(value_name = "NAME|FILE")]
        scenario: String,
        /// Number of runs (default: the scenario's [sweep] runs, else 100).
        #[arg(long)]
        runs: Option<u64>,
        /// Sweep seed: run i's draws and SIM_SEED come from (seed, i) alone (default: the
        /// scenario's [sweep] seed, else 1).
        #[arg(long)]
        seed: Option<u64>,
        /// NAME=DIST, repeatable: NAME a MAVLink name (MAVLink units) or file key, DIST
        /// uniform:A:B, normal:MEAN:SD or values:A,B,C (run i takes values[i mod len]).
        #[arg(long = "vary", value_name = "NAME=DIST")]
        vary: Vec<String>,
        /// Worker threads (default: every core).
        #[arg(long)]
        threads: Option<usize>,
        /// Fly only the runs with i mod K = I (a cluster array job); join with sweep-merge.
        #[arg(long, value_name = "I/K")]
        shard: Option<firedrone_sitl::sweep::Shard>,
        /// Output folder (created if missing).
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
        /// Extra parameter overlays applied after the scenario's own (repeatable).
        #[arg(long = "params")]
        params: Vec<PathBuf>,
    },
    /// Join the folders of a sharded sweep (`sweep --shard I/K`) into the files one machine
    /// would have written.
    SweepMerge {
        /// The shard folders, every one of the K.
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
    },
    /// Rebuild debrief.json and debrief.html from a recorded session's folder (its journal and
    /// flight.csv; from a tlog alone, e.g. MAVProxy's, what it gives).
    Debrief {
        #[arg(value_name = "DIR")]
        dir: PathBuf,
    },
    /// Validate parameter files (base first, then overlays) and print the resulting set.
    CheckParams {
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Print the parameter table: MAVLink name, file key, value, unit, range and meaning.
    Params {
        /// Base parameter file (default: the built-in one).
        #[arg(long = "base-params", default_value = firedrone_sitl::builtin::DEFAULT_PARAMS)]
        base_params: PathBuf,
        /// Overlays applied after the base (repeatable).
        #[arg(long = "params")]
        params: Vec<PathBuf>,
        /// As the README's Markdown table.
        #[arg(long)]
        markdown: bool,
    },
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Scenario {
            scenario: name,
            out,
            params,
        }) => scenario(&name, &out, &params),
        Some(Command::Sweep {
            scenario,
            runs,
            seed,
            vary,
            threads,
            shard,
            out,
            params,
        }) => sweep(&scenario, runs, seed, &vary, threads, shard, &out, &params),
        Some(Command::SweepMerge { dirs, out }) => sweep_merge(&dirs, &out),
        Some(Command::CheckParams { files }) => check_params(&files),
        Some(Command::Debrief { dir }) => debrief(&dir),
        Some(Command::Params {
            base_params,
            params,
            markdown,
        }) => print_params(base_params, params, markdown),
        Some(Command::Run(args)) => run_vehicle(args),
        None => run_vehicle(cli.run),
    }
}

fn run_vehicle(args: RunArgs) -> ExitCode {
    match run_vehicle_inner(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run_vehicle_inner(args: RunArgs) -> Result<(), Box<dyn std::error::Error>> {
    let port_offset = 10 * args.instance;
    let home: Vec<f64> = args
        .home
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("--home {}: {e}", args.home))?;
    let [lat, lon, alt, heading] = home[..] else {
        return Err(format!("--home {}: expected LAT,LON,ALT,HEADING", args.home).into());
    };
    let origin = GeoPoint {
        lat_deg: lat,
        lon_deg: lon,
        alt_m: alt,
    };
    if !origin.is_valid() || !heading.is_finite() {
        return Err(format!("--home {}: not a valid location and heading", args.home).into());
    }
    let outs: Vec<SocketAddr> = if args.outs.is_empty() {
        vec![SocketAddr::from(([127, 0, 0, 1], 14550 + port_offset))]
    } else {
        let mut v = Vec::new();
        for o in &args.outs {
            if o == "none" {
                continue;
            }
            match o.parse::<Endpoint>()? {
                Endpoint::Udp(a) => v.push(a),
                Endpoint::Tcp(_) => return Err(format!("--out {o}: only udp: targets").into()),
            }
        }
        v
    };
    let listens = if args.listens.is_empty() {
        vec![Endpoint::Tcp(SocketAddr::from((
            [127, 0, 0, 1],
            5760 + port_offset,
        )))]
    } else {
        args.listens.clone()
    };
    let mut remote = false;
    for l in &listens {
        let (Endpoint::Udp(a) | Endpoint::Tcp(a)) = l;
        if !a.ip().is_loopback() && !args.allow_remote {
            return Err(format!("refusing to listen on {a}: other hosts could reach the vehicle; pass --allow-remote").into());
        }
        remote |= !a.ip().is_loopback();
    }
    remote |= outs.iter().any(|a| !a.ip().is_loopback());
    for e in &args.accept_unsigned {
        if !listens.contains(e) && !matches!(e, Endpoint::Udp(a) if outs.contains(a)) {
            return Err(format!(
                "--accept-unsigned {e}: not one of the --listen or --out endpoints"
            )
            .into());
        }
    }
    let state_dir = args
        .state_dir
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("sitl-state/instance-{}", args.instance)));
    let signing_key = match &args.signing_key {
        Some(file) => {
            let text = std::fs::read_to_string(file)
                .map_err(|e| format!("{}: cannot read: {e}", file.display()))?;
            Some(
                firedrone_sitl::mavlink::signing::key_from_file_text(&text)
                    .map_err(|e| format!("{}: {e}", file.display()))?,
            )
        }
        None => None,
    };
    let state_file = state_dir.join("params.toml");
    if args.wipe {
        for file in [state_file.clone(), state_dir.join("mission.toml")] {
            if file.exists() {
                std::fs::remove_file(&file)
                    .map_err(|e| format!("{}: cannot wipe: {e}", file.display()))?;
            }
        }
    }
    let mut files = vec![args.base_params.clone()];
    files.extend(args.params.iter().cloned());
    let mut vehicle = SimVehicle::new(files, Some(state_file), origin, heading.to_radians())?;
    if let Some(name) = &args.scenario {
        let file = &scenario_path(name)?;
        let facade = Scenario::load(file)?.facade().ok_or_else(|| {
            format!(
                "{}: no building to score against (needs target, launch_point and window)",
                file.display()
            )
        })?;
        vehicle.set_facade(Some(facade));
    }
    // A bad training file stops here, before anything listens.
    let task = match &args.training {
        Some(name) => {
            let path = training_path(name)?;
            Some(firedrone_sitl::training::TrainingTask::load(&path)?)
        }
        None => None,
    };
    let speedup = firedrone_sitl::params::Key::SIM_SPEEDUP.index();
    vehicle.set_param(speedup, args.speedup.as_param())?;
    if args.instance > 0 {
        let sysid = firedrone_sitl::params::Key::VEHICLE_SYSID.index();
        vehicle.set_param(sysid, f64::from(args.instance) + 1.0)?;
    }
    let unix_epoch_us = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_micros() as u64);
    let record_dir = match (&args.record, &task) {
        (Some(dir), _) => Some(dir.clone()),
        (None, Some(t)) => Some(PathBuf::from(format!(
            "sessions/{}-{}",
            t.name,
            firedrone_sitl::time::rfc3339_utc(unix_epoch_us)
                .replace([':', '-'], "")
                .split('.')
                .next()
                .unwrap_or_default()
                .to_owned()
                + "Z"
        ))),
        (None, None) => None,
    };
    let recording = match &record_dir {
        Some(dir) => {
            firedrone_sitl::record::check_folder(dir)?;
            // Chosen at the start: a later SIM_SPEEDUP change keeps this clock.
            let clock = if args.speedup == Speedup::Factor(1.0) {
                TlogClock::Wall
            } else {
                TlogClock::Simulated
            };
            eprintln!("recording the session in {}", dir.display());
            Some(firedrone_sitl::record::Plan {
                dir: dir.clone(),
                task,
                clock,
            })
        }
        None => None,
    };
    let stop = std::sync::Arc::new(link::Stop::default());
    let options = RunOptions {
        outs,
        listens,
        unix_epoch_us,
        signing_key,
        accept_unsigned: args.accept_unsigned.clone(),
        signing_file: Some(state_dir.join("signing.toml")),
        stop: stop.clone(),
    };
    if remote && !link::signing_configured(&options) {
        if !args.insecure {
            return Err(
                "refusing to start: other hosts could reach this vehicle, which carries a \
                        rocket, and no signing key is set. Provision one with --signing-key FILE \
                        (64 hex digits or a passphrase), or from this machine with MAVProxy's \
                        `signing setup PASSPHRASE`; or pass --insecure to run unsigned anyway"
                    .into(),
            );
        }
        eprintln!(
            "warning: --insecure: reachable from other hosts without signing; anyone who reaches \
             the port can arm the vehicle and fire"
        );
        tracing::warn!("insecure: remote links without signing");
    }
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    let end = runtime.block_on(async {
        // Ctrl-C and SIGTERM end the run cleanly (a recorded session writes its debrief).
        tokio::spawn(async move {
            let mut term =
                tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).ok();
            let terminated = async {
                match term.as_mut() {
                    Some(t) => {
                        t.recv().await;
                    }
                    None => std::future::pending::<()>().await,
                }
            };
            tokio::select! {
                _ = tokio::signal::ctrl_c() => {}
                _ = terminated => {}
            }
            stop.request();
            // A second Ctrl-C does not wait for the clean end.
            let _ = tokio::signal::ctrl_c().await;
            eprintln!("interrupted again: exiting now");
            std::process::exit(130);
        });
        link::run(vehicle, options, recording).await
    })?;
    if let Some(dir) = record_dir {
        eprintln!(
            "session ended ({}): {}",
            end.word(),
            dir.join(firedrone_sitl::record::DEBRIEF_HTML).display()
        );
    }
    Ok(())
}

/// A training task named on the command line: a file, or a shipped task by name.
fn training_path(name: &str) -> Result<PathBuf, String> {
    let path = builtin::training(name);
    if path.is_file() || builtin::is_builtin(&path) {
        Ok(path)
    } else {
        Err(format!(
            "--training {name}: no such file, and no shipped training task of that name (shipped: {})",
            builtin::training_names().join(", ")
        ))
    }
}

fn debrief(dir: &Path) -> ExitCode {
    match firedrone_sitl::record::rebuild(dir) {
        Ok(d) => {
            let score = d
                .score
                .as_ref()
                .map_or("not scored (no training task)".to_string(), |s| {
                    format!("{} / {}", s.points, s.max)
                });
            println!("score      {score}");
            for x in d.score.iter().flat_map(|s| &s.deductions) {
                println!("  -{:<5} {} ×{}: {}", x.points, x.rule, x.count, x.reason);
            }
            for shot in &d.shots {
                println!(
                    "shot       rocket {} at {:.1} s: {}{}",
                    shot.round,
                    shot.t_s,
                    shot.result,
                    shot.miss_m
                        .map_or(String::new(), |m| format!(", {m:.2} m from the centre"))
                );
            }
            println!(
                "written    {} and {}",
                dir.join(firedrone_sitl::record::DEBRIEF_JSON).display(),
                dir.join(firedrone_sitl::record::DEBRIEF_HTML).display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// A scenario named on the command line: a file, or a shipped scenario by name.
fn scenario_path(name: &str) -> Result<PathBuf, String> {
    let path = builtin::scenario(name);
    if path.is_file() || builtin::is_builtin(&path) {
        Ok(path)
    } else {
        Err(format!(
            "{name}: no such file, and no shipped scenario of that name (shipped: {})",
            builtin::scenario_names().join(", ")
        ))
    }
}

fn scenario(name: &str, out: &Path, extra: &[PathBuf]) -> ExitCode {
    let result = (|| -> Result<bool, Box<dyn std::error::Error>> {
        let file = scenario_path(name)?;
        let scenario = Scenario::load(&file)?;
        let params = scenario.param_set(extra)?;
        std::fs::create_dir_all(out)
            .map_err(|e| format!("{}: cannot create: {e}", out.display()))?;
        let csv = out.join("flight.csv");
        let writer = std::io::BufWriter::new(
            std::fs::File::create(&csv)
                .map_err(|e| format!("{}: cannot create: {e}", csv.display()))?,
        );
        let started = std::time::Instant::now();
        let mut log = FlightLog::new(writer)?;
        let summary = run(&scenario, &params, Some(&mut log))?;
        log.finish()?;
        let wall = started.elapsed();
        print!("{}", summary.render());
        println!(
            "  wall time               {:.1} ms ({}), log {}",
            wall.as_secs_f64() * 1e3,
            if cfg!(debug_assertions) {
                "debug build"
            } else {
                "release build"
            },
            csv.display()
        );
        Ok(summary.completed)
    })();
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn print_params(base: PathBuf, overlays: Vec<PathBuf>, markdown: bool) -> ExitCode {
    let mut files = vec![base.clone()];
    files.extend(overlays);
    match ParamSet::load(&files).and_then(|set| VehicleConfig::from_params(&set).map(|_| set)) {
        Ok(set) if markdown => {
            let text = builtin::read(&base).unwrap_or_default();
            print!("{}", firedrone_sitl::params::markdown_table(&set, &text));
            ExitCode::SUCCESS
        }
        Ok(set) => {
            print!("{}", set.render_table());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// `sweep`: plan (refusing a bad --vary before anything flies), fly on `threads` threads with
/// a progress bar on stderr (hidden when stderr is not a terminal), write the folder.
#[allow(clippy::too_many_arguments)]
fn sweep(
    name: &str,
    runs: Option<u64>,
    seed: Option<u64>,
    vary: &[String],
    threads: Option<usize>,
    shard: Option<firedrone_sitl::sweep::Shard>,
    out: &Path,
    extra: &[PathBuf],
) -> ExitCode {
    use firedrone_sitl::sweep;
    use std::io::IsTerminal;
    let result = (|| -> Result<(), String> {
        let file = scenario_path(name)?;
        let plan = sweep::Plan::new(name, &file, extra, runs, seed, vary, shard)?;
        let threads = match threads {
            Some(0) => return Err("--threads 0: needs at least one thread".into()),
            Some(t) => t,
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        for note in &plan.prepared.notes {
            eprintln!("note: {note}");
        }
        let bar = if std::io::stderr().is_terminal() {
            indicatif::ProgressBar::new(plan.runs.len() as u64)
        } else {
            indicatif::ProgressBar::hidden()
        };
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs  {per_sec}  ETA {eta}  {msg}",
            )
            .map_err(|e| e.to_string())?,
        );
        let hits = std::sync::atomic::AtomicU64::new(0);
        let started = std::time::Instant::now();
        let rows = sweep::fly_runs(&plan.prepared, &plan.runs, threads, &|row| {
            let hit = u64::from(row.result == sweep::RunResult::ThroughWindow);
            let h = hits.fetch_add(hit, std::sync::atomic::Ordering::Relaxed) + hit;
            bar.inc(1);
            bar.set_message(format!("{h} through the window"));
        });
        bar.finish_and_clear();
        let wall = started.elapsed().as_secs_f64();
        let summary = sweep::write_dir(out, &plan.meta, &rows)?;
        print!("{}", sweep::render(&plan.meta, &summary));
        println!(
            "  wall time           {wall:.2} s on {threads} thread{} ({:.1} runs/s, {}), files in {}",
            if threads == 1 { "" } else { "s" },
            rows.len() as f64 / wall.max(1e-9),
            if cfg!(debug_assertions) {
                "debug build"
            } else {
                "release build"
            },
            out.display()
        );
        Ok(())
    })();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn sweep_merge(dirs: &[PathBuf], out: &Path) -> ExitCode {
    match firedrone_sitl::sweep::merge(dirs, out) {
        Ok((meta, _, summary)) => {
            print!("{}", firedrone_sitl::sweep::render(&meta, &summary));
            println!("  merged {} folders into {}", dirs.len(), out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn check_params(files: &[PathBuf]) -> ExitCode {
    match ParamSet::load(files).and_then(|set| VehicleConfig::from_params(&set).map(|_| set)) {
        Ok(set) => {
            for (def, value) in set.iter() {
                println!(
                    "{:<36} {:>14} {:<8} {}",
                    def.key,
                    value,
                    def.unit,
                    set.origin(def.key).display()
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
