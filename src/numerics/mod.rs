//! Small numerical building blocks shared by the integrators, the observers and the studies:
//! cubic Hermite interpolation on one step and least-squares fits. They know nothing of
//! chains, methods or observers.

pub mod fit;
pub mod hermite;
