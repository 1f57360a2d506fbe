//! A training run's machinery: the environments in lockstep, the slice loop both trainers share
//! and the learner interface the command line drives (the seeds derived from the run's seed are
//! `common/seed.rs`).

pub mod lockstep;
pub mod slices;
