//! Bookkeeping of the *active region*: beads ahead of the pulse whose displacement, velocity
//! and acceleration are exactly zero stay exactly zero under any explicit stage (their
//! contacts see unchanged zero-state forces), so a method may sweep only beads `0..active+1`.
//!
//! The two state buffers the driver swaps may hold stale values beyond what this step writes;
//! [`ActiveRegion::prepare`] zeroes them only when the buffer is not known to be clean there.
//!
//! The same holds at the other end: beads `0..quiet` that are exactly zero (a pulse launched
//! from the right end or from the middle has not reached them) stay zero, except that bead
//! `quiet - 1` may start to move. Velocity Verlet skips them too ([`ActiveRegion::stage_start`],
//! [`ActiveRegion::prepare_range`], [`ActiveRegion::grow_range`]); the observers still look
//! at `0..active` (quiet beads have no events and add exactly zero to the invariants).

use crate::state::State;

/// Which beads are exactly zero (ahead of or behind the pulse), and which parts of the driver's two state buffers are known to be zero.
#[derive(Debug, Clone, Default)]
pub struct ActiveRegion {
    /// Beads `active..N` are exactly zero in the current state.
    pub active: usize,
    /// Beads `0..quiet` are exactly zero in the current state (0 unless a method tracks it).
    pub quiet: usize,
    /// For each buffer seen (keyed by the address of its `x`): beads outside `lo..hi` are
    /// known to be zero in it, as `(key, lo, hi)`.
    written: [(usize, usize, usize); 2],
}

/// Number of leading beads of `s` that are not all zero (x, v and a).
pub fn active_len(s: &State) -> usize {
    (0..s.x.len())
        .rev()
        .find(|&i| s.x[i] != 0.0 || s.v[i] != 0.0 || s.a[i] != 0.0)
        .map_or(0, |i| i + 1)
}

/// Number of leading beads of `s` that are all zero (x, v and a).
pub fn quiet_len(s: &State) -> usize {
    (0..s.x.len())
        .find(|&i| s.x[i] != 0.0 || s.v[i] != 0.0 || s.a[i] != 0.0)
        .unwrap_or(s.x.len())
}

impl ActiveRegion {
    /// The region of the initial state: active and quiet lengths from a scan, no buffer known clean.
    pub fn start(state: &State) -> Self {
        let active = active_len(state);
        ActiveRegion {
            active,
            quiet: quiet_len(state).min(active),
            written: [(0, 0, 0); 2],
        }
    }

    /// Make sure beads `hi..N` of `next` are zero, then record that `next` is written up to
    /// `hi` only.
    pub fn prepare(&mut self, next: &mut State, hi: usize) {
        self.prepare_range(next, 0, hi)
    }

    /// Make sure beads outside `lo..hi` of `next` are zero, then record that `next` is written
    /// there only.
    pub fn prepare_range(&mut self, next: &mut State, lo: usize, hi: usize) {
        let key = next.x.as_ptr() as usize;
        let n = next.x.len();
        let slot = match self.written.iter().position(|w| w.0 == key) {
            Some(s) => s,
            None => {
                // A buffer not seen before: anything may be in it.
                let s = if self.written[0].0 == 0 { 0 } else { 1 };
                self.written[s] = (key, 0, n);
                s
            }
        };
        let (_, wlo, whi) = self.written[slot];
        let mut zero = |r: std::ops::Range<usize>| {
            next.x[r.clone()].fill(0.0);
            next.v[r.clone()].fill(0.0);
            next.a[r].fill(0.0);
        };
        if whi > hi {
            zero(hi.max(wlo)..whi);
        }
        if wlo < lo {
            zero(wlo..lo.min(whi));
        }
        self.written[slot] = (key, lo, hi);
    }

    /// Record that `next` is written up to `hi` (after a stage that may have grown it).
    pub fn wrote(&mut self, next: &State, hi: usize) {
        let key = next.x.as_ptr() as usize;
        if let Some(s) = self.written.iter().position(|w| w.0 == key) {
            self.written[s].2 = self.written[s].2.max(hi);
        }
    }

    /// The first bead a stage must sweep: the last quiet bead may start to move.
    pub fn stage_start(&self) -> usize {
        self.quiet.saturating_sub(1)
    }

    /// After a step that wrote beads `lo..hi`: [`ActiveRegion::grow`], and shrink the quiet
    /// prefix if its last bead started to move.
    pub fn grow_range(&mut self, x: &[f64], v: &[f64], a: &[f64], lo: usize, hi: usize) {
        self.grow(x, v, a, hi);
        let to = self.quiet.min(hi);
        if let Some(i) = (lo..to).find(|&i| x[i] != 0.0 || v[i] != 0.0 || a[i] != 0.0) {
            self.quiet = i;
        }
    }

    /// The sweep bound for one stage: the first zero bead may start to move.
    pub fn stage_end(&self, n: usize) -> usize {
        (self.active + 1).min(n)
    }

    /// After a stage that wrote beads `..hi` of `(x, v, a)`: extend the region if the bead
    /// at its edge started to move.
    pub fn grow(&mut self, x: &[f64], v: &[f64], a: &[f64], hi: usize) {
        let from = self.active.min(hi);
        if let Some(i) = (from..hi)
            .rev()
            .find(|&i| x[i] != 0.0 || v[i] != 0.0 || a[i] != 0.0)
        {
            self.active = self.active.max(i + 1);
        }
    }
}
