//! srnpb-core
