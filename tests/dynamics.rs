//! Flexion dynamics (MODEL.md §2, §4–6) checked against analytic cases and consistency
//! conditions that do not use the code's own output as the reference.

use kneesim::dynamics::{CaseSample, inverse_dynamics};
use kneesim::exoskeleton::cross;
use kneesim::run::{FlexionRun, FlexionSample};
use kneesim::knee::{KneeModel, e_r, e_theta};
use kneesim::trajectory::Motion;
use kneesim::{InputError, KneeCase, Model, Params};
use nalgebra::Vector2;

fn model(edit: impl FnOnce(&mut Params)) -> Model {
    let mut p = Params::default();
    edit(&mut p);
    Model::new(p).expect("valid parameters")
}

fn run(m: &Model) -> Vec<FlexionSample> {
    FlexionRun::new(m, false)
        .expect("run")
        .collect_all()
        .expect("samples")
}

/// Both knees at one instant, K on the branch nearest `near`.
fn at(m: &Model, motion: &Motion, near: [Vector2<f64>; 2]) -> [CaseSample; 2] {
    KneeCase::ALL.map(|c| {
        inverse_dynamics(&m.calf, &m.knees[c], &m.dyads[c], motion, near[c as usize])
            .expect("reachable")
    })
}

/// Both cases of a sample in [`KneeCase::ALL`] order.
fn cases(s: &FlexionSample) -> [CaseSample; 2] {
    [s.cases.bjk, s.cases.pj]
}

/// The dyads in [`KneeCase::ALL`] order.
fn dyads(m: &Model) -> [kneesim::exoskeleton::Dyad; 2] {
    [m.dyads.bjk, m.dyads.pj]
}

#[test]
fn static_equilibrium_gives_the_weight_components() {
    let m = model(|_| {});
    let g = m.calf.mass * m.calf.gravity;
    for deg in [-5.0f64, 0.0, 20.0, 47.0, 90.0, 115.0] {
        let th = deg.to_radians();
        let motion = Motion {
            t: 0.0,
            theta: th,
            omega: 0.0,
            alpha: 0.0,
        };
        for s in at(&m, &motion, [Vector2::zeros(); 2]) {
            assert!((s.no_exo.f_r + g * th.sin()).abs() < 1e-12, "f_r at {deg}°");
            assert!(
                (s.no_exo.f_theta + g * th.cos()).abs() < 1e-12,
                "f_θ at {deg}°"
            );
            assert!(
                (s.no_exo.tau_a + s.knee.r * g * th.cos()).abs() < 1e-12,
                "τ_a at {deg}°"
            );
        }
    }
}

#[test]
fn static_exoskeleton_carries_its_own_weight() {
    // At rest the pin forces at A and O together hold the links' weight (vertical balance of
    // the dyad), whatever the posture.
    let m = model(|p| p.exo.eta_kg_per_m = 1.3);
    let weight = (m.dyads.bjk.upper.mass + m.dyads.bjk.lower.mass) * m.calf.gravity;
    for deg in [-5.0f64, 10.0, 60.0, 115.0] {
        let motion = Motion {
            t: 0.0,
            theta: deg.to_radians(),
            omega: 0.0,
            alpha: 0.0,
        };
        for s in at(&m, &motion, [Vector2::zeros(); 2]) {
            let e = s.exo.expect("not singular");
            let support = e.forces.f_a + e.forces.f_o;
            assert!(
                support.x.abs() < 1e-9 && (support.y - weight).abs() < 1e-9,
                "{deg}°: {support:?}"
            );
        }
    }
}

#[test]
fn torque_is_r_times_tangential_force_for_a_point_mass() {
    let m = model(|_| {});
    for s in run(&m) {
        for c in &cases(&s) {
            let scale = 1.0 + c.no_exo.tau_a.abs();
            assert!((c.no_exo.tau_a - c.knee.r * c.no_exo.f_theta).abs() < 1e-12 * scale);
            if let Ok(e) = &c.exo {
                let scale = 1.0 + e.loads.tau_a.abs();
                assert!((e.loads.tau_a - c.knee.r * e.loads.f_theta).abs() < 1e-11 * scale);
            }
        }
    }
}

#[test]
fn inertia_about_o_adds_j_o_theta_ddot_to_the_torque_only() {
    let (a, b) = (model(|_| {}), model(|p| p.leg.j_o_kg_m2 = 0.05));
    for (x, y) in run(&a).iter().zip(run(&b)) {
        for (cx, cy) in cases(x).iter().zip(&cases(&y)) {
            assert_eq!(cx.no_exo.f_r, cy.no_exo.f_r);
            assert!((cy.no_exo.tau_a - cx.no_exo.tau_a - 0.05 * x.motion.alpha).abs() < 1e-12);
        }
    }
}

#[test]
fn bjk_equals_pj_when_r_is_constant() {
    let r_mm = 263.87;
    let m = model(|p| {
        p.knee.eq8_mm = vec![r_mm];
        p.knee.r_pj_mm = Some(r_mm);
    });
    for s in run(&m) {
        let [b, p] = &cases(&s);
        assert_eq!(b.knee, p.knee);
        assert_eq!(b.no_exo, p.no_exo);
        match (&b.exo, &p.exo) {
            (Ok(x), Ok(y)) => assert_eq!(x.loads, y.loads),
            (Err(_), Err(_)) => {}
            other => panic!("singular in one case only: {other:?}"),
        }
    }
}

#[test]
fn loop_closure_holds_along_the_whole_trajectory() {
    let m = model(|_| {});
    for s in run(&m) {
        for (i, c) in cases(&s).iter().enumerate() {
            let d = &dyads(&m)[i];
            assert!(
                ((c.dyad.k - d.a).norm() - d.l1).abs() < 1e-12,
                "|AK| at {}",
                s.index
            );
            assert!(
                ((c.knee.o - c.dyad.k).norm() - d.l2).abs() < 1e-12,
                "|KO| at {}",
                s.index
            );
        }
    }
}

#[test]
fn fitting_puts_k_at_ci_and_pj_keeps_it_there() {
    let m = model(|_| {});
    let s = run(&m);
    assert!(s[0].cases.bjk.dyad.k.norm() < 1e-12 && s[0].cases.pj.dyad.k.norm() < 1e-12);
    // With PJ, K = Ci is a solution at every posture and continuity keeps it (the exoskeleton
    // turns rigidly with the leg), also through the straight posture at θ = 0.
    for x in &s {
        assert!(
            x.cases.pj.dyad.k.norm() < 1e-6,
            "PJ K left Ci at sample {}",
            x.index
        );
    }
    // With BJK the dyad never straightens: r(θ) < L₂ near full extension.
    assert!(
        s.iter()
            .all(|x| x.cases.bjk.dyad.bend.abs() > 3f64.to_radians())
    );
}

/// Central difference of a sampled quantity over an exact time step.
fn central(m: &Model, t: f64, h: f64, f: impl Fn(&[CaseSample; 2]) -> [f64; 2]) -> [f64; 2] {
    let near = at(m, &m.profile.at(t), [Vector2::zeros(); 2]).map(|c| c.dyad.k);
    let (a, b) = (
        f(&at(m, &m.profile.at(t - h), near)),
        f(&at(m, &m.profile.at(t + h), near)),
    );
    [(b[0] - a[0]) / (2.0 * h), (b[1] - a[1]) / (2.0 * h)]
}

#[test]
fn analytic_rates_match_central_differences() {
    let m = model(|p| p.exo.assembly = kneesim::exoskeleton::Assembly::NearestCi);
    let h = 1e-6;
    // Inside each phase, away from θ = 0 (PJ is singular there) and from the switches.
    for t in [0.12, 0.4, 0.7, 1.1, 1.45, 1.7, 1.93] {
        let s = at(&m, &m.profile.at(t), [Vector2::zeros(); 2]);
        let e = s.map(|c| c.exo.expect("regular"));
        // r: ṙ and r̈ (the Eq. 3 chain rule against differences in time).
        let dr = central(&m, t, h, |c| [c[0].knee.r, c[1].knee.r]);
        let ddr = central(&m, t, h, |c| [c[0].knee.r_dot, c[1].knee.r_dot]);
        // The exoskeleton knee K.
        let dkx = central(&m, t, h, |c| [c[0].dyad.k.x, c[1].dyad.k.x]);
        let dky = central(&m, t, h, |c| [c[0].dyad.k.y, c[1].dyad.k.y]);
        // Both link angles and their rates.
        let ang = |u: Vector2<f64>| u.y.atan2(u.x);
        let dphi1 = central(&m, t, h, |c| [ang(c[0].dyad.u1), ang(c[1].dyad.u1)]);
        let dphi2 = central(&m, t, h, |c| [ang(c[0].dyad.u2), ang(c[1].dyad.u2)]);
        let dw1 = central(&m, t, h, |c| {
            c.map(|x| x.exo.as_ref().map_or(0.0, |e| e.motion.w1))
        });
        let dw2 = central(&m, t, h, |c| {
            c.map(|x| x.exo.as_ref().map_or(0.0, |e| e.motion.w2))
        });
        for i in 0..2 {
            let tol = |v: f64| 1e-6 * (1.0 + v.abs());
            assert!(
                (dr[i] - s[i].knee.r_dot).abs() < tol(s[i].knee.r_dot),
                "ṙ at {t}"
            );
            assert!(
                (ddr[i] - s[i].knee.r_ddot).abs() < 1e-5 * (1.0 + s[i].knee.r_ddot.abs()),
                "r̈ at {t}"
            );
            assert!(
                (dkx[i] - e[i].motion.v_k.x).abs() < tol(e[i].motion.v_k.x),
                "K̇x at {t}: {} vs {}",
                dkx[i],
                e[i].motion.v_k.x
            );
            assert!(
                (dky[i] - e[i].motion.v_k.y).abs() < tol(e[i].motion.v_k.y),
                "K̇y at {t}"
            );
            assert!(
                (dphi1[i] - e[i].motion.w1).abs() < tol(e[i].motion.w1),
                "ω₁ at {t}"
            );
            assert!(
                (dphi2[i] - e[i].motion.w2).abs() < tol(e[i].motion.w2),
                "ω₂ at {t}"
            );
            assert!(
                (dw1[i] - e[i].motion.dw1).abs() < 1e-5 * (1.0 + e[i].motion.dw1.abs()),
                "ω̇₁ at {t}"
            );
            assert!(
                (dw2[i] - e[i].motion.dw2).abs() < 1e-5 * (1.0 + e[i].motion.dw2.abs()),
                "ω̇₂ at {t}"
            );
        }
    }
}

#[test]
fn newton_euler_residuals_vanish_and_a_reduced_solve_agrees() {
    let m = model(|p| p.exo.eta_kg_per_m = 0.8);
    for s in run(&m) {
        for (case, c) in s.cases.iter() {
            let Ok(e) = &c.exo else { continue };
            assert!(
                e.residual[0] < 1e-9 && e.residual[1] < 1e-9,
                "residual {:?} at {}",
                e.residual,
                s.index
            );
            // Independent solve: eliminate F_A and F_O by the force balances, leaving the two
            // moment balances (about A and about O) as a 2×2 system in F_K.
            let d = &m.dyads[case];
            let (p, mo) = (&c.dyad, &e.motion);
            let r1 = d.upper.mass * (mo.a_c1 - d.gravity);
            let r2 = d.lower.mass * (mo.a_c2 - d.gravity);
            let b1 = d.upper.inertia * mo.dw1 - cross(d.a - mo.c1, r1);
            let b2 = d.lower.inertia * mo.dw2 - cross(c.knee.o - mo.c2, r2);
            let (ka, ok) = (p.k - d.a, c.knee.o - p.k);
            let det = ka.x * ok.y - ka.y * ok.x;
            let fk = Vector2::new((b1 * ok.x - b2 * ka.x) / det, (b1 * ok.y - b2 * ka.y) / det);
            let fo = r2 + fk;
            let scale = 1.0 + fo.norm();
            assert!(
                (fk - e.forces.f_k).norm() < 1e-9 * scale,
                "F_K at {}",
                s.index
            );
            assert!(
                (fo - e.forces.f_o).norm() < 1e-9 * scale,
                "F_O at {}",
                s.index
            );
        }
    }
}

#[test]
fn power_of_knee_loads_and_gravity_equals_the_rate_of_kinetic_energy() {
    // Kinetic energy of calf and links from positions and velocities only; its rate by central
    // differences in time, against the power of the knee loads and gravity.
    let m = model(|p| {
        p.exo.eta_kg_per_m = 1.0;
        p.leg.j_o_kg_m2 = 0.03;
        p.exo.assembly = kneesim::exoskeleton::Assembly::NearestCi;
    });
    let h = 1e-6;
    let energy = |c: &CaseSample, motion: &Motion, i: usize| {
        let e = c.exo.as_ref().expect("regular");
        m.calf.kinetic_energy(motion, &c.knee) + dyads(&m)[i].kinetic_energy(&e.motion)
    };
    for t in [0.1, 0.35, 0.8, 1.2, 1.6, 1.9] {
        let (mm, mp, m0) = (m.profile.at(t - h), m.profile.at(t + h), m.profile.at(t));
        let near = at(&m, &m0, [Vector2::zeros(); 2]).map(|c| c.dyad.k);
        let (a, b, s) = (at(&m, &mm, near), at(&m, &mp, near), at(&m, &m0, near));
        for i in 0..2 {
            let dt_energy = (energy(&b[i], &mp, i) - energy(&a[i], &mm, i)) / (2.0 * h);
            let c = &s[i];
            let e = c.exo.as_ref().expect("regular");
            let g = m.calf.gravity;
            let gravity = -g
                * (m.calf.mass * c.knee.v.y
                    + dyads(&m)[i].upper.mass * e.motion.v_c1.y
                    + dyads(&m)[i].lower.mass * e.motion.v_c2.y);
            let knee = e.loads.f_r * c.knee.r_dot + e.loads.tau_a * m0.omega;
            let power = knee + gravity;
            assert!(
                (power - dt_energy).abs() < 1e-6 * (1.0 + power.abs()),
                "t = {t}, case {i}: {power} vs {dt_energy}"
            );
            assert!(
                e.power_residual.abs() < 1e-10,
                "logged power residual {}",
                e.power_residual
            );
        }
    }
}

#[test]
fn pj_loads_grow_like_one_over_sin_theta_and_change_sign_while_bjk_stays_finite() {
    let m = model(|_| {});
    let t0 = m.profile.time_at(0.0);
    let near = [Vector2::zeros(); 2];
    let f_r = |deg: f64, case: usize| {
        let t = m.profile.time_at(deg.to_radians());
        let motion = m.profile.at(t);
        at(&m, &motion, near)[case].exo.expect("regular").loads.f_r
    };
    // f_r sin θ tends to the same magnitude from both sides, with opposite signs.
    let limits: Vec<(f64, f64)> = [0.3, 0.03, 0.003]
        .iter()
        .map(|&d: &f64| {
            (
                f_r(-d, 1) * (-d).to_radians().sin(),
                f_r(d, 1) * d.to_radians().sin(),
            )
        })
        .collect();
    for w in limits.windows(2) {
        assert!(
            (w[1].0 - w[0].0).abs() < 0.05 * w[0].0.abs(),
            "f_r sin θ below 0 converges: {limits:?}"
        );
    }
    let (below, above) = limits[2];
    assert!(
        (below - above).abs() < 0.01 * below.abs(),
        "same limit from both sides: {limits:?}"
    );
    assert!(
        f_r(-0.003, 1) > 1e4 && f_r(0.003, 1) < -1e4,
        "sign change across 0"
    );
    // Every link force scales with η while the calf's own terms stay finite, so the limit of
    // f_r sin θ doubles when η does.
    let heavy = model(|p| p.exo.eta_kg_per_m = 1.0);
    let t = heavy.profile.time_at((-0.003f64).to_radians());
    let f_heavy = at(&heavy, &heavy.profile.at(t), near)[1]
        .exo
        .expect("regular")
        .loads
        .f_r;
    let ratio = f_heavy * (-0.003f64).to_radians().sin() / below;
    assert!(
        (ratio - 2.0).abs() < 0.01,
        "limit ratio for η = 1 vs 0.5: {ratio}"
    );
    // BJK stays finite through θ = 0.
    for d in [-0.5, -0.05, -0.005, 0.0, 0.005, 0.05, 0.5] {
        assert!(f_r(d, 0).abs() < 100.0, "BJK f_r at {d}° = {}", f_r(d, 0));
    }
    // At θ = 0 exactly PJ is flagged singular, never NaN.
    let s = at(&m, &m.profile.at(t0), near);
    assert!(s[1].exo.is_err());
}

#[test]
fn singular_samples_are_flagged_not_infinite() {
    let m = model(|_| {});
    let s = run(&m);
    let flagged: Vec<usize> = s
        .iter()
        .filter(|x| x.cases.pj.exo.is_err())
        .map(|x| x.index)
        .collect();
    assert_eq!(
        flagged,
        vec![250],
        "PJ is singular exactly at θ = 0 (t = 0.25 s)"
    );
    for x in &s {
        for c in &cases(x) {
            if let Ok(e) = &c.exo {
                assert!(e.loads.f_r.is_finite() && e.condition.is_finite());
            }
        }
    }
}

#[test]
fn pj_loads_depend_on_r_only_through_the_pin_radius() {
    // A PJ sample rotates rigidly: v_O ⟂ e_r and a_O = −rθ̇² e_r + rθ̈ e_θ.
    let m = model(|_| {});
    for x in run(&m).iter().step_by(97) {
        let c = x.case(KneeCase::Pj);
        let th = x.motion.theta;
        assert!(c.knee.v.dot(&e_r(th)).abs() < 1e-15);
        let a =
            -c.knee.r * x.motion.omega.powi(2) * e_r(th) + c.knee.r * x.motion.alpha * e_theta(th);
        assert!((c.knee.a - a).norm() < 1e-14);
        assert_eq!(m.knees.pj.radial(th).dr, 0.0);
    }
}

#[test]
fn unreachable_geometry_is_an_error_naming_posture_and_lengths() {
    // Fitted at 60° with a 1 cm upper link, the dyad spans only L₂ ± L₁ = r(60°) ± 0.01 m, while
    // with BJK |AO| ≈ r(θ) + 0.01 cos θ m and r grows by another 10 mm towards 90°.
    let mut p = Params::default();
    p.exo.theta_align_deg = Some(60.0);
    p.exo.upper_link_length_m = 0.01;
    match Model::new(p) {
        Err(e @ InputError::Unreachable { .. }) => {
            let InputError::Unreachable {
                posture,
                ao_m,
                l1_m,
                l2_m,
                max_m,
                ..
            } = &e
            else {
                unreachable!()
            };
            assert!(
                posture.contains("θ = ") && posture.contains("(t = ") && posture.contains("BJK"),
                "{posture}"
            );
            assert_eq!(*l1_m, 0.01);
            let r60 = Model::new(Params::default()).expect("defaults").knees.bjk
                .radial(60f64.to_radians())
                .r;
            assert!(
                (l2_m - r60).abs() < 1e-12
                    && *ao_m > *max_m
                    && (*max_m - l1_m - l2_m).abs() < 1e-15
            );
            let msg = e.to_string();
            assert!(
                msg.contains("L1 = 0.010000 m") && msg.contains("cannot reach"),
                "{msg}"
            );
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
}

#[test]
fn default_loads_match_the_independent_reference_implementation() {
    // tests/fixtures/reference_flexion.csv: samples of an independent Python implementation of
    // MODEL.md (numpy, written without access to this code), every 25 ms and around θ = 0.
    let text = include_str!("fixtures/reference_flexion.csv");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let m = model(|_| {});
    let s = run(&m);
    let mut checked = 0;
    for line in lines {
        let v: Vec<&str> = line.split(',').collect();
        let t: f64 = v[col("t")].parse().expect("t");
        let i = (t / m.grid.dt()).round() as usize;
        let theta: f64 = v[col("theta_deg")].parse().expect("θ");
        assert!((s[i].motion.theta.to_degrees() - theta).abs() < 1e-9);
        for (ci, case) in ["bjk", "pj"].iter().enumerate() {
            let c = &cases(&s[i])[ci];
            let exo = c.exo.as_ref().ok().map(|e| e.loads);
            let pairs = [
                ("fr_noexo", Some(c.no_exo.f_r)),
                ("ftheta_noexo", Some(c.no_exo.f_theta)),
                ("tau_noexo", Some(c.no_exo.tau_a)),
                ("fr_exo", exo.map(|l| l.f_r)),
                ("ftheta_exo", exo.map(|l| l.f_theta)),
                ("tau_exo", exo.map(|l| l.tau_a)),
            ];
            for (name, ours) in pairs {
                let cell = v[col(&format!("{case}_{name}"))];
                match (cell.parse::<f64>(), ours) {
                    (Ok(r), Some(o)) => {
                        let tol = if theta.abs() > 1.0 {
                            1e-3 * r.abs().max(1e-3)
                        } else {
                            1e-6 * r.abs().max(1.0)
                        };
                        assert!(
                            (o - r).abs() <= tol,
                            "{case} {name} at t = {t}: {o} vs reference {r}"
                        );
                        checked += 1;
                    }
                    (Err(_), None) => {}
                    other => panic!("{case} {name} at t = {t}: presence differs {other:?}"),
                }
            }
        }
    }
    assert!(checked > 900, "{checked} values compared");
}
