#!/usr/bin/env bash
# module_deps.sh — lists every crate's module dependencies (`use crate::…`, `super::…`, child
# paths, through re-exports) and its import cycles, then fails if there is one.
# The check is the test crates/tessera-cli/tests/cli/modules.rs (run by `cargo test` too);
# this runs it alone and shows its listing.
set -euo pipefail
cd "$(dirname "$0")/.."
exec cargo test -p tessera-cli --test tests modules:: -- --nocapture --test-threads 1
