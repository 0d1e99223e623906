//! `contact.rrd`: Models 1–3 rolling and sliding at constant ω (Sec. 3.1; Figs. 3–4).

use super::blueprint::{self as bp, Node};
use super::flexion::{log_condyle_rows, log_condyle_static, style_condyle_points};
use super::style;
use super::{SchemaEntry, Timelines, colour, entry, robust_range, send_rows, style_series};
use crate::contact::{self, ContactModel, ContactSample};
use crate::knee::Polynomial;
use crate::model::Model;

/// Series per model: name, unit, display suffix, accessor (model, samples, index, ω in rad/s).
type Get = fn(&ContactModel, &[ContactSample], usize, f64) -> Option<f64>;
const MODEL_SERIES: [(&str, &str, &str, Get); 9] = [
    ("contact_x", "mm", "contact x", |_, s, i, _| {
        Some(s[i].contact.x)
    }),
    ("s_roll", "mm", "s_roll", |_, s, i, _| Some(s[i].s_roll())),
    ("s_slide", "mm", "s_slide", |_, s, i, _| {
        Some(s[i].s_slide())
    }),
    ("v_roll", "mm/s", "v_roll", |_, s, i, w| {
        Some(s[i].v_roll(w))
    }),
    ("v_slide", "mm/s", "v_slide", |_, s, i, w| {
        Some(s[i].v_slide(w))
    }),
    ("roll_slide_ratio", "1", "v_roll/v_slide", |_, s, i, _| {
        contact::roll_slide_ratio_at(s, i)
    }),
    ("rho_a", "mm", "ρ_A", |_, s, i, _| Some(s[i].rho_femur)),
    ("s_roll_norm", "1", "s_roll/r_maj", |m, s, i, _| {
        Some(s[i].s_roll() / m.norm_length)
    }),
    ("s_slide_norm", "1", "s_slide/r_maj", |m, s, i, _| {
        Some(s[i].s_slide() / m.norm_length)
    }),
];

/// The file's entities.
pub fn schema() -> Vec<SchemaEntry> {
    let mut v = Vec::new();
    for m in 1..=3 {
        for part in [
            "tibia",
            "femur",
            "contact",
            "initial_contact",
            "osculating",
            "snapshots",
        ] {
            let arch = match part {
                "contact" | "initial_contact" => "Points2D",
                "osculating" => "Ellipses2D",
                "femur" => "LineStrips2D + Transform3D",
                _ => "LineStrips2D",
            };
            v.push(entry(format!("contact/model{m}/{part}"), arch, "mm"));
        }
        for (name, unit, _, _) in MODEL_SERIES {
            v.push(entry(format!("series/model{m}/{name}"), "Scalars", unit));
        }
    }
    v.push(entry("series/model3/s_roll_eq7", "Scalars", "mm"));
    v.push(entry("series/model3/s_slide_eq7", "Scalars", "mm"));
    v.push(entry("series/r/derived", "Scalars", "mm"));
    v.push(entry("series/r/eq8", "Scalars", "mm"));
    v.push(entry("parameters", "TextDocument", "TOML"));
    v
}

fn log_model(
    out: &super::Out,
    model: &ContactModel,
    i: usize,
    tl: &Timelines,
    samples: &[ContactSample],
    omega: f64,
    snapshots: &[f64],
) -> anyhow::Result<()> {
    let rec = out.rec;
    let root = format!("contact/model{}", i + 1);
    bp::flip_y(rec, &root)?;
    let col = style::model_colour(i);
    log_condyle_static(rec, &root, model, snapshots, col)?;
    style_condyle_points(rec, &root)?;
    log_condyle_rows(rec, &root, tl, samples)?;
    // The femur's osculating circle at the contact: centre C + ρ_A n_B.
    let centres = samples.iter().map(|s| {
        let c = s.osculating_centre();
        [c.x as f32, c.y as f32]
    });
    let radii = samples
        .iter()
        .map(|s| [s.rho_femur as f32, s.rho_femur as f32]);
    send_rows(
        rec,
        &format!("{root}/osculating"),
        tl,
        rerun::Ellipses2D::update_fields()
            .with_centers(centres)
            .with_half_sizes(radii)
            .columns_of_unit_batches()?,
    )?;
    rec.log_static(
        format!("{root}/osculating"),
        &rerun::Ellipses2D::update_fields()
            .with_colors([colour(style::CONTACT)])
            .with_line_radii([0.15]),
    )?;
    let label = format!("Model {}", i + 1);
    for (name, _, display, get) in MODEL_SERIES {
        let path = format!("series/model{}/{name}", i + 1);
        let values: Vec<Option<f64>> = (0..samples.len())
            .map(|k| get(model, samples, k, omega))
            .collect();
        let (c, w) = match name {
            "s_roll" | "v_roll" | "s_roll_norm" if i == 2 => (style::ROLL, 2.0),
            "s_slide" | "v_slide" | "s_slide_norm" if i == 2 => (style::SLIDE, 2.0),
            _ => (col, 2.0),
        };
        style_series(rec, &path, &format!("{label} {display}"), c, w)?;
        out.series(&path, tl, &values)?;
    }
    Ok(())
}

/// Writes the contact recording.
pub fn write(out: &super::Out, model: &Model) -> anyhow::Result<()> {
    let rec = out.rec;
    super::log_parameters(
        rec,
        model,
        "contact.rrd, contact kinematics of Models 1-3 (Sec. 3.1)",
    )?;
    let p = &model.params.contact;
    let grid = contact::theta_grid(p);
    let tl = Timelines::from_samples(
        grid.iter()
            .map(|th| ((th - p.theta_min_deg.to_radians()) / p.omega_rad_s, *th)),
    );
    let snapshots = contact::snapshot_angles(p);
    let models = contact::paper_models(p);
    let mut runs = Vec::new();
    for (i, m) in models.iter().enumerate() {
        let samples: Vec<ContactSample> = m.solve(&grid)?.iter().map(|s| m.sample(s)).collect();
        log_model(out, m, i, &tl, &samples, p.omega_rad_s, &snapshots)?;
        runs.push(samples);
    }
    // The paper's Eq. 7 fits next to Model 3's integration (our sign: s_roll > 0 in flexion).
    let fits: Vec<(f64, f64)> = grid
        .iter()
        .map(|t| contact::eq7_displacements(&p.model3, *t))
        .collect();
    let eq7 = [
        ("series/model3/s_roll_eq7", "Eq. 7a s_roll", style::ROLL),
        ("series/model3/s_slide_eq7", "Eq. 7b s_slide", style::SLIDE),
    ];
    for (k, (path, name, c)) in eq7.into_iter().enumerate() {
        style_series(rec, path, name, c, 1.0)?;
        let v: Vec<Option<f64>> = fits.iter().map(|f| Some([f.0, f.1][k])).collect();
        out.series(path, &tl, &v)?;
    }
    let eq8 = Polynomial::new(model.params.knee.eq8_mm.clone());
    let derived: Vec<Option<f64>> = runs[2]
        .iter()
        .map(|s| models[2].derived_radial(&s.state).map(|r| r.r))
        .collect();
    style_series(
        rec,
        "series/r/derived",
        "r derived from Model 3",
        style::case_colour(crate::KneeCase::Bjk, true),
        2.5,
    )?;
    out.series("series/r/derived", &tl, &derived)?;
    style_series(rec, "series/r/eq8", "r Eq. 8", style::TRAJECTORY, 1.5)?;
    out.series(
        "series/r/eq8",
        &tl,
        &grid.iter().map(|t| Some(eq8.value(*t))).collect::<Vec<_>>(),
    )?;
    let mut ratios: Vec<f64> = runs
        .iter()
        .flat_map(|r| contact::roll_slide_ratios(r).into_iter().flatten())
        .collect();
    bp::send(
        rec,
        super::APP_ID,
        0x02,
        &layout(model, robust_range(&mut ratios)),
        "time",
    )
}

fn layout(model: &Model, ratio_range: [f64; 2]) -> Node {
    let x0 = model.params.contact.initial_contact_x_mm;
    let bounds = [x0 - 80.0, x0 + 50.0, -45.0, 75.0];
    let scene = |i: usize, title: &str| {
        bp::spatial2d(title, "contact")
            .contents(&[&format!("$origin/model{i}/**")])
            .bounds_y_up(bounds)
    };
    let all = |name: &str| -> Vec<String> {
        (1..=3).map(|m| format!("series/model{m}/{name}")).collect()
    };
    let ts = |title: &str, paths: Vec<String>| {
        let refs: Vec<&str> = paths.iter().map(String::as_str).collect();
        bp::time_series(title, &refs)
    };
    bp::vertical(vec![
        bp::horizontal(vec![
            scene(1, "Model 1: two circles on a flat tibia"),
            scene(2, "Model 2: ellipse rolling on a flat tibia"),
            scene(
                3,
                "Model 3: ellipse on ellipse, rolling and sliding (Fig. 4a)",
            ),
        ]),
        bp::tabs(vec![
            bp::horizontal(vec![
                ts(
                    "Fig. 3: contact position from the IPTC [mm]",
                    all("contact_x"),
                ),
                ts(
                    "Fig. 4b: Model 3 s_roll/r_maj, s_slide/r_maj",
                    vec![
                        "series/model3/s_roll_norm".into(),
                        "series/model3/s_slide_norm".into(),
                    ],
                ),
                ts(
                    "Fig. 4c: Model 3 v_roll, v_slide [mm/s]",
                    vec![
                        "series/model3/v_roll".into(),
                        "series/model3/v_slide".into(),
                    ],
                ),
                ts(
                    "r(θ): derived from Model 3 vs Eq. 8 [mm]",
                    vec!["series/r/derived".into(), "series/r/eq8".into()],
                ),
            ])
            .named("Figs. 3-4 and r(θ)"),
            bp::horizontal(vec![
                ts("v_roll/v_slide", all("roll_slide_ratio")).y_range_from(ratio_range),
                ts(
                    "s_roll [mm]",
                    [all("s_roll"), vec!["series/model3/s_roll_eq7".into()]].concat(),
                ),
                ts(
                    "s_slide [mm]",
                    [all("s_slide"), vec!["series/model3/s_slide_eq7".into()]].concat(),
                ),
                ts("ρ_A [mm]", all("rho_a")),
                bp::text("parameters", "parameters"),
            ])
            .named("rolling and sliding"),
        ])
        .active(0),
    ])
    .shares(&[0.55, 0.45])
}
