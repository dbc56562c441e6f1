//! Vessel dynamics.
