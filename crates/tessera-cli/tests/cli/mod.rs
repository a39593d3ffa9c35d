mod common;
mod corpus;
mod errors;
