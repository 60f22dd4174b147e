//! The chain the kernel and sizes benches time (`#[path]`-included by both).

use granchain::chain::{Chain, ChainBuilder, Material};
use granchain::state::State;

const STEEL: Material = Material {
    youngs_modulus: 193e9,
    poisson_ratio: 0.3,
};

/// A chain in which every contact is closed: precompressed by 1000 N, with a small random-like
/// velocity field so that the kernel does real work on every contact.
pub fn closed_chain(n: usize) -> (Chain, State) {
    let chain = ChainBuilder::alternating(n, 0.5, 0.025, 7900.0, STEEL)
        .precompression(1000.0)
        .build()
        .unwrap();
    let v: Vec<f64> = (0..n)
        .map(|i| 1e-3 * (((i * 7919) % 101) as f64 / 101.0 - 0.5))
        .collect();
    let s = State::at_rest_with_velocities(&chain, v);
    (chain, s)
}
