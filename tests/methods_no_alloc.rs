//! `step()` allocates nothing, for every fixed-step method and granchain's own adaptive ones
//! (the embedded pairs and rk4-contact; diffsol's methods are diffsol's): a counting global allocator
//! (per thread, so the test harness's other threads do not count) around 200 steps on the
//! paper chain after `start`.

mod common;
use common::*;
use granchain::integrators::{Counters, Scheme, StepControl};
use granchain::state::State;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_does_not_allocate() {
    let chain = paper_chain(40, 0.5).build().unwrap();
    let s0 = struck(&chain, 1.0);
    // The counter itself works: one Vec is one allocation.
    let before = ALLOCS.with(|a| a.get());
    std::hint::black_box(vec![0.0f64; 8]);
    assert_eq!(
        ALLOCS.with(|a| a.get()) - before,
        1,
        "the counting allocator does not count"
    );
    for m in fixed_step_methods() {
        let mut method = (m.make)(&settings(1e-7));
        method.start(&chain, &s0).unwrap();
        let (mut cur, mut next) = (s0.clone(), State::zeros(chain.len()));
        let mut c = Counters::default();
        let before = ALLOCS.with(|a| a.get());
        for _ in 0..200 {
            method.step(&chain, &cur, &mut next, 1.0, &mut c).unwrap();
            std::mem::swap(&mut cur, &mut next);
        }
        let n = ALLOCS.with(|a| a.get()) - before;
        assert_eq!(n, 0, "{}: {n} allocations in 200 steps", m.info.name);
        assert!(cur.x.iter().any(|&x| x != 0.0));
    }
}

/// granchain's own adaptive methods (embedded pairs, with and without release landing, and the
/// RK4 stepping in event windows, rk4-contact) allocate nothing per step either, over a run with contact releases.
#[test]
fn adaptive_step_does_not_allocate() {
    let chain = paper_chain(40, 0.5).build().unwrap();
    let s0 = struck(&chain, 1.0);
    let own = granchain::integrators::METHODS.iter().filter(|m| {
        matches!(m.scheme, Scheme::EmbeddedPair(_))
            || m.info.step_control == StepControl::EventWindows
    });
    let mut names = Vec::new();
    for m in own {
        let mut method = (m.make)(&granchain::integrators::Settings {
            dt: 1e-7,
            rtol: 1e-8,
            atol: None,
        });
        method.start(&chain, &s0).unwrap();
        let (mut cur, mut next) = (s0.clone(), State::zeros(chain.len()));
        let mut c = Counters::default();
        // A few steps first: scratch that grows lazily on the first step is not per step.
        for _ in 0..5 {
            method.step(&chain, &cur, &mut next, 1.0, &mut c).unwrap();
            std::mem::swap(&mut cur, &mut next);
        }
        let before = ALLOCS.with(|a| a.get());
        for _ in 0..300 {
            method.step(&chain, &cur, &mut next, 1.0, &mut c).unwrap();
            std::mem::swap(&mut cur, &mut next);
        }
        let n = ALLOCS.with(|a| a.get()) - before;
        assert_eq!(n, 0, "{}: {n} allocations in 300 steps", m.info.name);
        assert!(cur.x.iter().any(|&x| x != 0.0));
        names.push(m.info.name);
    }
    assert!(names.len() >= 6, "tested {names:?}");
}

/// Every other method of the registry (diffsol's solvers, and any method added later that is
/// neither fixed-step nor one of granchain's own adaptive engines) enters through the registry:
/// its allocations per step after start-up are measured, printed, and must be zero, as they
/// are for granchain's own methods (measured zero for bdf, tr-bdf2, esdirk34 and tsit45 over
/// 300 steps with contact events).
#[test]
fn every_other_method_does_not_allocate_per_step() {
    let chain = paper_chain(40, 0.5).build().unwrap();
    let s0 = struck(&chain, 1.0);
    let fixed: Vec<&str> = fixed_step_methods().map(|m| m.info.name).collect();
    let others = granchain::integrators::METHODS.iter().filter(|m| {
        !fixed.contains(&m.info.name)
            && !matches!(m.scheme, Scheme::EmbeddedPair(_))
            && m.info.step_control != StepControl::EventWindows
    });
    let mut measured = Vec::new();
    for m in others {
        let mut method = (m.make)(&granchain::integrators::Settings {
            dt: 1e-7,
            rtol: 1e-8,
            atol: None,
        });
        method.start(&chain, &s0).unwrap();
        let (mut cur, mut next) = (s0.clone(), State::zeros(chain.len()));
        let mut c = Counters::default();
        for _ in 0..5 {
            method.step(&chain, &cur, &mut next, 1.0, &mut c).unwrap();
            std::mem::swap(&mut cur, &mut next);
        }
        let mut halves = [0u64; 2];
        for h in &mut halves {
            let before = ALLOCS.with(|a| a.get());
            for _ in 0..150 {
                method.step(&chain, &cur, &mut next, 1.0, &mut c).unwrap();
                std::mem::swap(&mut cur, &mut next);
            }
            *h = ALLOCS.with(|a| a.get()) - before;
        }
        println!(
            "{:14} allocations per step: {:.1} (first 150 steps), {:.1} (next 150)",
            m.info.name,
            halves[0] as f64 / 150.0,
            halves[1] as f64 / 150.0
        );
        assert_eq!(halves, [0, 0], "{}: allocations per step", m.info.name);
        measured.push(m.info.name);
    }
    println!("measured through the registry: {measured:?}");
}
