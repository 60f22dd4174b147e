//! The linear stability interval that `granchain::stability` derives from each method's
//! coefficient table, against the method's own engine: on a harmonic oscillator made of the
//! chain itself, every fixed-step method stays bounded at 0.9 of its interval, and grows
//! without bound at the step just above the interval where the table's map is most unstable
//! (some compositions are unstable only in a narrow band and stable again beyond it). This
//! ties the table formulas of `stability::oscillator_map` (the refusal limit is made from them)
//! to the steps the engines take.

mod common;

use common::*;
use granchain::chain::ChainBuilder;
use granchain::stability::{oscillator_map, spectral_radius, stability_interval};
use granchain::state::State;

#[test]
fn each_engine_is_bounded_below_its_interval_and_grows_above_it() {
    // Two equal beads with a linear contact (exponent 1) held closed by a precompression: the
    // relative displacement oscillates harmonically at omega = sqrt(k / mu), mu = m / 2, as
    // long as the contact stays closed. Amplitudes here stay below 2e-6 of the static overlap.
    let chain = ChainBuilder::uniform(2, RADIUS, DENSITY, STEEL)
        .exponent(1.0)
        .precompression(1000.0)
        .build()
        .unwrap();
    let mu = chain.mass[0] * chain.mass[1] / (chain.mass[0] + chain.mass[1]);
    let omega = (chain.stiffness[0] / mu).sqrt();
    let d0 = chain.rest_overlap[0];
    // Opposite velocities u: relative amplitude 2u / omega = 2e-9 d0.
    let u = 1e-9 * d0 * omega;
    let amplitude = 2.0 * u / omega;
    let mut checked = 0;
    for m in fixed_step_methods() {
        let Some(z) = stability_interval(&m.scheme) else {
            continue;
        };
        // The most unstable step of the map in (z, 1.2 z]: its spectral radius per step.
        let radius = |zz: f64| spectral_radius(oscillator_map(&m.scheme, zz).unwrap());
        let (z_bad, rho) = (1..=200)
            .map(|k| z * (1.0 + 0.2 * k as f64 / 200.0))
            .map(|zz| (zz, radius(zz)))
            .fold((z, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        assert!(
            rho > 1.01,
            "{}: the map is barely unstable above its interval ({rho})",
            m.info.name
        );
        for (zz, stable) in [(0.9 * z, true), (z_bad, false)] {
            let dt = zz / omega;
            let s0 = State::at_rest_with_velocities(&chain, vec![u, -u]);
            let mut largest = 0.0f64;
            let mut steps = 0u64;
            let mut m_run = (m.make)(&settings(dt));
            m_run.start(&chain, &s0).unwrap();
            let (mut cur, mut next) = (s0.clone(), State::zeros(2));
            let mut c = granchain::integrators::Counters::default();
            while steps < 2000 && largest < 1e3 * amplitude {
                m_run
                    .step(&chain, &cur, &mut next, f64::INFINITY, &mut c)
                    .unwrap();
                std::mem::swap(&mut cur, &mut next);
                largest = largest.max((cur.x[0] - cur.x[1]).abs());
                steps += 1;
            }
            let name = m.info.name;
            if stable {
                // A symplectic map near the edge of its interval stretches the oscillation
                // (velocity Verlet's x amplitude by 1 / sqrt(1 - (h omega / 2)^2), 2.3 at 0.9);
                // bounded means within a fixed factor over 2000 steps, not growing.
                assert!(
                    largest < 20.0 * amplitude,
                    "{name} at 0.9 z (z = {z:.4}): amplitude grew to {:.1}x in {steps} steps",
                    largest / amplitude
                );
            } else {
                // Growth by rho per step: 1e3 within ln(1e3) / ln(rho) steps, plus the
                // transient of the stable component (at most a few tens of steps).
                let expected = (1e3f64.ln() / rho.ln()).ceil() as u64 + 50;
                assert!(
                    largest >= 1e3 * amplitude && steps <= expected,
                    "{name} at h omega = {zz:.4} (z = {z:.4}, map radius {rho:.4}): amplitude {:.1}x after {steps} steps, expected 1e3x within {expected}",
                    largest / amplitude
                );
            }
        }
        checked += 1;
    }
    assert!(
        checked >= 10,
        "every fixed-step table is checked ({checked})"
    );
}
