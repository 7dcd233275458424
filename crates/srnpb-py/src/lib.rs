//! srnpb-py
