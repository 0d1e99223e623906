//! Calf inverse dynamics (MODEL.md §5, Eq. 5–6) and the per-sample pipeline, staged like
//! MuJoCo's inverse dynamics: position, velocity, acceleration, then forces, then self-checks.

use nalgebra::Vector2;

use crate::exoskeleton::{Dyad, DyadMotion, DyadPosition, PinForces, Singular};
use crate::knee::{KneeModel, KneeState};
use crate::trajectory::Motion;

/// The calf: one lumped mass at O with optional inertia J_O about O.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calf {
    /// m [kg] (lower leg + foot, Table 2).
    pub mass: f64,
    /// J_O [kg·m²].
    pub j_o: f64,
    /// g [m/s²], acting along −y.
    pub gravity: f64,
}

/// The knee's internal loads on the calf, in the calf's polar frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalfLoads {
    /// f_r [N]: > 0 pushes the calf away from the femur (bone in compression).
    pub f_r: f64,
    /// f_θ [N].
    pub f_theta: f64,
    /// τ_a [N·m] about Ci; > 0 flexes the knee.
    pub tau_a: f64,
}

/// Reads one component of the loads.
pub type LoadGet = fn(&CalfLoads) -> f64;

/// The load components: entity name, unit, accessor (the order of Fig. 7a–c).
pub const LOAD_COMPONENTS: [(&str, &str, LoadGet); 3] = [
    ("f_r", "N", |l| l.f_r),
    ("f_theta", "N", |l| l.f_theta),
    ("tau_a", "N·m", |l| l.tau_a),
];

impl Calf {
    /// J = J_O + m r² (about Ci).
    pub fn inertia_about_ci(&self, r: f64) -> f64 {
        self.j_o + self.mass * r * r
    }

    /// Eq. 6 solved for the knee loads, with the external force f_e at O (τ_e = r f_eθ):
    /// f_r = m(r̈ − rθ̇²) − mg sinθ − f_er;  f_θ = m(2ṙθ̇ + rθ̈) − mg cosθ − f_eθ;
    /// τ_a = Jθ̈ + 2mrṙθ̇ − rmg cosθ − τ_e (the paper prints 2mrθ̇; d(Jθ̇)/dt gives 2mrṙθ̇).
    pub fn loads(&self, m: &Motion, k: &KneeState, f_e: Vector2<f64>) -> CalfLoads {
        // sin θ = −e_r·y, cos θ = e_r·x (MODEL.md §1).
        let (s, c) = (-k.e_r.y, k.e_r.x);
        let (f_er, f_et) = (f_e.dot(&k.e_r), f_e.dot(&k.e_theta));
        let mg = self.mass * self.gravity;
        CalfLoads {
            f_r: self.mass * (k.r_ddot - k.r * m.omega * m.omega) - mg * s - f_er,
            f_theta: self.mass * (2.0 * k.r_dot * m.omega + k.r * m.alpha) - mg * c - f_et,
            tau_a: self.inertia_about_ci(k.r) * m.alpha + 2.0 * self.mass * k.r * k.r_dot * m.omega
                - k.r * mg * c
                - k.r * f_et,
        }
    }

    /// Kinetic energy ½m|v|² + ½J_Oθ̇² [J].
    pub fn kinetic_energy(&self, m: &Motion, k: &KneeState) -> f64 {
        0.5 * (self.mass * k.v.norm_squared() + self.j_o * m.omega * m.omega)
    }

    /// d/dt of the kinetic energy from the accelerations [W].
    pub fn kinetic_power(&self, m: &Motion, k: &KneeState) -> f64 {
        self.mass * k.v.dot(&k.a) + self.j_o * m.omega * m.alpha
    }

    /// Power of gravity on the calf [W].
    pub fn gravity_power(&self, k: &KneeState) -> f64 {
        -self.mass * self.gravity * k.v.y
    }
}

/// Power of the knee loads on the calf, f_r ṙ + τ_a θ̇ [W] (τ_a includes f_θ's moment).
pub fn knee_power(l: &CalfLoads, m: &Motion, k: &KneeState) -> f64 {
    l.f_r * k.r_dot + l.tau_a * m.omega
}

/// Everything about the exoskeleton at one sample where it is not singular.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExoLoads {
    pub motion: DyadMotion,
    pub forces: PinForces,
    /// 1-norm condition number of the (dimensionless) Newton–Euler system.
    pub condition: f64,
    /// f_e, the lower link's force on the calf at O [N].
    pub f_e: Vector2<f64>,
    /// The knee loads with the exoskeleton.
    pub loads: CalfLoads,
    /// Newton–Euler residual per link (upper, lower) with the solved forces [N].
    pub residual: [f64; 2],
    /// Power balance: knee + gravity power − d/dt(kinetic energy of calf and links) [W].
    pub power_residual: f64,
}

/// One knee model at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseSample {
    pub knee: KneeState,
    /// Knee loads without the exoskeleton.
    pub no_exo: CalfLoads,
    /// The dyad's posture (always defined on a reachable trajectory).
    pub dyad: DyadPosition,
    /// Exoskeleton loads, or why the sample is singular.
    pub exo: Result<ExoLoads, Singular>,
}

/// Runs the stages for one knee at one instant; `k_near` picks the assembly branch.
pub fn inverse_dynamics(
    calf: &Calf,
    knee: &impl KneeModel,
    dyad: &Dyad,
    m: &Motion,
    k_near: Vector2<f64>,
) -> Result<CaseSample, crate::exoskeleton::Unreachable> {
    // Position and velocity/acceleration of O (Eq. 3–4).
    let ks = knee.state(m);
    // Loads without the exoskeleton (Eq. 6 with f_e = 0).
    let no_exo = calf.loads(m, &ks, Vector2::zeros());
    // Position stage of the dyad: loop closure.
    let pos = dyad.assemble(ks.o, k_near)?;
    // Velocity and acceleration stages, then pin forces and the knee loads with f_e.
    let exo = dyad
        .motion(&pos, ks.v, ks.a)
        .and_then(|mo| exo_loads(calf, dyad, m, &ks, &pos, mo));
    Ok(CaseSample {
        knee: ks,
        no_exo,
        dyad: pos,
        exo,
    })
}

/// Force stage and self-checks for the exoskeleton case.
fn exo_loads(
    calf: &Calf,
    dyad: &Dyad,
    m: &Motion,
    ks: &KneeState,
    pos: &DyadPosition,
    mo: DyadMotion,
) -> Result<ExoLoads, Singular> {
    let (forces, condition) = dyad.pin_forces(pos, &mo, ks.o)?;
    let f_e = -forces.f_o;
    let loads = calf.loads(m, ks, f_e);
    let power_in = knee_power(&loads, m, ks) + calf.gravity_power(ks) + dyad.gravity_power(&mo);
    let power_residual = power_in - calf.kinetic_power(m, ks) - dyad.kinetic_power(&mo);
    Ok(ExoLoads {
        motion: mo,
        forces,
        condition,
        f_e,
        loads,
        residual: dyad.residuals(pos, &mo, ks.o, &forces),
        power_residual,
    })
}
