//! Command line: parses arguments and hands over to the library. No logic here.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use firedrone_sitl::params::{ParamSet, VehicleConfig};
use firedrone_sitl::sim::FlightLog;
use firedrone_sitl::sim::scenario::{Scenario, run};

#[derive(Parser)]
#[command(
    name = "firedrone-sitl",
    version,
    about = "Simulated autopilot for the firefighting quadrotor"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Fly a scenario headless, as fast as the machine allows; write DIR/flight.csv.
    Scenario {
        /// Scenario file (TOML), e.g. params/scenarios/paper.toml.
        file: PathBuf,
        /// Output folder (created if missing).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Extra parameter overlays applied after the scenario's own (repeatable).
        #[arg(long = "params")]
        params: Vec<PathBuf>,
    },
    /// Validate parameter files (base first, then overlays) and print the resulting set.
    CheckParams {
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    match Cli::parse().command {
        Command::Scenario { file, out, params } => scenario(&file, &out, &params),
        Command::CheckParams { files } => check_params(&files),
    }
}

fn scenario(file: &Path, out: &Path, extra: &[PathBuf]) -> ExitCode {
    let result = (|| -> Result<bool, Box<dyn std::error::Error>> {
        let scenario = Scenario::load(file)?;
        let config = scenario.vehicle_config(extra)?;
        std::fs::create_dir_all(out)
            .map_err(|e| format!("{}: cannot create: {e}", out.display()))?;
        let csv = out.join("flight.csv");
        let writer = std::io::BufWriter::new(
            std::fs::File::create(&csv)
                .map_err(|e| format!("{}: cannot create: {e}", csv.display()))?,
        );
        let started = std::time::Instant::now();
        let mut log = FlightLog::new(writer)?;
        let summary = run(&scenario, config, Some(&mut log))?;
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
