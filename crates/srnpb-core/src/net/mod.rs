//! The SRNPB network itself: its shape, the forward and BPTT passes, the vector kernels they run
//! on, and the lanes that run several training pieces at once.

pub(crate) mod kernels;
pub(crate) mod lanes;
mod network;
mod shape;

pub(crate) use network::{Net, Workspace, in_registers};
pub(crate) use shape::Shape;
