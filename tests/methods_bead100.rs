//! The bead-100 time-to-solution task (gamma 1, N 256, arrival at bead 100 to relative 1e-6):
//! every setting the benchmarks time really reaches 1e-6, and the reference is what it says.

use granchain::state::State;
use granchain::tasks::{bead100_config, BEAD100_BEAD, BEAD100_REFERENCE, BEAD100_SETTINGS};

fn arrival(method: &str, dt: f64, rtol: f64) -> f64 {
    let r = bead100_config(method, dt, rtol).resolve().unwrap();
    let mut m = (r.method.make)(&r.settings);
    let s0 = State::at_rest_with_velocities(&r.chain, r.velocities.clone());
    let out = granchain::run::run(&r.chain, s0, m.as_mut(), r.stop, &r.observe, None).unwrap();
    out.peaks.first(BEAD100_BEAD - 1).unwrap().time
}

/// The reference, re-derived: PEFRL at dt = 5e-7 (12x finer than the benchmarked 6e-6, whose
/// error is 4.4e-7; with the observed order ~2.5 on Hertz contacts that leaves ~1e-9) must
/// agree to 1e-8, two decades inside the task's 1e-6, so the checks below are not decided by
/// the reference's own error.
#[test]
fn reference_arrival_time() {
    let t = arrival("pefrl", 5e-7, 0.0);
    let rel = (t / BEAD100_REFERENCE - 1.0).abs();
    assert!(rel < 1e-8, "pefrl dt 5e-7: t_100 = {t:e}, rel {rel:e}");
}

/// Each benchmarked setting solves the task: relative error below 1e-6.
#[test]
fn benchmarked_settings_reach_1e_6() {
    for (method, dt, rtol) in BEAD100_SETTINGS {
        let t = arrival(method, dt, rtol);
        let rel = (t / BEAD100_REFERENCE - 1.0).abs();
        assert!(
            rel < 1e-6,
            "{method} dt {dt:e} rtol {rtol:e}: rel error {rel:e}"
        );
    }
}
