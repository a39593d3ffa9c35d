//! Integration tests of the `tessera` binary and of the whole load → report → repair path on
//! the shared corpus. One test binary, topic modules.

mod cli;
