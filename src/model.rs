//! The immutable model of a run (the `mjModel`): [`Params`] validated and converted to SI once.

use nalgebra::Vector2;

use crate::contact::{self, ContactModel};
use crate::dynamics::Calf;
use crate::error::InputError;
use crate::exoskeleton::{Bar, Dyad};
use crate::knee::{BioJointKnee, Chebyshev, Knee, KneeModel, PinJointKnee, Polynomial, RFunction};
use crate::params::{Params, RSource};
use crate::trajectory::{TimeGrid, TrapezoidalProfile};

/// The two knee models compared throughout (index order of every per-case array).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum KneeCase {
    Bjk,
    Pj,
}

impl KneeCase {
    pub const ALL: [KneeCase; 2] = [KneeCase::Bjk, KneeCase::Pj];

    /// Entity-path and column name.
    pub fn key(self) -> &'static str {
        match self {
            Self::Bjk => "bjk",
            Self::Pj => "pj",
        }
    }

    /// Display name.
    pub fn label(self) -> &'static str {
        match self {
            Self::Bjk => "BJK",
            Self::Pj => "PJ",
        }
    }
}

/// The error for a posture the dyad cannot reach.
pub fn unreachable(
    dyad: &Dyad,
    case: KneeCase,
    m: &crate::trajectory::Motion,
    u: crate::exoskeleton::Unreachable,
) -> InputError {
    InputError::Unreachable {
        posture: format!(
            "θ = {:.3}° (t = {:.4} s) with the {} knee",
            m.theta.to_degrees(),
            m.t,
            case.label()
        ),
        ao_m: u.ao,
        l1_m: dyad.l1,
        l2_m: dyad.l2,
        min_m: u.min,
        max_m: u.max,
    }
}

/// The most samples a run may have.
pub const MAX_SAMPLES: usize = 100_000_000;

/// Number of Chebyshev nodes for the derived r(θ).
const DERIVED_R_NODES: usize = 48;

/// A validated run.
#[derive(Debug, Clone)]
pub struct Model {
    pub params: Params,
    pub profile: TrapezoidalProfile,
    pub grid: TimeGrid,
    pub calf: Calf,
    /// [BJK, PJ].
    pub knees: [Knee; 2],
    /// Fitted dyad per knee (L₂ = that knee's r(θ_align)).
    pub dyads: [Dyad; 2],
    pub theta_align: f64,
    /// Model 3, which drives the condyle scene and the derived r(θ).
    pub condyle: ContactModel,
}

/// A number as users write it: `20`, `0.5`, and `1e-20` rather than forty zeros.
pub fn fmt_num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && (v.abs() < 1e-4 || v.abs() >= 1e15) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn range_err(field: &str, value: f64, allowed: impl Into<String>) -> InputError {
    InputError::OutOfRange {
        field: field.to_owned(),
        value: fmt_num(value),
        allowed: allowed.into(),
    }
}

/// `Ok` when `ok` holds, else the named range error.
fn require(ok: bool, field: &str, value: f64, allowed: &str) -> Result<(), InputError> {
    if ok {
        Ok(())
    } else {
        Err(range_err(field, value, allowed))
    }
}

/// Rejects NaN and ±inf anywhere in the parameters (TOML allows both).
fn check_finite(table: &toml::Table, prefix: &str) -> Result<(), InputError> {
    for (k, v) in table {
        let path = crate::params::join_key(prefix, k);
        match v {
            toml::Value::Float(f) if !f.is_finite() => {
                return Err(range_err(&path, *f, "a finite number"));
            }
            toml::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    if let toml::Value::Float(f) = x
                        && !f.is_finite()
                    {
                        return Err(range_err(&format!("{path}[{i}]"), *f, "finite numbers"));
                    }
                }
            }
            toml::Value::Table(t) => check_finite(t, &path)?,
            _ => {}
        }
    }
    Ok(())
}

impl Params {
    /// Checks every field against its allowed range, before any work starts.
    pub fn validate(&self) -> Result<(), InputError> {
        check_finite(&self.to_table(), "")?;
        let t = &self.trajectory;
        require(
            (-90.0..180.0).contains(&t.theta_start_deg),
            "trajectory.theta_start_deg",
            t.theta_start_deg,
            "-90 to 180, below theta_end_deg",
        )?;
        require(
            t.theta_end_deg > t.theta_start_deg && t.theta_end_deg <= 180.0,
            "trajectory.theta_end_deg",
            t.theta_end_deg,
            &format!(
                "above theta_start_deg = {} and at most 180",
                t.theta_start_deg
            ),
        )?;
        require(t.t_acc_s > 0.0, "trajectory.t_acc_s", t.t_acc_s, "> 0")?;
        require(
            t.t_cruise_s >= 0.0,
            "trajectory.t_cruise_s",
            t.t_cruise_s,
            ">= 0",
        )?;
        require(t.t_dec_s > 0.0, "trajectory.t_dec_s", t.t_dec_s, "> 0")?;
        let duration = t.t_acc_s + t.t_cruise_s + t.t_dec_s;
        require(
            t.dt_s > 0.0 && t.dt_s <= duration,
            "trajectory.dt_s",
            t.dt_s,
            &format!("> 0 and at most the duration {duration} s"),
        )?;
        let samples = TimeGrid::new(duration, t.dt_s).len();
        require(
            samples <= MAX_SAMPLES,
            "trajectory.dt_s",
            t.dt_s,
            &format!(
                ">= {:.4e} s: it gives {samples} samples, more than the {MAX_SAMPLES} a run may have \
                 (about 0.5 µs of work and 600 bytes of recording per sample; that many would \
                 need about {:.0} MiB)",
                duration / (MAX_SAMPLES - 1) as f64 * (1.0 + 1e-9),
                samples as f64 * 600.0 / (1u64 << 20) as f64
            ),
        )?;
        let l = &self.leg;
        require(
            l.lower_leg_mass_kg > 0.0,
            "leg.lower_leg_mass_kg",
            l.lower_leg_mass_kg,
            "> 0",
        )?;
        require(
            l.foot_mass_kg >= 0.0,
            "leg.foot_mass_kg",
            l.foot_mass_kg,
            ">= 0",
        )?;
        require(l.j_o_kg_m2 >= 0.0, "leg.j_o_kg_m2", l.j_o_kg_m2, ">= 0")?;
        require(
            l.gravity_m_s2 >= 0.0,
            "leg.gravity_m_s2",
            l.gravity_m_s2,
            ">= 0",
        )?;
        check_coeffs("knee.eq8_mm", &self.knee.eq8_mm)?;
        if let Some(r) = self.knee.r_pj_mm {
            require(r > 0.0, "knee.r_pj_mm", r, "> 0")?;
        }
        let e = &self.exo;
        require(
            e.eta_kg_per_m >= 0.0,
            "exo.eta_kg_per_m",
            e.eta_kg_per_m,
            ">= 0",
        )?;
        require(
            e.upper_link_length_m > 0.0,
            "exo.upper_link_length_m",
            e.upper_link_length_m,
            "> 0",
        )?;
        require(
            e.lower_link_length_m > 0.0,
            "exo.lower_link_length_m",
            e.lower_link_length_m,
            "> 0",
        )?;
        require(
            e.singular_condition > 1.0,
            "exo.singular_condition",
            e.singular_condition,
            "> 1",
        )?;
        if let Some(a) = e.theta_align_deg {
            require(
                a >= t.theta_start_deg && a <= t.theta_end_deg,
                "exo.theta_align_deg",
                a,
                &format!(
                    "within the trajectory, {} to {}",
                    t.theta_start_deg, t.theta_end_deg
                ),
            )?;
        }
        let c = &self.contact;
        require(
            c.omega_rad_s > 0.0,
            "contact.omega_rad_s",
            c.omega_rad_s,
            "> 0",
        )?;
        require(
            (-90.0..=0.0).contains(&c.theta_min_deg),
            "contact.theta_min_deg",
            c.theta_min_deg,
            "-90 to 0",
        )?;
        require(
            c.theta_max_deg > 0.0 && c.theta_max_deg <= 180.0,
            "contact.theta_max_deg",
            c.theta_max_deg,
            "above 0, at most 180",
        )?;
        require(
            (0.001..=15.0).contains(&c.step_deg),
            "contact.step_deg",
            c.step_deg,
            "0.001 to 15",
        )?;
        require(
            c.snapshot_every_deg >= 1.0,
            "contact.snapshot_every_deg",
            c.snapshot_every_deg,
            ">= 1",
        )?;
        require(c.r0_mm > 0.0, "contact.r0_mm", c.r0_mm, "> 0")?;
        let m1 = &c.model1;
        require(
            m1.extension_radius_mm > 0.0,
            "contact.model1.extension_radius_mm",
            m1.extension_radius_mm,
            "> 0",
        )?;
        require(
            m1.flexion_radius_mm > 0.0,
            "contact.model1.flexion_radius_mm",
            m1.flexion_radius_mm,
            "> 0",
        )?;
        require(
            m1.switch_deg >= c.theta_min_deg && m1.switch_deg <= c.theta_max_deg,
            "contact.model1.switch_deg",
            m1.switch_deg,
            &format!("{} to {}", c.theta_min_deg, c.theta_max_deg),
        )?;
        require(
            m1.roll_slide_ratio > 0.0,
            "contact.model1.roll_slide_ratio",
            m1.roll_slide_ratio,
            "> 0",
        )?;
        check_ellipse(
            "contact.model2.major_mm",
            c.model2.major_mm,
            "contact.model2.minor_mm",
            c.model2.minor_mm,
        )?;
        let m3 = &c.model3;
        check_ellipse(
            "contact.model3.femur_major_mm",
            m3.femur_major_mm,
            "contact.model3.femur_minor_mm",
            m3.femur_minor_mm,
        )?;
        check_ellipse(
            "contact.model3.tibia_major_mm",
            m3.tibia_major_mm,
            "contact.model3.tibia_minor_mm",
            m3.tibia_minor_mm,
        )?;
        check_coeffs("contact.model3.eq7_roll", &m3.eq7_roll)?;
        check_coeffs("contact.model3.eq7_slide", &m3.eq7_slide)?;
        let roll_d = Polynomial::new(m3.eq7_roll.clone()).derivative();
        let lo = c.theta_min_deg.min(t.theta_start_deg).to_radians();
        let hi = c.theta_max_deg.max(t.theta_end_deg).to_radians();
        let signs: Vec<f64> = (0..=2000)
            .map(|i| roll_d.value(lo + (hi - lo) * i as f64 / 2000.0))
            .collect();
        if signs.contains(&0.0) || signs.windows(2).any(|w| w[0].signum() != w[1].signum()) {
            return Err(InputError::OutOfRange {
                field: "contact.model3.eq7_roll".into(),
                value: format!("{:?}", m3.eq7_roll),
                allowed: format!(
                    "coefficients whose θ-derivative keeps one sign on {:.1}° to {:.1}° (λ = 1 + s′_slide/s′_roll)",
                    lo.to_degrees(),
                    hi.to_degrees()
                ),
            });
        }
        let s = &self.eta_sweep;
        require(
            s.eta_min_kg_per_m >= 0.0,
            "eta_sweep.eta_min_kg_per_m",
            s.eta_min_kg_per_m,
            ">= 0",
        )?;
        require(
            s.eta_max_kg_per_m >= s.eta_min_kg_per_m,
            "eta_sweep.eta_max_kg_per_m",
            s.eta_max_kg_per_m,
            &format!(">= eta_min_kg_per_m = {}", s.eta_min_kg_per_m),
        )?;
        require(
            s.eta_step_kg_per_m >= 0.001
                && ((s.eta_max_kg_per_m - s.eta_min_kg_per_m) / s.eta_step_kg_per_m + 1e-9).floor()
                    + 1.0
                    <= 1000.0,
            "eta_sweep.eta_step_kg_per_m",
            s.eta_step_kg_per_m,
            ">= 0.001 (the entity names resolve 1 g/m), at most 1000 runs",
        )?;
        let r = &self.recording;
        require(
            r.scene_dt_s > 0.0,
            "recording.scene_dt_s",
            r.scene_dt_s,
            "> 0",
        )?;
        require(
            r.max_output_mib > 0.0,
            "recording.max_output_mib",
            r.max_output_mib,
            "> 0",
        )?;
        Ok(())
    }
}

fn check_coeffs(field: &str, c: &[f64]) -> Result<(), InputError> {
    if c.is_empty() || c.len() > 8 {
        return Err(InputError::OutOfRange {
            field: field.to_owned(),
            value: format!("{c:?}"),
            allowed: "1 to 8 finite numbers".into(),
        });
    }
    Ok(())
}

fn check_ellipse(major_f: &str, major: f64, minor_f: &str, minor: f64) -> Result<(), InputError> {
    require(major > 0.0, major_f, major, "> 0")?;
    require(minor > 0.0, minor_f, minor, "> 0")?;
    require(
        minor <= major,
        minor_f,
        minor,
        &format!("> 0 and at most {major_f} = {major}"),
    )
}

/// Model 3's contact kinematics must reach the trajectory's and the contact scenario's end
/// angles: beyond some angle the sliding law stops the contact (κ_A + λκ_B → 0).
fn check_condyle(condyle: &ContactModel, p: &Params) -> Result<(), InputError> {
    let s0 = condyle.initial_state();
    let (lambda, _) = condyle.law.lambda(0.0);
    let k0 = condyle.femur.curvature(s0.u_femur) + lambda * condyle.tibia.curvature(s0.u_tibia);
    if k0.is_nan() || k0 <= 0.0 {
        return Err(InputError::OutOfRange {
            field: "contact.model3.eq7_slide".into(),
            value: format!("{:?}", p.contact.model3.eq7_slide),
            allowed: format!(
                "coefficients whose sliding law λ = 1 + s′_slide/s′_roll lets the contact move at \
                 θ = 0 (here λ(0) = {lambda:.3} gives κ_A + λκ_B = {k0:.3e} ≤ 0)"
            ),
        });
    }
    let ends = [
        ("trajectory.theta_start_deg", p.trajectory.theta_start_deg),
        ("trajectory.theta_end_deg", p.trajectory.theta_end_deg),
        ("contact.theta_min_deg", p.contact.theta_min_deg),
        ("contact.theta_max_deg", p.contact.theta_max_deg),
    ];
    for (field, deg) in ends {
        condyle
            .solve(&[deg.to_radians()])
            .map_err(|e| InputError::OutOfRange {
                field: field.to_owned(),
                value: fmt_num(deg),
                allowed: format!(
                    "an angle Model 3's contact kinematics reach from 0° with contact.model3's \
                 geometry and Eq. 7 sliding law ({e})"
                ),
            })?;
    }
    Ok(())
}

/// Fits Model 3's |Ci − O| on [lo, hi] as a Chebyshev series [m].
pub fn derived_r(
    condyle: &ContactModel,
    lo: f64,
    hi: f64,
) -> Result<RFunction, contact::ContactError> {
    let nodes = Chebyshev::nodes(lo, hi, DERIVED_R_NODES);
    let states = condyle.solve(&nodes)?;
    let values: Vec<f64> = states
        .iter()
        .map(|s| {
            condyle
                .derived_radial(s)
                .expect("Model 3 has a calf centre")
                .r
                * 1e-3
        })
        .collect();
    Ok(RFunction::Chebyshev(Chebyshev::from_node_values(
        lo, hi, &values,
    )))
}

impl Model {
    /// Validates the parameters and builds the model.
    pub fn new(params: Params) -> Result<Self, InputError> {
        params.validate()?;
        Self::build(params)
    }

    /// Builds an already validated model; only the geometry checks remain.
    fn build(params: Params) -> Result<Self, InputError> {
        let t = &params.trajectory;
        let profile = TrapezoidalProfile {
            theta_start: t.theta_start_deg.to_radians(),
            theta_end: t.theta_end_deg.to_radians(),
            t_acc: t.t_acc_s,
            t_cruise: t.t_cruise_s,
            t_dec: t.t_dec_s,
        };
        let grid = TimeGrid::new(profile.duration(), t.dt_s);
        let calf = Calf {
            mass: params.leg.lower_leg_mass_kg + params.leg.foot_mass_kg,
            j_o: params.leg.j_o_kg_m2,
            gravity: params.leg.gravity_m_s2,
        };
        let condyle = contact::model3(&params.contact);
        check_condyle(&condyle, &params)?;
        let bjk = match params.knee.r_source {
            RSource::Eq8 => BioJointKnee::eq8(&params.knee.eq8_mm),
            RSource::Model3 => BioJointKnee {
                r: derived_r(&condyle, profile.theta_start, profile.theta_end).map_err(|e| {
                    InputError::BadValue {
                        field: "knee.r_source".into(),
                        value: "\"model3\"".into(),
                        allowed: format!("\"eq8\" (Model 3 fails here: {e})"),
                    }
                })?,
            },
        };
        let theta_align = params
            .exo
            .theta_align_deg
            .unwrap_or(t.theta_start_deg)
            .to_radians();
        let r_align = bjk.radial(theta_align).r;
        let r_pj = params.knee.r_pj_mm.map_or(r_align, |r| r * 1e-3);
        let knees = [Knee::Bjk(bjk), Knee::Pj(PinJointKnee { r: r_pj })];
        let e = &params.exo;
        let dyads = [0, 1].map(|i| {
            let l2 = knees[i].radial(theta_align).r;
            Dyad {
                a: Vector2::new(-e.upper_link_length_m, 0.0),
                l1: e.upper_link_length_m,
                l2,
                upper: Bar::uniform(e.upper_link_length_m, e.eta_kg_per_m),
                lower: Bar::uniform(e.lower_link_length_m, e.eta_kg_per_m),
                gravity: Vector2::new(0.0, -calf.gravity),
                assembly: e.assembly,
                singular_condition: e.singular_condition,
            }
        });
        let model = Self {
            params,
            profile,
            grid,
            calf,
            knees,
            dyads,
            theta_align,
            condyle,
        };
        model.check_geometry()?;
        Ok(model)
    }

    /// r > 0 everywhere, the lower link reaches O, and the dyad reaches O at every sample.
    fn check_geometry(&self) -> Result<(), InputError> {
        for (case, (knee, dyad)) in KneeCase::ALL.iter().zip(self.knees.iter().zip(&self.dyads)) {
            require(
                dyad.l2 <= self.params.exo.lower_link_length_m,
                "exo.lower_link_length_m",
                self.params.exo.lower_link_length_m,
                &format!(
                    ">= |KO| = L2 = {:.6} m ({} r at theta_align): the lower link must reach O",
                    dyad.l2,
                    case.label()
                ),
            )?;
            for i in 0..self.grid.len() {
                let m = self.profile.at(self.grid.time(i));
                let r = knee.radial(m.theta).r;
                if r.is_nan() || r <= 0.0 {
                    return Err(range_err(
                        match (case, self.params.knee.r_source) {
                            (KneeCase::Bjk, RSource::Eq8) => "knee.eq8_mm",
                            (KneeCase::Bjk, RSource::Model3) => "knee.r_source",
                            (KneeCase::Pj, _) => "knee.r_pj_mm",
                        },
                        r * 1e3,
                        format!(
                            "r(θ) > 0 on the trajectory (r = {:.3} mm at θ = {:.3}°)",
                            r * 1e3,
                            m.theta.to_degrees()
                        ),
                    ));
                }
                dyad.reach(r * crate::knee::e_r(m.theta))
                    .map_err(|u| unreachable(dyad, *case, &m, u))?;
            }
        }
        Ok(())
    }
}
