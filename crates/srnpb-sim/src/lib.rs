//! srnpb-sim
