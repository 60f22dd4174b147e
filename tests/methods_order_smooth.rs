//! Observed convergence order of every fixed-step method on a problem with a smooth
//! right-hand side: a precompressed chain whose contacts never open.
//!
//! Problem: the paper's alternating chain (gamma = 0.5, steel, R = 2.5 cm), N = 8, static
//! force F0 = 1000 N (rest overlap d0 = 1.59e-5 m), bead 1 struck at 0.01 m/s, free ends held
//! by the two external forces. The dynamic overlap change is ~2.4e-7 m << d0, so every contact
//! stays closed (asserted below) and the force `k d^{3/2}` is analytic along the trajectory.
//! Linearised, k_lin = 1.5 k d0^{1/2} = 9.4e7 N/m and the highest frequency of the diatomic
//! chain is omega_max = sqrt(2 k_lin (1/m1 + 1/m2)) = 3.3e4 rad/s, so dt = 4e-6 s is
//! h omega_max = 0.13: well inside every method's stability interval (Yoshida 8, whose
//! substeps reach 2.45 h, needs h omega_max < 0.8).
//!
//! Error: `max|x - x_ref| / max|x_ref| + max|v - v_ref| / v1` at T = 0.4 ms (linear sound speed
//! ~780 m/s: about one crossing of the 0.4 m chain), against Yoshida 8 at dt = 2e-8 s, itself checked against RK4 at
//! dt = 5e-9 s (they differ by 9.4e-14, round-off level; asserted < 2e-13, which is 24x
//! below the smallest error entering any fit, 4.9e-12).
//!
//! Order: least-squares slope of ln(error) against ln(dt) over five dt values a factor sqrt(2)
//! apart (the actual ratios enter the fit, not an assumed halving), required within 0.25 of
//! the nominal order. The dt range is chosen per method so that the smallest error sits at
//! least 100x above the round-off floor (~5e-14, the reference's own level) and the largest in
//! the asymptotic range: 4e-6 .. 1e-6 s for all methods but Yoshida 8, which reaches round-off
//! there and uses 5.66e-6 .. 1.41e-6 s (errors 3.5e-7 .. 4.9e-12); the range is chosen by
//! order (`dts_for`), so order 8 and up take the larger one.

mod common;
use common::*;
use granchain::integrators::find;

const F0: f64 = 1000.0;
const V1: f64 = 0.01;
const T_END: f64 = 4e-4;

/// The dt range of a method, from its order (so a new method needs no edit here): 4e-6 ..
/// 1e-6 s; an order-8 method reaches the round-off floor there, so from order 8 on the range
/// is a factor sqrt(2) larger (module docs).
fn dts_for(order: u32) -> Vec<f64> {
    if order >= 8 {
        geometric(4.0 * 2f64.sqrt() * 1e-6, 2f64.sqrt() * 1e-6, 5)
    } else {
        geometric(4e-6, 1e-6, 5)
    }
}

/// Steps so that T_END is hit exactly by the step clock (dt adjusted by < 1e-3 relative).
fn run(
    chain: &granchain::chain::Chain,
    s0: &granchain::state::State,
    name: &str,
    dt: f64,
) -> granchain::state::State {
    run_to(chain, s0, name, dt, T_END)
}

#[test]
fn observed_order_on_smooth_problem() {
    let chain = paper_chain(8, 0.5).precompression(F0).build().unwrap();
    let s0 = struck(&chain, V1);
    let d0 = chain
        .rest_overlap
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);

    // Reference, and the check that no contact comes anywhere near opening.
    let steps = (T_END / 2e-8).round() as u64;
    let mut min_overlap = f64::INFINITY;
    let (reference, _) = integrate_steps(
        &chain,
        &s0,
        find("yoshida8").unwrap(),
        T_END / steps as f64,
        steps,
        |s| {
            for i in 0..chain.len() - 1 {
                min_overlap = min_overlap.min(chain.overlap(&s.x, i));
            }
        },
    );
    assert!(
        min_overlap > 0.9 * d0,
        "a contact came near opening: min overlap {min_overlap:e}, d0 {d0:e}"
    );
    let check = run(&chain, &s0, "rk4", 5e-9);
    let ref_err = state_error(&check, &reference, V1);
    assert!(
        ref_err < 2e-13,
        "reference not converged: RK4(5e-9) vs Yoshida8(2e-8) differ by {ref_err:e}"
    );

    let mut table = String::from("method            nominal  observed  pairwise orders              errors (largest, smallest dt)\n");
    let mut failures = Vec::new();
    // rk4-contact enters by its step control: no contact opens or closes here, so it takes
    // plain RK4 steps of dt and must show order 4.
    for m in dt_driven_methods() {
        let name = m.info.name;
        let dts = dts_for(m.info.order);
        let errs: Vec<f64> = dts
            .iter()
            .map(|&dt| state_error(&run(&chain, &s0, name, dt), &reference, V1))
            .collect();
        let p = lsq_slope(&dts, &errs);
        let pw: Vec<String> = pairwise_orders(&dts, &errs)
            .iter()
            .map(|o| format!("{o:.2}"))
            .collect();
        table += &format!(
            "{name:18}{:7}  {p:8.3}  {:28} {:.2e} .. {:.2e}\n",
            m.info.order,
            pw.join(" "),
            errs[0],
            errs[errs.len() - 1]
        );
        if (p - m.info.order as f64).abs() > 0.25 {
            failures.push(format!("{name}: observed {p:.3}, nominal {}", m.info.order));
        }
    }
    println!("Observed order, smooth (precompressed) chain, dt ratio sqrt(2):\n{table}");
    assert!(
        failures.is_empty(),
        "order off by more than 0.25: {failures:?}\n{table}"
    );
}
