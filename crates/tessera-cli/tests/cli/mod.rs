mod common;
mod corpus;
mod cut;
mod errors;
mod files;
mod hyphens;
mod limits;
mod product;
