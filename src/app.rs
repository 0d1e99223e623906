//! What each command does, from a validated model to files: runs the physics through the run
//! driver and hands the results to the writers. The CLI parses and calls these; library users
//! can call them too.

use std::path::{Path, PathBuf};

use crate::csv::SweepCsv;
use crate::error::{InputError, RunError};
use crate::model::Model;
use crate::params::Params;
use crate::recording::contact;
use crate::recording::eta_sweep::EtaSweepWriter;
use crate::recording::flexion::FlexionWriter;
use crate::recording::sweep::SweepWriter;
use crate::recording::{self, CapturedRow, Out, RecordingKind};
use crate::run::{FlexionRun, drive};
use crate::sweep::{self, SweepAxis, SweepPoint};

/// Writes the chosen recordings into `dir` (which must exist); returns the files written and,
/// with `capture`, every scalar each file received.
pub fn write_recordings(
    model: &Model,
    dir: &Path,
    kinds: &[RecordingKind],
    capture: bool,
) -> Result<Vec<(PathBuf, Vec<CapturedRow>)>, RunError> {
    let mut files = Vec::new();
    for &kind in kinds {
        let out = Out::create(
            dir,
            kind.file_name(),
            recording::recording_id(model, kind.file_name()),
            capture,
        )?;
        match kind {
            RecordingKind::Contact => {
                let results = model.contact.results()?;
                contact::write(&out, model, &results).map_err(|e| out.error(format!("{e:#}")))?;
            }
            RecordingKind::Flexion => write_flexion(&out, model)?,
            RecordingKind::EtaSweep => {
                let points = sweep::grid(&[SweepAxis {
                    key: "exo.eta_kg_per_m",
                    values: model.eta_sweep.clone(),
                }])?;
                let models = sweep::models(model.params(), &points)?;
                let mut w =
                    EtaSweepWriter::new(&out, model).map_err(|e| out.error(format!("{e:#}")))?;
                drive(FlexionRun::new(model, false)?, &mut [&mut w])?;
                sweep::run_points(&models, &points, true, &|| {}, &mut w)?;
            }
        }
        files.push(out.finish()?);
    }
    Ok(files)
}

/// Writes a measured motion's recording `dir/NAME.rrd` (laid out like `flexion.rrd`, the leg in
/// the world frame); returns the file and, with `capture`, every scalar it received.
pub fn write_motion_recording(
    model: &Model,
    dir: &Path,
    name: &str,
    capture: bool,
) -> Result<(PathBuf, Vec<CapturedRow>), RunError> {
    let file = format!("{name}.rrd");
    let out = Out::create(dir, &file, recording::recording_id(model, &file), capture)?;
    write_flexion(&out, model)?;
    out.finish()
}

/// flexion.rrd's layout in `out` (the trapezoid's or a measured motion's): the writer, then
/// the run it asks for.
fn write_flexion(out: &Out, model: &Model) -> Result<(), RunError> {
    let snapshots = flexion_snapshots(model)?;
    let mut w =
        FlexionWriter::new(out, model, &snapshots).map_err(|e| out.error(format!("{e:#}")))?;
    drive_writer(model, &mut w)
}

/// Runs `model` as `w` asks for ([`FlexionWriter::run_options`]), feeding `w`.
fn drive_writer(model: &Model, w: &mut FlexionWriter) -> Result<(), RunError> {
    drive(FlexionRun::with_options(model, w.run_options())?, &mut [w]).map(drop)
}

/// Model 3's outline snapshots within the trajectory's range (for the condyle scene).
fn flexion_snapshots(model: &Model) -> Result<Vec<crate::contact::Snapshot>, InputError> {
    let (lo, hi) = model.theta_range;
    let angles: Vec<f64> = model
        .contact
        .snapshots
        .iter()
        .copied()
        .filter(|t| *t >= lo - 1e-12 && *t <= hi + 1e-12)
        .collect();
    model
        .condyle
        .snapshots(&angles)
        .map_err(|e| crate::model::contact_input_error(2, e))
}

/// A sweep as the command line asks for it.
pub struct SweepRequest {
    pub base: Params,
    pub axes: Vec<SweepAxis>,
    /// The `--vary` specs as typed (they go into the recording's description and id).
    pub vary: Vec<String>,
    /// (i, n): the i-th of n shards (1-based).
    pub shard: (usize, usize),
    pub out_dir: PathBuf,
    pub name: String,
    pub keep_curves: bool,
    /// Called after each point (a progress bar).
    pub on_done: Box<dyn Fn() + Sync>,
}

/// Runs a sweep (or one shard) and writes `NAME.rrd` and `NAME.csv`
/// (`NAME.shard-I-of-N.*` for a shard); returns the two paths.
pub fn run_sweep(
    req: &SweepRequest,
    points: &[SweepPoint],
    models: &[Model],
    total: usize,
) -> Result<[PathBuf; 2], RunError> {
    let (i, n) = req.shard;
    let suffix = if n > 1 {
        format!(".shard-{i}-of-{n}")
    } else {
        String::new()
    };
    let keys: Vec<&'static str> = req.axes.iter().map(|x| x.key).collect();
    let header = format!(
        // The same in every shard, so that merged shards equal the unsharded recording.
        "# kneesim {} sweep over {} ({total} runs in all)\n{}",
        recording::VERSION,
        req.vary.join(" "),
        req.base.to_toml_string()
    );
    let out = Out::create(
        &req.out_dir,
        &format!("{}{suffix}.rrd", req.name),
        recording::sweep_recording_id(&req.base, &req.vary),
        false,
    )?;
    let mut rrd =
        SweepWriter::new(&out, &keys, &header, i == 1).map_err(|e| out.error(format!("{e:#}")))?;
    let mut csv = SweepCsv::new(&keys, i == 1);
    let mut both = crate::run::Tee(&mut rrd, &mut csv);
    sweep::run_points(models, points, req.keep_curves, &*req.on_done, &mut both)?;
    let (rrd_path, _) = out.finish()?;
    let csv_path = crate::output::write_file(
        &req.out_dir,
        &format!("{}{suffix}.csv", req.name),
        csv.text.as_bytes(),
    )?;
    Ok([rrd_path, csv_path])
}

/// What `kneesim optimize` writes: `NAME.toml` (the best design, a complete parameter file),
/// `NAME.csv` (every evaluation) and `NAME.rrd`; returns the three paths.
pub fn write_optimisation(
    req: &crate::optimize::OptimizeRequest,
    result: &crate::optimize::OptimizeResult,
    dir: &Path,
    name: &str,
) -> Result<[PathBuf; 3], RunError> {
    let keys: Vec<&str> = req.variables.iter().map(|v| v.key).collect();
    let describe = format!(
        "kneesim {} optimize: {} on the {} knee over {}\n\
         constraints: reachable at every sample, |bend| >= {}°, link lengths {} to {} m; seed {}, \
         {} evaluations, {} restart(s)\n\
         initial design: {} = {}\nbest design: {} = {}",
        recording::VERSION,
        req.objective.name,
        req.knee.label(),
        req.variables
            .iter()
            .map(|v| format!("{} in [{}, {}]", v.key, v.lo, v.hi))
            .collect::<Vec<_>>()
            .join(", "),
        req.constraints.min_bend.to_degrees(),
        req.constraints.link_min,
        req.constraints.link_max,
        req.seed,
        result.evaluations.len(),
        req.restarts,
        req.objective.name,
        result
            .initial
            .objective
            .map_or("infeasible".into(), |v| format!("{v}")),
        req.objective.name,
        result
            .best
            .objective
            .map_or("infeasible".into(), |v| format!("{v}")),
    );
    let commented: String = describe.lines().map(|l| format!("# {l}\n")).collect();
    let toml = format!(
        "{commented}# Load with `kneesim summary --params {name}.toml` (or record, sweep, optimize).\n{}",
        result.best_params.to_toml_string()
    );
    let toml_path = crate::output::write_file(dir, &format!("{name}.toml"), toml.as_bytes())?;
    let csv = crate::csv::evaluations_csv(&keys, &result.evaluations);
    let csv_path = crate::output::write_file(dir, &format!("{name}.csv"), csv.as_bytes())?;
    let initial = Model::new(crate::optimize::design_params(
        &req.base,
        &req.variables,
        &result.initial.values,
    ))
    .ok();
    let best = Model::new(result.best_params.clone())?;
    let file = format!("{name}.rrd");
    let out = Out::create(dir, &file, recording::recording_id(&best, &file), false)?;
    // An infeasible initial design (no start found there) is shown as the best one's.
    let initial = initial.unwrap_or_else(|| best.clone());
    recording::optimize::write(
        &out,
        req,
        result,
        [&initial, &best],
        &format!("{commented}{}", result.best_params.to_toml_string()),
        drive_writer,
    )?;
    let (rrd_path, _) = out.finish()?;
    Ok([toml_path, csv_path, rrd_path])
}
