//! The simulator's behaviour through its public API, one test binary.

mod env;
mod upload;
