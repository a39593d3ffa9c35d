mod common;
mod corpus;
mod cut;
mod errors;
mod hyphens;
mod product;
