//! `flexion.rrd`: the trapezoidal flexion for PJ and BJK with and without the exoskeleton
//! (Figs. 5–7) and the Model 3 condyle driven by the same θ(t).

use nalgebra::Vector2;
use rerun::RecordingStream;

use super::blueprint::{self as bp, Node};
use super::style::{self, Rgb};
use super::{SchemaEntry, Timelines, colour, entry, robust_range, send_rows, strip, style_series};
use crate::contact::ContactModel;
use crate::flexion::{FlexionRun, FlexionSample, FlexionSummary};
use crate::model::{KneeCase, Model};

/// Samples computed and sent per chunk (bounds memory for long runs).
pub const CHUNK: usize = 1 << 14;

/// How a series reads its value from a sample (None: missing there).
type Getter = Box<dyn Fn(&FlexionSample) -> Option<f64>>;

/// A scalar series: entity path, display name, colour, width, unit and how to read it.
struct Series {
    path: String,
    name: String,
    colour: Rgb,
    width: f32,
    unit: &'static str,
    get: Getter,
}

fn series(
    path: String,
    name: String,
    colour: Rgb,
    width: f32,
    unit: &'static str,
    get: impl Fn(&FlexionSample) -> Option<f64> + 'static,
) -> Series {
    Series {
        path,
        name,
        colour,
        width,
        unit,
        get: Box::new(get),
    }
}

use crate::dynamics::LOAD_COMPONENTS as LOADS;

/// Number of scalar series per sample (for size estimates).
pub fn series_per_sample() -> usize {
    all_series().len()
}

/// Every scalar series of the file, in logging order.
fn all_series() -> Vec<Series> {
    let mut v = vec![
        series(
            "trajectory/theta".into(),
            "θ".into(),
            style::TRAJECTORY,
            2.0,
            "deg",
            |s| Some(s.motion.theta.to_degrees()),
        ),
        series(
            "trajectory/omega".into(),
            "θ̇".into(),
            style::TRAJECTORY,
            2.0,
            "deg/s",
            |s| Some(s.motion.omega.to_degrees()),
        ),
        series(
            "trajectory/alpha".into(),
            "θ̈".into(),
            style::TRAJECTORY,
            2.0,
            "deg/s²",
            |s| Some(s.motion.alpha.to_degrees()),
        ),
    ];
    // r, ṙ, r̈ of each knee, logged in mm (Fig. 5).
    type KneeGet = fn(&crate::knee::KneeState) -> f64;
    let knee: [(&str, &str, &str, KneeGet); 3] = [
        ("r", "r", "mm", |k| k.r),
        ("r_dot", "ṙ", "mm/s", |k| k.r_dot),
        ("r_ddot", "r̈", "mm/s²", |k| k.r_ddot),
    ];
    for c in KneeCase::ALL {
        let (k, col) = (c.key(), style::case_colour(c, true));
        for (name, symbol, unit, get) in knee {
            v.push(series(
                format!("knee/{k}/{name}"),
                format!("{} {symbol}", c.label()),
                col,
                2.0,
                unit,
                move |s| Some(get(&s.case(c).knee) * 1e3),
            ));
        }
    }
    for (name, unit, get) in LOADS {
        for c in KneeCase::ALL {
            for exo in [true, false] {
                let path = format!(
                    "forces/{name}/{}/{}",
                    c.key(),
                    if exo { "exo" } else { "no_exo" }
                );
                v.push(series(
                    path,
                    style::case_name(c, exo),
                    style::case_colour(c, exo),
                    style::case_width(exo),
                    unit,
                    move |s| {
                        let cs = s.case(c);
                        if exo {
                            cs.exo.as_ref().ok().map(|e| get(&e.loads))
                        } else {
                            Some(get(&cs.no_exo))
                        }
                    },
                ));
            }
        }
    }
    for c in KneeCase::ALL {
        let (k, col) = (c.key(), style::case_colour(c, true));
        v.push(series(
            format!("exo/{k}/bend_deg"),
            format!("{} bend", c.label()),
            col,
            2.0,
            "deg",
            move |s| Some(s.case(c).dyad.bend.to_degrees()),
        ));
        v.push(series(
            format!("exo/{k}/condition"),
            format!("{} condition", c.label()),
            col,
            2.0,
            "1",
            move |s| s.case(c).exo.as_ref().ok().map(|e| e.condition),
        ));
        v.push(series(
            format!("diagnostics/{k}/newton_euler_residual"),
            format!("{} Newton–Euler residual", c.label()),
            col,
            1.5,
            "N",
            move |s| {
                s.case(c)
                    .exo
                    .as_ref()
                    .ok()
                    .map(|e| e.residual[0].max(e.residual[1]))
            },
        ));
        v.push(series(
            format!("diagnostics/{k}/power_residual"),
            format!("{} power residual", c.label()),
            col,
            1.5,
            "W",
            move |s| s.case(c).exo.as_ref().ok().map(|e| e.power_residual),
        ));
    }
    v.push(series(
        "contact/v_roll".into(),
        "v_roll".into(),
        style::ROLL,
        2.0,
        "mm/s",
        |s| s.condyle.map(|c| c.v_roll(s.motion.omega)),
    ));
    v.push(series(
        "contact/v_slide".into(),
        "v_slide".into(),
        style::SLIDE,
        2.0,
        "mm/s",
        |s| s.condyle.map(|c| c.v_slide(s.motion.omega)),
    ));
    v
}

/// Scene entities: (path, archetype, unit).
fn scene_schema() -> Vec<SchemaEntry> {
    let mut v = Vec::new();
    for c in KneeCase::ALL {
        let k = c.key();
        v.push(entry(format!("scene/{k}/thigh"), "LineStrips2D", "m"));
        v.push(entry(format!("scene/{k}/calf"), "LineStrips2D", "m"));
        v.push(entry(format!("scene/{k}/mass"), "Points2D", "m"));
        v.push(entry(format!("scene/{k}/path"), "LineStrips2D", "m"));
        v.push(entry(format!("scene/{k}/exo/upper"), "LineStrips2D", "m"));
        v.push(entry(format!("scene/{k}/exo/lower"), "LineStrips2D", "m"));
        v.push(entry(format!("scene/{k}/exo/knee"), "Points2D", "m"));
    }
    v.push(entry("scene/condyle/tibia", "LineStrips2D", "mm"));
    v.push(entry(
        "scene/condyle/femur",
        "LineStrips2D + Transform3D",
        "mm",
    ));
    v.push(entry("scene/condyle/contact", "Points2D", "mm"));
    v.push(entry("scene/condyle/initial_contact", "Points2D", "mm"));
    v.push(entry("scene/condyle/snapshots", "LineStrips2D", "mm"));
    v.push(entry("parameters", "TextDocument", "TOML"));
    v
}

/// The file's entities.
pub fn schema() -> Vec<SchemaEntry> {
    let mut v: Vec<SchemaEntry> = all_series()
        .into_iter()
        .map(|s| SchemaEntry {
            path: s.path,
            archetype: "Scalars",
            unit: s.unit,
        })
        .collect();
    v.extend(scene_schema());
    v
}

/// Logs the condyle parts that do not move: tibia, femur outline (femur frame), snapshots.
pub(super) fn log_condyle_static(
    rec: &RecordingStream,
    root: &str,
    model: &ContactModel,
    snapshot_angles: &[f64],
    femur_colour: Rgb,
) -> anyhow::Result<()> {
    rec.log_static(
        format!("{root}/tibia"),
        &rerun::LineStrips2D::new([strip(&model.tibia_outline())])
            .with_colors([colour(style::TIBIA)])
            .with_radii([0.3]),
    )?;
    let outline = model.femur_outline();
    rec.log_static(
        format!("{root}/femur"),
        &rerun::LineStrips2D::new([strip(&outline)])
            .with_colors([colour(femur_colour)])
            .with_radii([0.4]),
    )?;
    let states = model.solve(snapshot_angles)?;
    let mut strips = Vec::new();
    let mut labels = Vec::new();
    for s in &states {
        let cs = model.sample(s);
        let world: Vec<Vector2<f64>> = outline
            .iter()
            .map(|p| cs.rotation() * p + cs.translation)
            .collect();
        strips.push(strip(&world));
        labels.push(format!("{:.0}°", s.theta.to_degrees()));
    }
    rec.log_static(
        format!("{root}/snapshots"),
        &rerun::LineStrips2D::new(strips)
            .with_colors([rerun::Color::from_unmultiplied_rgba(
                femur_colour[0],
                femur_colour[1],
                femur_colour[2],
                90,
            )])
            .with_radii([0.15])
            .with_labels(labels)
            .with_show_labels(false),
    )?;
    Ok(())
}

/// Logs a chunk of condyle poses: the femur's transform, the contact point and Ci.
pub(super) fn log_condyle_rows(
    rec: &RecordingStream,
    root: &str,
    tl: &Timelines,
    samples: &[crate::contact::ContactSample],
) -> anyhow::Result<()> {
    let translations = samples
        .iter()
        .map(|c| [c.translation.x as f32, c.translation.y as f32, 0.0]);
    let rotations = samples.iter().map(|c| {
        rerun::RotationAxisAngle::new(
            [0.0, 0.0, 1.0],
            rerun::Angle::from_radians(c.state.theta as f32),
        )
    });
    send_rows(
        rec,
        &format!("{root}/femur"),
        tl,
        rerun::Transform3D::update_fields()
            .with_many_translation(translations)
            .with_many_rotation_axis_angle(rotations)
            .columns_of_unit_batches()?,
    )?;
    send_rows(
        rec,
        &format!("{root}/contact"),
        tl,
        rerun::Points2D::update_fields()
            .with_positions(
                samples
                    .iter()
                    .map(|c| [c.contact.x as f32, c.contact.y as f32]),
            )
            .columns_of_unit_batches()?,
    )?;
    send_rows(
        rec,
        &format!("{root}/initial_contact"),
        tl,
        rerun::Points2D::update_fields()
            .with_positions(
                samples
                    .iter()
                    .map(|c| [c.initial_contact.x as f32, c.initial_contact.y as f32]),
            )
            .columns_of_unit_batches()?,
    )?;
    Ok(())
}

/// Static styling of the condyle's moving points.
pub(super) fn style_condyle_points(rec: &RecordingStream, root: &str) -> anyhow::Result<()> {
    rec.log_static(
        format!("{root}/contact"),
        &rerun::Points2D::update_fields()
            .with_colors([colour(style::CONTACT)])
            .with_radii([1.2])
            .with_labels(["C"]),
    )?;
    rec.log_static(
        format!("{root}/initial_contact"),
        &rerun::Points2D::update_fields()
            .with_colors([colour(style::INITIAL_CONTACT)])
            .with_radii([0.9])
            .with_labels(["Ci"]),
    )?;
    Ok(())
}

fn scene_static(rec: &RecordingStream, model: &Model) -> anyhow::Result<()> {
    for root in ["scene/bjk", "scene/pj", "scene/condyle"] {
        bp::flip_y(rec, root)?;
    }
    for (i, c) in KneeCase::ALL.iter().enumerate() {
        let k = c.key();
        let dyad = &model.dyads[i];
        let col = colour(style::case_colour(*c, true));
        rec.log_static(
            format!("scene/{k}/thigh"),
            &rerun::LineStrips2D::new([[[dyad.a.x as f32, 0.0], [0.0, 0.0]]])
                .with_colors([colour(style::LEG)])
                .with_radii([0.012])
                .with_labels(["thigh"]),
        )?;
        rec.log_static(
            format!("scene/{k}/calf"),
            &rerun::LineStrips2D::update_fields()
                .with_colors([colour(style::LEG)])
                .with_radii([0.010]),
        )?;
        rec.log_static(
            format!("scene/{k}/mass"),
            &rerun::Points2D::update_fields()
                .with_colors([colour(style::LEG)])
                .with_radii([0.018])
                .with_labels(["O"]),
        )?;
        rec.log_static(
            format!("scene/{k}/exo/upper"),
            &rerun::LineStrips2D::update_fields()
                .with_colors([col])
                .with_radii([0.006]),
        )?;
        rec.log_static(
            format!("scene/{k}/exo/lower"),
            &rerun::LineStrips2D::update_fields()
                .with_colors([col])
                .with_radii([0.006]),
        )?;
        rec.log_static(
            format!("scene/{k}/exo/knee"),
            &rerun::Points2D::update_fields()
                .with_colors([col])
                .with_radii([0.010])
                .with_labels(["K"]),
        )?;
    }
    let snaps: Vec<f64> = crate::contact::snapshot_angles(&model.params.contact)
        .into_iter()
        .filter(|t| {
            *t >= model.profile.theta_start - 1e-12 && *t <= model.profile.theta_end + 1e-12
        })
        .collect();
    log_condyle_static(
        rec,
        "scene/condyle",
        &model.condyle,
        &snaps,
        style::model_colour(2),
    )?;
    style_condyle_points(rec, "scene/condyle")
}

fn scene_rows(
    rec: &RecordingStream,
    model: &Model,
    samples: &[&FlexionSample],
) -> anyhow::Result<()> {
    let tl = Timelines::from_samples(samples.iter().map(|s| (s.motion.t, s.motion.theta)));
    let p = super::vec2;
    for (i, c) in KneeCase::ALL.iter().enumerate() {
        let k = c.key();
        let dyad = &model.dyads[i];
        let a = dyad.a;
        send_rows(
            rec,
            &format!("scene/{k}/calf"),
            &tl,
            rerun::LineStrips2D::new(
                samples
                    .iter()
                    .map(|s| [glam::Vec2::ZERO, p(s.cases[i].knee.o)]),
            )
            .columns_of_unit_batches()?,
        )?;
        send_rows(
            rec,
            &format!("scene/{k}/mass"),
            &tl,
            rerun::Points2D::update_fields()
                .with_positions(samples.iter().map(|s| p(s.cases[i].knee.o)))
                .columns_of_unit_batches()?,
        )?;
        send_rows(
            rec,
            &format!("scene/{k}/exo/upper"),
            &tl,
            rerun::LineStrips2D::new(samples.iter().map(|s| [p(a), p(s.cases[i].dyad.k)]))
                .columns_of_unit_batches()?,
        )?;
        send_rows(
            rec,
            &format!("scene/{k}/exo/lower"),
            &tl,
            rerun::LineStrips2D::new(samples.iter().map(|s| {
                let d = &s.cases[i].dyad;
                [p(d.k), p(dyad.lower_link_end(d))]
            }))
            .columns_of_unit_batches()?,
        )?;
        send_rows(
            rec,
            &format!("scene/{k}/exo/knee"),
            &tl,
            rerun::Points2D::update_fields()
                .with_positions(samples.iter().map(|s| p(s.cases[i].dyad.k)))
                .columns_of_unit_batches()?,
        )?;
    }
    let condyle: Vec<_> = samples.iter().filter_map(|s| s.condyle).collect();
    if condyle.len() == samples.len() {
        log_condyle_rows(rec, "scene/condyle", &tl, &condyle)?;
    }
    Ok(())
}

/// Writes the flexion recording; returns the run's summary.
pub fn write(out: &super::Out, model: &Model) -> anyhow::Result<FlexionSummary> {
    let rec = out.rec;
    super::log_parameters(
        rec,
        model,
        "flexion.rrd, trapezoidal flexion (Secs. 2, 4-6)",
    )?;
    let series = all_series();
    for s in &series {
        style_series(rec, &s.path, &s.name, s.colour, s.width)?;
    }
    scene_static(rec, model)?;
    let stride = crate::flexion::scene_stride(model);
    let last = model.grid.len() - 1;
    let mut summary = FlexionSummary::default();
    let mut shown: Vec<FlexionSample> = Vec::new();
    let mut run = FlexionRun::new(model, true)?;
    while let Some(chunk) = run.next_chunk(CHUNK) {
        let chunk = chunk?;
        summary.update(&chunk);
        let tl = Timelines::from_samples(chunk.iter().map(|s| (s.motion.t, s.motion.theta)));
        for s in &series {
            let values: Vec<Option<f64>> = chunk.iter().map(|x| (s.get)(x)).collect();
            out.series(&s.path, &tl, &values)?;
        }
        let scene: Vec<&FlexionSample> = chunk
            .iter()
            .filter(|s| s.index % stride == 0 || s.index == last)
            .collect();
        scene_rows(rec, model, &scene)?;
        shown.extend(scene.into_iter().copied());
    }
    for (i, c) in KneeCase::ALL.iter().enumerate() {
        let path: Vec<Vector2<f64>> = shown.iter().map(|s| s.cases[i].knee.o).collect();
        rec.log_static(
            format!("scene/{}/path", c.key()),
            &rerun::LineStrips2D::new([strip(&path)])
                .with_colors([colour(style::case_colour(*c, false))])
                .with_radii([0.003]),
        )?;
    }
    let layout = layout(model, &series, &shown);
    bp::send(rec, super::APP_ID, 0x01, &layout, "time")?;
    Ok(summary)
}

/// The initial Y range of a plot of the given series.
fn range_of(series: &[Series], prefix: &str, shown: &[FlexionSample]) -> [f64; 2] {
    let mut v: Vec<f64> = series
        .iter()
        .filter(|s| s.path.starts_with(prefix))
        .flat_map(|s| shown.iter().filter_map(|x| (s.get)(x)))
        .collect();
    robust_range(&mut v)
}

/// The blueprint: the leg scenes for BJK and PJ and the condyle side by side over tabs of
/// plots laid out like the paper's figures.
fn layout(model: &Model, series: &[Series], shown: &[FlexionSample]) -> Node {
    let reach = model.dyads[0].l1 + model.dyads[0].l2 + 0.05;
    let leg_bounds = [-0.45, 0.35, -reach.min(0.75), 0.25];
    let x0 = model.params.contact.initial_contact_x_mm;
    let condyle_bounds = [x0 - 75.0, x0 + 55.0, -45.0, 75.0];
    let plot = |name: &str, prefix: &str| {
        bp::time_series(name, &[&format!("{prefix}/**")])
            .y_range_from(range_of(series, prefix, shown))
    };
    bp::vertical(vec![
        bp::horizontal(vec![
            bp::spatial2d("BJK: leg and exoskeleton (Fig. 6)", "scene")
                .contents(&["$origin/bjk/**"])
                .bounds_y_up(leg_bounds),
            bp::spatial2d("PJ: leg and exoskeleton (Fig. 6)", "scene")
                .contents(&["$origin/pj/**"])
                .bounds_y_up(leg_bounds),
            bp::spatial2d("Model 3 condyle at θ(t) (Fig. 4a)", "scene")
                .contents(&["$origin/condyle/**"])
                .bounds_y_up(condyle_bounds),
        ]),
        bp::tabs(vec![
            bp::horizontal(vec![
                plot("Fig. 7a: f_r [N]", "forces/f_r"),
                plot("Fig. 7b: f_θ [N]", "forces/f_theta"),
                plot("Fig. 7c: τ_a [N·m]", "forces/tau_a"),
            ])
            .named("Fig. 7 knee loads"),
            bp::horizontal(vec![
                bp::time_series("Fig. 5: r [mm]", &["knee/bjk/r", "knee/pj/r"]),
                bp::time_series("Fig. 5: ṙ [mm/s]", &["knee/bjk/r_dot", "knee/pj/r_dot"]),
                bp::time_series("Fig. 5: r̈ [mm/s²]", &["knee/bjk/r_ddot", "knee/pj/r_ddot"]),
            ])
            .named("Fig. 5 r(θ)"),
            bp::horizontal(vec![
                bp::time_series("θ [deg]", &["trajectory/theta"]),
                bp::time_series("θ̇ [deg/s]", &["trajectory/omega"]),
                bp::time_series("θ̈ [deg/s²]", &["trajectory/alpha"]),
                bp::time_series("Model 3 v_roll, v_slide [mm/s]", &["contact/**"]),
            ])
            .named("trajectory and contact"),
            bp::horizontal(vec![
                bp::time_series("dyad bend [deg]", &["exo/bjk/bend_deg", "exo/pj/bend_deg"]),
                bp::time_series(
                    "condition number",
                    &["exo/bjk/condition", "exo/pj/condition"],
                ),
                bp::time_series(
                    "Newton–Euler residual [N]",
                    &[
                        "diagnostics/bjk/newton_euler_residual",
                        "diagnostics/pj/newton_euler_residual",
                    ],
                ),
                bp::time_series(
                    "power residual [W]",
                    &[
                        "diagnostics/bjk/power_residual",
                        "diagnostics/pj/power_residual",
                    ],
                ),
                bp::text("parameters", "parameters"),
            ])
            .named("dyad and self-checks"),
        ])
        .active(0),
    ])
    .shares(&[0.5, 0.5])
}
