//! The file format's tests: one binary, a module per area.

mod common;
mod corpus;
mod examples;
mod fast_text;
mod fuzz_regressions;
mod hostile;
mod roundtrip;
