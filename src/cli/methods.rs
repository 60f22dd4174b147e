//! `granchain methods`: the registry as a table.

use crate::integrators::METHODS;

/// The table printed by `granchain methods`.
pub fn methods_table() -> String {
    let yes = |b: bool| if b { "yes" } else { "-" };
    let mut s = format!(
        "{:<22} {:>5} {:>10} {:>10} {:>8} {:>8} {:>11}  {}\n",
        "method",
        "order",
        "symplectic",
        "reversible",
        "adaptive",
        "implicit",
        "evals/step",
        "summary"
    );
    for m in METHODS {
        let i = &m.info;
        let evals = if i.evals_per_step == 0 {
            "varies".to_string()
        } else {
            i.evals_per_step.to_string()
        };
        s += &format!(
            "{:<22} {:>5} {:>10} {:>10} {:>8} {:>8} {:>11}  {}\n",
            i.name,
            i.order,
            yes(i.symplectic),
            yes(i.time_reversible),
            yes(i.adaptive),
            yes(i.implicit),
            evals,
            i.summary
        );
    }
    s
}
