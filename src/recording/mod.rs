//! Maps results to Rerun entities and writes the `.rrd` files. This module owns every entity
//! path (see [`schema`]); the physics modules know nothing of Rerun.
//!
//! Files are written to a hidden temporary file beside the target and renamed when complete, so
//! an error, Ctrl-C or a kill never leaves a truncated recording under its final name.

pub mod blueprint;
mod chart;
mod contact;
mod eta_sweep;
mod flexion;
pub mod style;
pub mod sweep;

use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use rerun::{RecordingStream, RecordingStreamBuilder, TimeColumn};

use crate::error::InputError;
use crate::model::Model;
use crate::sweep::eta_values;

/// The program version embedded in every recording.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Rerun application id of all recordings.
pub const APP_ID: &str = "kneesim";

/// The recordings `kneesim record` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RecordingKind {
    Contact,
    Flexion,
    EtaSweep,
}

impl RecordingKind {
    pub const ALL: [RecordingKind; 3] = [Self::Contact, Self::Flexion, Self::EtaSweep];

    /// File name inside the output directory.
    pub fn file_name(self) -> &'static str {
        match self {
            Self::Contact => "contact.rrd",
            Self::Flexion => "flexion.rrd",
            Self::EtaSweep => "eta_sweep.rrd",
        }
    }
}

/// The timelines on every sample: `time` [s] and `theta_mdeg` (θ in millidegrees, rounded).
#[derive(Debug, Clone, Default)]
pub struct Timelines {
    pub time: Vec<f64>,
    pub theta_mdeg: Vec<i64>,
    /// Both time columns over all rows, built once and shared (arrow buffers are reference
    /// counted) by every series without missing values.
    full: std::cell::OnceCell<[TimeColumn; 2]>,
}

impl Timelines {
    /// Timelines from time [s] and θ [rad] pairs.
    pub fn from_samples(samples: impl Iterator<Item = (f64, f64)>) -> Self {
        let mut tl = Self::default();
        for (t, theta) in samples {
            tl.time.push(t);
            tl.theta_mdeg.push(theta_mdeg(theta));
        }
        tl
    }

    /// The time columns for the rows kept by `keep`.
    fn columns(&self, keep: &[bool]) -> [TimeColumn; 2] {
        let build = |idx: &[usize]| {
            [
                TimeColumn::new_duration_secs("time", idx.iter().map(|&i| self.time[i])),
                TimeColumn::new_sequence("theta_mdeg", idx.iter().map(|&i| self.theta_mdeg[i])),
            ]
        };
        if keep.iter().all(|k| *k) {
            return self
                .full
                .get_or_init(|| build(&(0..self.time.len()).collect::<Vec<_>>()))
                .clone();
        }
        build(
            &(0..self.time.len())
                .filter(|i| keep[*i])
                .collect::<Vec<_>>(),
        )
    }
}

/// θ [rad] as the `theta_mdeg` sequence value.
pub fn theta_mdeg(theta: f64) -> i64 {
    (theta.to_degrees() * 1000.0).round() as i64
}

/// One logged scalar, as captured for `kneesim record --export-csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct CapturedRow {
    pub entity: String,
    pub time: Option<f64>,
    pub theta_mdeg: Option<i64>,
    pub eta_g_per_m: Option<i64>,
    pub value: f64,
}

/// Where a writer logs: the recording stream, and optionally a capture of every scalar sent.
pub struct Out<'a> {
    pub rec: &'a RecordingStream,
    capture: Option<RefCell<Vec<CapturedRow>>>,
}

impl<'a> Out<'a> {
    pub fn new(rec: &'a RecordingStream, capture: bool) -> Self {
        Self {
            rec,
            capture: capture.then(|| RefCell::new(Vec::new())),
        }
    }

    /// The captured scalars (empty without capture).
    pub fn into_captured(self) -> Vec<CapturedRow> {
        self.capture.map(RefCell::into_inner).unwrap_or_default()
    }

    fn capture(&self, row: impl FnOnce() -> CapturedRow) {
        if let Some(c) = &self.capture {
            c.borrow_mut().push(row());
        }
    }

    /// Sends one scalar series column-wise on `time` and `theta_mdeg`; missing (None) and
    /// non-finite values are left out. Returns the number of rows left out.
    pub fn series(
        &self,
        path: &str,
        tl: &Timelines,
        values: &[Option<f64>],
    ) -> anyhow::Result<usize> {
        let keep: Vec<bool> = values
            .iter()
            .map(|v| v.is_some_and(f64::is_finite))
            .collect();
        let kept: Vec<f64> = values
            .iter()
            .flatten()
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        for (i, v) in values.iter().enumerate() {
            if keep[i] {
                self.capture(|| CapturedRow {
                    entity: path.to_owned(),
                    time: Some(tl.time[i]),
                    theta_mdeg: Some(tl.theta_mdeg[i]),
                    eta_g_per_m: None,
                    value: v.unwrap_or_default(),
                });
            }
        }
        if kept.is_empty() {
            return Ok(values.len());
        }
        self.rec.send_columns(
            path,
            tl.columns(&keep),
            rerun::Scalars::new(kept.iter().copied()).columns_of_unit_batches()?,
        )?;
        Ok(values.len() - kept.len())
    }

    /// Sends a scalar series on one sequence timeline only (e.g. `eta_g_per_m`, `run`), one
    /// row per index value; missing and non-finite values are left out.
    pub fn series_on(
        &self,
        path: &str,
        timeline: &str,
        index: &[i64],
        values: &[Option<f64>],
    ) -> anyhow::Result<()> {
        let idx: Vec<usize> = (0..values.len())
            .filter(|i| values[*i].is_some_and(f64::is_finite))
            .collect();
        if idx.is_empty() {
            return Ok(());
        }
        for &i in &idx {
            self.capture(|| CapturedRow {
                entity: path.to_owned(),
                time: None,
                theta_mdeg: None,
                eta_g_per_m: (timeline == "eta_g_per_m").then_some(index[i]),
                value: values[i].unwrap_or_default(),
            });
        }
        self.rec.send_columns(
            path,
            [TimeColumn::new_sequence(
                rerun::TimelineName::try_new(timeline)
                    .map_err(|e| anyhow::anyhow!("timeline {timeline}: {e}"))?,
                idx.iter().map(|&i| index[i]),
            )],
            rerun::Scalars::new(idx.iter().map(|&i| values[i].unwrap_or_default()))
                .columns_of_unit_batches()?,
        )?;
        Ok(())
    }

    /// The per-run summaries of [`eta_sweep::SUMMARY`] for both knees under `root`, one row per
    /// run on `timeline`; `style` also logs each series' name and colour.
    pub fn summaries(
        &self,
        root: &str,
        timeline: &str,
        index: &[i64],
        runs: &[crate::sweep::RunResult],
        style: bool,
    ) -> anyhow::Result<()> {
        for c in crate::KneeCase::ALL {
            for (name, _, get) in eta_sweep::SUMMARY {
                let path = format!("{root}/{}/{name}", c.key());
                if style {
                    style_series(
                        self.rec,
                        &path,
                        &format!("{} {name}", c.label()),
                        style::case_colour(c, true),
                        2.0,
                    )?;
                }
                let values: Vec<Option<f64>> = runs
                    .iter()
                    .map(|r| get(&r.summary.cases[c as usize]))
                    .collect();
                self.series_on(&path, timeline, index, &values)?;
            }
        }
        Ok(())
    }
}

/// Writes captured scalars as CSV: entity, time_s, theta_mdeg, eta_g_per_m, value (values in
/// shortest round-trip form, so a reader gets the exact f64 back).
pub fn captured_csv(rows: &[CapturedRow]) -> String {
    let mut s = String::from("entity,time_s,theta_mdeg,eta_g_per_m,value\n");
    for r in rows {
        let o = |v: Option<String>| v.unwrap_or_default();
        s.push_str(&format!(
            "{},{},{},{},{:?}\n",
            r.entity,
            o(r.time.map(|t| format!("{t:?}"))),
            o(r.theta_mdeg.map(|t| t.to_string())),
            o(r.eta_g_per_m.map(|t| t.to_string())),
            r.value
        ));
    }
    s
}

/// Sends a per-sample archetype column-wise (one row per sample of `tl`).
pub fn send_rows<I>(
    rec: &RecordingStream,
    path: &str,
    tl: &Timelines,
    columns: I,
) -> anyhow::Result<()>
where
    I: IntoIterator<Item = rerun::SerializedComponentColumn>,
{
    let keep = vec![true; tl.time.len()];
    rec.send_columns(path, tl.columns(&keep), columns)?;
    Ok(())
}

/// The series' static styling: name, colour, width.
pub fn style_series(
    rec: &RecordingStream,
    path: &str,
    name: &str,
    colour: style::Rgb,
    width: f32,
) -> anyhow::Result<()> {
    rec.log_static(
        path,
        &rerun::SeriesLines::new()
            .with_names([name])
            .with_colors([rerun::Color::from_rgb(colour[0], colour[1], colour[2])])
            .with_widths([width]),
    )?;
    Ok(())
}

/// Embeds the parameters (as TOML) and the program version.
fn log_parameters(rec: &RecordingStream, model: &Model, what: &str) -> anyhow::Result<()> {
    let text = format!(
        "# kneesim {VERSION}: {what}\n# Reproduce with `kneesim record --params FILE` after saving this text as FILE.\n{}",
        toml::to_string(&model.params)?
    );
    rec.log_static("parameters", &rerun::TextDocument::new(text))?;
    Ok(())
}

/// FNV-1a, for stable recording ids derived from the parameters.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Recording id of a sweep: the same for every shard, so merged shards form one recording.
pub fn sweep_recording_id(base: &crate::Params, vary: &[String]) -> anyhow::Result<u64> {
    Ok(fnv1a(toml::to_string(base)?.as_bytes()) ^ fnv1a(vary.join(" ").as_bytes()))
}

/// Temporary files being written, removed if the process is interrupted.
static PARTIAL: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Installs a Ctrl-C / SIGTERM handler that removes partial files before exiting with 130.
pub fn install_interrupt_cleanup() {
    let _ = ctrlc::set_handler(|| {
        if let Ok(files) = PARTIAL.lock() {
            for f in files.iter() {
                let _ = std::fs::remove_file(f);
            }
        }
        std::process::exit(130);
    });
}

/// Checks that `dir` exists or can be created and that files can be created in it.
pub fn check_output_dir(dir: &Path) -> Result<(), InputError> {
    let err = |e: std::io::Error| InputError::OutputDir {
        path: dir.display().to_string(),
        reason: e.to_string(),
    };
    std::fs::create_dir_all(dir).map_err(err)?;
    tempfile::Builder::new()
        .prefix(".kneesim-write-test")
        .tempfile_in(dir)
        .map_err(err)?;
    Ok(())
}

/// Opens a recording on a temporary file in `dir`, lets `write` fill it, then renames it to
/// `dir/name`. On error the temporary file is removed and nothing is left under `name`.
pub fn write_atomically<T>(
    dir: &Path,
    name: &str,
    recording_id: u64,
    write: impl FnOnce(&RecordingStream) -> anyhow::Result<T>,
) -> anyhow::Result<(PathBuf, T)> {
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".partial")
        .tempfile_in(dir)?
        .into_temp_path();
    PARTIAL.lock().expect("lock").push(tmp.to_path_buf());
    let result = (|| {
        let rec = RecordingStreamBuilder::new(APP_ID)
            .recording_id(format!("kneesim-{recording_id:016x}"))
            .save(tmp.to_path_buf())?;
        let out = write(&rec)?;
        rec.flush_blocking()?;
        drop(rec);
        Ok::<T, anyhow::Error>(out)
    })();
    PARTIAL
        .lock()
        .expect("lock")
        .retain(|p| p.as_path() != AsRef::<Path>::as_ref(&tmp));
    let out = result?;
    let target = dir.join(name);
    set_shareable(&tmp)?;
    tmp.persist(&target)?;
    Ok((target, out))
}

/// Temporary files are private (0600); finished recordings are for sharing (0644).
pub fn set_shareable(path: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o644))?;
    }
    #[cfg(not(unix))]
    let _ = path;
    Ok(())
}

/// Bytes per logged scalar assumed by the size estimate (Rerun 0.36 writes about 20–24 for a
/// scalar series with two timelines).
const BYTES_PER_SCALAR: f64 = 24.0;

/// The size estimate of the chosen recordings as (fixed bytes, bytes per trajectory sample).
fn size_model(p: &crate::Params, kinds: &[RecordingKind]) -> (f64, f64) {
    let mut fixed = 0.0;
    let mut per = 0.0;
    for k in kinds {
        match k {
            // About 6 kB per angle of the contact grid (30 series and the three scenes).
            RecordingKind::Contact => {
                fixed += 6.0e3 * crate::contact::theta_grid(&p.contact).len() as f64
            }
            RecordingKind::Flexion => per += flexion::series_per_sample() as f64 * BYTES_PER_SCALAR,
            RecordingKind::EtaSweep => {
                per += eta_values(p).len() as f64
                    * eta_sweep::SERIES_PER_RUN as f64
                    * BYTES_PER_SCALAR;
            }
        }
    }
    (fixed, per)
}

/// Approximate size of the chosen recordings [bytes] (needs validated parameters).
pub fn estimated_bytes(p: &crate::Params, kinds: &[RecordingKind]) -> f64 {
    let t = &p.trajectory;
    let n =
        crate::trajectory::TimeGrid::new(t.t_acc_s + t.t_cruise_s + t.t_dec_s, t.dt_s).len() as f64;
    let (fixed, per) = size_model(p, kinds);
    fixed + per * n
}

/// Refuses runs whose recordings would exceed `recording.max_output_mib`, before any work,
/// and says which dt would fit.
pub fn check_size(p: &crate::Params, kinds: &[RecordingKind]) -> Result<(), InputError> {
    let (fixed, per) = size_model(p, kinds);
    check_bytes(p, fixed, per)
}

/// The same for a sweep of `runs` runs (with or without each run's load curves): the curves
/// are held in memory until written, so the limit bounds memory too.
pub fn check_sweep_size(p: &crate::Params, runs: usize, curves: bool) -> Result<(), InputError> {
    let per_run_summary = 2.0 * (eta_sweep::SUMMARY.len() as f64 + 2.0) * BYTES_PER_SCALAR;
    let per_sample = if curves {
        runs as f64 * eta_sweep::SERIES_PER_RUN as f64 * BYTES_PER_SCALAR
    } else {
        0.0
    };
    check_bytes(p, runs as f64 * per_run_summary, per_sample)
}

fn check_bytes(p: &crate::Params, fixed: f64, per: f64) -> Result<(), InputError> {
    const MIB: f64 = 1024.0 * 1024.0;
    let t = &p.trajectory;
    let duration = t.t_acc_s + t.t_cruise_s + t.t_dec_s;
    let n = crate::trajectory::TimeGrid::new(duration, t.dt_s).len() as f64;
    let need = fixed + per * n;
    let limit = p.recording.max_output_mib * MIB;
    if need <= limit {
        return Ok(());
    }
    // The most samples that fit, both ends included, and the dt that gives at most that many.
    let max_samples = ((limit - fixed) / per).floor();
    let min_dt = (max_samples >= 2.0).then(|| duration / (max_samples - 1.0) * (1.0 + 1e-9));
    Err(InputError::TooLarge {
        dt: t.dt_s,
        samples: crate::trajectory::TimeGrid::new(duration, t.dt_s).len() as u64,
        need_mib: need / MIB,
        limit_mib: p.recording.max_output_mib,
        min_dt,
        fixed_mib: fixed / MIB,
    })
}

/// Writes the chosen recordings into `dir`; returns the files written and, with `capture`,
/// every scalar each file received.
pub fn write_recordings(
    model: &Model,
    dir: &Path,
    kinds: &[RecordingKind],
    capture: bool,
) -> anyhow::Result<Vec<(PathBuf, Vec<CapturedRow>)>> {
    let params_hash = fnv1a(toml::to_string(&model.params)?.as_bytes());
    let mut files = Vec::new();
    for &kind in kinds {
        let id = params_hash ^ fnv1a(kind.file_name().as_bytes());
        let written = write_atomically(dir, kind.file_name(), id, |rec| {
            let out = Out::new(rec, capture);
            match kind {
                RecordingKind::Contact => contact::write(&out, model)?,
                RecordingKind::Flexion => {
                    flexion::write(&out, model)?;
                }
                RecordingKind::EtaSweep => eta_sweep::write(&out, model)?,
            }
            Ok(out.into_captured())
        })?;
        files.push(written);
    }
    Ok(files)
}

/// One entity of the public contract: path, archetype, unit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SchemaEntry {
    pub path: String,
    pub archetype: &'static str,
    pub unit: &'static str,
}

/// Every entity path this module writes, per recording (the public contract of RECORDINGS.md).
pub fn schema(kind: RecordingKind, model: &Model) -> Vec<SchemaEntry> {
    match kind {
        RecordingKind::Contact => contact::schema(),
        RecordingKind::Flexion => flexion::schema(),
        RecordingKind::EtaSweep => eta_sweep::schema(&eta_values(&model.params)),
    }
}

fn entry(path: impl Into<String>, archetype: &'static str, unit: &'static str) -> SchemaEntry {
    SchemaEntry {
        path: path.into(),
        archetype,
        unit,
    }
}

/// A 2D polyline as Rerun points.
fn strip(points: &[nalgebra::Vector2<f64>]) -> Vec<glam::Vec2> {
    points.iter().copied().map(vec2).collect()
}

/// A model point (f64, nalgebra) as a Rerun position (f32, glam).
fn vec2(p: nalgebra::Vector2<f64>) -> glam::Vec2 {
    glam::Vec2::new(p.x as f32, p.y as f32)
}

fn colour(c: style::Rgb) -> rerun::Color {
    rerun::Color::from_rgb(c[0], c[1], c[2])
}

/// A robust initial Y range for a plot: the 2nd–98th percentile of the values, widened by a
/// margin, so that singular spikes near θ = 0 do not flatten everything else.
pub fn robust_range(values: &mut Vec<f64>) -> [f64; 2] {
    values.retain(|v| v.is_finite());
    if values.is_empty() {
        return [-1.0, 1.0];
    }
    values.sort_by(f64::total_cmp);
    let q = |p: f64| values[((values.len() - 1) as f64 * p).round() as usize];
    let (lo, hi) = (q(0.02).min(0.0), q(0.98).max(0.0));
    let pad = 0.15 * (hi - lo).max(1e-9);
    [lo - pad, hi + pad]
}
