//! Integration tests of tessera-design (one binary): examples, recipes end to end with the
//! cutter, layout invariants.

mod design;
