//! The flexion run (the `mjData` side): the pipeline of [`crate::dynamics`] stepped over the
//! trajectory's time grid for both knees, in chunks so that millions of samples stream in
//! bounded memory.

use nalgebra::Vector2;

use crate::contact::{ContactSample, ContactState};
use crate::dynamics::{CaseSample, inverse_dynamics};
use crate::exoskeleton::Assembly;
use crate::model::{KneeCase, Model};
use crate::trajectory::Motion;

/// |θ| below this counts as θ = 0 when looking for the samples either side of full extension.
pub const ZERO_TOL: f64 = 1e-12;

/// Both knee models and (optionally) the Model 3 condyle at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexionSample {
    pub index: usize,
    pub motion: Motion,
    /// [BJK, PJ].
    pub cases: [CaseSample; 2],
    pub condyle: Option<ContactSample>,
}

impl FlexionSample {
    pub fn case(&self, c: KneeCase) -> &CaseSample {
        &self.cases[c as usize]
    }
}

/// The Model 3 condyle along the trajectory: integrated exactly at node samples every
/// `stride` samples (the scene rate), cubic Hermite dense output in between.
struct CondyleTrack {
    stride: usize,
    /// The nodes around the current sample: (index, state).
    a: (usize, ContactState),
    b: (usize, ContactState),
}

impl CondyleTrack {
    fn new(m: &Model, stride: usize) -> anyhow::Result<Self> {
        let theta = |i: usize| m.profile.at(m.grid.time(i)).theta;
        let start = m.condyle.advance(&m.condyle.initial_state(), theta(0))?;
        let j = stride.min(m.grid.len() - 1);
        let next = m.condyle.advance(&start, theta(j))?;
        Ok(Self {
            stride,
            a: (0, start),
            b: (j, next),
        })
    }

    fn state(&mut self, m: &Model, index: usize, theta: f64) -> anyhow::Result<ContactState> {
        if index >= self.b.0 && index > self.a.0 {
            let last = m.grid.len() - 1;
            let j = (self.b.0 + self.stride).min(last);
            let next = if j == self.b.0 {
                self.b.1
            } else {
                m.condyle
                    .advance(&self.b.1, m.profile.at(m.grid.time(j)).theta)?
            };
            self.a = self.b;
            self.b = (j, next);
        }
        Ok(if index == self.a.0 {
            self.a.1
        } else {
            m.condyle.interpolate(&self.a.1, &self.b.1, theta)
        })
    }
}

/// Spacing of the condyle's integration nodes [s]: fine enough that the cubic Hermite dense
/// output in between is exact to rounding (Δθ ≤ 0.08° at the default speed).
pub const CONDYLE_NODE_DT: f64 = 1e-3;

/// Samples between the condyle's integration nodes (at least 1).
fn condyle_stride(m: &Model) -> usize {
    ((CONDYLE_NODE_DT / m.grid.dt()).round() as usize).max(1)
}

/// Samples per scene frame: `recording.scene_dt_s` over the grid's dt (at least 1).
pub fn scene_stride(m: &Model) -> usize {
    ((m.params.recording.scene_dt_s / m.grid.dt()).round() as usize).max(1)
}

/// Steps the model over its time grid.
pub struct FlexionRun<'m> {
    model: &'m Model,
    next: usize,
    k_prev: [Vector2<f64>; 2],
    condyle: Option<CondyleTrack>,
}

impl<'m> FlexionRun<'m> {
    /// A run from t = 0; `with_condyle` also follows the Model 3 contact (integrated at nodes
    /// at most 1 ms apart, cubic Hermite dense output in between).
    pub fn new(model: &'m Model, with_condyle: bool) -> anyhow::Result<Self> {
        let mut k_prev = [Vector2::zeros(); 2];
        for (i, k) in k_prev.iter_mut().enumerate() {
            *k = initial_knee(model, i)?;
        }
        let condyle = if with_condyle {
            Some(CondyleTrack::new(model, condyle_stride(model))?)
        } else {
            None
        };
        Ok(Self {
            model,
            next: 0,
            k_prev,
            condyle,
        })
    }

    /// Samples still to come.
    pub fn remaining(&self) -> usize {
        self.model.grid.len() - self.next
    }

    /// The next `max` samples (None when done).
    pub fn next_chunk(&mut self, max: usize) -> Option<anyhow::Result<Vec<FlexionSample>>> {
        if self.remaining() == 0 {
            return None;
        }
        let n = max.min(self.remaining());
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            match self.step() {
                Ok(s) => out.push(s),
                Err(e) => return Some(Err(e)),
            }
        }
        Some(Ok(out))
    }

    fn step(&mut self) -> anyhow::Result<FlexionSample> {
        let m = self.model;
        let index = self.next;
        let motion = m.profile.at(m.grid.time(index));
        let mut cases = [None, None];
        for (i, case) in cases.iter_mut().enumerate() {
            let near = match m.dyads[i].assembly {
                Assembly::Continuity => self.k_prev[i],
                Assembly::NearestCi => Vector2::zeros(),
            };
            let s = inverse_dynamics(&m.calf, &m.knees[i], &m.dyads[i], &motion, near)
                .map_err(|u| unreachable_error(m, i, &motion, u))?;
            self.k_prev[i] = s.dyad.k;
            *case = Some(s);
        }
        let condyle = match self.condyle.as_mut() {
            Some(track) => Some(m.condyle.sample(&track.state(m, index, motion.theta)?)),
            None => None,
        };
        self.next += 1;
        Ok(FlexionSample {
            index,
            motion,
            cases: cases.map(|c| c.expect("both cases computed")),
            condyle,
        })
    }

    /// Every sample in one vector.
    pub fn collect_all(mut self) -> anyhow::Result<Vec<FlexionSample>> {
        let mut all = Vec::with_capacity(self.remaining());
        while let Some(chunk) = self.next_chunk(1 << 16) {
            all.extend(chunk?);
        }
        Ok(all)
    }
}

fn unreachable_error(
    m: &Model,
    case: usize,
    motion: &Motion,
    u: crate::exoskeleton::Unreachable,
) -> anyhow::Error {
    crate::model::unreachable(&m.dyads[case], KneeCase::ALL[case], motion, u).into()
}

/// K at t = 0, traced by continuity back from the fitting (K = Ci at θ_align).
fn initial_knee(m: &Model, case: usize) -> anyhow::Result<Vector2<f64>> {
    let dyad = &m.dyads[case];
    let mut k = Vector2::zeros();
    if dyad.assembly == Assembly::NearestCi {
        return Ok(k);
    }
    let t_align = m.profile.time_at(m.theta_align);
    let i_align = (t_align / m.grid.dt()).round() as usize;
    for i in (0..=i_align.min(m.grid.len() - 1)).rev() {
        let motion = m.profile.at(m.grid.time(i));
        let ks = crate::knee::KneeModel::state(&m.knees[case], &motion);
        k = dyad
            .assemble(ks.o, k)
            .map_err(|u| unreachable_error(m, case, &motion, u))?
            .k;
    }
    Ok(k)
}

/// Summary loads of one knee case, accumulated over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CaseSummary {
    pub peak_abs_f_r_exo: f64,
    pub peak_abs_f_theta_exo: f64,
    pub peak_abs_tau_a_exo: f64,
    pub peak_abs_f_r_no_exo: f64,
    /// f_r with the exoskeleton at the last sample with θ < 0 and the first with θ > 0.
    pub f_r_before_zero: Option<f64>,
    pub f_r_after_zero: Option<f64>,
    pub f_r_no_exo_before_zero: Option<f64>,
    pub f_r_no_exo_after_zero: Option<f64>,
    pub theta_before_zero: Option<f64>,
    pub theta_after_zero: Option<f64>,
    pub max_condition: f64,
    pub singular_samples: usize,
    /// Largest r − r(θ_start) [m].
    pub r_growth: f64,
    /// Smallest |bend| [rad].
    pub min_abs_bend: f64,
    /// Largest Newton–Euler residual [N] and |power residual| [W].
    pub max_residual: f64,
    pub max_power_residual: f64,
}

/// Per-run summary of both knees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexionSummary {
    pub cases: [CaseSummary; 2],
    r_start: [Option<f64>; 2],
    after_done: bool,
}

impl Default for FlexionSummary {
    fn default() -> Self {
        Self {
            cases: [CaseSummary {
                min_abs_bend: f64::INFINITY,
                ..Default::default()
            }; 2],
            r_start: [None; 2],
            after_done: false,
        }
    }
}

impl FlexionSummary {
    /// Folds a chunk of samples (in order) into the summary.
    pub fn update(&mut self, chunk: &[FlexionSample]) {
        for s in chunk {
            let th = s.motion.theta;
            for (i, c) in s.cases.iter().enumerate() {
                let sum = &mut self.cases[i];
                let r0 = *self.r_start[i].get_or_insert(c.knee.r);
                sum.r_growth = sum.r_growth.max(c.knee.r - r0);
                sum.peak_abs_f_r_no_exo = sum.peak_abs_f_r_no_exo.max(c.no_exo.f_r.abs());
                sum.min_abs_bend = sum.min_abs_bend.min(c.dyad.bend.abs());
                let exo_f_r = c.exo.as_ref().ok().map(|e| e.loads.f_r);
                match &c.exo {
                    Ok(e) => {
                        sum.peak_abs_f_r_exo = sum.peak_abs_f_r_exo.max(e.loads.f_r.abs());
                        sum.peak_abs_f_theta_exo =
                            sum.peak_abs_f_theta_exo.max(e.loads.f_theta.abs());
                        sum.peak_abs_tau_a_exo = sum.peak_abs_tau_a_exo.max(e.loads.tau_a.abs());
                        sum.max_condition = sum.max_condition.max(e.condition);
                        sum.max_residual = sum.max_residual.max(e.residual[0].max(e.residual[1]));
                        sum.max_power_residual = sum.max_power_residual.max(e.power_residual.abs());
                    }
                    Err(_) => sum.singular_samples += 1,
                }
                if th < -ZERO_TOL {
                    sum.f_r_before_zero = exo_f_r;
                    sum.f_r_no_exo_before_zero = Some(c.no_exo.f_r);
                    sum.theta_before_zero = Some(th);
                } else if th > ZERO_TOL && !self.after_done && sum.theta_before_zero.is_some() {
                    sum.f_r_after_zero = exo_f_r;
                    sum.f_r_no_exo_after_zero = Some(c.no_exo.f_r);
                    sum.theta_after_zero = Some(th);
                }
            }
            if th > ZERO_TOL {
                self.after_done = true;
            }
        }
    }

    pub fn case(&self, c: KneeCase) -> &CaseSummary {
        &self.cases[c as usize]
    }
}
