//! srnpb
pub use srnpb_core as core;
pub use srnpb_sim as sim;
