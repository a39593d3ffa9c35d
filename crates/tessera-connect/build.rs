//! Probes what the optional tests need; see tools/probe/build_probe.rs.
include!("../../tools/probe/build_probe.rs");
