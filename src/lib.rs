//! srnpb: simple recurrent networks with parametric bias for robot trajectories.
//!
//! The core (network, training, recognition, generation) is re-exported at the top level; the
//! rapier walker simulator lives in [`sim`].

pub use srnpb_core::*;
pub use srnpb_sim as sim;
