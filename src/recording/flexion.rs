//! `flexion.rrd`: the trapezoidal flexion for PJ and BJK with and without the exoskeleton
//! (Figs. 5–7) and the Model 3 condyle driven by the same θ(t).

use nalgebra::Vector2;
use rerun::RecordingStream;

use super::blueprint::{self as bp, Node};
use super::entities::{
    CondylePart, FLIP, LegPart, PARAMETERS, SchemaEntry, condyle_path, condyle_schema, entry,
    leg_path, leg_root, subtree,
};
use super::{Out, Timelines, colour, robust_range, send_rows, strip, style_series};
use crate::contact::{ContactModel, ContactSample, Snapshot};
use crate::error::RunError;
use crate::knee::KneeCase;
use crate::model::Model;
use crate::run::{Exporter, FlexionSample};
use crate::series::{Plot, Series, paper_series};
use crate::style::{self, Rgb};

/// Root of the leg scenes.
pub const SCENE: &str = "scene";
/// Root of the Model 3 condyle scene.
pub const CONDYLE: &str = "scene/condyle";
/// The condyle parts flexion.rrd shows.
const CONDYLE_PARTS: [CondylePart; 5] = [
    CondylePart::Tibia,
    CondylePart::Femur,
    CondylePart::Contact,
    CondylePart::InitialContact,
    CondylePart::Snapshots,
];

/// The file's entities: the series, the leg scenes, the condyle scene, the parameters.
pub fn schema() -> Vec<SchemaEntry> {
    let mut v: Vec<SchemaEntry> = paper_series()
        .into_iter()
        .map(|s| entry(s.path, "Scalars", s.unit))
        .collect();
    for c in KneeCase::ALL {
        v.push(entry(leg_root(SCENE, c), FLIP, "1"));
        v.extend(
            LegPart::ALL
                .iter()
                .map(|p| entry(leg_path(SCENE, c, *p), p.archetype(), "m")),
        );
    }
    v.extend(condyle_schema(CONDYLE, &CONDYLE_PARTS));
    v.push(entry(PARAMETERS, "TextDocument", "TOML"));
    v
}

/// Logs the condyle parts that do not move: tibia, femur outline (femur frame), snapshots.
pub(super) fn log_condyle_static(
    rec: &RecordingStream,
    root: &str,
    model: &ContactModel,
    snapshots: &[Snapshot],
    femur_colour: Rgb,
) -> anyhow::Result<()> {
    bp::flip_y(rec, root)?;
    rec.log_static(
        condyle_path(root, CondylePart::Tibia),
        &rerun::LineStrips2D::new([strip(&model.tibia_outline())])
            .with_colors([colour(style::TIBIA)])
            .with_radii([0.3]),
    )?;
    rec.log_static(
        condyle_path(root, CondylePart::Femur),
        &rerun::LineStrips2D::new([strip(&model.femur_outline())])
            .with_colors([colour(femur_colour)])
            .with_radii([0.4]),
    )?;
    rec.log_static(
        condyle_path(root, CondylePart::Snapshots),
        &rerun::LineStrips2D::new(snapshots.iter().map(|s| strip(&s.outline)))
            .with_colors([rerun::Color::from_unmultiplied_rgba(
                femur_colour[0],
                femur_colour[1],
                femur_colour[2],
                90,
            )])
            .with_radii([0.15])
            .with_labels(
                snapshots
                    .iter()
                    .map(|s| format!("{:.0}°", s.theta.to_degrees())),
            )
            .with_show_labels(false),
    )?;
    rec.log_static(
        condyle_path(root, CondylePart::Contact),
        &rerun::Points2D::update_fields()
            .with_colors([colour(style::CONTACT)])
            .with_radii([1.2])
            .with_labels(["C"]),
    )?;
    rec.log_static(
        condyle_path(root, CondylePart::InitialContact),
        &rerun::Points2D::update_fields()
            .with_colors([colour(style::INITIAL_CONTACT)])
            .with_radii([0.9])
            .with_labels(["Ci"]),
    )?;
    Ok(())
}

/// Logs a chunk of condyle poses: the femur's transform, the contact point and Ci.
pub(super) fn log_condyle_rows(
    rec: &RecordingStream,
    root: &str,
    tl: &Timelines,
    samples: &[ContactSample],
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
        &condyle_path(root, CondylePart::Femur),
        tl,
        rerun::Transform3D::update_fields()
            .with_many_translation(translations)
            .with_many_rotation_axis_angle(rotations)
            .columns_of_unit_batches()?,
    )?;
    send_rows(
        rec,
        &condyle_path(root, CondylePart::Contact),
        tl,
        rerun::Points2D::update_fields()
            .with_positions(samples.iter().map(|c| super::vec2(c.contact)))
            .columns_of_unit_batches()?,
    )?;
    send_rows(
        rec,
        &condyle_path(root, CondylePart::InitialContact),
        tl,
        rerun::Points2D::update_fields()
            .with_positions(samples.iter().map(|c| super::vec2(c.initial_contact)))
            .columns_of_unit_batches()?,
    )?;
    Ok(())
}

/// The static part of one knee's leg scene: the thigh, and the styling of the moving parts.
fn log_leg_static(rec: &RecordingStream, model: &Model, case: KneeCase) -> anyhow::Result<()> {
    bp::flip_y(rec, &leg_root(SCENE, case))?;
    let exo = colour(style::case_colour(case, true));
    let leg = colour(style::LEG);
    for part in LegPart::ALL {
        let path = leg_path(SCENE, case, part);
        match part {
            LegPart::Thigh => rec.log_static(
                path,
                &rerun::LineStrips2D::new([[super::vec2(model.dyads[case].a), glam::Vec2::ZERO]])
                    .with_colors([leg])
                    .with_radii([0.012])
                    .with_labels(["thigh"]),
            )?,
            LegPart::Calf => rec.log_static(
                path,
                &rerun::LineStrips2D::update_fields()
                    .with_colors([leg])
                    .with_radii([0.010]),
            )?,
            LegPart::Mass => rec.log_static(
                path,
                &rerun::Points2D::update_fields()
                    .with_colors([leg])
                    .with_radii([0.018])
                    .with_labels(["O"]),
            )?,
            // Logged at the end, from the samples shown.
            LegPart::Path => {}
            LegPart::ExoUpper | LegPart::ExoLower => rec.log_static(
                path,
                &rerun::LineStrips2D::update_fields()
                    .with_colors([exo])
                    .with_radii([0.006]),
            )?,
            LegPart::ExoKnee => rec.log_static(
                path,
                &rerun::Points2D::update_fields()
                    .with_colors([exo])
                    .with_radii([0.010])
                    .with_labels(["K"]),
            )?,
        }
    }
    Ok(())
}

/// One knee's moving scene parts for the samples shown.
fn log_leg_rows(
    rec: &RecordingStream,
    model: &Model,
    case: KneeCase,
    tl: &Timelines,
    samples: &[&FlexionSample],
) -> anyhow::Result<()> {
    let p = super::vec2;
    let a = model.dyads[case].a;
    for part in LegPart::ALL {
        let path = leg_path(SCENE, case, part);
        let cs = samples.iter().map(|s| s.case(case));
        let columns = match part {
            LegPart::Thigh | LegPart::Path => continue,
            LegPart::Calf => rerun::LineStrips2D::new(cs.map(|c| [glam::Vec2::ZERO, p(c.knee.o)]))
                .columns_of_unit_batches()?
                .collect::<Vec<_>>(),
            LegPart::Mass => rerun::Points2D::update_fields()
                .with_positions(cs.map(|c| p(c.knee.o)))
                .columns_of_unit_batches()?
                .collect::<Vec<_>>(),
            LegPart::ExoUpper => rerun::LineStrips2D::new(cs.map(|c| [p(a), p(c.dyad.k)]))
                .columns_of_unit_batches()?
                .collect::<Vec<_>>(),
            LegPart::ExoLower => {
                rerun::LineStrips2D::new(cs.map(|c| [p(c.dyad.k), p(c.dyad.lower_end)]))
                    .columns_of_unit_batches()?
                    .collect::<Vec<_>>()
            }
            LegPart::ExoKnee => rerun::Points2D::update_fields()
                .with_positions(cs.map(|c| p(c.dyad.k)))
                .columns_of_unit_batches()?
                .collect::<Vec<_>>(),
        };
        send_rows(rec, &path, tl, columns)?;
    }
    Ok(())
}

/// Writes `flexion.rrd` from the run's chunks: series at every sample, scenes at the scene
/// rate, and at the end the path of O and the blueprint.
pub struct FlexionWriter<'a> {
    out: &'a Out,
    model: &'a Model,
    series: Vec<Series>,
    stride: usize,
    /// The samples shown in the scenes (for the path of O and the plots' initial ranges).
    shown: Vec<FlexionSample>,
}

impl<'a> FlexionWriter<'a> {
    /// Logs the parameters, the series' styles and the static scene parts.
    pub fn new(out: &'a Out, model: &'a Model, snapshots: &[Snapshot]) -> anyhow::Result<Self> {
        let rec = &out.rec;
        super::log_parameters(
            rec,
            model,
            "flexion.rrd, trapezoidal flexion (Secs. 2, 4-6)",
        )?;
        let series = paper_series();
        for s in &series {
            style_series(rec, &s.path, &s.name, s.colour, s.width)?;
        }
        for c in KneeCase::ALL {
            log_leg_static(rec, model, c)?;
        }
        log_condyle_static(
            rec,
            CONDYLE,
            &model.condyle,
            snapshots,
            style::model_colour(crate::contact::PaperModel::Model3),
        )?;
        Ok(Self {
            out,
            model,
            series,
            stride: crate::run::scene_stride(model),
            shown: Vec::new(),
        })
    }

    fn chunk(&mut self, chunk: &[FlexionSample]) -> anyhow::Result<()> {
        let tl = Timelines::from_samples(chunk.iter().map(|s| (s.motion.t, s.motion.theta)));
        for s in &self.series {
            let values: Vec<Option<f64>> = chunk.iter().map(|x| (s.get)(x)).collect();
            self.out.series(&s.path, &tl, &values)?;
        }
        let last = self.model.grid.len() - 1;
        let scene: Vec<&FlexionSample> = chunk
            .iter()
            .filter(|s| s.index % self.stride == 0 || s.index == last)
            .collect();
        let tl = Timelines::from_samples(scene.iter().map(|s| (s.motion.t, s.motion.theta)));
        for c in KneeCase::ALL {
            log_leg_rows(&self.out.rec, self.model, c, &tl, &scene)?;
        }
        let condyle: Vec<ContactSample> = scene.iter().filter_map(|s| s.condyle).collect();
        if condyle.len() == scene.len() {
            log_condyle_rows(&self.out.rec, CONDYLE, &tl, &condyle)?;
        }
        self.shown.extend(scene.into_iter().copied());
        Ok(())
    }

    fn end(&mut self) -> anyhow::Result<()> {
        let rec = &self.out.rec;
        for c in KneeCase::ALL {
            let path: Vec<Vector2<f64>> = self.shown.iter().map(|s| s.case(c).knee.o).collect();
            rec.log_static(
                leg_path(SCENE, c, LegPart::Path),
                &rerun::LineStrips2D::new([strip(&path)])
                    .with_colors([colour(style::case_colour(c, false))])
                    .with_radii([0.003]),
            )?;
        }
        let layout = layout(self.model, &self.series, &self.shown);
        bp::send(rec, super::APP_ID, 0x01, &layout, super::timeline::TIME)
    }
}

impl Exporter<[FlexionSample]> for FlexionWriter<'_> {
    fn export(&mut self, chunk: &[FlexionSample]) -> Result<(), RunError> {
        self.chunk(chunk)
            .map_err(|e| self.out.error(format!("{e:#}")))
    }

    fn finish(&mut self) -> Result<(), RunError> {
        self.end().map_err(|e| self.out.error(format!("{e:#}")))
    }
}

/// A time-series view of the series of one plot, listed by path; `robust` also sets the
/// initial Y range from the values shown (singular spikes near θ = 0 run off the top).
fn plot_view(series: &[Series], title: &str, plot: Plot, robust: Option<&[FlexionSample]>) -> Node {
    let of_plot: Vec<&Series> = series.iter().filter(|s| s.plot == plot).collect();
    let paths: Vec<&str> = of_plot.iter().map(|s| s.path.as_str()).collect();
    let view = bp::time_series(title, &paths);
    match robust {
        Some(shown) => {
            let mut v: Vec<f64> = of_plot
                .iter()
                .flat_map(|s| shown.iter().filter_map(|x| (s.get)(x)))
                .collect();
            view.y_range_from(robust_range(&mut v))
        }
        None => view,
    }
}

/// The blueprint: the leg scenes for BJK and PJ and the condyle side by side over tabs of
/// plots laid out like the paper's figures.
fn layout(model: &Model, series: &[Series], shown: &[FlexionSample]) -> Node {
    let reach = model.dyads.bjk.l1 + model.dyads.bjk.l2 + 0.05;
    let leg_bounds = [-0.45, 0.35, -reach.min(0.75), 0.25];
    let x0 = model.contact.initial_contact_x_mm;
    let condyle_bounds = [x0 - 75.0, x0 + 55.0, -45.0, 75.0];
    let leg = |c: KneeCase| {
        bp::spatial2d(
            &format!("{}: leg and exoskeleton (Fig. 6)", c.label()),
            SCENE,
        )
        .contents(&[&subtree(&leg_root("$origin", c))])
        .bounds_y_up(leg_bounds)
    };
    let plot = |title: &str, p: Plot| plot_view(series, title, p, None);
    let loads = ["Fig. 7a: f_r [N]", "Fig. 7b: f_θ [N]", "Fig. 7c: τ_a [N·m]"];
    let radial = ["Fig. 5: r [mm]", "Fig. 5: ṙ [mm/s]", "Fig. 5: r̈ [mm/s²]"];
    bp::vertical(vec![
        bp::horizontal(vec![
            leg(KneeCase::Bjk),
            leg(KneeCase::Pj),
            bp::spatial2d("Model 3 condyle at θ(t) (Fig. 4a)", SCENE)
                .contents(&[&subtree(&CONDYLE.replacen(SCENE, "$origin", 1))])
                .bounds_y_up(condyle_bounds),
        ]),
        bp::tabs(vec![
            bp::horizontal(
                (0..crate::dynamics::LOAD_COMPONENTS.len())
                    .map(|j| plot_view(series, loads[j], Plot::Load(j), Some(shown)))
                    .collect(),
            )
            .named("Fig. 7 knee loads"),
            bp::horizontal((0..3).map(|j| plot(radial[j], Plot::Radial(j))).collect())
                .named("Fig. 5 r(θ)"),
            bp::horizontal(vec![
                plot("θ [deg]", Plot::Theta),
                plot("θ̇ [deg/s]", Plot::Omega),
                plot("θ̈ [deg/s²]", Plot::Alpha),
                plot("Model 3 v_roll, v_slide [mm/s]", Plot::ContactSpeeds),
            ])
            .named("trajectory and contact"),
            bp::horizontal(vec![
                plot("dyad bend [deg]", Plot::Bend),
                plot("condition number", Plot::Condition),
                plot("Newton–Euler residual [N]", Plot::NewtonEulerResidual),
                plot("power residual [W]", Plot::PowerResidual),
                bp::text("parameters", PARAMETERS),
            ])
            .named("dyad and self-checks"),
        ])
        .active(0),
    ])
    .shares(&[0.5, 0.5])
}
