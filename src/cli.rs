//! The command line: parses, validates, dispatches to [`crate::app`]. No physics and no entity
//! paths here; the exit code comes from [`crate::error::exit_code`].

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::error::InputError;
use crate::model::Model;
use crate::params::Params;
use crate::recording::{self, RecordingKind};
use crate::sweep;

/// Knee flexion after Lee & Guo (J. Biomech. 2010): femoral condyle rolling and sliding, the
/// bio-joint knee vs the pin joint, and the knee loads with and without an exoskeleton,
/// written to Rerun recordings.
#[derive(Debug, Parser)]
#[command(name = "kneesim", version, about, long_about = None, propagate_version = true)]
#[command(
    after_help = "Exit codes: 0 success, 1 failure while running, 2 invalid input, 130 interrupted.\n\
Examples:\n  kneesim record                      write recordings/{contact,flexion,eta_sweep}.rrd\n  \
kneesim summary --eta 1.0           the paper's numbers for η = 1 kg/m\n  \
kneesim params > my.toml            the defaults, every key documented\n  \
kneesim sweep --vary eta=0:2:0.1 --vary dt=0.001,0.0005"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Write the recordings (contact.rrd, flexion.rrd, eta_sweep.rrd).
    Record(RecordArgs),
    /// Print the paper's numbers as computed by this model (a measured motion: its loads).
    Summary(SummaryArgs),
    /// Print the parameters (the defaults, or a file with overrides) as commented TOML.
    Params(ParamArgs),
    /// Print the entity paths, archetypes and units each recording contains.
    Schema(SchemaArgs),
    /// Run a grid over parameters; write a recording of the runs and a CSV of summary loads.
    Sweep(SweepArgs),
    /// Find the exoskeleton geometry (any numeric parameters within bounds) that minimises a
    /// load it adds to a knee; write NAME.toml, NAME.csv and NAME.rrd.
    Optimize(OptimizeArgs),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum KneeArg {
    Bjk,
    Pj,
}

#[derive(Debug, Args)]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// A design variable and its bounds, KEY=LO:HI (e.g. exo.anchor_y_m=-0.08:0.08);
    /// repeatable.
    #[arg(
        long,
        required = true,
        value_name = "KEY=LO:HI",
        allow_hyphen_values = true
    )]
    pub vary: Vec<String>,
    /// What to minimise: a per-run summary quantity (peak_abs_delta_f_r, peak_abs_delta_tau_a,
    /// rms_delta_f, or any column of the sweep CSV).
    #[arg(long, default_value = "peak_abs_delta_f_r", value_name = "NAME")]
    pub objective: String,
    /// The knee model the design is evaluated on.
    #[arg(long, value_enum, default_value = "bjk")]
    pub knee: KneeArg,
    /// The dyad's |bend| must stay at least this everywhere [deg].
    #[arg(long, default_value_t = 5.0, value_name = "DEG")]
    pub min_bend_deg: f64,
    /// Both link lengths L1, L2 at least this [m].
    #[arg(long, default_value_t = 0.05, value_name = "M")]
    pub link_min_m: f64,
    /// Both link lengths L1, L2 at most this [m].
    #[arg(long, default_value_t = 1.0, value_name = "M")]
    pub link_max_m: f64,
    /// Seed of CMA-ES (the result does not depend on the number of threads).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Evaluations in all (over all restarts).
    #[arg(long, default_value_t = 600, value_name = "N")]
    pub evaluations: usize,
    /// Independent CMA-ES runs: the first from the base design, the others from random ones.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub restarts: usize,
    /// Output directory (created if missing).
    #[arg(long, default_value = "recordings", value_name = "DIR")]
    pub out_dir: PathBuf,
    /// Base name of the outputs: NAME.toml, NAME.csv, NAME.rrd.
    #[arg(long, default_value = "optimize")]
    pub name: String,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Where parameters come from: a file, then single overrides.
#[derive(Debug, Args, Clone, Default)]
pub struct ParamArgs {
    /// TOML parameter file (see `kneesim params`); missing keys keep their defaults.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Override one parameter: `section.key=value`, a unique key name or an alias (eta, dt,
    /// theta_align, j_o, r_pj, r_source). Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Exoskeleton mass-to-length ratio η [kg/m] (= --set exo.eta_kg_per_m=...).
    #[arg(long, value_name = "KG_PER_M")]
    pub eta: Option<f64>,
    /// Sample spacing [s] (= --set trajectory.dt_s=...).
    #[arg(long, value_name = "SECONDS")]
    pub dt: Option<f64>,
    /// Source of the BJK's r(θ).
    #[arg(long, value_enum)]
    pub r_source: Option<RSourceArg>,
    #[command(flatten)]
    pub motion: MotionArgs,
}

/// A measured motion instead of the trapezoid (the `[motion]` keys; MOTION.md).
#[derive(Debug, Args, Clone, Default)]
pub struct MotionArgs {
    /// Measured motion: an OpenSim storage file (.mot, .sto) or CSV (= --set motion.file=...).
    #[arg(long, value_name = "FILE", help_heading = "Measured motion")]
    pub motion: Option<PathBuf>,
    /// The knee angle's column (default knee_angle_r).
    #[arg(long, value_name = "NAME", help_heading = "Measured motion")]
    pub knee_column: Option<String>,
    /// Columns summed into the thigh angle, comma-separated ("" for a constant thigh angle;
    /// default hip_flexion_r,pelvis_tilt where the file has both).
    #[arg(long, value_name = "A,B", help_heading = "Measured motion")]
    pub thigh_columns: Option<String>,
    /// Which sign of the knee column is flexion: auto, 1 or -1.
    #[arg(
        long,
        value_name = "SIGN",
        allow_hyphen_values = true,
        help_heading = "Measured motion"
    )]
    pub knee_sign: Option<String>,
    /// Start of the time window [s].
    #[arg(
        long,
        value_name = "S",
        allow_hyphen_values = true,
        help_heading = "Measured motion"
    )]
    pub from: Option<f64>,
    /// End of the time window [s].
    #[arg(
        long,
        value_name = "S",
        allow_hyphen_values = true,
        help_heading = "Measured motion"
    )]
    pub to: Option<f64>,
    /// Order of the zero-lag Butterworth low-pass (default 4).
    #[arg(long, value_name = "N", help_heading = "Measured motion")]
    pub filter_order: Option<i64>,
    /// Cutoff of the low-pass [Hz] (default 6; 0 turns it off).
    #[arg(long, value_name = "HZ", help_heading = "Measured motion")]
    pub cutoff: Option<f64>,
    /// Constant thigh angle from the downward vertical when no thigh column is used [deg].
    #[arg(
        long,
        value_name = "DEG",
        allow_hyphen_values = true,
        help_heading = "Measured motion"
    )]
    pub thigh_angle: Option<f64>,
    /// Ground reaction file (OpenSim .mot): stance where its vertical force exceeds the
    /// threshold.
    #[arg(long, value_name = "FILE", help_heading = "Measured motion")]
    pub grf: Option<PathBuf>,
    /// The vertical force's column (default ground_force_vy).
    #[arg(long, value_name = "NAME", help_heading = "Measured motion")]
    pub grf_column: Option<String>,
    /// Stance threshold [N] (default 20).
    #[arg(long, value_name = "N", help_heading = "Measured motion")]
    pub stance_threshold: Option<f64>,
}

impl MotionArgs {
    /// The flags as (key, literal) pairs for [`Params::set`].
    fn assignments(&self) -> Vec<(&'static str, String)> {
        let path = |p: &PathBuf| p.display().to_string();
        let num = |v: f64| format!("{v:?}");
        [
            ("motion.file", self.motion.as_ref().map(path)),
            ("motion.knee_column", self.knee_column.clone()),
            ("motion.thigh_columns", self.thigh_columns.clone()),
            ("motion.knee_sign", self.knee_sign.clone()),
            ("motion.from_s", self.from.map(num)),
            ("motion.to_s", self.to.map(num)),
            (
                "motion.filter_order",
                self.filter_order.map(|v| v.to_string()),
            ),
            ("motion.cutoff_hz", self.cutoff.map(num)),
            ("motion.thigh_angle_deg", self.thigh_angle.map(num)),
            ("motion.grf_file", self.grf.as_ref().map(path)),
            ("motion.grf_column", self.grf_column.clone()),
            ("motion.stance_threshold_n", self.stance_threshold.map(num)),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.map(|v| (k, v)))
        .collect()
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum RSourceArg {
    Eq8,
    Model3,
}

#[derive(Debug, Args)]
pub struct RecordArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// Output directory (created if missing).
    #[arg(long, default_value = "recordings", value_name = "DIR")]
    pub out_dir: PathBuf,
    /// Write only these recordings (repeatable).
    #[arg(long, value_enum, value_name = "NAME")]
    pub only: Vec<RecordingKind>,
    /// Also write every logged scalar as CSV into DIR (for checks of what the files hold).
    #[arg(long, value_name = "DIR")]
    pub export_csv: Option<PathBuf>,
    /// With --motion: the recording's name, NAME.rrd (default: the motion file's stem).
    #[arg(long, value_name = "NAME")]
    pub name: Option<String>,
}

#[derive(Debug, Args)]
pub struct SummaryArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// The README's table of the paper's statements next to this model's numbers, as Markdown.
    #[arg(long)]
    pub markdown: bool,
}

#[derive(Debug, Args)]
pub struct SchemaArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// Only these recordings (repeatable).
    #[arg(long, value_enum, value_name = "NAME")]
    pub only: Vec<RecordingKind>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Curves {
    /// Keep curves for grids of at most 100 runs.
    Auto,
    Always,
    Never,
}

#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// KEY=START:STOP:STEP (both ends included) or KEY=V1,V2,...; several form a grid.
    #[arg(long, required = true, value_name = "KEY=RANGE")]
    pub vary: Vec<String>,
    /// Run only part I of N (1-based): contiguous, disjoint parts of the grid in order.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Output directory (created if missing).
    #[arg(long, default_value = "recordings", value_name = "DIR")]
    pub out_dir: PathBuf,
    /// Base name of the outputs: NAME.rrd and NAME.csv (NAME.shard-I-of-N.* with --shard).
    #[arg(long, default_value = "sweep")]
    pub name: String,
    /// Log each run's load curves too.
    #[arg(long, value_enum, default_value = "auto")]
    pub curves: Curves,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl ParamArgs {
    /// The parameters: defaults, then the file, then `--set` and the flags, validated.
    pub fn resolve(&self) -> Result<Params, InputError> {
        let mut p = match &self.params {
            Some(path) => Params::from_file(path)?,
            None => Params::default(),
        };
        for kv in &self.set {
            let (k, v) = kv.split_once('=').ok_or_else(|| InputError::BadFlag {
                flag: "set".into(),
                value: kv.clone(),
                reason: "expected KEY=VALUE".into(),
            })?;
            p.set(k.trim(), v.trim())?;
        }
        if let Some(eta) = self.eta {
            p.set("exo.eta_kg_per_m", &format!("{eta:?}"))?;
        }
        if let Some(dt) = self.dt {
            p.set("trajectory.dt_s", &format!("{dt:?}"))?;
        }
        if let Some(r) = self.r_source {
            p.set(
                "knee.r_source",
                match r {
                    RSourceArg::Eq8 => "\"eq8\"",
                    RSourceArg::Model3 => "\"model3\"",
                },
            )?;
        }
        for (k, v) in self.motion.assignments() {
            p.set(k, &v)?;
        }
        Ok(p)
    }

    fn model(&self) -> Result<Model, InputError> {
        Model::new(self.resolve()?)
    }
}

fn kinds(only: &[RecordingKind]) -> Vec<RecordingKind> {
    if only.is_empty() {
        RecordingKind::ALL.to_vec()
    } else {
        RecordingKind::ALL
            .into_iter()
            .filter(|k| only.contains(k))
            .collect()
    }
}

/// Runs a parsed command.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Record(a) => record(&a),
        Command::Summary(a) => {
            let model = a.params.model()?;
            if model.motion.measured().is_some() {
                print_out(&crate::summary::motion::compute(&model)?.to_string())
            } else if a.markdown {
                print_out(&crate::summary::compute(&model)?.markdown())
            } else {
                print_out(&crate::summary::compute(&model)?.to_string())
            }
        }
        Command::Params(a) => {
            let p = a.resolve()?;
            p.validate()?;
            let text = match Model::new(p.clone()) {
                Ok(model) => p.to_commented_toml(&|k| model.resolved(k)),
                Err(e) => {
                    eprintln!(
                        "note: these parameters do not build a model ({e}); absent keys are shown by what they stand for"
                    );
                    p.to_commented_toml(&|_| None)
                }
            };
            print_out(&text)
        }
        Command::Schema(a) => {
            // With --motion: the motion's recording (by the file's stem) and what --only asks for.
            let model = a.params.model()?;
            let (motion_name, kinds) = recording_plan(&model, &a.only, None)?;
            let files = motion_name
                .map(|n| {
                    (
                        format!("{n}.rrd"),
                        recording::flexion::motion_schema(&model),
                    )
                })
                .into_iter()
                .chain(
                    kinds
                        .into_iter()
                        .map(|k| (k.file_name().to_owned(), recording::schema(k, &model))),
                );
            let mut text = String::new();
            for (file, entries) in files {
                text.push_str(&format!("{file}:\n"));
                for e in entries {
                    text.push_str(&format!(
                        "  {:<55} {:<28} {}\n",
                        e.path, e.archetype, e.unit
                    ));
                }
            }
            print_out(&text)
        }
        Command::Sweep(a) => run_sweep(&a),
        Command::Optimize(a) => run_optimize(&a),
    }
}

fn run_optimize(a: &OptimizeArgs) -> anyhow::Result<()> {
    use crate::optimize::{OptimizeRequest, OptimizeSettings};
    let settings = OptimizeSettings {
        objective: a.objective.clone(),
        knee: match a.knee {
            KneeArg::Bjk => crate::KneeCase::Bjk,
            KneeArg::Pj => crate::KneeCase::Pj,
        },
        min_bend_deg: a.min_bend_deg,
        link_min_m: a.link_min_m,
        link_max_m: a.link_max_m,
        seed: a.seed,
        evaluations: a.evaluations,
        restarts: a.restarts,
    };
    let req = OptimizeRequest::new(a.params.resolve()?, &a.vary, &settings)?;
    crate::output::check_dir(&a.out_dir)?;
    crate::interrupt::install();
    let bar = if a.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(a.evaluations as u64).with_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} evaluations, {elapsed} elapsed, {eta} left",
            )
            .expect("valid template"),
        )
    };
    let result = crate::optimize::optimize(&req, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let paths = crate::app::write_optimisation(&req, &result, &a.out_dir, &a.name)?;
    let fmt = |v: Option<f64>| v.map_or("infeasible".to_owned(), |x| format!("{x}"));
    let mut text = format!(
        "{} on the {} knee: initial {} -> best {} after {} evaluations ({} feasible)\nbest design:\n",
        req.objective.name,
        req.knee.label(),
        fmt(result.initial.objective),
        fmt(result.best.objective),
        result.evaluations.len(),
        result.evaluations.iter().filter(|e| e.feasible()).count(),
    );
    for (v, x) in req.variables.iter().zip(&result.best.values) {
        text.push_str(&format!(
            "  {} = {x}  (bounds {} to {})\n",
            v.key, v.lo, v.hi
        ));
    }
    print_out(&text)?;
    for p in paths {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

/// Writes to stdout; a closed pipe (`kneesim params | head`) ends the output quietly.
fn print_out(text: &str) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}

/// What `record` writes: a measured motion's recording (its name: `--name`, else the file's
/// stem), plus the recordings `--only` asks for (all three without a motion).
fn recording_plan(
    model: &Model,
    only: &[RecordingKind],
    name: Option<&str>,
) -> Result<(Option<String>, Vec<RecordingKind>), InputError> {
    let motion_name = model.motion.measured().map(|m| {
        name.map(str::to_owned).unwrap_or_else(|| {
            m.file()
                .file_stem()
                .map_or("motion".into(), |s| s.to_string_lossy().into_owned())
        })
    });
    let kinds = match motion_name {
        // flexion.rrd is the trapezoid's.
        Some(_) if only.contains(&RecordingKind::Flexion) => {
            return Err(InputError::BadFlag {
                flag: "only".into(),
                value: "flexion".into(),
                reason: "flexion.rrd is the trapezoid's recording; with --motion the motion's \
                         recording is written instead (name it with --name)"
                    .into(),
            });
        }
        Some(_) => only.to_vec(),
        None => kinds(only),
    };
    Ok((motion_name, kinds))
}

fn record(a: &RecordArgs) -> anyhow::Result<()> {
    let model = a.params.model()?;
    let (motion_name, kinds) = recording_plan(&model, &a.only, a.name.as_deref())?;
    recording::check_size(&model, &kinds)?;
    if motion_name.is_some() {
        recording::check_size(&model, &[RecordingKind::Flexion])?;
    }
    crate::output::check_dir(&a.out_dir)?;
    if let Some(dir) = &a.export_csv {
        crate::output::check_dir(dir)?;
    }
    crate::interrupt::install();
    let capture = a.export_csv.is_some();
    let mut written = Vec::new();
    if let Some(name) = &motion_name {
        written.push(crate::app::write_motion_recording(
            &model, &a.out_dir, name, capture,
        )?);
    }
    written.extend(crate::app::write_recordings(
        &model, &a.out_dir, &kinds, capture,
    )?);
    for (path, captured) in written {
        eprintln!("wrote {}", path.display());
        if let Some(dir) = &a.export_csv {
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let csv = crate::output::write_file(
                dir,
                &format!("{name}.csv"),
                recording::captured_csv(&captured).as_bytes(),
            )?;
            eprintln!("wrote {}", csv.display());
        }
    }
    Ok(())
}

fn run_sweep(a: &SweepArgs) -> anyhow::Result<()> {
    let base = a.params.resolve()?;
    let base_model = Model::new(base.clone())?;
    let axes = a
        .vary
        .iter()
        .map(|v| sweep::parse_vary(v))
        .collect::<Result<Vec<_>, _>>()?;
    let shard = match &a.shard {
        Some(s) => sweep::parse_shard(s)?,
        None => (1, 1),
    };
    let bar = if a.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(0).with_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs, {elapsed} elapsed, {eta} left",
            )
            .expect("valid template"),
        )
    };
    let on_done = {
        let bar = bar.clone();
        Box::new(move || bar.inc(1))
    };
    let mut req = crate::app::SweepRequest {
        base,
        axes,
        vary: a.vary.clone(),
        shard,
        out_dir: a.out_dir.clone(),
        name: a.name.clone(),
        keep_curves: false,
        on_done,
    };
    let points = sweep::grid(&req.axes)?;
    let total = points.len();
    req.keep_curves = match a.curves {
        Curves::Always => true,
        Curves::Never => false,
        Curves::Auto => total <= 100,
    };
    let points = sweep::shard(&points, shard.0, shard.1).to_vec();
    recording::check_sweep_size(&base_model, points.len(), req.keep_curves)?;
    let models = sweep::models(&req.base, &points)?;
    crate::output::check_dir(&a.out_dir)?;
    crate::interrupt::install();
    bar.set_length(points.len() as u64);
    let paths = crate::app::run_sweep(&req, &points, &models, total)?;
    bar.finish_and_clear();
    for p in paths {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}
