//! srnpb-core: the SRNPB network, exact BPTT and its learning, recognition and generation modes.

pub mod paper;
