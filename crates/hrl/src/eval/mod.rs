//! Evaluation: the baselines' rules (random delegation, the heuristic, the oracles) and the
//! methods and loop that play any of them, or a trained learner, on seeded episodes.

pub mod baseline;
pub mod evaluate;
pub mod lookahead;
