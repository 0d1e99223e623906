//! Parameters and their validation, end to end: every validation message names the field, the
//! offending value and the allowed range; parameter files and `--set` round-trip; random
//! parameter sets either run to finite results or fail with a named [`InputError`]; and the CLI
//! maps invalid input to exit code 2 without leaving partial files behind.
//!
//! Expected values come from the documentation (the `FIELDS` table, MODEL.md conventions quoted
//! in the doc comments of `src/`) or from small independent re-computations in this file (Eq. 8,
//! the trapezoidal profile, the dyad's reach), never from the program's own output.
//!
//! yet provide it.

use std::cell::{Cell, RefCell};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

use kneesim::flexion::FlexionRun;
use kneesim::params::{ALIASES, Assembly, FIELDS, RSource, TrajectoryParams, resolve_key};
use kneesim::recording::{RecordingKind, check_output_dir, check_size, write_atomically};
use kneesim::{InputError, KneeCase, Model, Params};
use proptest::prelude::*;
use proptest::test_runner::{TestCaseError, TestRunner};
use tempfile::TempDir;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// The default parameters with `edits` applied through [`Params::set`] (each must be accepted).
fn params(edits: &[(&str, &str)]) -> Params {
    let mut p = Params::default();
    for (k, v) in edits {
        p.set(k, v)
            .unwrap_or_else(|e| panic!("--set {k}={v} rejected: {e}"));
    }
    p
}

/// The error `validate` gives for the defaults with `edits`.
fn validation_ok(edits: &[(&str, &str)]) {
    let p = params(edits);
    p.validate()
        .unwrap_or_else(|e| panic!("{edits:?} should validate: {e}"));
}

fn validation_error(edits: &[(&str, &str)]) -> InputError {
    let p = params(edits);
    let e = p.validate().expect_err("validate should reject");
    // Model::new validates first, so it must report the same error.
    assert_eq!(Model::new(p).expect_err("Model::new should reject"), e);
    e
}

/// The error `Model::new` gives for parameters that pass `validate` (a geometry check).
fn geometry_error(edits: &[(&str, &str)]) -> InputError {
    let p = params(edits);
    p.validate()
        .expect("these parameters pass the per-field checks");
    Model::new(p).expect_err("Model::new should reject the geometry")
}

/// The error for a TOML document: parsing, then validation.
fn toml_error(text: &str) -> InputError {
    match Params::from_toml_str(text) {
        Ok(p) => p.validate().expect_err("validate should reject"),
        Err(e) => e,
    }
}

/// Asserts an [`InputError::OutOfRange`] for `field` = `value` whose allowed range contains every
/// fragment of `allowed`, and that its message says all of that.
#[track_caller]
fn assert_out_of_range(e: &InputError, field: &str, value: &str, allowed: &[&str]) {
    let InputError::OutOfRange {
        field: f,
        value: v,
        allowed: a,
    } = e
    else {
        panic!("expected OutOfRange for {field}, got {e:?}");
    };
    assert_eq!(f, field, "{e}");
    assert_eq!(v, value, "{e}");
    for part in allowed {
        assert!(a.contains(part), "allowed range `{a}` lacks `{part}`");
    }
    let msg = e.to_string();
    assert!(msg.contains(&format!("{field} = {value}")), "{msg}");
    for part in allowed {
        assert!(msg.contains(part), "message `{msg}` lacks `{part}`");
    }
}

/// Asserts an [`InputError::BadValue`] for `field`, with the value and the range in its message.
#[track_caller]
fn assert_bad_value(e: &InputError, field: &str, value: &str, allowed: &[&str]) {
    let InputError::BadValue {
        field: f,
        value: v,
        allowed: a,
    } = e
    else {
        panic!("expected BadValue for {field}, got {e:?}");
    };
    assert_eq!(f, field, "{e}");
    assert_eq!(v, value, "{e}");
    let msg = e.to_string();
    assert!(msg.contains(field) && msg.contains(value), "{msg}");
    for part in allowed {
        assert!(
            a.contains(part) && msg.contains(part),
            "`{msg}` lacks `{part}`"
        );
    }
}

/// The documented range of a key.
fn documented_range(path: &str) -> &'static str {
    FIELDS
        .iter()
        .find(|f| f.path == path)
        .unwrap_or_else(|| panic!("{path} is not in FIELDS"))
        .range
}

/// The text between `start` and the next `end` in `s`.
fn between<'a>(s: &'a str, start: &str, end: &str) -> &'a str {
    let i = s
        .find(start)
        .unwrap_or_else(|| panic!("`{start}` not in `{s}`"))
        + start.len();
    let j = s[i..]
        .find(end)
        .unwrap_or_else(|| panic!("`{end}` not after `{start}` in `{s}`"));
    &s[i..i + j]
}

/// A posture as the errors print it: "θ = 7.168° (t = 0.3900 s) with the BJK knee".
fn parse_posture(posture: &str) -> (f64, f64, String) {
    let theta = between(posture, "θ = ", "°")
        .parse()
        .expect("θ is a number");
    let t = between(posture, "(t = ", " s)")
        .parse()
        .expect("t is a number");
    let knee = between(posture, "with the ", " knee").to_owned();
    (theta, t, knee)
}

// ----- Independent re-computations (from MODEL.md as quoted in the docs) ----------------------

/// Eq. 8: r(θ) = Σ cᵢ θⁱ [mm], θ in rad.
fn eq8_mm(c: &[f64], theta: f64) -> f64 {
    c.iter()
        .enumerate()
        .map(|(i, ci)| ci * theta.powi(i as i32))
        .sum()
}

/// θ(t) of the trapezoidal profile [rad]: constant acceleration, cruise, deceleration, at rest at
/// both ends.
fn trapezoid_theta(t: &TrajectoryParams, time: f64) -> f64 {
    let (th0, th1) = (t.theta_start_deg.to_radians(), t.theta_end_deg.to_radians());
    let wp = (th1 - th0) / (0.5 * t.t_acc_s + t.t_cruise_s + 0.5 * t.t_dec_s);
    let total = t.t_acc_s + t.t_cruise_s + t.t_dec_s;
    if time < t.t_acc_s {
        th0 + 0.5 * wp / t.t_acc_s * time * time
    } else if time < t.t_acc_s + t.t_cruise_s {
        th0 + 0.5 * wp * t.t_acc_s + wp * (time - t.t_acc_s)
    } else {
        let tr = total - time;
        th1 - 0.5 * wp / t.t_dec_s * tr * tr
    }
}

/// The sample times: a uniform grid over [0, T], both ends included, spacing at most dt.
fn grid_times(t: &TrajectoryParams) -> Vec<f64> {
    let total = t.t_acc_s + t.t_cruise_s + t.t_dec_s;
    let n = ((total / t.dt_s) * (1.0 - 1e-12)).ceil().max(1.0) as usize;
    (0..=n)
        .map(|i| {
            if i == n {
                total
            } else {
                i as f64 * total / n as f64
            }
        })
        .collect()
}

/// |AO| with the thigh pin A a distance L₁ proximal to Ci on the femur axis and the calf centre
/// O at r along the calf axis, θ between the axes (θ = 0: A, Ci, O on one line).
fn ao_distance(l1: f64, r: f64, theta: f64) -> f64 {
    let (s, c) = theta.sin_cos();
    ((r * c + l1).powi(2) + (r * s).powi(2)).sqrt()
}

/// The BJK's r at θ_align [m] with Eq. 8 (θ_align defaults to θ_start).
fn eq8_r_align_m(p: &Params) -> f64 {
    let align = p
        .exo
        .theta_align_deg
        .unwrap_or(p.trajectory.theta_start_deg);
    eq8_mm(&p.knee.eq8_mm, align.to_radians()) * 1e-3
}

/// Files a failed run must not leave anywhere under `root`: recordings, temporary `*.partial`
/// files and write probes.
fn leftovers(root: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.ends_with(".rrd") || name.contains(".partial") || name.starts_with(".kneesim") {
                found.push(path);
            }
        }
    }
    found
}

/// Every file name in `dir` (hidden ones included), sorted.
fn file_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("readable directory")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

// ---------------------------------------------------------------------------------------------
// 1. One test per validation message (`Params::validate`)
// ---------------------------------------------------------------------------------------------

/// `name: [edits] => field = value, allowed [fragments];` — `validate` rejects the defaults with
/// the edits with exactly this OutOfRange error.
macro_rules! rejects {
    ($($(#[$meta:meta])* $name:ident: [$(($k:literal, $v:literal)),+ $(,)?]
        => $field:literal = $value:literal, allowed [$($a:literal),* $(,)?];)+) => {
        $(
            $(#[$meta])*
            #[test]
            fn $name() {
                let e = validation_error(&[$(($k, $v)),+]);
                assert_out_of_range(&e, $field, $value, &[$($a),*]);
            }
        )+
    };
}

mod validate {
    use super::*;

    rejects! {
        /// θ_start below the documented −90°.
        theta_start_below_range: [("trajectory.theta_start_deg", "-95")]
            => "trajectory.theta_start_deg" = "-95", allowed ["-90 to 180"];
        /// θ_start above 180°.
        theta_start_above_range: [("trajectory.theta_start_deg", "200")]
            => "trajectory.theta_start_deg" = "200", allowed ["-90 to 180"];
        /// θ_end equal to θ_start is not "above" it; the message quotes θ_start's value.
        theta_end_equal_to_start: [("trajectory.theta_end_deg", "-5")]
            => "trajectory.theta_end_deg" = "-5", allowed ["theta_start_deg = -5", "180"];
        /// θ_end below θ_start.
        theta_end_below_start: [("trajectory.theta_start_deg", "30"), ("trajectory.theta_end_deg", "10.5")]
            => "trajectory.theta_end_deg" = "10.5", allowed ["theta_start_deg = 30", "180"];
        /// θ_end above 180°.
        theta_end_above_180: [("trajectory.theta_end_deg", "181")]
            => "trajectory.theta_end_deg" = "181", allowed ["at most 180"];
        /// A zero-length acceleration phase.
        t_acc_zero: [("trajectory.t_acc_s", "0")]
            => "trajectory.t_acc_s" = "0", allowed ["> 0"];
        /// A negative acceleration phase.
        t_acc_negative: [("trajectory.t_acc_s", "-0.5")]
            => "trajectory.t_acc_s" = "-0.5", allowed ["> 0"];
        /// A negative cruise (zero is allowed, see `zero_cruise_and_massless_foot_are_valid`).
        t_cruise_negative: [("trajectory.t_cruise_s", "-0.25")]
            => "trajectory.t_cruise_s" = "-0.25", allowed [">= 0"];
        /// A zero-length deceleration phase.
        t_dec_zero: [("trajectory.t_dec_s", "0")]
            => "trajectory.t_dec_s" = "0", allowed ["> 0"];
        /// dt = 0.
        dt_zero: [("trajectory.dt_s", "0")]
            => "trajectory.dt_s" = "0", allowed ["> 0"];
        /// A negative dt.
        dt_negative: [("trajectory.dt_s", "-0.001")]
            => "trajectory.dt_s" = "-0.001", allowed ["> 0"];
        /// dt longer than the whole motion (0.5 + 1 + 0.5 = 2 s); the message gives the duration.
        dt_longer_than_duration: [("trajectory.dt_s", "2.5")]
            => "trajectory.dt_s" = "2.5", allowed ["duration 2 s"];
        /// A massless lower leg.
        lower_leg_mass_zero: [("leg.lower_leg_mass_kg", "0")]
            => "leg.lower_leg_mass_kg" = "0", allowed ["> 0"];
        /// A negative lower-leg mass.
        lower_leg_mass_negative: [("leg.lower_leg_mass_kg", "-2.44")]
            => "leg.lower_leg_mass_kg" = "-2.44", allowed ["> 0"];
        /// A negative foot mass.
        foot_mass_negative: [("leg.foot_mass_kg", "-1.18")]
            => "leg.foot_mass_kg" = "-1.18", allowed [">= 0"];
        /// A negative moment of inertia.
        j_o_negative: [("leg.j_o_kg_m2", "-0.01")]
            => "leg.j_o_kg_m2" = "-0.01", allowed [">= 0"];
        /// Gravity pointing up.
        gravity_negative: [("leg.gravity_m_s2", "-9.81")]
            => "leg.gravity_m_s2" = "-9.81", allowed [">= 0"];
        /// No Eq. 8 coefficients.
        eq8_empty: [("knee.eq8_mm", "[]")]
            => "knee.eq8_mm" = "[]", allowed ["1 to 8"];
        /// Nine Eq. 8 coefficients.
        eq8_too_many: [("knee.eq8_mm", "[1, 1, 1, 1, 1, 1, 1, 1, 1]")]
            => "knee.eq8_mm" = "[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]", allowed ["1 to 8"];
        /// A PJ radius of zero.
        r_pj_zero: [("knee.r_pj_mm", "0")]
            => "knee.r_pj_mm" = "0", allowed ["> 0"];
        /// A negative PJ radius.
        r_pj_negative: [("knee.r_pj_mm", "-263.6")]
            => "knee.r_pj_mm" = "-263.6", allowed ["> 0"];
        /// A negative mass-to-length ratio.
        eta_negative: [("exo.eta_kg_per_m", "-0.5")]
            => "exo.eta_kg_per_m" = "-0.5", allowed [">= 0"];
        /// An upper link of zero length.
        upper_link_zero: [("exo.upper_link_length_m", "0")]
            => "exo.upper_link_length_m" = "0", allowed ["> 0"];
        /// A negative lower link.
        lower_link_negative: [("exo.lower_link_length_m", "-0.37")]
            => "exo.lower_link_length_m" = "-0.37", allowed ["> 0"];
        /// A singularity threshold of 1 (every condition number is at least 1).
        singular_condition_one: [("exo.singular_condition", "1")]
            => "exo.singular_condition" = "1", allowed ["> 1"];
        /// A fitting posture before the motion starts; the message gives the trajectory's range.
        theta_align_before_start: [("exo.theta_align_deg", "-10")]
            => "exo.theta_align_deg" = "-10", allowed ["-5 to 115"];
        /// A fitting posture after the motion ends.
        theta_align_after_end: [("exo.theta_align_deg", "120")]
            => "exo.theta_align_deg" = "120", allowed ["-5 to 115"];
        /// A contact scenario that does not move.
        omega_zero: [("contact.omega_rad_s", "0")]
            => "contact.omega_rad_s" = "0", allowed ["> 0"];
        /// The contact scenario must start at or before full extension.
        contact_theta_min_positive: [("contact.theta_min_deg", "5")]
            => "contact.theta_min_deg" = "5", allowed ["-90 to 0"];
        /// ... and not before −90°.
        contact_theta_min_below_range: [("contact.theta_min_deg", "-95")]
            => "contact.theta_min_deg" = "-95", allowed ["-90 to 0"];
        /// The contact scenario must end in flexion.
        contact_theta_max_negative: [("contact.theta_max_deg", "-5")]
            => "contact.theta_max_deg" = "-5", allowed ["180"];
        /// ... and at most at 180°.
        contact_theta_max_above_180: [("contact.theta_max_deg", "190")]
            => "contact.theta_max_deg" = "190", allowed ["180"];
        /// A zero output spacing.
        contact_step_zero: [("contact.step_deg", "0")]
            => "contact.step_deg" = "0", allowed ["0.001 to 15"];
        /// A spacing so fine that the grid would not fit in memory.
        contact_step_too_fine: [("contact.step_deg", "1e-9")]
            => "contact.step_deg" = "1e-9", allowed ["0.001 to 15"];
        /// An output spacing above 15°.
        contact_step_too_large: [("contact.step_deg", "20")]
            => "contact.step_deg" = "20", allowed ["0.001 to 15"];
        /// Snapshots every 0°.
        snapshot_every_zero: [("contact.snapshot_every_deg", "0")]
            => "contact.snapshot_every_deg" = "0", allowed [">= 1"];
        /// O at the tibial ellipse's centre.
        r0_zero: [("contact.r0_mm", "0")]
            => "contact.r0_mm" = "0", allowed ["> 0"];
        /// A degenerate extension facet.
        model1_extension_radius_zero: [("contact.model1.extension_radius_mm", "0")]
            => "contact.model1.extension_radius_mm" = "0", allowed ["> 0"];
        /// A negative flexion facet.
        model1_flexion_radius_negative: [("contact.model1.flexion_radius_mm", "-21")]
            => "contact.model1.flexion_radius_mm" = "-21", allowed ["> 0"];
        /// A facet switch outside the contact scenario's range (−5° to 120°).
        model1_switch_after_range: [("contact.model1.switch_deg", "130")]
            => "contact.model1.switch_deg" = "130", allowed ["-5 to 120"];
        /// ... or before it.
        model1_switch_before_range: [("contact.model1.switch_deg", "-10")]
            => "contact.model1.switch_deg" = "-10", allowed ["-5 to 120"];
        /// A zero roll/slide ratio.
        model1_roll_slide_ratio_zero: [("contact.model1.roll_slide_ratio", "0")]
            => "contact.model1.roll_slide_ratio" = "0", allowed [">"];
        /// A degenerate Model 2 ellipse.
        model2_major_zero: [("contact.model2.major_mm", "0")]
            => "contact.model2.major_mm" = "0", allowed ["> 0"];
        /// A negative Model 2 minor semi-axis.
        model2_minor_negative: [("contact.model2.minor_mm", "-21.1")]
            => "contact.model2.minor_mm" = "-21.1", allowed ["> 0"];
        /// Model 2: a minor semi-axis larger than the major; the message quotes the major.
        model2_minor_above_major: [("contact.model2.minor_mm", "30")]
            => "contact.model2.minor_mm" = "30", allowed ["contact.model2.major_mm = 25.3"];
        /// Model 2: a major semi-axis shrunk below the minor is reported on the minor.
        model2_major_below_minor: [("contact.model2.major_mm", "20")]
            => "contact.model2.minor_mm" = "21.1", allowed ["contact.model2.major_mm = 20"];
        /// A degenerate Model 3 femoral ellipse.
        model3_femur_major_zero: [("contact.model3.femur_major_mm", "0")]
            => "contact.model3.femur_major_mm" = "0", allowed ["> 0"];
        /// A negative Model 3 femoral minor semi-axis.
        model3_femur_minor_negative: [("contact.model3.femur_minor_mm", "-1")]
            => "contact.model3.femur_minor_mm" = "-1", allowed ["> 0"];
        /// Model 3: femoral minor larger than the major.
        model3_femur_minor_above_major: [("contact.model3.femur_minor_mm", "40")]
            => "contact.model3.femur_minor_mm" = "40", allowed ["contact.model3.femur_major_mm = 33.6"];
        /// A degenerate Model 3 tibial ellipse.
        model3_tibia_major_zero: [("contact.model3.tibia_major_mm", "0")]
            => "contact.model3.tibia_major_mm" = "0", allowed ["> 0"];
        /// A zero Model 3 tibial minor semi-axis.
        model3_tibia_minor_zero: [("contact.model3.tibia_minor_mm", "0")]
            => "contact.model3.tibia_minor_mm" = "0", allowed ["> 0"];
        /// Model 3: tibial minor larger than the major.
        model3_tibia_minor_above_major: [("contact.model3.tibia_minor_mm", "28.9")]
            => "contact.model3.tibia_minor_mm" = "28.9", allowed ["contact.model3.tibia_major_mm = 28.8"];
        /// No Eq. 7a coefficients.
        eq7_roll_empty: [("contact.model3.eq7_roll", "[]")]
            => "contact.model3.eq7_roll" = "[]", allowed ["1 to 8"];
        /// s_roll(θ) = θ²: ds_roll/dθ = 2θ changes sign at 0, inside −5°..120°, so λ blows up.
        eq7_roll_derivative_changes_sign: [("contact.model3.eq7_roll", "[0, 0, 1]")]
            => "contact.model3.eq7_roll" = "[0.0, 0.0, 1.0]", allowed ["-5.0° to 120.0°"];
        /// A constant s_roll: ds_roll/dθ = 0 everywhere.
        eq7_roll_constant: [("contact.model3.eq7_roll", "[0.5]")]
            => "contact.model3.eq7_roll" = "[0.5]", allowed ["-5.0° to 120.0°"];
        /// Nine Eq. 7b coefficients.
        eq7_slide_too_many: [("contact.model3.eq7_slide", "[0, 0, 0, 0, 0, 0, 0, 0, 0]")]
            => "contact.model3.eq7_slide" = "[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]", allowed ["1 to 8"];
        /// A negative first η of the sweep.
        eta_sweep_min_negative: [("eta_sweep.eta_min_kg_per_m", "-0.1")]
            => "eta_sweep.eta_min_kg_per_m" = "-0.1", allowed [">= 0"];
        /// A sweep that ends before it starts; the message quotes its start.
        eta_sweep_max_below_min: [("eta_sweep.eta_min_kg_per_m", "1"), ("eta_sweep.eta_max_kg_per_m", "0.5")]
            => "eta_sweep.eta_max_kg_per_m" = "0.5", allowed [">= eta_min_kg_per_m = 1"];
        /// A zero η step.
        eta_sweep_step_zero: [("eta_sweep.eta_step_kg_per_m", "0")]
            => "eta_sweep.eta_step_kg_per_m" = "0", allowed [">= 0.001"];
        /// 0 to 2 kg/m every 0.0001 kg/m is 20001 runs.
        eta_sweep_too_many_runs: [("eta_sweep.eta_step_kg_per_m", "0.0001")]
            => "eta_sweep.eta_step_kg_per_m" = "0.0001", allowed ["at most 1000 runs"];
        /// A zero scene interval.
        scene_dt_zero: [("recording.scene_dt_s", "0")]
            => "recording.scene_dt_s" = "0", allowed ["> 0"];
        /// A zero size limit.
        max_output_zero: [("recording.max_output_mib", "0")]
            => "recording.max_output_mib" = "0", allowed ["> 0"];
        /// A negative size limit.
        max_output_negative: [("recording.max_output_mib", "-8192")]
            => "recording.max_output_mib" = "-8192", allowed ["> 0"];
    }

    /// The defaults are valid, and so are the documented boundary values that are allowed.
    #[test]
    fn defaults_and_allowed_boundaries_are_valid() {
        Params::default().validate().expect("defaults are valid");
        for edits in [
            &[("trajectory.t_cruise_s", "0")][..],
            &[
                ("leg.foot_mass_kg", "0"),
                ("leg.j_o_kg_m2", "0"),
                ("leg.gravity_m_s2", "0"),
            ],
            &[("exo.eta_kg_per_m", "0")],
            // The widest trajectory, with an s_roll fit that stays monotone there (the default
            // fit's slope changes sign below −26° and above 140°, see `eq7_roll_*`).
            &[
                ("trajectory.theta_start_deg", "-90"),
                ("trajectory.theta_end_deg", "180"),
                ("contact.model3.eq7_roll", "[0, -1]"),
            ],
            &[("trajectory.dt_s", "2")],
            &[("exo.theta_align_deg", "-5")],
            &[("exo.theta_align_deg", "115")],
            &[("contact.theta_min_deg", "0")],
            &[("contact.step_deg", "15")],
            &[("contact.model2.minor_mm", "25.3")],
            &[("contact.initial_contact_x_mm", "-1000")],
            &[("eta_sweep.eta_min_kg_per_m", "2")],
        ] {
            params(edits)
                .validate()
                .unwrap_or_else(|e| panic!("{edits:?} is within the documented ranges: {e}"));
        }
    }

    /// A zero-length cruise and a massless foot run (boundaries of `>= 0` ranges).
    #[test]
    fn zero_cruise_and_massless_foot_are_valid() {
        let p = params(&[
            ("trajectory.t_cruise_s", "0"),
            ("leg.foot_mass_kg", "0"),
            ("dt", "0.01"),
        ]);
        let model = Model::new(p).expect("valid");
        let n = FlexionRun::new(&model, false)
            .and_then(|r| r.collect_all())
            .expect("runs")
            .len();
        // T = 1 s every 0.01 s, both ends included.
        assert_eq!(n, 101);
    }

    /// `contact.model1.roll_slide_ratio` is documented as "> 0": below 1 (λ < 0) the contact moves
    /// forwards on the flat tibia while the femur rolls back, which Model 1 can still integrate.
    #[test]
    fn roll_slide_ratio_follows_its_documented_range() {
        assert_eq!(documented_range("contact.model1.roll_slide_ratio"), "> 0");
        validation_ok(&[("contact.model1.roll_slide_ratio", "0.3")]);
        let e = validation_error(&[("contact.model1.roll_slide_ratio", "0")]);
        assert_out_of_range(&e, "contact.model1.roll_slide_ratio", "0", &["> 0"]);
    }

    /// `recording.scene_dt_s` is documented as "> 0"; below dt_s the scene is logged at every
    /// sample.
    #[test]
    fn scene_dt_follows_its_documented_range() {
        assert_eq!(documented_range("recording.scene_dt_s"), "> 0");
        validation_ok(&[
            ("trajectory.dt_s", "0.01"),
            ("recording.scene_dt_s", "0.001"),
        ]);
        let e = validation_error(&[("recording.scene_dt_s", "0")]);
        assert_out_of_range(&e, "recording.scene_dt_s", "0", &["> 0"]);
    }

    /// "at most 1000 runs": 0 to 1000 kg/m every 1 kg/m is 1001 runs, both ends included.
    #[test]
    fn eta_sweep_run_limit_counts_both_ends() {
        let p = params(&[
            ("eta_sweep.eta_max_kg_per_m", "1000"),
            ("eta_sweep.eta_step_kg_per_m", "1"),
        ]);
        assert_eq!(kneesim::sweep::eta_values(&p).len(), 1001);
        let e = p
            .validate()
            .expect_err("1001 runs exceed the documented 1000");
        assert_out_of_range(&e, "eta_sweep.eta_step_kg_per_m", "1", &["1000 runs"]);
    }
}

// ---------------------------------------------------------------------------------------------
// 2. NaN and infinity (TOML allows both), in scalars, optional keys and arrays
// ---------------------------------------------------------------------------------------------

mod non_finite {
    use super::*;

    #[test]
    fn nan_in_a_float() {
        let e = toml_error("[exo]\neta_kg_per_m = nan\n");
        assert_out_of_range(&e, "exo.eta_kg_per_m", "NaN", &["finite"]);
    }

    #[test]
    fn positive_infinity_in_a_float() {
        let e = toml_error("[trajectory]\ndt_s = inf\n");
        assert_out_of_range(&e, "trajectory.dt_s", "inf", &["finite"]);
    }

    #[test]
    fn negative_infinity_in_a_float() {
        let e = toml_error("[leg]\ngravity_m_s2 = -inf\n");
        assert_out_of_range(&e, "leg.gravity_m_s2", "-inf", &["finite"]);
    }

    /// Non-finite values are rejected even where any finite value is allowed.
    #[test]
    fn nan_where_any_finite_value_is_allowed() {
        let e = toml_error("[contact]\ninitial_contact_x_mm = -nan\n");
        assert_out_of_range(&e, "contact.initial_contact_x_mm", "NaN", &["finite"]);
    }

    #[test]
    fn nan_in_a_nested_section() {
        let e = toml_error("[contact.model1]\nswitch_deg = nan\n");
        assert_out_of_range(&e, "contact.model1.switch_deg", "NaN", &["finite"]);
    }

    #[test]
    fn nan_in_an_optional_key() {
        let e = toml_error("[exo]\ntheta_align_deg = nan\n");
        assert_out_of_range(&e, "exo.theta_align_deg", "NaN", &["finite"]);
        let e = toml_error("[knee]\nr_pj_mm = +inf\n");
        assert_out_of_range(&e, "knee.r_pj_mm", "inf", &["finite"]);
    }

    /// The message names the array element.
    #[test]
    fn nan_inside_an_array() {
        let e = toml_error("[knee]\neq8_mm = [263.59, -0.825, nan]\n");
        assert_out_of_range(&e, "knee.eq8_mm[2]", "NaN", &["finite"]);
    }

    #[test]
    fn infinity_inside_a_nested_array() {
        let e = toml_error("[contact.model3]\neq7_slide = [0.0, -inf, 1]\n");
        assert_out_of_range(&e, "contact.model3.eq7_slide[1]", "-inf", &["finite"]);
    }

    /// `--set` takes the same literals.
    #[test]
    fn non_finite_through_set() {
        let e = validation_error(&[("eta", "inf")]);
        assert_out_of_range(&e, "exo.eta_kg_per_m", "inf", &["finite"]);
        let e = validation_error(&[("contact.model3.eq7_roll", "[0, nan]")]);
        assert_out_of_range(&e, "contact.model3.eq7_roll[1]", "NaN", &["finite"]);
    }

    /// A float that overflows is a parse error, not a silent infinity.
    #[test]
    fn overflowing_float() {
        let e = toml_error("[exo]\neta_kg_per_m = 1e400\n");
        assert!(matches!(e, InputError::Parse { .. }), "{e:?}");
        let mut p = Params::default();
        let e = p.set("eta", "1e400").expect_err("overflow");
        assert_bad_value(&e, "exo.eta_kg_per_m", "1e400", &[">= 0"]);
    }
}

// ---------------------------------------------------------------------------------------------
// 3. TOML-level errors: unknown keys and sections, wrong types
// ---------------------------------------------------------------------------------------------

mod toml_errors {
    use super::*;

    /// A typo in a unit suffix gets the full key as suggestion.
    #[test]
    fn unknown_key_suggests_the_nearest_key() {
        let e = toml_error("[exo]\neta_kg_per_mm = 1\n");
        assert_eq!(
            e,
            InputError::UnknownKey {
                key: "exo.eta_kg_per_mm".into(),
                suggestion: Some("exo.eta_kg_per_m".into()),
            }
        );
        let msg = e.to_string();
        assert!(msg.contains("`exo.eta_kg_per_mm`"), "{msg}");
        assert!(msg.contains("did you mean `exo.eta_kg_per_m`?"), "{msg}");
    }

    /// A key without its unit suffix gets the key with it.
    #[test]
    fn unknown_key_without_unit_suffix() {
        let e = toml_error("[trajectory]\ndt = 0.01\n");
        assert_eq!(
            e,
            InputError::UnknownKey {
                key: "trajectory.dt".into(),
                suggestion: Some("trajectory.dt_s".into()),
            }
        );
    }

    /// The example: `[exo] etaa = 1` must suggest `exo.eta_kg_per_m`.
    #[test]
    fn unknown_key_short_typo_suggests_the_key() {
        let e = toml_error("[exo]\netaa = 1\n");
        let InputError::UnknownKey { key, .. } = &e else {
            panic!("expected UnknownKey, got {e:?}");
        };
        assert_eq!(key, "exo.etaa");
        assert!(e.to_string().contains("exo.eta_kg_per_m"), "{e}");
    }

    /// An unknown section, with and without a near match.
    #[test]
    fn unknown_section() {
        let e = toml_error("[foo]\nx = 1\n");
        assert_eq!(
            e,
            InputError::UnknownKey {
                key: "foo".into(),
                suggestion: None,
            }
        );
        assert!(e.to_string().contains("kneesim params"), "{e}");
        let e = toml_error("[exoo]\neta_kg_per_m = 1\n");
        assert_eq!(
            e,
            InputError::UnknownKey {
                key: "exoo".into(),
                suggestion: Some("exo".into()),
            }
        );
    }

    /// An unknown subsection of a known section.
    #[test]
    fn unknown_subsection() {
        let e = toml_error("[contact.model4]\nmajor_mm = 1\n");
        let InputError::UnknownKey { key, suggestion } = &e else {
            panic!("expected UnknownKey, got {e:?}");
        };
        assert_eq!(key, "contact.model4");
        let s = suggestion.as_deref().expect("a near match exists");
        assert!(s.starts_with("contact.model"), "{s}");
        assert!(
            FIELDS.iter().any(|f| f.path.starts_with(&format!("{s}."))),
            "{s}"
        );
    }

    /// A section given as a value.
    #[test]
    fn section_given_as_a_value() {
        let e = toml_error("exo = 1\n");
        assert_bad_value(&e, "exo", "1", &["table"]);
    }

    /// Wrong types are rejected, and the message quotes the offending value.
    #[test]
    fn wrong_type_is_rejected() {
        for (text, value) in [
            ("[exo]\neta_kg_per_m = \"abc\"\n", "abc"),
            ("[exo]\neta_kg_per_m = true\n", "true"),
            ("[knee]\neq8_mm = 5\n", "5"),
            ("[knee]\neq8_mm = [1, \"a\"]\n", "a"),
            ("[knee]\nr_source = \"eq9\"\n", "eq9"),
        ] {
            let e = toml_error(text);
            assert!(
                matches!(e, InputError::Parse { .. } | InputError::BadValue { .. }),
                "{text}: {e:?}"
            );
            assert!(e.to_string().contains(value), "{text}: {e}");
        }
    }

    /// The issue: errors name the field, the value and the allowed range — wrong types too.
    #[test]
    fn wrong_type_names_the_field_and_range() {
        for (text, field) in [
            ("[exo]\neta_kg_per_m = \"abc\"\n", "exo.eta_kg_per_m"),
            ("[knee]\neq8_mm = 5\n", "knee.eq8_mm"),
            ("[knee]\nr_source = \"eq9\"\n", "knee.r_source"),
            (
                "[contact.model2]\nmajor_mm = true\n",
                "contact.model2.major_mm",
            ),
            // Currently "invalid type: unit variant, expected string only": not even the value.
            ("[exo]\nassembly = 1\n", "exo.assembly"),
        ] {
            let msg = toml_error(text).to_string();
            assert!(msg.contains(field), "{text}: `{msg}` names no field");
            assert!(
                msg.contains(documented_range(field)),
                "{text}: `{msg}` gives no range"
            );
        }
    }

    /// Broken TOML is a parse error; read from a file, the error names the file.
    #[test]
    fn syntax_error_names_the_file() {
        assert!(matches!(toml_error("[exo\n"), InputError::Parse { .. }));
        let dir = TempDir::new().unwrap();
        let path = dir.path().join("broken.toml");
        std::fs::write(&path, "[exo\neta_kg_per_m = 1\n").unwrap();
        let e = Params::from_file(&path).expect_err("broken");
        assert!(matches!(e, InputError::ParseIn { .. }), "{e:?}");
        assert!(e.to_string().contains("broken.toml"), "{e}");
    }

    /// A missing file.
    #[test]
    fn missing_file() {
        let dir = TempDir::new().unwrap();
        let path = dir.path().join("nope.toml");
        let e = Params::from_file(&path).expect_err("missing");
        assert!(matches!(e, InputError::ParamsFile { .. }), "{e:?}");
        assert!(e.to_string().contains("nope.toml"), "{e}");
    }

    /// `--set` with a wrong type names the field and gives its documented range.
    #[test]
    fn set_wrong_type() {
        for (key, value) in [
            ("exo.eta_kg_per_m", "\"abc\""),
            ("exo.eta_kg_per_m", "true"),
            ("exo.eta_kg_per_m", "1.2.3"),
            ("knee.eq8_mm", "5"),
            ("knee.r_source", "eq9"),
            ("exo.assembly", "3"),
        ] {
            let mut p = Params::default();
            let e = p.set(key, value).expect_err("wrong type");
            assert_bad_value(&e, key, value, &[documented_range(key)]);
            assert_eq!(
                p,
                Params::default(),
                "a rejected --set leaves the parameters alone"
            );
        }
    }

    /// `--set` with an unknown key suggests the nearest key.
    #[test]
    fn set_unknown_key() {
        let e = resolve_key("exo.etaa_kg_per_m").expect_err("unknown");
        assert_eq!(
            e,
            InputError::UnknownKey {
                key: "exo.etaa_kg_per_m".into(),
                suggestion: Some("exo.eta_kg_per_m".into()),
            }
        );
        let mut p = Params::default();
        let e = p.set("trajectory.dtt_s", "0.01").expect_err("unknown");
        assert!(
            e.to_string().contains("did you mean `trajectory.dt_s`?"),
            "{e}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 4. Geometry checks (`Model::new`)
// ---------------------------------------------------------------------------------------------

mod geometry {
    use super::*;

    /// The BJK's lower link must reach from K (= Ci at the fitting) to O: L ≥ r(θ_align).
    #[test]
    fn lower_link_shorter_than_bjk_radius() {
        let e = geometry_error(&[("exo.lower_link_length_m", "0.2")]);
        let l2 = eq8_r_align_m(&Params::default());
        assert_out_of_range(
            &e,
            "exo.lower_link_length_m",
            "0.2",
            &[&format!("{l2:.6}"), "BJK", "theta_align"],
        );
    }

    /// The PJ's lower link must reach its (constant) radius.
    #[test]
    fn lower_link_shorter_than_pj_radius() {
        let e = geometry_error(&[("knee.r_pj_mm", "500")]);
        assert_out_of_range(&e, "exo.lower_link_length_m", "0.37", &["0.500000", "PJ"]);
    }

    /// r = 100 − 100θ mm vanishes at θ = 1 rad ≈ 57.296°; the first sample past it is named.
    #[test]
    fn radius_not_positive_on_the_trajectory() {
        let e = geometry_error(&[("knee.eq8_mm", "[100, -100]")]);
        let InputError::OutOfRange {
            field,
            value,
            allowed,
        } = &e
        else {
            panic!("expected OutOfRange, got {e:?}");
        };
        assert_eq!(field, "knee.eq8_mm");
        let r: f64 = value.parse().expect("r in mm");
        assert!(r <= 0.0, "{e}");
        assert!(allowed.contains("r(θ) > 0"), "{e}");
        let theta: f64 = between(allowed, "at θ = ", "°").parse().unwrap();
        // Samples are 1 ms apart and θ̇ ≤ 80°/s: the first bad one is within 0.08° of the root.
        let root = 1f64.to_degrees();
        assert!((root - 1e-3..=root + 0.081).contains(&theta), "θ = {theta}");
        assert!((eq8_mm(&[100.0, -100.0], theta.to_radians()) - r).abs() < 2e-3);
    }

    /// With L₁ = 1 mm the dyad reaches only |L₂ − L₁| to L₂ + L₁ around Ci, and the BJK's O
    /// leaves that annulus as soon as r(θ) grows past r(θ_align) + ~L₁. The message names the
    /// posture (θ, t, knee) and the lengths; we re-derive all of them.
    #[test]
    fn unreachable_exoskeleton_names_posture_and_lengths() {
        let p = params(&[("exo.upper_link_length_m", "0.001")]);
        let e = geometry_error(&[("exo.upper_link_length_m", "0.001")]);
        let msg = e.to_string();
        let InputError::Unreachable {
            posture,
            ao_m,
            l1_m,
            l2_m,
            min_m,
            max_m,
        } = &e
        else {
            panic!("expected Unreachable, got {e:?}");
        };
        let l2 = eq8_r_align_m(&p);
        assert_eq!(*l1_m, 0.001);
        assert!((l2_m - l2).abs() < 1e-12, "L2 = {l2_m}, r(θ_align) = {l2}");
        assert!((min_m - (l2 - 0.001)).abs() < 1e-12 && (max_m - (l2 + 0.001)).abs() < 1e-12);
        assert!(!(*min_m..=*max_m).contains(ao_m), "{msg}");

        let (theta_deg, t, knee) = parse_posture(posture);
        assert_eq!(
            knee, "BJK",
            "the PJ keeps |AO| ≤ L1 + r by the triangle inequality"
        );
        let times = grid_times(&p.trajectory);
        let i = times
            .iter()
            .position(|&ti| (ti - t).abs() < 5e-5 + 1e-12)
            .expect("t is a sample");
        let theta = trapezoid_theta(&p.trajectory, times[i]);
        assert!(
            (theta.to_degrees() - theta_deg).abs() < 6e-4,
            "θ({t}) = {}",
            theta.to_degrees()
        );
        let ao = ao_distance(0.001, eq8_mm(&p.knee.eq8_mm, theta) * 1e-3, theta);
        assert!((ao - ao_m).abs() < 1e-12, "|AO| = {ao} vs {ao_m}");
        assert!(ao > l2 + 0.001 || ao < l2 - 0.001);
        // It is the first such sample.
        for &tj in &times[..i] {
            let th = trapezoid_theta(&p.trajectory, tj);
            let ao = ao_distance(0.001, eq8_mm(&p.knee.eq8_mm, th) * 1e-3, th);
            assert!(
                (l2 - 0.001 - 1e-12..=l2 + 0.001 + 1e-12).contains(&ao),
                "t = {tj}"
            );
        }
        for part in [
            format!("θ = {theta_deg:.3}°"),
            format!("t = {t:.4} s"),
            "L1 = 0.001000 m".to_owned(),
            format!("L2 = {l2:.6} m"),
        ] {
            assert!(msg.contains(&part), "`{msg}` lacks `{part}`");
        }
    }

    /// Every `section.key` an error message tells the user to change must exist.
    #[test]
    fn unreachable_message_names_existing_keys() {
        let msg = geometry_error(&[("exo.upper_link_length_m", "0.001")]).to_string();
        let advice = msg
            .split("change ")
            .nth(1)
            .expect("the message gives advice");
        for word in advice.split([' ', ',']) {
            if word.contains('.') && word.contains('_') {
                assert!(
                    FIELDS.iter().any(|f| f.path == word),
                    "`{word}` is not a key: {msg}"
                );
            }
        }
        assert!(advice.contains("exo.upper_link_length_m"), "{msg}");
    }

    /// flexion.rrd drives the Model 3 condyle over the trajectory. θ_end = 135° and θ_start =
    /// −20° are inside every documented range (and the default s_roll fit keeps its slope from
    /// −26° to 140°), so a model that validates must run with the condyle — or validation must
    /// refuse it, naming the trajectory, before any work starts.
    #[test]
    fn validated_trajectory_is_followed_by_the_condyle() {
        for edit in [
            ("trajectory.theta_end_deg", "135"),
            ("trajectory.theta_start_deg", "-20"),
        ] {
            match Model::new(params(&[edit, ("dt", "0.01")])) {
                Err(e) => assert!(e.to_string().contains(edit.0), "{edit:?}: {e}"),
                Ok(model) => {
                    let run = FlexionRun::new(&model, true).and_then(|r| r.collect_all());
                    if let Err(e) = run {
                        panic!("{edit:?} validated but the condyle run failed: {e:#}");
                    }
                }
            }
        }
    }

    /// A sliding law under which Model 3's contact cannot move at all is named as such.
    /// s_slide = 5θ gives λ ≈ 1 + 5/(−0.926) < 0 near θ = 0: the contact cannot move.
    #[test]
    fn model3_sliding_law_that_stops_the_contact() {
        for r_source in ["eq8", "model3"] {
            let e = geometry_error(&[
                ("r_source", r_source),
                ("contact.model3.eq7_slide", "[0, 5]"),
            ]);
            match &e {
                InputError::OutOfRange { field, allowed, .. } => {
                    assert_eq!(field, "contact.model3.eq7_slide", "{e}");
                    assert!(allowed.contains("λ") && allowed.contains("θ = 0"), "{e}");
                }
                other => panic!("expected OutOfRange, got {other:?}"),
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 5. Sample counts, output size and output directories
// ---------------------------------------------------------------------------------------------

mod output {
    use super::*;

    /// dt = 0.5 µs over 2 s is 4 000 001 samples: far more than 8192 MiB of recordings.
    #[test]
    fn too_many_samples_says_how_much() {
        let model = Model::new(params(&[("dt", "5e-7")])).expect("valid per field");
        let e = check_size(&model.params, &RecordingKind::ALL).expect_err("too large");
        let InputError::TooLarge {
            dt,
            samples,
            need_mib,
            limit_mib,
            min_dt,
            ..
        } = e
        else {
            panic!("expected TooLarge, got {e:?}");
        };
        assert_eq!((dt, samples, limit_mib), (5e-7, 4_000_001, 8192.0));
        assert!(need_mib > limit_mib && min_dt.is_some_and(|m| m > dt));
        let msg = e.to_string();
        for part in [
            "trajectory.dt_s",
            "4000001 samples",
            "MiB",
            "recording.max_output_mib = 8192 MiB",
        ] {
            assert!(msg.contains(part), "`{msg}` lacks `{part}`");
        }
        // The same model with only the small contact recording fits.
        check_size(&model.params, &[RecordingKind::Contact])
            .expect("contact.rrd does not depend on dt");
    }

    /// The defaults fit the default limit; a 1 MiB limit does not fit 2001 samples of flexion.
    #[test]
    fn size_limit_is_the_configured_one() {
        let model = Model::new(Params::default()).unwrap();
        check_size(&model.params, &RecordingKind::ALL).expect("defaults fit");
        let model = Model::new(params(&[("recording.max_output_mib", "1")])).unwrap();
        let e =
            check_size(&model.params, &[RecordingKind::Flexion]).expect_err("1 MiB is too little");
        assert!(
            matches!(e, InputError::TooLarge { samples: 2001, .. }),
            "{e:?}"
        );
        assert!(
            e.to_string().contains("recording.max_output_mib = 1 MiB"),
            "{e}"
        );
    }

    /// When what does not depend on dt is already too large, no dt is suggested.
    #[test]
    fn no_dt_is_suggested_when_dt_cannot_help() {
        let p = params(&[("recording.max_output_mib", "1")]);
        let e = check_size(&p, &[RecordingKind::Contact]).expect_err("contact.rrd alone is ~3 MiB");
        assert!(
            matches!(e, InputError::TooLarge { min_dt: None, .. }),
            "{e:?}"
        );
        let msg = e.to_string();
        assert!(
            msg.contains("contact.step_deg") && !msg.contains("dt_s >="),
            "{msg}"
        );
    }

    /// "use dt_s >= X": X must actually fit.
    #[test]
    fn suggested_dt_fits() {
        let mut p = params(&[("recording.max_output_mib", "1")]);
        let model = Model::new(p.clone()).unwrap();
        let Err(InputError::TooLarge {
            min_dt: Some(min_dt),
            ..
        }) = check_size(&model.params, &[RecordingKind::Flexion])
        else {
            panic!("expected TooLarge with a suggested dt");
        };
        p.set("dt", &format!("{min_dt:?}")).unwrap();
        let model = Model::new(p).unwrap();
        check_size(&model.params, &[RecordingKind::Flexion]).expect("the suggested dt fits");
    }

    /// dt = 1e-20 s is 2·10²⁰ samples. It must be refused, not turned into an empty run.
    #[test]
    fn absurdly_small_dt_is_refused() {
        for dt in ["1e-20", "1e-300"] {
            let outcome = Model::new(params(&[("dt", dt)]))
                .and_then(|m| check_size(&m.params, &RecordingKind::ALL).map(|()| m.grid.len()));
            match outcome {
                Err(e) => assert!(e.to_string().contains("trajectory.dt_s"), "{e}"),
                Ok(n) => panic!("dt = {dt} accepted with {n} samples"),
            }
        }
    }

    /// Validation comes before any work: a hopeless dt is refused quickly, not after a geometry
    /// pass over 2·10¹² samples.
    #[test]
    fn tiny_dt_is_refused_before_any_work() {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let r = Model::new(params(&[("dt", "1e-12")]))
                .and_then(|m| check_size(&m.params, &RecordingKind::ALL));
            let _ = tx.send(r.map_err(|e| e.to_string()));
        });
        let r = rx
            .recv_timeout(Duration::from_secs(10))
            .expect("refused within 10 s");
        let e = r.expect_err("refused");
        assert!(e.contains("trajectory.dt_s") && e.contains("MiB"), "{e}");
    }

    /// An output directory under a regular file cannot be created.
    #[test]
    fn output_dir_under_a_file() {
        let tmp = TempDir::new().unwrap();
        let blocker = tmp.path().join("blocker");
        std::fs::write(&blocker, "not a directory").unwrap();
        let dir = blocker.join("out");
        let e = check_output_dir(&dir).expect_err("not writable");
        let InputError::OutputDir { path, reason } = &e else {
            panic!("expected OutputDir, got {e:?}");
        };
        assert_eq!(path, &dir.display().to_string());
        assert!(!reason.is_empty());
        assert!(e.to_string().contains("not writable"), "{e}");
        assert_eq!(file_names(tmp.path()), ["blocker"]);
    }

    /// A missing directory is created, and the write probe leaves nothing behind.
    #[test]
    fn output_dir_is_created_and_left_empty() {
        let tmp = TempDir::new().unwrap();
        let dir = tmp.path().join("a/b/c");
        check_output_dir(&dir).expect("creatable");
        assert!(dir.is_dir());
        assert!(file_names(&dir).is_empty(), "{:?}", file_names(&dir));
    }

    /// A failing writer leaves neither the target nor a temporary file, and an existing target
    /// is untouched.
    #[test]
    fn failed_write_leaves_nothing_partial() {
        let tmp = TempDir::new().unwrap();
        let r = write_atomically(tmp.path(), "x.rrd", 1, |_| -> anyhow::Result<()> {
            anyhow::bail!("boom")
        });
        assert!(r.unwrap_err().to_string().contains("boom"));
        assert!(
            file_names(tmp.path()).is_empty(),
            "{:?}",
            file_names(tmp.path())
        );

        std::fs::write(tmp.path().join("x.rrd"), "old").unwrap();
        let r = write_atomically(tmp.path(), "x.rrd", 1, |_| -> anyhow::Result<()> {
            anyhow::bail!("boom")
        });
        assert!(r.is_err());
        assert_eq!(file_names(tmp.path()), ["x.rrd"]);
        assert_eq!(
            std::fs::read_to_string(tmp.path().join("x.rrd")).unwrap(),
            "old"
        );
    }

    /// A successful write leaves exactly the target, holding what was logged.
    #[test]
    fn successful_write_leaves_only_the_target() {
        let tmp = TempDir::new().unwrap();
        let (path, value) = write_atomically(tmp.path(), "x.rrd", 7, |rec| {
            rec.log_static("note", &rerun::TextDocument::new("hello"))?;
            Ok(42)
        })
        .expect("written");
        assert_eq!((path, value), (tmp.path().join("x.rrd"), 42));
        assert_eq!(file_names(tmp.path()), ["x.rrd"]);
        let text = kneesim::RecordingFile::open(tmp.path().join("x.rrd"))
            .and_then(|f| f.text("note"))
            .expect("readable");
        assert_eq!(text, "hello");
    }
}

// ---------------------------------------------------------------------------------------------
// 6. Round trips: TOML, FIELDS, `set`
// ---------------------------------------------------------------------------------------------

mod round_trip {
    use super::*;

    /// Keys that may be absent (their default is derived from other keys).
    const OPTIONAL: [&str; 2] = ["exo.theta_align_deg", "knee.r_pj_mm"];

    /// Dotted paths of every leaf value of a table (arrays are leaves).
    fn leaf_paths(table: &toml::Table, prefix: &str, out: &mut BTreeSet<String>) {
        for (k, v) in table {
            let path = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(t) => leaf_paths(t, &path, out),
                _ => {
                    out.insert(path);
                }
            }
        }
    }

    #[test]
    fn defaults_round_trip_through_commented_toml() {
        let text = Params::default().to_commented_toml();
        assert_eq!(
            Params::from_toml_str(&text).expect("parses"),
            Params::default()
        );
    }

    /// Non-default values, the optional keys present and the other enum variants survive too.
    #[test]
    fn edited_values_round_trip() {
        let p = params(&[
            ("exo.theta_align_deg", "12.5"),
            ("knee.r_pj_mm", "250"),
            ("knee.r_source", "model3"),
            ("exo.assembly", "nearest_ci"),
            ("eta", "1.25"),
            ("dt", "1e-7"),
            ("knee.eq8_mm", "[263.59, -0.825, 26.542]"),
            ("contact.initial_contact_x_mm", "-12345.678"),
            ("leg.j_o_kg_m2", "0.1"),
        ]);
        assert_eq!(p.knee.r_source, RSource::Model3);
        assert_eq!(p.exo.assembly, Assembly::NearestCi);
        let back = Params::from_toml_str(&p.to_commented_toml()).expect("parses");
        assert_eq!(back, p);
        assert_eq!(back.trajectory.dt_s, 1e-7);
    }

    /// A large but valid float (any value > 1 is a valid `singular_condition`).
    #[test]
    fn large_float_round_trips() {
        let p = params(&[("exo.singular_condition", "1e20")]);
        p.validate().expect("valid");
        let back = Params::from_toml_str(&p.to_commented_toml()).expect("parses");
        assert_eq!(back, p);
    }

    /// FIELDS documents exactly the keys the parameters serialise to (plus the optional ones),
    /// each once.
    #[test]
    fn fields_cover_the_struct_exactly() {
        let mut serialised = BTreeSet::new();
        leaf_paths(&Params::default().to_table(), "", &mut serialised);
        let documented: BTreeSet<String> = FIELDS.iter().map(|f| f.path.to_owned()).collect();
        assert_eq!(documented.len(), FIELDS.len(), "duplicate FieldDoc");
        for f in FIELDS {
            assert!(
                serialised.contains(f.path) || OPTIONAL.contains(&f.path),
                "{} is documented but not a parameter",
                f.path
            );
            assert!(
                !f.doc.is_empty() && !f.range.is_empty(),
                "{} is undocumented",
                f.path
            );
        }
        for s in &serialised {
            assert!(documented.contains(s), "{s} has no FieldDoc");
        }
        // With the optional keys present, the two sets coincide.
        let p = params(&[("exo.theta_align_deg", "0"), ("knee.r_pj_mm", "260")]);
        let mut all = BTreeSet::new();
        leaf_paths(&p.to_table(), "", &mut all);
        assert_eq!(all, documented);
    }

    /// Every key appears in the commented TOML under its section with its range; optional keys
    /// appear commented out with the value they stand for.
    #[test]
    fn commented_toml_documents_every_key() {
        let text = Params::default().to_commented_toml();
        for f in FIELDS {
            let (section, key) = f.path.rsplit_once('.').unwrap();
            let body = text
                .split(&format!("\n[{section}]\n"))
                .nth(1)
                .unwrap_or_else(|| panic!("no [{section}]"));
            let body = body.split("\n[").next().unwrap();
            assert!(
                body.contains(&format!("(allowed: {})", f.range)),
                "{}",
                f.path
            );
            let prefix = if OPTIONAL.contains(&f.path) { "# " } else { "" };
            assert!(
                body.lines()
                    .any(|l| l.starts_with(&format!("{prefix}{key} = "))),
                "{} has no `{prefix}{key} = ` line",
                f.path
            );
        }
        // θ_align stands for θ_start, r_pj for Eq. 8 at θ_align.
        assert!(text.contains("# theta_align_deg = -5.0\n"), "{text}");
        let r = eq8_mm(&Params::default().knee.eq8_mm, (-5f64).to_radians());
        let shown: f64 = between(&text, "\n# r_pj_mm = ", "\n")
            .parse()
            .expect("a number");
        assert!(
            (shown - r).abs() < 1e-9,
            "r_pj shown as {shown}, Eq. 8 gives {r}"
        );
    }

    /// The aliases resolve to their documented keys and set them.
    #[test]
    fn set_through_aliases() {
        for (alias, path) in ALIASES {
            assert_eq!(resolve_key(alias).unwrap(), *path);
        }
        let p = params(&[
            ("eta", "1"),
            ("dt", "0.002"),
            ("theta_align", "10"),
            ("j_o", "0.05"),
            ("r_pj", "250"),
            ("r_source", "model3"),
        ]);
        assert_eq!(p.exo.eta_kg_per_m, 1.0);
        assert_eq!(p.trajectory.dt_s, 0.002);
        assert_eq!(p.exo.theta_align_deg, Some(10.0));
        assert_eq!(p.leg.j_o_kg_m2, 0.05);
        assert_eq!(p.knee.r_pj_mm, Some(250.0));
        assert_eq!(p.knee.r_source, RSource::Model3);
    }

    /// Every key's leaf name is unique and resolves to the key.
    #[test]
    fn set_through_leaf_names() {
        for f in FIELDS {
            let leaf = f.path.rsplit('.').next().unwrap();
            assert_eq!(resolve_key(leaf).unwrap(), f.path);
        }
        let p = params(&[("t_acc_s", "0.25"), ("femur_minor_mm", "20")]);
        assert_eq!(p.trajectory.t_acc_s, 0.25);
        assert_eq!(p.contact.model3.femur_minor_mm, 20.0);
    }

    /// An integer literal sets a float key to that float (what users type: `--eta 1`).
    #[test]
    fn integer_literals_for_float_keys() {
        for f in FIELDS.iter().filter(|f| scalar_float(f.path)) {
            let mut p = Params::default();
            p.set(f.path, "7")
                .unwrap_or_else(|e| panic!("{}: {e}", f.path));
            assert_eq!(p.get_f64(f.path).unwrap(), 7.0, "{}", f.path);
            p.set(f.path, "-3")
                .unwrap_or_else(|e| panic!("{}: {e}", f.path));
            assert_eq!(p.get_f64(f.path).unwrap(), -3.0, "{}", f.path);
        }
        let p = params(&[("knee.eq8_mm", "[250, 0, 1]")]);
        assert_eq!(p.knee.eq8_mm, [250.0, 0.0, 1.0]);
    }

    /// A key a TOML file sets can be overridden by `--set`, and only that key changes.
    #[test]
    fn set_overrides_a_file_value() {
        let mut p = Params::from_toml_str("[exo]\neta_kg_per_m = 2.0\nlower_link_length_m = 0.5\n")
            .unwrap();
        p.set("eta", "1.0").unwrap();
        let mut expected = Params::default();
        expected.exo.eta_kg_per_m = 1.0;
        expected.exo.lower_link_length_m = 0.5;
        assert_eq!(p, expected);
    }
}

// ---------------------------------------------------------------------------------------------
// 7. Property tests
// ---------------------------------------------------------------------------------------------

/// At least 1000 cases unless `PROPTEST_CASES` says otherwise; no regression files in `tests/`.
fn proptest_config() -> ProptestConfig {
    proptest::test_runner::contextualize_config(ProptestConfig {
        cases: 1000,
        failure_persistence: None,
        ..ProptestConfig::default()
    })
}

/// Keys holding one float (not arrays, not enums).
fn scalar_float(path: &str) -> bool {
    !ARRAY_KEYS.contains(&path) && !ENUM_KEYS.contains(&path)
}

const ARRAY_KEYS: [&str; 3] = [
    "knee.eq8_mm",
    "contact.model3.eq7_roll",
    "contact.model3.eq7_slide",
];
const ENUM_KEYS: [&str; 2] = ["knee.r_source", "exo.assembly"];

/// A set of values outside a key's documented range (relative to the defaults).
#[derive(Debug, Clone, Copy)]
enum Region {
    /// x < a (a itself is allowed).
    Below(f64),
    /// x ≤ a.
    AtOrBelow(f64),
    /// x > b.
    Above(f64),
    /// x ≥ b.
    AtOrAbove(f64),
    /// lo < x < hi.
    Inside(f64, f64),
}

/// Invalid regions of every scalar float key, read off its documented range with the other
/// keys at their defaults (θ_start = −5°, θ_end = 115°, T = 2 s, contact −5° to 120°, r(θ_align)
/// = 263.87 mm, Model 2 25.3 × 21.1 mm, Model 3 femur 33.6 × 23.0 mm, tibia 28.8 × 18.8 mm,
/// η sweep 0 to 2 kg/m). Values inside a region fail on their own, before any other check.
const INVALID: &[(&str, &[Region])] = {
    use Region::*;
    &[
        (
            "trajectory.theta_start_deg",
            &[Below(-90.0), AtOrAbove(180.0)],
        ),
        ("trajectory.theta_end_deg", &[AtOrBelow(-5.0), Above(180.0)]),
        ("trajectory.t_acc_s", &[AtOrBelow(0.0)]),
        ("trajectory.t_cruise_s", &[Below(0.0)]),
        ("trajectory.t_dec_s", &[AtOrBelow(0.0)]),
        ("trajectory.dt_s", &[AtOrBelow(0.0), Above(2.0)]),
        ("leg.lower_leg_mass_kg", &[AtOrBelow(0.0)]),
        ("leg.foot_mass_kg", &[Below(0.0)]),
        ("leg.j_o_kg_m2", &[Below(0.0)]),
        ("leg.gravity_m_s2", &[Below(0.0)]),
        ("knee.r_pj_mm", &[AtOrBelow(0.0)]),
        ("exo.eta_kg_per_m", &[Below(0.0)]),
        ("exo.upper_link_length_m", &[AtOrBelow(0.0)]),
        // Below r(θ_align) the lower link cannot reach O (a geometry error).
        (
            "exo.lower_link_length_m",
            &[AtOrBelow(0.0), Inside(0.0, 0.2638)],
        ),
        ("exo.theta_align_deg", &[Below(-5.0), Above(115.0)]),
        ("exo.singular_condition", &[AtOrBelow(1.0)]),
        ("contact.omega_rad_s", &[AtOrBelow(0.0)]),
        ("contact.theta_min_deg", &[Below(-90.0), Above(0.0)]),
        ("contact.theta_max_deg", &[Below(0.0), Above(180.0)]),
        ("contact.step_deg", &[AtOrBelow(0.0), Above(15.0)]),
        ("contact.snapshot_every_deg", &[AtOrBelow(0.0)]),
        ("contact.initial_contact_x_mm", &[]),
        ("contact.r0_mm", &[AtOrBelow(0.0)]),
        ("contact.model1.extension_radius_mm", &[AtOrBelow(0.0)]),
        ("contact.model1.flexion_radius_mm", &[AtOrBelow(0.0)]),
        ("contact.model1.switch_deg", &[Below(-5.0), Above(120.0)]),
        ("contact.model1.roll_slide_ratio", &[AtOrBelow(0.0)]),
        (
            "contact.model2.major_mm",
            &[AtOrBelow(0.0), Inside(0.0, 21.1)],
        ),
        ("contact.model2.minor_mm", &[AtOrBelow(0.0), Above(25.3)]),
        (
            "contact.model3.femur_major_mm",
            &[AtOrBelow(0.0), Inside(0.0, 23.0)],
        ),
        (
            "contact.model3.femur_minor_mm",
            &[AtOrBelow(0.0), Above(33.6)],
        ),
        (
            "contact.model3.tibia_major_mm",
            &[AtOrBelow(0.0), Inside(0.0, 18.8)],
        ),
        (
            "contact.model3.tibia_minor_mm",
            &[AtOrBelow(0.0), Above(28.8)],
        ),
        ("eta_sweep.eta_min_kg_per_m", &[Below(0.0)]),
        ("eta_sweep.eta_max_kg_per_m", &[Below(0.0)]),
        // More than 1000 runs from 0 to 2 kg/m.
        (
            "eta_sweep.eta_step_kg_per_m",
            &[AtOrBelow(0.0), Inside(0.0, 0.002)],
        ),
        ("recording.scene_dt_s", &[AtOrBelow(0.0)]),
        ("recording.max_output_mib", &[AtOrBelow(0.0)]),
    ]
};

/// The property tables cover every documented key exactly once.
#[test]
fn property_tables_cover_every_key() {
    let mut covered: Vec<&str> = INVALID.iter().map(|(k, _)| *k).collect();
    covered.extend(ARRAY_KEYS);
    covered.extend(ENUM_KEYS);
    covered.sort();
    let mut documented: Vec<&str> = FIELDS.iter().map(|f| f.path).collect();
    documented.sort();
    assert_eq!(covered, documented);
}

/// How a bad edit must be reported.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Expect {
    /// Some InputError whose message contains the field path.
    Named,
    /// OutOfRange for the field (or array element) with this value, "finite" in the range.
    NonFinite(&'static str),
    /// BadValue from `set` itself.
    BadValue,
}

/// One invalid `--set`: key, literal, the path the error must name, and how.
#[derive(Debug, Clone)]
struct BadEdit {
    key: &'static str,
    literal: String,
    names: String,
    expect: Expect,
}

/// A float literal as a user would type it (sometimes as an integer).
fn literal(v: f64, as_int: bool) -> String {
    if as_int && v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v:?}")
    }
}

/// A finite value outside the documented range of a scalar key.
fn out_of_range_edit() -> impl Strategy<Value = BadEdit> {
    let keys: Vec<(&'static str, &'static [Region])> = INVALID
        .iter()
        .copied()
        .filter(|(_, r)| !r.is_empty())
        .collect();
    (
        prop::sample::select(keys),
        any::<prop::sample::Index>(),
        -3.0..300.0f64,
        0.001..0.999f64,
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|((key, regions), region, exp, frac, at_boundary, as_int)| {
            let step = 10f64.powf(exp);
            let v = match *region.get(regions) {
                Region::Below(a) => a - step,
                Region::AtOrBelow(a) => {
                    if at_boundary {
                        a
                    } else {
                        a - step
                    }
                }
                Region::Above(b) => b + step,
                Region::AtOrAbove(b) => {
                    if at_boundary {
                        b
                    } else {
                        b + step
                    }
                }
                Region::Inside(lo, hi) => lo + (hi - lo) * frac,
            };
            BadEdit {
                key,
                literal: literal(v, as_int),
                names: key.to_owned(),
                expect: Expect::Named,
            }
        })
}

/// NaN or ±inf in any scalar float key, including those where any finite value is allowed.
fn non_finite_edit() -> impl Strategy<Value = BadEdit> {
    let keys: Vec<&'static str> = INVALID.iter().map(|(k, _)| *k).collect();
    let literals = [
        ("nan", "NaN"),
        ("+nan", "NaN"),
        ("-nan", "NaN"),
        ("inf", "inf"),
        ("+inf", "inf"),
        ("-inf", "-inf"),
    ];
    (
        prop::sample::select(keys),
        prop::sample::select(literals.to_vec()),
    )
        .prop_map(|(key, (lit, shown))| BadEdit {
            key,
            literal: lit.to_owned(),
            names: key.to_owned(),
            expect: Expect::NonFinite(shown),
        })
}

/// A value of the wrong type (or unparsable) for a scalar float key.
fn wrong_type_edit() -> impl Strategy<Value = BadEdit> {
    let keys: Vec<&'static str> = INVALID.iter().map(|(k, _)| *k).collect();
    let literals = [
        "\"abc\"",
        "true",
        "[1.0, 2.0]",
        "{ a = 1 }",
        "1979-05-27",
        "1e400",
        "-1e400",
        "1.2.3",
        "0x",
    ];
    (
        prop::sample::select(keys),
        prop::sample::select(literals.to_vec()),
    )
        .prop_map(|(key, lit)| BadEdit {
            key,
            literal: lit.to_owned(),
            names: key.to_owned(),
            expect: Expect::BadValue,
        })
}

/// Bad coefficient arrays: empty, too long, a non-finite element, a non-monotone s_roll, an
/// r(θ) ≤ 0, or elements of the wrong type.
fn array_edit() -> impl Strategy<Value = BadEdit> {
    let defaults = Params::default();
    let arrays: Vec<(&'static str, Vec<f64>)> = vec![
        ("knee.eq8_mm", defaults.knee.eq8_mm.clone()),
        (
            "contact.model3.eq7_roll",
            defaults.contact.model3.eq7_roll.clone(),
        ),
        (
            "contact.model3.eq7_slide",
            defaults.contact.model3.eq7_slide.clone(),
        ),
    ];
    (
        prop::sample::select(arrays),
        0..6usize,
        any::<prop::sample::Index>(),
        9..20usize,
        0.1..1000.0f64,
    )
        .prop_map(|((key, coeffs), kind, index, long, x)| {
            let list = |v: &[String]| format!("[{}]", v.join(", "));
            let finite: Vec<String> = coeffs.iter().map(|c| format!("{c:?}")).collect();
            let named = |expect| BadEdit {
                key,
                literal: String::new(),
                names: key.to_owned(),
                expect,
            };
            match kind {
                0 => BadEdit {
                    literal: "[]".into(),
                    ..named(Expect::Named)
                },
                1 => BadEdit {
                    literal: list(&vec![format!("{x:?}"); long]),
                    ..named(Expect::Named)
                },
                2 => {
                    let i = index.index(coeffs.len());
                    let mut v = finite.clone();
                    v[i] = "nan".into();
                    BadEdit {
                        literal: list(&v),
                        names: format!("{key}[{i}]"),
                        expect: Expect::NonFinite("NaN"),
                        key,
                    }
                }
                3 => BadEdit {
                    literal: "[\"a\", \"b\"]".into(),
                    ..named(Expect::BadValue)
                },
                // Sign changes of ds_roll/dθ (roll) or a negative radius (eq8); for eq7_slide,
                // a constant radius-free law is valid, so use an infinite element instead.
                _ => match key {
                    "knee.eq8_mm" => BadEdit {
                        literal: format!("[{:?}]", -x),
                        ..named(Expect::Named)
                    },
                    "contact.model3.eq7_roll" => BadEdit {
                        // s_roll = x(θ − 0.5)²: derivative changes sign at 0.5 rad ≈ 28.6°.
                        literal: format!("[0, {:?}, {x:?}]", -x),
                        ..named(Expect::Named)
                    },
                    _ => BadEdit {
                        literal: format!("[0, {x:?}, -inf]"),
                        names: format!("{key}[2]"),
                        expect: Expect::NonFinite("-inf"),
                        key,
                    },
                },
            }
        })
}

/// A string that is not one of an enum key's variants.
fn enum_edit() -> impl Strategy<Value = BadEdit> {
    (prop::sample::select(ENUM_KEYS.to_vec()), "[a-z_]{1,12}")
        .prop_filter("not a valid variant", |(_, w)| {
            !["eq8", "model3", "continuity", "nearest_ci"].contains(&w.as_str())
        })
        .prop_map(|(key, word)| BadEdit {
            key,
            literal: word,
            names: key.to_owned(),
            expect: Expect::BadValue,
        })
}

proptest! {
    #![proptest_config(proptest_config())]

    /// Any invalid edit of a valid parameter set is reported, naming the key; nothing panics.
    #[test]
    fn invalid_edits_are_named(
        edit in prop_oneof![
            4 => out_of_range_edit(),
            2 => non_finite_edit(),
            1 => wrong_type_edit(),
            2 => array_edit(),
            1 => enum_edit(),
        ],
        eta in 0.0..2.0f64,
    ) {
        let mut p = params(&[("dt", "0.01")]);
        p.exo.eta_kg_per_m = eta;
        let outcome = p
            .set(edit.key, &edit.literal)
            .and_then(|()| Model::new(p.clone()).map(drop));
        let Err(e) = outcome else {
            return Err(TestCaseError::fail(format!("accepted {edit:?}")));
        };
        let msg = e.to_string();
        prop_assert!(msg.contains(&edit.names), "{edit:?}: `{msg}` does not name {}", edit.names);
        let expected_variant = match (edit.expect, &e) {
            (Expect::Named, InputError::OutOfRange { .. }) => true,
            (Expect::NonFinite(shown), InputError::OutOfRange { field, value, allowed }) => {
                prop_assert_eq!(field, &edit.names);
                prop_assert_eq!(value, shown);
                prop_assert!(allowed.contains("finite"), "{allowed}");
                true
            }
            (Expect::BadValue, InputError::BadValue { field, value, .. }) => {
                prop_assert_eq!(field, edit.key);
                prop_assert_eq!(value, &edit.literal);
                true
            }
            _ => false,
        };
        prop_assert!(expected_variant, "{edit:?}: unexpected {e:?}");
    }
}

/// Random parameter sets around the defaults, inside every documented range: masses, η, link
/// lengths, J_O, gravity, Eq. 8 scaling, PJ radius, fitting posture, assembly, r(θ) source and
/// the trajectory (mostly coarse dt).
fn plausible_params() -> impl Strategy<Value = Params> {
    // Mostly within the range Model 3's sliding law reaches (about −12° to 132°), sometimes
    // beyond it, where the rejection is checked independently.
    let trajectory = (
        -16.0..30.0f64,
        10.0..125.0f64,
        0.1..1.5f64,
        prop_oneof![1 => Just(0.0), 4 => 0.0..1.5f64],
        0.1..1.5f64,
        prop_oneof![4 => 5e-3..2e-2f64, 1 => 1e-3..5e-3f64],
    );
    let leg = (
        0.5..10.0f64,
        0.0..3.0f64,
        prop_oneof![Just(0.0), 0.0..0.2f64],
        0.0..20.0f64,
    );
    let exo = (
        prop_oneof![1 => Just(0.0), 4 => 0.0..5.0f64],
        0.05..1.0f64,
        0.2..1.0f64,
        prop::option::of(0.0..=1.0f64),
        any::<bool>(),
        6.0..12.0f64,
    );
    let knee = (
        prop_oneof![9 => Just(RSource::Eq8), 1 => Just(RSource::Model3)],
        prop::option::of(150.0..350.0f64),
        0.9..1.1f64,
    );
    (trajectory, leg, exo, knee).prop_map(
        |((start, span, acc, cruise, dec, dt), leg, exo, (r_source, r_pj, scale))| {
            let mut p = Params::default();
            let t = &mut p.trajectory;
            t.theta_start_deg = start;
            t.theta_end_deg = (start + span).min(180.0);
            (t.t_acc_s, t.t_cruise_s, t.t_dec_s, t.dt_s) = (acc, cruise, dec, dt);
            let l = &mut p.leg;
            (
                l.lower_leg_mass_kg,
                l.foot_mass_kg,
                l.j_o_kg_m2,
                l.gravity_m_s2,
            ) = leg;
            let (eta, upper, lower, align, nearest, log_cond) = exo;
            let e = &mut p.exo;
            (e.eta_kg_per_m, e.upper_link_length_m, e.lower_link_length_m) = (eta, upper, lower);
            e.theta_align_deg = align.map(|f| start + f * (p.trajectory.theta_end_deg - start));
            e.assembly = if nearest {
                Assembly::NearestCi
            } else {
                Assembly::Continuity
            };
            e.singular_condition = 10f64.powf(log_cond);
            p.knee.r_source = r_source;
            p.knee.r_pj_mm = r_pj;
            p.knee.eq8_mm[0] *= scale;
            p
        },
    )
}

/// A model error for plausible parameters must be a genuine geometric impossibility, which we
/// confirm independently where we can (Eq. 8 or PJ radii).
fn check_rejection(p: &Params, e: &InputError) -> Result<(), TestCaseError> {
    let eq8 = p.knee.r_source == RSource::Eq8;
    let bjk_align = eq8_r_align_m(p);
    let pj_r = |p: &Params| p.knee.r_pj_mm.map(|r| r * 1e-3);
    match e {
        InputError::Unreachable {
            posture,
            ao_m,
            l1_m,
            l2_m,
            min_m,
            max_m,
        } => {
            prop_assert_eq!(*l1_m, p.exo.upper_link_length_m);
            prop_assert!((min_m - (l1_m - l2_m).abs()).abs() < 1e-12);
            prop_assert!((max_m - (l1_m + l2_m)).abs() < 1e-12);
            prop_assert!(!(*min_m..=*max_m).contains(ao_m), "{e}");
            let (_, t, knee) = parse_posture(posture);
            let times = grid_times(&p.trajectory);
            let ti = *times
                .iter()
                .min_by(|a, b| (*a - t).abs().total_cmp(&(*b - t).abs()))
                .unwrap();
            let theta = trapezoid_theta(&p.trajectory, ti);
            let (r, l2) = match (knee.as_str(), pj_r(p)) {
                ("PJ", Some(r)) => (Some(r), Some(r)),
                ("PJ", None) if eq8 => (Some(bjk_align), Some(bjk_align)),
                ("BJK", _) if eq8 => (Some(eq8_mm(&p.knee.eq8_mm, theta) * 1e-3), Some(bjk_align)),
                _ => (None, None),
            };
            if let (Some(r), Some(l2)) = (r, l2) {
                prop_assert!((l2 - l2_m).abs() < 1e-12, "L2 {} vs {}", l2, l2_m);
                let ao = ao_distance(*l1_m, r, theta);
                prop_assert!((ao - ao_m).abs() < 1e-9, "|AO| {} vs {}: {}", ao, ao_m, e);
            }
        }
        InputError::OutOfRange { field, .. } if field == "exo.lower_link_length_m" => {
            let lower = p.exo.lower_link_length_m;
            let pj_too_far = pj_r(p).is_some_and(|r| r > lower);
            prop_assert!(!eq8 || bjk_align > lower || pj_too_far, "{e}");
        }
        InputError::BadValue { field, .. } if field == "knee.r_source" => {
            prop_assert!(!eq8, "{e}");
        }
        // Model 3's sliding law λ = 1 + s′_slide/s′_roll must exist on the contact scenario's
        // and the trajectory's angles together: wide trajectories leave the fit's range.
        InputError::OutOfRange { field, .. } if field == "contact.model3.eq7_roll" => {
            let lo = p
                .contact
                .theta_min_deg
                .min(p.trajectory.theta_start_deg)
                .to_radians();
            let hi = p
                .contact
                .theta_max_deg
                .max(p.trajectory.theta_end_deg)
                .to_radians();
            let c = &p.contact.model3.eq7_roll;
            let slope = |x: f64| -> f64 {
                c.iter()
                    .enumerate()
                    .skip(1)
                    .map(|(i, ci)| i as f64 * ci * x.powi(i as i32 - 1))
                    .sum()
            };
            let signs: Vec<bool> = (0..=4000)
                .map(|k| slope(lo + (hi - lo) * k as f64 / 4000.0) > 0.0)
                .collect();
            prop_assert!(signs.windows(2).any(|w| w[0] != w[1]), "{e}");
        }
        // Model 3's contact stops where κ_A + λκ_B reaches 0, which needs λ < 0 somewhere
        // between 0° and the end angle named.
        InputError::OutOfRange { field, value, .. }
            if field.starts_with("trajectory.theta_") || field.starts_with("contact.theta_") =>
        {
            let end: f64 = value.parse::<f64>().expect("angle").to_radians();
            let m = &p.contact.model3;
            let d = |c: &[f64], x: f64| -> f64 {
                c.iter()
                    .enumerate()
                    .skip(1)
                    .map(|(i, ci)| i as f64 * ci * x.powi(i as i32 - 1))
                    .sum()
            };
            let negative = (0..=4000).any(|k| {
                let x = end * k as f64 / 4000.0;
                1.0 + d(&m.eq7_slide, x) / d(&m.eq7_roll, x) < 0.0
            });
            prop_assert!(negative, "{e}");
        }
        _ => return Err(TestCaseError::fail(format!("unexpected rejection: {e:?}"))),
    }
    Ok(())
}

/// A valid model runs to the end; every sample is finite and consistent with the parameters.
fn check_run(p: &Params, model: &Model) -> Result<usize, TestCaseError> {
    let samples = FlexionRun::new(model, false)
        .and_then(|r| r.collect_all())
        .map_err(|e| TestCaseError::fail(format!("run failed after validation: {e:#}")))?;
    let t = &p.trajectory;
    let total = t.t_acc_s + t.t_cruise_s + t.t_dec_s;
    let n = samples.len();
    // Both ends included, spacing at most dt, and no more samples than that needs.
    prop_assert!((n - 1) as f64 * t.dt_s >= total * (1.0 - 1e-9));
    prop_assert!(n < 3 || ((n - 2) as f64) * t.dt_s < total);
    let (first, last) = (&samples[0].motion, &samples[n - 1].motion);
    prop_assert_eq!(first.t, 0.0);
    prop_assert!((first.theta - t.theta_start_deg.to_radians()).abs() < 1e-12);
    prop_assert!((last.t - total).abs() < 1e-12);
    prop_assert!((last.theta - t.theta_end_deg.to_radians()).abs() < 1e-9);
    let a = nalgebra::Vector2::new(-p.exo.upper_link_length_m, 0.0);
    let mut singular = 0;
    for s in &samples {
        let m = &s.motion;
        prop_assert!(
            m.t.is_finite() && m.theta.is_finite() && m.omega.is_finite() && m.alpha.is_finite()
        );
        for case in KneeCase::ALL {
            let c = s.case(case);
            let k = &c.knee;
            prop_assert!(k.r > 0.0 && k.r_dot.is_finite() && k.r_ddot.is_finite());
            prop_assert!(
                k.o.iter()
                    .chain(k.v.iter())
                    .chain(k.a.iter())
                    .all(|x| x.is_finite())
            );
            if case == KneeCase::Bjk && p.knee.r_source == RSource::Eq8 {
                let r = eq8_mm(&p.knee.eq8_mm, m.theta) * 1e-3;
                prop_assert!((k.r - r).abs() < 1e-12, "r {} vs Eq. 8 {}", k.r, r);
            }
            let l = &c.no_exo;
            prop_assert!(l.f_r.is_finite() && l.f_theta.is_finite() && l.tau_a.is_finite());
            // The dyad closes the loop A–K–O with the fitted lengths.
            let d = &model.dyads[case as usize];
            prop_assert!(((c.dyad.k - a).norm() - p.exo.upper_link_length_m).abs() < 1e-9);
            prop_assert!(((k.o - c.dyad.k).norm() - d.l2).abs() < 1e-9);
            prop_assert!(c.dyad.bend.is_finite());
            match &c.exo {
                Ok(e) => {
                    let l = &e.loads;
                    prop_assert!(l.f_r.is_finite() && l.f_theta.is_finite() && l.tau_a.is_finite());
                    prop_assert!(e.f_e.iter().all(|x| x.is_finite()));
                    prop_assert!(
                        e.condition.is_finite() && e.condition <= p.exo.singular_condition
                    );
                    prop_assert!(
                        e.residual.iter().all(|x| x.is_finite()) && e.power_residual.is_finite()
                    );
                }
                // A flagged singular sample.
                Err(_) => singular += 1,
            }
        }
    }
    Ok(singular)
}

/// Random plausible parameter sets: valid ones run to finite values; the others must be
/// rejected for a reason re-checked here (unreachable dyad, a lower link shorter than r, Model 3
/// unable to produce r(θ), or a trajectory wider than the default s_roll fit's monotone range);
/// nothing panics. At least half of them must run.
#[test]
fn plausible_parameter_sets_run_or_are_rejected_for_a_reason() {
    let config = proptest_config();
    let cases = config.cases;
    let mut runner = TestRunner::new(config);
    let (ran, rejected, samples_singular) = (Cell::new(0u32), Cell::new(0u32), Cell::new(0usize));
    let reasons = RefCell::new(BTreeMap::<String, u32>::new());
    let result = runner.run(&plausible_params(), |p| {
        match Model::new(p.clone()) {
            Ok(model) => {
                samples_singular.set(samples_singular.get() + check_run(&p, &model)?);
                ran.set(ran.get() + 1);
            }
            Err(e) => {
                check_rejection(&p, &e)?;
                rejected.set(rejected.get() + 1);
                let reason = match &e {
                    InputError::OutOfRange { field, .. } | InputError::BadValue { field, .. } => {
                        field.clone()
                    }
                    other => format!("{other:?}")
                        .split([' ', '{'])
                        .next()
                        .unwrap_or("")
                        .to_owned(),
                };
                *reasons.borrow_mut().entry(reason).or_default() += 1;
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let (ran, rejected) = (ran.get(), rejected.get());
    eprintln!(
        "plausible parameter sets: {ran} ran, {rejected} rejected ({:?}), {} singular samples",
        reasons.borrow(),
        samples_singular.get()
    );
    assert_eq!(ran + rejected, cases);
    assert!(
        ran * 2 >= cases,
        "only {ran} of {cases} plausible parameter sets ran"
    );
}

// ---------------------------------------------------------------------------------------------
// 8. The command line
// ---------------------------------------------------------------------------------------------

mod cli {
    use super::*;

    /// Runs `kneesim` in `cwd` (so that default output paths stay inside the test's directory).
    fn kneesim(cwd: &Path, args: &[&str]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_kneesim"))
            .args(args)
            .current_dir(cwd)
            .output()
            .expect("kneesim runs")
    }

    fn stderr(o: &Output) -> String {
        String::from_utf8_lossy(&o.stderr).into_owned()
    }

    fn stdout(o: &Output) -> String {
        String::from_utf8_lossy(&o.stdout).into_owned()
    }

    /// Asserts exit code 2, every fragment in stderr, and nothing written under `root`.
    #[track_caller]
    fn assert_invalid_input(o: &Output, fragments: &[&str], root: &Path) {
        let err = stderr(o);
        assert_eq!(o.status.code(), Some(2), "stderr: {err}");
        for f in fragments {
            assert!(err.contains(f), "stderr lacks `{f}`: {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
        let left = leftovers(root);
        assert!(left.is_empty(), "left behind: {left:?}");
    }

    /// An invalid value in a `--params` file.
    #[test]
    fn invalid_params_file() {
        let tmp = TempDir::new().unwrap();
        std::fs::write(tmp.path().join("p.toml"), "[exo]\neta_kg_per_m = -1.5\n").unwrap();
        let o = kneesim(
            tmp.path(),
            &[
                "record",
                "--params",
                "p.toml",
                "--only",
                "flexion",
                "--out-dir",
                "out",
            ],
        );
        assert_invalid_input(&o, &["exo.eta_kg_per_m = -1.5", ">= 0"], tmp.path());
        // `params` validates too.
        let o = kneesim(tmp.path(), &["params", "--params", "p.toml"]);
        assert_invalid_input(&o, &["exo.eta_kg_per_m = -1.5"], tmp.path());
    }

    /// A broken or missing `--params` file names the file.
    #[test]
    fn unreadable_params_file() {
        let tmp = TempDir::new().unwrap();
        std::fs::write(tmp.path().join("broken.toml"), "[exo\n").unwrap();
        let o = kneesim(
            tmp.path(),
            &["record", "--params", "broken.toml", "--out-dir", "out"],
        );
        assert_invalid_input(&o, &["broken.toml"], tmp.path());
        let o = kneesim(tmp.path(), &["summary", "--params", "missing.toml"]);
        assert_invalid_input(&o, &["missing.toml"], tmp.path());
    }

    /// `--set exo.eta_kg_per_m=-1` and the equivalent `--eta=-1`.
    #[test]
    fn invalid_set_and_flag() {
        let tmp = TempDir::new().unwrap();
        let base = [
            "record",
            "--only",
            "flexion",
            "--out-dir",
            "out",
            "--dt",
            "0.01",
        ];
        let o = kneesim(
            tmp.path(),
            &[&base[..], &["--set", "exo.eta_kg_per_m=-1"]].concat(),
        );
        assert_invalid_input(&o, &["exo.eta_kg_per_m = -1", ">= 0"], tmp.path());
        let o = kneesim(tmp.path(), &[&base[..], &["--eta=-1"]].concat());
        assert_invalid_input(&o, &["exo.eta_kg_per_m = -1", ">= 0"], tmp.path());
        let o = kneesim(
            tmp.path(),
            &[
                "record",
                "--only",
                "flexion",
                "--out-dir",
                "out",
                "--dt",
                "0",
            ],
        );
        assert_invalid_input(&o, &["trajectory.dt_s = 0", "> 0"], tmp.path());
        let o = kneesim(tmp.path(), &[&base[..], &["--set", "eta"]].concat());
        assert_invalid_input(&o, &["--set", "KEY=VALUE"], tmp.path());
    }

    /// Unknown keys on the command line and in files get a suggestion.
    #[test]
    fn unknown_key_suggestion() {
        let tmp = TempDir::new().unwrap();
        let o = kneesim(
            tmp.path(),
            &["record", "--out-dir", "out", "--set", "exo.etaa_kg_per_m=1"],
        );
        assert_invalid_input(
            &o,
            &["exo.etaa_kg_per_m", "did you mean `exo.eta_kg_per_m`?"],
            tmp.path(),
        );
        std::fs::write(tmp.path().join("p.toml"), "[trajectory]\ndt = 0.01\n").unwrap();
        let o = kneesim(
            tmp.path(),
            &["record", "--params", "p.toml", "--out-dir", "out"],
        );
        assert_invalid_input(
            &o,
            &["trajectory.dt", "did you mean `trajectory.dt_s`?"],
            tmp.path(),
        );
    }

    /// An output directory that cannot be created (its parent is a regular file).
    #[test]
    fn unwritable_output_dir() {
        let tmp = TempDir::new().unwrap();
        std::fs::write(tmp.path().join("blocker"), "a file").unwrap();
        let o = kneesim(
            tmp.path(),
            &[
                "record",
                "--only",
                "flexion",
                "--dt",
                "0.01",
                "--out-dir",
                "blocker/out",
            ],
        );
        assert_invalid_input(&o, &["output directory", "blocker/out"], tmp.path());
        let o = kneesim(
            tmp.path(),
            &[
                "sweep",
                "--vary",
                "eta=0,1",
                "--dt",
                "0.01",
                "--quiet",
                "--out-dir",
                "blocker/out",
            ],
        );
        assert_invalid_input(&o, &["output directory", "blocker/out"], tmp.path());
        assert_eq!(file_names(tmp.path()), ["blocker"]);
    }

    /// Recordings larger than the limit are refused before anything is written.
    #[test]
    fn too_large_recording() {
        let tmp = TempDir::new().unwrap();
        let o = kneesim(
            tmp.path(),
            &[
                "record",
                "--only",
                "flexion",
                "--out-dir",
                "out",
                "--set",
                "recording.max_output_mib=1",
            ],
        );
        assert_invalid_input(&o, &["trajectory.dt_s", "2001 samples", "MiB"], tmp.path());
    }

    /// `kneesim params` prints the defaults as TOML that reads back as the defaults; flags and
    /// `--set` override single values.
    #[test]
    fn params_prints_the_defaults() {
        let tmp = TempDir::new().unwrap();
        let o = kneesim(tmp.path(), &["params"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_eq!(
            Params::from_toml_str(&stdout(&o)).expect("TOML"),
            Params::default()
        );

        let o = kneesim(tmp.path(), &["params", "--eta", "1.0", "--set", "dt=0.002"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let mut expected = Params::default();
        expected.exo.eta_kg_per_m = 1.0;
        expected.trajectory.dt_s = 0.002;
        assert_eq!(Params::from_toml_str(&stdout(&o)).expect("TOML"), expected);
        assert!(file_names(tmp.path()).is_empty(), "params writes no files");
    }

    /// `record --only flexion --dt 0.01` leaves exactly `flexion.rrd`, complete: 2 s every
    /// 10 ms is 201 samples from −5° to 115°, and the embedded parameters say dt = 0.01.
    #[test]
    fn record_flexion() {
        let tmp = TempDir::new().unwrap();
        let out = tmp.path().join("out");
        let o = kneesim(
            tmp.path(),
            &[
                "record",
                "--only",
                "flexion",
                "--out-dir",
                "out",
                "--dt",
                "0.01",
            ],
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_eq!(file_names(&out), ["flexion.rrd"]);
        assert_eq!(file_names(tmp.path()), ["out"]);
        let file = kneesim::RecordingFile::open(out.join("flexion.rrd")).expect("readable");
        let theta = file.series("trajectory/theta").expect("θ series");
        assert_eq!(theta.len(), 201);
        assert!((theta[0].value + 5.0).abs() < 1e-9 && theta[0].time == 0.0);
        assert!((theta[200].value - 115.0).abs() < 1e-9 && (theta[200].time - 2.0).abs() < 1e-9);
        let embedded = file.text("parameters").expect("parameters");
        let toml_part = embedded
            .lines()
            .filter(|l| !l.starts_with('#'))
            .collect::<Vec<_>>()
            .join("\n");
        let p = Params::from_toml_str(&toml_part).expect("embedded parameters parse");
        assert_eq!(p, params(&[("dt", "0.01")]));
    }

    /// Parses a sweep CSV into rows of fields, checking every row has the header's width.
    fn csv_rows(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .expect("header")
            .split(',')
            .map(str::to_owned)
            .collect();
        let rows: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(str::to_owned).collect())
            .collect();
        for r in &rows {
            assert_eq!(r.len(), header.len(), "{r:?}");
        }
        (header, rows)
    }

    /// `sweep --vary eta=0:1:0.5`: three runs (both ends included), a recording and a CSV.
    #[test]
    fn sweep_writes_recording_and_csv() {
        let tmp = TempDir::new().unwrap();
        let out = tmp.path().join("out");
        let o = kneesim(
            tmp.path(),
            &[
                "sweep",
                "--vary",
                "eta=0:1:0.5",
                "--out-dir",
                "out",
                "--quiet",
                "--curves",
                "never",
            ],
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_eq!(file_names(&out), ["sweep.csv", "sweep.rrd"]);
        let text = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
        let (header, rows) = csv_rows(&text);
        assert_eq!(&header[..2], ["run", "exo.eta_kg_per_m"]);
        assert_eq!(rows.len(), 3);
        for (i, (row, eta)) in rows.iter().zip([0.0, 0.5, 1.0]).enumerate() {
            assert_eq!(row[0], i.to_string());
            assert_eq!(row[1].parse::<f64>().unwrap(), eta);
        }
        // A massless exoskeleton (η = 0) exerts no force: peak f_r is the same with and without.
        let col = |name: &str| {
            header
                .iter()
                .position(|h| h == name)
                .unwrap_or_else(|| panic!("{name}"))
        };
        for knee in ["bjk", "pj"] {
            let with: f64 = rows[0][col(&format!("{knee}_peak_abs_f_r_exo"))]
                .parse()
                .unwrap();
            let without: f64 = rows[0][col(&format!("{knee}_peak_abs_f_r_no_exo"))]
                .parse()
                .unwrap();
            assert!(
                (with - without).abs() <= 1e-9 * without.abs(),
                "{knee}: {with} vs {without}"
            );
        }
    }

    /// Shards 1/2 and 2/2 concatenated are the unsharded CSV; shard 3/2 is invalid input.
    #[test]
    fn sweep_shards_concatenate_to_the_whole() {
        let tmp = TempDir::new().unwrap();
        let args = [
            "sweep",
            "--vary",
            "eta=0:1:0.5",
            "--quiet",
            "--curves",
            "never",
            "--dt",
            "0.01",
        ];
        let run = |extra: &[&str]| {
            let o = kneesim(tmp.path(), &[&args[..], extra].concat());
            assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        };
        run(&["--out-dir", "whole"]);
        run(&["--out-dir", "shards", "--shard", "1/2"]);
        run(&["--out-dir", "shards", "--shard", "2/2"]);
        assert_eq!(
            file_names(&tmp.path().join("shards")),
            [
                "sweep.shard-1-of-2.csv",
                "sweep.shard-1-of-2.rrd",
                "sweep.shard-2-of-2.csv",
                "sweep.shard-2-of-2.rrd"
            ]
        );
        let read = |p: &str| std::fs::read_to_string(tmp.path().join(p)).unwrap();
        let whole = read("whole/sweep.csv");
        assert_eq!(csv_rows(&whole).1.len(), 3);
        let joined = read("shards/sweep.shard-1-of-2.csv") + &read("shards/sweep.shard-2-of-2.csv");
        assert_eq!(joined, whole);

        let o = kneesim(
            tmp.path(),
            &[&args[..], &["--out-dir", "bad", "--shard", "3/2"]].concat(),
        );
        assert_invalid_input(&o, &["--shard", "3/2"], &tmp.path().join("bad"));
        assert!(!tmp.path().join("bad").exists());
    }

    /// Every point of a sweep is validated before any run: an invalid η anywhere is exit 2.
    #[test]
    fn sweep_with_an_invalid_point() {
        let tmp = TempDir::new().unwrap();
        let o = kneesim(
            tmp.path(),
            &[
                "sweep",
                "--vary",
                "eta=-1:1:1",
                "--out-dir",
                "out",
                "--quiet",
                "--dt",
                "0.01",
            ],
        );
        assert_invalid_input(&o, &["exo.eta_kg_per_m = -1", ">= 0"], tmp.path());
        assert!(!tmp.path().join("out").exists());
    }

    /// A trajectory Model 3's condyle cannot follow is invalid input (exit 2), found before
    /// anything runs — not a failure while running (exit 1).
    #[test]
    fn trajectory_beyond_the_condyle_is_invalid_input() {
        let tmp = TempDir::new().unwrap();
        let o = kneesim(
            tmp.path(),
            &[
                "record",
                "--only",
                "flexion",
                "--out-dir",
                "out",
                "--dt",
                "0.01",
                "--set",
                "trajectory.theta_end_deg=135",
            ],
        );
        assert_invalid_input(&o, &["trajectory.theta_end_deg"], tmp.path());
    }

    /// An absurd dt is refused, not run with zero samples (nor with a panic).
    #[test]
    fn absurd_dt_on_the_command_line() {
        let tmp = TempDir::new().unwrap();
        let o = kneesim(
            tmp.path(),
            &[
                "record",
                "--only",
                "flexion",
                "--out-dir",
                "out",
                "--dt",
                "1e-20",
            ],
        );
        assert_invalid_input(&o, &["trajectory.dt_s"], tmp.path());
        let o = kneesim(tmp.path(), &["summary", "--dt", "1e-20"]);
        assert_invalid_input(&o, &["trajectory.dt_s"], tmp.path());
    }
}
