//! The immutable model of a run (the `mjModel`): [`Params`] validated and resolved to SI once.
//! [`Model::new`] is the only way to one; downstream code reads the model, never the raw
//! parameters.

use nalgebra::Vector2;

use crate::contact::{self, ContactError, ContactModel, ContactSample, Snapshot};
use crate::dynamics::Calf;
use crate::error::InputError;
use crate::exoskeleton::{Bar, Dyad};
use crate::knee::{
    BioJointKnee, Chebyshev, Knee, KneeCase, KneeModel, PerKnee, PinJointKnee, Polynomial,
    RFunction,
};
use crate::params::spec::fmt_num;
use crate::params::{Params, RSource};
use crate::trajectory::{Motion, TimeGrid, TrapezoidalProfile};

/// Number of Chebyshev nodes for the derived r(θ).
const DERIVED_R_NODES: usize = 48;

/// The contact-kinematics scenario of `contact.rrd` (Sec. 3.1), resolved.
#[derive(Debug, Clone)]
pub struct ContactScenario {
    /// Models 1–3 (MODEL.md §3).
    pub models: [ContactModel; 3],
    /// ω [rad/s].
    pub omega: f64,
    /// Output angles, θ_min to θ_max, both ends included [rad].
    pub thetas: Vec<f64>,
    /// Outline snapshot angles [rad].
    pub snapshots: Vec<f64>,
    /// Contact position at θ = 0 from the IPTC [mm].
    pub initial_contact_x_mm: f64,
    /// Eq. 8 in mm (θ in rad), beside the derived r(θ).
    pub eq8_mm: Polynomial,
}

/// Everything `contact.rrd` shows, computed.
#[derive(Debug, Clone)]
pub struct ContactResults {
    /// Per model, one sample per output angle.
    pub samples: [Vec<ContactSample>; 3],
    /// v_roll/v_slide per model and angle; None where undefined (see
    /// [`contact::roll_slide_ratios`]).
    pub ratios: [Vec<Option<f64>>; 3],
    /// Outline snapshots per model.
    pub snapshots: [Vec<Snapshot>; 3],
    /// r(θ) = |Ci − O| derived from Model 3 [mm].
    pub derived_r_mm: Vec<f64>,
    /// Eq. 8 at the same angles [mm].
    pub eq8_mm: Vec<f64>,
    /// Eq. 7a, 7b beside Model 3 (s_roll, s_slide) [mm].
    pub eq7_mm: Vec<(f64, f64)>,
}

impl ContactScenario {
    /// Samples of one model on the output grid.
    pub fn run(&self, i: usize) -> Result<Vec<ContactSample>, InputError> {
        let m = &self.models[i];
        Ok(m.solve(&self.thetas)
            .map_err(|e| contact_input_error(i, e))?
            .iter()
            .map(|s| m.sample(s))
            .collect())
    }

    /// All three models on the output grid, with the derived quantities.
    pub fn results(&self) -> Result<ContactResults, InputError> {
        let samples = [self.run(0)?, self.run(1)?, self.run(2)?];
        let snapshots = [0, 1, 2].map(|i| self.models[i].snapshots(&self.snapshots));
        let [s1, s2, s3] = snapshots;
        let snapshots = [
            s1.map_err(|e| contact_input_error(0, e))?,
            s2.map_err(|e| contact_input_error(1, e))?,
            s3.map_err(|e| contact_input_error(2, e))?,
        ];
        let m3 = &self.models[2];
        Ok(ContactResults {
            ratios: [0, 1, 2].map(|i| contact::roll_slide_ratios(&samples[i])),
            derived_r_mm: samples[2]
                .iter()
                .map(|s| m3.derived_radial(&s.state).expect("Model 3 has a calf centre").r)
                .collect(),
            eq8_mm: self.thetas.iter().map(|t| self.eq8_mm.value(*t)).collect(),
            eq7_mm: self
                .thetas
                .iter()
                .map(|t| m3.eq7_displacements(*t).expect("Model 3 has the Eq. 7 law"))
                .collect(),
            samples,
            snapshots,
        })
    }
}

/// Every key of contact model `n` (1 to 3), in SPEC order.
fn model_keys(n: usize) -> Vec<String> {
    let prefix = format!("contact.model{n}.");
    crate::params::SPEC
        .iter()
        .filter(|f| f.key.starts_with(&prefix))
        .map(|f| f.key.to_owned())
        .collect()
}

/// A contact-integration failure as an input error naming the model's keys.
pub fn contact_input_error(model_index: usize, e: ContactError) -> InputError {
    let model = model_keys(model_index + 1);
    let message = format!(
        "{}: the contact kinematics cannot be integrated over \
         contact.theta_min_deg..contact.theta_max_deg with this geometry ({e})",
        model.join(", ")
    );
    let mut keys = model;
    keys.extend([
        "contact.theta_min_deg".to_owned(),
        "contact.theta_max_deg".to_owned(),
    ]);
    InputError::Limit { keys, message }
}

/// What the recordings need besides the model's values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordingSettings {
    /// Scene poses at most this often [s].
    pub scene_dt: f64,
    /// The largest recording allowed [MiB].
    pub max_output_mib: f64,
}

/// A validated run.
#[derive(Debug, Clone)]
pub struct Model {
    params: Params,
    pub profile: TrapezoidalProfile,
    pub grid: TimeGrid,
    pub calf: Calf,
    pub knees: PerKnee<Knee>,
    /// Fitted dyad per knee (L₂ = that knee's r(θ_align)).
    pub dyads: PerKnee<Dyad>,
    /// θ_align [rad].
    pub theta_align: f64,
    /// Model 3, which drives the condyle scene and the derived r(θ).
    pub condyle: ContactModel,
    pub contact: ContactScenario,
    /// η of `eta_sweep.rrd` [kg/m].
    pub eta_sweep: Vec<f64>,
    pub recording: RecordingSettings,
}

/// The error for a posture the dyad cannot reach.
pub fn unreachable(
    dyad: &Dyad,
    case: KneeCase,
    m: &Motion,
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

/// Fits Model 3's |Ci − O| on [lo, hi] as a Chebyshev series [m].
pub fn derived_r(condyle: &ContactModel, lo: f64, hi: f64) -> Result<RFunction, ContactError> {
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
                 θ = 0 (here λ(0) = {lambda:.3} gives κ_A + λκ_B = {k0:.3e} ≤ 0 with {})",
                model_keys(3).join(", ")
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
                    "an angle Model 3's contact kinematics reach from 0° with its geometry and \
                     Eq. 7 sliding law ({}): {e}",
                    model_keys(3).join(", ")
                ),
            })?;
    }
    Ok(())
}

impl Model {
    /// Validates the parameters and builds the model: SI units, the knees, the fitted dyads,
    /// the contact models; then checks the geometry over the whole trajectory.
    pub fn new(params: Params) -> Result<Self, InputError> {
        params.validate()?;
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
        let cp = &params.contact;
        let condyle = contact::model3(cp);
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
        let knees = PerKnee {
            bjk: Knee::Bjk(bjk),
            pj: Knee::Pj(PinJointKnee { r: r_pj }),
        };
        let e = &params.exo;
        let dyads = knees.map(|_, knee| Dyad {
            a: Vector2::new(-e.upper_link_length_m, 0.0),
            l1: e.upper_link_length_m,
            l2: knee.radial(theta_align).r,
            upper: Bar::uniform(e.upper_link_length_m, e.eta_kg_per_m),
            lower: Bar::uniform(e.lower_link_length_m, e.eta_kg_per_m),
            eta: e.eta_kg_per_m,
            gravity: Vector2::new(0.0, -calf.gravity),
            assembly: e.assembly,
            singular_condition: e.singular_condition,
        });
        let contact = ContactScenario {
            models: contact::paper_models(cp),
            omega: cp.omega_rad_s,
            thetas: contact::theta_grid(cp),
            snapshots: contact::snapshot_angles(cp),
            initial_contact_x_mm: cp.initial_contact_x_mm,
            eq8_mm: Polynomial::new(params.knee.eq8_mm.clone()),
        };
        let model = Self {
            eta_sweep: params.eta_sweep.values(),
            recording: RecordingSettings {
                scene_dt: params.recording.scene_dt_s,
                max_output_mib: params.recording.max_output_mib,
            },
            profile,
            grid,
            calf,
            knees,
            dyads,
            theta_align,
            condyle,
            contact,
            params,
        };
        model.check_geometry()?;
        Ok(model)
    }

    /// The parameters the model was built from: for embedding in recordings and for deriving
    /// other models (sweeps). Read the model's resolved values instead of their fields.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The value an absent optional key resolves to in this model, in the key's unit.
    pub fn resolved(&self, key: &str) -> Option<f64> {
        match key {
            "exo.theta_align_deg" => Some(self.theta_align.to_degrees()),
            "knee.r_pj_mm" => Some(self.knees.pj.radial(self.theta_align).r * 1e3),
            _ => None,
        }
    }

    /// The motion at sample i.
    pub fn motion_at(&self, i: usize) -> Motion {
        self.profile.at(self.grid.time(i))
    }

    /// The sample whose time is nearest t.
    pub fn sample_index(&self, t: f64) -> usize {
        ((t / self.grid.dt()).round() as usize).min(self.grid.len() - 1)
    }

    /// r > 0 everywhere, the lower link reaches O, and the dyad reaches O at every sample.
    fn check_geometry(&self) -> Result<(), InputError> {
        let lower = self.params.exo.lower_link_length_m;
        for (case, dyad) in self.dyads.iter() {
            if dyad.l2 > lower {
                let source = match (case, self.params.knee.r_pj_mm, self.params.knee.r_source) {
                    (KneeCase::Pj, Some(_), _) => "knee.r_pj_mm",
                    (_, _, RSource::Eq8) => "knee.eq8_mm at exo.theta_align_deg",
                    (_, _, RSource::Model3) => "knee.r_source = model3 at exo.theta_align_deg",
                };
                return Err(InputError::OutOfRange {
                    field: "exo.lower_link_length_m".into(),
                    value: fmt_num(lower),
                    allowed: format!(
                        ">= |KO| = L2 = {:.6} m ({} r at theta_align, set by {source}): the lower \
                         link must reach O",
                        dyad.l2,
                        case.label()
                    ),
                });
            }
            let knee = &self.knees[case];
            for i in 0..self.grid.len() {
                let m = self.motion_at(i);
                let r = knee.radial(m.theta).r;
                if r.is_nan() || r <= 0.0 {
                    return Err(InputError::OutOfRange {
                        field: match (case, self.params.knee.r_source) {
                            (KneeCase::Bjk, RSource::Eq8) => "knee.eq8_mm",
                            (KneeCase::Bjk, RSource::Model3) => "knee.r_source",
                            (KneeCase::Pj, _) => "knee.r_pj_mm",
                        }
                        .into(),
                        value: fmt_num(r * 1e3),
                        allowed: format!(
                            "r(θ) > 0 on the trajectory (r = {:.3} mm at θ = {:.3}°)",
                            r * 1e3,
                            m.theta.to_degrees()
                        ),
                    });
                }
                dyad.reach(r * crate::knee::e_r(m.theta))
                    .map_err(|u| unreachable(dyad, case, &m, u))?;
            }
        }
        Ok(())
    }
}
