//! The test modules, by topic.

mod examples;
mod layouts;
mod pipeline;
