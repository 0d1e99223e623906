//! Parameter sweeps: grids over any numeric parameters, run on all cores, in an order that
//! does not depend on scheduling, and shardable across machines (`--shard i/n`).

use rayon::prelude::*;

use crate::dynamics::LOAD_COMPONENTS;
use crate::error::InputError;
use crate::flexion::{FlexionRun, FlexionSummary};
use crate::model::{KneeCase, Model};
use crate::params::{Params, resolve_key};

/// The most points a sweep grid may have.
pub const MAX_RUNS: usize = 100_000;

/// One varied parameter and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAxis {
    /// Full dotted parameter path.
    pub key: &'static str,
    pub values: Vec<f64>,
}

/// Parses `key=start:stop:step` (both ends included) or `key=v1,v2,...`.
pub fn parse_vary(spec: &str) -> Result<SweepAxis, InputError> {
    let bad = |reason: &str| InputError::BadFlag {
        flag: "vary".into(),
        value: spec.into(),
        reason: reason.into(),
    };
    let (key, range) = spec
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=START:STOP:STEP or KEY=V1,V2,..."))?;
    let key = resolve_key(key.trim())?;
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(&format!("`{s}` is not a finite number")))
    };
    let values = if range.contains(':') {
        let parts: Vec<&str> = range.split(':').collect();
        let [a, b, step] = parts[..] else {
            return Err(bad("a range is START:STOP:STEP"));
        };
        let (a, b, step) = (num(a)?, num(b)?, num(step)?);
        if step <= 0.0 || b < a {
            return Err(bad("a range needs STOP >= START and STEP > 0"));
        }
        let n = ((b - a) / step + 1e-9).floor() as usize;
        if n > 100_000 {
            return Err(bad("more than 100000 values"));
        }
        (0..=n).map(|i| a + step * i as f64).collect()
    } else {
        range.split(',').map(num).collect::<Result<Vec<_>, _>>()?
    };
    if values.is_empty() {
        return Err(bad("no values"));
    }
    Ok(SweepAxis { key, values })
}

/// One point of the grid: its global index and the values it sets.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    pub index: usize,
    pub assignments: Vec<(&'static str, f64)>,
}

/// The Cartesian grid of the axes, the last axis varying fastest.
pub fn grid(axes: &[SweepAxis]) -> Vec<SweepPoint> {
    let total: usize = axes.iter().map(|a| a.values.len()).product();
    (0..total)
        .map(|index| {
            let mut rest = index;
            let mut assignments = vec![("", 0.0); axes.len()];
            for (k, axis) in axes.iter().enumerate().rev() {
                let n = axis.values.len();
                assignments[k] = (axis.key, axis.values[rest % n]);
                rest /= n;
            }
            SweepPoint { index, assignments }
        })
        .collect()
}

/// Parses `i/n` (1-based i).
pub fn parse_shard(spec: &str) -> Result<(usize, usize), InputError> {
    let bad = || InputError::BadFlag {
        flag: "shard".into(),
        value: spec.into(),
        reason: "expected I/N with 1 <= I <= N, e.g. 3/8".into(),
    };
    let (i, n) = spec.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

/// The i-th (1-based) of n contiguous, disjoint parts of the grid; together they cover it in
/// order, so concatenating the parts' CSVs in shard order gives the unsharded CSV.
pub fn shard(points: &[SweepPoint], i: usize, n: usize) -> &[SweepPoint] {
    let len = points.len();
    &points[(i - 1) * len / n..i * len / n]
}

/// The knee loads with the exoskeleton per sample, per case: [case][f_r, f_θ, τ_a].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Curves {
    pub t: Vec<f64>,
    pub theta: Vec<f64>,
    pub loads: [[Vec<Option<f64>>; 3]; 2],
}

/// The outcome of one grid point.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    pub point: SweepPoint,
    pub summary: FlexionSummary,
    pub curves: Option<Curves>,
}

/// Builds and validates the model of every point before any work starts.
pub fn models(base: &Params, points: &[SweepPoint]) -> Result<Vec<Model>, InputError> {
    points
        .iter()
        .map(|p| {
            let mut params = base.clone();
            for (k, v) in &p.assignments {
                params.set(k, &format!("{v:?}"))?;
            }
            Model::new(params).map_err(|e| InputError::BadFlag {
                flag: "vary".into(),
                value: describe(p),
                reason: e.to_string(),
            })
        })
        .collect()
}

/// `key=value, ...` of a point.
pub fn describe(p: &SweepPoint) -> String {
    p.assignments
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Runs one model, keeping the load curves if asked.
pub fn run_one(model: &Model, point: SweepPoint, keep_curves: bool) -> anyhow::Result<RunResult> {
    let mut summary = FlexionSummary::default();
    let mut curves = keep_curves.then(Curves::default);
    let mut run = FlexionRun::new(model, false)?;
    while let Some(chunk) = run.next_chunk(1 << 16) {
        let chunk = chunk?;
        summary.update(&chunk);
        if let Some(c) = curves.as_mut() {
            for s in &chunk {
                c.t.push(s.motion.t);
                c.theta.push(s.motion.theta);
                for case in KneeCase::ALL {
                    let exo = s.case(case).exo.as_ref().ok();
                    for (j, (_, _, f)) in LOAD_COMPONENTS.iter().enumerate() {
                        c.loads[case as usize][j].push(exo.map(|e| f(&e.loads)));
                    }
                }
            }
        }
    }
    Ok(RunResult {
        point,
        summary,
        curves,
    })
}

/// Runs all points on all cores; results come back in grid order whatever the scheduling.
pub fn run_all(
    models: &[Model],
    points: &[SweepPoint],
    keep_curves: bool,
    on_done: &(dyn Fn() + Sync),
) -> anyhow::Result<Vec<RunResult>> {
    models
        .par_iter()
        .zip(points.par_iter())
        .map(|(m, p)| {
            let r = run_one(m, p.clone(), keep_curves);
            on_done();
            r
        })
        .collect()
}

/// CSV header for the varied keys.
pub fn csv_header(keys: &[&str]) -> String {
    let mut cols: Vec<String> = vec!["run".into()];
    cols.extend(keys.iter().map(|k| (*k).to_owned()));
    for c in KneeCase::ALL {
        let k = c.key();
        for name in [
            "peak_abs_f_r_exo",
            "peak_abs_f_theta_exo",
            "peak_abs_tau_a_exo",
            "peak_abs_f_r_no_exo",
            "f_r_before_zero",
            "f_r_after_zero",
            "max_condition",
            "singular_samples",
            "r_growth_mm",
        ] {
            cols.push(format!("{k}_{name}"));
        }
    }
    cols.join(",")
}

/// One CSV row per run (empty fields where undefined).
pub fn csv_row(r: &RunResult) -> String {
    let f = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x}"));
    let mut cols = vec![r.point.index.to_string()];
    cols.extend(r.point.assignments.iter().map(|(_, v)| format!("{v}")));
    for s in &r.summary.cases {
        cols.extend([
            f(Some(s.peak_abs_f_r_exo)),
            f(Some(s.peak_abs_f_theta_exo)),
            f(Some(s.peak_abs_tau_a_exo)),
            f(Some(s.peak_abs_f_r_no_exo)),
            f(s.f_r_before_zero),
            f(s.f_r_after_zero),
            f(Some(s.max_condition)),
            s.singular_samples.to_string(),
            f(Some(s.r_growth * 1e3)),
        ]);
    }
    cols.join(",")
}

/// The η values of `eta_sweep.rrd`: min to max every step, both ends included [kg/m].
pub fn eta_values(p: &Params) -> Vec<f64> {
    let s = &p.eta_sweep;
    let n =
        ((s.eta_max_kg_per_m - s.eta_min_kg_per_m) / s.eta_step_kg_per_m + 1e-9).floor() as usize;
    (0..=n)
        .map(|i| s.eta_min_kg_per_m + s.eta_step_kg_per_m * i as f64)
        .collect()
}
