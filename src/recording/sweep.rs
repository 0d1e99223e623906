//! The recording of `kneesim sweep`: per-run summaries on the `run` timeline and, optionally,
//! each run's load curves.
//!
//! - `sweep/summary/{bjk,pj}/<quantity>` and `sweep/values/<key>` on `run` (the global run index,
//!   so shards merged with `rerun rrd merge` line up);
//! - `sweep/runs/run_<index>/{f_r,f_theta,tau_a}/{bjk,pj}` on `time` and `theta_mdeg`.

use super::blueprint as bp;
use super::style;
use super::{Out, Timelines, style_series};
use crate::model::KneeCase;
use crate::sweep::RunResult;

use crate::dynamics::LOAD_COMPONENTS as LOADS;

/// Writes the runs of one shard (or of the whole sweep).
pub fn write(
    out: &Out,
    runs: &[RunResult],
    keys: &[&str],
    header: &str,
    first_shard: bool,
) -> anyhow::Result<()> {
    let rec = out.rec;
    if first_shard {
        rec.log_static("parameters", &rerun::TextDocument::new(header.to_owned()))?;
    }
    let index: Vec<i64> = runs.iter().map(|r| r.point.index as i64).collect();
    for (k, key) in keys.iter().enumerate() {
        let values: Vec<Option<f64>> = runs
            .iter()
            .map(|r| Some(r.point.assignments[k].1))
            .collect();
        out.series_on(
            &format!("sweep/values/{}", key.replace('.', "/")),
            "run",
            &index,
            &values,
        )?;
    }
    out.summaries("sweep/summary", "run", &index, runs, first_shard)?;
    for r in runs {
        let Some(curves) = &r.curves else { continue };
        let tl =
            Timelines::from_samples(curves.t.iter().copied().zip(curves.theta.iter().copied()));
        let label = crate::sweep::describe(&r.point);
        for (j, (load, _, _)) in LOADS.iter().enumerate() {
            for c in KneeCase::ALL {
                let path = format!("sweep/runs/run_{:05}/{load}/{}", r.point.index, c.key());
                style_series(
                    rec,
                    &path,
                    &format!("{} {label}", c.label()),
                    style::case_colour(c, true),
                    1.5,
                )?;
                out.series(&path, &tl, &curves.loads[c as usize][j])?;
            }
        }
    }
    if first_shard {
        let summary = |title: &str, name: &str| {
            bp::time_series(
                title,
                &[
                    &format!("sweep/summary/bjk/{name}"),
                    &format!("sweep/summary/pj/{name}"),
                ],
            )
        };
        let layout = bp::vertical(vec![
            bp::horizontal(vec![
                summary("f_r at 0⁻ [N] per run", "f_r_before_zero"),
                summary("f_r at 0⁺ [N] per run", "f_r_after_zero"),
                summary("peak |f_r| [N] per run", "peak_abs_f_r"),
                summary("largest condition number per run", "max_condition"),
            ]),
            bp::horizontal(vec![
                bp::time_series("varied values per run", &["sweep/values/**"]),
                bp::text("sweep", "parameters"),
            ]),
        ]);
        bp::send(rec, super::APP_ID, 0x04, &layout, "run")?;
    }
    Ok(())
}
