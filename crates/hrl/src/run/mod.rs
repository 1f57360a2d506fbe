//! A training run's machinery: the environments in lockstep, the slice loop both trainers share,
//! the learner interface the command line drives, and the seeds derived from the run's seed.

pub mod lockstep;
pub mod seed;
pub mod slices;
