//! Every parameter of a run in one typed structure (the `mjModel` of this project).
//!
//! Units are in the field names (`_deg`, `_mm`, `_m`, `_s`, `_kg`): the file format keeps the
//! paper's units, [`crate::model::Model`] converts them to SI once. Defaults are MODEL.md's.

use serde::{Deserialize, Serialize};

use crate::error::InputError;
pub use crate::exoskeleton::Assembly;

/// All parameters of one run. `kneesim params` prints the defaults as commented TOML.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    pub trajectory: TrajectoryParams,
    pub leg: LegParams,
    pub knee: KneeParams,
    pub exo: ExoParams,
    pub contact: ContactParams,
    pub eta_sweep: EtaSweepParams,
    pub recording: RecordingParams,
}

/// Trapezoidal flexion (MODEL.md §2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrajectoryParams {
    pub theta_start_deg: f64,
    pub theta_end_deg: f64,
    pub t_acc_s: f64,
    pub t_cruise_s: f64,
    pub t_dec_s: f64,
    pub dt_s: f64,
}

/// The calf as one lumped mass at O (Table 2, MODEL.md §5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LegParams {
    pub lower_leg_mass_kg: f64,
    pub foot_mass_kg: f64,
    pub j_o_kg_m2: f64,
    pub gravity_m_s2: f64,
}

/// Where the BJK's r(θ) comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RSource {
    /// The paper's polynomial fit, Eq. 8.
    Eq8,
    /// |Ci(θ) − O| from the Model 3 contact kinematics (MODEL.md §3).
    Model3,
}

/// Knee models for the dynamics (MODEL.md §4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KneeParams {
    pub r_source: RSource,
    /// Eq. 8 coefficients c0..c4 of r(θ) = Σ cᵢ θⁱ, r in mm, θ in rad.
    pub eq8_mm: Vec<f64>,
    /// PJ radius; absent: r(θ_align), so PJ and BJK coincide where the exoskeleton is fitted.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub r_pj_mm: Option<f64>,
}

/// The exoskeleton dyad (MODEL.md §6, Table 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExoParams {
    pub eta_kg_per_m: f64,
    /// L₁: the upper link runs from the thigh pin A, this far proximal to Ci, to K.
    pub upper_link_length_m: f64,
    pub lower_link_length_m: f64,
    /// Fitting posture; absent: θ_start.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theta_align_deg: Option<f64>,
    /// Which loop-closure solution K follows.
    pub assembly: Assembly,
    /// A sample whose Newton–Euler system has a larger condition number is flagged singular.
    pub singular_condition: f64,
}

/// Contact kinematics scenario (MODEL.md §3, Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactParams {
    pub omega_rad_s: f64,
    pub theta_min_deg: f64,
    pub theta_max_deg: f64,
    pub step_deg: f64,
    pub snapshot_every_deg: f64,
    pub initial_contact_x_mm: f64,
    pub r0_mm: f64,
    pub model1: Model1Params,
    pub model2: Model2Params,
    pub model3: Model3Params,
}

/// Model 1: two sequential circles on a flat tibia.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Model1Params {
    pub extension_radius_mm: f64,
    pub flexion_radius_mm: f64,
    pub switch_deg: f64,
    pub roll_slide_ratio: f64,
}

/// Model 2: one ellipse rolling on a flat tibia.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Model2Params {
    pub major_mm: f64,
    pub minor_mm: f64,
}

/// Model 3: femoral ellipse rolling and sliding on a tibial ellipse, sliding law from Eq. 7.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Model3Params {
    pub femur_major_mm: f64,
    pub femur_minor_mm: f64,
    pub tibia_major_mm: f64,
    pub tibia_minor_mm: f64,
    /// Eq. 7a coefficients c0..c5 of s_roll/r_maj (θ in rad, the paper's sign).
    pub eq7_roll: Vec<f64>,
    /// Eq. 7b coefficients c0..c5 of s_slide/r_maj.
    pub eq7_slide: Vec<f64>,
}

/// The η sweep written to `eta_sweep.rrd`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EtaSweepParams {
    pub eta_min_kg_per_m: f64,
    pub eta_max_kg_per_m: f64,
    pub eta_step_kg_per_m: f64,
}

/// What goes into the recordings besides the model's values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecordingParams {
    /// Scene poses are logged at most this often (series are logged at every sample).
    pub scene_dt_s: f64,
    /// Refuse runs whose recordings would be larger than this.
    pub max_output_mib: f64,
}

impl Default for TrajectoryParams {
    fn default() -> Self {
        Self {
            theta_start_deg: -5.0,
            theta_end_deg: 115.0,
            t_acc_s: 0.5,
            t_cruise_s: 1.0,
            t_dec_s: 0.5,
            dt_s: 1e-3,
        }
    }
}

impl Default for LegParams {
    fn default() -> Self {
        Self {
            lower_leg_mass_kg: 2.44,
            foot_mass_kg: 1.18,
            j_o_kg_m2: 0.0,
            gravity_m_s2: 9.81,
        }
    }
}

impl Default for KneeParams {
    fn default() -> Self {
        Self {
            r_source: RSource::Eq8,
            eq8_mm: vec![263.59, -0.825, 26.542, -11.184, 1.078],
            r_pj_mm: None,
        }
    }
}

impl Default for ExoParams {
    fn default() -> Self {
        Self {
            eta_kg_per_m: 0.5,
            upper_link_length_m: 0.40,
            lower_link_length_m: 0.37,
            theta_align_deg: None,
            assembly: Assembly::Continuity,
            singular_condition: 1e10,
        }
    }
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            omega_rad_s: 1.57,
            theta_min_deg: -5.0,
            theta_max_deg: 120.0,
            step_deg: 0.25,
            snapshot_every_deg: 15.0,
            initial_contact_x_mm: 31.0,
            r0_mm: 245.3,
            model1: Model1Params::default(),
            model2: Model2Params::default(),
            model3: Model3Params::default(),
        }
    }
}

impl Default for Model1Params {
    fn default() -> Self {
        Self {
            extension_radius_mm: 32.0,
            flexion_radius_mm: 21.0,
            switch_deg: 20.0,
            roll_slide_ratio: 1.7,
        }
    }
}

impl Default for Model2Params {
    fn default() -> Self {
        Self {
            major_mm: 25.3,
            minor_mm: 21.1,
        }
    }
}

impl Default for Model3Params {
    fn default() -> Self {
        Self {
            femur_major_mm: 33.6,
            femur_minor_mm: 23.0,
            tibia_major_mm: 28.8,
            tibia_minor_mm: 18.8,
            eq7_roll: vec![0.0, -0.926, -0.448, 0.57, -0.409, 0.093],
            eq7_slide: vec![0.0, 0.513, -0.996, 2.12, -1.518, 0.334],
        }
    }
}

impl Default for EtaSweepParams {
    fn default() -> Self {
        Self {
            eta_min_kg_per_m: 0.0,
            eta_max_kg_per_m: 2.0,
            eta_step_kg_per_m: 0.1,
        }
    }
}

impl Default for RecordingParams {
    fn default() -> Self {
        Self {
            scene_dt_s: 1e-3,
            max_output_mib: 8192.0,
        }
    }
}

/// One documented key: dotted path, what it is, its allowed range (shown in errors and TOML).
pub struct FieldDoc {
    pub path: &'static str,
    pub doc: &'static str,
    pub range: &'static str,
}

/// Documentation of every key, in file order. Tests check it covers the struct exactly.
pub const FIELDS: &[FieldDoc] = &[
    FieldDoc {
        path: "trajectory.theta_start_deg",
        doc: "flexion angle at rest at t = 0 (θ < 0 is hyperextension)",
        range: "-90 to 180, below theta_end_deg",
    },
    FieldDoc {
        path: "trajectory.theta_end_deg",
        doc: "flexion angle at rest at the end",
        range: "above theta_start_deg, at most 180",
    },
    FieldDoc {
        path: "trajectory.t_acc_s",
        doc: "constant-acceleration phase [s]",
        range: "> 0",
    },
    FieldDoc {
        path: "trajectory.t_cruise_s",
        doc: "constant-velocity phase [s]",
        range: ">= 0",
    },
    FieldDoc {
        path: "trajectory.t_dec_s",
        doc: "constant-deceleration phase [s]",
        range: "> 0",
    },
    FieldDoc {
        path: "trajectory.dt_s",
        doc: "sample spacing of the uniform time grid, both ends included [s]",
        range: "> 0, at most the duration",
    },
    FieldDoc {
        path: "leg.lower_leg_mass_kg",
        doc: "lower-leg mass, lumped at O (Table 2)",
        range: "> 0",
    },
    FieldDoc {
        path: "leg.foot_mass_kg",
        doc: "foot mass, lumped at O (Table 2)",
        range: ">= 0",
    },
    FieldDoc {
        path: "leg.j_o_kg_m2",
        doc: "calf moment of inertia about O; J = J_O + m r² (0: the paper's point mass)",
        range: ">= 0",
    },
    FieldDoc {
        path: "leg.gravity_m_s2",
        doc: "gravitational acceleration, along -y",
        range: ">= 0",
    },
    FieldDoc {
        path: "knee.r_source",
        doc: "BJK's r(θ): \"eq8\" (the paper's fit) or \"model3\" (|Ci − O| from the contact kinematics)",
        range: "\"eq8\" or \"model3\"",
    },
    FieldDoc {
        path: "knee.eq8_mm",
        doc: "Eq. 8 coefficients c0..c4, r = Σ cᵢ θⁱ with r in mm and θ in rad",
        range: "1 to 8 finite numbers, r > 0 on the trajectory",
    },
    FieldDoc {
        path: "knee.r_pj_mm",
        doc: "PJ's constant r [mm]; absent: r(theta_align)",
        range: "> 0",
    },
    FieldDoc {
        path: "exo.eta_kg_per_m",
        doc: "mass-to-length ratio η of both links (0: massless exoskeleton)",
        range: ">= 0",
    },
    FieldDoc {
        path: "exo.upper_link_length_m",
        doc: "L₁: upper link, a uniform bar from the thigh pin A (this far proximal to Ci on the femur axis) to K [m]",
        range: "> 0",
    },
    FieldDoc {
        path: "exo.lower_link_length_m",
        doc: "lower link, a uniform bar from K through O [m]",
        range: "> 0",
    },
    FieldDoc {
        path: "exo.theta_align_deg",
        doc: "posture in which the exoskeleton is strapped on with K at Ci; absent: theta_start_deg",
        range: "within the trajectory's range",
    },
    FieldDoc {
        path: "exo.assembly",
        doc: "loop-closure branch of K: \"continuity\" (nearest K at the previous sample, from K = Ci at the fitting) or \"nearest_ci\" (nearest Ci at every sample)",
        range: "\"continuity\" or \"nearest_ci\"",
    },
    FieldDoc {
        path: "exo.singular_condition",
        doc: "condition number above which a Newton–Euler system counts as singular",
        range: "> 1",
    },
    FieldDoc {
        path: "contact.omega_rad_s",
        doc: "constant flexion speed of the contact scenario (Table 1)",
        range: "> 0",
    },
    FieldDoc {
        path: "contact.theta_min_deg",
        doc: "first flexion angle of the contact scenario",
        range: "-90 to 0",
    },
    FieldDoc {
        path: "contact.theta_max_deg",
        doc: "last flexion angle of the contact scenario",
        range: "0 to 180",
    },
    FieldDoc {
        path: "contact.step_deg",
        doc: "output spacing of the contact scenario",
        range: "0.001 to 15",
    },
    FieldDoc {
        path: "contact.snapshot_every_deg",
        doc: "femoral outline snapshots every this many degrees (Fig. 4a)",
        range: ">= 1",
    },
    FieldDoc {
        path: "contact.initial_contact_x_mm",
        doc: "contact position at θ = 0, from the IPTC",
        range: "any finite value",
    },
    FieldDoc {
        path: "contact.r0_mm",
        doc: "O lies this far below the tibial ellipse's centre on the tibial axis (Table 2)",
        range: "> 0",
    },
    FieldDoc {
        path: "contact.model1.extension_radius_mm",
        doc: "Model 1 extension facet radius r₂",
        range: "> 0",
    },
    FieldDoc {
        path: "contact.model1.flexion_radius_mm",
        doc: "Model 1 flexion facet radius r₁",
        range: "> 0",
    },
    FieldDoc {
        path: "contact.model1.switch_deg",
        doc: "flexion angle where the contact passes from the extension to the flexion facet",
        range: "theta_min_deg to theta_max_deg",
    },
    FieldDoc {
        path: "contact.model1.roll_slide_ratio",
        doc: "constant s_roll/s_slide (λ = 1 − 1/ratio; below 1 the contact moves forwards on the tibia)",
        range: "> 0",
    },
    FieldDoc {
        path: "contact.model2.major_mm",
        doc: "Model 2 femoral ellipse semi-axis along the plateau",
        range: "> 0, >= minor_mm",
    },
    FieldDoc {
        path: "contact.model2.minor_mm",
        doc: "Model 2 femoral ellipse semi-axis across the plateau",
        range: "> 0, <= major_mm",
    },
    FieldDoc {
        path: "contact.model3.femur_major_mm",
        doc: "Model 3 femoral ellipse major semi-axis",
        range: "> 0, >= femur_minor_mm",
    },
    FieldDoc {
        path: "contact.model3.femur_minor_mm",
        doc: "Model 3 femoral ellipse minor semi-axis",
        range: "> 0, <= femur_major_mm",
    },
    FieldDoc {
        path: "contact.model3.tibia_major_mm",
        doc: "Model 3 tibial ellipse major semi-axis",
        range: "> 0, >= tibia_minor_mm",
    },
    FieldDoc {
        path: "contact.model3.tibia_minor_mm",
        doc: "Model 3 tibial ellipse minor semi-axis",
        range: "> 0, <= tibia_major_mm",
    },
    FieldDoc {
        path: "contact.model3.eq7_roll",
        doc: "Eq. 7a coefficients c0..c5 of s_roll/r_maj (θ in rad, negative in the paper's sign)",
        range: "1 to 8 finite numbers, ds_roll/dθ ≠ 0 on the range",
    },
    FieldDoc {
        path: "contact.model3.eq7_slide",
        doc: "Eq. 7b coefficients c0..c5 of s_slide/r_maj; sliding law λ = 1 + s′_slide/s′_roll",
        range: "1 to 8 finite numbers",
    },
    FieldDoc {
        path: "eta_sweep.eta_min_kg_per_m",
        doc: "first η of eta_sweep.rrd",
        range: ">= 0",
    },
    FieldDoc {
        path: "eta_sweep.eta_max_kg_per_m",
        doc: "last η of eta_sweep.rrd",
        range: ">= eta_min_kg_per_m",
    },
    FieldDoc {
        path: "eta_sweep.eta_step_kg_per_m",
        doc: "η spacing of eta_sweep.rrd",
        range: ">= 0.001, at most 1000 runs",
    },
    FieldDoc {
        path: "recording.scene_dt_s",
        doc: "scene poses are logged at most this often (below dt_s: every sample); series at every sample [s]",
        range: "> 0",
    },
    FieldDoc {
        path: "recording.max_output_mib",
        doc: "refuse runs whose recordings would exceed this size [MiB]",
        range: "> 0",
    },
];

impl Params {
    /// Parses a TOML parameter file; unknown keys get the nearest valid key as a hint.
    pub fn from_toml_str(text: &str) -> Result<Self, InputError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| InputError::Parse {
                message: e.message().to_owned(),
            })?;
        Self::from_table(table)
    }

    /// Reads and parses a parameter file.
    pub fn from_file(path: &std::path::Path) -> Result<Self, InputError> {
        let text = std::fs::read_to_string(path).map_err(|e| InputError::ParamsFile {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Self::from_toml_str(&text).map_err(|e| e.in_file(path))
    }

    /// Builds parameters from a TOML table, checking every key against [`FIELDS`] and every
    /// value's type against the defaults (integers are accepted for floats).
    pub fn from_table(mut table: toml::Table) -> Result<Self, InputError> {
        check_keys(&table, "")?;
        coerce_types(&mut table, &Params::default().to_table(), "")?;
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| InputError::Parse {
                message: e.message().to_owned(),
            })
    }

    /// These parameters as a TOML table (optional keys that are absent stay absent).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).expect("Params serialise to TOML")
    }

    /// Sets one key (`section.key` or a unique leaf name or alias) from a TOML value literal.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), InputError> {
        let path = resolve_key(key)?;
        let parsed: toml::Value = parse_value(value).ok_or_else(|| InputError::BadValue {
            field: path.to_owned(),
            value: value.to_owned(),
            allowed: field_doc(path)
                .map_or("a TOML value", |f| f.range)
                .to_owned(),
        })?;
        let mut table = self.to_table();
        let mut parts: Vec<&str> = path.split('.').collect();
        let leaf = parts.pop().expect("non-empty path");
        let mut node = &mut table;
        for p in parts {
            node = node
                .entry(p)
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .expect("sections are tables");
        }
        // An integer literal for a float field is what users type: store it as a float.
        let parsed = match (node.get(leaf), parsed) {
            (Some(toml::Value::Float(_)) | None, toml::Value::Integer(i))
                if !matches!(leaf, "r_source" | "assembly") =>
            {
                toml::Value::Float(i as f64)
            }
            (_, v) => v,
        };
        node.insert(leaf.to_owned(), parsed);
        // Errors about this key quote the literal as typed.
        let literal = |e: InputError| match e {
            InputError::Parse { .. } => InputError::BadValue {
                field: path.to_owned(),
                value: value.to_owned(),
                allowed: field_doc(path).map_or("", |f| f.range).to_owned(),
            },
            InputError::BadValue { field, allowed, .. } if field == path => InputError::BadValue {
                field,
                value: value.to_owned(),
                allowed,
            },
            other => other,
        };
        *self = Self::from_table(table).map_err(literal)?;
        Ok(())
    }

    /// Reads one numeric key by full path, alias or unique leaf name (absent optional keys give
    /// the value they stand for).
    pub fn get_f64(&self, key: &str) -> Result<f64, InputError> {
        let path = resolve_key(key)?;
        let table = self.to_table();
        let mut node = &toml::Value::Table(table);
        for p in path.split('.') {
            match node.get(p) {
                Some(v) => node = v,
                None => return Ok(default_of_optional(self, path)),
            }
        }
        match node {
            toml::Value::Float(f) => Ok(*f),
            toml::Value::Integer(i) => Ok(*i as f64),
            _ => Err(InputError::NotNumeric {
                field: path.to_owned(),
            }),
        }
    }

    /// The defaults (or these values) as commented TOML, every key documented.
    pub fn to_commented_toml(&self) -> String {
        let table = self.to_table();
        let mut out = String::from(
            "# kneesim parameters. Every key is optional: a missing key keeps its default.\n\
             # Load with `kneesim <command> --params FILE`; `--set section.key=value` overrides one.\n",
        );
        let mut section = "";
        for f in FIELDS {
            let (sec, key) = f.path.rsplit_once('.').expect("dotted path");
            if sec != section {
                out.push_str(&format!("\n[{sec}]\n"));
                section = sec;
            }
            out.push_str(&format!("# {} (allowed: {})\n", f.doc, f.range));
            match lookup(&table, f.path) {
                Some(v) => out.push_str(&format!("{key} = {}\n", format_value(v))),
                None => out.push_str(&format!(
                    "# {key} = {}\n",
                    format_value(&toml::Value::Float(default_of_optional(self, f.path)))
                )),
            }
        }
        out
    }
}

/// Value an absent optional key stands for.
fn default_of_optional(p: &Params, path: &str) -> f64 {
    match path {
        "exo.theta_align_deg" => p
            .exo
            .theta_align_deg
            .unwrap_or(p.trajectory.theta_start_deg),
        // r(θ_align) of the BJK the run would use (Eq. 8 or Model 3's derived r).
        "knee.r_pj_mm" => p.knee.r_pj_mm.unwrap_or_else(|| {
            use crate::knee::KneeModel as _;
            let theta = p
                .exo
                .theta_align_deg
                .unwrap_or(p.trajectory.theta_start_deg)
                .to_radians();
            match crate::Model::new(p.clone()) {
                Ok(m) => m.knees[0].radial(theta).r * 1e3,
                Err(_) => crate::knee::Polynomial::new(p.knee.eq8_mm.clone()).value(theta),
            }
        }),
        _ => f64::NAN,
    }
}

fn lookup<'a>(table: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let mut parts = path.split('.');
    let mut node = table.get(parts.next()?)?;
    for p in parts {
        node = node.get(p)?;
    }
    Some(node)
}

fn format_value(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => format_float(*f),
        toml::Value::Array(a) => format!(
            "[{}]",
            a.iter().map(format_value).collect::<Vec<_>>().join(", ")
        ),
        other => other.to_string(),
    }
}

fn format_float(f: f64) -> String {
    if f.is_finite() && f == f.trunc() && f.abs() < 1e15 {
        format!("{f:.1}")
    } else if f.is_finite() && f != 0.0 && (f.abs() >= 1e15 || f.abs() < 1e-4) {
        // `{:e}` keeps huge and tiny values valid TOML floats (1e20, 1e-6).
        format!("{f:e}")
    } else {
        format!("{f}")
    }
}

fn parse_value(text: &str) -> Option<toml::Value> {
    match format!("v = {text}").parse::<toml::Table>() {
        Ok(doc) => doc.get("v").cloned(),
        // A bare word (e.g. `model3`) is a string.
        Err(_) if text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') => {
            Some(toml::Value::String(text.to_owned()))
        }
        Err(_) => None,
    }
}

/// Short names accepted by `--set` and `--vary`.
pub const ALIASES: &[(&str, &str)] = &[
    ("eta", "exo.eta_kg_per_m"),
    ("dt", "trajectory.dt_s"),
    ("theta_align", "exo.theta_align_deg"),
    ("j_o", "leg.j_o_kg_m2"),
    ("r_pj", "knee.r_pj_mm"),
    ("r_source", "knee.r_source"),
];

fn field_doc(path: &str) -> Option<&'static FieldDoc> {
    FIELDS.iter().find(|f| f.path == path)
}

/// Resolves a full path, an alias or a unique leaf name to a full dotted path.
pub fn resolve_key(key: &str) -> Result<&'static str, InputError> {
    if let Some(f) = field_doc(key) {
        return Ok(f.path);
    }
    if let Some((_, p)) = ALIASES.iter().find(|(a, _)| *a == key) {
        return Ok(p);
    }
    let leaves: Vec<&FieldDoc> = FIELDS
        .iter()
        .filter(|f| f.path.rsplit('.').next() == Some(key))
        .collect();
    if leaves.len() == 1 {
        return Ok(leaves[0].path);
    }
    let candidates = FIELDS
        .iter()
        .map(|f| f.path)
        .chain(ALIASES.iter().map(|(a, _)| *a));
    Err(InputError::UnknownKey {
        key: key.to_owned(),
        suggestion: nearest(key, candidates),
    })
}

/// The candidate most like `key`: compared with the whole path, the leaf, and each leading
/// run of the leaf's words (so `etaa` finds `eta_kg_per_m` through `eta`).
fn nearest<'a>(key: &str, candidates: impl Iterator<Item = &'a str>) -> Option<String> {
    candidates
        .map(|c| {
            let leaf = c.rsplit('.').next().unwrap_or(c);
            let words: Vec<&str> = leaf.split('_').collect();
            let prefixes = (1..=words.len()).map(|n| words[..n].join("_"));
            let d = prefixes
                .map(|p| strsim::normalized_damerau_levenshtein(key, &p))
                .chain([
                    strsim::normalized_damerau_levenshtein(key, c),
                    strsim::normalized_damerau_levenshtein(key, leaf),
                ])
                .fold(0.0, f64::max);
            (d, c)
        })
        .filter(|(d, _)| *d > 0.4)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| {
            // An alias stands for its full path.
            ALIASES
                .iter()
                .find(|(a, _)| *a == c)
                .map_or(c, |(_, p)| p)
                .to_owned()
        })
}

/// `prefix.key`, or `key` at the top level.
pub(crate) fn join_key(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_owned()
    } else {
        format!("{prefix}.{key}")
    }
}

/// Allowed strings of the enumerated keys.
const CHOICES: &[(&str, &[&str])] = &[
    ("knee.r_source", &["eq8", "model3"]),
    ("exo.assembly", &["continuity", "nearest_ci"]),
];

/// Checks each value's type against the default's (optional keys are floats), converting
/// integers to floats where a float is expected; a mismatch names the field and its range.
fn coerce_types(
    table: &mut toml::Table,
    defaults: &toml::Table,
    prefix: &str,
) -> Result<(), InputError> {
    for (k, v) in table.iter_mut() {
        let path = join_key(prefix, k);
        let bad = |v: &toml::Value| InputError::BadValue {
            field: path.clone(),
            value: v.to_string(),
            allowed: field_doc(&path)
                .map_or("a table of keys", |f| f.range)
                .to_owned(),
        };
        let float = toml::Value::Float(0.0);
        let expected = defaults.get(k).unwrap_or(&float);
        match (expected, &mut *v) {
            (toml::Value::Table(d), toml::Value::Table(t)) => coerce_types(t, d, &path)?,
            (toml::Value::Float(_), toml::Value::Integer(i)) => *v = toml::Value::Float(*i as f64),
            (toml::Value::Float(_), toml::Value::Float(_)) => {}
            (toml::Value::Array(_), toml::Value::Array(items)) => {
                for item in items.iter_mut() {
                    match item {
                        toml::Value::Integer(i) => *item = toml::Value::Float(*i as f64),
                        toml::Value::Float(_) => {}
                        _ => return Err(bad(&toml::Value::Array(items.clone()))),
                    }
                }
            }
            (toml::Value::String(_), toml::Value::String(s)) => {
                let ok = CHOICES
                    .iter()
                    .find(|(p, _)| *p == path)
                    .is_none_or(|(_, choices)| choices.contains(&s.as_str()));
                if !ok {
                    return Err(bad(v));
                }
            }
            _ => return Err(bad(v)),
        }
    }
    Ok(())
}

/// Checks that every key of a (partial) table exists; `prefix` is the dotted path so far.
fn check_keys(table: &toml::Table, prefix: &str) -> Result<(), InputError> {
    for (k, v) in table {
        let path = join_key(prefix, k);
        let is_section = FIELDS
            .iter()
            .any(|f| f.path.starts_with(&format!("{path}.")));
        let is_field = field_doc(&path).is_some();
        if is_section {
            match v {
                toml::Value::Table(t) => check_keys(t, &path)?,
                _ => {
                    return Err(InputError::BadValue {
                        field: path,
                        value: v.to_string(),
                        allowed: "a table of keys".to_owned(),
                    });
                }
            }
        } else if !is_field {
            let siblings = FIELDS.iter().filter_map(|f| {
                let rest = if prefix.is_empty() {
                    Some(f.path)
                } else {
                    f.path.strip_prefix(&format!("{prefix}."))
                }?;
                Some(rest.split('.').next().unwrap_or(rest))
            });
            let suggestion = nearest(k, siblings).map(|s| join_key(prefix, &s));
            return Err(InputError::UnknownKey {
                key: path,
                suggestion,
            });
        }
    }
    Ok(())
}
