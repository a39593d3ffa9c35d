mod common;
mod corpus;
mod cut;
mod errors;
mod firsthour;
mod hyphens;
mod product;
