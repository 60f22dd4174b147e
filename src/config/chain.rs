//! The chain kinds: a tagged enum, so the settings of one shape (the mass ratio of an
//! alternating chain, the taper of a tapered one, the per-bead lists of an explicit one) exist
//! only on that shape.

use crate::chain::Segment;

/// Chain kinds accepted by `chain.kind`, in the order messages list them.
pub const CHAIN_KINDS: &[&str] = &[
    "uniform",
    "alternating",
    "two-segment",
    "tapered",
    "explicit",
];

/// The shape of a chain (`chain.kind`) with the keys only that shape uses. The defaults of a
/// kind's keys are declared in [`super::KEYS`] like every other key's.
#[derive(Debug, Clone, PartialEq)]
pub enum ChainKind {
    /// Identical beads.
    Uniform,
    /// Heavy and light beads in turn, bead 1 heavy (the paper's chain).
    Alternating {
        /// Mass ratio m_light / m_heavy (`chain.gamma`).
        gamma: f64,
    },
    /// A light and a heavy segment.
    TwoSegment {
        /// Mass ratio m_light / m_heavy (`chain.gamma`).
        gamma: f64,
        /// Which segment comes first (`chain.first_segment`).
        first_segment: Segment,
        /// Beads in the first segment, 1..N-1 (`chain.interface`; default N/2).
        interface: Option<usize>,
    },
    /// Radii shrinking (or growing) geometrically from bead 1.
    Tapered {
        /// Radius of bead i+1 over bead i (`chain.taper_ratio`; required).
        taper_ratio: Option<f64>,
    },
    /// Every bead given by its own mass, radius and material.
    Explicit {
        /// Mass of every bead, kg (`chain.masses`; default from density and radius).
        masses: Option<Vec<f64>>,
        /// Radius of every bead, m (`chain.radii`; default `chain.radius`).
        radii: Option<Vec<f64>>,
        /// Young's modulus of every bead, Pa (`chain.youngs_moduli`).
        youngs_moduli: Option<Vec<f64>>,
        /// Poisson ratio of every bead (`chain.poisson_ratios`).
        poisson_ratios: Option<Vec<f64>>,
    },
}

impl ChainKind {
    /// The name written in `chain.kind`.
    pub fn name(&self) -> &'static str {
        match self {
            ChainKind::Uniform => "uniform",
            ChainKind::Alternating { .. } => "alternating",
            ChainKind::TwoSegment { .. } => "two-segment",
            ChainKind::Tapered { .. } => "tapered",
            ChainKind::Explicit { .. } => "explicit",
        }
    }

    /// The kind called `name`, its keys at their declared defaults; `None` for an unknown name.
    pub fn named(name: &str) -> Option<ChainKind> {
        let kind = match name {
            "uniform" => ChainKind::Uniform,
            "alternating" => ChainKind::Alternating { gamma: 0.0 },
            "two-segment" => ChainKind::TwoSegment {
                gamma: 0.0,
                first_segment: Segment::Light,
                interface: None,
            },
            "tapered" => ChainKind::Tapered { taper_ratio: None },
            "explicit" => ChainKind::Explicit {
                masses: None,
                radii: None,
                youngs_moduli: None,
                poisson_ratios: None,
            },
            _ => return None,
        };
        let mut c = super::Config::blank();
        c.chain.kind = kind;
        super::keys::apply_kind_defaults(&mut c);
        Some(c.chain.kind)
    }

    /// The mass ratio of an alternating or two-segment chain.
    pub fn gamma(&self) -> Option<f64> {
        match *self {
            ChainKind::Alternating { gamma } | ChainKind::TwoSegment { gamma, .. } => Some(gamma),
            _ => None,
        }
    }

    /// Whether this kind uses the `[chain]` key `key` (keys every kind uses answer true).
    pub fn uses(&self, key: &super::Key) -> bool {
        key.kinds.is_empty() || key.kinds.contains(&self.name())
    }
}
