//! The per-sample scalar series of a flexion run, from one table: entity path (the recordings'
//! and the Python package's key), display name and appearance, unit, the plot it belongs to, and
//! how to read it from a [`FlexionSample`]. The recordings log them, the Python package returns
//! them as arrays; neither lists a path of its own.

use crate::knee::KneeCase;
use crate::model::Model;
use crate::run::FlexionSample;
use crate::style::{self, Rgb};

/// How a series reads its value from a sample (None: missing there).
pub type Getter = Box<dyn Fn(&FlexionSample) -> Option<f64>>;

/// The plot a series is shown in: the blueprint builds every time-series view from the series
/// tagged with its plot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plot {
    Theta,
    Omega,
    Alpha,
    /// r, ṙ, r̈ (Fig. 5).
    Radial(usize),
    /// f_r, f_θ, τ_a (Fig. 7a–c), by the index of [`LOADS`].
    Load(usize),
    Bend,
    Condition,
    NewtonEulerResidual,
    PowerResidual,
    ContactSpeeds,
    /// ψ, ψ̇, ψ̈ of a measured motion.
    Thigh,
    /// 1 in stance, 0 in swing.
    Stance,
}

/// A scalar series: entity path, display name, colour, width, unit, plot and how to read it.
pub struct Series {
    pub path: String,
    pub name: String,
    pub colour: Rgb,
    pub width: f32,
    pub unit: &'static str,
    pub plot: Plot,
    pub get: Getter,
}

/// Appearance of a series: display name, colour, line width.
pub struct Look(pub String, pub Rgb, pub f32);

pub fn series(
    path: String,
    Look(name, colour, width): Look,
    unit: &'static str,
    plot: Plot,
    get: impl Fn(&FlexionSample) -> Option<f64> + 'static,
) -> Series {
    Series {
        path,
        name,
        colour,
        width,
        unit,
        plot,
        get: Box::new(get),
    }
}

use crate::dynamics::LOAD_COMPONENTS as LOADS;

/// A measured motion's extra series: ψ, ψ̇, ψ̈ [deg, deg/s, deg/s²] and stance (1 in stance, 0
/// in swing; only with ground reactions).
fn motion_series(model: &Model) -> Vec<Series> {
    type MotionGet = fn(&crate::trajectory::Motion) -> f64;
    let thigh: [(&str, &str, &str, MotionGet); 3] = [
        ("psi", "ψ", "deg", |m| m.psi),
        ("psi_dot", "ψ̇", "deg/s", |m| m.psi_dot),
        ("psi_ddot", "ψ̈", "deg/s²", |m| m.psi_ddot),
    ];
    let mut v: Vec<Series> = thigh
        .into_iter()
        .map(|(name, symbol, unit, get)| {
            series(
                format!("trajectory/{name}"),
                Look(symbol.into(), style::THIGH, 2.0),
                unit,
                Plot::Thigh,
                move |s| Some(get(&s.motion).to_degrees()),
            )
        })
        .collect();
    if model.motion.measured().is_some_and(|m| m.stance.is_some()) {
        v.push(series(
            "motion/stance".into(),
            Look("stance".into(), style::STANCE, 2.0),
            "1",
            Plot::Stance,
            |s| s.stance.map(|b| if b { 1.0 } else { 0.0 }),
        ));
    }
    v
}

/// Every scalar series of a run of `model`, in logging order: the paper's set, plus the thigh
/// angle and the stance indicator for a measured motion.
pub fn flexion_series(model: &Model) -> Vec<Series> {
    let mut v = paper_series();
    if model.motion.measured().is_some() {
        v.extend(motion_series(model));
    }
    v
}

/// The series of `flexion.rrd` (the trapezoid).
pub fn paper_series() -> Vec<Series> {
    type MotionGet = fn(&crate::trajectory::Motion) -> f64;
    let trajectory: [(&str, &str, &str, Plot, MotionGet); 3] = [
        ("theta", "θ", "deg", Plot::Theta, |m| m.theta),
        ("omega", "θ̇", "deg/s", Plot::Omega, |m| m.omega),
        ("alpha", "θ̈", "deg/s²", Plot::Alpha, |m| m.alpha),
    ];
    let mut v: Vec<Series> = trajectory
        .into_iter()
        .map(|(name, symbol, unit, plot, get)| {
            series(
                format!("trajectory/{name}"),
                Look(symbol.into(), style::TRAJECTORY, 2.0),
                unit,
                plot,
                move |s| Some(get(&s.motion).to_degrees()),
            )
        })
        .collect();
    // r, ṙ, r̈ of each knee, logged in mm (Fig. 5).
    type KneeGet = fn(&crate::knee::KneeState) -> f64;
    let knee: [(&str, &str, &str, KneeGet); 3] = [
        ("r", "r", "mm", |k| k.r),
        ("r_dot", "ṙ", "mm/s", |k| k.r_dot),
        ("r_ddot", "r̈", "mm/s²", |k| k.r_ddot),
    ];
    for c in KneeCase::ALL {
        let (k, col) = (c.key(), style::case_colour(c, true));
        for (j, (name, symbol, unit, get)) in knee.into_iter().enumerate() {
            v.push(series(
                format!("knee/{k}/{name}"),
                Look(format!("{} {symbol}", c.label()), col, 2.0),
                unit,
                Plot::Radial(j),
                move |s| Some(get(&s.case(c).knee) * 1e3),
            ));
        }
    }
    for (j, (name, unit, get)) in LOADS.into_iter().enumerate() {
        for c in KneeCase::ALL {
            for exo in [true, false] {
                let path = format!(
                    "forces/{name}/{}/{}",
                    c.key(),
                    if exo { "exo" } else { "no_exo" }
                );
                let look = Look(
                    style::case_name(c, exo),
                    style::case_colour(c, exo),
                    style::case_width(exo),
                );
                v.push(series(path, look, unit, Plot::Load(j), move |s| {
                    // The model has no foot contact: no loads in stance (MOTION.md §5).
                    if s.stance == Some(true) {
                        return None;
                    }
                    let cs = s.case(c);
                    if exo {
                        cs.exo.as_ref().ok().map(|e| get(&e.loads))
                    } else {
                        Some(get(&cs.no_exo))
                    }
                }));
            }
        }
    }
    for c in KneeCase::ALL {
        let (k, l, col) = (c.key(), c.label(), style::case_colour(c, true));
        v.push(series(
            format!("exo/{k}/bend_deg"),
            Look(format!("{l} bend"), col, 2.0),
            "deg",
            Plot::Bend,
            move |s| Some(s.case(c).dyad.bend().to_degrees()),
        ));
        v.push(series(
            format!("exo/{k}/condition"),
            Look(format!("{l} condition"), col, 2.0),
            "1",
            Plot::Condition,
            move |s| s.case(c).exo.as_ref().ok().map(|e| e.condition),
        ));
        v.push(series(
            format!("diagnostics/{k}/newton_euler_residual"),
            Look(format!("{l} Newton–Euler residual"), col, 1.5),
            "N",
            Plot::NewtonEulerResidual,
            move |s| {
                let e = s.case(c).exo.as_ref().ok()?;
                e.check.map(|k| k.residual[0].max(k.residual[1]))
            },
        ));
        v.push(series(
            format!("diagnostics/{k}/power_residual"),
            Look(format!("{l} power residual"), col, 1.5),
            "W",
            Plot::PowerResidual,
            move |s| {
                let e = s.case(c).exo.as_ref().ok()?;
                e.check.map(|k| k.power_residual)
            },
        ));
    }
    v.push(series(
        "contact/v_roll".into(),
        Look("v_roll".into(), style::ROLL, 2.0),
        "mm/s",
        Plot::ContactSpeeds,
        |s| s.condyle.map(|c| c.v_roll(s.motion.omega)),
    ));
    v.push(series(
        "contact/v_slide".into(),
        Look("v_slide".into(), style::SLIDE, 2.0),
        "mm/s",
        Plot::ContactSpeeds,
        |s| s.condyle.map(|c| c.v_slide(s.motion.omega)),
    ));
    v
}
