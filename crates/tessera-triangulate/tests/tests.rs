//! Integration tests (one binary, topic modules in `suite/`).

#[path = "suite/cdt_tests.rs"]
mod cdt_tests;
#[path = "suite/common.rs"]
mod common;
#[path = "suite/delaunay_tests.rs"]
mod delaunay_tests;
#[path = "suite/refine_tests.rs"]
mod refine_tests;
#[path = "suite/voronoi_tests.rs"]
mod voronoi_tests;
