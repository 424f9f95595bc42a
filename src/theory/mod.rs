//! Granular hydrostatics: constitutive relations, the reduced hydrostatic ODE solved two ways,
//! and the marginal-stability eigenproblem. No dependency on the engine.

pub mod constitutive;
pub mod hydrostatic;
pub mod numerics;
pub mod stability;
