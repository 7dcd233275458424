//! srnpb: simple recurrent networks with parametric bias for robot trajectories.
//!
//! The core (network, training, recognition, generation) is re-exported at the top level; the
//! rapier walker simulator lives in [`sim`]; [`imitate`] closes the loop between the two (a walker
//! recognises another's walk and walks it itself). The `srnpb` binary runs the paper's experiment.
//! The rest of this page is the repository's README; its Rust example runs as a doctest.
#![doc = ""]
#![doc = include_str!("../README.md")]

pub use srnpb_core::*;
pub use srnpb_sim as sim;

pub mod imitate;
