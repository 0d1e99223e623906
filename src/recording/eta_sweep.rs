//! `eta_sweep.rrd`: the flexion for a range of exoskeleton mass-to-length ratios η.
//!
//! - `eta_sweep/curves/{f_r,f_theta,tau_a}/{bjk,pj}/eta_<η>`: loads with the exoskeleton per η,
//!   on `time` and `theta_mdeg`; `.../no_exo` is the case without it.
//! - `eta_sweep/summary/{bjk,pj}/<quantity>`: one value per η on the `eta_g_per_m` timeline
//!   (η in g/m), for the quantities of [`SUMMARY`].
//! - `eta_sweep/chart/...`: the same summaries drawn against η as static 2D charts.

use super::blueprint::{self as bp, Node};
use super::chart::{ChartSeries, log_chart};
use super::style;
use super::{SchemaEntry, Timelines, entry, robust_range, style_series};
use crate::flexion::CaseSummary;
use crate::model::{KneeCase, Model};
use crate::summary::PAPER_ZERO_CROSSING;
use crate::sweep::{self, RunResult};

/// Scalar series logged per η run (size estimate): 3 loads × 2 knees.
pub const SERIES_PER_RUN: usize = LOADS.len() * 2;

use crate::dynamics::LOAD_COMPONENTS as LOADS;

type SummaryGet = fn(&CaseSummary) -> Option<f64>;

/// Per-η summary quantities: name, unit, accessor.
pub const SUMMARY: [(&str, &str, SummaryGet); 7] = [
    ("f_r_before_zero", "N", |s| s.f_r_before_zero),
    ("f_r_after_zero", "N", |s| s.f_r_after_zero),
    ("peak_abs_f_r", "N", |s| Some(s.peak_abs_f_r_exo)),
    ("peak_abs_f_theta", "N", |s| Some(s.peak_abs_f_theta_exo)),
    ("peak_abs_tau_a", "N·m", |s| Some(s.peak_abs_tau_a_exo)),
    ("max_condition", "1", |s| Some(s.max_condition)),
    ("singular_samples", "1", |s| Some(s.singular_samples as f64)),
];

/// Entity name of an η value.
pub fn eta_key(eta: f64) -> String {
    format!("eta_{eta:.3}")
}

/// The file's entities.
pub fn schema(etas: &[f64]) -> Vec<SchemaEntry> {
    let mut v = Vec::new();
    for (load, unit, _) in LOADS {
        for c in KneeCase::ALL {
            for e in etas {
                v.push(entry(
                    format!("eta_sweep/curves/{load}/{}/{}", c.key(), eta_key(*e)),
                    "Scalars",
                    unit,
                ));
            }
            v.push(entry(
                format!("eta_sweep/curves/{load}/{}/no_exo", c.key()),
                "Scalars",
                unit,
            ));
        }
    }
    for c in KneeCase::ALL {
        for (name, unit, _) in SUMMARY {
            v.push(entry(
                format!("eta_sweep/summary/{}/{name}", c.key()),
                "Scalars",
                unit,
            ));
        }
        let chart = format!("eta_sweep/chart/{}", c.key());
        v.push(entry(chart.clone(), "Transform3D (y-flip)", "1"));
        for (part, arch) in [
            ("axes", "LineStrips2D"),
            ("ticks", "Points2D"),
            ("series/0", "LineStrips2D"),
        ] {
            v.push(entry(
                format!("{chart}/zero_crossing/{part}"),
                arch,
                "chart (scaled η, N)",
            ));
        }
    }
    v.push(entry("parameters", "TextDocument", "TOML"));
    v
}

/// Mixes a case colour towards white (t = 0) or keeps it (t = 1), to order the η curves.
fn shade(c: style::Rgb, t: f64) -> style::Rgb {
    c.map(|v| (255.0 - (255.0 - f64::from(v)) * (0.25 + 0.75 * t)).round() as u8)
}

/// Values kept per curve for the plots' initial Y ranges.
const RANGE_SAMPLES: usize = 4000;

/// Writes the η-sweep recording. The runs go in batches of one per core: each batch's curves are
/// logged and dropped before the next starts, so memory stays bounded at small dt.
pub fn write(out: &super::Out, model: &Model) -> anyhow::Result<()> {
    let rec = out.rec;
    super::log_parameters(
        rec,
        model,
        "eta_sweep.rrd, the flexion for a range of η (Sec. 3.2, obs. 3)",
    )?;
    let etas = sweep::eta_values(&model.params);
    let points = sweep::grid(&[sweep::SweepAxis {
        key: "exo.eta_kg_per_m",
        values: etas.clone(),
    }]);
    let models = sweep::models(&model.params, &points)?;
    let n = etas.len().max(2) as f64 - 1.0;
    let mut runs: Vec<RunResult> = Vec::with_capacity(etas.len());
    // Per (load, case): a decimated copy of every curve, for the plots' Y ranges.
    let mut range_values: Vec<Vec<f64>> = vec![Vec::new(); LOADS.len() * 2];
    let batch = rayon::current_num_threads().max(1);
    for (ms, ps) in models.chunks(batch).zip(points.chunks(batch)) {
        for mut run in sweep::run_all(ms, ps, true, &|| {})? {
            let k = run.point.index;
            let curves = run.curves.take().expect("the η sweep keeps curves");
            let tl =
                Timelines::from_samples(curves.t.iter().copied().zip(curves.theta.iter().copied()));
            let step = (curves.t.len() / RANGE_SAMPLES).max(1);
            for (j, (load, _, _)) in LOADS.iter().enumerate() {
                for c in KneeCase::ALL {
                    let path = format!("eta_sweep/curves/{load}/{}/{}", c.key(), eta_key(etas[k]));
                    let name = format!("{} η = {:.2}", c.label(), etas[k]);
                    let colour = shade(style::case_colour(c, true), k as f64 / n);
                    style_series(rec, &path, &name, colour, 1.5)?;
                    let values = &curves.loads[c as usize][j];
                    out.series(&path, &tl, values)?;
                    range_values[2 * j + c as usize].extend(values.iter().step_by(step).flatten());
                }
            }
            runs.push(run);
        }
    }
    // The case without the exoskeleton does not depend on η: one reference curve, streamed.
    for (load, _, _) in LOADS {
        for c in KneeCase::ALL {
            let path = format!("eta_sweep/curves/{load}/{}/no_exo", c.key());
            style_series(
                rec,
                &path,
                &style::case_name(c, false),
                style::case_colour(c, false),
                2.5,
            )?;
        }
    }
    let mut reference = crate::flexion::FlexionRun::new(model, false)?;
    while let Some(chunk) = reference.next_chunk(1 << 14) {
        let chunk = chunk?;
        let tl = Timelines::from_samples(chunk.iter().map(|s| (s.motion.t, s.motion.theta)));
        for (load, _, get) in LOADS {
            for c in KneeCase::ALL {
                let path = format!("eta_sweep/curves/{load}/{}/no_exo", c.key());
                let values: Vec<Option<f64>> =
                    chunk.iter().map(|s| Some(get(&s.case(c).no_exo))).collect();
                out.series(&path, &tl, &values)?;
            }
        }
    }
    let runs = &runs[..];
    let index: Vec<i64> = etas.iter().map(|e| (e * 1000.0).round() as i64).collect();
    out.summaries("eta_sweep/summary", "eta_g_per_m", &index, runs, true)?;
    for root in ["eta_sweep/chart/bjk", "eta_sweep/chart/pj"] {
        bp::flip_y(rec, root)?;
    }
    let pts = |c: KneeCase, f: SummaryGet| -> Vec<(f64, f64)> {
        runs.iter()
            .filter_map(|r| f(&r.summary.cases[c as usize]).map(|v| (r.point.assignments[0].1, v)))
            .collect()
    };
    let mut charts = Vec::new();
    for c in KneeCase::ALL {
        let col = style::case_colour(c, true);
        let mut series = vec![
            ChartSeries {
                name: format!("{} f_r at 0⁻", c.label()),
                colour: col,
                points: pts(c, SUMMARY[0].2),
                markers: false,
            },
            ChartSeries {
                name: format!("{} f_r at 0⁺", c.label()),
                colour: shade(col, 0.3),
                points: pts(c, SUMMARY[1].2),
                markers: false,
            },
        ];
        if c == KneeCase::Bjk {
            series.push(ChartSeries {
                name: "paper 0⁻".into(),
                colour: [255, 255, 255],
                points: PAPER_ZERO_CROSSING.iter().map(|p| (p.0, p.1)).collect(),
                markers: true,
            });
            series.push(ChartSeries {
                name: "paper 0⁺".into(),
                colour: [200, 200, 200],
                points: PAPER_ZERO_CROSSING.iter().map(|p| (p.0, p.2)).collect(),
                markers: true,
            });
        }
        let bounds = log_chart(
            rec,
            &format!("eta_sweep/chart/{}/zero_crossing", c.key()),
            "η [kg/m]",
            "f_r [N]",
            &series,
        )?;
        charts.push(bounds);
    }
    let ranges: Vec<[f64; 2]> = range_values.iter_mut().map(robust_range).collect();
    bp::send(rec, super::APP_ID, 0x03, &layout(&ranges, &charts), "time")
}

fn layout(ranges: &[[f64; 2]], charts: &[[f64; 4]]) -> Node {
    let curves = |load: &str, c: KneeCase, title: &str, range: [f64; 2]| {
        bp::time_series(title, &[&format!("eta_sweep/curves/{load}/{}/**", c.key())])
            .y_range_from(range)
            .without_legend()
    };
    let summary = |title: &str, name: &str| {
        bp::time_series(
            title,
            &[
                &format!("eta_sweep/summary/bjk/{name}"),
                &format!("eta_sweep/summary/pj/{name}"),
            ],
        )
    };
    bp::vertical(vec![
        bp::tabs(vec![
            bp::grid(vec![
                curves(
                    "f_r",
                    KneeCase::Bjk,
                    "BJK f_r [N] per η (darker: larger η)",
                    ranges[0],
                ),
                curves("f_r", KneeCase::Pj, "PJ f_r [N] per η", ranges[1]),
                curves("f_theta", KneeCase::Bjk, "BJK f_θ [N] per η", ranges[2]),
                curves("tau_a", KneeCase::Bjk, "BJK τ_a [N·m] per η", ranges[4]),
            ])
            .named("load curves per η"),
            bp::horizontal(vec![
                curves("f_theta", KneeCase::Pj, "PJ f_θ [N] per η", ranges[3]),
                curves("tau_a", KneeCase::Pj, "PJ τ_a [N·m] per η", ranges[5]),
            ])
            .named("PJ f_θ, τ_a"),
            bp::horizontal(vec![
                summary(
                    "f_r at 0⁻ [N] vs η (timeline eta_g_per_m)",
                    "f_r_before_zero",
                ),
                summary("f_r at 0⁺ [N] vs η", "f_r_after_zero"),
                summary("peak |f_r| [N] vs η", "peak_abs_f_r"),
                summary("peak |τ_a| [N·m] vs η", "peak_abs_tau_a"),
                summary("largest condition number vs η", "max_condition"),
            ])
            .named("summaries vs η (select the eta_g_per_m timeline)"),
        ])
        .active(0),
        bp::horizontal(vec![
            bp::spatial2d(
                "BJK: f_r either side of θ = 0 vs η, with the paper's values",
                "eta_sweep/chart",
            )
            .contents(&["$origin/bjk/**"])
            .bounds(charts[0]),
            bp::spatial2d(
                "PJ: f_r either side of θ = 0 vs η (depends on dt: ~1/sin θ)",
                "eta_sweep/chart",
            )
            .contents(&["$origin/pj/**"])
            .bounds(charts[1]),
        ]),
    ])
    .shares(&[0.6, 0.4])
}
