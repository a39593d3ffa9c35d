//! Integration tests of tessera-cut: invariants on every piece, adversarial placements,
//! the corpus (and transformed copies), analytic volumes, radial symmetry, provenance,
//! and the manifold3d oracle (only with `TESSERA_ORACLE=1`).

mod util;

mod adversarial;
mod analytic;
mod corpus;
mod curved;
mod hollow;
mod observe;
mod oracle;
mod provenance;
mod regressions;
mod sets;
mod sweep;
mod touch;
mod voronoi;
mod written;
