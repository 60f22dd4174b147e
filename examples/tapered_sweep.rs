//! Build a tapered chain and sweep its taper.
//!
//! A tapered chain: 20 steel beads, bead 1 of radius 25 mm, each next bead `q` times smaller
//! than the one before (same density and material, so the mass ratio at every contact is
//! `q^3`), bead 1 struck at 1 m/s, the far end free. The config's `kind = "tapered"` builds it
//! with [`granchain::chain::ChainBuilder::tapered`]. This program sweeps the taper ratio `q`,
//! runs each chain with [`granchain::run::simulate`] and prints a table: the arrival of the
//! pulse at the last bead, the velocity the last bead is sent off with (its largest peak),
//! the binary-collision approximation of that velocity ([`granchain::theory::bca`],
//! `v1 (2/(1 + q^3))^{N-1}`) and the run's largest relative energy error.
//!
//! Run with `cargo run --release --example tapered_sweep` (a few seconds). It checks its own
//! result: the uniform chain (q = 1) carries the exact solitary wave of an equal-mass striker
//! (peak 0.6816 v1, docs/model.md), every taper sends the last bead off faster than the
//! uniform chain and the pulse arrives sooner the stronger the taper, and the energy error
//! stays below 1e-6. The table also shows what the approximation misses: the transmitted
//! velocity does not grow without bound but peaks near q = 0.84 for this length.

use granchain::config::Config;
use granchain::run::simulate;
use granchain::theory::{bca, nesterenko};

/// The chain without its taper ratio, which the sweep sets. Velocity Verlet at dt = 1e-8 s
/// (the defaults); 2 ms is long enough for the pulse to leave the last bead at every q swept.
const TAPERED: &str = r#"
[chain]
kind = "tapered"
beads = 20
radius = 0.025

[initial]
striker_velocity = 1.0

[stop]
end_time = 2e-3
"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let v1 = 1.0;
    println!("taper q  arrival (us)  sent off at (m/s)  BCA (m/s)  energy error");
    let mut rows: Vec<(f64, f64, f64)> = Vec::new();
    let mut uniform_inside = f64::NAN;
    for q in [1.0, 0.96, 0.92, 0.88, 0.84, 0.8] {
        // The same override `--set chain.taper_ratio=...` applies on the command line.
        let set = [format!("chain.taper_ratio={q:?}")];
        let resolved = Config::from_toml(TAPERED, &set, "tapered chain")?.resolve()?;
        let n = resolved.chain.len();
        let out = simulate(&resolved, None)?;
        let last = &out.peaks.beads()[n - 1];
        let arrival = last.first.ok_or("the pulse did not reach the last bead")?;
        let sent = last.largest.expect("a first peak is a peak").velocity;
        let energy = out.energy.max_relative_error;
        println!(
            "{q:7.2}  {:12.1}  {sent:17.4}  {:9.2}  {energy:12.1e}",
            arrival.time * 1e6,
            bca::tapered_peak(q, v1, n),
        );
        assert!(energy < 1e-6, "q = {q}: energy error {energy:e}");
        if q == 1.0 {
            // Far from both ends the uniform chain's pulse is the exact discrete solitary wave.
            uniform_inside = out.peaks.first(14).ok_or("no pulse at bead 15")?.velocity;
        }
        rows.push((q, arrival.time, sent));
    }
    let exact = nesterenko::discrete::STRIKER_AMPLITUDE * v1;
    println!(
        "q = 1, bead 15: first peak {uniform_inside:.6} m/s; exact solitary wave {exact:.6} m/s"
    );
    assert!(
        (uniform_inside / exact - 1.0).abs() < 1e-4,
        "solitary wave amplitude"
    );
    let uniform = rows[0];
    for pair in rows.windows(2) {
        let (q, arrival, sent) = pair[1];
        assert!(
            arrival < pair[0].1,
            "q = {q}: a stronger taper must carry the pulse faster"
        );
        assert!(
            sent > uniform.2,
            "q = {q}: a taper must amplify the velocity"
        );
    }
    Ok(())
}
