//! Compare two methods on a two-bead collision against the exact two-body theory.
//!
//! The first collision of the paper chain: a heavy steel bead at 1 m/s strikes a light one
//! (mass ratio gamma = 0.5) at rest, Hertz contact F = k delta^{3/2}. The exact collision
//! ([`granchain::theory::two_body`], docs/model.md) gives the velocities after it,
//! `v1' = (m1 - m2)/(m1 + m2) v` and `v2' = 2 m1/(m1 + m2) v`, and the contact time
//! `t_c = 2 I delta_max / v`. This program runs velocity Verlet (order 2) and PEFRL (order 4)
//! at four step sizes through [`granchain::run::simulate`] and prints the relative errors of
//! the rebound velocities and of the contact time (release time from the contact observer,
//! interpolated inside the step).
//!
//! Run with `cargo run --release --example two_methods_vs_theory` (well under a second).
//! It checks its own result: every error falls with the step at least as fast as the
//! method's order allows on a Hertz contact (docs/order-on-hertz-contacts.md), and PEFRL is
//! the more accurate of the two at every step size.

use granchain::config::Config;
use granchain::run::simulate;
use granchain::theory::two_body;

/// Two beads of the paper chain, the contact between them followed by the contact observer.
/// `stop.end_time` is set per run, once the theory has given the contact time.
const TWO_BEADS: &str = r#"
[chain]
kind = "alternating"
beads = 2
gamma = 0.5

[initial]
striker_velocity = 1.0

[observe]
contacts = [1]
"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The theory, from the chain the config builds (masses and contact stiffness).
    let base = Config::from_toml(TWO_BEADS, &["stop.end_time=1.0".into()], "two beads")?;
    let chain = base.resolve()?.chain;
    let (m1, m2, k, v) = (chain.mass[0], chain.mass[1], chain.stiffness[0], 1.0);
    let (v1, v2) = two_body::final_velocities(m1, m2, v);
    let t_c = two_body::contact_duration(two_body::reduced_mass(m1, m2), k, v);
    println!(
        "theory: m2/m1 = {:.2}, v1' = {v1:+.6} m/s, v2' = {v2:+.6} m/s, t_c = {:.3} us",
        m2 / m1,
        t_c * 1e6
    );

    // One run: the relative errors of v1', v2' and t_c, and the force evaluations it took.
    type Run = Result<([f64; 3], u64), Box<dyn std::error::Error>>;
    let run = |method: &str, dt: f64| -> Run {
        let set = [
            format!("integrator.method={method}"),
            format!("integrator.dt={dt:e}"),
            format!("stop.end_time={:e}", 1.2 * t_c),
        ];
        let out = simulate(
            &Config::from_toml(TWO_BEADS, &set, "two beads")?.resolve()?,
            None,
        )?;
        let contact = &out.contacts.histories[0];
        let released = contact
            .releases
            .first()
            .ok_or("the beads did not separate")?;
        let errors = [
            out.final_state.v[0] / v1 - 1.0,
            out.final_state.v[1] / v2 - 1.0,
            (released - contact.closings[0]) / t_c - 1.0,
        ];
        Ok((errors, out.stats.counters.force_evaluations))
    };
    let mut all = Vec::new();

    // Step sizes as fractions of the contact time; each row halves the step.
    let steps = [50.0, 100.0, 200.0, 400.0];
    println!("method            dt        evals      err v1'      err v2'      err t_c");
    for method in ["velocity-verlet", "pefrl"] {
        let mut rows = Vec::new();
        for n in steps {
            let (e, evals) = run(method, t_c / n)?;
            println!(
                "{method:16}  t_c/{n:<3}  {evals:6}  {:+11.3e}  {:+11.3e}  {:+11.3e}",
                e[0], e[1], e[2]
            );
            rows.push(e);
        }
        // Observed order of each error between successive step sizes: log2 of the ratio.
        let order = |q: usize, i: usize| (rows[i][q] / rows[i + 1][q]).abs().log2();
        let last = rows.len() - 2;
        println!(
            "{method:16}  observed order  {:11.2}  {:11.2}  {:11.2}",
            order(0, last),
            order(1, last),
            order(2, last)
        );
        // The check: every error falls at least like dt^p with p the method's classical
        // order, capped at 2 because the Hertz force (a 3/2 power of the overlap) limits the
        // contact time of every method to order about 2.5 (docs/order-on-hertz-contacts.md);
        // 0.2 of slack for the pre-asymptotic range.
        let p = granchain::integrators::find(method)?.info.order.min(2) as f64;
        for (q, name) in ["v1'", "v2'", "t_c"].iter().enumerate() {
            for (i, n) in steps.iter().enumerate().take(rows.len() - 1) {
                assert!(
                    order(q, i) > p - 0.2,
                    "{method}: error of {name} falls like dt^{:.2} from t_c/{n}, slower than dt^{p}",
                    order(q, i)
                );
            }
        }
        all.push(rows);
    }
    // At the same step the 4th-order method is more accurate on every quantity.
    for (vv, pefrl) in all[0].iter().zip(&all[1]) {
        for q in 0..3 {
            assert!(
                pefrl[q].abs() < vv[q].abs(),
                "pefrl not more accurate than velocity-verlet"
            );
        }
    }
    Ok(())
}
