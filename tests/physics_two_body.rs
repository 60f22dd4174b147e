//! Exact two-body Hertz collision (docs/model.md, two-body collision) for every method: masses m and s m,
//! striker at v = 1 m/s, struck bead at rest.
//!
//! Theory: v2'/v = 2/(1+s); contact duration t_c = 2 I delta_max / v with
//! 2I = 2.9432751843 (docs/model.md, two-body collision; the often quoted 2.943275 differs by
//! 6e-8 relative, far below the 1e-4 criterion); delta_max = (5 mu v^2 / (4 k))^{2/5}, mu = s m / (1 + s).
//! Criteria: v2'/v to 1e-6, t_c to 1e-4, delta_max to 1e-6, all relative.
//! Release time and max overlap come from `observe.contacts` (Hermite interpolation of the
//! overlap inside the step), so they are not quantised to the step grid.
//!
//! The step per method (`dt_for`), derived from the registry so that a new method needs no
//! edit here: order 1 or 2, 5e-8 s; order 3 and up, 2e-7 s. A scan over dt in {1e-6, 5e-7,
//! 2e-7, 1e-7, 5e-8} s gave these as the largest steps at which every method of the class
//! passes all three criteria for all five s with a margin of >= 1.5x:
//! - velocity-verlet, leapfrog, symplectic-euler: 5e-8 s. Their d_max error is O(h^2) and
//!   binds: at 1e-7 VV passes with 1.3x margin (7.5e-7 at s = 0.1) and leapfrog fails
//!   (1.5e-6); at 5e-8 the worst is 3.7e-7 (leapfrog, s = 0.1).
//! - forest-ruth, yoshida8: 2e-7 s (at 5e-7 v2 misses: 1.1e-6 and 8e-6 at s = 0.1); worst at
//!   2e-7: Yoshida 8 d_max 6.6e-7, s = 0.1.
//! - pefrl, pefrl-velocity, yoshida6, rk4, rkn4 pass at 5e-7 s (and at 1e-6 too; worst 2.2e-7,
//!   PEFRL v2): the rule's 2e-7 would test them more leniently than before, so they keep the
//!   measured 5e-7 ([`MEASURED`]; a larger step is the stronger test).
//!
//! The contact duration is never binding: its worst error is 2e-7 against the 1e-4 asked.
//! The light striker partner (s = 0.1, shortest contact, 79 us) is always the hardest case.

mod common;
use common::*;
use granchain::chain::ChainBuilder;
use granchain::integrators::MethodInfo;
use granchain::run::{run, Observe, Stop};

const V: f64 = 1.0;
const TWO_I: f64 = 2.943_275_184_324_704_7;

/// Methods measured to pass at a larger step than the rule gives (module docs).
const MEASURED: &[(&str, f64)] = &[
    ("pefrl", 5e-7),
    ("pefrl-velocity", 5e-7),
    ("yoshida6", 5e-7),
    ("rk4", 5e-7),
    ("rkn4", 5e-7),
];

/// Time step used for a method, s: the measured one, else the rule by order (module docs).
fn dt_for(info: &MethodInfo) -> f64 {
    match MEASURED.iter().find(|(name, _)| *name == info.name) {
        Some(&(_, dt)) => dt,
        None if info.order <= 2 => 5e-8,
        None => 2e-7,
    }
}

#[test]
fn two_body_collision_every_method() {
    let m = granchain::validation::independent::sphere_mass(DENSITY, RADIUS);
    let mut table =
        String::from("method             dt       s     err v2/v    err t_c     err d_max\n");
    let mut failures = Vec::new();
    for meth in fixed_step_methods() {
        let dt = dt_for(&meth.info);
        for s in [0.1, 0.5, 1.0, 2.0, 10.0] {
            let chain = ChainBuilder::explicit(vec![m, s * m], vec![RADIUS; 2], vec![STEEL; 2])
                .build()
                .unwrap();
            // k from the inputs (E, nu, R), not from the chain: a wrong factor in the
            // model's stiffness fails here.
            let bead = |mass: f64| granchain::validation::independent::Bead {
                mass,
                radius: RADIUS,
                youngs_modulus: STEEL.youngs_modulus,
                poisson_ratio: STEEL.poisson_ratio,
            };
            let k = granchain::validation::independent::hertz_stiffness(&bead(m), &bead(s * m));
            let mu = s * m / (1.0 + s);
            let d_max = (5.0 * mu * V * V / (4.0 * k)).powf(0.4);
            let t_c = TWO_I * d_max / V;
            let observe = Observe {
                contacts: vec![0],
                invariants_every: 16,
                invariants_interval: None,
                ..Default::default()
            };
            let stop = Stop {
                end_time: Some(1.2 * t_c),
                peak_passed_bead: None,
            };
            let mut method = (meth.make)(&settings(dt));
            let out = run(
                &chain,
                struck(&chain, V),
                method.as_mut(),
                stop,
                &observe,
                None,
            )
            .unwrap();
            let h = &out.contacts.histories[0];
            assert_eq!(
                h.closings,
                vec![0.0],
                "{}: contact must close at t = 0 only",
                meth.info.name
            );
            assert_eq!(
                h.releases.len(),
                1,
                "{}: one release expected, got {:?}",
                meth.info.name,
                h.releases
            );
            let e_v = (out.final_state.v[1] / V) / (2.0 / (1.0 + s)) - 1.0;
            let e_t = (h.releases[0] - h.closings[0]) / t_c - 1.0;
            let e_d = h.max_overlap / d_max - 1.0;
            table += &format!(
                "{:18} {dt:.0e}  {s:5.1}  {e_v:+10.2e}  {e_t:+10.2e}  {e_d:+10.2e}\n",
                meth.info.name
            );
            if e_v.abs() > 1e-6 || e_t.abs() > 1e-4 || e_d.abs() > 1e-6 {
                failures.push(format!(
                    "{} s = {s}: v {e_v:e}, t_c {e_t:e}, d_max {e_d:e}",
                    meth.info.name
                ));
            }
        }
    }
    println!("{table}");
    assert!(failures.is_empty(), "{failures:#?}\n{table}");
}

/// The two-body maximum overlap is a lower bound of what the first contact of a struck chain
/// reaches: bead 2 backed by the chain gives way more slowly than a free bead, and a
/// precompression adds (the config refuses a striker whose two-body overlap is beyond
/// `observe.overlap_limit` on this bound, src/config/resolve.rs). Measured with velocity
/// Verlet at 5e-8 s, whose `d_max` error is below 4e-7 here (above), on alternating chains
/// from gamma 0.05 (a light bead 2 squeezed by its heavy neighbours: 2.1x the two-body
/// value) to 10 (a heavy bead 2: equal to 5e-5), on a tapered and on a precompressed chain
/// (1.005x and 1.03x).
#[test]
fn two_body_overlap_bounds_the_first_contact_of_a_chain() {
    let cases: Vec<(String, ChainBuilder)> = [0.05, 0.5, 1.0, 10.0]
        .iter()
        .map(|&g| (format!("alternating gamma {g}"), paper_chain(30, g)))
        .chain([
            (
                "tapered 0.9".to_string(),
                ChainBuilder::tapered(30, 0.9, RADIUS, DENSITY, STEEL),
            ),
            (
                "precompressed 100 N".to_string(),
                paper_chain(30, 0.5).precompression(100.0),
            ),
        ])
        .collect();
    let vv = granchain::integrators::find("velocity-verlet").unwrap();
    for (name, builder) in cases {
        let chain = builder.build().unwrap();
        let s0 = struck(&chain, V);
        let bound = granchain::integrators::scales::CollisionScales::of(&chain, &s0).delta_max;
        // Two two-body contact durations (a later maximum would only raise what is measured).
        let observe = Observe {
            contacts: vec![0],
            ..Default::default()
        };
        let stop = Stop {
            end_time: Some(4.0 * TWO_I * bound / V),
            peak_passed_bead: None,
        };
        let mut method = (vv.make)(&settings(5e-8));
        let out = run(&chain, s0, method.as_mut(), stop, &observe, None).unwrap();
        let reached = out.contacts.histories[0].max_overlap;
        assert!(
            reached >= bound * (1.0 - 1e-6),
            "{name}: contact 1-2 reached {reached:e} m, below the two-body {bound:e} m"
        );
    }
}
