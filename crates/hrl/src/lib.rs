//! Learners for the dual-timescale hierarchical MARL problem.
