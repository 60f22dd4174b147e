//! Contact events of chosen contacts: when they open and close, and their largest overlap,
//! located inside steps with the cubic Hermite interpolant of the overlap (derivative: the
//! relative velocity), or on the method's own interpolant where it has one.
//!
//! Result file: `contacts.json`, the list of [`ContactHistory`].

use super::{hermite, Observe, Observer, Quantity, StepView};
use crate::chain::Chain;
use crate::error::RunError;
use crate::state::State;
use serde::Serialize;

/// History of one contact (between beads `contact` and `contact + 1`, 0-based).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ContactHistory {
    /// 1-based index of the contact (between beads j and j+1).
    pub contact: usize,
    /// Times at which the overlap rose through zero, s (t0 if it starts closed or closing).
    pub closings: Vec<f64>,
    /// Times at which the overlap fell through zero, s.
    pub releases: Vec<f64>,
    /// Largest overlap over the run, m.
    pub max_overlap: f64,
    /// When it occurred, s.
    pub max_overlap_time: f64,
}

/// Contact observer.
#[derive(Debug, Clone, Default)]
pub struct Contacts {
    /// One history per followed contact, in the order asked for.
    pub histories: Vec<ContactHistory>,
}

/// Registration: contacts are always followed (none when none are asked for).
pub fn register(_chain: &Chain, o: &Observe) -> Option<Box<dyn Observer>> {
    Some(Box::new(Contacts::new(&o.contacts)))
}

impl Contacts {
    /// `contacts`: 0-based contact indices.
    pub fn new(contacts: &[usize]) -> Self {
        Contacts {
            histories: contacts
                .iter()
                .map(|&c| ContactHistory {
                    contact: c + 1,
                    ..Default::default()
                })
                .collect(),
        }
    }

    /// Overlap of contact `c` (0-based) and its rate of change.
    fn ends(chain: &Chain, s: &State, c: usize) -> (f64, f64) {
        (chain.overlap(&s.x, c), s.v[c] - s.v[c + 1])
    }

    /// The contact's history of `contact` (1-based), if it is followed.
    pub fn history(&self, contact: usize) -> Option<&ContactHistory> {
        self.histories.iter().find(|h| h.contact == contact)
    }
}

impl Observer for Contacts {
    fn start(&mut self, chain: &Chain, s: &State) -> Result<(), RunError> {
        for h in &mut self.histories {
            let (d, dd) = Self::ends(chain, s, h.contact - 1);
            h.max_overlap = d;
            h.max_overlap_time = s.t;
            if d > 0.0 || (d == 0.0 && dd > 0.0) {
                h.closings.push(s.t);
            }
        }
        Ok(())
    }

    fn observe(&mut self, chain: &Chain, view: &StepView) -> Result<(), RunError> {
        let hstep = view.h();
        for h in &mut self.histories {
            let c = h.contact - 1;
            let (d0, r0) = Self::ends(chain, view.prev, c);
            let (d1, r1) = Self::ends(chain, view.cur, c);
            let events = (d0 > 0.0) != (d1 > 0.0) || (r0 > 0.0 && r1 <= 0.0);
            if !events {
                if d1 > h.max_overlap {
                    h.max_overlap = d1;
                    h.max_overlap_time = view.cur.t;
                }
                continue;
            }
            // The overlap over the step: the method's interpolant of the two beads (the rest
            // overlap added), or the cubic Hermite of its ends.
            let rest = chain.rest_overlap[c];
            let dense = view
                .motion(c)
                .zip(view.motion(c + 1))
                .map(|((a, lo, hi), (b, ..))| (a.minus(&b), lo, hi));
            let time = |th: f64| match &dense {
                Some((m, ..)) => m.t0 + th * m.h,
                None => view.prev.t + th * hstep,
            };
            if d0 > 0.0 && d1 <= 0.0 {
                let th = match &dense {
                    Some((m, lo, hi)) => m.falling_through(Quantity::Displacement, -rest, *lo, *hi),
                    None => hermite::falling_zero(d0, r0, d1, r1, hstep),
                };
                h.releases.push(time(th));
            } else if d0 <= 0.0 && d1 > 0.0 {
                let th = match &dense {
                    Some((m, lo, hi)) => m.rising_through(Quantity::Displacement, -rest, *lo, *hi),
                    None => hermite::falling_zero(-d0, -r0, -d1, -r1, hstep),
                };
                if !(d0 == 0.0 && h.closings.last() == Some(&view.prev.t)) {
                    h.closings.push(time(th));
                }
            }
            if r0 > 0.0 && r1 <= 0.0 {
                let (th, dmax) = match &dense {
                    Some((m, lo, hi)) => {
                        let th = m.falling_through(Quantity::Velocity, 0.0, *lo, *hi);
                        (th, rest + m.displacement(th))
                    }
                    None => hermite::maximum(d0, r0, d1, r1, hstep),
                };
                if dmax > h.max_overlap {
                    h.max_overlap = dmax;
                    h.max_overlap_time = time(th);
                }
            }
            if d1 > h.max_overlap {
                h.max_overlap = d1;
                h.max_overlap_time = view.cur.t;
            }
        }
        Ok(())
    }

    fn reads_dense_output(&self) -> bool {
        true
    }

    fn file_name(&self) -> Option<&'static str> {
        (!self.histories.is_empty()).then_some("contacts.json")
    }

    fn write(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        serde_json::to_writer_pretty(&mut *w, &self.histories)?;
        w.write_all(b"\n")
    }
}
