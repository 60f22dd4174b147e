//! The memory layout of the per-bead arrays the hot loops stream.
//!
//! The hot loops stream several per-bead arrays at once: a velocity-Verlet step loads `x`, `v`,
//! `a` of one state and the chain's stiffness, rest overlap and inverse mass, and stores `x`,
//! `v`, `a` of another. x86-64 cores (Intel and AMD alike) check a load against the older
//! stores still in the store buffer by the low 12 bits of the address first; a load whose low
//! bits match a pending store to a *different* address ("4K aliasing") waits as if it depended
//! on it. Separately allocated arrays of a power-of-two length land a few bytes past a multiple
//! of 4 KiB from each other (the allocator's header), so every load of one array hit the
//! stores just made to another, and the steps slowed down markedly at power-of-two N against
//! their neighbours (benches/README.md has the measurement).
//!
//! So every per-bead array is a [`PerBead`]: a slice whose first element sits at a fixed
//! offset within a 4 KiB page chosen by its *slot*, `slot * 1344` bytes (slots 0, 1, 2 for
//! `x`, `v`, `a`; the chain's arrays and scratch rows pick slots the same way). Rows of one
//! slot start at the same page offset (a store and a later load then overlap in their low bits
//! only about 4 KiB, or 128 iterations, apart: long retired) and rows of different slots at least
//! 1344 bytes apart in either direction, more than the store buffer's reach, at every length N.
//! The offsets are multiples of 64 bytes, so rows start on a cache line, and the three slots
//! spread the streams over the L1 sets instead of stacking them on one. The layout moves no
//! arithmetic: results are bitwise the same.

use std::ops::{Deref, DerefMut};

/// Bytes between the page offsets of consecutive slots: a multiple of the cache line, close
/// to a third of 4 KiB so that three slots are equally far apart both ways.
pub(crate) const SLOT_STRIDE: usize = 1344;
/// The page size the aliasing check works in.
pub(crate) const PAGE: usize = 4096;
/// Number of distinct slots.
pub const SLOTS: usize = 3;

/// One `f64` per bead (or per contact), placed at its slot's offset within a 4 KiB page
/// (module docs). Reads and writes as a `[f64]`; its length is fixed.
pub struct PerBead {
    buf: Vec<f64>,
    start: usize,
    len: usize,
    slot: usize,
}

impl PerBead {
    /// `len` zeros at the page offset of `slot` (taken modulo [`SLOTS`]).
    pub fn zeros(len: usize, slot: usize) -> Self {
        let slot = slot % SLOTS;
        // One page of slack lets the start reach any 8-byte offset of a page.
        let buf = vec![0.0f64; len + PAGE / 8];
        let want = slot * SLOT_STRIDE;
        let addr = buf.as_ptr() as usize;
        // Vec<f64> data is 8-byte aligned, so the distance is a whole number of f64.
        let start = ((want + PAGE - addr % PAGE) % PAGE) / 8;
        PerBead {
            buf,
            start,
            len,
            slot,
        }
    }

    /// A copy of `values` at the page offset of `slot`.
    pub fn from_slice(values: &[f64], slot: usize) -> Self {
        let mut r = PerBead::zeros(values.len(), slot);
        r.copy_from_slice(values);
        r
    }

    /// The slot this row was placed in.
    pub fn slot(&self) -> usize {
        self.slot
    }

    /// The values as a plain vector, moved within the row's own buffer (no second
    /// allocation: a large final state handed on costs no copy of its memory).
    pub fn into_vec(self) -> Vec<f64> {
        let PerBead {
            mut buf,
            start,
            len,
            ..
        } = self;
        buf.copy_within(start..start + len, 0);
        buf.truncate(len);
        buf
    }
}

impl Deref for PerBead {
    type Target = [f64];
    #[inline(always)]
    fn deref(&self) -> &[f64] {
        // SAFETY: start + len <= buf.len() by construction (the slack is one page).
        unsafe { self.buf.get_unchecked(self.start..self.start + self.len) }
    }
}

impl DerefMut for PerBead {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut [f64] {
        // SAFETY: as in `deref`.
        unsafe {
            self.buf
                .get_unchecked_mut(self.start..self.start + self.len)
        }
    }
}

impl Clone for PerBead {
    /// A copy in the same slot (a fresh allocation, placed again).
    fn clone(&self) -> Self {
        PerBead::from_slice(self, self.slot)
    }

    fn clone_from(&mut self, source: &Self) {
        if self.len == source.len {
            self.copy_from_slice(source);
        } else {
            *self = source.clone();
        }
    }
}

impl PartialEq for PerBead {
    /// Equal values (the placement is not part of the value).
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl PartialEq<Vec<f64>> for PerBead {
    fn eq(&self, other: &Vec<f64>) -> bool {
        **self == other[..]
    }
}

impl PartialEq<PerBead> for Vec<f64> {
    fn eq(&self, other: &PerBead) -> bool {
        self[..] == **other
    }
}

impl std::fmt::Debug for PerBead {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        (**self).fmt(f)
    }
}

impl From<Vec<f64>> for PerBead {
    /// The values in slot 0.
    fn from(v: Vec<f64>) -> Self {
        PerBead::from_slice(&v, 0)
    }
}

impl From<&[f64]> for PerBead {
    /// The values in slot 0.
    fn from(v: &[f64]) -> Self {
        PerBead::from_slice(v, 0)
    }
}

impl FromIterator<f64> for PerBead {
    /// The values in slot 0.
    fn from_iter<I: IntoIterator<Item = f64>>(iter: I) -> Self {
        let v: Vec<f64> = iter.into_iter().collect();
        PerBead::from(v)
    }
}

impl<'a> IntoIterator for &'a PerBead {
    type Item = &'a f64;
    type IntoIter = std::slice::Iter<'a, f64>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl<'a> IntoIterator for &'a mut PerBead {
    type Item = &'a mut f64;
    type IntoIter = std::slice::IterMut<'a, f64>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter_mut()
    }
}

/// The slot of each hot per-bead array (module docs): the state's rows take one slot each,
/// and the chain's arrays, which the kernels only load, share the same three offsets.
pub mod slot {
    /// Displacements.
    pub const X: usize = 0;
    /// Velocities.
    pub const V: usize = 1;
    /// Accelerations.
    pub const A: usize = 2;
    /// Contact stiffnesses.
    pub const STIFFNESS: usize = 0;
    /// Rest overlaps of the contacts.
    pub const REST_OVERLAP: usize = 1;
    /// Inverse masses.
    pub const INV_MASS: usize = 2;
}
