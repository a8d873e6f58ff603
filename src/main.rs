//! Command line: parses the arguments (clap), runs the vehicle's runtime (tokio, the signals),
//! prints and picks the exit code. What to start and whether it may is decided in the library
//! (`firedrone_sitl::startup`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use firedrone_sitl::builtin;
use firedrone_sitl::link::{self, Endpoint, Speedup};
use firedrone_sitl::startup::{
    self, FramesArgs, PhysicsArgs, ScenarioFlight, SweepArgs, VehicleArgs,
};

#[derive(Parser)]
#[command(
    name = "firedrone-sitl",
    version,
    about = "Simulated autopilot for the firefighting quadrotor",
    args_conflicts_with_subcommands = true,
    after_help = firedrone_sitl::builtin::listing()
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
    /// Simulated seconds per wall second (above 0, at most 100000), or `max` (sets SIM_SPEEDUP;
    /// 0 there means max).
    #[arg(
        long,
        default_value = "1",
        value_name = "F|max",
        allow_hyphen_values = true
    )]
    speedup: Speedup,
    /// Home: latitude, longitude (degrees), altitude AMSL (m), heading (degrees).
    #[arg(long, default_value = startup::DEFAULT_HOME, allow_hyphen_values = true)]
    home: String,
    /// Instance number 0–253: system id N+1, every default port + 10·N (`-I N`, as
    /// sim_vehicle.py).
    #[arg(short = 'I', long, default_value_t = 0, value_name = "N",
          value_parser = startup::parse_instance, allow_hyphen_values = true)]
    instance: u16,
    /// Base parameter file (default: the built-in params/firedrone.toml, the vehicle of Table 1).
    #[arg(long = "base-params", default_value = firedrone_sitl::builtin::DEFAULT_PARAMS)]
    base_params: PathBuf,
    /// Parameter overlays applied after the base (repeatable; `--defaults A,B` as ArduPilot's
    /// SITL takes them): TOML, or ArduPilot `.parm` files (`NAME VALUE`, MAVLink names).
    #[arg(long = "params", visible_alias = "defaults", value_delimiter = ',')]
    params: Vec<PathBuf>,
    /// Where parameters changed over MAVLink persist. Default: sitl-state/instance-N.
    #[arg(long = "state-dir")]
    state_dir: Option<PathBuf>,
    /// Forget everything saved in the state folder before starting: parameters, mission and
    /// signing key (`-w`, as ArduPilot's -w wipes its storage).
    #[arg(short = 'w', long)]
    wipe: bool,
    /// Score rockets against this scenario's building and window (its target, launch_point and
    /// window; paper frame with its origin at home: x north, y west, z up). A shipped scenario
    /// by name (`paper`) or a file. Without it (and without --training) the site is `paper`'s.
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
    /// sessions/NAME-TIME) and ends when the vehicle has flown, landed and disarmed: the
    /// debrief is written and the vehicle runs on until Ctrl-C.
    #[arg(long, value_name = "NAME|FILE", conflicts_with = "scenario")]
    training: Option<String>,
    /// Exit when the training session is over (for scripts) instead of running on.
    #[arg(long = "exit-at-end", requires = "training")]
    exit_at_end: bool,
    /// Send the aiming camera's live video (RTP H.264) here (repeatable; default
    /// udp:127.0.0.1:5600, QGroundControl's, + 10 per instance; `none`: no video). With
    /// --record, the session's video is also written as flight.mp4.
    #[arg(long = "video", value_name = "udp:HOST:PORT|none")]
    videos: Vec<String>,
    /// Send the thermal (white-hot) view as a second stream here (repeatable; default none).
    #[arg(long = "thermal", value_name = "udp:HOST:PORT")]
    thermals: Vec<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Run the MAVLink vehicle (same as no subcommand).
    Run(RunArgs),
    /// Be the physics for a real ArduCopter (ArduPilot's JSON SITL interface: `arducopter
    /// --model JSON:127.0.0.1`): the paper's dynamics, our wind, the launcher on SERVO9/10,
    /// shots scored against the scenario's window. Lockstep: one reply per servo packet.
    Physics(PhysicsCli),
    /// Fly a scenario headless, as fast as the machine allows; write DIR/flight.csv, its
    /// figures (the paper's Figures 6–8 and an overview, SVG) and DIR/index.html showing them.
    #[command(after_help = firedrone_sitl::builtin::listing())]
    Scenario {
        /// A shipped scenario by name (`paper`) or a scenario file (TOML).
        #[arg(value_name = "NAME|FILE", required_unless_present_any = ["list", "print"])]
        scenario: Option<String>,
        /// Output folder (created if missing).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Extra parameter overlays applied after the scenario's own (repeatable).
        #[arg(long = "params")]
        params: Vec<PathBuf>,
        /// Write the aiming camera's frames into DIR as PNG (frame-NNNNNN.png, launch-N.png,
        /// impact-N.png).
        #[arg(long, value_name = "DIR")]
        frames: Option<PathBuf>,
        /// Periodic frames per simulated second with --frames.
        #[arg(long, value_name = "F", default_value_t = startup::DEFAULT_FRAMES_FPS, requires = "frames")]
        frames_fps: f64,
        /// List the shipped scenarios and training tasks with their descriptions, and the
        /// built-in parameter files.
        #[arg(long, conflicts_with_all = ["scenario", "print"])]
        list: bool,
        /// Print a shipped scenario (or any built-in file, by its builtin: path) in a form that
        /// runs when saved anywhere: `scenario --print paper > mine.toml`.
        #[arg(long, value_name = "NAME|builtin:PATH", conflicts_with = "scenario")]
        print: Option<String>,
    },
    /// Fly a scenario many times headless with parameters drawn at random, on every core;
    /// write DIR/runs.csv, summary.json, sweep.json, hit_rate.svg (when something is varied)
    /// and impacts.svg; `--run I` flies one run again alone, with its flight log.
    Sweep(SweepCli),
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
    /// Validate parameter files, laid in order over the base as `run` lays its --params (a
    /// partial overlay checks alone), and print the resulting set with each value's file.
    CheckParams {
        /// Base parameter file (default: the built-in one).
        #[arg(long = "base-params", default_value = firedrone_sitl::builtin::DEFAULT_PARAMS)]
        base_params: PathBuf,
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

// `physics`'s arguments (no doc comment: the variant's is the help text).
#[derive(clap::Args)]
struct PhysicsCli {
    /// Where ArduPilot sends its servo packets. Default: udp:127.0.0.1:9002 (+10·instance).
    #[arg(long, value_name = "udp:HOST:PORT")]
    listen: Option<Endpoint>,
    /// Instance number, as ArduPilot's -I N: the default port is 9002 + 10·N.
    #[arg(long, default_value_t = 0)]
    instance: u16,
    /// Allow listening on addresses other than loopback (reachable from other hosts).
    #[arg(long = "allow-remote")]
    allow_remote: bool,
    /// The site (building, window, launch point) and the start point: a shipped scenario by
    /// name (`paper`) or a file. Without one the vehicle starts at home and shots are not
    /// scored.
    #[arg(long, value_name = "NAME|FILE")]
    scenario: Option<String>,
    /// Base parameter file (default: the built-in params/firedrone.toml, the vehicle of Table 1).
    #[arg(long = "base-params", default_value = firedrone_sitl::builtin::DEFAULT_PARAMS)]
    base_params: PathBuf,
    /// Parameter overlays applied after the base (repeatable): wind, turbulence, SIM_SEED.
    #[arg(long = "params")]
    params: Vec<PathBuf>,
    /// Record the session into this new folder: flight.csv (100 Hz), session.jsonl,
    /// shots.jsonl; debrief.json and debrief.html at the end (Ctrl-C). Without it, shots are
    /// appended to ./shots.jsonl.
    #[arg(long, value_name = "DIR")]
    record: Option<PathBuf>,
}

impl From<PhysicsCli> for PhysicsArgs {
    fn from(a: PhysicsCli) -> Self {
        PhysicsArgs {
            listen: a.listen,
            instance: a.instance,
            allow_remote: a.allow_remote,
            scenario: a.scenario,
            base_params: a.base_params,
            params: a.params,
            record: a.record,
        }
    }
}

// `sweep`'s arguments (no doc comment: the variant's is the help text).
#[derive(clap::Args)]
struct SweepCli {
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
    /// Fly run I alone (its draws and seed as in the sweep) and write DIR/run.csv (its row,
    /// the same bytes as in the sweep's runs.csv) and DIR/flight.csv (its flight log).
    #[arg(long, value_name = "I", conflicts_with = "shard")]
    run: Option<u64>,
    /// Output folder (created if missing).
    #[arg(long, default_value = "out/sweep")]
    out: PathBuf,
    /// Extra parameter overlays applied after the scenario's own (repeatable).
    #[arg(long = "params")]
    params: Vec<PathBuf>,
}

impl SweepCli {
    /// The library's arguments, and the output folder.
    fn split(self) -> (SweepArgs, PathBuf) {
        let args = SweepArgs {
            scenario: self.scenario,
            runs: self.runs,
            seed: self.seed,
            vary: self.vary,
            threads: self.threads,
            shard: self.shard,
            run: self.run,
            params: self.params,
        };
        (args, self.out)
    }
}

impl From<RunArgs> for VehicleArgs {
    fn from(a: RunArgs) -> Self {
        VehicleArgs {
            outs: a.outs,
            listens: a.listens,
            speedup: a.speedup,
            home: a.home,
            instance: a.instance,
            base_params: a.base_params,
            params: a.params,
            state_dir: a.state_dir,
            wipe: a.wipe,
            scenario: a.scenario,
            allow_remote: a.allow_remote,
            signing_key: a.signing_key,
            accept_unsigned: a.accept_unsigned,
            insecure: a.insecure,
            record: a.record,
            training: a.training,
            exit_at_end: a.exit_at_end,
            videos: a.videos,
            thermals: a.thermals,
        }
    }
}

fn main() -> ExitCode {
    use std::io::IsTerminal;
    // Logs on stderr, coloured only for a terminal (a file gets plain text).
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .init();
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Scenario { list: true, .. }) => print_text(Ok(builtin::listing())),
        Some(Command::Scenario {
            print: Some(name), ..
        }) => print_text(builtin::printable(&name)),
        Some(Command::Scenario {
            scenario: Some(name),
            out,
            params,
            frames,
            frames_fps,
            ..
        }) => {
            let frames = frames.map(|dir| FramesArgs {
                dir,
                fps: frames_fps,
            });
            scenario(&name, &out, &params, frames.as_ref())
        }
        Some(Command::Scenario { scenario: None, .. }) => {
            Err("scenario: name a scenario, or --list, or --print NAME".into())
        }
        Some(Command::Sweep(cli)) => {
            let (args, out) = cli.split();
            sweep(&args, &out)
        }
        Some(Command::SweepMerge { dirs, out }) => sweep_merge(&dirs, &out),
        Some(Command::CheckParams { base_params, files }) => check_params(&base_params, &files),
        Some(Command::Debrief { dir }) => debrief(&dir),
        Some(Command::Params {
            base_params,
            params,
            markdown,
        }) => startup::params_table(&base_params, &params, markdown)
            .map(|table| {
                print!("{table}");
                ExitCode::SUCCESS
            })
            .map_err(Into::into),
        Some(Command::Physics(args)) => physics(args.into()),
        Some(Command::Run(args)) => run_vehicle(args.into()),
        None => run_vehicle(cli.run.into()),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// A subcommand's outcome: its exit code, or the error to print (exit code 2).
type Outcome = Result<ExitCode, Box<dyn std::error::Error>>;

/// Text for stdout (`scenario --list`, `--print`).
fn print_text(text: Result<String, String>) -> Outcome {
    print!("{}", text?);
    Ok(ExitCode::SUCCESS)
}

fn run_vehicle(args: VehicleArgs) -> Outcome {
    let plan = startup::plan(&args)?;
    let prepared = startup::prepare(plan, &mut |line| eprintln!("{line}"))?;
    let stop = prepared.options.stop.clone();
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    runtime.block_on(async {
        tokio::spawn(stop_on_signals(stop));
        let link = link::start(prepared.vehicle, prepared.options, prepared.recording).await?;
        print_banner(&startup::banner(&prepared.banner, link.report()));
        link.run(&mut |line| say(line)).await
    })?;
    Ok(ExitCode::SUCCESS)
}

/// `physics`: the lockstep loop on a blocking thread, the signals on the runtime; at the end
/// what was served, and how fast.
fn physics(args: PhysicsArgs) -> Outcome {
    let plan = startup::plan_physics(&args)?;
    let prepared = startup::prepare_physics(plan, &mut |line| eprintln!("{line}"))?;
    let stop = std::sync::Arc::new(link::Stop::default());
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    let end = runtime.block_on(async {
        tokio::spawn(stop_on_signals(stop.clone()));
        tokio::task::spawn_blocking(move || {
            link::physics::serve(
                prepared.listen,
                prepared.core,
                prepared.recording,
                Vec::new(),
                stop,
                &mut |line| eprintln!("{line}"),
            )
        })
        .await
    })??;
    for line in end.summary(build_kind()) {
        eprintln!("{line}");
    }
    Ok(ExitCode::SUCCESS)
}

/// The start-up banner on stdout; on a terminal the SIGNING ACTIVE line stands out (anstream
/// drops the styling when stdout is a pipe or a file, or NO_COLOR is set).
fn print_banner(lines: &[String]) {
    let alarm = anstyle::AnsiColor::Red.on_default().bold();
    for line in lines {
        if line.starts_with(startup::banner::SIGNING_ACTIVE) {
            anstream::println!("{alarm}{line}{alarm:#}");
        } else {
            anstream::println!("{line}");
        }
    }
}

/// What the running vehicle tells the console (where a debrief went), on stdout.
fn say(line: &str) {
    anstream::println!("{line}");
}

/// Ctrl-C and SIGTERM end the run cleanly (a recorded session writes its debrief); a second
/// Ctrl-C does not wait for the clean end.
async fn stop_on_signals(stop: std::sync::Arc<link::Stop>) {
    let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).ok();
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
    let _ = tokio::signal::ctrl_c().await;
    eprintln!("interrupted again: exiting now");
    std::process::exit(130);
}

fn debrief(dir: &Path) -> Outcome {
    let d = firedrone_sitl::record::rebuild(dir)?;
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
    Ok(ExitCode::SUCCESS)
}

/// "debug build" or "release build", for the wall times printed.
fn build_kind() -> &'static str {
    if cfg!(debug_assertions) {
        "debug build"
    } else {
        "release build"
    }
}

fn scenario(name: &str, out: &Path, extra: &[PathBuf], frames: Option<&FramesArgs>) -> Outcome {
    let flight = ScenarioFlight::prepare(name, out, extra, frames)?;
    let csv = flight.csv.clone();
    let started = std::time::Instant::now();
    let flown = flight.fly()?;
    let summary = flown.summary;
    let wall = started.elapsed();
    print!("{}", summary.render());
    println!(
        "  wall time               {:.1} ms ({}), log {}",
        wall.as_secs_f64() * 1e3,
        build_kind(),
        csv.display()
    );
    if let (Some(folder), Some(args)) = (flown.frames, frames) {
        println!(
            "  frames                  {} PNG in {}",
            folder.written,
            args.dir.display()
        );
    }
    if let Some(index) = flown.figures.last() {
        println!("  figures                 {}", index.display());
    }
    // A scenario that did not complete is not an error, but not a success either.
    Ok(if summary.completed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// `sweep`: plan (refusing a bad --vary before anything flies), fly on the threads with a
/// progress bar on stderr (hidden when stderr is not a terminal), write the folder.
fn sweep(args: &SweepArgs, out: &Path) -> Outcome {
    use firedrone_sitl::sweep;
    use std::io::IsTerminal;
    let (plan, threads) = startup::plan_sweep(args)?;
    for note in &plan.prepared.notes {
        eprintln!("note: {note}");
    }
    if let Some(&run) = plan.runs.first()
        && args.run.is_some()
    {
        let row = sweep::replay(&plan.prepared, run, out)?;
        println!(
            "sweep {} (seed {}): run {run} of {}, seed {}: {}{}",
            plan.meta.scenario_name,
            plan.meta.seed,
            plan.meta.runs,
            row.seed,
            row.result.word(),
            if row.not_fired_reason.is_empty() {
                String::new()
            } else {
                format!(" ({})", row.not_fired_reason)
            }
        );
        println!("  files in {} (run.csv, flight.csv)", out.display());
        return Ok(ExitCode::SUCCESS);
    }
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(plan.runs.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(indicatif::ProgressStyle::with_template(
        "{bar:40} {pos}/{len} runs  {per_sec}  ETA {eta}  {msg}",
    )?);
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
    warn_identical(&summary);
    print!("{}", sweep::render(&plan.meta, &summary));
    println!(
        "  wall time           {wall:.2} s on {threads} thread{} ({:.1} runs/s, {}), files in {}",
        if threads == 1 { "" } else { "s" },
        rows.len() as f64 / wall.max(1e-9),
        build_kind(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The safety net for a sweep that changed nothing, on stderr as well as in the summary.
fn warn_identical(summary: &firedrone_sitl::sweep::SweepSummary) {
    if let Some(warning) = summary.identical_warning() {
        eprintln!("warning: {warning}");
    }
}

fn sweep_merge(dirs: &[PathBuf], out: &Path) -> Outcome {
    let (meta, _, summary) = firedrone_sitl::sweep::merge(dirs, out)?;
    warn_identical(&summary);
    print!("{}", firedrone_sitl::sweep::render(&meta, &summary));
    println!("  merged {} folders into {}", dirs.len(), out.display());
    Ok(ExitCode::SUCCESS)
}

fn check_params(base: &Path, files: &[PathBuf]) -> Outcome {
    let set = startup::layered_params(base, files)?;
    for (def, value) in set.iter() {
        println!(
            "{:<36} {:>14} {:<8} {}",
            def.key,
            value,
            def.unit,
            set.origin(def.key).display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
