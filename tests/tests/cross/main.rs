//! Cross-crate scenarios, one test binary (each test binary links burn anew): determinism and
//! bit-exact resumption of both learners, and checkpoints that refuse corrupt bytes.

mod checksums;
mod structure;
mod tiny;
mod training;
