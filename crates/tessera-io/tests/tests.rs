//! Integration tests of tessera-io (one binary; topic modules under `tests/io/`).

#[path = "io/common.rs"]
mod common;
#[path = "io/corpus.rs"]
mod corpus;
#[path = "io/errors.rs"]
mod errors;
#[path = "io/formats.rs"]
mod formats;
#[path = "io/never_panic.rs"]
mod never_panic;
#[path = "io/round_trip.rs"]
mod round_trip;
