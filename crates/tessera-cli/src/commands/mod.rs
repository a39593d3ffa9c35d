//! One module per subcommand.

pub mod batch;
pub mod connectors;
pub mod cut;
pub mod demo;
pub mod design;
pub mod info;
pub mod parts;
pub mod render;
pub mod repair;
pub mod report;
pub mod run;
pub mod serve;
pub mod triangulate;
