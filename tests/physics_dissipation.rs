//! Damped contacts (docs/dissipation.md): the undamped limit is the elastic code bit for bit,
//! the coefficient of restitution of two-body collisions matches its theory (the series of
//! Ramírez et al. and granchain's converged reference for viscoelastic Hertz, the damped
//! oscillator for a linear dashpot on a linear spring), the energy balance K + U + D = E0
//! holds, methods that cannot run velocity-dependent forces refuse them, and random damped
//! chains never gain energy and keep their momentum.

use granchain::chain::law::{ContactEnd, DampingModel};
use granchain::chain::{Chain, ChainBuilder, Material};
use granchain::config::Config;
use granchain::integrators::{find, Counters, Integrator, Settings, METHODS};
use granchain::run::{self, Observe, Stop};
use granchain::state::State;
use granchain::theory::restitution::{self, dashpot_linear};
use granchain::theory::restitution_reference::{reference, ScaledDamping};

const STEEL: Material = Material {
    youngs_modulus: 193e9,
    poisson_ratio: 0.3,
};
/// A soft polymer-like material (E = 10 GPa, density 1200 kg/m^3).
const SOFT: Material = Material {
    youngs_modulus: 1e10,
    poisson_ratio: 0.3,
};

fn sphere(rho: f64, r: f64) -> f64 {
    rho * 4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

/// A short damped run of the paper's chain through the config, as a user would write it.
fn paper_run(method: &str, extra: &[&str]) -> granchain::run::RunOutput {
    let mut sets = vec![
        "chain.beads=24".to_string(),
        format!("integrator.method=\"{method}\""),
        "integrator.dt=2e-7".to_string(),
        "stop.end_time=4e-4".to_string(),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    let c = Config::from_toml("", &sets, "test").unwrap();
    run::simulate(&c.resolve().unwrap(), None).unwrap()
}

/// A = 0 and c = 0 run exactly the elastic code: the same bits at the end, for every method
/// that runs damped chains and for the elastic default path (fused kernels included).
#[test]
fn undamped_limit_is_bit_identical() {
    for m in METHODS.iter().filter(|m| m.info.velocity_forces) {
        let name = m.info.name;
        let elastic = paper_run(name, &[]);
        for extra in [
            &[
                "chain.dissipation=\"viscoelastic\"",
                "chain.dissipative_constant=0.0",
            ][..],
            &[
                "chain.dissipation=\"dashpot\"",
                "chain.dashpot_coefficient=0.0",
            ][..],
            &["chain.dissipation=\"none\""][..],
        ] {
            let damped = paper_run(name, extra);
            assert_eq!(damped.final_state, elastic.final_state, "{name} {extra:?}");
            assert!(damped.energy.dissipated.is_none());
        }
    }
}

/// A two-body collision of masses `m1` (moving at `v`) and `m2`: the coefficient of
/// restitution `(v2 - v1) / v` after the contact has ended, with `method` at `steps` steps
/// per natural time `T = (m_eff/k)^{2/5} v^{-1/5}`.
#[allow(clippy::too_many_arguments)]
fn collide(
    mat: Material,
    rho: f64,
    s: f64,
    v: f64,
    exponent: f64,
    model: DampingModel,
    coeff: f64,
    end: ContactEnd,
    method: &str,
    steps: f64,
) -> (f64, Chain) {
    collide_rtol(
        mat, rho, s, v, exponent, model, coeff, end, method, steps, 1e-8,
    )
}

/// [`collide`] with the relative tolerance `rtol` of an adaptive method (`T/steps` is then
/// its first step).
#[allow(clippy::too_many_arguments)]
fn collide_rtol(
    mat: Material,
    rho: f64,
    s: f64,
    v: f64,
    exponent: f64,
    model: DampingModel,
    coeff: f64,
    end: ContactEnd,
    method: &str,
    steps: f64,
    rtol: f64,
) -> (f64, Chain) {
    let r = 0.025;
    let m1 = sphere(rho, r);
    let chain = ChainBuilder::explicit(vec![m1, s * m1], vec![r, r], vec![mat, mat])
        .exponent(exponent)
        .damping(model, end, vec![coeff])
        .build()
        .unwrap();
    let k = chain.stiffness[0];
    let m_eff = m1 * s * m1 / (m1 + s * m1);
    let t = if exponent == 1.0 {
        (m_eff / k).sqrt()
    } else {
        (m_eff / k).powf(0.4) * v.powf(-0.2)
    };
    let dt = t / steps;
    let entry = find(method).unwrap();
    let mut m: Box<dyn Integrator> = (entry.make)(&Settings {
        dt,
        rtol,
        atol: None,
    });
    let mut cur = State::at_rest_with_velocities(&chain, vec![v, 0.0]);
    let mut next = State::zeros(2);
    let mut c = Counters::default();
    m.start(&chain, &cur).unwrap();
    // Every contact here ends within 5 T (elastic: 3.2 T; the damped ones end sooner under
    // the force rule and within 4 T for the damping used); 8 T leaves them flying apart.
    let t_end = 8.0 * t;
    while cur.t < t_end {
        m.step(&chain, &cur, &mut next, t_end, &mut c).unwrap();
        std::mem::swap(&mut cur, &mut next);
    }
    let overlap = chain.overlap(&cur.x, 0);
    assert!(overlap < 0.0, "still in contact at the end: {overlap}");
    ((cur.v[1] - cur.v[0]) / v, chain)
}

/// Viscoelastic Hertz, steel-like and soft, impact speeds 1e-4..10 m/s, both end rules,
/// mass ratios 1 and 2: granchain (RK4 and velocity Verlet) against the converged reference
/// of the scaled collision, and against the series of Ramírez et al. (tensile rule) where its
/// truncation bound allows.
///
/// Tolerance of a run at `T/steps`: its own change from the half-resolution run (a convergent
/// method's error at h/2 is below its change from h, when the error decreases at least
/// twofold), plus the reference's convergence evidence, plus 1e-12 of rounding.
#[test]
fn viscoelastic_restitution_matches_theory() {
    let steel_a = 2e-6; // s: epsilon ~ 0.93 at 1 m/s
    let soft_a = 3e-5; // s: epsilon ~ 0.5 at 1 m/s, beyond the series
    for (mat, rho, a) in [(STEEL, 7900.0, steel_a), (SOFT, 1200.0, soft_a)] {
        for &v in &[1e-4, 1e-2, 1.0, 10.0] {
            for end in [ContactEnd::Force, ContactEnd::Overlap] {
                for (s, method) in [(1.0, "rk4"), (2.0, "velocity-verlet")] {
                    let steps = if method == "rk4" { 200.0 } else { 2000.0 };
                    let run = |st| {
                        collide(
                            mat,
                            rho,
                            s,
                            v,
                            1.5,
                            DampingModel::Viscoelastic,
                            a,
                            end,
                            method,
                            st,
                        )
                    };
                    let (e_coarse, _) = run(steps / 2.0);
                    let (e, chain) = run(steps);
                    let k = chain.stiffness[0];
                    let m_eff = chain.mass[0] * chain.mass[1] / (chain.mass[0] + chain.mass[1]);
                    let beta = restitution::beta(a, k, m_eff, v);
                    let r = reference(ScaledDamping::Viscoelastic(beta), end, 40_000);
                    // Tensile rule: the contact ends at d = 0 inside a fixed step, where the
                    // force ~ (3/2) k A sqrt(d) d' has an infinite slope, so the error is not
                    // monotone in h. The straddling step's velocity error, in scaled units with
                    // x ~ h there: (3/2) beta sqrt(h) h (epsilon <= 1).
                    let h = 1.0 / steps;
                    let release = match end {
                        ContactEnd::Overlap => 1.5 * beta * h.powf(1.5),
                        ContactEnd::Force => 0.0,
                    };
                    let tol = (e - e_coarse).abs() + r.change + release + 1e-12;
                    assert!(
                        (e - r.epsilon).abs() <= tol,
                        "{method} v {v} beta {beta:.4} {end:?}: granchain {e} reference {} (tol {tol:.2e})",
                        r.epsilon
                    );
                    let x = restitution::series_variable(a, k, m_eff, v);
                    let bound = restitution::series_truncation_bound(x);
                    if end == ContactEnd::Overlap && x <= 0.3 && bound < 1e-3 {
                        let series = restitution::series(x);
                        assert!(
                            (e - series).abs() <= tol + bound + 1e-5,
                            "{method} v {v} x {x:.4}: granchain {e} series {series} (bound {bound:.2e})"
                        );
                    }
                }
            }
        }
    }
}

/// A linear dashpot on a linear spring (n = 1): the damped oscillator's closed form, both
/// rules, at two damping ratios and mass ratios 1 and 0.5. Tolerance as above from the run's
/// own refinement; the closed form is exact.
#[test]
fn linear_dashpot_restitution_is_the_damped_oscillator() {
    for zeta in [0.05, 0.3] {
        for end in [ContactEnd::Force, ContactEnd::Overlap] {
            for (s, method) in [(1.0, "rk4"), (0.5, "velocity-verlet")] {
                let m1 = sphere(7900.0, 0.025);
                let probe =
                    ChainBuilder::explicit(vec![m1, s * m1], vec![0.025; 2], vec![STEEL; 2])
                        .exponent(1.0)
                        .build()
                        .unwrap();
                let k = probe.stiffness[0];
                let m_eff = m1 * s * m1 / (m1 + s * m1);
                let c = zeta * 2.0 * (k * m_eff).sqrt();
                let steps = if method == "rk4" { 400.0 } else { 4000.0 };
                let run = |st| {
                    collide(
                        STEEL,
                        7900.0,
                        s,
                        0.5,
                        1.0,
                        DampingModel::Dashpot,
                        c,
                        end,
                        method,
                        st,
                    )
                    .0
                };
                let (e_coarse, e) = (run(steps / 2.0), run(steps));
                let exact = dashpot_linear(k, c, m_eff, end).unwrap();
                // Tensile rule: the force jumps from -c epsilon v to 0 at d = 0, inside a
                // fixed step: the straddling step misses at most that force for one step,
                // a relative velocity error c dt / m_eff = 2 zeta omega0 dt (epsilon <= 1).
                let release = match end {
                    ContactEnd::Overlap => 2.0 * zeta / steps,
                    ContactEnd::Force => 0.0,
                };
                let tol = (e - e_coarse).abs() + release + 1e-12;
                assert!(
                    (e - exact).abs() <= tol,
                    "{method} zeta {zeta} {end:?}: granchain {e} exact {exact} (tol {tol:.2e})"
                );
            }
        }
    }
}

/// The energy balance on the damped paper chain: K + U + D = E0 to the method's error, which
/// shrinks with the step. On this non-smooth chain the viscoelastic force switches on as
/// `sqrt(d)` at every contact onset, a kink a fixed step straddles with a local error
/// O(h^{5/2}): the global error falls at least as h^{3/2} for every method (docs/dissipation.md
/// §4), so halving dt must divide the balance error by 2^{3/2} / 2 (a factor 2 of slack for
/// where the onsets fall in the steps), and at the finer step it is below 1e-5 of E0. Also: D grows
/// monotonically, K + U ends below E0, and momentum is conserved (free ends).
#[test]
fn energy_balance_on_a_damped_chain() {
    for (method, order) in [("velocity-verlet", 1.5), ("rk4", 1.5), ("forest-ruth", 1.5)] {
        let go = |dt: &str| {
            paper_run(
                method,
                &[
                    "chain.dissipation=\"viscoelastic\"",
                    "chain.dissipative_constant=2e-6",
                    &format!("integrator.dt={dt}"),
                    "observe.invariants_every=1",
                ],
            )
        };
        let (coarse, fine) = (go("2e-7"), go("1e-7"));
        let (ec, ef) = (
            coarse.energy.max_relative_error,
            fine.energy.max_relative_error,
        );
        let d = fine.energy.dissipated.unwrap();
        let e0 = fine.energy.initial;
        assert!(d > 0.01 * e0, "{method}: dissipated {d} of {e0}");
        assert!(fine.energy.final_ < e0 - 0.5 * d, "{method}");
        assert!(ef < 1e-5, "{method}: balance error {ef:e}");
        assert!(
            ef <= ec / 2f64.powf(order) * 2.0 + 1e-13,
            "{method}: balance error {ec:e} -> {ef:e}, not order {order}"
        );
        assert!(fine.momentum.max_relative_error < 1e-12, "{method}");
        let per = fine.energy.dissipated_per_contact.unwrap();
        assert_eq!(per.len(), 25);
        assert!(per.iter().all(|&x| x >= 0.0));
        assert!((per.iter().sum::<f64>() / d - 1.0).abs() < 1e-12);
    }
}

/// Final state of `chain` struck with velocities `v0`, run to `t_end` by `method`.
fn final_state(chain: &Chain, v0: &[f64], method: &str, s: Settings, t_end: f64) -> (State, u64) {
    let entry = find(method).unwrap();
    let mut m = (entry.make)(&s);
    let mut cur = State::at_rest_with_velocities(chain, v0.to_vec());
    let mut next = State::zeros(chain.len());
    let mut c = Counters::default();
    m.start(chain, &cur).unwrap();
    while cur.t < t_end {
        m.step(chain, &cur, &mut next, t_end, &mut c).unwrap();
        std::mem::swap(&mut cur, &mut next);
    }
    (cur, c.force_evaluations)
}

/// The embedded RK pairs (stage velocities from their matrix A) and diffsol's solvers (with the
/// velocity block of the Jacobian) run a damped chain as the RK methods do: on the smooth
/// precompressed damped chain (contacts never open, the right-hand side is smooth) their
/// final displacements converge to RK4's at a step whose own error is at rounding level
/// (RK4 is order 4 there, docs/dissipation.md §4: 6e-7 at 4e-6 s, so ~1e-15 at 2e-8 s).
/// A tolerance-controlled method's global error falls at least as `rtol^{p/(p+1)}`, a factor
/// 100 for 1000x rtol at p = 2 (TR-BDF2, the lowest order here): it must fall tenfold from
/// rtol 1e-6 to 1e-9, and at 1e-9 be below 1e-5 of the largest displacement (10^4 rtol:
/// the RMS norm over 32 components and the ~1e3 steps of the run leave room for that).
#[test]
fn embedded_pairs_and_diffsol_run_damped_chains() {
    let chain = ChainBuilder::alternating(16, 0.5, 0.025, 7900.0, STEEL)
        .precompression(1000.0)
        .damping(DampingModel::Viscoelastic, ContactEnd::Force, vec![5e-6])
        .build()
        .unwrap();
    let mut v0 = vec![0.0; 16];
    v0[0] = 0.01;
    let t_end = 3e-4;
    let fixed = |dt| Settings {
        dt,
        rtol: 1e-8,
        atol: None,
    };
    let (reference, _) = final_state(&chain, &v0, "rk4", fixed(2e-8), t_end);
    let scale = reference.x.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let error = |x: &[f64]| {
        x.iter()
            .zip(&reference.x)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / scale
    };
    for method in [
        "dopri5",
        "dopri5-release",
        "dop853",
        "dop853-release",
        "bdf",
        "tr-bdf2",
        "esdirk34",
        "tsit45",
    ] {
        assert!(find(method).unwrap().info.velocity_forces, "{method}");
        let run = |rtol| {
            let s = Settings {
                dt: 1e-7,
                rtol,
                atol: None,
            };
            let (st, _) = final_state(&chain, &v0, method, s, t_end);
            assert!((st.t - t_end).abs() < 1e-15, "{method}");
            error(&st.x)
        };
        let (coarse, fine) = (run(1e-6), run(1e-9));
        assert!(
            fine < 1e-5 && fine < coarse / 10.0,
            "{method}: error {coarse:.2e} at rtol 1e-6, {fine:.2e} at 1e-9"
        );
    }
}

/// The restitution of a viscoelastic collision run by the adaptive methods (dop853, dopri5,
/// diffsol's BDF and Tsit45) against granchain's converged reference of the scaled collision,
/// soft beads at 1 m/s (beta = 0.40, beyond the series), both end rules. Tolerance as in the
/// fixed-step check: the run's own change from a 100x looser rtol (its error at the tighter
/// rtol is below that change when the error falls at least twofold), plus the reference's
/// convergence evidence.
#[test]
fn adaptive_methods_restitution_matches_reference() {
    for method in ["dop853", "dopri5", "bdf", "tsit45"] {
        for end in [ContactEnd::Force, ContactEnd::Overlap] {
            let run = |rtol| {
                collide_rtol(
                    SOFT,
                    1200.0,
                    1.0,
                    1.0,
                    1.5,
                    DampingModel::Viscoelastic,
                    3e-5,
                    end,
                    method,
                    100.0,
                    rtol,
                )
            };
            let (e_coarse, _) = run(1e-8);
            let (e, chain) = run(1e-10);
            let k = chain.stiffness[0];
            let m_eff = 0.5 * chain.mass[0];
            let beta = restitution::beta(3e-5, k, m_eff, 1.0);
            let r = reference(ScaledDamping::Viscoelastic(beta), end, 40_000);
            let tol = (e - e_coarse).abs() + r.change + 1e-12;
            assert!(
                (e - r.epsilon).abs() <= tol,
                "{method} {end:?}: granchain {e} reference {} (tol {tol:.2e}, rtol 1e-8 gave {e_coarse})",
                r.epsilon
            );
        }
    }
}

/// Methods that cannot run velocity-dependent forces refuse a damped chain, naming the
/// methods that can; exit 2 on the command line (tests/cli_dissipation checks the exit code).
#[test]
fn unsupported_methods_refuse_damped_chains() {
    let mut refused = 0;
    for m in METHODS.iter().filter(|m| !m.info.velocity_forces) {
        let c = Config::from_toml(
            "",
            &[
                format!("integrator.method=\"{}\"", m.info.name),
                "chain.dissipation=\"dashpot\"".into(),
                "chain.dashpot_coefficient=10.0".into(),
            ],
            "x",
        )
        .unwrap();
        let e = c.resolve().err().expect("refused").to_string();
        assert!(
            e.contains("integrator.method") && e.contains("rk4") && e.contains("velocity-verlet"),
            "{e}"
        );
        refused += 1;
    }
    assert!(refused >= 3, "rkn4, rkn64 and rk4-contact at least");
}

/// Bad damping input names the key, the value and what is allowed.
#[test]
fn bad_damping_input_is_refused_with_its_key() {
    for (sets, key, says) in [
        (
            vec![
                "chain.dissipation=\"viscoelastic\"",
                "chain.dissipative_constant=-1e-6",
            ],
            "chain.dissipative_constant",
            ">= 0",
        ),
        (
            vec![
                "chain.dissipation=\"dashpot\"",
                "chain.dashpot_coefficient=nan",
            ],
            "chain.dashpot_coefficient",
            "finite",
        ),
        (
            vec![
                "chain.dissipation=\"viscoelastic\"",
                "chain.dissipative_constant=1e-6",
                "chain.contact_exponent=1.0",
            ],
            "chain.dissipation",
            "Hertz",
        ),
        (
            vec!["chain.dissipation=\"sticky\""],
            "chain.dissipation",
            "viscoelastic, dashpot",
        ),
        (
            vec!["chain.dissipation=\"dashpot\""],
            "chain.dissipation",
            "chain.dashpot_coefficient",
        ),
        (
            vec!["chain.dashpot_coefficient=3.0"],
            "chain.dashpot_coefficient",
            "needs chain.dissipation",
        ),
        (
            vec![
                "chain.dissipation=\"dashpot\"",
                "chain.dashpot_coefficient=3.0",
                "chain.contact_end=\"late\"",
            ],
            "chain.contact_end",
            "force, overlap",
        ),
        (
            vec![
                "chain.dissipation=\"dashpot\"",
                "chain.damping_coefficients=[1.0]",
            ],
            "chain.damping_coefficients",
            "explicit",
        ),
    ] {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let c = Config::from_toml("", &sets, "x").unwrap();
        let e = c.resolve().err().expect("refused").to_string();
        assert!(e.contains(key) && e.contains(says), "{sets:?}: {e}");
    }
}

/// Property: random damped chains (3..8 beads, random masses and radii, either model, either
/// rule, damping from weak to strong) never gain mechanical energy beyond the method's error,
/// dissipate a non-decreasing energy, and conserve momentum to rounding, for every method
/// that runs damped chains.
///
/// The mechanical energy K + U can rise above its start only by the method's error, which the
/// balance K + U + D - E0 measures; so K + U <= E0 + |balance error| + 1e-12 E0 at every
/// sample. Momentum: the damping forces cancel pairwise like the elastic ones, so the bound
/// of tests/physics_properties.rs applies (rounding, linear in the steps).
#[test]
fn random_damped_chains_lose_energy_and_keep_momentum() {
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for case in 0..24 {
        let n = 3 + (rnd() * 6.0) as usize;
        let radii: Vec<f64> = (0..n).map(|_| 5e-3 + 20e-3 * rnd()).collect();
        let masses: Vec<f64> = radii
            .iter()
            .map(|&r| sphere(2000.0 + 6000.0 * rnd(), r))
            .collect();
        let model = if rnd() < 0.5 {
            DampingModel::Viscoelastic
        } else {
            DampingModel::Dashpot
        };
        let end = if rnd() < 0.5 {
            ContactEnd::Force
        } else {
            ContactEnd::Overlap
        };
        let coeff = match model {
            DampingModel::Viscoelastic => 1e-7 * 10f64.powf(2.0 * rnd()),
            DampingModel::Dashpot => 1.0 * 10f64.powf(2.0 * rnd()),
        };
        let chain = ChainBuilder::explicit(masses, radii, vec![STEEL; n])
            .damping(model, end, vec![coeff])
            .build()
            .unwrap();
        let mut v0 = vec![0.0; n];
        v0[0] = 0.1 + 2.0 * rnd();
        let omega = granchain::stability::omega_max(&chain, &v0);
        for m in METHODS.iter().filter(|m| m.info.velocity_forces) {
            let dt = 0.05 / omega;
            let observe = Observe {
                invariants_every: 1,
                invariants_interval: None,
                peak_threshold: 1e-3,
                limits: Default::default(),
                ..Default::default()
            };
            let mut method = (m.make)(&Settings {
                dt,
                rtol: 1e-8,
                atol: None,
            });
            let out = run::run(
                &chain,
                State::at_rest_with_velocities(&chain, v0.clone()),
                method.as_mut(),
                Stop {
                    end_time: Some(1500.0 * dt),
                    peak_passed_bead: None,
                },
                &observe,
                None,
            )
            .unwrap_or_else(|e| panic!("case {case} {}: {e}", m.info.name));
            let e0 = out.energy.initial;
            let balance = out.energy.max_relative_error * e0;
            assert!(
                out.energy.final_ <= e0 + balance + 1e-12 * e0,
                "case {case} {}: K + U = {} > E0 = {e0} (balance error {balance:e})",
                m.info.name,
                out.energy.final_
            );
            assert!(out.energy.dissipated.unwrap() >= 0.0);
            let steps = out.stats.counters.steps as f64;
            assert!(
                out.momentum.max_relative_error < 64.0 * steps * f64::EPSILON * 10.0,
                "case {case} {}: momentum {:e}",
                m.info.name,
                out.momentum.max_relative_error
            );
        }
    }
}

/// The observed order of every method that runs damped chains, on a smooth problem (the
/// precompressed damped chain, contacts never open: the right-hand side is smooth) and a
/// non-smooth one (the struck chain without precompression: contacts open and close, and the
/// viscoelastic force switches on as sqrt(d)). Error of the final displacements against a
/// reference of dop853 at rtol 1e-13 (checked against RK4 at dt/256: their difference is
/// printed). Fixed-step methods at dt, dt/2, dt/4: the order is the slope of the last
/// halving. Adaptive methods at rtol 1e-5, 1e-7, 1e-9: the order per force evaluation,
/// `log(e2/e3) / log(N3/N2)` (what the order in dt is for a method whose work is 1/dt). A study,
/// not a check: it prints the table of docs/dissipation.md §4 and writes it to
/// reports/dissipation/observed-orders.csv (read by `granchain report dissipation`):
/// `cargo test --release --test physics_dissipation -- --ignored --nocapture observed_orders`.
#[test]
#[ignore]
fn observed_orders() {
    use std::fmt::Write as _;
    let problems: [(&str, &str, f64, f64, f64); 2] = [
        (
            "smooth",
            "smooth (F0 = 1000 N, v1 = 0.01 m/s)",
            1000.0,
            0.01,
            4e-6,
        ),
        (
            "non-smooth",
            "non-smooth (F0 = 0, v1 = 1 m/s)",
            0.0,
            1.0,
            4e-6,
        ),
    ];
    let mut csv = String::from(
        "method,problem,knob,setting_1,setting_2,setting_3,error_1,error_2,error_3,evaluations_1,evaluations_2,evaluations_3,observed_order\n",
    );
    println!(
        "| method | problem | settings | error at each | force evaluations | observed order |"
    );
    println!("|---|---|---|---|---|---|");
    for (short, label, f0, v1, dt) in problems {
        let chain = ChainBuilder::alternating(16, 0.5, 0.025, 7900.0, STEEL)
            .precompression(f0)
            .damping(DampingModel::Viscoelastic, ContactEnd::Force, vec![5e-6])
            .build()
            .unwrap();
        let mut v0 = vec![0.0; 16];
        v0[0] = v1;
        let t_end = 6e-4;
        let run = |name: &str, s: Settings| final_state(&chain, &v0, name, s, t_end);
        let fixed = |h: f64| Settings {
            dt: h,
            rtol: 1e-8,
            atol: None,
        };
        let adaptive = |rtol: f64| Settings {
            dt: dt / 4.0,
            rtol,
            atol: None,
        };
        let (reference, _) = run("dop853", adaptive(1e-13));
        let scale = reference.x.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let error = |x: &[f64]| {
            x.iter()
                .zip(&reference.x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / scale
        };
        let (check, _) = run("rk4", fixed(dt / 256.0));
        println!(
            "<!-- {label}: reference dop853 rtol 1e-13 vs rk4 dt/256: {:.1e} -->",
            error(&check.x)
        );
        for m in METHODS.iter().filter(|m| m.info.velocity_forces) {
            let (knob, settings): (&str, Vec<(f64, Settings)>) = if m.info.adaptive {
                (
                    "rtol",
                    [1e-5, 1e-7, 1e-9].map(|r| (r, adaptive(r))).to_vec(),
                )
            } else {
                (
                    "dt",
                    [1.0, 2.0, 4.0].map(|f| (dt / f, fixed(dt / f))).to_vec(),
                )
            };
            let res: Vec<(f64, f64, u64)> = settings
                .iter()
                .map(|&(k, s)| {
                    let (st, evals) = run(m.info.name, s);
                    (k, error(&st.x), evals)
                })
                .collect();
            // Fixed step: the slope in dt of the last halving (a splitting's evaluations per
            // step vary on a damped chain: its trapezoidal kick iterates). Adaptive: per
            // force evaluation.
            let p = if m.info.adaptive {
                (res[1].1 / res[2].1).ln() / (res[2].2 as f64 / res[1].2 as f64).ln()
            } else {
                (res[1].1 / res[2].1).log2()
            };
            println!(
                "| {} | {label} | {knob} {:.0e}, {:.0e}, {:.0e} | {:.2e}, {:.2e}, {:.2e} | {}, {}, {} | {p:.2} |",
                m.info.name, res[0].0, res[1].0, res[2].0, res[0].1, res[1].1, res[2].1,
                res[0].2, res[1].2, res[2].2
            );
            let _ = writeln!(
                csv,
                "{},{short},{knob},{:e},{:e},{:e},{:.3e},{:.3e},{:.3e},{},{},{},{p:.3}",
                m.info.name,
                res[0].0,
                res[1].0,
                res[2].0,
                res[0].1,
                res[1].1,
                res[2].1,
                res[0].2,
                res[1].2,
                res[2].2
            );
        }
    }
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reports/dissipation/observed-orders.csv");
    std::fs::write(&out, csv).unwrap();
}

/// On the command line, a damped chain with a method that cannot run it is an input error:
/// exit 2, and the message names the key, the value and the methods that can.
#[test]
fn cli_refuses_unsupported_method_with_exit_2() {
    let dir = std::env::temp_dir().join(format!("granchain-diss-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("damped.toml");
    std::fs::write(
        &cfg,
        "[chain]\nbeads = 10\ndissipation = \"viscoelastic\"\ndissipative_constant = 1e-6\n[integrator]\nmethod = \"rkn4\"\n[stop]\nend_time = 1e-5\n",
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_granchain"))
        .arg("run")
        .arg(&cfg)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("integrator.method = \"rkn4\"")
            && err.contains("methods that can: velocity-verlet"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
