//! Order conditions of the adaptive pairs' tableaus.
//!
//! RK pairs (dopri5, dop853): every Butcher rooted-tree condition `b . Phi(t) = 1/gamma(t)`
//! (Hairer, Nørsett & Wanner I, sec. II.2) up to the claimed order, for the propagated weights
//! and for each embedded estimate at its own order (1 + 1 + 2 + 4 + 9 + 20 + 48 + 115 = 200
//! trees at order 8); and that the next order fails (the order is not higher than claimed,
//! which would mean wrong coefficients). Tolerance: the coefficients are 30-digit decimals or
//! rationals rounded to f64, summed over <= 13 stages with entries up to ~40: a few 1e-14.
//!
//! RKN pair (rkn64): the Nyström conditions for `y'' = f(y)` up to order 4 that are cheap to
//! write, and a numerical check of the local order of both solutions on a smooth nonlinear
//! oscillator (`x'' = -x - x^3`): one-step errors must fall as h^7 (order 6) and h^5
//! (order 4), and the Nyström form of dopri5 as h^6.

use granchain::integrators::embedded::NystromPair;
use granchain::integrators::{dop853, dopri5, rkn64};

/// A rooted tree as the list of its subtrees (indices into the list of all trees).
#[derive(Clone)]
struct Tree {
    order: usize,
    children: Vec<usize>,
    gamma: f64,
}

fn trees(max: usize) -> Vec<Tree> {
    let mut all = vec![Tree {
        order: 1,
        children: vec![],
        gamma: 1.0,
    }];
    for n in 2..=max {
        // Multisets of existing trees (non-decreasing indices) with orders summing to n - 1.
        let existing = all.len();
        let mut out = Vec::new();
        fn rec(
            all: &[Tree],
            existing: usize,
            left: usize,
            from: usize,
            cur: &mut Vec<usize>,
            out: &mut Vec<Vec<usize>>,
        ) {
            if left == 0 {
                out.push(cur.clone());
                return;
            }
            for i in from..existing {
                if all[i].order <= left {
                    cur.push(i);
                    rec(all, existing, left - all[i].order, i, cur, out);
                    cur.pop();
                }
            }
        }
        rec(&all, existing, n - 1, 0, &mut vec![], &mut out);
        for ch in out {
            let gamma = n as f64 * ch.iter().map(|&c| all[c].gamma).product::<f64>();
            all.push(Tree {
                order: n,
                children: ch,
                gamma,
            });
        }
    }
    all
}

/// Elementary weights Phi_t (vector over stages) for every tree.
fn weights(a: &[Vec<f64>], trees: &[Tree]) -> Vec<Vec<f64>> {
    let s = a.len();
    let at = |i: usize, j: usize| if j < a[i].len() { a[i][j] } else { 0.0 };
    let mut phi: Vec<Vec<f64>> = Vec::new();
    for t in trees {
        let v = (0..s)
            .map(|i| {
                t.children
                    .iter()
                    .map(|&c| (0..s).map(|j| at(i, j) * phi[c][j]).sum::<f64>())
                    .product::<f64>()
            })
            .collect();
        phi.push(v);
    }
    phi
}

/// Largest residual of the order conditions of order exactly `p` (trees of order p).
fn residual(b: &[f64], trees: &[Tree], phi: &[Vec<f64>], p: usize) -> f64 {
    trees
        .iter()
        .zip(phi)
        .filter(|(t, _)| t.order == p)
        .map(|(t, f)| (b.iter().zip(f).map(|(b, f)| b * f).sum::<f64>() - 1.0 / t.gamma).abs())
        .fold(0.0, f64::max)
}

fn check_rk(name: &str, a: &[Vec<f64>], b: &[f64], order: usize, tol: f64) {
    let ts = trees(order + 1);
    assert_eq!(
        ts.iter().filter(|t| t.order <= 8).count(),
        if order + 1 >= 8 { 200 } else { ts.len() },
        "tree count"
    );
    let phi = weights(a, &ts);
    for p in 1..=order {
        let r = residual(b, &ts, &phi, p);
        assert!(r < tol, "{name}: order-{p} conditions violated by {r:e}");
    }
    let r = residual(b, &ts, &phi, order + 1);
    assert!(
        r > 1e-6,
        "{name}: satisfies the order-{} conditions too ({r:e})",
        order + 1
    );
}

#[test]
fn tree_counts() {
    // 1, 1, 2, 4, 9, 20, 48, 115 trees of orders 1..8 (OEIS A000081).
    let ts = trees(8);
    let counts: Vec<usize> = (1..=8)
        .map(|p| ts.iter().filter(|t| t.order == p).count())
        .collect();
    assert_eq!(counts, vec![1, 1, 2, 4, 9, 20, 48, 115]);
}

#[test]
fn dopri5_order_conditions() {
    let a = dopri5::a();
    // Row sums are the nodes 0, 1/5, 3/10, 4/5, 8/9, 1, 1.
    let c: Vec<f64> = a.iter().map(|r| r.iter().sum()).collect();
    for (got, want) in c.iter().zip([0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0]) {
        assert!((got - want).abs() < 1e-14, "node {got} != {want}");
    }
    // The order the registry claims (what `granchain methods`, study and advise use), not a
    // number typed here.
    check_rk(
        "dopri5 b",
        &a,
        &dopri5::b(),
        registry_order("dopri5"),
        1e-14,
    );
    check_rk("dopri5 bhat", &a, &dopri5::bhat(), 4, 1e-14);
}

#[test]
fn dop853_order_conditions() {
    let a = dop853::a();
    let b = dop853::b();
    check_rk("dop853 b", &a, &b, registry_order("dop853"), 1e-13);
    let bhat5: Vec<f64> = b.iter().zip(dop853::e5()).map(|(b, e)| b - e).collect();
    let bhat3: Vec<f64> = b.iter().zip(dop853::e3()).map(|(b, e)| b - e).collect();
    check_rk("dop853 bhat5", &a, &bhat5, 5, 1e-13);
    check_rk("dop853 bhat3", &a, &bhat3, 3, 1e-13);
}

/// The Nyström form of an RK pair: abar = A^2 (its row sums `sum_j a_ij c_j` need not be
/// `c_i^2/2`: early RK stages are only first order in their positions), FSAL last row =
/// position weights, position weights sum to 1/2, error weights sum to 0.
#[test]
fn nystrom_form_of_rk_pairs() {
    for (name, p) in [("dopri5", dopri5::pair()), ("dop853", dop853::pair())] {
        let s = p.stages();
        assert!((p.c[s - 1] - 1.0).abs() < 1e-14, "{name}: FSAL node");
        for k in 0..s - 1 {
            assert!(
                (p.abar[s - 1][k] - p.bx[k]).abs() < 1e-13,
                "{name}: FSAL row"
            );
        }
        assert!((p.bx.iter().sum::<f64>() - 0.5).abs() < 1e-13);
        assert!((p.bv.iter().sum::<f64>() - 1.0).abs() < 1e-13);
        assert!(p.ex.iter().sum::<f64>().abs() < 1e-13 && p.ev.iter().sum::<f64>().abs() < 1e-13);
    }
}

#[test]
fn rkn64_conditions() {
    let p = rkn64::pair();
    let s = p.stages();
    let close = |what: &str, got: f64, want: f64| {
        assert!((got - want).abs() < 1e-14, "{what}: {got} != {want}")
    };
    for i in 0..s {
        close(
            "abar row sum",
            p.abar[i].iter().sum(),
            p.c[i] * p.c[i] / 2.0,
        );
    }
    for k in 0..s - 1 {
        close("FSAL row", p.abar[s - 1][k], p.bx[k]);
    }
    let sum = |w: &[f64], f: &dyn Fn(usize) -> f64| (0..s).map(|i| w[i] * f(i)).sum::<f64>();
    let bvh: Vec<f64> = p.bv.iter().zip(&p.ev).map(|(b, e)| b - e).collect();
    let bxh: Vec<f64> = p.bx.iter().zip(&p.ex).map(|(b, e)| b - e).collect();
    for (w, wx, order) in [
        (&p.bv, &p.bx, registry_order("rkn64") as i32),
        (&bvh, &bxh, 4),
    ] {
        // Quadrature conditions: sum bv c^k = 1/(k+1), sum bx c^k = 1/((k+1)(k+2)).
        for k in 0..order {
            close(
                "bv c^k",
                sum(w, &|i| p.c[i].powi(k)),
                1.0 / (k as f64 + 1.0),
            );
        }
        for k in 0..order - 1 {
            close(
                "bx c^k",
                sum(wx, &|i| p.c[i].powi(k)),
                1.0 / ((k as f64 + 1.0) * (k as f64 + 2.0)),
            );
        }
    }
}

/// One step of a pair (Nyström form) on `x'' = -x - x^3` from (1, 0): position and velocity
/// of the propagated and the embedded solution.
fn one_step(p: &NystromPair, h: f64) -> ((f64, f64), (f64, f64)) {
    let f = |x: f64| -x - x * x * x;
    let s = p.stages();
    let mut fs = vec![0.0; s];
    let (x0, v0) = (1.0f64, 0.0f64);
    for i in 0..s {
        let x = x0 + p.c[i] * h * v0 + h * h * (0..i).map(|k| p.abar[i][k] * fs[k]).sum::<f64>();
        fs[i] = f(x);
    }
    let comb = |w: &[f64]| (0..s).map(|k| w[k] * fs[k]).sum::<f64>();
    let x = x0 + h * v0 + h * h * comb(&p.bx);
    let v = v0 + h * comb(&p.bv);
    ((x, v), (x - h * h * comb(&p.ex), v - h * comb(&p.ev)))
}

/// Reference: dop853 with 2000 substeps.
fn reference(h: f64) -> (f64, f64) {
    let p = dop853::pair();
    let f = |x: f64| -x - x * x * x;
    let m = 2000;
    let k = h / m as f64;
    let (mut x0, mut v0) = (1.0f64, 0.0f64);
    let s = p.stages();
    let mut fs = vec![0.0; s];
    for _ in 0..m {
        for i in 0..s {
            let x =
                x0 + p.c[i] * k * v0 + k * k * (0..i).map(|j| p.abar[i][j] * fs[j]).sum::<f64>();
            fs[i] = f(x);
        }
        let comb = |w: &[f64]| (0..s).map(|j| w[j] * fs[j]).sum::<f64>();
        let (x, v) = (x0 + k * v0 + k * k * comb(&p.bx), v0 + k * comb(&p.bv));
        x0 = x;
        v0 = v;
    }
    (x0, v0)
}

/// Local errors at h = 0.4, 0.2, 0.1: the slope of log(err) must be order + 1 within 0.35
/// (the first pair is not fully asymptotic; a wrong coefficient drops the slope by >= 1).
#[test]
fn local_orders_numerically() {
    let hs = [0.4, 0.2, 0.1];
    for (name, p, hi, lo) in [
        ("rkn64", rkn64::pair(), 6.0, 4.0),
        ("dopri5", dopri5::pair(), 5.0, 4.0),
    ] {
        let mut e_hi = vec![];
        let mut e_lo = vec![];
        for &h in &hs {
            let r = reference(h);
            let (a, b) = one_step(&p, h);
            e_hi.push((a.0 - r.0).abs() + (a.1 - r.1).abs());
            e_lo.push((b.0 - r.0).abs() + (b.1 - r.1).abs());
        }
        for (e, ord, what) in [(&e_hi, hi, "propagated"), (&e_lo, lo, "embedded")] {
            let slope = (e[0] / e[2]).ln() / 4f64.ln();
            println!("{name} {what}: local errors {e:?}, slope {slope:.2}");
            assert!(
                (slope - (ord + 1.0)).abs() < 0.35,
                "{name} {what}: local slope {slope:.2}, want {}",
                ord + 1.0
            );
        }
    }
}

/// The classical order the registry gives `name`.
fn registry_order(name: &str) -> usize {
    granchain::integrators::find(name).unwrap().info.order as usize
}
