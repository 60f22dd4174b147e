//! Physics checks of the core (chain model, velocity Verlet, observers) against theory.
//! References: docs/model.md (energy and momentum, the exact two-body collision, the solitary
//! wave of the monodisperse chain, scale invariance).

mod common;
use common::*;
use granchain::config::Config;
use granchain::run::RunOutput;
use granchain::validation::independent::{self, Bead};
use std::sync::OnceLock;

/// `2I = 2 * integral_0^1 dx / sqrt(1 - x^{5/2})` (docs/model.md, two-body collision).
const TWO_I: f64 = 2.943_275_184_324_705;

/// The paper's steel bead as the inputs give it (E, nu, R, density), for the independent
/// references: nothing here comes from the chain the model builds.
fn steel_bead(density: f64) -> Bead {
    Bead {
        mass: independent::sphere_mass(density, R),
        radius: R,
        youngs_modulus: STEEL.youngs_modulus,
        poisson_ratio: STEEL.poisson_ratio,
    }
}

/// Exact two-body Hertz collision: final velocities, max overlap, contact duration, checked for
/// mass ratios s in {0.1, 0.5, 1, 2, 10}, striker 1 m/s, with velocity Verlet at dt = t_c/20000.
/// VV's error is O((dt/t_c)^2) ~ 2.5e-9 relative, well inside the tolerances asked
/// (1e-6 velocities and max overlap, 1e-4 duration); the Hermite location of the release and of
/// the maximum is O(dt^4).
#[test]
fn two_body_collision_matches_exact_solution() {
    for s in [0.1, 0.5, 1.0, 2.0, 10.0] {
        let chain = two_body(s);
        // Masses and stiffness from the inputs (bead 2 is s times bead 1: density s RHO), not
        // from the chain: a wrong factor in the model's k or m fails here.
        let (b1, b2) = (steel_bead(RHO), steel_bead(s * RHO));
        let (m1, m2, k) = (b1.mass, b2.mass, independent::hertz_stiffness(&b1, &b2));
        let v = 1.0;
        let mu = m1 * m2 / (m1 + m2);
        let dmax = (5.0 * mu * v * v / (4.0 * k)).powf(0.4);
        let tc = TWO_I * dmax / v;
        let mut ob = observe();
        ob.contacts = vec![0];
        let out = run_chain(
            &chain,
            vec![v, 0.0],
            "velocity-verlet",
            tc / 20000.0,
            1.5 * tc,
            ob,
        );
        let (v1, v2) = (out.final_state.v[0], out.final_state.v[1]);
        let ratio = 2.0 / (1.0 + s);
        assert!(
            rel(v2 / v, ratio) < 1e-6,
            "s={s}: v2/v = {} vs {ratio}",
            v2 / v
        );
        let v1_exact = (1.0 - s) / (1.0 + s) * v;
        assert!(
            (v1 - v1_exact).abs() < 1e-6 * v,
            "s={s}: v1 = {v1} vs {v1_exact}"
        );
        let h = &out.contacts.histories[0];
        assert_eq!(h.releases.len(), 1, "s={s}: exactly one release");
        assert!(
            rel(h.releases[0], tc) < 1e-4,
            "s={s}: t_c = {} vs {tc}",
            h.releases[0]
        );
        assert!(
            rel(h.max_overlap, dmax) < 1e-6,
            "s={s}: dmax = {} vs {dmax}",
            h.max_overlap
        );
        // Maximum compression is at t_c/2 by symmetry of the restitution.
        assert!(rel(h.max_overlap_time, tc / 2.0) < 1e-4);
    }
}

fn paper(gamma: f64, dt: f64, striker: f64) -> Config {
    let mut c = Config::default();
    c.chain.kind = granchain::config::ChainKind::Alternating { gamma };
    c.integrator.dt = dt;
    c.initial.striker_velocity = striker;
    c
}

fn gamma1() -> &'static RunOutput {
    static RUN: OnceLock<RunOutput> = OnceLock::new();
    RUN.get_or_init(|| run_config(&paper(1.0, 1e-8, 1.0)))
}

/// The relative energy error of velocity Verlet is bounded by its modified Hamiltonian
/// (Hairer, Lubich & Wanner, GNI IX.8): |H - H0| <= (h^2/12)|v.Kv| + (h^2/24)|F.M^-1 F| at both
/// ends, and with omega^2 the largest eigenvalue of M^-1 K both terms are below omega^2 E, so
/// |dE/E| <= h^2 omega^2 / 2. By Gershgorin omega^2 <= 4 K_max / m_min, K_max the tangent
/// stiffness 1.5 k delta_max^{1/2} at the largest overlap (the striker's two-body collision).
/// For the paper chain at dt = 1e-8 s this is 6.7e-8; a first-order or broken method would give
/// ~1e-4. Halving dt must divide the error by 4 (second order): allowed 3.6 to 4.4.
#[test]
fn velocity_verlet_energy_error_bounded_and_second_order() {
    let out = gamma1();
    let chain = Config::default().resolve().unwrap().chain;
    let (m, k) = (chain.mass[0], chain.stiffness[0]);
    let dmax = (5.0 * (m / 2.0) / (4.0 * k)).powf(0.4);
    let omega2 = 4.0 * 1.5 * k * dmax.sqrt() / m;
    let bound = 1e-16 * omega2 / 2.0;
    let e1 = out.energy.max_relative_error;
    assert!(
        e1 < bound,
        "energy error {e1:e} above the derived bound {bound:e}"
    );
    let half = run_config(&paper(1.0, 5e-9, 1.0));
    let e2 = half.energy.max_relative_error;
    let ratio = e1 / e2;
    assert!(
        (3.6..4.4).contains(&ratio),
        "halving dt divided the energy error by {ratio} ({e1:e} -> {e2:e})"
    );
}

/// Momentum is conserved to round-off: the force kernel adds +f and -f of each contact in the
/// same expression order, so the sum changes only by rounding of m*v (~1e-16 per bead-step,
/// growing like sqrt(steps)).
#[test]
fn momentum_conserved_on_paper_chain() {
    let out = gamma1();
    assert!(
        out.momentum.max_relative_error < 1e-12,
        "{:e}",
        out.momentum.max_relative_error
    );
    let out05 = run_config(&paper(0.5, 1e-8, 1.0));
    assert!(
        out05.momentum.max_relative_error < 1e-12,
        "{:e}",
        out05.momentum.max_relative_error
    );
}

/// A monodisperse chain carries a solitary wave of constant amplitude: peak velocity of beads
/// 40..200 constant to 1e-4 relative (docs/model.md, solitary wave: within 1e-8 v1 of
/// 0.6816315 v1 from bead 30 on), and equal to that value; constant pulse speed 2R/dt_peak
/// along the chain, equal to the exact discrete value 657.13 m/s (docs/model.md) to its quoted
/// 5 digits.
#[test]
fn monodisperse_solitary_wave_is_steady() {
    let out = gamma1();
    let p = |b: usize| out.peaks.first(b - 1).unwrap();
    let v40 = p(40).velocity;
    for b in 40..=200 {
        let vb = p(b).velocity;
        assert!(rel(vb, v40) < 1e-4, "bead {b}: peak {vb} vs bead 40 {v40}");
    }
    assert!(rel(v40, 0.6816315) < 1e-5, "peak velocity {v40}");
    let speeds: Vec<f64> = (40..200)
        .map(|b| 2.0 * R / (p(b + 1).time - p(b).time))
        .collect();
    let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
    for (i, s) in speeds.iter().enumerate() {
        // Peak times carry the Hermite location error O(h^4) and VV's phase error (h omega)^2
        // ~ 1e-7 of a hop: 1e-5 is a wide margin that still catches any drift of the speed.
        assert!(
            rel(*s, mean) < 1e-5,
            "pair {}-{}: speed {s} vs mean {mean}",
            i + 40,
            i + 41
        );
    }
    assert!(rel(mean, 657.13) < 2e-5, "speed {mean} m/s vs 657.13");
}

/// Scale invariance (docs/model.md): times scale as v^{-1/5}, so doubling the striker speed
/// multiplies every arrival time by 2^{-1/5}. The integration error of VV at dt = 1e-8 s is
/// ~(h omega)^2 ~ 1e-7 relative, below the 1e-6 asked.
#[test]
fn doubling_striker_speed_scales_arrival_times() {
    let slow = gamma1();
    let fast = run_config(&paper(1.0, 1e-8, 2.0));
    let f = 2f64.powf(-0.2);
    for b in [10, 50, 100, 150, 200] {
        let (t1, t2) = (
            slow.peaks.first(b - 1).unwrap().time,
            fast.peaks.first(b - 1).unwrap().time,
        );
        assert!(rel(t2 / t1, f) < 1e-6, "bead {b}: ratio {} vs {f}", t2 / t1);
        let (v1, v2) = (
            slow.peaks.first(b - 1).unwrap().velocity,
            fast.peaks.first(b - 1).unwrap().velocity,
        );
        assert!(
            rel(v2 / v1, 2.0) < 1e-6,
            "bead {b}: velocities scale with v"
        );
    }
}

/// Bit-exact scaling (docs/model.md, scale invariance): v1 = 32 m/s with dt halved is exactly
/// the v1 = 1 m/s trajectory scaled by powers of two (displacements x16, velocities x32) when
/// delta^{3/2} is computed as delta * sqrt(delta): a check that the Hertz path never goes
/// through powf.
#[test]
fn power_of_two_scaling_is_bit_exact() {
    let chain = granchain::chain::ChainBuilder::alternating(30, 0.5, R, RHO, STEEL)
        .build()
        .unwrap();
    let mut v1 = vec![0.0; 30];
    v1[0] = 1.0;
    let mut v32 = vec![0.0; 30];
    v32[0] = 32.0;
    let a = run_chain(
        &chain,
        v1,
        "velocity-verlet",
        1e-7,
        2e-7 * 20000.0,
        observe(),
    );
    let b = run_chain(
        &chain,
        v32,
        "velocity-verlet",
        0.5e-7,
        1e-7 * 20000.0,
        observe(),
    );
    assert_eq!(a.stats.counters.steps, b.stats.counters.steps);
    for i in 0..30 {
        assert_eq!(
            a.final_state.x[i] * 16.0,
            b.final_state.x[i],
            "bead {i} displacement"
        );
        assert_eq!(
            a.final_state.v[i] * 32.0,
            b.final_state.v[i],
            "bead {i} velocity"
        );
    }
}

/// Energy of a precompressed chain at rest is zero (measured from static equilibrium) and the
/// static state does not move: accelerations vanish to rounding at u = 0 for walls and for
/// end forces alike.
#[test]
fn precompressed_chain_is_in_equilibrium() {
    for walls in [(false, false), (true, true), (true, false)] {
        let chain = granchain::chain::ChainBuilder::alternating(10, 0.5, R, RHO, STEEL)
            .precompression(500.0)
            .walls(walls.0, walls.1)
            .build()
            .unwrap();
        let x = vec![0.0; 10];
        let mut a = vec![0.0; 10];
        chain.accelerations(&x, &mut a);
        // The static force 500 N over a 0.26 kg bead is ~2e3 m/s^2; rounding leaves ~1e-12 of it.
        for (i, ai) in a.iter().enumerate() {
            assert!(ai.abs() < 1e-9, "walls {walls:?}: bead {i} a = {ai}");
        }
        assert_eq!(chain.energy(&x, &[0.0; 10]), 0.0);
    }
}

/// The chain's energy at a compressed, moving state against the energy computed from the
/// inputs: `sum m v^2 / 2 + sum (2/5) k d^{5/2}` with m and k from E, nu, R and the density
/// ([`independent`]). `energy(x = 0) = 0` holds for any law by the form of the energy; this
/// value does not (a wrong exponent or factor in the potential, a wrong mass, a wrong k each
/// change it by far more than the 1e-13 rounding of a ten-term sum).
#[test]
fn energy_matches_the_inputs() {
    let gamma = 0.5;
    let chain = paper_chain(10, gamma).build().unwrap();
    let (x, v) = compressed_state();
    let e = chain.energy(&x, &v);
    let want = energy_from_inputs(gamma, &x, &v);
    assert!(
        rel(e, want) < 1e-13,
        "energy {e:e} vs {want:e} from the inputs"
    );
}

/// A state with every contact of a 10-bead chain closed by 1e-6 to 1e-5 m and every bead
/// moving.
fn compressed_state() -> (Vec<f64>, Vec<f64>) {
    let x: Vec<f64> = (0..10).map(|i| -1e-6 * (i * i) as f64).collect();
    let v: Vec<f64> = (0..10).map(|i| 0.1 * (i as f64 - 4.5)).collect();
    (x, v)
}

/// The alternating chain's energy at `(x, v)` from the inputs (bead 1 heavy).
fn energy_from_inputs(gamma: f64, x: &[f64], v: &[f64]) -> f64 {
    let bead = |i: usize| {
        steel_bead(if i.is_multiple_of(2) {
            RHO
        } else {
            gamma * RHO
        })
    };
    let kinetic: f64 = (0..10).map(|i| 0.5 * bead(i).mass * v[i] * v[i]).sum();
    let potential: f64 = (0..9)
        .map(|i| independent::contact_energy(&bead(i), &bead(i + 1), x[i] - x[i + 1]))
        .sum();
    kinetic + potential
}

/// Planted defects: the same comparison catches an energy whose potential has the wrong
/// exponent (`k d^{5/2} / 2.5` written as `k d^{2.4} / 2.4`), a stiffness without its 4/3 and
/// a mass from the wrong density, each built from the chain's public fields as a defective
/// model would compute them.
#[test]
fn energy_check_catches_planted_defects() {
    let gamma = 0.5;
    let chain = paper_chain(10, gamma).build().unwrap();
    let (x, v) = compressed_state();
    let want = energy_from_inputs(gamma, &x, &v);
    let model = |exponent: f64, k_factor: f64, m_factor: f64| {
        let kinetic: f64 = (0..10)
            .map(|i| 0.5 * m_factor * chain.mass[i] * v[i] * v[i])
            .sum();
        let potential: f64 = (0..9)
            .map(|i| {
                let d = (x[i] - x[i + 1]).max(0.0);
                k_factor * chain.stiffness[i] * d.powf(exponent) / exponent
            })
            .sum();
        kinetic + potential
    };
    // The defect-free model built the same way agrees (so the planted rows fail by their
    // defect alone).
    assert!(rel(model(2.5, 1.0, 1.0), want) < 1e-13);
    for (what, e) in [
        ("potential exponent 2.4", model(2.4, 1.0, 1.0)),
        ("k without its 4/3", model(2.5, 0.75, 1.0)),
        ("density 7800 for 7900", model(2.5, 1.0, 7800.0 / 7900.0)),
    ] {
        assert!(
            rel(e, want) > 1e-3,
            "{what}: energy {e:e} not told from {want:e}"
        );
    }
}

/// The analytic Jacobian agrees with central differences of the force kernel, and the
/// matrix-free product agrees with the assembled matrix.
#[test]
fn jacobian_matches_finite_differences() {
    let chain = granchain::chain::ChainBuilder::tapered(6, 0.9, R, RHO, STEEL)
        .precompression(100.0)
        .walls(true, true)
        .build()
        .unwrap();
    let x: Vec<f64> = (0..6).map(|i| 1e-6 * ((i * 7 % 5) as f64 - 2.0)).collect();
    let j = chain.jacobian(&x);
    let n = 6;
    let eps = 1e-10;
    for col in 0..n {
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[col] += eps;
        xm[col] -= eps;
        let (mut ap, mut am) = (vec![0.0; n], vec![0.0; n]);
        chain.accelerations(&xp, &mut ap);
        chain.accelerations(&xm, &mut am);
        let mut e = vec![0.0; n];
        e[col] = 1.0;
        let (mut jc, mut jm) = (vec![0.0; n], vec![0.0; n]);
        j.mul(&e, &mut jc);
        chain.jacobian_mul(&x, &e, &mut jm);
        for row in 0..n {
            let fd = (ap[row] - am[row]) / (2.0 * eps);
            let scale = jc.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(
                (fd - jc[row]).abs() < 1e-5 * scale,
                "J[{row}][{col}] = {} vs fd {fd}",
                jc[row]
            );
            assert!((jm[row] - jc[row]).abs() <= 1e-12 * scale);
        }
    }
}
