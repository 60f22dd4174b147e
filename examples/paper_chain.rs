//! Run the paper chain and read its peaks.
//!
//! The default [`Config`] is the chain of Huang et al. (Acta Phys. Sin. 63, 154502, 2014):
//! 400 alternating heavy and light steel beads (mass ratio gamma = 0.5), bead 1 struck at
//! 1 m/s, velocity Verlet at dt = 1e-8 s, stopped once the leading pulse has passed bead 200.
//! This program runs it with [`granchain::run::simulate`] and prints, for a few beads, the
//! arrival of the leading pulse (time and velocity of its first peak) beside the
//! binary-collision approximation of that peak (docs/model.md, docs/definitions.md).
//!
//! Run with `cargo run --release --example paper_chain` (about a second). It checks its own
//! result: arrivals come in bead order, the relative energy error stays below 1e-6 and the
//! largest peak of bead 1 is the striker's 1 m/s.

use granchain::config::Config;
use granchain::run::simulate;
use granchain::theory::bca;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let config = Config::default();
    let resolved = config.resolve()?;
    let out = simulate(&resolved, None)?;

    let gamma = config.chain.gamma().expect("the paper chain alternates");
    let v1 = resolved.velocities[0];
    println!(
        "paper chain: {} beads, gamma = {gamma}, striker {v1} m/s, {} steps of {:.0e} s, {:.2} s wall",
        resolved.chain.len(),
        out.stats.counters.steps,
        resolved.settings.dt,
        out.stats.wall_seconds
    );
    println!("bead  arrival (us)  first peak (m/s)  largest (m/s)  BCA peak (m/s)");
    let mut last_arrival = f64::NEG_INFINITY;
    for bead in [1, 2, 3, 11, 31, 51, 101, 151, 200] {
        // Peaks are indexed from 0; beads are numbered from 1 as in the paper.
        let first = out
            .peaks
            .first(bead - 1)
            .ok_or("the pulse did not reach a bead")?;
        let largest = out.peaks.beads()[bead - 1]
            .largest
            .expect("a first peak is a peak");
        println!(
            "{bead:4}  {:12.3}  {:16.6}  {:13.6}  {:14.3e}",
            first.time * 1e6,
            first.velocity,
            largest.velocity,
            bca::alternating_peak(gamma, v1, bead)
        );
        assert!(
            first.time > last_arrival,
            "arrivals must come in bead order"
        );
        last_arrival = first.time;
    }
    let energy = out.energy.max_relative_error;
    println!("largest relative energy error: {energy:.2e}");
    assert!(energy < 1e-6, "energy error {energy:e}");
    let striker = out.peaks.beads()[0].largest.expect("the striker moves");
    assert_eq!(
        striker.velocity, v1,
        "bead 1's largest velocity is the strike"
    );
    Ok(())
}
