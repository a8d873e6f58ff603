//! The other subcommands' work, apart from what they print: a scenario flown into a folder, a
//! sweep planned, a parameter set checked or tabulated.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::frames::FrameFolder;
use crate::builtin::Shipped;
use crate::params::{ParamError, ParamSet, VehicleConfig};
use crate::sim::FlightLog;
use crate::sim::scenario::{Filming, Scenario, Summary, run_filmed};
use crate::sweep;

/// A scenario flown: its summary, the frames' folder (with `--frames`) and the figures' files
/// (index.html last).
pub struct Flown {
    pub summary: Summary,
    pub frames: Option<FrameFolder>,
    pub figures: Vec<PathBuf>,
}

/// `scenario NAME --out DIR [--frames DIR]`: ready to fly, DIR/flight.csv open with its header
/// written, the frames' folder made; the figures and index.html follow it into DIR.
pub struct ScenarioFlight {
    scenario: Scenario,
    params: ParamSet,
    log: FlightLog<BufWriter<File>>,
    /// The log's path.
    pub csv: PathBuf,
    /// Where the camera's frames go, if asked.
    pub frames: Option<FrameFolder>,
}

/// `--frames DIR [--frames-fps F]`.
#[derive(Clone, Debug, PartialEq)]
pub struct FramesArgs {
    pub dir: PathBuf,
    pub fps: f64,
}

impl ScenarioFlight {
    /// `extra`: overlays after the scenario's own parameter files.
    pub fn prepare(
        name: &str,
        out: &Path,
        extra: &[PathBuf],
        frames: Option<&FramesArgs>,
    ) -> Result<Self, Box<dyn std::error::Error>> {
        let file = Shipped::Scenario.find(name)?;
        let scenario = Scenario::load(&file)?;
        let params = scenario.param_set(extra)?;
        let frames = match frames {
            Some(f) => {
                let site = scenario.site().ok_or_else(|| {
                    format!(
                        "{}: --frames needs a building to film (target, launch_point and window)",
                        file.display()
                    )
                })?;
                let config = VehicleConfig::from_params(&params)?;
                Some(FrameFolder::create(&f.dir, f.fps, &site, &config)?)
            }
            None => None,
        };
        std::fs::create_dir_all(out)
            .map_err(|e| format!("{}: cannot create: {e}", out.display()))?;
        let csv = out.join(crate::figures::CSV);
        let writer = BufWriter::new(
            File::create(&csv).map_err(|e| format!("{}: cannot create: {e}", csv.display()))?,
        );
        Ok(ScenarioFlight {
            scenario,
            params,
            log: FlightLog::new(writer)?,
            csv,
            frames,
        })
    }

    /// Flies it headless (filming it if asked), closes the log and draws its figures beside it.
    pub fn fly(mut self) -> Result<Flown, Box<dyn std::error::Error>> {
        let camera = self.frames.as_mut().map(|f| f as &mut dyn Filming);
        let summary = run_filmed(&self.scenario, &self.params, Some(&mut self.log), camera)?;
        self.log.finish()?;
        let page = crate::figures::Page {
            title: format!("Scenario {}", self.scenario.name),
            description: self.scenario.description.clone(),
            summary: summary.render(),
        };
        let dir = self.csv.parent().unwrap_or(Path::new("."));
        let figures = crate::figures::write_dir(dir, &page)?;
        Ok(Flown {
            summary,
            frames: self.frames,
            figures,
        })
    }
}

/// `sweep`'s options as given.
#[derive(Clone, Debug, Default)]
pub struct SweepArgs {
    /// A shipped scenario's name or a file.
    pub scenario: String,
    pub runs: Option<u64>,
    pub seed: Option<u64>,
    pub vary: Vec<String>,
    pub threads: Option<usize>,
    pub shard: Option<sweep::Shard>,
    /// `--run I`: fly run I alone, with its flight log.
    pub run: Option<u64>,
    /// `--params` overlays.
    pub params: Vec<PathBuf>,
}

/// The sweep to fly and on how many threads (default: every core), refused before anything
/// flies. With `--run I` the plan's runs are just I.
pub fn plan_sweep(args: &SweepArgs) -> Result<(sweep::Plan, usize), String> {
    let file = Shipped::Scenario.find(&args.scenario)?;
    if let (Some(run), Some(shard)) = (args.run, args.shard) {
        return Err(format!(
            "--run {run} with --shard {shard}: --run flies one run of the whole sweep alone"
        ));
    }
    let mut plan = sweep::Plan::new(
        &args.scenario,
        &file,
        &args.params,
        args.runs,
        args.seed,
        &args.vary,
        args.shard,
    )?;
    if let Some(run) = args.run {
        let runs = plan.prepared.spec().runs;
        if run >= runs {
            return Err(format!(
                "--run {run}: the sweep has runs 0 to {} (--runs {runs})",
                runs - 1
            ));
        }
        plan.runs = vec![run];
    }
    let threads = match args.threads {
        Some(0) => return Err("--threads 0: needs at least one thread".into()),
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    Ok((plan, threads))
}

/// Parameter files (base first) read and checked as a vehicle would be.
pub fn checked_params<P: AsRef<Path>>(files: &[P]) -> Result<ParamSet, ParamError> {
    let set = ParamSet::load(files)?;
    VehicleConfig::from_params(&set)?;
    Ok(set)
}

/// `check-params FILE…`: `files` laid over `base` (the built-in set unless `--base-params`),
/// as `run` lays its `--params`, so a partial overlay checks alone; checked as a vehicle.
pub fn layered_params(base: &Path, files: &[PathBuf]) -> Result<ParamSet, ParamError> {
    let mut all = vec![base.to_path_buf()];
    all.extend(files.iter().cloned());
    checked_params(&all)
}

/// `params`: the table of the set that `base` and `overlays` make; as Markdown, in the base
/// file's sections with its comments.
pub fn params_table(
    base: &Path,
    overlays: &[PathBuf],
    markdown: bool,
) -> Result<String, ParamError> {
    let set = layered_params(base, overlays)?;
    Ok(if markdown {
        let text = crate::builtin::read(base).unwrap_or_default();
        crate::params::markdown_table(&set, &text)
    } else {
        set.render_table()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sweep_is_refused_before_it_flies() {
        let args = SweepArgs {
            scenario: "no-such".into(),
            ..Default::default()
        };
        assert!(plan_sweep(&args).unwrap_err().contains("shipped scenario"));
        let zero = SweepArgs {
            scenario: "paper-wind".into(),
            runs: Some(3),
            threads: Some(0),
            ..Default::default()
        };
        assert_eq!(
            plan_sweep(&zero).unwrap_err(),
            "--threads 0: needs at least one thread"
        );
        let two = SweepArgs {
            threads: Some(2),
            ..zero
        };
        let (plan, threads) = plan_sweep(&two).unwrap();
        assert_eq!((plan.runs, threads), (vec![0, 1, 2], 2));
        let one = SweepArgs {
            run: Some(2),
            ..two.clone()
        };
        assert_eq!(plan_sweep(&one).unwrap().0.runs, vec![2]);
        let past = SweepArgs {
            run: Some(3),
            ..two.clone()
        };
        assert_eq!(
            plan_sweep(&past).unwrap_err(),
            "--run 3: the sweep has runs 0 to 2 (--runs 3)"
        );
        let sharded = SweepArgs {
            shard: Some("0/2".parse().unwrap()),
            ..one
        };
        assert!(
            plan_sweep(&sharded)
                .unwrap_err()
                .contains("--run 2 with --shard 0/2"),
            "{:?}",
            plan_sweep(&sharded).err()
        );
    }

    #[test]
    fn a_parameter_set_is_checked_as_a_vehicle() {
        let dir = tempfile::tempdir().unwrap();
        // In range, so the file reads; but a system id is a whole number, as the vehicle checks.
        let overlay = dir.path().join("half.toml");
        std::fs::write(&overlay, "[vehicle]\nsysid = 1.5\n").unwrap();
        let base = PathBuf::from(crate::builtin::DEFAULT_PARAMS);
        let both = [base.clone(), overlay.clone()];
        assert!(ParamSet::load(&both).is_ok());
        let bad = checked_params(&both).unwrap_err().to_string();
        assert!(
            bad.contains("vehicle.sysid") && bad.contains("must be a whole number"),
            "{bad}"
        );
        assert_eq!(
            params_table(&base, &[overlay], false)
                .unwrap_err()
                .to_string(),
            bad
        );
        // A partial overlay checks alone, over the built-in base: its value from it, the rest
        // from the base.
        let wind = dir.path().join("wind.toml");
        std::fs::write(&wind, "[wind]\nspeed_mps = 3.5\n").unwrap();
        assert!(ParamSet::load(std::slice::from_ref(&wind)).is_err());
        let set = layered_params(&base, std::slice::from_ref(&wind)).unwrap();
        assert_eq!(set.get(crate::params::Key::WIND_SPEED_MPS), 3.5);
        assert_eq!(set.origin(crate::params::Key::WIND_SPEED_MPS), wind);
        assert_eq!(set.origin(crate::params::Key::AIRFRAME_MASS_KG), base);
        let text = params_table(&base, &[], false).unwrap();
        assert!(
            text.starts_with("NAME") && text.contains("SIM_SPEEDUP"),
            "{text}"
        );
        let markdown = params_table(&base, &[], true).unwrap();
        assert!(
            markdown.contains("| `sim.speedup` | `SIM_SPEEDUP` | 1 |"),
            "{markdown}"
        );
    }
}
