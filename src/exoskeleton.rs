//! The exoskeleton dyad (MODEL.md §6): upper link pinned to the thigh at A and to the lower
//! link at the exoskeleton knee K; lower link pinned to the calf at O. With the calf's motion
//! prescribed, the loop A–K–O closes and fixes both links; Newton–Euler for the two links is a
//! 6×6 linear system in the pin forces. SI units, flexion frame.

use nalgebra::{Matrix2, Matrix6, Vector2, Vector6};

pub use crate::planar::{cross, perp};

/// A uniform bar: mass ηL, centroidal inertia mL²/12.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bar {
    pub length: f64,
    pub mass: f64,
    pub inertia: f64,
}

impl Bar {
    pub fn uniform(length: f64, eta: f64) -> Self {
        let mass = eta * length;
        Self {
            length,
            mass,
            inertia: mass * length * length / 12.0,
        }
    }
}

/// Which of the two loop-closure solutions K takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Assembly {
    /// The intersection nearest K at the previous sample, from K = Ci at the fitting (MODEL.md).
    #[default]
    Continuity,
    /// The intersection nearest Ci at every sample (an alternative reading; switches branch where
    /// the dyad goes straight).
    NearestCi,
}

/// The dyad's geometry and inertia.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dyad {
    /// Thigh pin A = (−L₁, 0).
    pub a: Vector2<f64>,
    /// |AK| = L₁ (the upper bar, A to K).
    pub l1: f64,
    /// |KO| = L₂ = r(θ_align).
    pub l2: f64,
    pub upper: Bar,
    /// Runs from K through O.
    pub lower: Bar,
    /// η, the links' mass-to-length ratio [kg/m].
    pub eta: f64,
    pub gravity: Vector2<f64>,
    pub assembly: Assembly,
    /// Condition number above which the Newton–Euler system counts as singular.
    pub singular_condition: f64,
}

/// The loop closure A + L₁u₁ + L₂u₂ = O at one posture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DyadPosition {
    pub k: Vector2<f64>,
    /// Unit vector A → K.
    pub u1: Vector2<f64>,
    /// Unit vector K → O.
    pub u2: Vector2<f64>,
    /// Signed angle from u₁ to u₂ [rad]; 0 when the dyad is straight.
    pub bend: f64,
    /// The free end of the lower link, which runs from K through O [m].
    pub lower_end: Vector2<f64>,
}

/// Link angular velocities and accelerations (counter-clockwise positive) and centroid motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DyadMotion {
    pub w1: f64,
    pub w2: f64,
    pub dw1: f64,
    pub dw2: f64,
    pub v_k: Vector2<f64>,
    pub a_k: Vector2<f64>,
    pub c1: Vector2<f64>,
    pub c2: Vector2<f64>,
    pub v_c1: Vector2<f64>,
    pub v_c2: Vector2<f64>,
    pub a_c1: Vector2<f64>,
    pub a_c2: Vector2<f64>,
}

/// Pin forces: on the upper link at A (from the thigh) and at K (from the lower link), and on
/// the lower link at O (from the calf). The exoskeleton's force on the calf is f_e = −f_o.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinForces {
    pub f_a: Vector2<f64>,
    pub f_k: Vector2<f64>,
    pub f_o: Vector2<f64>,
}

/// A posture the dyad cannot reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unreachable {
    pub ao: f64,
    pub min: f64,
    pub max: f64,
}

/// Why a sample has no exoskeleton loads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Singular {
    /// The links are (numerically) aligned: the loop closure cannot be differentiated.
    Straight,
    /// The Newton–Euler system's condition number exceeds the threshold (None: not invertible).
    IllConditioned(Option<f64>),
}

impl Dyad {
    /// Position stage: K from |AK| = L₁, |KO| = L₂, the intersection nearest `near`.
    pub fn assemble(
        &self,
        o: Vector2<f64>,
        near: Vector2<f64>,
    ) -> Result<DyadPosition, Unreachable> {
        let (l1, l2) = (self.l1, self.l2);
        let d = o - self.a;
        let (dist, min, max) = self.reach(o)?;
        // Triangle height from Heron's factors, 4D²h² = (max−D)(max+D)(D−min)(D+min): accurate
        // near the straight (tangent) posture where max − D is tiny.
        let h2 = (max - dist).max(0.0) * (max + dist) * (dist - min).max(0.0) * (dist + min);
        let h = h2.sqrt() / (2.0 * dist);
        let along = (dist * dist + l1 * l1 - l2 * l2) / (2.0 * dist);
        let e = d / dist;
        let n = perp(e);
        let base = self.a + along * e;
        let (k1, k2) = (base + h * n, base - h * n);
        let k = if (k1 - near).norm_squared() <= (k2 - near).norm_squared() {
            k1
        } else {
            k2
        };
        Ok(self.position_from_knee(o, k))
    }

    /// |AO| and the reachable range [|L₁ − L₂|, L₁ + L₂] (with a 10⁻¹² relative tolerance for
    /// the straight posture), or why O cannot be reached.
    pub fn reach(&self, o: Vector2<f64>) -> Result<(f64, f64, f64), Unreachable> {
        let dist = (o - self.a).norm();
        let (min, max) = ((self.l1 - self.l2).abs(), self.l1 + self.l2);
        let tol = 1e-12 * max;
        if dist > max + tol || dist < min - tol || dist == 0.0 {
            return Err(Unreachable { ao: dist, min, max });
        }
        Ok((dist, min, max))
    }

    /// Unit vectors and bend for a given K.
    fn position_from_knee(&self, o: Vector2<f64>, k: Vector2<f64>) -> DyadPosition {
        let u1 = (k - self.a) / self.l1;
        let u2 = (o - k) / self.l2;
        DyadPosition {
            k,
            u1,
            u2,
            bend: cross(u1, u2).atan2(u1.dot(&u2)),
            lower_end: k + self.lower.length * u2,
        }
    }

    /// The loop-closure Jacobian [L₁ J u₁, L₂ J u₂] (maps link rates to v_O).
    fn jacobian(&self, p: &DyadPosition) -> Matrix2<f64> {
        let (c1, c2) = (self.l1 * perp(p.u1), self.l2 * perp(p.u2));
        Matrix2::new(c1.x, c2.x, c1.y, c2.y)
    }

    /// Velocity and acceleration stages: solve J [ω₁ ω₂]ᵀ = v_O and
    /// J [ω̇₁ ω̇₂]ᵀ = a_O + L₁ω₁²u₁ + L₂ω₂²u₂, then the centroids' motion.
    pub fn motion(
        &self,
        p: &DyadPosition,
        v_o: Vector2<f64>,
        a_o: Vector2<f64>,
    ) -> Result<DyadMotion, Singular> {
        let jac = self.jacobian(p);
        let det = jac.determinant();
        if det.abs() <= 1e-12 * self.l1 * self.l2 {
            return Err(Singular::Straight);
        }
        let inv = jac.try_inverse().ok_or(Singular::Straight)?;
        let w = inv * v_o;
        let (w1, w2) = (w.x, w.y);
        let rhs = a_o + self.l1 * w1 * w1 * p.u1 + self.l2 * w2 * w2 * p.u2;
        let dw = inv * rhs;
        let (dw1, dw2) = (dw.x, dw.y);
        let v_k = self.l1 * w1 * perp(p.u1);
        let a_k = self.l1 * (dw1 * perp(p.u1) - w1 * w1 * p.u1);
        let (h1, h2) = (0.5 * self.upper.length, 0.5 * self.lower.length);
        Ok(DyadMotion {
            w1,
            w2,
            dw1,
            dw2,
            v_k,
            a_k,
            c1: self.a + h1 * p.u1,
            c2: p.k + h2 * p.u2,
            v_c1: h1 * w1 * perp(p.u1),
            v_c2: v_k + h2 * w2 * perp(p.u2),
            a_c1: h1 * (dw1 * perp(p.u1) - w1 * w1 * p.u1),
            a_c2: a_k + h2 * (dw2 * perp(p.u2) - w2 * w2 * p.u2),
        })
    }

    /// The Newton–Euler system M x = b for x = (f_a, f_k, f_o), moment rows divided by L₁ so
    /// that M is dimensionless: upper link F_A + F_K = m₁(a₁ − g), (A−c₁)×F_A + (K−c₁)×F_K = I₁ω̇₁;
    /// lower link −F_K + F_O = m₂(a₂ − g), −(K−c₂)×F_K + (O−c₂)×F_O = I₂ω̇₂.
    pub fn newton_euler_system(
        &self,
        p: &DyadPosition,
        m: &DyadMotion,
        o: Vector2<f64>,
    ) -> (Matrix6<f64>, Vector6<f64>) {
        let s = 1.0 / self.l1;
        let moment = |r: Vector2<f64>| [-r.y * s, r.x * s];
        let (ra, rk1) = (moment(self.a - m.c1), moment(p.k - m.c1));
        let (rk2, ro) = (moment(p.k - m.c2), moment(o - m.c2));
        #[rustfmt::skip]
        let mat = Matrix6::new(
            1.0,   0.0,   1.0,     0.0,     0.0,   0.0,
            0.0,   1.0,   0.0,     1.0,     0.0,   0.0,
            ra[0], ra[1], rk1[0],  rk1[1],  0.0,   0.0,
            0.0,   0.0,   -1.0,    0.0,     1.0,   0.0,
            0.0,   0.0,   0.0,     -1.0,    0.0,   1.0,
            0.0,   0.0,   -rk2[0], -rk2[1], ro[0], ro[1],
        );
        let r1 = self.upper.mass * (m.a_c1 - self.gravity);
        let r2 = self.lower.mass * (m.a_c2 - self.gravity);
        let rhs = Vector6::new(
            r1.x,
            r1.y,
            self.upper.inertia * m.dw1 * s,
            r2.x,
            r2.y,
            self.lower.inertia * m.dw2 * s,
        );
        (mat, rhs)
    }

    /// Inverse-dynamics stage: pin forces from the 6×6 system (LU), with its 1-norm condition
    /// number ‖M‖₁‖M⁻¹‖₁.
    pub fn pin_forces(
        &self,
        p: &DyadPosition,
        m: &DyadMotion,
        o: Vector2<f64>,
    ) -> Result<(PinForces, f64), Singular> {
        let (mat, rhs) = self.newton_euler_system(p, m, o);
        let inv = mat
            .lu()
            .try_inverse()
            .ok_or(Singular::IllConditioned(None))?;
        let cond = one_norm(&mat) * one_norm(&inv);
        if cond.is_nan() || cond > self.singular_condition {
            return Err(Singular::IllConditioned(cond.is_finite().then_some(cond)));
        }
        let x = inv * rhs;
        Ok((
            PinForces {
                f_a: Vector2::new(x[0], x[1]),
                f_k: Vector2::new(x[2], x[3]),
                f_o: Vector2::new(x[4], x[5]),
            },
            cond,
        ))
    }

    /// Self-check: each link's Newton–Euler residual with the solved forces, evaluated from the
    /// physical equations (not the matrix): |m a − ΣF − m g| + |I ω̇ − ΣM|/L₁ per link [N].
    pub fn residuals(
        &self,
        p: &DyadPosition,
        m: &DyadMotion,
        o: Vector2<f64>,
        f: &PinForces,
    ) -> [f64; 2] {
        let upper_force = self.upper.mass * m.a_c1 - f.f_a - f.f_k - self.upper.mass * self.gravity;
        let upper_moment =
            self.upper.inertia * m.dw1 - cross(self.a - m.c1, f.f_a) - cross(p.k - m.c1, f.f_k);
        let lower_force = self.lower.mass * m.a_c2 + f.f_k - f.f_o - self.lower.mass * self.gravity;
        let lower_moment =
            self.lower.inertia * m.dw2 + cross(p.k - m.c2, f.f_k) - cross(o - m.c2, f.f_o);
        [
            upper_force.norm() + upper_moment.abs() / self.l1,
            lower_force.norm() + lower_moment.abs() / self.l1,
        ]
    }

    /// Kinetic energy of both links [J].
    pub fn kinetic_energy(&self, m: &DyadMotion) -> f64 {
        0.5 * (self.upper.mass * m.v_c1.norm_squared()
            + self.upper.inertia * m.w1 * m.w1
            + self.lower.mass * m.v_c2.norm_squared()
            + self.lower.inertia * m.w2 * m.w2)
    }

    /// d/dt of the links' kinetic energy from the accelerations [W].
    pub fn kinetic_power(&self, m: &DyadMotion) -> f64 {
        self.upper.mass * m.v_c1.dot(&m.a_c1)
            + self.upper.inertia * m.w1 * m.dw1
            + self.lower.mass * m.v_c2.dot(&m.a_c2)
            + self.lower.inertia * m.w2 * m.dw2
    }

    /// Power of gravity on both links [W].
    pub fn gravity_power(&self, m: &DyadMotion) -> f64 {
        self.gravity
            .dot(&(self.upper.mass * m.v_c1 + self.lower.mass * m.v_c2))
    }
}

fn one_norm(m: &Matrix6<f64>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}
