//! `advise` chooses by a modelled cost, not by measured time: two runs of the same question
//! give the same JSON apart from the timing fields, and the choice is the candidate of least
//! modelled cost (equal costs: registry order), whatever the measured CPU times say.
//!
//! Problem: the paper's alternating chain at gamma = 0.1 (the question that once answered
//! forest-ruth and then pefrl-velocity), N = 40, stop when the peak passes bead 30; five methods
//! whose costs are close (splittings of equal evaluations per unit accuracy) and one pair.

use granchain::config::Config;
use granchain::integrators::{find, METHODS};
use granchain::progress::Silent;
use granchain::study::advise::{advise, cost_per_evaluation, AdviseOptions};
use granchain::study::observables::Observable;

/// The JSON of an advice with every field that holds a measured time removed (they change
/// with the machine's load; nothing else may).
fn without_timing(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.retain(|k, _| !k.contains("cpu_seconds"));
            m.values_mut().for_each(without_timing);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(without_timing),
        _ => {}
    }
}

#[test]
fn same_question_same_answer() {
    let mut c = Config::default();
    c.chain.beads = 40;
    c.set("chain.gamma", "0.1").unwrap();
    c.stop.peak_passed_bead = Some(30);
    let r = c.resolve().unwrap();
    let names = [
        "velocity-verlet",
        "forest-ruth",
        "pefrl",
        "pefrl-velocity",
        "dopri5",
    ];
    let o = AdviseOptions {
        tol: 1e-6,
        observable: Observable::Arrival,
        budget: None,
        methods: names.iter().map(|n| find(n).unwrap()).collect(),
        reference: find("rk4").unwrap(),
        pilot_max_evals: 3e5,
    };
    let a = advise(&r, &o, &Silent).unwrap();
    let b = advise(&r, &o, &Silent).unwrap();
    assert!(a.feasible, "{}", a.message);
    let mut ja = serde_json::to_value(&a).unwrap();
    let mut jb = serde_json::to_value(&b).unwrap();
    without_timing(&mut ja);
    without_timing(&mut jb);
    assert_eq!(ja, jb, "two runs of the same question differ beyond timing");
    // The choice is the least modelled cost among the recommendable candidates, and the cost
    // is the predicted evaluations times the method's fixed cost per evaluation.
    let ok: Vec<_> = a
        .candidates
        .iter()
        .filter(|p| p.problem.is_empty())
        .collect();
    let least = ok
        .iter()
        .map(|p| p.predicted_cost)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(a.predicted_cost, least);
    for p in &ok {
        let m = METHODS.iter().find(|m| m.info.name == p.method).unwrap();
        assert_eq!(p.cost_per_evaluation, cost_per_evaluation(&m.info));
        assert_eq!(
            p.predicted_cost,
            p.predicted_force_evaluations * p.cost_per_evaluation
        );
    }
    println!("{}", granchain::study::advise::report(&a));
}
